//! The rerun recorder: turns engine results into rerun entities and writes `.rrd` files.
//!
//! Recordings are reproducible in content: the recording id comes from the scenario name,
//! the `log_time` wall-clock timeline is switched off and no start time is sent, so every
//! logged value sits on a timeline this module sets explicitly. (rerun's internal row ids
//! still carry creation times, so two files are equal in content, not byte for byte.)
//!
//! Files are written to `OUT.partial` and renamed to `OUT` only when complete, so an
//! interrupted run never leaves a half file under the final name.

mod ahp;
mod tether;

use std::fmt;
use std::path::{Path, PathBuf};

use rerun::{RecordingStream, RecordingStreamBuilder};

use crate::ahp::{AhpBench, AhpResults};
use crate::tether::{TetherBench, TetherResults};
use crate::workbench::Recording;

/// Application id shown in the viewer.
pub const APP_ID: &str = "mxer";

#[derive(Debug)]
pub struct RecordError {
    pub file: String,
    pub problem: String,
    pub hint: String,
    /// The output path is unusable (a directory, a missing folder): the user can fix it.
    pub bad_input: bool,
}

impl fmt::Display for RecordError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.file, self.problem)?;
        if !self.hint.is_empty() {
            write!(f, "\n  hint: {}", self.hint)?;
        }
        Ok(())
    }
}

impl std::error::Error for RecordError {}

/// What was written.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordSummary {
    pub path: PathBuf,
    /// Entity paths logged, sorted.
    pub entities: Vec<String>,
}

/// Collects entity paths as they are logged, for the summary and tests.
pub struct Recorder {
    pub rec: RecordingStream,
    pub entities: std::collections::BTreeSet<String>,
}

impl Recorder {
    pub fn log<A: ?Sized + rerun::AsComponents>(
        &mut self,
        path: &str,
        arch: &A,
    ) -> Result<(), String> {
        self.entities.insert(path.to_string());
        self.rec.log(path, arch).map_err(|e| e.to_string())
    }
    pub fn log_static<A: ?Sized + rerun::AsComponents>(
        &mut self,
        path: &str,
        arch: &A,
    ) -> Result<(), String> {
        self.entities.insert(path.to_string());
        self.rec.log_static(path, arch).map_err(|e| e.to_string())
    }
}

fn partial_path(out: &Path) -> PathBuf {
    let mut name = out
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(".partial");
    out.with_file_name(name)
}

/// A stable recording id from the scenario name (FNV-1a, hex).
fn recording_id(name: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("mxer-{h:016x}")
}

/// An open recording: logs go to `OUT.partial`; [`RecordingFile::finish`] flushes and renames.
pub struct RecordingFile {
    pub recorder: Recorder,
    tmp: PathBuf,
    out: PathBuf,
}

impl RecordingFile {
    pub fn create(
        out: &Path,
        scenario_name: &str,
        blueprint: rerun::blueprint::Blueprint,
    ) -> Result<Self, RecordError> {
        let file = out.display().to_string();
        let err = |problem: String, hint: &str| RecordError {
            file: file.clone(),
            problem,
            hint: hint.to_string(),
            bad_input: true,
        };
        if out.is_dir() {
            return Err(err(
                "is a directory".into(),
                "give a file name such as run.rrd",
            ));
        }
        if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
            if !parent.is_dir() {
                return Err(err(
                    format!("folder {} does not exist", parent.display()),
                    "create it first",
                ));
            }
        }
        let tmp = partial_path(out);
        let rec = RecordingStreamBuilder::new(APP_ID)
            .recording_id(recording_id(scenario_name))
            .recording_name(scenario_name)
            .send_properties(false)
            .with_blueprint(blueprint)
            .save(&tmp)
            .map_err(|e| {
                err(
                    format!("cannot create the recording: {e}"),
                    "check that the folder is writable",
                )
            })?;
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        Ok(RecordingFile {
            recorder: Recorder {
                rec,
                entities: Default::default(),
            },
            tmp,
            out: out.to_path_buf(),
        })
    }

    fn error(&self, problem: String) -> RecordError {
        RecordError {
            file: self.out.display().to_string(),
            problem,
            hint: String::new(),
            bad_input: false,
        }
    }

    /// Abandon the recording: the partial file is removed.
    pub fn abandon(self, problem: String) -> RecordError {
        let e = self.error(problem);
        drop(self.recorder);
        let _ = std::fs::remove_file(&self.tmp);
        e
    }

    /// Flush, close and move the file to its final name.
    pub fn finish(self) -> Result<RecordSummary, RecordError> {
        if let Err(e) = self.recorder.rec.flush_blocking() {
            return Err(self.abandon(format!("flushing failed: {e}")));
        }
        let entities: Vec<String> = self.recorder.entities.iter().cloned().collect();
        let (tmp, out) = (self.tmp.clone(), self.out.clone());
        drop(self.recorder);
        if let Err(e) = std::fs::rename(&tmp, &out) {
            let _ = std::fs::remove_file(&tmp);
            return Err(RecordError {
                file: out.display().to_string(),
                problem: format!("cannot move the finished recording into place: {e}"),
                hint: "check that the folder is writable".into(),
                bad_input: false,
            });
        }
        Ok(RecordSummary {
            path: out,
            entities,
        })
    }
}

