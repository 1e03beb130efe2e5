//! Semantic validation of parsed scenarios: ranges, sizes, consistency.
//!
//! Parsing (serde + ron) catches wrong types, unknown fields and missing fields; this
//! module catches values that parse but make no sense (a negative length, a NaN, a
//! non-reciprocal matrix). Every check records the *field path* (`study.criteria[2].name`),
//! what is wrong, what is accepted, and a hint, so the CLI can print an error a person
//! can act on without reading the code.

use std::fmt;

/// One thing wrong with a scenario, found after parsing.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// Field path from the scenario root, e.g. `criteria_matrix[2][5]`.
    pub path: String,
    /// What is wrong, e.g. `is NaN`.
    pub problem: String,
    /// What would be accepted, e.g. `a finite number in [1/9, 9]`.
    pub expected: String,
    /// How to fix it.
    pub hint: String,
}

/// A number as a message shows it: Rust's shortest form that parses back, in scientific
/// notation when that is over 12 characters and the scientific form shorter (1e300 is
/// `1e300`, not 301 digits; -10000 and 0.5 stay as they are).
pub fn shown(x: f64) -> String {
    let plain = format!("{x}");
    let sci = format!("{x:e}");
    if plain.len() > 12 && sci.len() < plain.len() {
        sci
    } else {
        plain
    }
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "`{}` {}; expected {}",
            self.path, self.problem, self.expected
        )?;
        if !self.hint.is_empty() {
            write!(f, " (hint: {})", self.hint)?;
        }
        Ok(())
    }
}

/// Collects violations while walking a scenario. Field paths are built with [`Checker::at`].
#[derive(Debug, Default)]
pub struct Checker {
    path: Vec<String>,
    /// Everything found so far, in walk order.
    pub violations: Vec<Violation>,
}

impl Checker {
    pub fn new() -> Self {
        Self::default()
    }

    /// The current path joined with `field` (`field` may be `[3]` for an index).
    pub fn path_of(&self, field: &str) -> String {
        let mut p = String::new();
        for seg in self
            .path
            .iter()
            .map(String::as_str)
            .chain(std::iter::once(field))
        {
            if seg.is_empty() {
                continue;
            }
            if !p.is_empty() && !seg.starts_with('[') {
                p.push('.');
            }
            p.push_str(seg);
        }
        p
    }

    /// Run `f` with `field` pushed onto the path (for nested structs and list items).
    pub fn at<R>(&mut self, field: &str, f: impl FnOnce(&mut Self) -> R) -> R {
        self.path.push(field.to_string());
        let r = f(self);
        self.path.pop();
        r
    }

    /// Record a violation at `field` below the current path.
    pub fn fail(
        &mut self,
        field: &str,
        problem: impl Into<String>,
        expected: impl Into<String>,
        hint: impl Into<String>,
    ) {
        let path = self.path_of(field);
        self.violations.push(Violation {
            path,
            problem: problem.into(),
            expected: expected.into(),
            hint: hint.into(),
        });
    }

    /// Check that `value` is finite and within `[lo, hi]`; `unit` is shown in the message
    /// (e.g. `"m"`, `"s"`, `""`). Returns whether it passed.
    pub fn finite_in(&mut self, field: &str, value: f64, lo: f64, hi: f64, unit: &str) -> bool {
        let range = if unit.is_empty() {
            format!("a finite number in [{}, {}]", shown(lo), shown(hi))
        } else {
            format!("a finite number in [{}, {}] {unit}", shown(lo), shown(hi))
        };
        if value.is_nan() {
            self.fail(field, "is NaN", range, "write a number");
            false
        } else if !value.is_finite() {
            self.fail(
                field,
                format!("is {}", shown(value)),
                range,
                "write a finite number",
            );
            false
        } else if value < lo || value > hi {
            self.fail(field, format!("is {}", shown(value)), range, "");
            false
        } else {
            true
        }
    }

    /// Check that `value` is finite and strictly positive. Returns whether it passed.
    pub fn positive(&mut self, field: &str, value: f64, unit: &str) -> bool {
        let expected = if unit.is_empty() {
            "a finite number > 0".to_string()
        } else {
            format!("a finite number > 0 {unit}")
        };
        if !value.is_finite() || value <= 0.0 {
            let problem = if value.is_nan() {
                "is NaN".to_string()
            } else {
                format!("is {}", shown(value))
            };
            self.fail(field, problem, expected, "");
            false
        } else {
            true
        }
    }

    pub fn is_ok(&self) -> bool {
        self.violations.is_empty()
    }
}

/// ` (hint: ...)` after an error's text, or nothing for an empty hint (the layout of
/// [`Violation`]'s Display).
pub fn hint_note(hint: &str) -> String {
    if hint.is_empty() {
        String::new()
    } else {
        format!(" (hint: {hint})")
    }
}

/// How an engine's error maps to the CLI's exit code: 2 when the user can fix it (the
/// scenario, a file it names, a flag), 1 for an internal failure.
pub trait ExitCode: std::error::Error {
    /// The user can fix it by changing the scenario, a file or a flag.
    fn is_bad_input(&self) -> bool;
    /// 2 for bad input, 1 otherwise.
    fn exit_code(&self) -> i32 {
        if self.is_bad_input() {
            2
        } else {
            1
        }
    }
}

/// A scenario (or part of one) that can check its own values after parsing.
pub trait Validate {
    /// Push every violation found into `c`; use `c.at(..)` for nested parts.
    fn validate(&self, c: &mut Checker);
}
