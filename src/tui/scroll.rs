//! Scrolling for every table and text view, with the same keys (the app's j/k, PgUp/PgDn,
//! g/G move the view's selection, `TabView::sel(view)`), and a visible sign that a view
//! scrolls: a scrollbar on the right border and "rows 12-30 of 64 · j/k PgUp/PgDn g/G" in
//! the bottom border, both only when the rows do not all fit.
//!
//! A text view treats its selection as the first line shown; it wraps its lines itself, so
//! the line count is exact, and remembers in a [`Viewport`] how many fitted at the last
//! frame, so that `Tab::rows` clamps the selection to offsets that move the view
//! (`Viewport::rows`). A table view keeps its selected row (ratatui scrolls to it) and draws
//! through [`table`] for the same bar and tag.

use std::cell::Cell;

use ratatui::layout::{Margin, Rect};
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{
    Block, List, ListState, Paragraph, Scrollbar, ScrollbarOrientation, ScrollbarState, Table,
    TableState,
};
use ratatui::Frame;

/// What the last frame of a scrolled text view showed: how many lines fitted and how many
/// there are (after wrapping). Keep one per view in the tab; `draw` takes `&self`, hence the
/// cells.
#[derive(Debug, Default)]
pub struct Viewport {
    shown: Cell<usize>,
    total: Cell<usize>,
}

impl Viewport {
    /// How many first-line offsets move the view (what `Tab::rows` returns for it): 1 when
    /// everything fits, 0 before the first frame.
    pub fn rows(&self) -> usize {
        let (shown, total) = (self.shown.get(), self.total.get());
        if total == 0 {
            0
        } else {
            total.saturating_sub(shown.max(1)) + 1
        }
    }
    /// The first line shown for a selection `offset` (the last page at most).
    pub fn clamp(&self, offset: usize) -> usize {
        offset.min(self.rows().saturating_sub(1))
    }
}

/// "rows 12-30 of 64 · j/k PgUp/PgDn g/G" (1-based, inclusive) when `shown < total`, else
/// empty: for a view's bottom border.
pub fn tag(first: usize, shown: usize, total: usize) -> String {
    if shown >= total || total == 0 {
        return String::new();
    }
    let last = (first + shown).min(total);
    format!(" rows {}-{last} of {total} · j/k PgUp/PgDn g/G ", first + 1)
}

/// A vertical scrollbar on the right border of `area` (inside its corners) when `shown <
/// total`; `first` is the first row shown.
pub fn scrollbar(f: &mut Frame, area: Rect, first: usize, shown: usize, total: usize) {
    if shown >= total || area.height < 3 {
        return;
    }
    let mut st = ScrollbarState::new(total.saturating_sub(shown) + 1)
        .position(first)
        .viewport_content_length(shown);
    f.render_stateful_widget(
        Scrollbar::new(ScrollbarOrientation::VerticalRight)
            .begin_symbol(None)
            .end_symbol(None),
        area.inner(Margin {
            vertical: 1,
            horizontal: 0,
        }),
        &mut st,
    );
}

/// Draw `lines` in `block` from line `offset` (clamped to the last page), wrapped at word
/// boundaries to the inner width, with the scrollbar and the position tag; records the
/// viewport in `vp`. Returns the first line shown.
pub fn text(
    f: &mut Frame,
    area: Rect,
    block: Block<'_>,
    lines: Vec<Line<'_>>,
    offset: usize,
    vp: &Viewport,
) -> usize {
    let inner = block.inner(area);
    let width = inner.width.max(1) as usize;
    let wrapped: Vec<Line> = lines.iter().flat_map(|l| wrap(l, width)).collect();
    vp.shown.set(inner.height as usize);
    vp.total.set(wrapped.len());
    let first = vp.clamp(offset);
    let shown = inner.height as usize;
    let t = tag(first, shown, wrapped.len());
    let block = if t.is_empty() {
        block
    } else {
        block.title_bottom(Line::from(t).right_aligned())
    };
    let visible: Vec<Line> = wrapped.into_iter().skip(first).take(shown).collect();
    f.render_widget(Paragraph::new(visible).block(block), area);
    scrollbar(f, area, first, shown, vp.total.get());
    first
}

