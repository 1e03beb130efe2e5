//! The capture-window export: a campaign's windows (samples, both ellipses, the definition,
//! the variance scaling and the campaign hash) as a documented JSON file, which the
//! quad-trap workbench reads for P(capture) (issue 9 "Export"; README "Capture windows").
//!
//! Format `mxer-capture-window`, version 2 (field names carry their units; version 1, the
//! same without the fields marked v2, is still read):
//!
//! ```json
//! { "format": "mxer-capture-window", "version": 2,
//!   "campaign_hash": "9f3c0a1b2c3d4e5f", "scenario_name": "capture_quick",
//!   "frame": "...", "nominal_relative_speed_m_s": 123.25, "tip_acceleration_m_s2": 15.9,
//!   "provenance": { "engine_version": "0.1.0", "scenario_hash": "9f3c0a1b2c3d4e5f",
//!       "start": "uniform strain (report, section C); spin rate held fixed",
//!       "error_model": "Table 1 parameters only" },                            (v2)
//!   "samples_hash": "0123456789abcdef",                                        (v2)
//!   "windows": [ { "definition": "CAP", "variance_scale_pct": 100.0,
//!       "samples": [ {"index": 0, "x_axial_m": 1.2, "y_transverse_m": -0.3, "time_s": 11176.1,
//!                     "vx_axial_m_s": -2.1, "vy_transverse_m_s": 115.9} ],    (v2: v*)
//!       "failed": [ {"index": 7, "reason": "..."} ],
//!       "report_ellipse": {...}, "covariance_ellipse": {...} } ] }
//! ```
//!
//! - The frame (both versions): x along the sample's chord from ballast to tip, y = ẑ × x
//!   in the orbit plane (ẑ the orbit normal). At capture the tip is at its lowest point, x
//!   points down (towards the Earth), so **y points against the direction of flight**: the
//!   facility and the payload move along −y. Version 2 keeps this axis (flipping it would
//!   silently mirror every reader of version 1) and says so in its `frame` text.
//! - `vx_axial_m_s`, `vy_transverse_m_s` (v2): the tip's velocity relative to the payload
//!   at the sample's capture instant, in the same frame (EOP: relative to the ORB payload's
//!   velocity), m/s. A window made by an oscillation carries a velocity error too.
//! - `provenance.scenario_hash` is the campaign hash (`campaign::hash_of` of the unsharded
//!   scenario's JSON form), `engine_version` the crate version that wrote the file;
//!   `start` and `error_model` say which start (`capture::start`) and which error sources
//!   (`capture::sources`) made the samples.
//! - `samples_hash` (v2): 64-bit FNV-1a of every window's samples in file order, each
//!   sample as its index (u64) and x, y, t, vx, vy (f64 bits), little-endian; a reader
//!   recomputes it and refuses a file whose samples were edited.
//!
//! Building the export is pure ([`WindowExport::of`]); reading and writing files is the
//! adapters' part ([`read_window_export`], the CLI's `--window-out`).

use serde::{Deserialize, Serialize};

use super::error::CaptureError;
use super::scenario::CaptureScenario;
use super::window::{CaptureResults, Definition};

pub const FORMAT: &str = "mxer-capture-window";
pub const VERSION: u32 = 2;
/// Versions a reader accepts.
pub const READ_VERSIONS: [u32; 2] = [1, 2];
pub const FRAME: &str = "tip frame of the sample at its capture instant: x along the tether \
chord from ballast to tip (axial), y = z cross x in the orbit plane (transverse); the error is \
the vector from the payload to the tip, m; zero error is the nominal tip at capture; at capture \
x points down, so y points against the direction of flight; v: tip velocity relative to the \
payload, m/s";

/// One sample's error in a window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExportedSample {
    /// Campaign sample index (the sample's random stream).
    pub index: usize,
    pub x_axial_m: f64,
    pub y_transverse_m: f64,
    /// The sample's capture instant, s from the start of the flight.
    pub time_s: f64,
    /// Tip velocity relative to the payload at the capture instant, axial, m/s (v2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vx_axial_m_s: Option<f64>,
    /// The same, transverse, m/s (v2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vy_transverse_m_s: Option<f64>,
}

/// Where an export came from (v2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// The crate version that wrote it.
    pub engine_version: String,
    /// The campaign hash of the scenario (16 hex digits).
    pub scenario_hash: String,
    /// The start state (`StartConfig::label`).
    pub start: String,
    /// The error sources beyond Table 1 (`ErrorSources`), or "Table 1 parameters only".
    pub error_model: String,
}

/// A sample that failed, with its reason (kept, not dropped).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FailedSample {
    pub index: usize,
    pub reason: String,
}

/// The report's ellipse (eqs. 14-18 as rebuilt in `ellipse.rs`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExportedReportEllipse {
    pub centroid_x_m: f64,
    pub centroid_y_m: f64,
    pub theta_deg: f64,
    pub a_m: f64,
    pub b_m: f64,
    pub sigma_a_m: f64,
    pub sigma_b_m: f64,
}

