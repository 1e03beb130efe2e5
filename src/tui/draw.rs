//! Drawing: frame layout (tab bar, view bar, body, status and hint lines) and overlays
//! (help, scenario picker). Each tab draws its own body (`Tab::draw`).

use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, LineGauge, List, ListItem, ListState, Paragraph, Wrap};
use ratatui::Frame;

use super::app::{App, PickerRow};
use super::keys::{tab_help_lines, Action};

pub fn draw(f: &mut Frame, app: &App) {
    let [top, views, body, status, hints] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(1),
        Constraint::Min(3),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(f.area());

    f.render_widget(Paragraph::new(top_line(app, top.width as usize)), top);

    let mut vs = Vec::new();
    for (k, v) in app.views().iter().enumerate() {
        let st = if k == app.view().view {
            Style::new().reversed().bold()
        } else {
            Style::new().dim()
        };
        vs.push(Span::styled(format!(" {} {} ", k + 1, v), st));
    }
    f.render_widget(Paragraph::new(Line::from(vs)), views);

    app.draw_tab(f, body);

    // Status line: a question to answer, the progress gauge while running, else the last
    // message.
    if let Some(p) = &app.prompt {
        f.render_widget(
            Paragraph::new(p.line()).style(Style::new().fg(Color::Cyan).bold()),
            status,
        );
    } else if app.confirm_quit {
        f.render_widget(
            Paragraph::new(app.status.clone()).style(Style::new().fg(Color::Yellow).bold()),
            status,
        );
    } else if let Some(r) = &app.running {
        // One model for every tab (crate::jobs::Progress): the phase, its fraction, one
        // ETA; the tab adds what it counts and its own keys (or "x cancel").
        let (extra, keys, _) = app.status_extra().unwrap_or_default();
        let keys = if keys.contains("x cancel") {
            keys
        } else {
            format!(" · x cancel{keys}")
        };
        // The longest form that fits: the keys go first, then the wall time (never a cut
        // number).
        let now = std::time::Instant::now();
        let w = status.width as usize;
        let label = [
            format!("{}{keys}", r.progress.label(&extra, true, now)),
            r.progress.label(&extra, true, now),
            r.progress.label(&extra, false, now),
            r.progress.label("", false, now),
        ]
        .into_iter()
        .find(|l| l.chars().count() < w)
        .unwrap_or_else(|| r.progress.label("", false, now));
        let g = LineGauge::default()
            .filled_style(Style::new().fg(Color::Cyan))
            .label(label)
            .ratio(r.progress.fraction.clamp(0.0, 1.0));
        f.render_widget(g, status);
    } else {
        let mut s = vec![];
        if app.record {
            s.push(Span::styled(
                " REC ",
                Style::new().bg(Color::Red).fg(Color::White).bold(),
            ));
            s.push(Span::raw(" "));
        }
        s.push(Span::raw(app.status.clone()));
        f.render_widget(Paragraph::new(Line::from(s)), status);
    }
    let tab_hint = app.tabs[app.active].tab.hint();
    let hint = if app.picker.is_some() {
        "type to filter · ↑↓/^n^p:move Enter:run [ ]:tab Esc:clear/close ^C:quit".to_string()
    } else {
        // The longest hint that fits the width: the rarer keys give way first.
        let w = hints.width as usize;
        let parts = |drop: usize| -> String {
            let mut v = vec!["?:help", "o:open", "Enter:run", "Tab:view", "j/k:move"];
            if !tab_hint.is_empty() {
                v.push(tab_hint);
            }
            v.extend(["R:rec", "x:cancel", "q:quit"]);
            for name in ["Tab:view", "R:rec", "Enter:run", "o:open"]
                .iter()
                .take(drop)
            {
                v.retain(|p| p != name);
            }
            v.join(" ")
        };
        (0..=4)
            .map(parts)
            .find(|h| h.chars().count() <= w)
            .unwrap_or_else(|| parts(4))
    };
    f.render_widget(Paragraph::new(hint).style(Style::new().dim()), hints);

    if app.picker.is_some() {
        draw_picker(f, app);
    }
    if app.help {
        draw_help(f, app);
    }
}

/// The top line: " mxer ", the tabs, and the scenario's name. When it does not fit, the
/// other tabs shrink to their first word, then to their number, and the name gives way to
/// the file's name, so neither is cut.
fn top_line(app: &App, width: usize) -> Line<'static> {
    let name = app.current_entry().map(|e| {
        (
            e.loaded
                .as_ref()
                .map(|s| s.name().to_string())
                .unwrap_or_else(|_| e.file_name()),
            e.file_name(),
        )
    });
    let label = |level: usize, k: usize, title: &'static str, active: bool| -> String {
        match (level, active) {
            (0, _) | (_, true) => format!("[{title}]"),
            (1, false) => format!("[{}]", title.split_whitespace().next().unwrap_or(title)),
            _ => format!("[{}]", k + 1),
        }
    };
    let build = |level: usize, show: Option<&str>| -> Line<'static> {
        let mut spans = vec![Span::styled(" mxer ", Style::new().bold().reversed())];
        for (k, slot) in app.tabs.iter().enumerate() {
            let w = slot.tab.id();
            let active = w == app.tab();
            let st = if active {
                Style::new().bold().fg(Color::Cyan)
            } else {
                Style::new()
            };
            spans.push(Span::raw(" "));
            spans.push(Span::styled(label(level, k, w.title(), active), st));
        }
        if let Some(n) = show {
            spans.push(Span::raw(format!("  {n}")));
        }
        Line::from(spans)
    };
    let fits = |l: &Line| l.width() <= width;
    let Some((full, file)) = name else {
        return (0..3)
            .map(|lv| build(lv, None))
            .find(fits)
            .unwrap_or_else(|| build(2, None));
    };
    for n in [full.as_str(), file.as_str()] {
        if let Some(l) = (0..3).map(|lv| build(lv, Some(n))).find(fits) {
            return l;
        }
    }
    build(2, Some(&file))
}

