//! The side files a quad-trap scenario names, read by the scenario loader (not by the engine):
//! the capture-window workbench's export of a capture study's window.

use super::{QuadTrapScenario, ResolvedExport, Study, WindowSource};
use crate::quadtrap::error::QuadTrapError;

/// The hint of a window-export error that brings none of its own.
pub const WINDOW_EXPORT_HINT: &str = "the path is relative to the scenario file; write an export \
                                      with `mxer run scenarios/capture_quick.ron --window-out F.json`";

/// Read the window export a capture study names (if it names one), relative to `dir` (the
/// scenario file's directory), and put its samples into the scenario. Errors:
/// [`QuadTrapError::Invalid`] with the field path (`study.window.file` etc.), what is wrong
/// and what is available, and a hint. Called by the scenario loader, not by the engine.
pub fn resolve_window_export(
    s: &mut QuadTrapScenario,
    dir: &std::path::Path,
) -> Result<(), QuadTrapError> {
    let Study::Capture(k) = &mut s.study else {
        return Ok(());
    };
    for (field, w) in [
        ("study.window", Some(&mut k.window)),
        ("study.compare_with", k.compare_with.as_mut()),
    ] {
        let Some(WindowSource::Export {
            file,
            definition,
            variance_scale_pct,
            resolved,
        }) = w
        else {
            continue;
        };
        let invalid = |path: String, reason: String, hint: &str| QuadTrapError::Invalid {
            path,
            reason,
            hint: if hint.is_empty() {
                WINDOW_EXPORT_HINT.into()
            } else {
                hint.into()
            },
        };
        let path = dir.join(&*file);
        // Through the capped reader: a FIFO or a device is refused, not read forever.
        let text = crate::files::read_text(&path, crate::files::DATA_CAP_BYTES, "window exports")
            .map_err(|e| {
            let problem = e.problem();
            let why = problem
                .strip_prefix(&format!("{}: ", path.display()))
                .unwrap_or(&problem);
            let problem = format!("{}: cannot read the window export ({why})", path.display());
            match e {
                crate::files::FileError::Missing { .. } => {
                    invalid(format!("{field}.file"), problem, "")
                }
                _ => invalid(format!("{field}.file"), problem, &e.hint()),
            }
        })?;
        let e = crate::capture::export::from_json(&text, &path.display().to_string())
            .map_err(|e| invalid(format!("{field}.file"), e.problem(), e.hint()))?;
        let win = e.window(definition, *variance_scale_pct).ok_or_else(|| {
            let def_ok = e.windows.iter().any(|w| &w.definition == definition);
            invalid(
                format!(
                    "{field}.{}",
                    if def_ok {
                        "variance_scale_pct"
                    } else {
                        "definition"
                    }
                ),
                format!(
                    "{}: no {definition} window at {variance_scale_pct} % (the file has: {})",
                    path.display(),
                    e.available()
                ),
                "",
            )
        })?;
        if win.samples.is_empty() {
            return Err(invalid(
                format!("{field}.definition"),
                format!(
                    "{}: the {definition} window at {variance_scale_pct} % has no samples ({} \
                     failed)",
                    path.display(),
                    win.failed.len()
                ),
                "",
            ));
        }
        *resolved = Some(ResolvedExport {
            scenario_name: e.scenario_name.clone(),
            campaign_hash: e.campaign_hash.clone(),
            points: win
                .samples
                .iter()
                .map(|p| (p.x_axial_m, p.y_transverse_m))
                .collect(),
            failed: win.failed.len(),
            tip_acceleration_m_s2: e.tip_acceleration_m_s2,
            nominal_relative_speed_m_s: e.nominal_relative_speed_m_s,
        });
    }
    Ok(())
}
