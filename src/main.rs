//! `mxer` command line: thin over the library (no physics here).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

use mxer::monitor::NoMonitor;
use mxer::registry;
use mxer::report::{render, Format};
use mxer::scenario;
use mxer::workbench::{CliError, RecordOutcome};

/// Exit codes: 0 ok, 2 bad input (a scenario or argument the user can fix), 1 internal
/// failure (including a validation check that failed or an engine error such as NaN).
const EXIT_BAD_INPUT: u8 = 2;
const EXIT_INTERNAL: u8 = 1;

#[derive(Parser)]
#[command(
    name = "mxer",
    version,
    about = "Workbench for MXER space tethers (NASA/CR-2007-215076)"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Open the terminal UI (the default), optionally on one scenario.
    Tui { scenario: Option<PathBuf> },
    /// List the shipped scenarios, one line each.
    List {
        /// Folder to list (default: ./scenarios or $MXER_SCENARIOS).
        #[arg(long)]
        dir: Option<PathBuf>,
    },
    /// Validate scenario files; prints one line per file.
    Check {
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Run a scenario headless and print its results (workbenches add their own flags).
    Run {
        file: PathBuf,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
    },
    /// Run a scenario and write a rerun recording (.rrd).
    Record {
        file: PathBuf,
        #[arg(short, long)]
        output: PathBuf,
    },
}

/// The command line: the subcommands above, plus each workbench's `run` flags and
/// subcommands from the registry (main.rs names no workbench).
fn command() -> clap::Command {
    let mut cmd = Cli::command();
    let extra: Vec<clap::Arg> = registry::run_args()
        .into_iter()
        .map(|(a, ws)| {
            let who: Vec<&str> = ws.iter().map(|w| w.title()).collect();
            let help = a.get_help().map(|h| h.to_string()).unwrap_or_default();
            a.help(format!("{help} [{}]", who.join(", ")))
        })
        .collect();
    cmd = cmd.mut_subcommand("run", |c| c.args(extra));
    for (c, _) in registry::commands() {
        cmd = cmd.subcommand(c);
    }
    cmd
}

fn main() -> ExitCode {
    let matches = command().get_matches();
    if let Some((name, sub)) = matches.subcommand() {
        if let Some((_, w)) = registry::commands()
            .into_iter()
            .find(|(c, _)| c.get_name() == name)
        {
            return match w.command(name, sub) {
                Ok(out) => {
                    print!("{out}");
                    ExitCode::SUCCESS
                }
                Err(e) => exit_with(&e),
            };
        }
    }
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    match cli.command.unwrap_or(Command::Tui { scenario: None }) {
        Command::Tui { scenario } => tui(scenario),
        Command::List { dir } => list(dir),
        Command::Check { files } => check(&files),
        Command::Run { file, format } => {
            let sub = matches
                .subcommand_matches("run")
                .expect("clap parsed the run subcommand");
            run(&file, format, sub)
        }
        Command::Record { file, output } => record(&file, &output),
    }
}

fn exit_with(e: &CliError) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(if e.bad_input {
        EXIT_BAD_INPUT
    } else {
        EXIT_INTERNAL
    })
}

fn load_or_exit(file: &std::path::Path) -> Result<scenario::Scenario, ExitCode> {
    scenario::load(file).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(EXIT_BAD_INPUT)
    })
}

