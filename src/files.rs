//! Safe file input and output for every command (issue 18, items 1, 2 and 5; README
//! "Files and trust").
//!
//! - **Inputs** ([`read_capped`], [`read_text`]): anything that is not a regular file (a
//!   FIFO, a device, a socket) is refused before it is opened, naming the path and
//!   suggesting `-`; `-` is standard input. Every read goes through a cap (the caller's:
//!   the scenario cap for scenarios, [`DATA_CAP_BYTES`] for shard files and window
//!   exports), so `/dev/zero` piped in stops at the cap instead of filling the memory.
//! - **Outputs** ([`check_output`], [`write_atomic`], [`AtomicFile`]): an existing path
//!   that is not a regular file (a device, a FIFO, a symlink, a folder) is refused before
//!   any work; `-` is standard output. A file is written to a temporary file beside it with
//!   a unique name opened with `O_EXCL` ([`std::fs::OpenOptions::create_new`]), fsynced,
//!   renamed over the target, and the folder fsynced, so the target is either the old file
//!   or the whole new one, and two writers to one path never share a temporary file.
//! - **Signals** ([`install_signal_handler`]): on Ctrl-C or SIGTERM the live temporary
//!   files are removed before the process exits; a headless campaign may ask for the first
//!   Ctrl-C as a cancel instead ([`cancel_flag`]), so its finished samples are kept.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

/// The name that means standard input (for inputs) or standard output (for outputs).
pub const STDIO: &str = "-";

/// The cap on shard files and window exports read back: 1 GiB (a shard file holds about
/// 1.7 kB per sample, so the largest campaign, 100,000 samples at each of 3 scalings, is
/// about 510 MB in one shard).
pub const DATA_CAP_BYTES: u64 = 1024 * 1024 * 1024;

/// True for the path `-`.
pub fn is_stdio(path: &Path) -> bool {
    path.as_os_str() == STDIO
}

/// Why a file could not be read or written: the path, what is wrong, how to fix it.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The path exists but is not a regular file (for an input: it could block or never
    /// end; for an output: replacing it would clobber a device, a pipe or a link).
    #[error("{path}: is {kind}, not a regular file\n  hint: {hint}")]
    NotRegular {
        path: String,
        kind: &'static str,
        hint: String,
    },
    /// An input larger than its cap.
    #[error(
        "{path}: is {}; {what} are limited to {cap} bytes\n  hint: is this the right file?",
        size.map_or(format!("more than {cap} bytes"), |n| format!("{n} bytes"))
    )]
    TooLarge {
        path: String,
        /// The size when known (a regular file), `None` for standard input.
        size: Option<u64>,
        cap: u64,
        what: String,
    },
    /// An input that is not UTF-8 text.
    #[error("{path}: is not UTF-8 text (invalid byte at offset {offset})\n  hint: {what} are text files")]
    NotUtf8 {
        path: String,
        offset: usize,
        what: String,
    },
    /// No such file.
    #[error("{path}: no such file\n  hint: {hint}")]
    Missing { path: String, hint: String },
    /// An output whose folder does not exist.
    #[error(
        "{path}: folder {folder} does not exist\n  hint: create it first, or give another path"
    )]
    NoFolder { path: String, folder: String },
    /// The operating system refused (permissions, disk full...).
    #[error("{path}: {what}: {source}\n  hint: {hint}")]
    Io {
        path: String,
        what: &'static str,
        source: std::io::Error,
        hint: &'static str,
    },
}

impl FileError {
    /// The message without its hint line (for errors that carry the hint apart).
    pub fn problem(&self) -> String {
        self.to_string().lines().next().unwrap_or("").to_string()
    }
    /// The hint line's text.
    pub fn hint(&self) -> String {
        self.to_string()
            .lines()
            .find_map(|l| l.trim_start().strip_prefix("hint: ").map(str::to_string))
            .unwrap_or_default()
    }
}

