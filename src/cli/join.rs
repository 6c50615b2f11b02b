//! `imp4 join -o OUT.png PART.png...`: the parts of a still that
//! `imp4c --region` rendered, joined into one PNG (docs/farm.md).
//!
//! In: the parts' files, each tagged with its region and the picture's
//! size. Out: the PNG, written atomically, byte for byte the file a single
//! `imp4c` run writes; exit code 2, with nothing written, when the parts
//! do not tile one picture exactly (a gap, an overlap, two sizes) or a
//! file is not a part ([`crate::render::parts`]). Memory: a row of the
//! picture and a row of each part beside it, never a whole picture.

use std::path::PathBuf;

use clap::Args;

use super::EXIT_USAGE;
use crate::render::output::write_atomic;
use crate::render::parts::Layout;

#[derive(Args, Debug)]
pub struct JoinArgs {
    /// The parts, in any order: PNGs written by `imp4c --region`.
    #[arg(value_name = "PART.png", required = true)]
    pub parts: Vec<PathBuf>,
    /// The joined picture's PNG.
    #[arg(short, long, value_name = "OUT.png")]
    pub output: PathBuf,
}

/// Joins the parts as the flags say; the exit code.
pub fn join_command(args: &JoinArgs) -> u8 {
    let joined = Layout::read(&args.parts).and_then(|layout| {
        write_atomic(&args.output, |out| layout.join(out))
            .map_err(|e| format!("cannot write {}: {e}", args.output.display()))
    });
    match joined {
        Ok(()) => 0,
        Err(message) => {
            eprintln!("error: {message}");
            EXIT_USAGE
        }
    }
}