/// An AHP recording: the file is opened at the start (so a bad output path is reported
/// before the run), the results are logged at the end (the study streams nothing).
pub struct AhpRecording {
    file: RecordingFile,
}

impl AhpRecording {
    pub fn create(
        out: &Path,
        scenario_name: &str,
    ) -> Result<Box<dyn Recording<AhpBench>>, RecordError> {
        Ok(Box::new(AhpRecording {
            file: RecordingFile::create(out, scenario_name, ahp::blueprint())?,
        }))
    }
}

impl Recording<AhpBench> for AhpRecording {
    fn live(&mut self, msg: &std::convert::Infallible) {
        match *msg {}
    }
    fn finish(mut self: Box<Self>, r: &AhpResults) -> Result<RecordSummary, RecordError> {
        match ahp::log(&mut self.file.recorder, r) {
            Ok(()) => self.file.finish(),
            Err(e) => Err(self.file.abandon(format!("logging failed: {e}"))),
        }
    }
}

/// A tether recording that is fed while the run goes (TUI record toggle, `mxer record`).
pub struct TetherRecording {
    file: RecordingFile,
    log: tether::TetherLog,
    failed: Option<String>,
}

impl TetherRecording {
    pub fn create(out: &Path, s: &crate::tether::TetherScenario) -> Result<Self, RecordError> {
        let mut file = RecordingFile::create(out, &s.name, tether::blueprint())?;
        let expected = (s.duration_s / s.sample_interval_s).ceil().max(0.0) as usize + 1;
        match tether::TetherLog::new(&mut file.recorder, expected) {
            Ok(log) => Ok(TetherRecording {
                file,
                log,
                failed: None,
            }),
            Err(e) => Err(file.abandon(e)),
        }
    }

    /// Log one sample (errors are kept and reported by `finish`).
    pub fn sample(&mut self, s: &crate::tether::Sample) {
        if self.failed.is_none() {
            if let Err(e) = self.log.sample(&mut self.file.recorder, s) {
                self.failed = Some(e);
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

/// What a recording holds, decoded back from the file (tests, `mxer` checks).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RrdContents {
    /// Entity paths of the recording (not the blueprint), sorted.
    pub entities: Vec<String>,
    /// Timeline name → its distinct time points, sorted.
    pub timelines: std::collections::BTreeMap<String, Vec<i64>>,
    /// Whether a blueprint (default layout) was found.
    pub has_blueprint: bool,
}

/// Decode an `.rrd` file with rerun's own decoder.
pub fn read_rrd(path: &Path) -> Result<RrdContents, String> {
    use std::collections::{BTreeMap, BTreeSet};
    let f = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut entities = BTreeSet::new();
    let mut timelines: BTreeMap<String, BTreeSet<i64>> = BTreeMap::new();
    let mut has_blueprint = false;
    for msg in re_log_encoding::DecoderApp::decode_lazy(std::io::BufReader::new(f)) {
        let msg = msg.map_err(|e| format!("{}: cannot decode: {e}", path.display()))?;
        if let rerun::log::LogMsg::ArrowMsg(store, arrow) = msg {
            if !store.is_recording() {
                has_blueprint = true;
                continue;
            }
            let chunk = rerun::log::Chunk::from_arrow_msg(&arrow).map_err(|e| e.to_string())?;
            entities.insert(chunk.entity_path().to_string());
            for (name, col) in chunk.timelines() {
                timelines
                    .entry(name.to_string())
                    .or_default()
                    .extend(col.times_raw().iter().copied());
            }
        }
    }
    Ok(RrdContents {
        entities: entities.into_iter().collect(),
        timelines: timelines
            .into_iter()
            .map(|(k, v)| (k, v.into_iter().collect()))
            .collect(),
        has_blueprint,
    })
}