/// The covariance ellipse: mean, standard deviations along its principal axes, the angle
/// of the major axis from x.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExportedCovarianceEllipse {
    pub mean_x_m: f64,
    pub mean_y_m: f64,
    pub theta_deg: f64,
    pub sd_major_m: f64,
    pub sd_minor_m: f64,
}

/// One definition's window at one variance scaling.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExportedWindow {
    /// "EOP", "CAP" or "ORB".
    pub definition: String,
    /// Variance scaling, % of the Table 1 variance (100, 200, 333).
    pub variance_scale_pct: f64,
    /// Index order.
    pub samples: Vec<ExportedSample>,
    pub failed: Vec<FailedSample>,
    pub report_ellipse: Option<ExportedReportEllipse>,
    pub covariance_ellipse: Option<ExportedCovarianceEllipse>,
}

/// The whole export.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindowExport {
    pub format: String,
    pub version: u32,
    /// The campaign hash (`campaign::hash_of` of the unsharded scenario), 16 hex digits.
    pub campaign_hash: String,
    pub scenario_name: String,
    pub frame: String,
    /// |v_tip − v_payload| of the nominal run at capture (ORB payload), m/s.
    pub nominal_relative_speed_m_s: f64,
    /// The nominal tip's acceleration relative to the CM at capture, ω²·|r_tip − r_cm|
    /// with the scenario's spin rate, m/s².
    pub tip_acceleration_m_s2: f64,
    /// v2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<Provenance>,
    /// v2: FNV-1a of the samples (module docs), 16 hex digits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples_hash: Option<String>,
    pub windows: Vec<ExportedWindow>,
}

