//! The command line of the capture workbench: `--shard i/N`, `--shard-out`, `--csv`,
//! `--window-out` on `mxer run`, and `mxer merge` for shard files. File writing lives here,
//! not in the engine.

use super::{Cli, CliError};
use crate::capture::{CaptureBench, CaptureResults, CaptureScenario};

impl Cli for CaptureBench {
    fn run_args() -> Vec<clap::Arg> {
        vec![
            clap::Arg::new("shard")
                .long("shard")
                .value_name("i/N")
                .help("Capture campaigns: run only shard i of N (a contiguous block of sample indices, 0 <= i < N) and write it with --shard-out"),
            clap::Arg::new("shard_out")
                .long("shard-out")
                .value_name("FILE")
                .value_parser(clap::value_parser!(std::path::PathBuf))
                .help("Capture campaigns: write the run's samples as a shard file for `mxer merge` (default with --shard: <name>.shard-i-of-N.ron)"),
            clap::Arg::new("csv")
                .long("csv")
                .value_name("FILE")
                .value_parser(clap::value_parser!(std::path::PathBuf))
                .help("Capture campaigns: also write the samples (deviations and the EOP/CAP/ORB errors) as CSV"),
            clap::Arg::new("window_out")
                .long("window-out")
                .value_name("FILE")
                .value_parser(clap::value_parser!(std::path::PathBuf))
                .help("Capture campaigns: write the windows (samples, both ellipses, definition, variance scaling, campaign hash) as JSON, the file the quad trap reads for P(capture)"),
            clap::Arg::new("resume")
                .long("resume")
                .value_name("FILE")
                .action(clap::ArgAction::Append)
                .value_parser(clap::value_parser!(std::path::PathBuf))
                .help("Capture campaigns: run only the samples the partial shard FILE (written on Ctrl-C) does not hold, and write them as a shard that `mxer merge FILE OUT` completes (repeat for several partial files of one block)"),
            clap::Arg::new("long_run")
                .long("long-run")
                .action(clap::ArgAction::SetTrue)
                .help("Capture campaigns: go on with a run estimated above 1e11 work units (about an hour of one core); without it such a run is refused with its estimate"),
        ]
    }
    fn before_run(s: &mut CaptureScenario, args: &clap::ArgMatches) -> Result<(), CliError> {
        if let Some(text) = args.get_one::<String>("shard") {
            let sh = crate::campaign::Shard::parse(text)
                .map_err(|e| CliError::bad_input(format!("--shard: {e}")))?;
            let total = s.total_samples();
            if sh.count > total {
                return Err(CliError::bad_input(format!(
                    "--shard {sh}: the campaign has {total} samples, so at most {total} shards\n  hint: use fewer shards"
                )));
            }
            s.shard = Some(sh);
        }
        resume(s, args)?;
        work_limit(s, args.get_flag("long_run"))?;
        // Every output path is checked before the run, not after it.
        let partial = s.shard.is_some_and(|sh| sh.count > 1) || !s.done.is_empty();
        if partial && args.get_one::<std::path::PathBuf>("window_out").is_some() {
            return Err(CliError::bad_input(
                "--window-out needs the whole campaign, and this run is one shard (or the rest \
                 of one)\n  hint: write the shards, then `mxer merge FILES --window-out FILE`",
            ));
        }
        for path in [shard_out(s, args), Some(cancel_out(s, args))]
            .into_iter()
            .flatten()
            .chain(args.get_one::<std::path::PathBuf>("csv").cloned())
            .chain(args.get_one::<std::path::PathBuf>("window_out").cloned())
        {
            check_output(&path)?;
        }
        Ok(())
    }
    fn keeps_partial() -> bool {
        true
    }
    fn after_run(
        s: &CaptureScenario,
        r: &CaptureResults,
        args: &clap::ArgMatches,
    ) -> Result<Vec<String>, CliError> {
        let mut lines = Vec::new();
        if let Some(c) = r.campaign.as_ref() {
            if c.samples.len() + s.done.len() < c.range.len() {
                return Err(write_partial(s, r, args));
            }
        }
        if let Some(path) = shard_out(s, args) {
            let f = crate::capture::shard::shard_file(s, r).ok_or_else(|| {
                CliError::internal(format!(
                    "{}: not written: the run produced no samples ({})",
                    path.display(),
                    r.error.clone().unwrap_or_default()
                ))
            })?;
            let text = crate::capture::shard::to_text(&f)
                .map_err(|e| CliError::internal(e.to_string()))?;
            write(&path, text.as_bytes())?;
            let what = match &f.indices {
                None => format!(
                    "indices {}..{}",
                    f.campaign.range.start, f.campaign.range.end
                ),
                Some(_) => "the indices the resumed files lacked; merge it with them".into(),
            };
            lines.push(format!(
                "wrote shard {} ({} samples, {what}) to {}",
                f.shard,
                f.campaign.samples.len(),
                path.display()
            ));
        }
        if let Some(path) = args.get_one::<std::path::PathBuf>("csv") {
            let n = write_csv(path, r)?;
            lines.push(format!("wrote {n} rows to {}", path.display()));
        }
        if let Some(path) = args.get_one::<std::path::PathBuf>("window_out") {
            lines.push(write_window(path, s, r)?);
        }
        Ok(lines)
    }
    fn commands() -> Vec<clap::Command> {
        vec![clap::Command::new("merge")
            .about("Merge capture-campaign shard files into the whole campaign's windows")
            .arg(
                clap::Arg::new("files")
                    .value_name("FILES")
                    .num_args(1..)
                    .required(true)
                    .value_parser(clap::value_parser!(std::path::PathBuf))
                    .help(
                        "shard files written by `mxer run CAMPAIGN --shard i/N --shard-out FILE`",
                    ),
            )
            .arg(
                clap::Arg::new("format")
                    .long("format")
                    .value_parser(["table", "json"])
                    .default_value("table")
                    .help("output format"),
            )
            .arg(
                clap::Arg::new("csv")
                    .long("csv")
                    .value_name("FILE")
                    .value_parser(clap::value_parser!(std::path::PathBuf))
                    .help("also write the merged samples as CSV"),
            )
            .arg(
                clap::Arg::new("window_out")
                    .long("window-out")
                    .value_name("FILE")
                    .value_parser(clap::value_parser!(std::path::PathBuf))
                    .help(
                        "also write the merged windows as JSON (the quad trap's P(capture) input)",
                    ),
            )]
    }
    fn command(name: &str, args: &clap::ArgMatches) -> Result<String, CliError> {
        if name != "merge" {
            return Err(CliError::internal(format!("unknown command {name}")));
        }
        for path in ["csv", "window_out"]
            .into_iter()
            .filter_map(|k| args.get_one::<std::path::PathBuf>(k))
        {
            check_output(path)?;
        }
        let mut parts = Vec::new();
        for p in args
            .get_many::<std::path::PathBuf>("files")
            .into_iter()
            .flatten()
        {
            let file = p.display().to_string();
            let text = read_shard_text(p)?;
            let f = crate::capture::shard::from_text(&text, &file)
                .map_err(|e| CliError::bad_input(e.to_string()))?;
            parts.push((file, f));
        }
        let scenario = parts.first().map(|(_, f)| f.scenario.clone());
        let r = crate::capture::shard::merge_files(parts).map_err(|e| CliError {
            message: e.to_string(),
            bad_input: crate::validate::ExitCode::is_bad_input(&e),
        })?;
        if let Some(path) = args.get_one::<std::path::PathBuf>("csv") {
            write_csv(path, &r)?;
        }
        if let (Some(path), Some(sc)) =
            (args.get_one::<std::path::PathBuf>("window_out"), &scenario)
        {
            write_window(path, sc, &r)?;
        }
        let format = match args.get_one::<String>("format").map(String::as_str) {
            Some("json") => crate::report::Format::Json,
            _ => crate::report::Format::Table,
        };
        Ok(crate::report::render_one::<Self>(r, format))
    }
}

