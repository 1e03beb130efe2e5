//! The rerun side of the recorder: the file, its batching, its id, and reading it back.
//! Each workbench's recorder is its own file beside this one (`record/<workbench>.rs`).
//!
//! Why it is built this way:
//!
//! Recordings are reproducible in content, so `rerun rrd compare a.rrd b.rrd` passes for two
//! recordings of the same scenario (users compare recordings across versions):
//! - the recording id comes from the scenario name, and so does the blueprint's store id
//!   (rerun would draw it at random);
//! - chunks are cut by explicit flushes every [`FLUSH_EVERY_ROWS`] logged rows and at the
//!   end, never by the wall clock (rerun's default 200 ms tick makes one run give 1-row
//!   chunks where another gives 41) nor by rerun's byte count (its row sizes vary from run
//!   to run, so a 1 MiB threshold cut the same tether run at 592, 597 or 602 rows); see
//!   [`BATCHING`];
//! - the `log_time` wall-clock timeline is switched off and no start time is sent, so every
//!   logged value sits on a timeline this module sets explicitly.
//!
//! (rerun's internal row ids still carry creation times, so two files are equal in content,
//! not byte for byte.)
//!
//! Files are written to a unique temporary file beside `OUT` and renamed to `OUT` only when complete, so an
//! interrupted run never leaves a half file under the final name.

use std::path::{Path, PathBuf};

use rerun::log::ChunkBatcherConfig;

use super::layout;
use rerun::{RecordingStream, RecordingStreamBuilder};

/// Application id shown in the viewer.
pub const APP_ID: &str = "mxer";

/// Why a recording could not be written: what, where, and how to fix it.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {problem}{}", hint_suffix(hint))]
pub struct RecordError {
    pub file: String,
    pub problem: String,
    pub hint: String,
    /// The output path is unusable (a directory, a missing folder): the user can fix it.
    pub bad_input: bool,
}

fn hint_suffix(h: &str) -> String {
    if h.is_empty() {
        String::new()
    } else {
        format!("\n  hint: {h}")
    }
}

/// A row or a layout that rerun would not take.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// Rerun refused a row: which entity (or layout part), and rerun's error.
    #[error("{entity}: {source}")]
    Rerun {
        entity: String,
        #[source]
        source: rerun::RecordingStreamError,
    },
    /// The layout's blueprint stream produced no message to send.
    #[error("the layout produced no blueprint messages")]
    EmptyLayout,
}

impl LogError {
    /// Wrap rerun's error for `entity`.
    pub fn at(entity: impl Into<String>) -> impl FnOnce(rerun::RecordingStreamError) -> Self {
        let entity = entity.into();
        move |source| LogError::Rerun { entity, source }
    }
}

/// An `.rrd` file that could not be read back.
#[derive(Debug, thiserror::Error)]
pub enum ReadRrdError {
    #[error("{path}: cannot open ({source})")]
    Open {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: cannot decode ({cause})")]
    Decode { path: String, cause: String },
}

/// What was written.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordSummary {
    pub path: PathBuf,
    /// Entity paths logged, sorted.
    pub entities: Vec<String>,
}

/// Collects entity paths as they are logged, for the summary and tests, and flushes every
/// [`FLUSH_EVERY_ROWS`] rows.
pub struct Recorder {
    pub rec: RecordingStream,
    pub entities: std::collections::BTreeSet<String>,
    rows: usize,
}

