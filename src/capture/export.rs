//! The capture-window export: a campaign's windows (samples, both ellipses, the definition,
//! the variance scaling and the campaign hash) as a documented JSON file, which the
//! quad-trap workbench reads for P(capture) (issue 9 "Export"; README "Capture windows").
//!
//! Format `mxer-capture-window`, version 1 (field names carry their units):
//!
//! ```json
//! { "format": "mxer-capture-window", "version": 1,
//!   "campaign_hash": "9f3c0a1b2c3d4e5f", "scenario_name": "capture_quick",
//!   "frame": "...", "nominal_relative_speed_m_s": 123.25, "tip_acceleration_m_s2": 15.9,
//!   "windows": [ { "definition": "CAP", "variance_scale_pct": 100.0,
//!       "samples": [ {"index": 0, "x_axial_m": 1.2, "y_transverse_m": -0.3, "time_s": 11176.1} ],
//!       "failed": [ {"index": 7, "reason": "..."} ],
//!       "report_ellipse": {...}, "covariance_ellipse": {...} } ] }
//! ```
//!
//! Building the export is pure ([`WindowExport::of`]); reading and writing files is the
//! adapters' part ([`read_window_export`], the CLI's `--window-out`).

use serde::{Deserialize, Serialize};

use super::error::CaptureError;
use super::scenario::CaptureScenario;
use super::window::{CaptureResults, Definition};

pub const FORMAT: &str = "mxer-capture-window";
pub const VERSION: u32 = 1;
pub const FRAME: &str = "tip frame of the sample at its capture instant: x along the tether \
chord from ballast to tip (axial), y = z cross x in the orbit plane (transverse); the error is \
the vector from the payload to the tip, m; zero error is the nominal tip at capture";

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
        Some(WindowExport {
            format: FORMAT.to_string(),
            version: VERSION,
            campaign_hash: format!("{:016x}", camp.hash),
            scenario_name: r.scenario.clone(),
            frame: FRAME.to_string(),
            nominal_relative_speed_m_s: nom.relative_speed_m_s,
            tip_acceleration_m_s2: spin_rate_rad_s * spin_rate_rad_s * arm,
            windows,
        })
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
    if e.format != FORMAT || e.version != VERSION {
        return Err(bad(
            None,
            format!(
                "format {:?} version {}, expected {FORMAT:?} version {VERSION}",
                e.format, e.version
            ),
            "re-export the window with this build",
        ));
    }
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
