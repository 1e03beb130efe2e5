//! Files it must never clobber and inputs it must never trust (issue 18, items 1, 2 and 5):
//! through the binary, in a temporary folder of each test's own (FIFOs and symbolic links
//! are made there; no test touches /dev).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn mxer() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mxer"))
}

fn scenarios() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

/// A fresh folder for one test.
fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mxer-files-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn mkfifo(p: &Path) {
    let ok = Command::new("mkfifo").arg(p).status().unwrap().success();
    assert!(ok, "mkfifo {}", p.display());
}

fn is_fifo(p: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(p)
        .map(|m| m.file_type().is_fifo())
        .unwrap_or(false)
}

/// Run with a time limit: a hang (a FIFO opened for reading) is a failure, not a stuck suite.
fn run_limited(mut c: Command, limit: Duration) -> (Output, Duration) {
    let t0 = Instant::now();
    let mut child = c
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if t0.elapsed() > limit {
            child.kill().ok();
            let out = child.wait_with_output().unwrap();
            panic!(
                "still running after {limit:?} (a hang or a run before the checks): {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let dt = t0.elapsed();
    (child.wait_with_output().unwrap(), dt)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// Leftover temporary files of the atomic writer in `dir`.
fn partials(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".partial"))
        .collect()
}

#[test]
fn outputs_that_are_not_regular_files_are_refused_before_the_run() {
    let d = tmp("outputs");
    let fifo = d.join("out.fifo");
    mkfifo(&fifo);
    let target = d.join("target.ron");
    std::fs::write(&target, "keep me").unwrap();
    let link = d.join("link.ron");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    // capture_table2 takes minutes: refused up front, it returns at once.
    let table2 = scenarios().join("capture_table2.ron");
    for (flag, path, words) in [
        (
            "--shard-out",
            &fifo,
            "is a FIFO (named pipe), not a regular file",
        ),
        ("--window-out", &fifo, "is a FIFO"),
        ("--csv", &link, "is a symbolic link, not a regular file"),
        ("--shard-out", &d, "is a directory"),
    ] {
        let mut c = mxer();
        c.arg("run").arg(&table2).arg(flag).arg(path);
        let (o, dt) = run_limited(c, Duration::from_secs(20));
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{flag} {}: {e}", path.display());
        assert!(
            e.contains(&path.display().to_string()) && e.contains(words),
            "{e}"
        );
        assert!(dt < Duration::from_secs(10), "{flag}: {dt:?}");
    }
    assert!(is_fifo(&fifo), "the FIFO is still a FIFO");
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
    // record -o the same way
    let mut c = mxer();
    c.arg("record")
        .arg(scenarios().join("capture_quick.ron"))
        .arg("-o")
        .arg(&fifo);
    let (o, _) = run_limited(c, Duration::from_secs(20));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("FIFO"), "{}", stderr(&o));
    assert!(is_fifo(&fifo));
    assert!(partials(&d).is_empty(), "{:?}", partials(&d));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn output_paths_are_checked_before_the_run() {
    let d = tmp("precheck");
    let table2 = scenarios().join("capture_table2.ron");
    // A folder that does not exist: exit 2 at once, not after the campaign.
    for flag in ["--window-out", "--csv", "--shard-out"] {
        let mut c = mxer();
        c.arg("run")
            .arg(&table2)
            .arg(flag)
            .arg("/nonexistent-mxer-folder/w.json");
        let (o, dt) = run_limited(c, Duration::from_secs(20));
        assert_eq!(o.status.code(), Some(2), "{flag}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("folder /nonexistent-mxer-folder does not exist"),
            "{}",
            stderr(&o)
        );
        assert!(dt < Duration::from_secs(10), "{flag}: {dt:?}");
    }
    // --window-out with --shard: exit 2 up front, and no shard written.
    let shard = d.join("s.ron");
    let mut c = mxer();
    c.arg("run")
        .arg(&table2)
        .args(["--shard", "0/2", "--shard-out"])
        .arg(&shard)
        .arg("--window-out")
        .arg(d.join("w.json"));
    let (o, dt) = run_limited(c, Duration::from_secs(20));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--window-out needs the whole campaign"));
    assert!(dt < Duration::from_secs(10));
    assert!(!shard.exists());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn inputs_that_are_not_regular_files_are_refused_naming_the_path_and_suggesting_stdin() {
    let d = tmp("inputs");
    let fifo = d.join("scenario.ron");
    mkfifo(&fifo);
    // as a scenario (check, run), as a merge input
    for args in [vec!["check"], vec!["run"], vec!["merge"]] {
        let mut c = mxer();
        c.args(&args).arg(&fifo);
        let (o, _) = run_limited(c, Duration::from_secs(10));
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(
            e.contains(&fifo.display().to_string()) && e.contains("is a FIFO"),
            "{e}"
        );
        assert!(e.contains("pass `-`"), "{e}");
    }
    // A quad-trap scenario whose window file is a FIFO: refused with the field.
    let text = std::fs::read_to_string(scenarios().join("quadtrap_fullscale_capture.ron")).unwrap();
    let text = text.replace("windows/capture_table2.window.json", "window.fifo");
    std::fs::write(d.join("qt.ron"), text).unwrap();
    mkfifo(&d.join("window.fifo"));
    let mut c = mxer();
    c.arg("check").arg(d.join("qt.ron"));
    let (o, _) = run_limited(c, Duration::from_secs(10));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("study.window.file") && e.contains("is a FIFO"),
        "{e}"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Feed `input` to `mxer ARGS` on standard input, from the folder `cwd`.
fn with_stdin(args: &[&str], cwd: &Path, input: &[u8]) -> Output {
    let mut child = mxer()
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut sin = child.stdin.take().unwrap();
    let input = input.to_vec();
    // the reader may stop at the cap and close the pipe: a broken pipe here is expected
    let w = std::thread::spawn(move || {
        let _ = sin.write_all(&input);
    });
    let o = child.wait_with_output().unwrap();
    w.join().unwrap();
    o
}

#[test]
fn dash_is_standard_input_read_through_the_same_cap() {
    let d = tmp("stdin");
    let text = std::fs::read(scenarios().join("capture_quick.ron")).unwrap();
    let o = with_stdin(&["check", "-"], &d, &text);
    assert!(o.status.success(), "{}", stderr(&o));
    // More than the scenario cap (4 MiB) of comment: refused at the cap, not read on.
    let mut big = b"Ahp(\n".to_vec();
    big.extend(std::iter::repeat_n(b"// padding\n".as_slice(), 500_000).flatten());
    let o = with_stdin(&["check", "-"], &d, &big);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("standard input: is more than 4194304 bytes; scenario files are limited to 4194304 bytes"),
        "{e}"
    );
    // A quad-trap scenario from standard input finds its window file in the current folder.
    let qt = std::fs::read_to_string(scenarios().join("quadtrap_fullscale_capture.ron")).unwrap();
    std::fs::create_dir_all(d.join("windows")).unwrap();
    std::fs::copy(
        scenarios().join("windows/capture_table2.window.json"),
        d.join("windows/capture_table2.window.json"),
    )
    .unwrap();
    let o = with_stdin(&["check", "-"], &d, qt.as_bytes());
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_file(d.join("windows/capture_table2.window.json")).unwrap();
    let o = with_stdin(&["check", "-"], &d, qt.as_bytes());
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("windows/capture_table2.window.json") && e.contains("no such file"),
        "{e}"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn csv_to_standard_output_and_atomically_to_a_file() {
    let d = tmp("csv");
    let quick = scenarios().join("capture_quick.ron");
    let o = mxer()
        .arg("run")
        .arg(&quick)
        .args(["--csv", "-", "--format", "json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.starts_with("index,scaling_pct,failed,"),
        "{}",
        &out[..80]
    );
    // an existing file is replaced whole (not truncated in place: a hard link to it keeps
    // the old contents)
    let csv = d.join("s.csv");
    std::fs::write(&csv, "old").unwrap();
    std::fs::hard_link(&csv, d.join("old.csv")).unwrap();
    let o = mxer()
        .arg("run")
        .arg(&quick)
        .arg("--csv")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(d.join("old.csv")).unwrap(), "old");
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 37);
    assert!(partials(&d).is_empty());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn two_writers_of_one_path_never_share_a_temporary_file() {
    use mxer::files::AtomicFile;
    let d = tmp("atomic");
    let out = d.join("w.json");
    let mut a = AtomicFile::create(&out).unwrap();
    let mut b = AtomicFile::create(&out).unwrap();
    assert_ne!(a.temp_path(), b.temp_path());
    let live = mxer::files::live_temporaries();
    assert!(
        live.contains(&a.temp_path().to_path_buf()) && live.contains(&b.temp_path().to_path_buf())
    );
    a.write_all(b"first writer").unwrap();
    b.write_all(b"second writer, longer").unwrap();
    let (ta, tb) = (a.temp_path().to_path_buf(), b.temp_path().to_path_buf());
    b.commit().unwrap();
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        "second writer, longer"
    );
    a.commit().unwrap();
    // each writer's file is whole: the last rename wins, nothing is interleaved
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "first writer");
    assert!(!ta.exists() && !tb.exists());
    // dropped without a commit: the temporary file goes, the target stays
    let c = AtomicFile::create(&out).unwrap();
    let tc = c.temp_path().to_path_buf();
    assert!(tc.exists());
    drop(c);
    assert!(!tc.exists());
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "first writer");
    assert!(!mxer::files::live_temporaries().contains(&tc));
    std::fs::remove_dir_all(&d).ok();
}