impl Recorder {
    fn counted(&mut self, path: &str) {
        if !self.entities.contains(path) {
            self.entities.insert(path.to_string());
        }
        self.rows += 1;
        if self.rows.is_multiple_of(FLUSH_EVERY_ROWS) {
            // In order with the rows on the batcher's command channel: a deterministic cut.
            let _ = self.rec.flush_async();
        }
    }
    /// Cut the chunks here. Rerun splits one entity's pending rows into one chunk per
    /// timeline set and per component-type set, and orders those chunks by a hash that
    /// changes from process to process. So within one flush, an entity must get rows of
    /// one kind only: call this between an entity's static rows and its timed rows, and
    /// between two different archetypes logged to the same entity. Otherwise the chunk
    /// order (and `rerun rrd compare`) differs between two recordings of the same run.
    pub fn flush(&mut self) {
        let _ = self.rec.flush_async();
    }
    pub fn log<A: ?Sized + rerun::AsComponents>(
        &mut self,
        path: &str,
        arch: &A,
    ) -> Result<(), LogError> {
        self.counted(path);
        self.rec.log(path, arch).map_err(LogError::at(path))
    }
    pub fn log_static<A: ?Sized + rerun::AsComponents>(
        &mut self,
        path: &str,
        arch: &A,
    ) -> Result<(), LogError> {
        self.counted(path);
        self.rec.log_static(path, arch).map_err(LogError::at(path))
    }
}

/// A stable recording id from the scenario name (FNV-1a, hex).
fn recording_id(name: &str) -> String {
    format!("mxer-{:016x}", crate::campaign::fnv1a(name.as_bytes()))
}

/// Chunk batching by explicit flushes only: no periodic tick and no size threshold, so the
/// chunk layout depends on what is logged, not on how fast the machine logs it.
pub const BATCHING: ChunkBatcherConfig = ChunkBatcherConfig {
    flush_tick: std::time::Duration::MAX,
    flush_num_bytes: u64::MAX,
    flush_num_rows: u64::MAX,
    ..ChunkBatcherConfig::DEFAULT
};

/// The recorder flushes after this many logged rows (all entities together), which bounds
/// the batcher's memory and cuts chunks at the same rows in every run.
pub const FLUSH_EVERY_ROWS: usize = 4096;

/// An open recording: logs go to `OUT.partial`; [`RecordingFile::finish`] flushes and renames.
pub struct RecordingFile {
    pub recorder: Recorder,
    /// The unique temporary file beside the target (`crate::files::AtomicFile`: created with
    /// O_EXCL, removed on drop, Ctrl-C or SIGTERM; fsynced and renamed by `finish`).
    tmp: crate::files::AtomicFile,
    out: PathBuf,
}

impl RecordingFile {
    /// Refuse an output path the user must fix (a directory, a missing folder) before any
    /// work is done.
    pub fn check_path(out: &Path) -> Result<(), RecordError> {
        let err = |problem: String, hint: &str| RecordError {
            file: out.display().to_string(),
            problem,
            hint: hint.to_string(),
            bad_input: true,
        };
        // Not a device, FIFO, link or folder, and the folder exists.
        crate::files::check_output(out).map_err(|e| err(e.problem(), &e.hint()))?;
        if crate::files::is_stdio(out) {
            return Err(err(
                "a recording cannot go to standard output".into(),
                "give a file name such as run.rrd",
            ));
        }
        Ok(())
    }

