//! Tether runs as rerun entities, streamed sample by sample so memory does not grow:
//! the tether as a line strip with its nodes (coloured by tension) in ECI and in the
//! CM-relative frame, the Earth as a sphere, the CM orbit track, the end bodies, and every
//! diagnostic as a scalar series, one view per quantity or unit (a 6.8e6 m CM radius in the
//! same view as a 1e-3 strain would flatten the strain to zero). Simulated time is the
//! `sim_time` timeline; every time-series view opens on the whole run.

use super::layout::{Node, View};
use super::Recorder;
use super::{Record, RecordError, RecordSummary, Recording, RecordingFile};
use crate::tether::Sample;
use crate::tether::SeriesRow;
use crate::tether::{TetherBench, TetherResults, TetherScenario};
use std::path::Path;

/// At most this many time points are logged; samples in between are skipped.
pub const MAX_TIME_POINTS: usize = 2000;

/// The diagnostics: (view entity, series entity, series label). One view per quantity or
/// unit; the label carries the unit.
const DIAGNOSTICS: [(&str, &str, &str); 9] = [
    ("length", "stretched_length_m", "stretched length [m]"),
    ("strain", "mean_strain", "mean strain [-]"),
    ("strain", "max_strain", "max strain [-]"),
    ("transverse", "transverse_mid_m", "mid node [m]"),
    ("transverse", "transverse_quarter_m", "quarter node [m]"),
    ("energy", "energy_change_j", "E − E0 [J]"),
    (
        "angular_momentum",
        "angular_momentum_drift_rel",
        "|H − H0| / |H0| [1e-12]",
    ),
    ("orbit", "cm_radius_m", "CM radius [m]"),
    ("tension", "max_tension_n", "max tension [N]"),
];

/// The angular-momentum drift is logged in units of 1e-12 (see its view's title).
const DRIFT_UNIT: f64 = 1e12;

/// The layout: the two 3D views on the left, the diagnostics in a grid on the right.
pub fn layout() -> Node {
    let ts = |title: &str, group: &str| -> Node {
        View::time_series(title, &format!("/diagnostics/{group}")).into()
    };
    Node::horizontal([
        Node::vertical([
            View::spatial3d("tether about its CM (m)", "/tether/cm").into(),
            View::spatial3d("ECI: Earth, CM orbit, tether (m)", "/")
                .with_contents(["+ /earth", "+ /orbit/**", "+ /tether/eci/**"])
                .into(),
        ])
        .with_shares([3.0, 2.0]),
        Node::grid([
            ts("stretched length (m)", "length"),
            ts("strain: mean and max (-)", "strain"),
            ts("transverse displacement (m)", "transverse"),
            ts("energy change E − E0 (J)", "energy"),
            // In units of 1e-12: the viewer prints small values in full
            // ("0.000 000 000 01"), which eats the plot.
            ts(
                "angular-momentum drift |ΔH|/|H0| (×1e-12)",
                "angular_momentum",
            ),
            ts("CM distance from Earth centre (m)", "orbit"),
            ts("largest tension (N)", "tension"),
        ]),
    ])
    .with_shares([1.0, 1.2])
}

/// Blue (slack/low) → red (high) by tension fraction in [0, 1].
fn tension_colour(f: f64) -> rerun::Color {
    let f = f.clamp(0.0, 1.0);
    let r = (255.0 * f) as u8;
    let b = (255.0 * (1.0 - f)) as u8;
    rerun::Color::from_rgb(r, 64, b)
}

fn v3(p: &[f64; 3]) -> [f32; 3] {
    [p[0] as f32, p[1] as f32, p[2] as f32]
}

/// Streams samples into a [`Recorder`].
pub struct TetherLog {
    every: usize,
    seen: usize,
    first: Option<Sample>,
    track: Vec<[f32; 3]>,
    pub time_points: usize,
}

impl TetherLog {
    /// `expected_samples`: how many samples the run will emit (duration / interval + 1).
    pub fn new(r: &mut Recorder, expected_samples: usize) -> Result<TetherLog, super::LogError> {
        r.log_static(
            "earth",
            &rerun::Ellipsoids3D::from_radii([crate::tether::EARTH_RADIUS_M as f32])
                .with_colors([rerun::Color::from_rgb(40, 90, 160)])
                .with_fill_mode(rerun::FillMode::Solid),
        )?;
        for (group, name, label) in DIAGNOSTICS {
            r.log_static(
                &format!("diagnostics/{group}/{name}"),
                &rerun::SeriesLines::new().with_names([label]),
            )?;
        }
        // The static rows go out in their own chunks (see `Recorder::flush`).
        r.flush();
        Ok(TetherLog {
            every: expected_samples.div_ceil(MAX_TIME_POINTS).max(1),
            seen: 0,
            first: None,
            track: Vec::new(),
            time_points: 0,
        })
    }

