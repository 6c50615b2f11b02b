//! A surface's F prepared for the renderer: flat tapes for F, for its
//! gradient (built once in the same DAG) and for its interval extension,
//! and evaluators that own their scratch, so an evaluation allocates
//! nothing and each rayon worker has its own.
//!
//! In: a checked [`Field`]. Out: point and gradient evaluators
//! ([`FieldEvaluator`]) and the tape of F alone, from which the 16-tree
//! builds its box oracle (interval arithmetic on tapes pruned cell by
//! cell, docs/method.md sections 2 and 3: keep a box unless the enclosure
//! excludes 0; NaN keeps it, EMPTY — F undefined on the whole box —
//! discards it).

use glam::DVec4;

use super::rules::FieldEvaluator;
use crate::deriv::gradient;
use crate::eval::{Evaluator, IntervalEvaluator, Tape};
use crate::interval::Interval;
use crate::ir::Field;

pub struct CompiledField {
    value: Tape,
    /// Outputs dF/dx, dF/dy, dF/dz, dF/dw.
    gradient: Tape,
}

impl CompiledField {
    pub fn new(field: &Field) -> CompiledField {
        let mut context = field.context.clone();
        let partials = gradient(&mut context, field.root);
        CompiledField {
            value: Tape::new(&context, &[field.root]),
            gradient: Tape::new(&context, &partials),
        }
    }

    pub fn point_evaluator<'a>(&self, params: &'a [f64]) -> PointEvaluator<'a> {
        PointEvaluator {
            params,
            value: Evaluator::new(self.value.clone()),
            gradient: Evaluator::new(self.gradient.clone()),
            enclosure: IntervalEvaluator::new(self.value.clone()),
        }
    }

    /// The tape of F alone, which the 16-tree prunes cell by cell
    /// ([`crate::tree16::Tree16::of_tape`]).
    pub fn value_tape(&self) -> &Tape {
        &self.value
    }
}

pub struct PointEvaluator<'a> {
    params: &'a [f64],
    value: Evaluator<f64>,
    gradient: Evaluator<f64>,
    enclosure: IntervalEvaluator,
}

impl FieldEvaluator for PointEvaluator<'_> {
    fn tape(&self) -> &Tape {
        self.value.tape()
    }

    fn params(&self) -> &[f64] {
        self.params
    }

    fn value(&mut self, p: DVec4) -> f64 {
        self.value.eval(p.to_array(), self.params)[0]
    }

    fn gradient(&mut self, p: DVec4) -> DVec4 {
        DVec4::from_slice(self.gradient.eval(p.to_array(), self.params))
    }

    /// NaN may contain 0, EMPTY may not.
    fn may_vanish(&mut self, lo: DVec4, hi: DVec4) -> bool {
        let sides = [0, 1, 2, 3].map(|i| Interval::new(lo[i], hi[i]));
        self.enclosure.eval(sides, self.params)[0].may_contain_zero()
    }
}