/// Write the window export of a finished campaign (refused for a cancelled or partial one:
/// a window of some samples would pass for the whole campaign's).
fn write_window(
    path: &std::path::Path,
    s: &CaptureScenario,
    r: &CaptureResults,
) -> Result<String, CliError> {
    let not = |why: &str| CliError::internal(format!("{}: not written: {why}", path.display()));
    let camp = r.campaign.as_ref().ok_or_else(|| {
        not(&format!(
            "the run produced no samples ({})",
            r.error.clone().unwrap_or_default()
        ))
    })?;
    if !camp.complete || camp.range != (0..camp.total) {
        return Err(not(
            "the campaign is incomplete (cancelled or one shard)\n  hint: merge the shards with `mxer merge FILES --window-out FILE`",
        ));
    }
    let e = crate::capture::export::WindowExport::of(s, r).ok_or_else(|| not("no nominal run"))?;
    let text =
        crate::capture::export::to_json(&e).map_err(|e| CliError::internal(e.to_string()))?;
    write(path, text.as_bytes())?;
    Ok(format!(
        "wrote {} windows (campaign {}) to {}",
        e.windows.len(),
        e.campaign_hash,
        path.display()
    ))
}

/// The shard file this run writes: `--shard-out`, else (with `--shard` or `--resume`)
/// `<name>.shard-i-of-N.ron` (`.resumed.ron` for a resumed run).
fn shard_out(s: &CaptureScenario, args: &clap::ArgMatches) -> Option<std::path::PathBuf> {
    let resumed = if s.done.is_empty() { "" } else { ".resumed" };
    args.get_one::<std::path::PathBuf>("shard_out")
        .cloned()
        .or_else(|| {
            let sh = s
                .shard
                .or_else(|| (!s.done.is_empty()).then_some(crate::campaign::Shard::ALL))?;
            Some(std::path::PathBuf::from(format!(
                "{}.shard-{}-of-{}{resumed}.ron",
                s.name, sh.index, sh.count
            )))
        })
}