/// Draw a table whose selected row is `selected` (of `total`), with `header` rows above
/// the body (a header plus its bottom margin), inside `block`, with the scrollbar and the
/// position tag.
pub fn table(
    f: &mut Frame,
    area: Rect,
    block: Block<'_>,
    t: Table<'_>,
    header: usize,
    selected: usize,
    total: usize,
) {
    let inner = block.inner(area);
    let mut st = TableState::default().with_selected(Some(selected.min(total.saturating_sub(1))));
    f.render_stateful_widget(t, inner, &mut st);
    let shown = (inner.height as usize).saturating_sub(header);
    let first = st.offset();
    let tg = tag(first, shown, total);
    let block = if tg.is_empty() {
        block
    } else {
        block.title_bottom(Line::from(tg).right_aligned())
    };
    f.render_widget(block, area);
    scrollbar(f, area, first, shown, total);
}

/// Draw a list whose selected item is `selected` (of `total`, one line each) inside
/// `block`, with the scrollbar and the position tag.
pub fn list(
    f: &mut Frame,
    area: Rect,
    block: Block<'_>,
    l: List<'_>,
    selected: usize,
    total: usize,
) {
    let inner = block.inner(area);
    let mut st = ListState::default().with_selected(Some(selected.min(total.saturating_sub(1))));
    f.render_stateful_widget(l, inner, &mut st);
    let shown = inner.height as usize;
    let first = st.offset();
    let tg = tag(first, shown, total);
    let block = if tg.is_empty() {
        block
    } else {
        block.title_bottom(Line::from(tg).right_aligned())
    };
    f.render_widget(block, area);
    scrollbar(f, area, first, shown, total);
}

/// `line` broken into lines of at most `width` columns, at spaces where it can (a word
/// longer than the width is broken inside), each piece keeping its spans' styles.
pub fn wrap<'a>(line: &Line<'a>, width: usize) -> Vec<Line<'a>> {
    let cells: Vec<(char, Style)> = line
        .spans
        .iter()
        .flat_map(|s| {
            let st = line.style.patch(s.style);
            s.content.chars().map(move |c| (c, st))
        })
        .collect();
    if cells.len() <= width {
        return vec![line.clone()];
    }
    let mut out = Vec::new();
    let mut start = 0;
    while start < cells.len() {
        let end = (start + width).min(cells.len());
        let cut = if end == cells.len() {
            end
        } else {
            // The last space inside the piece, if it is not the first cell.
            match cells[start..=end].iter().rposition(|c| c.0 == ' ') {
                Some(k) if k > 0 => start + k,
                _ => end,
            }
        };
        out.push(to_line(&cells[start..cut]));
        start = cut;
        // The space the line broke at starts no line.
        if start < cells.len() && cells[start].0 == ' ' {
            start += 1;
        }
    }
    out
}

fn to_line(cells: &[(char, Style)]) -> Line<'static> {
    let mut spans: Vec<Span> = Vec::new();
    let mut cur = String::new();
    let mut st = cells.first().map(|c| c.1).unwrap_or_default();
    for &(c, s) in cells {
        if s != st {
            spans.push(Span::styled(std::mem::take(&mut cur), st));
            st = s;
        }
        cur.push(c);
    }
    spans.push(Span::styled(cur, st));
    Line::from(spans)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text_of(l: &Line) -> String {
        l.spans.iter().map(|s| s.content.as_ref()).collect()
    }

    #[test]
    fn wraps_at_spaces_and_keeps_every_character() {
        let l = Line::raw("goodness of fit 0.123 and 45.678 samples");
        let w: Vec<String> = wrap(&l, 16).iter().map(text_of).collect();
        assert!(w.iter().all(|s| s.chars().count() <= 16), "{w:?}");
        assert_eq!(w[0], "goodness of fit");
        // No number is split across lines.
        let joined = w.join(" ");
        assert_eq!(joined, "goodness of fit 0.123 and 45.678 samples");
    }

    #[test]
    fn viewport_rows_are_the_offsets_that_move() {
        let vp = Viewport::default();
        assert_eq!(vp.rows(), 0);
        vp.shown.set(10);
        vp.total.set(25);
        assert_eq!(vp.rows(), 16);
        assert_eq!(vp.clamp(99), 15);
        vp.total.set(4);
        assert_eq!(vp.rows(), 1);
    }

    #[test]
    fn tag_only_when_it_does_not_fit() {
        assert_eq!(tag(0, 10, 10), "");
        assert_eq!(tag(11, 19, 64), " rows 12-30 of 64 · j/k PgUp/PgDn g/G ");
    }
}
