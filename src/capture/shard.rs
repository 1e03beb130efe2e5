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

/// The format tag of a shard file (2: the checksum and the partial shard's index list).
pub const SHARD_FORMAT: &str = "mxer-capture-shard-2";

/// One shard's results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "CaptureShard", deny_unknown_fields)]
pub struct ShardFile {
    pub format: String,
    /// The scenario without its shard.
    pub scenario: CaptureScenario,
    pub shard: Shard,
    /// `None` for a range shard (every index of `shard`'s block). `Some` for a *partial*
    /// shard: exactly these indices of the block, ascending (the finished samples of a
    /// cancelled run, or the rest of the block run by `--resume`).
    pub indices: Option<Vec<usize>>,
    pub nominal: Nominal,
    pub campaign: Campaign<SampleOutcome>,
    /// FNV-1a (16 hex digits) of the JSON form of `shard`, `indices`, `nominal` and
    /// `campaign`: catches corruption and accidental edits, not a deliberate forgery (which
    /// can recompute it).
    pub checksum: String,
}

/// The checksum a shard file carries (see [`ShardFile::checksum`]).
pub fn checksum_of(f: &ShardFile) -> Result<String, campaign::HashError> {
    Ok(format!(
        "{:016x}",
        campaign::hash_of(&(&f.shard, &f.indices, &f.nominal, &f.campaign))?
    ))
}

/// The shard file of a run's results (`None` when the run has no campaign). A run that did
/// not finish its block (cancelled), or ran only some of its indices (`--resume`), gives a
/// partial shard listing the indices it holds.
pub fn shard_file(s: &CaptureScenario, r: &CaptureResults) -> Option<ShardFile> {
    let camp = r.campaign.clone()?;
    let shard = s.shard.unwrap_or(Shard::ALL);
    let whole_block = camp.complete
        && camp.range == shard.range(camp.total)
        && camp.samples.len() == camp.range.len();
    let indices = (!whole_block).then(|| camp.samples.iter().map(|x| x.index).collect());
    let mut f = ShardFile {
        format: SHARD_FORMAT.into(),
        scenario: s.unsharded(),
        shard,
        indices,
        nominal: r.nominal.clone()?,
        campaign: camp,
        checksum: String::new(),
    };
    f.checksum = checksum_of(&f).ok()?;
    Some(f)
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

/// Parse a shard file and check it against itself: the format, the checksum, the campaign
/// hash against its own scenario (validated as a scenario file is), every count and range
/// against that scenario, the sample indices against the block or the list, every value
/// finite ([`super::export_check::shard_values`]). The error names the file and what is
/// wrong.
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
    super::export_check::shard(&f, text, file)?;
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
    let name = |k: usize| names.get(k).cloned().unwrap_or_default();
    let merged = campaign::merge_parts(
        parts
            .into_iter()
            .map(|(_, p)| {
                let partial = p.indices.is_some();
                (p.campaign, partial)
            })
            .collect(),
    )
    .map_err(|e| {
        let reason = e.to_string();
        match e {
            campaign::MergeError::Mismatch { part, .. }
            | campaign::MergeError::Incomplete { part } => CaptureError::File {
                file: name(part),
                at: None,
                reason,
                hint: String::new(),
            },
            campaign::MergeError::Outside { part, index, total } => CaptureError::File {
                file: name(part),
                at: None,
                reason: format!("sample {index} is outside the campaign (samples 0..{total})"),
                hint: "the file was edited or belongs to another campaign".into(),
            },
            campaign::MergeError::Duplicate {
                index,
                first,
                second,
            } => CaptureError::Merge {
                reason: format!(
                    "sample {index} appears in more than one shard: {} and {}",
                    name(first),
                    name(second)
                ),
                hint: "pass each shard once; a --resume file and the partial shard it resumed \
                       go together, not with a second copy of either"
                    .into(),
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
