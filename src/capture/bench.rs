//! The capture-window engine on the seam (glue only: the engine is [`super::study`]).

use super::{CaptureResults, CaptureScenario, SampleOutcome};
use crate::campaign::Sample;
use crate::engine::Engine;
use crate::monitor::Monitor;

/// The Monte Carlo capture-window workbench (report section C).
pub struct CaptureBench;

/// A finished sample, as it finishes (completion order).
pub type CaptureLive = Sample<SampleOutcome>;

impl Engine for CaptureBench {
    const TITLE: &'static str = "Capture";
    const SECTION: &'static str = "C, A 1.2";
    const SUMMARY: &'static str = "Monte Carlo capture windows (EOP/CAP/ORB on the tether \
        engine, report and covariance error ellipses, variance scaling, shards)";
    type Scenario = CaptureScenario;
    type Results = CaptureResults;
    type Live = CaptureLive;

    fn name(s: &CaptureScenario) -> &str {
        &s.name
    }
    fn description(s: &CaptureScenario) -> &str {
        &s.description
    }
    fn run(
        s: &CaptureScenario,
        monitor: &dyn Monitor,
        live: &mut dyn FnMut(&CaptureLive),
    ) -> CaptureResults {
        run_streaming(s, monitor, live)
    }
    fn failed_checks(r: &CaptureResults) -> Vec<String> {
        r.error.iter().cloned().collect()
    }
    fn cancelled(r: &CaptureResults) -> bool {
        r.campaign.as_ref().is_some_and(|c| !c.complete)
    }
}

/// Run the study with the finished samples streamed to `live` on the calling thread (the
/// campaign runs on a scoped thread, in rayon's global pool).
pub fn run_streaming(
    s: &CaptureScenario,
    monitor: &dyn Monitor,
    live: &mut dyn FnMut(&CaptureLive),
) -> CaptureResults {
    let (tx, rx) = std::sync::mpsc::channel::<CaptureLive>();
    std::thread::scope(|scope| {
        let h = scope.spawn(move || {
            let tx = tx;
            super::study(s, monitor, &|smp| {
                let _ = tx.send(smp.clone());
            })
        });
        for m in rx {
            live(&m);
        }
        h.join().unwrap_or_else(|_| CaptureResults {
            scenario: s.name.clone(),
            table2: None,
            nominal: None,
            campaign: None,
            windows: Vec::new(),
            convergence: None,
            portraits: Vec::new(),
            kinematics: None,
            tip_paths: Vec::new(),
            warnings: Vec::new(),
            kernel: None,
            error: Some("the campaign thread panicked".into()),
        })
    })
}
