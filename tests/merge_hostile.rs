//! Shard and export files as an adversary or an accident writes them (issue 18, items 3, 4
//! and 9): every count bounded by the campaign's own scenario, the checksum, non-finite
//! values, duplicates named by file, the export's own checks, and the partial shard of an
//! interrupted run that `--resume` completes to the same bits as one uninterrupted run.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use mxer::capture::shard::{checksum_of, from_text, merge_files, shard_file, to_text, ShardFile};
use mxer::capture::{study, CaptureResults, CaptureScenario};
use mxer::catalogue::Scenario;
use mxer::monitor::{Monitor, NoMonitor};

fn tiny() -> CaptureScenario {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut s = match mxer::scenario::load(&root.join("scenarios/capture_quick.ron")).unwrap() {
        Scenario::Capture(s) => *s,
        other => panic!("not a capture scenario: {other:?}"),
    };
    s.campaign.samples = 3;
    s.campaign.variance_scalings_pct = vec![100.0, 333.0];
    s.convergence = None;
    s.phase_portraits = false;
    s
}

fn run(s: &CaptureScenario, m: &dyn Monitor) -> CaptureResults {
    mxer::campaign::on_threads(2, || study(s, m, &|_| {}))
}

fn shard(s: &CaptureScenario, i: usize, n: usize) -> ShardFile {
    let mut p = s.clone();
    p.shard = Some(mxer::campaign::Shard { index: i, count: n });
    shard_file(&p, &run(&p, &NoMonitor)).unwrap()
}

/// Parse, edit and write back with a recomputed checksum (what an accident cannot do, and
/// the checks behind the checksum must still catch).
fn edited(f: &ShardFile, edit: impl Fn(&mut ShardFile)) -> String {
    let mut g = f.clone();
    edit(&mut g);
    g.checksum = checksum_of(&g).unwrap();
    to_text(&g).unwrap()
}

fn refused(text: &str, words: &[&str]) {
    let e = from_text(text, "bad.ron").unwrap_err().to_string();
    assert!(e.starts_with("bad.ron"), "{e}");
    for w in words {
        assert!(e.contains(w), "`{w}` not in: {e}");
    }
}

#[test]
fn counts_ranges_and_fields_are_bounded_by_the_campaigns_own_scenario() {
    let s = tiny();
    let f = shard(&s, 0, 2);
    let text = to_text(&f).unwrap();
    assert!(from_text(&text, "ok.ron").is_ok());
    // `total: 1000000000000` made merge allocate 248 TB and abort; now it is refused.
    refused(
        &edited(&f, |g| g.campaign.total = 1_000_000_000_000),
        &["states 1000000000000 samples", "its scenario has 6"],
    );
    // An edited range end.
    refused(
        &edited(&f, |g| g.campaign.range.end += 1),
        &["range 0..4 is not shard 0/2's block 0..3"],
    );
    // A shard that does not exist in the campaign.
    refused(
        &edited(&f, |g| g.shard.count = 1_000_000),
        &["does not exist in a campaign of 6 samples"],
    );
    // A hostile scenario inside the file (more samples than any campaign may have).
    refused(
        &edited(&f, |g| g.scenario.campaign.samples = 1 << 40),
        &["its scenario is not valid", "campaign.samples"],
    );
    // An unknown field, at its line.
    let extra = text.replacen("checksum:", "extra: 1,\n    checksum:", 1);
    refused(&extra, &["not a capture shard file", "extra"]);
    // A sample index outside the campaign is "outside the campaign".
    refused(
        &edited(&f, |g| g.campaign.samples[2].index = 999),
        &["sample 999 is outside the campaign (samples 0..6)"],
    );
}

