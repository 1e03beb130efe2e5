//! The picker's fuzzy match, in the manner of fzf: the query's characters must appear in
//! order (case-insensitive); a match scores more when its characters are consecutive, start
//! a word (after `_`, `-`, `.`, a space or a digit boundary) or start the text, and less for
//! every character skipped and for a longer text. So `rma` ranks `rma.ron` above
//! `case2_rma_convergence.ron`, and `qt1` finds `quadtrap_qt1.ron`.

const MATCH: i64 = 16;
const CONSECUTIVE: i64 = 8;
const WORD_START: i64 = 10;
const TEXT_START: i64 = 20;
const GAP: i64 = 1;

/// The score of `query` in `text`, or `None` when its characters do not all appear in
/// order. An empty query matches everything with score 0.
pub fn score(query: &str, text: &str) -> Option<i64> {
    let q: Vec<char> = query.to_lowercase().chars().filter(|c| *c != ' ').collect();
    if q.is_empty() {
        return Some(0);
    }
    let t: Vec<char> = text.to_lowercase().chars().collect();
    // Try every start of the first character; from each, take the greedy alignment and
    // keep the best (enough for file names and one-line descriptions).
    let mut best: Option<i64> = None;
    for start in (0..t.len()).filter(|&i| t[i] == q[0]) {
        let mut s = 0i64;
        let mut pos = start;
        let mut prev: Option<usize> = None;
        let mut ok = true;
        for &c in &q {
            let Some(k) = (pos..t.len()).find(|&k| t[k] == c) else {
                ok = false;
                break;
            };
            s += MATCH;
            if k == 0 {
                s += TEXT_START;
            }
            if k == 0 || is_boundary(t[k - 1], t[k]) {
                s += WORD_START;
            }
            match prev {
                Some(p) if k == p + 1 => s += CONSECUTIVE,
                Some(p) => s -= GAP * (k - p - 1) as i64,
                None => {}
            }
            prev = Some(k);
            pos = k + 1;
        }
        if ok {
            best = Some(best.map_or(s, |b| b.max(s)));
        }
    }
    best.map(|s| s - t.len() as i64 / 4)
}

fn is_boundary(before: char, c: char) -> bool {
    matches!(before, '_' | '-' | '.' | ' ' | '/' | '(' | ',')
        || (before.is_ascii_digit() != c.is_ascii_digit())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_name_beats_a_word_inside_a_longer_one() {
        let a = score("rma", "rma.ron").unwrap();
        let b = score("rma", "case2_rma_convergence.ron").unwrap();
        assert!(a > b, "{a} {b}");
    }

    #[test]
    fn order_matters_and_case_does_not() {
        assert!(score("qt1", "quadtrap_qt1.ron").is_some());
        assert!(score("QT1", "quadtrap_qt1.ron").is_some());
        assert!(score("1tq", "quadtrap_qt1.ron").is_none());
        assert_eq!(score("", "anything"), Some(0));
    }

    #[test]
    fn consecutive_beats_scattered() {
        let a = score("cap", "capture_quick.ron").unwrap();
        let b = score("cap", "case_a_p.ron").unwrap();
        assert!(a > b, "{a} {b}");
    }
}