/// Every file error is input the user can fix (exit 2): a path, a permission, a full disk.
impl crate::validate::ExitCode for FileError {
    fn is_bad_input(&self) -> bool {
        true
    }
}

/// What a non-regular file is, in words.
fn kind_of(ft: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if ft.is_char_device() {
            return "a character device";
        }
        if ft.is_block_device() {
            return "a block device";
        }
        if ft.is_socket() {
            return "a socket";
        }
    }
    if ft.is_dir() {
        "a directory"
    } else if ft.is_symlink() {
        "a symbolic link"
    } else {
        "not a regular file"
    }
}

/// Read at most `cap` bytes of `path` (`-`: standard input); `what` names the kind of file
/// in messages ("scenario files", "shard files"). A path that is not a regular file is
/// refused before it is opened (a FIFO would block, a device never end).
pub fn read_capped(path: &Path, cap: u64, what: &str) -> Result<Vec<u8>, FileError> {
    let name = path.display().to_string();
    let too_large = |size| FileError::TooLarge {
        path: name.clone(),
        size,
        cap,
        what: what.to_string(),
    };
    let mut bytes = Vec::new();
    if is_stdio(path) {
        let name = "standard input".to_string();
        std::io::stdin()
            .lock()
            .take(cap + 1)
            .read_to_end(&mut bytes)
            .map_err(|source| FileError::Io {
                path: name,
                what: "cannot read",
                source,
                hint: "pipe the file in, e.g. `generate | mxer run -`",
            })?;
        if bytes.len() as u64 > cap {
            return Err(FileError::TooLarge {
                path: "standard input".into(),
                size: None,
                cap,
                what: what.to_string(),
            });
        }
        return Ok(bytes);
    }
    let io = |what: &'static str, hint: &'static str| {
        let name = name.clone();
        move |source: std::io::Error| match source.kind() {
            std::io::ErrorKind::NotFound => FileError::Missing {
                path: name.clone(),
                hint: "check the path".into(),
            },
            _ => FileError::Io {
                path: name.clone(),
                what,
                source,
                hint,
            },
        }
    };
    let meta =
        std::fs::metadata(path).map_err(io("cannot read", "check the file's permissions"))?;
    refuse_irregular_input(&name, &meta.file_type())?;
    let f = std::fs::File::open(path).map_err(io("cannot open", "check the file's permissions"))?;
    // Checked again on the open file: the path may have been swapped in between.
    let meta = f
        .metadata()
        .map_err(io("cannot read", "check the file's permissions"))?;
    refuse_irregular_input(&name, &meta.file_type())?;
    if meta.len() > cap {
        return Err(too_large(Some(meta.len())));
    }
    f.take(cap + 1)
        .read_to_end(&mut bytes)
        .map_err(io("cannot read", "check the file's permissions"))?;
    if bytes.len() as u64 > cap {
        return Err(too_large(None));
    }
    Ok(bytes)
}

fn refuse_irregular_input(name: &str, ft: &std::fs::FileType) -> Result<(), FileError> {
    if ft.is_file() {
        return Ok(());
    }
    let hint = if ft.is_dir() {
        "pass a file, not a directory".to_string()
    } else {
        format!(
            "to read from a pipe or a program, pass `-` and send it to standard input (e.g. \
             `mxer ... - < {name}`)"
        )
    };
    Err(FileError::NotRegular {
        path: name.to_string(),
        kind: kind_of(ft),
        hint,
    })
}

/// [`read_capped`] as UTF-8 text.
pub fn read_text(path: &Path, cap: u64, what: &str) -> Result<String, FileError> {
    let bytes = read_capped(path, cap, what)?;
    String::from_utf8(bytes).map_err(|e| FileError::NotUtf8 {
        path: if is_stdio(path) {
            "standard input".into()
        } else {
            path.display().to_string()
        },
        offset: e.utf8_error().valid_up_to(),
        what: what.to_string(),
    })
}

