//! Number and check formatting shared by every workbench's text rendering.

use crate::check::{CheckLine, Rule};

/// `Some(x)` to `decimals`, `None` as "-"; a number of 1e9 or more in scientific notation
/// (1e300 to 3 decimals was 304 characters).
pub fn fmt_opt(v: Option<f64>, decimals: usize) -> String {
    v.map_or("-".to_string(), |x| {
        if x.abs() >= 1e9 {
            format!("{x:.decimals$e}")
        } else {
            format!("{x:.decimals$}")
        }
    })
}

/// Significant-figure formatting for engineering numbers (6 significant digits).
pub fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-3..1e6).contains(&a) {
        let decimals = (5 - a.log10().floor() as i32).clamp(0, 9) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.5e}")
    }
}

/// One check as a line: `PASS  name: measured 12.9 s (|x − 13| ≤ 1.5 s) — basis`.
pub fn check_line(k: &CheckLine) -> String {
    let tag = if k.passed { "PASS" } else { "FAIL" };
    let u = if k.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", k.unit)
    };
    let bound = match &k.rule {
        Rule::AtMost => format!("≤ {}{u}", sig(k.bound)),
        Rule::AtLeast => format!("≥ {}{u}", sig(k.bound)),
        Rule::Near { target } => format!("|x − {}| ≤ {}{u}", sig(*target), sig(k.bound)),
    };
    let basis = if k.basis.is_empty() {
        String::new()
    } else {
        format!(" — {}", k.basis)
    };
    format!("{tag}  {}: {}{u} ({bound}){basis}", k.name, sig(k.measured))
}

#[cfg(test)]
mod tests {
    #[test]
    fn large_numbers_stay_short() {
        assert_eq!(super::fmt_opt(Some(1e300), 3), "1.000e300");
        assert_eq!(super::fmt_opt(Some(0.1234), 3), "0.123");
        assert_eq!(super::sig(1e300), "1.00000e300");
        assert_eq!(crate::validate::shown(1e300), "1e300");
        assert_eq!(crate::validate::shown(0.5), "0.5");
        assert_eq!(crate::validate::shown(1e12), "1e12");
        assert_eq!(crate::validate::shown(12.0), "12");
    }
}
