//! Scenario files: one RON file per case, a top-level enum naming the workbench.
//!
//! ```ron
//! Ahp(
//!     name: "capture-concept trade study",
//!     ...
//! )
//! ```
//!
//! Loading is three steps, each with its own error: read the file (missing, a directory,
//! too large, not UTF-8, empty), parse it (RON syntax, wrong types, unknown or missing
//! fields: reported with `file:line:col` and the field path), then [`Validate`] the values
//! (ranges, sizes, consistency: reported with the field path and its position in the file).
//! The RON extensions `unwrap_variant_newtypes` and `implicit_some` are on, so files write
//! `Ahp(name: ..)` rather than `Ahp((name: ..))` and `Some(x)` may be written `x`.

pub mod locate;

use std::fmt;
use std::path::{Path, PathBuf};

/// Re-exported from the core module [`crate::validate`] (engines import it from there).
pub use crate::validate::{Checker, Validate, Violation};

pub use crate::catalogue::{Scenario, WorkbenchId};

/// Files larger than this are refused before parsing (4 MiB; the largest shipped is ~30 kB).
pub const MAX_FILE_BYTES: u64 = 4 * 1024 * 1024;

/// Why a scenario could not be loaded. Display gives a message a person can act on.
#[derive(Debug, Clone, PartialEq)]
pub enum LoadError {
    /// The file could not be read (missing, a directory, permissions, not UTF-8, too large).
    Read {
        file: String,
        problem: String,
        hint: String,
    },
    /// RON syntax, wrong type, unknown or missing field.
    Parse {
        file: String,
        line: usize,
        col: usize,
        field: String,
        problem: String,
        hint: String,
    },
    /// Parsed, but values are out of range or inconsistent.
    Invalid {
        file: String,
        violations: Vec<(Option<(usize, usize)>, Violation)>,
    },
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::Read {
                file,
                problem,
                hint,
            } => {
                write!(f, "{file}: {problem}")?;
                if !hint.is_empty() {
                    write!(f, "\n  hint: {hint}")?;
                }
                Ok(())
            }
            LoadError::Parse {
                file,
                line,
                col,
                field,
                problem,
                hint,
            } => {
                write!(f, "{file}:{line}:{col}: ")?;
                if !field.is_empty() {
                    write!(f, "field `{field}`: ")?;
                }
                write!(f, "{problem}")?;
                if !hint.is_empty() {
                    write!(f, "\n  hint: {hint}")?;
                }
                Ok(())
            }
            LoadError::Invalid { file, violations } => {
                let n = violations.len();
                write!(
                    f,
                    "{file}: {n} invalid value{}",
                    if n == 1 { "" } else { "s" }
                )?;
                for (pos, v) in violations {
                    match pos {
                        Some((l, c)) => write!(f, "\n  {file}:{l}:{c}: {v}")?,
                        None => write!(f, "\n  {file}: {v}")?,
                    }
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for LoadError {}

impl LoadError {
    /// One line for lists and status bars: for invalid values, the first violation with its
    /// position (not just the count).
    pub fn summary(&self) -> String {
        match self {
            LoadError::Invalid { file, violations } => match violations.first() {
                Some((Some((l, c)), v)) => format!("{file}:{l}:{c}: {v}"),
                Some((None, v)) => format!("{file}: {v}"),
                None => format!("{file}: invalid"),
            },
            other => other.to_string().lines().next().unwrap_or("").to_string(),
        }
    }
}

fn ron_options() -> ron::Options {
    use ron::extensions::Extensions;
    ron::Options::default()
        .with_default_extension(Extensions::UNWRAP_VARIANT_NEWTYPES)
        .with_default_extension(Extensions::IMPLICIT_SOME)
}

/// A hint for a RON/serde error message.
fn hint_for(problem: &str) -> String {
    let p = problem.to_ascii_lowercase();
    if p.contains("unexpected field") || p.contains("no such struct field") {
        "remove the field or fix its spelling; the accepted fields are listed above".into()
    } else if p.contains("missing") {
        "add the field; see the shipped scenarios (`mxer list`) for an example".into()
    } else if p.contains("expected")
        && (p.contains("float")
            || p.contains("f64")
            || p.contains("integer")
            || p.contains("number"))
    {
        "write a plain number such as 3 or 0.25 (no quotes, no units)".into()
    } else if p.contains("enum `scenario`") {
        let words: Vec<String> = WorkbenchId::ALL
            .iter()
            .map(|w| format!("{}(...)", w.keyword()))
            .collect();
        format!(
            "the first word of the file names the workbench: {}",
            words.join(" or ")
        )
    } else if p.contains("variant") || p.contains("enum") {
        "use one of the names listed above (names are case-sensitive)".into()
    } else if p.contains("eof") || p.contains("end of file") || p.contains("end of ron") {
        "a bracket or parenthesis is not closed".into()
    } else {
        String::new()
    }
}

/// Parse and validate scenario text; `file` names it in messages.
pub fn parse(text: &str, file: &str) -> Result<Scenario, LoadError> {
    if text.trim().is_empty() {
        return Err(LoadError::Read {
            file: file.into(),
            problem: "the file is empty".into(),
            hint: "a scenario starts with its workbench, e.g. `Ahp(name: \"...\", ...)`; see `mxer list`".into(),
        });
    }
    let mut de = match ron::Deserializer::from_str_with_options(text, ron_options()) {
        Ok(d) => d,
        Err(e) => {
            let problem = e.code.to_string();
            return Err(LoadError::Parse {
                file: file.into(),
                line: e.position.line,
                col: e.position.col,
                field: String::new(),
                hint: hint_for(&problem),
                problem,
            });
        }
    };
    let scenario: Scenario = match serde_path_to_error::deserialize(&mut de) {
        Ok(s) => s,
        Err(e) => {
            let mut field = clean_path(&e.path().to_string());
            let spanned = de.span_error(e.into_inner());
            let (line, col) = (spanned.position.line, spanned.position.col);
            // ron writes "`lenght_m`in `TetherProperties`": the missing space
            let mut problem = spanned.code.to_string().replace("`in `", "` in `");
            let mut hint = hint_for(&problem);
            // `nodes: 100.5` stops at the `.` with only "Expected comma": say why
            if let Some(name) = integer_cut_short(text, line, col) {
                field = if field.is_empty() {
                    name.clone()
                } else {
                    format!("{field}.{name}")
                };
                problem = format!("wants an integer (a whole number), not a decimal ({problem})");
                hint = format!("write `{name}` as a whole number such as 100, without a decimal point or exponent");
            }
            return Err(LoadError::Parse {
                file: file.into(),
                line,
                col,
                field,
                hint,
                problem,
            });
        }
    };
    if let Err(e) = de.end() {
        let spanned = de.span_error(e);
        return Err(LoadError::Parse {
            file: file.into(),
            line: spanned.position.line,
            col: spanned.position.col,
            field: String::new(),
            problem: format!("{} after the scenario", spanned.code),
            hint: "a file holds exactly one scenario; remove what follows its closing parenthesis"
                .into(),
        });
    }
    let mut c = Checker::new();
    scenario.validate(&mut c);
    if c.violations.is_empty() {
        Ok(scenario)
    } else {
        Err(LoadError::Invalid {
            file: file.into(),
            violations: c
                .violations
                .into_iter()
                .map(|v| (locate::locate(text, &v.path), v))
                .collect(),
        })
    }
}

/// The field name when the parser stopped (at `line:col`, 1-based) just after the integer
/// of `name: 100` on a `.`, `e` or `E` (`name: 100.5`, `name: 1e3`): an integer field
/// given a decimal.
fn integer_cut_short(text: &str, line: usize, col: usize) -> Option<String> {
    let l = text.lines().nth(line.checked_sub(1)?)?;
    let i = l.char_indices().nth(col.checked_sub(1)?).map(|(i, _)| i)?;
    let (before, at) = l.split_at(i);
    if !at.starts_with(['.', 'e', 'E']) {
        return None;
    }
    let num = before.trim_end_matches(|c: char| c.is_ascii_digit() || c == '_');
    if num.len() == before.len() {
        return None;
    }
    let name = num.trim_end().strip_suffix(':')?.trim_end();
    let start = name
        .rfind(|c: char| !(c.is_alphanumeric() || c == '_'))
        .map_or(0, |j| j + 1);
    let name = &name[start..];
    (!name.is_empty()).then(|| name.to_string())
}

/// serde_path_to_error writes `Ahp.alternatives.Ratings.concepts[2]` and `?` for unknown
/// segments; drop the enum variant names (the user sees the workbench as the file's first
/// word, and `Ratings(...)` as the value of `alternatives`).
fn clean_path(p: &str) -> String {
    p.split('.')
        .filter(|seg| {
            !seg.is_empty() && *seg != "?" && !seg.starts_with(|c: char| c.is_ascii_uppercase())
        })
        .collect::<Vec<_>>()
        .join(".")
}

/// Read, parse and validate a scenario file; `-` reads it from standard input (its side
/// files, such as a quad-trap study's window export, then resolve against the current
/// folder). The file is read through [`crate::files::read_text`] with the cap
/// [`MAX_FILE_BYTES`]: a FIFO, a device or a folder is refused before it is opened.
pub fn load(path: &Path) -> Result<Scenario, LoadError> {
    let stdin = crate::files::is_stdio(path);
    let file = if stdin {
        "standard input".to_string()
    } else {
        path.display().to_string()
    };
    let text = crate::files::read_text(path, MAX_FILE_BYTES, "scenario files").map_err(|e| {
        use crate::files::FileError;
        let hint = match &e {
            FileError::Missing { .. } => {
                "check the path; `mxer list` shows the shipped scenarios".to_string()
            }
            FileError::NotRegular { kind, .. } if kind.contains("directory") => {
                "pass a .ron file, e.g. scenarios/ahp_capture_trade_study.ron; `mxer list` shows \
                 them all"
                    .to_string()
            }
            FileError::TooLarge { .. } => {
                "is this the right file? scenarios are small text files".into()
            }
            _ => e.hint(),
        };
        let problem = match &e {
            FileError::NotRegular { kind, .. } if kind.contains("directory") => {
                "is a directory, not a scenario file".to_string()
            }
            _ => e.problem(),
        };
        let problem = problem
            .strip_prefix(&format!("{file}: "))
            .unwrap_or(&problem)
            .to_string();
        LoadError::Read {
            file: file.clone(),
            problem,
            hint,
        }
    })?;
    let mut s = parse(&text, &file)?;
    // Files a scenario names (a quad-trap capture study's window export), relative to the
    // scenario file's directory: read here, through the engine's hook, so `run` stays pure.
    let dir = if stdin {
        Path::new(".")
    } else {
        path.parent().unwrap_or(Path::new("."))
    };
    s.resolve(dir).map_err(|e| LoadError::Invalid {
        file: file.clone(),
        violations: vec![(
            locate::locate(&text, &e.field),
            Violation {
                path: e.field,
                problem: e.problem,
                expected: e.expected,
                hint: e.hint,
            },
        )],
    })?;
    Ok(s)
}

/// The shipped scenarios: every `.ron` file in `dir`, sorted by file name, with its load result.
pub fn list_dir(dir: &Path) -> std::io::Result<Vec<(PathBuf, Result<Scenario, LoadError>)>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    paths.sort();
    Ok(paths
        .into_iter()
        .map(|p| {
            let r = load(&p);
            (p, r)
        })
        .collect())
}

/// Where the shipped scenarios live: `$MXER_SCENARIOS`, else `./scenarios`, else the
/// crate's own `scenarios/` (for `cargo run` from elsewhere).
pub fn default_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("MXER_SCENARIOS") {
        return PathBuf::from(d);
    }
    let local = PathBuf::from("scenarios");
    if local.is_dir() {
        return local;
    }
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}