#[test]
fn changed_values_are_caught_by_the_checksum_and_nonfinite_ones_by_position() {
    let s = tiny();
    let f = shard(&s, 1, 2);
    let text = to_text(&f).unwrap();
    // x_m moved by 1 m, a changed deviation, a relabelled scaling: the checksum.
    let o = f.campaign.samples[1].outcome.as_ref().unwrap();
    for (old, new) in [
        (
            format!("x_m: {:?}", o.errors[2].x_m),
            format!("x_m: {:?}", o.errors[2].x_m + 1.0),
        ),
        (
            format!("{:?}", o.deviations[3]),
            format!("{:?}", o.deviations[3] * 1.01),
        ),
        (
            format!("scaling_pct: {:?}", o.scaling_pct),
            "scaling_pct: 200.0".to_string(),
        ),
    ] {
        assert!(text.contains(&old), "{old}");
        let bad = text.replacen(&old, &new, 1);
        assert_ne!(bad, text);
        refused(&bad, &["checksum", "does not match its samples"]);
    }
    // NaN with a matching checksum: refused, naming the sample, the field and the line.
    let idx = f.campaign.samples[1].index;
    let nan = edited(&f, |g| {
        g.campaign.samples[1].outcome.as_mut().unwrap().errors[2].x_m = f64::NAN
    });
    let at = nan
        .lines()
        .position(|l| l.contains(&format!("index: {idx},")))
        .unwrap()
        + 1;
    refused(
        &nan,
        &[
            &format!("bad.ron:{at}:"),
            &format!("sample {idx}: errors[2].x_m is NaN"),
        ],
    );
    let inf = edited(&f, |g| g.nominal.relative_speed_m_s = f64::INFINITY);
    refused(&inf, &["nominal.relative_speed_m_s is inf"]);
}

#[test]
fn duplicates_name_both_files_and_export_files_are_checked() {
    let s = tiny();
    let a = shard(&s, 0, 2);
    let b = shard(&s, 1, 2);
    let e = merge_files(vec![
        ("a.ron".into(), a.clone()),
        ("b.ron".into(), b.clone()),
        ("b-copy.ron".into(), b.clone()),
    ])
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("appears in more than one shard: b.ron and b-copy.ron"),
        "{e}"
    );
    let merged = merge_files(vec![("a.ron".into(), a), ("b.ron".into(), b)]).unwrap();
    let ex = mxer::capture::export::WindowExport::of(&s, &merged).unwrap();
    let json = mxer::capture::export::to_json(&ex).unwrap();
    assert!(mxer::capture::export::from_json(&json, "w.json").is_ok());
    let bad = |edit: &dyn Fn(&mut mxer::capture::export::WindowExport), words: &str| {
        let mut g = ex.clone();
        edit(&mut g);
        // A v2 export's samples hash would refuse any edit of a sample first: re-hash, so
        // the value checks below are what refuses it.
        if g.samples_hash.is_some() {
            g.samples_hash = Some(g.hash_of_samples());
        }
        let text = mxer::capture::export::to_json(&g).unwrap();
        let e = mxer::capture::export::from_json(&text, "w.json")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("w.json") && e.contains(words), "{e}");
    };
    bad(
        &|g| g.campaign_hash = "zz".into(),
        "is not 16 hexadecimal digits",
    );
    bad(
        &|g| g.tip_acceleration_m_s2 = -9.0,
        "tip_acceleration_m_s2 is -9",
    );
    bad(
        &|g| {
            let w = g.windows[0].clone();
            g.windows.push(w)
        },
        "appears twice",
    );
    bad(
        &|g| {
            let smp = g.windows[1].samples[0].clone();
            g.windows[1].samples.push(smp)
        },
        "appears twice",
    );
}

/// Cancels the campaign once `after` samples have finished.
struct CancelAfter(AtomicUsize, usize);
impl Monitor for CancelAfter {
    fn report(&self, _f: f64, m: &str) {
        if m.ends_with("samples") {
            self.0.fetch_add(1, Ordering::SeqCst);
        }
    }
    fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::SeqCst) >= self.1
    }
}

