//! `imp4c`: compile a scene and draw it.

use std::process::ExitCode;

use clap::Parser;
use imp4::cli;

#[derive(Parser)]
#[command(
    name = "imp4c",
    version,
    about = "Compile and render an .imp4 scene of implicit 3-manifolds in R^4"
)]
struct Cli {
    #[command(flatten)]
    args: cli::CompileArgs,
}

fn main() -> ExitCode {
    cli::restore_sigpipe();
    cli::quiet_headless_gpu_probe();
    let args = Cli::parse().args;
    cli::exit(cli::guarded(|| cli::compile_command(&args)))
}
