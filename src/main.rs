//! `mxer` command line: thin over the library (no physics here).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use mxer::monitor::NoMonitor;
use mxer::report::{render, Format};
use mxer::scenario;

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
    /// Run a scenario headless and print its results.
    Run {
        file: PathBuf,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
        /// Tether scenarios: also write the decimated diagnostics time series as CSV.
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
    },
    /// Run a scenario and write a rerun recording (.rrd).
    Record {
        file: PathBuf,
        #[arg(short, long)]
        output: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command.unwrap_or(Command::Tui { scenario: None }) {
        Command::Tui { scenario } => tui(scenario),
        Command::List { dir } => list(dir),
        Command::Check { files } => check(&files),
        Command::Run { file, format, csv } => run(&file, format, csv.as_deref()),
        Command::Record { file, output } => record(&file, &output),
    }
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

fn run(file: &std::path::Path, format: Format, csv: Option<&std::path::Path>) -> ExitCode {
    let s = match load_or_exit(file) {
        Ok(s) => s,
        Err(c) => return c,
    };
    if csv.is_some() && !matches!(s, scenario::Scenario::Tether(_)) {
        eprintln!(
            "error: --csv is for tether scenarios; {} belongs to the {} workbench\n  hint: drop --csv, or pass a Tether(...) scenario",
            file.display(),
            s.workbench().title()
        );
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    let mut r = mxer::run::run(&s, &NoMonitor);
    if let (Some(path), mxer::run::Results::Tether(tr)) = (csv, &mut r) {
        let mut text = String::from(mxer::run::SeriesRow::CSV_HEADER);
        text.push('\n');
        for row in &tr.series {
            text.push_str(&row.csv());
            text.push('\n');
        }
        if let Err(e) = std::fs::write(path, text) {
            eprintln!("error: {}: cannot write the CSV: {e}\n  hint: check the folder exists and is writable", path.display());
            return ExitCode::from(EXIT_BAD_INPUT);
        }
        eprintln!("wrote {} rows to {}", tr.series.len(), path.display());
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

#[cfg(feature = "rerun")]
fn record(file: &std::path::Path, output: &std::path::Path) -> ExitCode {
    let s = match load_or_exit(file) {
        Ok(s) => s,
        Err(c) => return c,
    };
    match mxer::record::record_scenario(&s, &NoMonitor, output) {
        Ok((r, sum)) if !r.failed_checks().is_empty() => {
            eprintln!(
                "error: the run did not pass: {}; the recording {} holds what was computed",
                r.failed_checks().join("; "),
                sum.path.display()
            );
            ExitCode::from(EXIT_INTERNAL)
        }
        Ok((_, sum)) => {
            println!(
                "wrote {} ({} entities); open it with rerun {}",
                sum.path.display(),
                sum.entities.len(),
                RERUN_VERSION
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(if e.bad_input {
                EXIT_BAD_INPUT
            } else {
                EXIT_INTERNAL
            })
        }
    }
}

#[cfg(not(feature = "rerun"))]
fn record(_file: &std::path::Path, _output: &std::path::Path) -> ExitCode {
    eprintln!("error: this mxer was built without the `rerun` feature\n  hint: rebuild with default features");
    ExitCode::from(EXIT_BAD_INPUT)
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