#[test]
fn an_interrupted_run_resumed_merges_to_the_bits_of_one_uninterrupted_run() {
    // 20 indices: more than one ensemble block (8 lanes at this node count), so a cancel
    // after the first finished block leaves blocks unstarted (a block in flight finishes).
    let mut s = tiny();
    s.campaign.samples = 10;
    let total = s.total_samples();
    let whole = run(&s, &NoMonitor);
    // Interrupted after 2 finished samples: a partial shard listing what finished.
    let part = run(&s, &CancelAfter(AtomicUsize::new(0), 2));
    let c = part.campaign.as_ref().unwrap();
    assert!(
        !c.complete && (2..total).contains(&c.samples.len()),
        "{}",
        c.samples.len()
    );
    let p = shard_file(&s, &part).unwrap();
    let listed = p.indices.clone().unwrap();
    assert_eq!(
        listed,
        c.samples.iter().map(|x| x.index).collect::<Vec<_>>()
    );
    let p = from_text(&to_text(&p).unwrap(), "partial.ron").unwrap();
    // Alone it leaves a gap.
    let e = merge_files(vec![("partial.ron".into(), p.clone())])
        .unwrap_err()
        .to_string();
    assert!(e.contains("in no shard result"), "{e}");
    // --resume: only the missing indices run.
    let mut rs = s.clone();
    rs.done = listed.clone();
    let rest = run(&rs, &NoMonitor);
    let r = shard_file(&rs, &rest).unwrap();
    let ri = r.indices.clone().unwrap();
    assert_eq!(ri.len() + listed.len(), total);
    assert!(ri.iter().all(|i| !listed.contains(i)));
    let r = from_text(&to_text(&r).unwrap(), "rest.ron").unwrap();
    let merged = merge_files(vec![
        ("rest.ron".into(), r),
        ("partial.ron".into(), p.clone()),
    ])
    .unwrap();
    assert_eq!(
        merged, whole,
        "partial + resumed = one uninterrupted run, bit for bit"
    );
    // A partial shard beside the full range shard: an overlap, refused with both names.
    let full = shard_file(&s, &whole).unwrap();
    let e = merge_files(vec![("full.ron".into(), full), ("partial.ron".into(), p)])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("more than one shard: full.ron and partial.ron"),
        "{e}"
    );
}

#[test]
fn shipped_campaigns_fit_the_work_limit_and_the_report_scale_does_not() {
    use mxer::capture::budget;
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if !p
            .file_name()
            .unwrap()
            .to_string_lossy()
            .starts_with("capture")
        {
            continue;
        }
        let Ok(Scenario::Capture(s)) = mxer::scenario::load(&p) else {
            continue;
        };
        budget::check_flight(&s).unwrap();
        let e = budget::estimate(&s, s.total_samples()).unwrap();
        assert!(
            e.units < budget::CONFIRM_UNITS,
            "{}: {}",
            p.display(),
            e.text()
        );
        n += 1;
    }
    assert!(n >= 3, "{n} capture scenarios");
    // The report campaign at 100,000 samples per scaling: steps x nodes x flights, counted
    // independently: ceil((T + pi/omega) / dt) steps of 100 nodes, 300,000 samples + extras.
    let mut s = match mxer::scenario::load(&dir.join("capture_table2.ron")).unwrap() {
        Scenario::Capture(s) => *s,
        _ => unreachable!(),
    };
    s.campaign.samples = 100_000;
    let (tc, w) = mxer::capture::window::timing(&s).unwrap();
    let steps = ((tc + w) / s.model.integrator.dt_s).ceil();
    let e = budget::estimate(&s, s.total_samples()).unwrap();
    assert_eq!(e.steps_per_flight, Some(steps));
    assert!(
        e.flights > 300_000.0 && e.flights < 300_100.0,
        "{}",
        e.flights
    );
    assert!((e.units / (steps * 100.0 * e.flights) - 1.0).abs() < 1e-12);
    let hours = e.core_seconds() / 3600.0;
    assert!(
        hours > 10.0 && e.units > budget::CONFIRM_UNITS,
        "{}",
        e.text()
    );
}
