//! `imp4`: the tool people use day to day.

use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};
use imp4::cli;

#[derive(Parser)]
#[command(
    name = "imp4",
    version,
    about = "Check and inspect .imp4 scenes of implicit 3-manifolds in R^4"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// When to colour diagnostics: on a terminal (auto; NO_COLOR turns it off), always or never.
    #[arg(long, value_enum, global = true, default_value = "auto")]
    color: imp4::diagnostics::ColorChoice,
}

#[derive(Subcommand)]
enum Command {
    /// Report every error and warning in scene files.
    Check(cli::CheckArgs),
    /// Print F and its gradient at a point, or F's interval enclosure over a box.
    Eval(cli::EvalArgs),
    /// Say what a scene contains: surfaces, params and what they reach, camera, lights, settings.
    Info(cli::InfoArgs),
    /// Open a scene in the interactive viewer: turn it in the six planes of R^4, live.
    View(cli::ViewArgs),
    /// Join the parts of a still rendered with `imp4c --region` into one PNG, streamed.
    Join(cli::JoinArgs),
    /// Print a shell completion script for imp4 (or, with --command imp4c, for imp4c).
    Completions(cli::CompletionsArgs),
}

fn main() -> ExitCode {
    cli::restore_sigpipe();
    let Cli { command, color } = Cli::parse();
    imp4::diagnostics::set_color_choice(color);
    cli::exit(cli::guarded(|| match command {
        Command::Check(args) => cli::check_command(&args),
        Command::Eval(args) => cli::eval_command(&args),
        Command::Info(args) => cli::info_command(&args),
        Command::View(args) => cli::view_command(&args),
        Command::Join(args) => cli::join_command(&args),
        Command::Completions(args) => cli::completions_command(&args, Cli::command()),
    }))
}
