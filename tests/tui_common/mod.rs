//! Shared helpers of the TUI tests: the repository root, insta settings for the top-level
//! `snapshots/`, a key press, and the screen text of the app drawn on ratatui's TestBackend.
#![allow(dead_code)]

use std::path::PathBuf;

use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;

use mxer::tui::app::App;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Snapshots live in the top-level `snapshots/`, named without the module prefix.
pub fn settings() -> insta::Settings {
    let mut s = insta::Settings::clone_current();
    s.set_snapshot_path(root().join("snapshots"));
    s.set_prepend_module_to_snapshot(false);
    s
}

/// The app drawn at `w`×`h`, one line per row, trailing spaces trimmed.
pub fn screen(app: &App, w: u16, h: u16) -> String {
    let mut term = Terminal::new(TestBackend::new(w, h)).unwrap();
    term.draw(|f| mxer::tui::draw::draw(f, app)).unwrap();
    let buf = term.backend().buffer();
    let mut out = String::new();
    for y in 0..h {
        let line: String = (0..w).map(|x| buf[(x, y)].symbol().to_string()).collect();
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// One key press, no modifiers.
pub fn key(app: &mut App, code: KeyCode) {
    app.on_key(KeyEvent::new(code, KeyModifiers::NONE));
}

/// The numbers on a screen, each with its label: the last two words before it on its line
/// (inside the same box), or "" when none. A token is a run of digits with an optional
/// sign, decimal point and exponent; identifiers that end in digits (`qt1`, `case2`) are not
/// numbers. Returns (label, number text, the character after it).
pub fn numbers(screen: &str) -> Vec<(String, String, char)> {
    let mut out = Vec::new();
    for line in screen.lines() {
        let c: Vec<char> = line.chars().collect();
        let mut i = 0;
        let mut words: Vec<String> = Vec::new();
        let mut word = String::new();
        while i < c.len() {
            let ch = c[i];
            let prev = if i > 0 { c[i - 1] } else { ' ' };
            let starts = ch.is_ascii_digit()
                || (ch == '-' && c.get(i + 1).is_some_and(|d| d.is_ascii_digit()));
            if starts && !(prev.is_alphanumeric() || prev == '_' || prev == '.') {
                let mut j = i + 1;
                while j < c.len() {
                    let d = c[j];
                    let exp = (d == 'e' || d == 'E')
                        && c.get(j + 1).is_some_and(|n| {
                            n.is_ascii_digit()
                                || (*n == '-' && c.get(j + 2).is_some_and(|m| m.is_ascii_digit()))
                        });
                    if d.is_ascii_digit() || d == '.' || exp {
                        j += if exp && c[j + 1] == '-' { 2 } else { 1 };
                    } else {
                        break;
                    }
                }
                let after = c.get(j).copied().unwrap_or('\n');
                if word.chars().count() >= 2 {
                    words.push(std::mem::take(&mut word));
                }
                word.clear();
                let n = words.len();
                let braille = |ch: char| ('\u{2800}'..='\u{28ff}').contains(&ch);
                let label = if braille(prev) || braille(after) {
                    "\u{2800}".to_string()
                } else {
                    words[n.saturating_sub(2)..].join(" ")
                };
                out.push((label, c[i..j].iter().collect(), after));
                i = j;
                continue;
            }
            if "│┌┐└┘║".contains(ch) {
                words.clear();
                word.clear();
            } else if ch.is_alphabetic() || ch == '|' || ch == '/' {
                word.push(ch);
            } else if !word.is_empty() {
                if word.chars().count() >= 2 {
                    words.push(std::mem::take(&mut word));
                } else {
                    word.clear();
                }
            }
            i += 1;
        }
    }
    out
}

/// Whether `short` (a number as printed in less room) is `full` rounded to the digits
/// `short` shows: its last decimal of the mantissa, at its exponent.
pub fn rounds_to(full: &str, short: &str) -> bool {
    let (Ok(f), Ok(s)) = (full.parse::<f64>(), short.parse::<f64>()) else {
        return false;
    };
    let (mant, exp) = match short.find(['e', 'E']) {
        Some(k) => (&short[..k], short[k + 1..].parse::<i32>().unwrap_or(0)),
        None => (short, 0),
    };
    let decimals = mant.find('.').map_or(0, |k| mant.len() - k - 1) as i32;
    let half = 0.5 * 10f64.powi(exp - decimals);
    (f - s).abs() <= half * (1.0 + 1e-9) + 1e-300
}

/// Every number of `narrow` (the app drawn at 80×24), matched by its label, equals a number
/// of `wide` (the same app at 160×24) with that label, rounded to the digits shown; and no
/// number ends in a cut (a point at a box edge or the line's end). Labels the wide screen
/// does not show (laid out differently) are skipped; a number with no label (a wrapped
/// row's continuation) may match any of the wide screen's numbers. Returns the
/// failures, one line each.
pub fn numbers_uncut(narrow: &str, wide: &str) -> Vec<String> {
    let wide_nums = numbers(wide);
    let mut bad = Vec::new();
    for (label, num, after) in numbers(narrow) {
        if num.ends_with('.') && "│┐┘║\n█".contains(after) {
            bad.push(format!("`{num}` after `{label}` is cut at the edge"));
            continue;
        }
        // A canvas label (bar numbers drawn among the Braille dots) is a picture, not a
        // number of a table.
        if label == "\u{2800}" {
            continue;
        }
        // The scroll position tag and a canvas's stretch ("not to scale: y ×8.45") depend on
        // the room shown, not on the data.
        if label == "rows" || label.ends_with("rows of") || label.ends_with("to scale") {
            continue;
        }
        // A number with no label (a wrapped row's continuation) may be any of the wide's.
        let same: Vec<&String> = wide_nums
            .iter()
            .filter(|(l, _, _)| label.is_empty() || *l == label)
            .map(|(_, n, _)| n)
            .collect();
        if same.is_empty() {
            continue;
        }
        let shown = num.trim_end_matches('.');
        if !same.iter().any(|w| **w == num || rounds_to(w, shown)) {
            bad.push(format!(
                "`{num}` after `{label}` matches none of the wide screen's {same:?}"
            ));
        }
    }
    bad
}