/// Refuse an output path before any work is done: an existing path that is not a regular
/// file (a device, a FIFO, a symbolic link, a folder), or a folder that does not exist. `-`
/// (standard output) passes.
pub fn check_output(path: &Path) -> Result<(), FileError> {
    if is_stdio(path) {
        return Ok(());
    }
    let name = path.display().to_string();
    match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.file_type().is_file() => {}
        Ok(meta) => {
            let ft = meta.file_type();
            let hint = if ft.is_dir() {
                "give a file name inside it".to_string()
            } else if ft.is_symlink() {
                "give the link's target, or another path (the link would be replaced)".to_string()
            } else {
                "give another path; to write to standard output pass `-`".to_string()
            };
            return Err(FileError::NotRegular {
                path: name,
                kind: kind_of(&ft),
                hint,
            });
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(source) => {
            return Err(FileError::Io {
                path: name,
                what: "cannot inspect",
                source,
                hint: "check the folder's permissions",
            })
        }
    }
    let folder = folder_of(path);
    if !folder.is_dir() {
        return Err(FileError::NoFolder {
            path: name,
            folder: folder.display().to_string(),
        });
    }
    Ok(())
}

fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The temporary files being written now (removed by the signal handler).
fn live() -> &'static Mutex<Vec<PathBuf>> {
    static LIVE: OnceLock<Mutex<Vec<PathBuf>>> = OnceLock::new();
    LIVE.get_or_init(|| Mutex::new(Vec::new()))
}

fn forget(tmp: &Path) {
    if let Ok(mut l) = live().lock() {
        l.retain(|p| p != tmp);
    }
}

/// The temporary files being written now (for tests and the signal handler).
pub fn live_temporaries() -> Vec<PathBuf> {
    live().lock().map(|l| l.clone()).unwrap_or_default()
}

/// A file being written: a unique temporary file beside the target, created with `O_EXCL`;
/// [`AtomicFile::commit`] fsyncs it, renames it over the target and fsyncs the folder.
/// Dropped without a commit, the temporary file is removed.
pub struct AtomicFile {
    file: Option<std::fs::File>,
    tmp: PathBuf,
    out: PathBuf,
}

impl AtomicFile {
    /// Check `out` ([`check_output`]) and create its temporary file
    /// (`.NAME.PID-K.partial` in the same folder, never an existing file).
    pub fn create(out: &Path) -> Result<AtomicFile, FileError> {
        check_output(out)?;
        let name = out
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_else(|| "out".into());
        let folder = folder_of(out);
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        loop {
            let k = COUNTER.fetch_add(1, Ordering::Relaxed);
            let tmp = folder.join(format!(".{name}.{}-{k}.partial", std::process::id()));
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&tmp)
            {
                Ok(f) => {
                    if let Ok(mut l) = live().lock() {
                        l.push(tmp.clone());
                    }
                    return Ok(AtomicFile {
                        file: Some(f),
                        tmp,
                        out: out.to_path_buf(),
                    });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(source) => {
                    return Err(FileError::Io {
                        path: out.display().to_string(),
                        what: "cannot create the temporary file beside it",
                        source,
                        hint: "check that the folder is writable",
                    })
                }
            }
        }
    }

    /// The temporary file's path (a writer that opens files by name, such as the rerun
    /// recorder, writes here).
    pub fn temp_path(&self) -> &Path {
        &self.tmp
    }

    /// Close the handle (for a writer that opens the temporary file by its name); the
    /// commit reopens it to fsync it.
    pub fn close(&mut self) {
        self.file = None;
    }

    fn handle(&mut self) -> std::io::Result<&mut std::fs::File> {
        self.file
            .as_mut()
            .ok_or_else(|| std::io::Error::other("the temporary file was closed"))
    }