/// Where an interrupted run writes its finished samples: the shard file, else
/// `<name>.partial.ron`.
fn cancel_out(s: &CaptureScenario, args: &clap::ArgMatches) -> std::path::PathBuf {
    shard_out(s, args)
        .unwrap_or_else(|| std::path::PathBuf::from(format!("{}.partial.ron", s.name)))
}

/// The work limit (`capture::budget`): a fixed-step flight over the per-flight limit is
/// refused; a run over [`crate::capture::budget::CONFIRM_UNITS`] goes on only with
/// `--long-run`. Both say the estimate, and point to `--shard`.
fn work_limit(s: &CaptureScenario, confirmed: bool) -> Result<(), CliError> {
    use crate::capture::budget;
    budget::check_flight(s).map_err(|e| CliError::bad_input(e.to_string()))?;
    let total = s.total_samples();
    let block = s.shard.map_or(total, |sh| sh.range(total).len());
    let samples = block.saturating_sub(s.done.len());
    let e = budget::estimate(s, samples).map_err(|e| CliError::bad_input(e.to_string()))?;
    // (an adaptive method is counted at its step cap: an upper bound)
    if e.units > budget::CONFIRM_UNITS && !confirmed {
        let shards = (e.units / budget::CONFIRM_UNITS).ceil() as usize;
        return Err(CliError::bad_input(format!(
            "this run of {samples} samples is estimated at {}\n  hint: confirm with \
             --long-run, or split it: `--shard i/{shards}` with i = 0, 1, ..., {} (e.g. as a \
             Slurm array, see README \"Campaigns on Slurm\"), then `mxer merge`",
            e.text(),
            shards - 1
        )));
    }
    Ok(())
}

/// Read the partial shards of `--resume` (each checked as `mxer merge` checks it) and set
/// the scenario's shard and the indices already done.
fn resume(s: &mut CaptureScenario, args: &clap::ArgMatches) -> Result<(), CliError> {
    let mut done: Vec<usize> = Vec::new();
    let mut shard = None;
    for p in args
        .get_many::<std::path::PathBuf>("resume")
        .into_iter()
        .flatten()
    {
        let file = p.display().to_string();
        let text = read_shard_text(p)?;
        let f = crate::capture::shard::from_text(&text, &file)
            .map_err(|e| CliError::bad_input(format!("--resume: {e}")))?;
        if f.scenario != s.unsharded() {
            return Err(CliError::bad_input(format!(
                "--resume {file}: written by another campaign than this scenario's (campaign \
                 hash {:016x} vs {:016x})\n  hint: resume with the scenario file the partial \
                 shard was run from",
                f.campaign.hash,
                crate::campaign::hash_of(&s.unsharded()).unwrap_or(0)
            )));
        }
        if let Some(sh) = shard.filter(|sh| *sh != f.shard) {
            return Err(CliError::bad_input(format!(
                "--resume {file}: shard {} but the other files are of shard {sh}\n  hint: resume \
                 one shard at a time",
                f.shard
            )));
        }
        shard = Some(f.shard);
        done.extend(f.campaign.samples.iter().map(|x| x.index));
    }
    if let Some(fsh) = shard {
        if let Some(sh) = s.shard.filter(|sh| *sh != fsh) {
            return Err(CliError::bad_input(format!(
                "--resume: the files are of shard {fsh}, not --shard {sh}\n  hint: drop --shard \
                 (the files say which shard they resume)"
            )));
        }
        s.shard = Some(fsh).filter(|sh| sh.count > 1);
    }
    done.sort_unstable();
    if let Some(w) = done.windows(2).find(|w| w[0] == w[1]) {
        return Err(CliError::bad_input(format!(
            "--resume: sample {} is in two of the files\n  hint: pass each partial shard once",
            w[0]
        )));
    }
    s.done = done;
    Ok(())
}

