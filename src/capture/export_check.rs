//! Checks on the files the capture workbench reads back (issue 18, items 3 and 4): shard
//! files (`mxer merge`, `--resume`) and window exports (the quad trap's P(capture) input).
//! Every count a file states is bounded by the campaign's own scenario, every value must be
//! finite, and what must be unique is. A failed check names the file and the place (the
//! sample, the window, the field; the line where it can be found).

use super::error::CaptureError;
use super::export::WindowExport;
use super::shard::{checksum_of, ShardFile};
use super::window::{SampleOutcome, TipError};
use crate::campaign;
use crate::validate::{Checker, Validate};

fn bad(file: &str, at: Option<(usize, usize)>, reason: String, hint: &str) -> CaptureError {
    CaptureError::File {
        file: file.into(),
        at,
        reason,
        hint: hint.into(),
    }
}

/// The line and column of the first occurrence of `needle` in `text`.
fn find(text: &str, needle: &str) -> Option<(usize, usize)> {
    let i = text.find(needle)?;
    let before = &text[..i];
    let line = before.matches('\n').count() + 1;
    let col = i - before.rfind('\n').map_or(0, |j| j + 1) + 1;
    Some((line, col))
}

const EDITED: &str = "the file was edited or damaged; re-run that shard (`mxer run CAMPAIGN \
                      --shard i/N --shard-out FILE`)";

/// A shard file against itself and its own scenario.
pub fn shard(f: &ShardFile, text: &str, file: &str) -> Result<(), CaptureError> {
    let want = checksum_of(f)?;
    if f.checksum != want {
        return Err(bad(
            file,
            find(text, "checksum:"),
            format!(
                "checksum {} does not match its samples ({want})",
                f.checksum
            ),
            EDITED,
        ));
    }
    let mut c = Checker::new();
    f.scenario.validate(&mut c);
    if let Some(v) = c.violations.first() {
        return Err(bad(
            file,
            None,
            format!("its scenario is not valid: {v}"),
            EDITED,
        ));
    }
    let camp = &f.campaign;
    let hash = campaign::hash_of(&f.scenario)?;
    if camp.hash != hash {
        return Err(bad(
            file,
            find(text, "hash:"),
            format!(
                "campaign hash {:016x} is not its scenario's ({hash:016x})",
                camp.hash
            ),
            EDITED,
        ));
    }
    let total = f.scenario.total_samples();
    if camp.total != total || camp.seed != f.scenario.campaign.seed {
        return Err(bad(
            file,
            find(text, "total:"),
            format!(
                "states {} samples with seed {}; its scenario has {total} with seed {}",
                camp.total, camp.seed, f.scenario.campaign.seed
            ),
            EDITED,
        ));
    }
    let sh = f.shard;
    if sh.count == 0 || sh.index >= sh.count || sh.count > total.max(1) {
        return Err(bad(
            file,
            find(text, "shard:"),
            format!("shard {sh} does not exist in a campaign of {total} samples"),
            EDITED,
        ));
    }
    if camp.range != sh.range(total) {
        return Err(bad(
            file,
            find(text, "range:"),
            format!(
                "range {}..{} is not shard {sh}'s block {:?} of {total} samples",
                camp.range.start,
                camp.range.end,
                sh.range(total)
            ),
            EDITED,
        ));
    }
    sample_indices(f, text, file)?;
    shard_values(f, text, file)
}

/// The samples' indices: ascending, inside the block, and all of it (a range shard) or
/// exactly the listed ones (a partial shard).
fn sample_indices(f: &ShardFile, text: &str, file: &str) -> Result<(), CaptureError> {
    let camp = &f.campaign;
    let mut prev: Option<usize> = None;
    for s in &camp.samples {
        if s.index >= camp.total {
            return Err(bad(
                file,
                find(text, &format!("index: {},", s.index)),
                format!(
                    "sample {} is outside the campaign (samples 0..{})",
                    s.index, camp.total
                ),
                EDITED,
            ));
        }
        if !camp.range.contains(&s.index) || prev.is_some_and(|p| p >= s.index) {
            return Err(bad(
                file,
                find(text, &format!("index: {},", s.index)),
                format!(
                    "sample {} is out of order or outside the shard's block {}..{}",
                    s.index, camp.range.start, camp.range.end
                ),
                EDITED,
            ));
        }
        prev = Some(s.index);
    }
    match &f.indices {
        None if !(camp.complete && camp.samples.len() == camp.range.len()) => Err(bad(
            file,
            None,
            format!(
                "holds {} of its block's {} samples but lists no indices",
                camp.samples.len(),
                camp.range.len()
            ),
            EDITED,
        )),
        Some(list)
            if !list
                .iter()
                .copied()
                .eq(camp.samples.iter().map(|s| s.index)) =>
        {
            Err(bad(
                file,
                find(text, "indices:"),
                "its index list is not the indices of the samples it holds".into(),
                EDITED,
            ))
        }
        _ => Ok(()),
    }
}

fn tip_values(e: &TipError) -> [(&'static str, f64); 6] {
    [
        ("t_s", e.t_s),
        ("x_m", e.x_m),
        ("y_m", e.y_m),
        ("distance_m", e.distance_m),
        ("vx_m_s", e.vx_m_s),
        ("vy_m_s", e.vy_m_s),
    ]
}

/// The first non-finite value of a sample, as (field, value).
fn sample_nonfinite(o: &SampleOutcome) -> Option<(String, f64)> {
    if !o.scaling_pct.is_finite() {
        return Some(("scaling_pct".into(), o.scaling_pct));
    }
    if let Some((k, v)) = o
        .deviations
        .iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite())
    {
        return Some((format!("deviations[{k}]"), *v));
    }
    for (k, e) in o.errors.iter().enumerate() {
        if let Some((n, v)) = tip_values(e).into_iter().find(|(_, v)| !v.is_finite()) {
            return Some((format!("errors[{k}].{n}"), v));
        }
    }
    None
}

