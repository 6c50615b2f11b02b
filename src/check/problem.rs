//! What the front end and the look found wrong, as data: syntax and
//! check errors, and a look rule that some param values break.
//! [`crate::diagnostics`] turns them into words.

use crate::ir::{LookError, Scene};
use crate::span::Span;
use crate::syntax::SyntaxError;

use super::CheckError;

/// Anything a phase found wrong (or worth a warning).
#[derive(Clone, Debug, PartialEq)]
pub enum Problem {
    Syntax(SyntaxError),
    Check(CheckError),
    /// A rule of the scene's look broken at param values other than the
    /// defaults (`--set`, a frame of `--animate`); `at` says which values.
    Look {
        error: LookError,
        at: String,
    },
}

impl Problem {
    /// The problem of a look rule that `params` break: the note says where
    /// (`at`, such as "with --set") and lists the params that differ from
    /// their defaults.
    pub fn look(scene: &Scene, error: LookError, params: &[f64], at: &str) -> Problem {
        let values: Vec<String> = scene
            .params
            .iter()
            .zip(params)
            .filter(|(param, value)| param.default.to_bits() != value.to_bits())
            .map(|(param, value)| format!("{} = {value}", param.name))
            .collect();
        Problem::Look {
            error,
            at: format!("{at} {}", values.join(", ")),
        }
    }

    pub fn is_warning(&self) -> bool {
        matches!(self, Problem::Check(e) if e.is_warning())
    }

    pub fn span(&self) -> Span {
        match self {
            Problem::Syntax(e) => e.span(),
            Problem::Check(e) => e.span(),
            Problem::Look { error, .. } => error.span(),
        }
    }
}
