//! Numbers that are never cut: a value formatted to fit a given number of characters (axis
//! labels, narrow cells), and values with SI prefixes. A narrow place gets fewer digits or a
//! prefix, never a truncated string ("-1.00e-1" for −1.00e-12, "15." for 15.14 s).

/// `x` in at most `width` characters, as precise as fits: fixed point with up to 4
/// significant digits when 1e-3 ≤ |x| < 1e5, else scientific with 2, 1 or 0 mantissa
/// decimals; when nothing fits, the shortest form (scientific, no decimals), which is longer
/// than `width` rather than cut. `fit(-1e-12, 8)` is `"-1.0e-12"`, `fit(15.14, 4)` is
/// `"15.1"`, `fit(15.14, 2)` is `"15"`.
pub fn fit(x: f64, width: usize) -> String {
    let mut last = String::new();
    for c in candidates(x) {
        if c.chars().count() <= width {
            return c;
        }
        last = c;
    }
    last
}

/// The forms of `x` from the most to the least precise (see [`fit`]).
fn candidates(x: f64) -> Vec<String> {
    if x == 0.0 || !x.is_finite() {
        return vec![format!("{x}")];
    }
    let a = x.abs();
    let mut out = Vec::new();
    if (1e-3..1e5).contains(&a) {
        // Digits before the point: 4 significant digits at most, then fewer.
        let int_digits = a.log10().floor() as i32 + 1;
        for sig in (1..=4).rev() {
            let d = (sig - int_digits).clamp(0, 6) as usize;
            let s = format!("{x:.d$}");
            if out.last() != Some(&s) {
                out.push(s);
            }
        }
    }
    for d in (0..=2).rev() {
        out.push(format!("{x:.d$e}"));
    }
    out
}

/// `x` with an SI prefix (k, M, G, T; m, µ, n, p) on `unit` and `sig` significant digits:
/// `si(15_140.0, "m", 3)` is `"15.1 km"`, `si(0.0123, "s", 2)` is `"12 ms"`. Values from 1
/// to 1000 take no prefix; 0 and non-finite values print as they are.
pub fn si(x: f64, unit: &str, sig: usize) -> String {
    const UP: [&str; 5] = ["", "k", "M", "G", "T"];
    const DOWN: [&str; 5] = ["", "m", "µ", "n", "p"];
    if x == 0.0 || !x.is_finite() {
        return format!("{x} {unit}");
    }
    let e3 = (x.abs().log10() / 3.0).floor() as i32;
    let (prefix, scale) = if e3 >= 0 {
        let k = (e3 as usize).min(UP.len() - 1);
        (UP[k], 1e3f64.powi(k as i32))
    } else {
        let k = ((-e3) as usize).min(DOWN.len() - 1);
        (DOWN[k], 1e3f64.powi(-(k as i32)))
    };
    let m = x / scale;
    let int_digits = (m.abs().log10().floor() as i32 + 1).max(1);
    let d = (sig as i32 - int_digits).max(0) as usize;
    format!("{m:.d$} {prefix}{unit}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_keeps_the_exponent() {
        assert_eq!(fit(-1.0e-12, 9), "-1.00e-12");
        assert_eq!(fit(-1.0e-12, 8), "-1.0e-12");
        assert_eq!(fit(-1.0e-12, 6), "-1e-12");
        // Too narrow for any form: longer, never cut.
        assert_eq!(fit(-1.0e-12, 3), "-1e-12");
    }

    #[test]
    fn fit_drops_decimals_first() {
        assert_eq!(fit(15.14, 10), "15.14");
        assert_eq!(fit(15.14, 4), "15.1");
        assert_eq!(fit(15.14, 2), "15");
        assert_eq!(fit(1234.6, 4), "1235");
        assert_eq!(fit(123_456.0, 7), "1.23e5");
    }

    #[test]
    fn si_prefixes() {
        assert_eq!(si(15_140.0, "m", 3), "15.1 km");
        assert_eq!(si(0.0123, "s", 2), "12 ms");
        assert_eq!(si(-2.5e-7, "m", 2), "-250 nm");
        assert_eq!(si(512.0, "N", 3), "512 N");
        assert_eq!(si(2.0e15, "J", 2), "2000 TJ");
    }
}