/// Every value of a shard's nominal run and samples is finite (a NaN would pass into the
/// windows and the export as `null`).
pub fn shard_values(f: &ShardFile, text: &str, file: &str) -> Result<(), CaptureError> {
    let n = &f.nominal;
    let a = &n.at_capture;
    let nominal: Vec<(String, f64)> = [
        ("t_capture_s", n.t_capture_s),
        ("half_window_s", n.half_window_s),
        ("phase_rad", n.phase_rad),
        ("phase_residual_rad", n.phase_residual_rad),
        ("payload_radius_m", n.payload_radius_m),
        ("payload_speed_m_s", n.payload_speed_m_s),
        ("relative_speed_m_s", n.relative_speed_m_s),
        ("at_capture.t_s", a.t_s),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .chain(
        [
            ("at_capture.tip_r_m", a.tip_r_m),
            ("at_capture.tip_v_m_s", a.tip_v_m_s),
            ("at_capture.ballast_r_m", a.ballast_r_m),
            ("at_capture.cm_r_m", a.cm_r_m),
        ]
        .into_iter()
        .flat_map(|(k, v)| (0..3).map(move |i| (format!("{k}[{i}]"), v[i]))),
    )
    .chain((0..2).map(|i| {
        (
            format!("relative_velocity_tip_frame_m_s[{i}]"),
            n.relative_velocity_tip_frame_m_s[i],
        )
    }))
    .chain((0..3).map(|i| (format!("errors_m[{i}]"), n.errors_m[i])))
    .collect();
    if let Some((k, v)) = nominal.iter().find(|(_, v)| !v.is_finite()) {
        return Err(bad(
            file,
            find(text, "nominal:"),
            format!("nominal.{k} is {v}; every value of a shard must be finite"),
            EDITED,
        ));
    }
    for s in &f.campaign.samples {
        if let Some((k, v)) = s.outcome.as_ref().ok().and_then(sample_nonfinite) {
            return Err(bad(
                file,
                find(text, &format!("index: {},", s.index)),
                format!(
                    "sample {}: {k} is {v}; every value of a shard must be finite",
                    s.index
                ),
                EDITED,
            ));
        }
    }
    Ok(())
}

/// A window export's values (called by `export::from_json` after its own checks): the
/// campaign hash is 16 hex digits, the tip acceleration and the relative speed are finite
/// and not negative, each (definition, scaling) window appears once, each sample index
/// once per window, and every number is finite.
pub fn export(e: &WindowExport, file: &str) -> Result<(), CaptureError> {
    let fail = |reason: String| {
        bad(
            file,
            None,
            reason,
            "re-export the window (`mxer run CAMPAIGN --window-out FILE`, or `mxer merge ... \
             --window-out FILE`)",
        )
    };
    if e.campaign_hash.len() != 16 || !e.campaign_hash.chars().all(|c| c.is_ascii_hexdigit()) {
        return Err(fail(format!(
            "campaign_hash {:?} is not 16 hexadecimal digits",
            e.campaign_hash
        )));
    }
    for (k, v) in [
        ("tip_acceleration_m_s2", e.tip_acceleration_m_s2),
        ("nominal_relative_speed_m_s", e.nominal_relative_speed_m_s),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(fail(format!("{k} is {v}; expected a finite value >= 0")));
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    for (wi, w) in e.windows.iter().enumerate() {
        let at = format!(
            "windows[{wi}] ({} at {} %)",
            w.definition, w.variance_scale_pct
        );
        if !w.variance_scale_pct.is_finite()
            || !seen.insert((w.definition.clone(), w.variance_scale_pct.to_bits()))
        {
            return Err(fail(format!(
                "{at}: appears twice, or its scaling is not finite"
            )));
        }
        let mut idx = std::collections::BTreeSet::new();
        let indices = w
            .samples
            .iter()
            .map(|s| s.index)
            .chain(w.failed.iter().map(|s| s.index));
        for i in indices {
            if !idx.insert(i) {
                return Err(fail(format!("{at}: sample {i} appears twice")));
            }
        }
        for (si, s) in w.samples.iter().enumerate() {
            if !(s.x_axial_m.is_finite() && s.y_transverse_m.is_finite() && s.time_s.is_finite()) {
                return Err(fail(format!(
                    "{at}.samples[{si}] (sample {}): a value is not finite",
                    s.index
                )));
            }
        }
        let ellipses = w
            .report_ellipse
            .iter()
            .flat_map(|r| {
                [
                    r.centroid_x_m,
                    r.centroid_y_m,
                    r.theta_deg,
                    r.a_m,
                    r.b_m,
                    r.sigma_a_m,
                    r.sigma_b_m,
                ]
            })
            .chain(w.covariance_ellipse.iter().flat_map(|c| {
                [
                    c.mean_x_m,
                    c.mean_y_m,
                    c.theta_deg,
                    c.sd_major_m,
                    c.sd_minor_m,
                ]
            }));
        if ellipses.into_iter().any(|v| !v.is_finite()) {
            return Err(fail(format!("{at}: an ellipse value is not finite")));
        }
    }
    Ok(())
}
