//! `mxer` command line: thin over the library (no physics here).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

use mxer::app;
use mxer::cli::CliError;
use mxer::record::RecordOutcome;
use mxer::report::Format;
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
/// subcommands from the app module (main.rs names no workbench).
fn command() -> clap::Command {
    let mut cmd = Cli::command();
    let extra: Vec<clap::Arg> = app::run_args()
        .into_iter()
        .map(|(a, ws)| {
            let who: Vec<&str> = ws.iter().map(|w| w.title()).collect();
            let help = a.get_help().map(|h| h.to_string()).unwrap_or_default();
            a.help(format!("{help} [{}]", who.join(", ")))
        })
        .collect();
    cmd = cmd.mut_subcommand("run", |c| c.args(extra));
    for (c, _) in app::commands() {
        cmd = cmd.subcommand(c);
    }
    cmd
}

fn main() -> ExitCode {
    let matches = command().get_matches();
    // Headless commands: Ctrl-C and SIGTERM remove the atomic writer's live temporary files
    // (the TUI reads Ctrl-C as a key, so it is left alone).
    if !matches!(matches.subcommand_name(), None | Some("tui")) {
        if let Err(e) = mxer::files::install_signal_handler() {
            eprintln!("warning: {e}");
        }
    }
    if let Some((name, sub)) = matches.subcommand() {
        if let Some((_, w)) = app::commands()
            .into_iter()
            .find(|(c, _)| c.get_name() == name)
        {
            return match app::command(w, name, sub) {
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
    let code = if mxer::validate::ExitCode::is_bad_input(e) {
        EXIT_BAD_INPUT
    } else {
        EXIT_INTERNAL
    };
    ExitCode::from(code)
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
    for (a, ws) in app::run_args() {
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
    if let Err(e) = app::before_run(&mut s, args) {
        return exit_with(&e);
    }
    // A workbench that keeps a cancelled run's work: the first Ctrl-C cancels.
    mxer::files::cancel_on_interrupt(app::keeps_partial(&s));
    let progress = Progress::new();
    let r = mxer::catalogue::run(&s, &progress);
    progress.clear();
    match app::after_run(&s, &r, args) {
        Ok(lines) => lines.iter().for_each(|l| eprintln!("{l}")),
        Err(e) => return exit_with(&e),
    }
    print!("{}", app::render(&r, format));
    let failed = r.failed_checks();
    if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        eprintln!("{} check(s) failed: {}", failed.len(), failed.join("; "));
        ExitCode::from(EXIT_INTERNAL)
    }
}

fn record(file: &std::path::Path, output: &std::path::Path) -> ExitCode {
    if let Err(e) = mxer::files::check_output(output) {
        eprintln!("error: {e}");
        return ExitCode::from(EXIT_BAD_INPUT);
    }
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
    let progress = Progress::new();
    let run = app::run_recorded(&s, &progress, output);
    progress.clear();
    match run {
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
    #[cfg(feature = "tui")]
    match app::run_tui(&scenario::default_dir(), scenario) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_INTERNAL)
        }
    }
    #[cfg(not(feature = "tui"))]
    {
        eprintln!(
            "error: this mxer was built without the `tui` feature\n  hint: rebuild with default \
             features (`cargo run --release`), or run a scenario headless: `mxer run FILE`"
        );
        ExitCode::from(EXIT_BAD_INPUT)
    }
}

/// A progress line on stderr for long headless runs: only when stderr is a terminal (so
/// nothing extra lands in pipes, logs or CI), from the start (a ticker redraws it every
/// second, so the nominal run shows too), at most ten redraws a second, with the running
/// time-left estimate and its spread ([`mxer::eta::Eta`]). `clear` erases it before the
/// results are printed. Cancelled by the first Ctrl-C where the workbench keeps partial work.
struct Progress {
    tty: bool,
    started: std::time::Instant,
    state: std::sync::Arc<std::sync::Mutex<ProgressState>>,
}

#[derive(Default)]
struct ProgressState {
    last_draw: Option<std::time::Instant>,
    fraction: f64,
    message: String,
    eta: mxer::eta::Eta,
    done: bool,
}

impl Progress {
    fn new() -> Self {
        use std::io::IsTerminal;
        let p = Progress {
            tty: std::io::stderr().is_terminal(),
            started: std::time::Instant::now(),
            state: Default::default(),
        };
        if p.tty {
            let (state, started) = (p.state.clone(), p.started);
            std::thread::spawn(move || loop {
                std::thread::sleep(std::time::Duration::from_secs(1));
                let Ok(mut st) = state.lock() else { return };
                if st.done {
                    return;
                }
                draw(&mut st, started);
            });
        }
        p
    }

    fn clear(&self) {
        if let Ok(mut st) = self.state.lock() {
            st.done = true;
            if self.tty && st.last_draw.is_some() {
                eprint!("\r\x1b[2K");
            }
        }
    }
}

fn draw(st: &mut ProgressState, started: std::time::Instant) {
    let now = std::time::Instant::now();
    st.last_draw = Some(now);
    let wall = now.duration_since(started).as_secs_f64();
    let f = st.fraction.clamp(0.0, 1.0);
    const W: usize = 24;
    let filled = (f * W as f64).round() as usize;
    let msg: String = st.message.chars().take(40).collect();
    eprint!(
        "\r\x1b[2K[{}{}] {:>3.0}% {msg} · {} · {}",
        "=".repeat(filled),
        " ".repeat(W - filled),
        100.0 * f,
        mxer::eta::seconds(wall),
        st.eta.text()
    );
}

impl mxer::monitor::Monitor for Progress {
    fn report(&self, fraction: f64, message: &str) {
        if !self.tty {
            return;
        }
        let now = std::time::Instant::now();
        let Ok(mut st) = self.state.lock() else {
            return;
        };
        st.eta
            .push(now.duration_since(self.started).as_secs_f64(), fraction);
        st.fraction = fraction;
        st.message = message.to_string();
        if st
            .last_draw
            .is_some_and(|t| now.duration_since(t).as_secs_f64() < 0.1)
        {
            return;
        }
        draw(&mut st, self.started);
    }
    fn is_cancelled(&self) -> bool {
        mxer::files::cancel_flag().load(std::sync::atomic::Ordering::Relaxed)
    }
}