    fn io(&self, what: &'static str) -> impl Fn(std::io::Error) -> FileError + '_ {
        move |source| FileError::Io {
            path: self.out.display().to_string(),
            what,
            source,
            hint: "check the disk space and that the folder is writable",
        }
    }

    /// Fsync the temporary file, rename it over the target, fsync the folder.
    pub fn commit(mut self) -> Result<(), FileError> {
        let f = match self.file.take() {
            Some(f) => f,
            None => std::fs::OpenOptions::new()
                .write(true)
                .open(&self.tmp)
                .map_err(self.io("cannot reopen the temporary file"))?,
        };
        f.sync_all().map_err(self.io("cannot flush to disk"))?;
        drop(f);
        // The target may have become something else while the run went on.
        check_output(&self.out)?;
        std::fs::rename(&self.tmp, &self.out).map_err(self.io("cannot move into place"))?;
        forget(&self.tmp);
        // The rename is durable once the folder is (on Linux; elsewhere a folder may not open).
        if let Ok(d) = std::fs::File::open(folder_of(&self.out)) {
            let _ = d.sync_all();
        }
        self.tmp = PathBuf::new();
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.handle()?.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.handle()?.flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.tmp.as_os_str().is_empty() {
            self.file = None;
            let _ = std::fs::remove_file(&self.tmp);
            forget(&self.tmp);
        }
    }
}

/// Write `bytes` to `path` atomically ([`AtomicFile`]); `-` writes them to standard output.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    if is_stdio(path) {
        let mut out = std::io::stdout().lock();
        return out
            .write_all(bytes)
            .and_then(|()| out.flush())
            .map_err(|source| FileError::Io {
                path: "standard output".into(),
                what: "cannot write",
                source,
                hint: "check where standard output goes",
            });
    }
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(|source| FileError::Io {
        path: path.display().to_string(),
        what: "cannot write",
        source,
        hint: "check the disk space and that the folder is writable",
    })?;
    f.commit()
}

/// The cancel flag the first Ctrl-C sets when a headless campaign asked for it (see
/// [`install_signal_handler`]).
pub fn cancel_flag() -> Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| Arc::new(AtomicBool::new(false)))
        .clone()
}

/// Whether the first Ctrl-C cancels (set while a headless campaign runs) instead of exiting.
static CANCEL_ON_INT: AtomicBool = AtomicBool::new(false);

/// Let the first Ctrl-C set [`cancel_flag`] (the campaign then stops, keeps its finished
/// samples and writes them) rather than exit; a second Ctrl-C or a SIGTERM still exits.
pub fn cancel_on_interrupt(on: bool) {
    CANCEL_ON_INT.store(on, Ordering::SeqCst);
}

/// Remove the live temporary files (the signal handler's work; also called on exit paths).
pub fn remove_live_temporaries() {
    let paths = live().lock().map(|mut l| std::mem::take(&mut *l));
    for p in paths.unwrap_or_default() {
        let _ = std::fs::remove_file(p);
    }
}

/// Handle Ctrl-C (SIGINT) and SIGTERM for a headless command: remove the live temporary
/// files and exit with 128 + the signal's number (130, 143), or, for the first Ctrl-C
/// while [`cancel_on_interrupt`] is on, set [`cancel_flag`] and go on. Call once, from the
/// binary (not the TUI: it reads Ctrl-C as a key).
pub fn install_signal_handler() -> Result<(), FileError> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals =
        signal_hook::iterator::Signals::new([SIGINT, SIGTERM]).map_err(|source| FileError::Io {
            path: "signal handler".into(),
            what: "cannot install",
            source,
            hint: "",
        })?;
    std::thread::spawn(move || {
        for sig in signals.forever() {
            let flag = cancel_flag();
            if sig == SIGINT
                && CANCEL_ON_INT.load(Ordering::SeqCst)
                && !flag.swap(true, Ordering::SeqCst)
            {
                eprintln!(
                    "\ninterrupted: finishing the samples in progress and writing the \
                     finished ones (Ctrl-C again to quit now)"
                );
                continue;
            }
            remove_live_temporaries();
            std::process::exit(128 + sig);
        }
    });
    Ok(())
}