fn centered(area: Rect, w: u16, h: u16) -> Rect {
    let w = w.min(area.width);
    let h = h.min(area.height);
    Rect {
        x: area.x + (area.width - w) / 2,
        y: area.y + (area.height - h) / 2,
        width: w,
        height: h,
    }
}

fn draw_help(f: &mut Frame, app: &App) {
    let general = app.keymap.help_lines();
    let tab = app.tabs[app.active].tab.as_ref();
    let own = tab_help_lines(tab.keys());
    let h = general.len().max(own.len() + 1) as u16 + 2;
    let area = centered(f.area(), 80, h);
    f.render_widget(Clear, area);
    let block = Block::bordered().title(" keys (any key closes) ");
    let inner = block.inner(area);
    f.render_widget(block, area);
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(52), Constraint::Percentage(48)]).areas(inner);
    let render = |items: &[(String, &str)], kw: usize| -> Vec<Line<'static>> {
        items
            .iter()
            .map(|(k, d)| {
                Line::from(vec![
                    Span::styled(format!("{k:<kw$}"), Style::new().bold()),
                    Span::raw(d.to_string()),
                ])
            })
            .collect()
    };
    f.render_widget(Paragraph::new(render(&general, 14)), left);
    let mut t = vec![Line::from(format!("{} tab", tab.id().title()))
        .bold()
        .underlined()];
    if own.is_empty() {
        t.push(Line::from("(no keys of its own)").dim());
    }
    t.extend(render(&own, 4));
    f.render_widget(Paragraph::new(t), right);
}

fn draw_picker(f: &mut Frame, app: &App) {
    let area = centered(
        f.area(),
        f.area().width.saturating_sub(4).max(20),
        f.area().height.saturating_sub(4).max(5),
    );
    f.render_widget(Clear, area);
    if app.entries.is_empty() {
        f.render_widget(
            Paragraph::new("no scenario files found; start with: mxer tui path/to/file.ron")
                .wrap(Wrap { trim: true })
                .block(Block::bordered().title(" scenarios ")),
            area,
        );
        return;
    }
    let Some(p) = &app.picker else { return };
    let w = area.width.saturating_sub(4) as usize;
    let rows = app.picker_rows(&p.filter);
    let name_w = app
        .entries
        .iter()
        .map(|e| e.file_name().chars().count())
        .max()
        .unwrap_or(20)
        .min(30);
    let mut selected = None;
    let mut k = 0usize;
    let items: Vec<ListItem> = rows
        .iter()
        .enumerate()
        .map(|(r, row)| match row {
            PickerRow::Header(g) => {
                let t = g.map_or("invalid files", |w| w.title());
                ListItem::new(format!("── {t} ")).style(Style::new().bold().fg(Color::Cyan))
            }
            PickerRow::Entry(i) => {
                if k == p.sel {
                    selected = Some(r);
                }
                k += 1;
                let e = &app.entries[*i];
                let (text, st) = match &e.loaded {
                    Ok(s) => (s.description().to_string(), Style::new()),
                    Err(err) => (err.summary(), Style::new().fg(Color::Red)),
                };
                // With a filter the list is ranked across workbenches: say whose each is.
                let text = match (&e.loaded, p.filter.is_empty()) {
                    (Ok(s), false) => format!("[{}] {text}", s.workbench().title()),
                    _ => text,
                };
                // The description wraps under itself (never cut: it carries the sample
                // counts that tell the quick and full campaigns apart).
                let name = e.file_name();
                let nw = name_w.max(name.chars().count());
                let dw = w.saturating_sub(nw + 1).max(12);
                let desc = super::scroll::wrap(&Line::raw(text), dw);
                let lines: Vec<Line> = desc
                    .into_iter()
                    .enumerate()
                    .map(|(k, d)| {
                        let head = if k == 0 { name.clone() } else { String::new() };
                        let mut spans = vec![Span::raw(format!("{head:<nw$} "))];
                        spans.extend(d.spans);
                        Line::from(spans)
                    })
                    .collect();
                ListItem::new(lines).style(st)
            }
        })
        .collect();
    let mut state = ListState::default().with_selected(selected);
    let keys = key_of(app, Action::Activate);
    let filter = if p.filter.is_empty() {
        "type to filter".to_string()
    } else {
        format!("filter: {}▏", p.filter)
    };
    let list = List::new(items)
        .block(Block::bordered().title(format!(" scenarios · {filter} ({keys} runs, Esc closes) ")))
        .scroll_padding(1)
        .highlight_style(Style::new().add_modifier(Modifier::REVERSED))
        .highlight_symbol("▶ ");
    if rows.is_empty() {
        f.render_widget(
            Paragraph::new(format!(
                "no scenario matches `{}`; Backspace erases",
                p.filter
            ))
            .block(Block::bordered().title(format!(" scenarios · {filter} "))),
            area,
        );
    } else {
        f.render_stateful_widget(list, area, &mut state);
    }
}

fn key_of(app: &App, a: Action) -> &'static str {
    app.keymap
        .bindings
        .iter()
        .find(|b| b.action == a)
        .map_or("?", |b| b.label)
}

/// A polyline on a canvas: a segment between each pair of consecutive points.
pub fn polyline(c: &mut ratatui::widgets::canvas::Context, pts: &[(f64, f64)], color: Color) {
    for w in pts.windows(2) {
        c.draw(&ratatui::widgets::canvas::Line {
            x1: w[0].0,
            y1: w[0].1,
            x2: w[1].0,
            y2: w[1].1,
            color,
        });
    }
}