/// Write the finished samples of an interrupted run as a partial shard, and say how to
/// resume (returned as the error: the run did not finish).
fn write_partial(s: &CaptureScenario, r: &CaptureResults, args: &clap::ArgMatches) -> CliError {
    let path = cancel_out(s, args);
    let Some(f) = crate::capture::shard::shard_file(s, r) else {
        return CliError::internal("interrupted before any sample finished; nothing to keep");
    };
    let text = match crate::capture::shard::to_text(&f) {
        Ok(t) => t,
        Err(e) => return CliError::internal(e.to_string()),
    };
    if let Err(e) = write(&path, text.as_bytes()) {
        return e;
    }
    let c = &f.campaign;
    let mut earlier = String::new();
    for p in args
        .get_many::<std::path::PathBuf>("resume")
        .into_iter()
        .flatten()
    {
        earlier.push_str(&format!(" --resume {}", p.display()));
    }
    CliError::internal(format!(
        "interrupted: wrote the {} finished samples (of {} in this run's block) as a partial \
         shard to {}\n  hint: resume with `mxer run SCENARIO{earlier} --resume {} --shard-out \
         REST.ron`, then `mxer merge` the partial files and REST.ron",
        c.samples.len(),
        c.range.len(),
        path.display(),
        path.display()
    ))
}

/// A shard file's text, through the capped reader (`-`: standard input).
fn read_shard_text(p: &std::path::Path) -> Result<String, CliError> {
    crate::files::read_text(p, crate::files::DATA_CAP_BYTES, "shard files")
        .map_err(|e| CliError::bad_input(e.to_string()))
}

fn check_output(path: &std::path::Path) -> Result<(), CliError> {
    crate::files::check_output(path).map_err(|e| CliError::bad_input(e.to_string()))
}

/// Write `bytes` to `path` atomically (a unique temporary file beside it, fsync, rename,
/// fsync of the folder; `-` is standard output), so an existing file is never replaced by
/// a partial one and a device, FIFO or link is never replaced at all.
fn write(path: &std::path::Path, bytes: &[u8]) -> Result<(), CliError> {
    crate::files::write_atomic(path, bytes).map_err(|e| CliError::bad_input(e.to_string()))
}

/// One CSV row per sample.
#[derive(serde::Serialize)]
struct CsvRow {
    index: usize,
    scaling_pct: f64,
    failed: String,
    d_capture_mass: f64,
    d_ballast_mass: f64,
    d_length: f64,
    d_area: f64,
    d_modulus: f64,
    d_moment_of_inertia: f64,
    d_mass_per_length: f64,
    eop_x_m: f64,
    eop_y_m: f64,
    cap_t_s: f64,
    cap_x_m: f64,
    cap_y_m: f64,
    orb_t_s: f64,
    orb_x_m: f64,
    orb_y_m: f64,
}

fn write_csv(path: &std::path::Path, r: &CaptureResults) -> Result<usize, CliError> {
    let fail = |e: &dyn std::fmt::Display| {
        CliError::bad_input(format!(
            "{}: cannot write the CSV: {e}\n  hint: check the folder exists and is writable",
            path.display()
        ))
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut n = 0;
    for smp in r.campaign.iter().flat_map(|c| c.samples.iter()) {
        let row = match &smp.outcome {
            Ok(o) => {
                let d = o.deviations;
                let e = o.errors;
                CsvRow {
                    index: smp.index,
                    scaling_pct: o.scaling_pct,
                    failed: String::new(),
                    d_capture_mass: d[0],
                    d_ballast_mass: d[1],
                    d_length: d[2],
                    d_area: d[3],
                    d_modulus: d[4],
                    d_moment_of_inertia: d[5],
                    d_mass_per_length: d[6],
                    eop_x_m: e[0].x_m,
                    eop_y_m: e[0].y_m,
                    cap_t_s: e[1].t_s,
                    cap_x_m: e[1].x_m,
                    cap_y_m: e[1].y_m,
                    orb_t_s: e[2].t_s,
                    orb_x_m: e[2].x_m,
                    orb_y_m: e[2].y_m,
                }
            }
            Err(why) => CsvRow {
                index: smp.index,
                scaling_pct: f64::NAN,
                failed: why.message.clone(),
                d_capture_mass: f64::NAN,
                d_ballast_mass: f64::NAN,
                d_length: f64::NAN,
                d_area: f64::NAN,
                d_modulus: f64::NAN,
                d_moment_of_inertia: f64::NAN,
                d_mass_per_length: f64::NAN,
                eop_x_m: f64::NAN,
                eop_y_m: f64::NAN,
                cap_t_s: f64::NAN,
                cap_x_m: f64::NAN,
                cap_y_m: f64::NAN,
                orb_t_s: f64::NAN,
                orb_x_m: f64::NAN,
                orb_y_m: f64::NAN,
            },
        };
        w.serialize(row).map_err(|e| fail(&e))?;
        n += 1;
    }
    let bytes = w.into_inner().map_err(|e| fail(&e))?;
    write(path, &bytes)?;
    Ok(n)
}