#[cfg(feature = "rerun")]
#[test]
fn a_killed_recording_leaves_no_temporary_file() {
    let d = tmp("killed");
    for sig in ["-TERM", "-INT"] {
        let out = d.join("run.rrd");
        let mut child = mxer()
            .arg("record")
            .arg(scenarios().join("capture_quick.ron"))
            .arg("-o")
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // the recording's temporary file exists while the run goes on
        let t0 = Instant::now();
        while partials(&d).is_empty() && t0.elapsed() < Duration::from_secs(20) {
            std::thread::sleep(Duration::from_millis(10));
        }
        assert!(!partials(&d).is_empty(), "no temporary file seen");
        let pid = child.id().to_string();
        assert!(Command::new("kill")
            .args([sig, &pid])
            .status()
            .unwrap()
            .success());
        let status = child.wait().unwrap();
        assert!(!status.success(), "{sig}: {status:?}");
        assert!(partials(&d).is_empty(), "{sig}: {:?}", partials(&d));
        assert!(!out.exists());
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn capture_work_is_limited_up_front_or_during_the_run() {
    let d = tmp("work");
    let quick = std::fs::read_to_string(scenarios().join("capture_quick.ron")).unwrap();
    let table2 = std::fs::read_to_string(scenarios().join("capture_table2.ron")).unwrap();
    let case = |name: &str, text: String, extra: &[&str]| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        let mut c = mxer();
        c.arg("run").arg(&p).args(extra);
        let (o, dt) = run_limited(c, Duration::from_secs(60));
        (o.status.code(), stderr(&o), dt)
    };
    // 100,000 samples of the report campaign: hours, refused without --long-run.
    let (code, e, dt) = case(
        "big.ron",
        table2.replace("samples: 250", "samples: 100000"),
        &[],
    );
    assert_eq!(code, Some(2), "{e}");
    assert!(
        e.contains("estimated at 3.4e12 work units") && e.contains("h of one core"),
        "{e}"
    );
    assert!(e.contains("--long-run") && e.contains("--shard i/"), "{e}");
    assert!(dt < Duration::from_secs(10));
    // dt 1e-9 s: one flight is 1e13 steps; refused before the run with the estimate.
    let (code, e, _) = case("dt.ron", quick.replace("dt_s: 0.5", "dt_s: 1e-9"), &[]);
    assert_eq!(code, Some(2), "{e}");
    assert!(
        e.contains("`model.integrator.dt_s` is 1e-9 s: one flight is 1.1e13 steps"),
        "{e}"
    );
    // RKF45 with rtol 1e-13: stopped at its step budget with a clear message.
    let (code, e, _) = case(
        "rkf.ron",
        quick.replace(
            "integrator: (method: Rk4, dt_s: 0.5)",
            "integrator: (method: Rkf45, dt_s: 0.5, rtol: 1e-13, atol: 1e-13, dt_min_s: 1e-15)",
        ),
        &[],
    );
    assert_eq!(code, Some(1), "{e}");
    assert!(
        e.contains("reached its budget of 200000 steps per flight"),
        "{e}"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// `mxer check` of `text` written to a file in `d`: (exit code, stderr).
fn check_text(d: &Path, name: &str, text: &str) -> (Option<i32>, String) {
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    let o = mxer().arg("check").arg(&p).output().unwrap();
    (o.status.code(), stderr(&o))
}

#[test]
fn messages_say_what_is_wrong() {
    let d = tmp("messages");
    let quick = std::fs::read_to_string(scenarios().join("capture_quick.ron")).unwrap();
    // `nodes: 100.5` said only "Expected comma".
    let (code, e) = check_text(&d, "n.ron", &quick.replace("nodes: 13", "nodes: 100.5"));
    assert_eq!(code, Some(2));
    assert!(
        e.contains(":48:19: field `model.nodes`: wants an integer (a whole number)"),
        "{e}"
    );
    // "`lenght_m`in": the missing space.
    let case6 = std::fs::read_to_string(scenarios().join("case6.ron")).unwrap();
    let (code, e) = check_text(&d, "l.ron", &case6.replace("length_m:", "lenght_m:"));
    assert_eq!(code, Some(2));
    assert!(e.contains("`lenght_m` in `TetherProperties`"), "{e}");
    // `convergence: 100` with 12 samples was cut to 12 without a word.
    let (code, e) = check_text(
        &d,
        "c.ron",
        &quick.replace(
            "convergence: Some((samples: 3))",
            "convergence: Some((samples: 100))",
        ),
    );
    assert_eq!(code, Some(2));
    assert!(
        e.contains("`convergence.samples` is 100, more than the campaign's 12 samples"),
        "{e}"
    );
    // 1e300 printed as 301 digits.
    let (code, e) = check_text(
        &d,
        "big.ron",
        &case6.replace("length_m: 10000.0", "length_m: -1e300"),
    );
    assert_eq!(code, Some(2));
    assert!(e.contains("is -1e300") && e.len() < 2000, "{e}");
    // `samples: 1`: the ellipse tables say why they are empty.
    let one = quick
        .replace("samples: 12,", "samples: 1,")
        .replace("convergence: Some((samples: 3))", "convergence: None");
    std::fs::write(d.join("one.ron"), one).unwrap();
    let o = mxer().arg("run").arg(d.join("one.ron")).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("no ellipse: 1 sample(s) in this window; an ellipse needs at least 3"),
        "{out}"
    );
    // Case 6 (no payload) does not get the rendezvous claim lines.
    let o = mxer()
        .arg("run")
        .arg(scenarios().join("case6.ron"))
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(!out.contains("tip radius − payload radius"), "{out}");
    assert!(
        out.contains("report's rendezvous claims: not shown"),
        "{out}"
    );
    std::fs::remove_dir_all(&d).ok();
}