    pub fn sample(&mut self, r: &mut Recorder, s: &Sample) -> Result<(), super::LogError> {
        let k = self.seen;
        self.seen += 1;
        let first = self.first.get_or_insert_with(|| s.clone()).clone();
        self.track.push(v3(&s.diagnostics.cm_position_m));
        if !k.is_multiple_of(self.every) {
            return Ok(());
        }
        self.time_points += 1;
        r.rec.set_duration_secs("sim_time", s.t_s);
        let tmax = s
            .tension_n
            .iter()
            .copied()
            .fold(0.0_f64, f64::max)
            .max(1e-12);
        // Tension per segment (or per node): one strip per segment so each gets its colour.
        let seg_colour = |i: usize| {
            let t = if s.tension_location == crate::tether::TensionLocation::Segments {
                s.tension_n[i]
            } else {
                0.5 * (s.tension_n.get(i).copied().unwrap_or(0.0)
                    + s.tension_n.get(i + 1).copied().unwrap_or(0.0))
            };
            tension_colour(t / tmax)
        };
        for (frame, pts) in [("eci", &s.positions_eci_m), ("cm", &s.positions_cm_m)] {
            let p: Vec<[f32; 3]> = pts.iter().map(v3).collect();
            let strips: Vec<Vec<[f32; 3]>> = p.windows(2).map(|w| w.to_vec()).collect();
            let colours: Vec<rerun::Color> = (0..strips.len()).map(seg_colour).collect();
            r.log(
                &format!("tether/{frame}/line"),
                &rerun::LineStrips3D::new(strips).with_colors(colours),
            )?;
            r.log(
                &format!("tether/{frame}/nodes"),
                &rerun::Points3D::new(p.iter().copied()),
            )?;
            if let (Some(a), Some(b)) = (p.first(), p.last()) {
                r.log(
                    &format!("tether/{frame}/end_bodies"),
                    &rerun::Points3D::new([*a, *b]).with_colors([
                        rerun::Color::from_rgb(250, 200, 40),
                        rerun::Color::from_rgb(40, 220, 120),
                    ]),
                )?;
            }
        }
        r.log(
            "tether/eci/cm",
            &rerun::Points3D::new([v3(&s.diagnostics.cm_position_m)]),
        )?;
        let row = SeriesRow::from_sample(s, &first);
        let values = [
            row.stretched_length_m,
            row.mean_strain,
            row.max_strain,
            row.transverse_mid_m,
            row.transverse_quarter_m,
            row.energy_change_j,
            row.angular_momentum_drift_rel * DRIFT_UNIT,
            row.cm_radius_m,
            tmax,
        ];
        for ((group, name, _), v) in DIAGNOSTICS.iter().zip(values) {
            r.log(
                &format!("diagnostics/{group}/{name}"),
                &rerun::Scalars::single(v),
            )?;
        }
        Ok(())
    }

    /// Log the whole CM track once, as static data (a growing strip per sample would cost
    /// O(n²)).
    pub fn finish(&mut self, r: &mut Recorder) -> Result<(), super::LogError> {
        r.rec.reset_time();
        if self.track.len() > 1 {
            let step = self.track.len().div_ceil(5000).max(1);
            let pts: Vec<[f32; 3]> = self.track.iter().step_by(step).copied().collect();
            r.log_static("orbit/track", &rerun::LineStrips3D::new([pts]))?;
        }
        Ok(())
    }
}

/// A tether recording that is fed while the run goes (TUI record toggle, `mxer record`).
pub struct TetherRecording {
    file: RecordingFile,
    log: TetherLog,
    failed: Option<String>,
}

impl TetherRecording {
    pub fn create(out: &Path, s: &crate::tether::TetherScenario) -> Result<Self, RecordError> {
        let mut file = RecordingFile::create(out, &s.name, layout())?;
        let expected = (s.duration_s / s.sample_interval_s).ceil().max(0.0) as usize + 1;
        match TetherLog::new(&mut file.recorder, expected) {
            Ok(log) => Ok(TetherRecording {
                file,
                log,
                failed: None,
            }),
            Err(e) => Err(file.abandon(e.to_string())),
        }
    }

    /// Log one sample (errors are kept and reported by `finish`).
    pub fn sample(&mut self, s: &crate::tether::Sample) {
        if self.failed.is_none() {
            if let Err(e) = self.log.sample(&mut self.file.recorder, s) {
                self.failed = Some(e.to_string());
            }
        }
    }

    pub fn finish(mut self) -> Result<RecordSummary, RecordError> {
        if let Some(e) = self.failed.take() {
            return Err(self.file.abandon(format!("logging failed: {e}")));
        }
        match self.log.finish(&mut self.file.recorder) {
            Ok(()) => self.file.finish(),
            Err(e) => Err(self.file.abandon(format!("logging failed: {e}"))),
        }
    }
}

impl Recording<TetherBench> for TetherRecording {
    fn live(&mut self, s: &crate::tether::Sample) {
        self.sample(s);
    }
    fn finish(self: Box<Self>, _r: &TetherResults) -> Result<RecordSummary, RecordError> {
        TetherRecording::finish(*self)
    }
}

impl Record for TetherBench {
    fn recording(s: &TetherScenario, out: &Path) -> Result<Box<dyn Recording<Self>>, RecordError> {
        Ok(Box::new(TetherRecording::create(
            out,
            &crate::tether::base_run(s),
        )?))
    }
}
