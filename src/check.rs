//! Check lines shared by every workbench: a measured figure, a bound, the rule comparing
//! them, the unit and the basis of the bound (where it comes from: a closed form, a
//! truncation-error estimate, a report table). A workbench's report keeps two lists: the
//! `checks` that gate its verdict, and the report's own `claims`, checked but not gating.
//!
//! The text rendering of a line is [`CheckLine::bound_text`] / [`crate::report::check_line`],
//! so the table, the TUI and the recorder print a check the same way.

use serde::{Deserialize, Serialize};

/// How a check compares `measured` with `bound`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Rule {
    /// measured <= bound.
    AtMost,
    /// measured >= bound.
    AtLeast,
    /// |measured - target| <= bound.
    Near { target: f64 },
}

/// One pass/fail line: what was measured, against what, in which unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckLine {
    pub name: String,
    pub measured: f64,
    pub bound: f64,
    pub rule: Rule,
    pub unit: String,
    /// `measured` is finite and satisfies `rule` against `bound`.
    pub passed: bool,
    /// Where the bound comes from.
    pub basis: String,
}

impl CheckLine {
    /// A line; `passed` follows from the rule (a non-finite measurement never passes).
    pub fn new(name: &str, measured: f64, rule: Rule, bound: f64, unit: &str, basis: &str) -> Self {
        let passed = measured.is_finite()
            && match &rule {
                Rule::AtMost => measured <= bound,
                Rule::AtLeast => measured >= bound,
                Rule::Near { target } => (measured - target).abs() <= bound,
            };
        Self {
            name: name.into(),
            measured,
            bound,
            rule,
            unit: unit.into(),
            passed,
            basis: basis.into(),
        }
    }

    /// `measured <= bound`.
    pub fn at_most(name: &str, measured: f64, bound: f64, unit: &str, basis: &str) -> Self {
        Self::new(name, measured, Rule::AtMost, bound, unit, basis)
    }

    /// `measured >= bound`.
    pub fn at_least(name: &str, measured: f64, bound: f64, unit: &str, basis: &str) -> Self {
        Self::new(name, measured, Rule::AtLeast, bound, unit, basis)
    }

    /// `|measured - target| <= tol`.
    pub fn near(name: &str, measured: f64, target: f64, tol: f64, unit: &str, basis: &str) -> Self {
        Self::new(name, measured, Rule::Near { target }, tol, unit, basis)
    }

    /// The bound as text with `fmt` for numbers: `≤ 3 s`, `≥ 1.8`, `|x − 13| ≤ 1.5 s`.
    pub fn bound_text(&self, fmt: impl Fn(f64) -> String) -> String {
        let u = self.unit_suffix();
        match &self.rule {
            Rule::AtMost => format!("≤ {}{u}", fmt(self.bound)),
            Rule::AtLeast => format!("≥ {}{u}", fmt(self.bound)),
            Rule::Near { target } => format!("|x − {}| ≤ {}{u}", fmt(*target), fmt(self.bound)),
        }
    }

    /// ` unit`, or nothing for a dimensionless figure.
    pub fn unit_suffix(&self) -> String {
        if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        }
    }
}

/// A named figure reported alongside the checks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Figure {
    pub name: String,
    pub value: f64,
    pub unit: String,
}

impl Figure {
    pub fn new(name: &str, value: f64, unit: &str) -> Self {
        Self {
            name: name.into(),
            value,
            unit: unit.into(),
        }
    }
}

/// Checks that gate, claims that inform, and figures: the common body of a workbench's
/// verification report (a tether validation case, a quad-trap design check, ...).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Checks {
    /// Checks that gate `passed`.
    pub checks: Vec<CheckLine>,
    /// The report's own claims, checked but not gating.
    pub claims: Vec<CheckLine>,
    pub figures: Vec<Figure>,
}

impl Checks {
    pub fn fig(&mut self, name: &str, value: f64, unit: &str) {
        self.figures.push(Figure::new(name, value, unit));
    }
    /// All gating checks passed (vacuously true when there are none).
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }
    /// Names of the gating checks that failed.
    pub fn failed(&self) -> Vec<String> {
        self.checks
            .iter()
            .filter(|c| !c.passed)
            .map(|c| c.name.clone())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_compare_as_documented() {
        assert!(CheckLine::at_most("a", 1.0, 1.0, "", "").passed);
        assert!(!CheckLine::at_most("a", 1.0 + 1e-12, 1.0, "", "").passed);
        assert!(CheckLine::at_least("a", 2.0, 1.0, "", "").passed);
        assert!(!CheckLine::at_least("a", 0.5, 1.0, "", "").passed);
        assert!(CheckLine::near("a", 12.9, 13.0, 0.2, "s", "").passed);
        assert!(!CheckLine::near("a", 12.7, 13.0, 0.2, "s", "").passed);
        // A NaN never passes, whatever the rule.
        assert!(!CheckLine::at_least("a", f64::NAN, f64::NEG_INFINITY, "", "").passed);
        assert!(!CheckLine::at_most("a", f64::INFINITY, f64::INFINITY, "", "").passed);
    }

    #[test]
    fn bound_text_names_the_unit() {
        let c = CheckLine::near("T", 12.9, 13.0, 1.5, "s", "");
        assert_eq!(c.bound_text(|x| format!("{x}")), "|x − 13| ≤ 1.5 s");
        let d = CheckLine::at_most("e", 0.1, 0.2, "", "");
        assert_eq!(d.bound_text(|x| format!("{x}")), "≤ 0.2");
    }
}