fn list(dir: Option<PathBuf>) -> ExitCode {
    let dir = dir.unwrap_or_else(scenario::default_dir);
    let entries = match scenario::list_dir(&dir) {
        Ok(e) => e,
        Err(e) => {
            eprintln!(
                "error: {}: cannot list: {e}\n  hint: pass --dir with the scenarios folder",
                dir.display()
            );
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let mut bad = false;
    for (path, r) in entries {
        let file = path
            .file_name()
            .map(|f| f.to_string_lossy().to_string())
            .unwrap_or_default();
        match r {
            Ok(s) => println!(
                "{:<36} {:<16} {}",
                file,
                s.workbench().title(),
                s.description()
            ),
            Err(e) => {
                bad = true;
                println!("{file:<36} INVALID          {}", e.summary());
            }
        }
    }
    if bad {
        ExitCode::from(EXIT_BAD_INPUT)
    } else {
        ExitCode::SUCCESS
    }
}

fn check(files: &[PathBuf]) -> ExitCode {
    let mut bad = false;
    for f in files {
        match scenario::load(f) {
            Ok(s) => println!(
                "ok: {}: {} ({})",
                f.display(),
                s.name(),
                s.workbench().title()
            ),
            Err(e) => {
                bad = true;
                eprintln!("error: {e}");
            }
        }
    }
    if bad {
        ExitCode::from(EXIT_BAD_INPUT)
    } else {
        ExitCode::SUCCESS
    }
}

fn run(file: &std::path::Path, format: Format, args: &clap::ArgMatches) -> ExitCode {
    let mut s = match load_or_exit(file) {
        Ok(s) => s,
        Err(c) => return c,
    };
    // A workbench's own flag given for another workbench's scenario: say whose it is.
    let mine = s.workbench();
    for (a, ws) in registry::run_args() {
        let given = args
            .value_source(a.get_id().as_str())
            .is_some_and(|v| v == clap::parser::ValueSource::CommandLine);
        if given && !ws.contains(&mine) {
            let long = a.get_long().unwrap_or(a.get_id().as_str());
            let who: Vec<&str> = ws.iter().map(|w| w.title()).collect();
            eprintln!(
                "error: --{long} is for {} scenarios; {} belongs to the {} workbench\n  hint: drop --{long}, or pass a {}(...) scenario",
                who.join(" or "),
                file.display(),
                mine.title(),
                ws[0].keyword()
            );
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    }
    if let Err(e) = s.before_run(args) {
        return exit_with(&e);
    }
    let r = registry::run(&s, &NoMonitor);
    match s.after_run(&r, args) {
        Ok(lines) => lines.iter().for_each(|l| eprintln!("{l}")),
        Err(e) => return exit_with(&e),
    }
    print!("{}", render(&r, format));
    let failed = r.failed_checks();
    if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        eprintln!("{} check(s) failed: {}", failed.len(), failed.join("; "));
        ExitCode::from(EXIT_INTERNAL)
    }
}

fn record(file: &std::path::Path, output: &std::path::Path) -> ExitCode {
    let s = match load_or_exit(file) {
        Ok(s) => s,
        Err(c) => return c,
    };
    let failed = |message: &str, bad_input: bool| {
        eprintln!("error: {message}");
        ExitCode::from(if bad_input {
            EXIT_BAD_INPUT
        } else {
            EXIT_INTERNAL
        })
    };
    match registry::run_recorded(&s, &NoMonitor, output) {
        Err(RecordOutcome::Failed { message, bad_input }) => failed(&message, bad_input),
        Ok((_, Some(RecordOutcome::Failed { message, bad_input }))) => failed(&message, bad_input),
        Ok((r, Some(RecordOutcome::Written { path, entities }))) => {
            if !r.failed_checks().is_empty() {
                eprintln!(
                    "error: the run did not pass: {}; the recording {path} holds what was computed",
                    r.failed_checks().join("; "),
                );
                return ExitCode::from(EXIT_INTERNAL);
            }
            println!("wrote {path} ({entities} entities); open it with rerun {RERUN_VERSION}");
            ExitCode::SUCCESS
        }
        Ok((_, None)) | Err(RecordOutcome::Written { .. }) => {
            failed("the recorder wrote nothing", false)
        }
    }
}

/// The rerun version the recorder is pinned to; open recordings with the same viewer.
const RERUN_VERSION: &str = "0.36.3";

fn tui(scenario: Option<PathBuf>) -> ExitCode {
    if let Some(p) = &scenario {
        if let Err(e) = scenario::load(p) {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    }
    match mxer::tui::run(&scenario::default_dir(), scenario) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_INTERNAL)
        }
    }
}
