//! Shard result files (`mxer run CAMPAIGN --shard i/N --shard-out FILE`) and their merge
//! (`mxer merge FILES...`).
//!
//! A shard file is RON (`CaptureShard(...)`): the unsharded scenario, the shard, the
//! nominal run and the shard's samples. RON, not JSON: Rust's float formatting and parsing
//! round-trip every f64 exactly, so a merge gives the unsharded campaign bit for bit
//! (serde_json's default float parser is only best-effort to the last bit).
//! [`merge_files`] checks that every part belongs to one campaign (the hash of the
//! unsharded scenario, seed and size, the same nominal run) and that every index appears
//! exactly once ([`crate::campaign::merge`]).

use serde::{Deserialize, Serialize};

use super::error::CaptureError;
use super::window::{finish, table2, CaptureResults, Nominal, SampleOutcome};
use super::CaptureScenario;
use crate::campaign::{self, Campaign, Shard};

/// The format tag of a shard file.
pub const SHARD_FORMAT: &str = "mxer-capture-shard-1";

/// One shard's results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "CaptureShard")]
pub struct ShardFile {
    pub format: String,
    /// The scenario without its shard.
    pub scenario: CaptureScenario,
    pub shard: Shard,
    pub nominal: Nominal,
    pub campaign: Campaign<SampleOutcome>,
}

/// The shard file of a run's results (`None` when the run has no campaign).
pub fn shard_file(s: &CaptureScenario, r: &CaptureResults) -> Option<ShardFile> {
    Some(ShardFile {
        format: SHARD_FORMAT.into(),
        scenario: s.unsharded(),
        shard: s.shard.unwrap_or(Shard::ALL),
        nominal: r.nominal.clone()?,
        campaign: r.campaign.clone()?,
    })
}

/// Why a shard file could not be written as text.
#[derive(Debug, thiserror::Error)]
#[error("cannot write the shard file: {0}")]
pub struct ShardWriteError(#[from] ron::Error);

/// Serialise a shard file.
pub fn to_text(f: &ShardFile) -> Result<String, ShardWriteError> {
    Ok(ron::ser::to_string_pretty(
        f,
        ron::ser::PrettyConfig::default(),
    )?)
}

/// Parse a shard file; the error names the file and what is wrong.
pub fn from_text(text: &str, file: &str) -> Result<ShardFile, CaptureError> {
    let f: ShardFile = ron::Options::default()
        .from_str(text)
        .map_err(|e| CaptureError::File {
            file: file.into(),
            at: Some((e.position.line, e.position.col)),
            reason: format!("not a capture shard file ({})", e.code),
            hint: "pass files written by `mxer run CAMPAIGN --shard i/N --shard-out FILE`".into(),
        })?;
    if f.format != SHARD_FORMAT {
        return Err(CaptureError::File {
            file: file.into(),
            at: None,
            reason: format!("shard format `{}`, expected `{SHARD_FORMAT}`", f.format),
            hint: "re-run the shard with this mxer".into(),
        });
    }
    Ok(f)
}

/// Merge shard files (name, contents) into the campaign's results: the windows of the whole
/// campaign, equal bit for bit to an unsharded run's.
pub fn merge_files(parts: Vec<(String, ShardFile)>) -> Result<CaptureResults, CaptureError> {
    let Some((first_name, first)) = parts.first().cloned() else {
        return Err(CaptureError::Merge {
            reason: "no shard files given".into(),
            hint: "mxer merge a.ron b.ron ...".into(),
        });
    };
    for (name, p) in &parts[1..] {
        if p.scenario != first.scenario {
            return Err(CaptureError::File {
                file: name.clone(),
                at: None,
                reason: format!(
                    "from a different scenario than {first_name} (campaign hash {:016x} vs \
                     {:016x})",
                    campaign::hash_of(&p.scenario)?,
                    campaign::hash_of(&first.scenario)?
                ),
                hint: "merge only the shards of one campaign file".into(),
            });
        }
        if p.nominal != first.nominal {
            return Err(CaptureError::File {
                file: name.clone(),
                at: None,
                reason: format!(
                    "its nominal run differs from {first_name}'s (another build or machine?)"
                ),
                hint: "run every shard with the same mxer binary".into(),
            });
        }
    }
    let names: Vec<String> = parts.iter().map(|(n, _)| n.clone()).collect();
    let merged =
        campaign::merge(parts.into_iter().map(|(_, p)| p.campaign).collect()).map_err(|e| {
            let reason = e.to_string();
            match e {
                campaign::MergeError::Mismatch { part, .. }
                | campaign::MergeError::Incomplete { part } => CaptureError::File {
                    file: names.get(part).cloned().unwrap_or_default(),
                    at: None,
                    reason,
                    hint: String::new(),
                },
                _ => CaptureError::Merge {
                    reason,
                    hint: String::new(),
                },
            }
        })?;
    let sc = first.scenario;
    let mut res = CaptureResults {
        scenario: sc.name.clone(),
        table2: table2(&sc).ok(),
        nominal: None,
        campaign: None,
        windows: Vec::new(),
        convergence: None,
        portraits: Vec::new(),
        kinematics: None,
        tip_paths: Vec::new(),
        warnings: Vec::new(),
        kernel: super::window::base_plan(&sc).ok().map(|p| {
            super::flight::kernel_of(&p, &super::window::nominal_params(&sc))
                .in_ensembles(super::ensemble::default_lanes(sc.model.nodes))
        }),
        error: None,
    };
    finish(
        &sc,
        first.nominal,
        merged,
        true,
        &crate::monitor::NoMonitor,
        &mut res,
    );
    Ok(res)
}