impl WindowExport {
    /// The export of a finished campaign; `None` without a nominal run or samples.
    pub fn of(sc: &CaptureScenario, r: &CaptureResults) -> Option<WindowExport> {
        let spin_rate_rad_s = sc.system.spin_rate_rad_s;
        let nom = r.nominal.as_ref()?;
        let camp = r.campaign.as_ref()?;
        let at = &nom.at_capture;
        let arm = (0..3)
            .map(|k| (at.tip_r_m[k] - at.cm_r_m[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        let windows = r
            .windows
            .iter()
            .map(|w| {
                let k = Definition::ALL
                    .iter()
                    .position(|d| *d == w.definition)
                    .unwrap_or(0);
                let samples = camp
                    .ok()
                    .filter(|(_, o)| o.scaling_pct == w.scaling_pct)
                    .map(|(i, o)| ExportedSample {
                        index: i,
                        x_axial_m: o.errors[k].x_m,
                        y_transverse_m: o.errors[k].y_m,
                        time_s: o.errors[k].t_s,
                        vx_axial_m_s: Some(o.errors[k].vx_m_s),
                        vy_transverse_m_s: Some(o.errors[k].vy_m_s),
                    })
                    .collect();
                let failed = camp
                    .samples
                    .iter()
                    .filter_map(|s| match &s.outcome {
                        Err(e) if scaling_of(sc, s.index) == Some(w.scaling_pct) => {
                            Some(FailedSample {
                                index: s.index,
                                reason: e.message.clone(),
                            })
                        }
                        _ => None,
                    })
                    .collect();
                ExportedWindow {
                    definition: w.definition.label().to_string(),
                    variance_scale_pct: w.scaling_pct,
                    samples,
                    failed,
                    report_ellipse: w.report.as_ref().map(|e| ExportedReportEllipse {
                        centroid_x_m: e.centroid_m[0],
                        centroid_y_m: e.centroid_m[1],
                        theta_deg: e.theta_deg,
                        a_m: e.a_m,
                        b_m: e.b_m,
                        sigma_a_m: e.sigma_a_m,
                        sigma_b_m: e.sigma_b_m,
                    }),
                    covariance_ellipse: w.covariance.as_ref().map(|e| ExportedCovarianceEllipse {
                        mean_x_m: e.mean_m[0],
                        mean_y_m: e.mean_m[1],
                        theta_deg: e.theta_deg,
                        sd_major_m: e.sd_major_m,
                        sd_minor_m: e.sd_minor_m,
                    }),
                }
            })
            .collect();
        let mut e = WindowExport {
            format: FORMAT.to_string(),
            version: VERSION,
            campaign_hash: format!("{:016x}", camp.hash),
            scenario_name: r.scenario.clone(),
            frame: FRAME.to_string(),
            nominal_relative_speed_m_s: nom.relative_speed_m_s,
            tip_acceleration_m_s2: spin_rate_rad_s * spin_rate_rad_s * arm,
            provenance: Some(Provenance {
                engine_version: env!("CARGO_PKG_VERSION").to_string(),
                scenario_hash: format!("{:016x}", camp.hash),
                start: sc.start.label(),
                error_model: error_model(sc),
            }),
            samples_hash: None,
            windows,
        };
        e.samples_hash = Some(e.hash_of_samples());
        Some(e)
    }

    /// FNV-1a of the samples (module docs), 16 hex digits.
    pub fn hash_of_samples(&self) -> String {
        let mut bytes = Vec::new();
        for w in &self.windows {
            for p in &w.samples {
                bytes.extend_from_slice(&(p.index as u64).to_le_bytes());
                for v in [
                    p.x_axial_m,
                    p.y_transverse_m,
                    p.time_s,
                    p.vx_axial_m_s.unwrap_or(f64::NAN),
                    p.vy_transverse_m_s.unwrap_or(f64::NAN),
                ] {
                    bytes.extend_from_slice(&v.to_bits().to_le_bytes());
                }
            }
        }
        format!("{:016x}", crate::campaign::fnv1a(&bytes))
    }

    /// The window of `definition` ("EOP", "CAP", "ORB", any case) at a variance scaling
    /// (matched to 1e-9 %).
    pub fn window(&self, definition: &str, variance_scale_pct: f64) -> Option<&ExportedWindow> {
        self.windows.iter().find(|w| {
            w.definition.eq_ignore_ascii_case(definition)
                && (w.variance_scale_pct - variance_scale_pct).abs() < 1e-9
        })
    }

    /// The (definition, scaling) pairs present, for error messages.
    pub fn available(&self) -> String {
        self.windows
            .iter()
            .map(|w| format!("{} at {} %", w.definition, w.variance_scale_pct))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The error model of a campaign in words (the export's `provenance.error_model`).
fn error_model(sc: &CaptureScenario) -> String {
    if sc.errors.all_off() {
        "Table 1 parameters only".into()
    } else {
        format!("Table 1 parameters and {:?}", sc.errors)
    }
}

/// Why a version 2 export's samples do not match its `samples_hash`.
#[derive(Debug, thiserror::Error)]
enum SamplesHashError {
    #[error("samples_hash {stated} but the samples hash to {actual}: the samples were changed after export")]
    Changed { stated: String, actual: String },
    #[error("a version 2 export without samples_hash")]
    Missing,
}

/// A version 2 export's samples must hash to its `samples_hash`.
fn check_samples_hash(e: &WindowExport) -> Result<(), SamplesHashError> {
    match (&e.samples_hash, e.version) {
        (Some(h), _) if *h != e.hash_of_samples() => Err(SamplesHashError::Changed {
            stated: h.clone(),
            actual: e.hash_of_samples(),
        }),
        (None, 2) => Err(SamplesHashError::Missing),
        _ => Ok(()),
    }
}

/// The variance scaling of sample `index`: samples are laid out scaling by scaling
/// (`window::run_sample`).
fn scaling_of(sc: &CaptureScenario, index: usize) -> Option<f64> {
    let n = sc.campaign.samples.max(1);
    sc.campaign.variance_scalings_pct.get(index / n).copied()
}

/// Why an export could not be written as JSON.
#[derive(Debug, thiserror::Error)]
#[error("window export: {0}")]
pub struct ExportWriteError(#[from] serde_json::Error);

/// JSON text of an export (pretty, every f64 written so it parses back to the same bits).
pub fn to_json(e: &WindowExport) -> Result<String, ExportWriteError> {
    Ok(serde_json::to_string_pretty(e)?)
}

/// Parse an export's JSON text; `file` names it in errors.
pub fn from_json(text: &str, file: &str) -> Result<WindowExport, CaptureError> {
    let bad = |at, reason: String, hint: &str| CaptureError::File {
        file: file.into(),
        at,
        reason,
        hint: hint.into(),
    };
    let e: WindowExport = serde_json::from_str(text).map_err(|e| {
        bad(
            Some((e.line(), e.column())),
            format!("not a capture-window export: {e}"),
            "write one with `mxer run scenarios/capture_quick.ron --window-out FILE.json`",
        )
    })?;
    if e.format != FORMAT || !READ_VERSIONS.contains(&e.version) {
        return Err(bad(
            None,
            format!(
                "format {:?} version {}, expected {FORMAT:?} version {VERSION} (or 1)",
                e.format, e.version
            ),
            "re-export the window with this build",
        ));
    }
    check_samples_hash(&e)
        .map_err(|r| bad(None, r.to_string(), "re-export the window with this build"))?;
    for w in &e.windows {
        if !["EOP", "CAP", "ORB"].contains(&w.definition.as_str()) {
            return Err(bad(
                None,
                format!(
                    "window definition {:?}: expected one of EOP, CAP, ORB",
                    w.definition
                ),
                "",
            ));
        }
        if let Some(s) = w
            .samples
            .iter()
            .find(|s| !(s.x_axial_m.is_finite() && s.y_transverse_m.is_finite()))
        {
            return Err(bad(
                None,
                format!(
                    "{} window at {} %: sample {} is not finite",
                    w.definition, w.variance_scale_pct, s.index
                ),
                "",
            ));
        }
    }
    super::export_check::export(&e, file)?;
    Ok(e)
}

/// Read an export file.
pub fn read_window_export(path: &std::path::Path) -> Result<WindowExport, CaptureError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| CaptureError::Io {
        path: file.clone(),
        what: "cannot read the window export".into(),
        source,
        hint: "check the path (relative to the scenario file)".into(),
    })?;
    from_json(&text, &file)
}