    /// Open a unique temporary file beside `out`, send the recording's name and its `layout`.
    pub fn create(
        out: &Path,
        scenario_name: &str,
        layout: layout::Node,
    ) -> Result<Self, RecordError> {
        Self::check_path(out)?;
        let file = out.display().to_string();
        let err = |problem: String, hint: &str| RecordError {
            file: file.clone(),
            problem,
            hint: hint.to_string(),
            bad_input: true,
        };
        let mut tmp = crate::files::AtomicFile::create(out).map_err(|e| RecordError {
            bad_input: true,
            ..err(e.problem(), &e.hint())
        })?;
        // rerun opens the file by its name; the handle is reopened to fsync it.
        tmp.close();
        let id = recording_id(scenario_name);
        let rec = RecordingStreamBuilder::new(APP_ID)
            .recording_id(id.clone())
            .send_properties(false)
            .batcher_config(BATCHING)
            .save(tmp.temp_path())
            .map_err(|e| {
                err(
                    format!("cannot create the recording: {e}"),
                    "check that the folder is writable",
                )
            })?;
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        // The name without the wall-clock start time the builder's properties would carry:
        // the viewer shows the recording as the scenario, not `<unknown>`.
        if let Err(e) = rec
            .send_recording_name(scenario_name)
            .map_err(LogError::at("the recording's name"))
            .and_then(|()| layout::send(&rec, &layout, &id))
        {
            drop(rec);
            drop(tmp);
            return Err(RecordError {
                bad_input: false,
                ..err(format!("cannot write the layout: {e}"), "")
            });
        }
        Ok(RecordingFile {
            recorder: Recorder {
                rec,
                entities: Default::default(),
                rows: 0,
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
        drop(self.tmp);
        e
    }

    /// Flush, close and move the file to its final name.
    pub fn finish(self) -> Result<RecordSummary, RecordError> {
        if let Err(e) = self.recorder.rec.flush_blocking() {
            return Err(self.abandon(format!("flushing failed: {e}")));
        }
        let entities: Vec<String> = self.recorder.entities.iter().cloned().collect();
        let (tmp, out) = (self.tmp, self.out);
        drop(self.recorder);
        if let Err(e) = tmp.commit() {
            return Err(RecordError {
                file: out.display().to_string(),
                problem: format!(
                    "cannot move the finished recording into place: {}",
                    e.problem()
                ),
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

/// What a recording holds, decoded back from the file (tests, `mxer` checks).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RrdContents {
    /// Entity paths of the recording (not the blueprint), sorted.
    pub entities: Vec<String>,
    /// Timeline name → its distinct time points, sorted.
    pub timelines: std::collections::BTreeMap<String, Vec<i64>>,
    /// Whether a blueprint (default layout) was found.
    pub has_blueprint: bool,
    /// The recording's chunks in file order, each as one line of text: entity, row count,
    /// static or timed, time points per timeline, and every component's values. Row and
    /// chunk ids (which carry creation times) are left out, so two recordings of the same
    /// run give equal lists exactly when `rerun rrd compare` accepts them.
    pub chunks: Vec<String>,
    /// The same for the blueprint (layout) chunks.
    pub blueprint_chunks: Vec<String>,
}

/// One chunk as comparable text (see [`RrdContents::chunks`]).
fn chunk_digest(chunk: &rerun::log::Chunk) -> String {
    let mut timelines: Vec<String> = chunk
        .timelines()
        .iter()
        .map(|(name, col)| format!("{name}={:?}", col.times_raw()))
        .collect();
    timelines.sort();
    let mut comps: Vec<String> = chunk
        .components()
        .0
        .values()
        .map(|c| format!("{}={:?}", c.descriptor.component, c.list_array))
        .collect();
    comps.sort();
    format!(
        "{} rows={} static={} [{}] {{{}}}",
        chunk.entity_path(),
        chunk.num_rows(),
        chunk.is_static(),
        timelines.join(" "),
        comps.join(" ")
    )
}

/// Decode an `.rrd` file with rerun's own decoder.
pub fn read_rrd(path: &Path) -> Result<RrdContents, ReadRrdError> {
    use std::collections::{BTreeMap, BTreeSet};
    let file = path.display().to_string();
    let decode = |cause: String| ReadRrdError::Decode {
        path: file.clone(),
        cause,
    };
    let f = std::fs::File::open(path).map_err(|source| ReadRrdError::Open {
        path: file.clone(),
        source,
    })?;
    let mut entities = BTreeSet::new();
    let mut timelines: BTreeMap<String, BTreeSet<i64>> = BTreeMap::new();
    let mut has_blueprint = false;
    let mut chunks = Vec::new();
    let mut blueprint_chunks = Vec::new();
    for msg in re_log_encoding::DecoderApp::decode_lazy(std::io::BufReader::new(f)) {
        let msg = msg.map_err(|e| decode(e.to_string()))?;
        if let rerun::log::LogMsg::ArrowMsg(store, arrow) = msg {
            let chunk =
                rerun::log::Chunk::from_arrow_msg(&arrow).map_err(|e| decode(e.to_string()))?;
            if !store.is_recording() {
                has_blueprint = true;
                blueprint_chunks.push(chunk_digest(&chunk));
                continue;
            }
            chunks.push(chunk_digest(&chunk));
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
        chunks,
        blueprint_chunks,
    })
}
