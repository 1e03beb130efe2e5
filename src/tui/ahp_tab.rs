//! The AHP tab: criteria matrix and weights with a CR badge, the concept table sortable by
//! method, the printed view, the audit list, the sensitivity chart and the genealogy tree.
//! Only presentation here: every number comes from `AhpResults`.

use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{
    Axis, Block, Cell, Chart, Dataset, GraphType, List, ListItem, Paragraph, Row, Table,
    TableState, Wrap,
};
use ratatui::Frame;

use std::any::Any;

use ratatui::crossterm::event::KeyCode;

use super::tab::{
    done_status, Cmd, Ctx, Entry, JobOut, JobRefused, JobSpec, Tab, TabFor, TabKey, TabView,
};
use crate::ahp::audit::{self, Severity};
use crate::ahp::genealogy::NodeKind;
use crate::ahp::matrix::PriorityMethod;
use crate::ahp::{AhpBench, AhpResults};
use crate::catalogue::{Member, Results, Scenario, WorkbenchId};

/// The AHP tab's views, in order.
pub const AHP_VIEWS: [&str; 6] = [
    "Criteria",
    "Concepts",
    "Printed",
    "Audit",
    "Sensitivity",
    "Genealogy",
];

/// How the concept table is sorted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SortKey {
    Method(PriorityMethod),
    Printed,
    Name,
}

impl SortKey {
    pub fn label(self) -> &'static str {
        match self {
            SortKey::Method(m) => m.label(),
            SortKey::Printed => "printed total",
            SortKey::Name => "name",
        }
    }
    fn next(self) -> SortKey {
        match self {
            SortKey::Method(PriorityMethod::Eigenvector) => {
                SortKey::Method(PriorityMethod::GeometricMean)
            }
            SortKey::Method(PriorityMethod::GeometricMean) => {
                SortKey::Method(PriorityMethod::ColumnAverage)
            }
            SortKey::Method(PriorityMethod::ColumnAverage) => SortKey::Printed,
            SortKey::Printed => SortKey::Name,
            SortKey::Name => SortKey::Method(PriorityMethod::Eigenvector),
        }
    }
}

const SORT: u16 = 1;
const KEYS: [TabKey; 1] = [TabKey::new(
    KeyCode::Char('s'),
    "s",
    SORT,
    "sort concepts (method/name)",
)];

/// The AHP tab: its results and the concept table's sort order.
pub struct AhpTab {
    pub results: Option<AhpResults>,
    pub sort: SortKey,
}

impl TabFor for AhpBench {
    fn tab() -> Box<dyn Tab> {
        Box::new(AhpTab {
            results: None,
            sort: SortKey::Method(PriorityMethod::Eigenvector),
        })
    }
}

impl AhpTab {
    /// Concept indices in the current sort order.
    pub fn concept_order(&self) -> Vec<usize> {
        let Some(a) = &self.results else {
            return vec![];
        };
        concept_order(a, self.sort)
    }
}

fn concept_order(a: &AhpResults, sort: SortKey) -> Vec<usize> {
    match sort {
        SortKey::Method(m) => a.order_by(m),
        SortKey::Name => {
            let mut idx: Vec<usize> = (0..a.concepts.len()).collect();
            idx.sort_by_key(|&j| a.concepts[j].name.to_lowercase());
            idx
        }
        SortKey::Printed => {
            let printed = |j: usize| {
                a.printed
                    .as_ref()
                    .and_then(|p| p.concepts.iter().find(|c| c.name == a.concepts[j].name))
                    .and_then(|c| crate::ahp::study::printed_value(&c.total.printed))
                    .unwrap_or(f64::NEG_INFINITY)
            };
            let mut idx: Vec<usize> = (0..a.concepts.len()).collect();
            idx.sort_by(|&x, &y| printed(y).total_cmp(&printed(x)));
            idx
        }
    }
}

impl Tab for AhpTab {
    fn id(&self) -> WorkbenchId {
        AhpBench::ID
    }
    fn views(&self) -> &'static [&'static str] {
        &AHP_VIEWS
    }
    fn keys(&self) -> &'static [TabKey] {
        &KEYS
    }
    fn hint(&self) -> &'static str {
        "s:sort"
    }
    fn on_select(&mut self, entry: usize, _v: &mut TabView, ctx: &Ctx) {
        self.results = None;
        if let Some(study) = ctx.entries[entry].scenario::<AhpBench>() {
            self.sort = SortKey::Method(study.priority_method);
        }
    }
    fn run_job(&mut self, s: &Scenario, entry: usize, ctx: &Ctx) -> Result<JobSpec, JobRefused> {
        let study = AhpBench::scenario(s)
            .ok_or(JobRefused::WrongWorkbench { expected: "AHP" })?
            .clone();
        Ok(super::tab::standard_job::<AhpBench>(
            study,
            entry,
            ctx.record.clone(),
            |_, _| {},
        ))
    }
    fn on_key(&mut self, id: u16, _v: &mut TabView, _ctx: &Ctx) -> Cmd {
        if id != SORT {
            return Cmd::None;
        }
        self.sort = self.sort.next();
        if self.sort == SortKey::Printed
            && self.results.as_ref().is_none_or(|a| a.printed.is_none())
        {
            self.sort = self.sort.next();
        }
        Cmd::Status(format!("concepts sorted by {}", self.sort.label()))
    }
    /// Enter: in the genealogy, jump to the linked concept's row of the concept table;
    /// elsewhere, run.
    fn on_activate(&mut self, v: &mut TabView, _ctx: &Ctx) -> Cmd {
        let Some(a) = &self.results else {
            return Cmd::Run;
        };
        if v.view != 5 {
            return Cmd::Run;
        }
        let Some(t) = a
            .genealogy
            .as_ref()
            .and_then(|g| g.tree.get(v.sel(5)))
            .and_then(|r| r.trade.clone())
        else {
            return Cmd::None;
        };
        let order = self.concept_order();
        match order.iter().position(|&j| a.concepts[j].name == t.concept) {
            Some(pos) => {
                v.view = 1;
                v.set_sel(1, pos);
                Cmd::Status(format!(
                    "{}: rank {} with {:.4}",
                    t.concept, t.rank, t.total
                ))
            }
            None => Cmd::None,
        }
    }
    fn on_done(&mut self, out: JobOut, entry: Option<usize>, v: &TabView) -> String {
        let status = done_status(out.results.as_ref(), out.recorded.as_ref());
        if entry == v.current {
            if let Some(Results::Ahp(a)) = out.results {
                self.results = Some(*a);
            }
        }
        status
    }
    fn rows(&self, view: usize, _ctx: &Ctx) -> usize {
        let Some(a) = &self.results else {
            return 0;
        };
        match view {
            0 => a.criteria.labels.len(),
            1 => a.concepts.len(),
            2 => a.printed.as_ref().map_or(0, |p| p.concepts.len()),
            3 => a.audit.len(),
            4 => a.criteria.labels.len(),
            5 => a.genealogy.as_ref().map_or(0, |g| g.tree.len()),
            _ => 0,
        }
    }
    fn draw(&self, f: &mut Frame, area: Rect, v: &TabView, ctx: &Ctx) {
        let mut sel = [0usize; 9];
        for (k, s) in sel.iter_mut().enumerate() {
            *s = v.sel(k);
        }
        let app = Screen {
            results: self.results.as_ref(),
            running: ctx.running.is_some(),
            entry: ctx.entry(v),
            view: v.view,
            sel,
            sort: self.sort,
        };
        draw_body(f, area, &app);
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// What the drawing code reads.
struct Screen<'a> {
    results: Option<&'a AhpResults>,
    running: bool,
    entry: Option<&'a Entry>,
    view: usize,
    sel: [usize; 9],
    sort: SortKey,
}

impl Screen<'_> {
    fn concept_order(&self) -> Vec<usize> {
        self.results.map_or(vec![], |a| concept_order(a, self.sort))
    }
}

fn short(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(n.saturating_sub(1)).collect();
        t.push('…');
        t
    }
}

fn sel_style() -> Style {
    Style::new().add_modifier(Modifier::REVERSED)
}

fn draw_body(f: &mut Frame, area: Rect, app: &Screen) {
    let Some(a) = app.results else {
        let msg = match (app.running, app.entry) {
            (true, _) => "running…".to_string(),
            (false, Some(e)) => match &e.loaded {
                Ok(_) => "press Enter (or r) to run this scenario".to_string(),
                Err(err) => format!("this file does not load:\n\n{err}"),
            },
            (false, None) => "press o to pick a scenario".to_string(),
        };
        f.render_widget(
            Paragraph::new(msg)
                .wrap(Wrap { trim: false })
                .block(Block::bordered()),
            area,
        );
        return;
    };
    match app.view {
        0 => criteria(f, area, app, a),
        1 => concepts(f, area, app, a),
        2 => printed(f, area, app, a),
        3 => audit_view(f, area, app, a),
        4 => sensitivity(f, area, app, a),
        _ => genealogy(f, area, app, a),
    }
}

fn fmt_ri(ri: Option<f64>) -> String {
    ri.map_or("-".into(), |r| format!("{r:.2}"))
}

fn cr_badge(a: &AhpResults) -> Span<'static> {
    let k = &a.criteria.consistency;
    match k.cr {
        Some(cr) if k.exceeds_threshold => Span::styled(
            format!(" CR {cr:.3} > {:.2} ", k.threshold),
            Style::new().bg(Color::Red).fg(Color::White).bold(),
        ),
        Some(cr) => Span::styled(
            format!(" CR {cr:.3} ok "),
            Style::new().bg(Color::Green).fg(Color::Black).bold(),
        ),
        None => Span::styled(" CR n/a ", Style::new().reversed()),
    }
}

fn criteria(f: &mut Frame, area: Rect, app: &Screen, a: &AhpResults) {
    let c = &a.criteria;
    let n = c.labels.len() as u16;
    let detail = area.height >= n * 2 + 10;
    let [top, mid, bottom] = Layout::vertical([
        Constraint::Length(n + 3),
        Constraint::Length(n + 3),
        Constraint::Min(if detail { 3 } else { 0 }),
    ])
    .areas(area);
    let k = &c.consistency;
    let title = Line::from(vec![
        Span::raw(format!(
            " weights · λmax {:.3} CI {:.3} ",
            k.lambda_max, k.ci
        )),
        cr_badge(a),
        Span::raw(format!(" uses {} ", a.method.label())),
    ]);
    let name_w = area.width.saturating_sub(32).clamp(10, 44) as usize;
    let rows: Vec<Row> = c
        .labels
        .iter()
        .enumerate()
        .map(|(i, l)| {
            Row::new(vec![
                Cell::from(short(l, name_w)),
                Cell::from(format!("{:.4}", c.weights.eigenvector[i])),
                Cell::from(format!("{:.4}", c.weights.geometric_mean[i])),
                Cell::from(format!("{:.4}", c.weights.column_average[i])),
            ])
        })
        .collect();
    let t = Table::new(
        rows,
        [
            Constraint::Length(name_w as u16),
            Constraint::Length(8),
            Constraint::Length(9),
            Constraint::Length(8),
        ],
    )
    .header(Row::new(["criterion", "eigenvec", "geo-mean", "col-avg"]).bold())
    .row_highlight_style(sel_style())
    .highlight_symbol("▶");
    let nc = c.labels.len();
    super::scroll::table(f, top, Block::bordered().title(title), t, 1, app.sel[0], nc);

    // The pairwise matrix with abbreviated labels.
    let cw = ((area.width.saturating_sub(14)) / n.max(1)).clamp(5, 9);
    let abbrev_w = (area.width.saturating_sub(4 + cw * n)).clamp(4, 20) as usize;
    let mut widths = vec![Constraint::Length(abbrev_w as u16)];
    widths.extend(std::iter::repeat_n(Constraint::Length(cw), n as usize));
    let header: Vec<Cell> = std::iter::once(Cell::from("a_ij"))
        .chain(
            c.labels
                .iter()
                .map(|l| Cell::from(short(l, cw as usize - 1))),
        )
        .collect();
    let mrows: Vec<Row> = c
        .matrix
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let cells = std::iter::once(Cell::from(short(&c.labels[i], abbrev_w))).chain(
                r.iter().map(|v| {
                    Cell::from(if *v >= 1.0 {
                        format!("{v:.0}")
                    } else {
                        format!("1/{:.0}", 1.0 / v)
                    })
                }),
            );
            Row::new(cells.collect::<Vec<_>>())
        })
        .collect();
    let mt = Table::new(mrows, widths)
        .header(Row::new(header).bold())
        .row_highlight_style(sel_style())
        .highlight_symbol("▶")
        .block(Block::bordered().title(format!(
            " pairwise matrix a_ij, Saaty 1-9 · RI {} ",
            fmt_ri(k.ri)
        )));
    let mut st2 = TableState::default().with_selected(Some(app.sel[0]));
    f.render_stateful_widget(mt, mid, &mut st2);

    if detail && bottom.height >= 3 {
        let i = app.sel[0].min(c.labels.len().saturating_sub(1));
        let covers: Vec<&str> = a
            .catalogue
            .iter()
            .filter(|(_, u)| u.as_deref() == Some(c.labels[i].as_str()))
            .map(|(n, _)| n.as_str())
            .collect();
        let unused: Vec<&str> = a
            .catalogue
            .iter()
            .filter(|(_, u)| u.is_none())
            .map(|(n, _)| n.as_str())
            .collect();
        let text = vec![
            Line::from(vec![Span::styled(c.labels[i].clone(), Style::new().bold())]),
            Line::from(format!(
                "stands for (Tables 1/3): {}",
                if covers.is_empty() {
                    "-".into()
                } else {
                    covers.join(", ")
                }
            )),
            Line::from(format!(
                "catalogue criteria the study did not use: {}",
                unused.join(", ")
            )),
            Line::from(format!("random index: {}", k.ri_source)),
        ];
        f.render_widget(
            Paragraph::new(text)
                .wrap(Wrap { trim: true })
                .block(Block::bordered().title(" criterion ")),
            bottom,
        );
    }
}

fn concepts(f: &mut Frame, area: Rect, app: &Screen, a: &AhpResults) {
    let order = app.concept_order();
    let wide = area.width >= 100;
    let printed_total = |name: &str| {
        a.printed
            .as_ref()
            .and_then(|p| p.concepts.iter().find(|c| c.name == name))
            .map(|c| (c.total.printed.clone(), c.printed_rank))
    };
    let rows: Vec<Row> = order
        .iter()
        .map(|&j| {
            let cn = &a.concepts[j];
            let (pt, pr) = printed_total(&cn.name)
                .map_or(("-".to_string(), "-".to_string()), |(t, r)| {
                    (t, r.to_string())
                });
            let mut cells = vec![
                Cell::from(format!("{:>2}", cn.ranks.get(a.method))),
                Cell::from(short(&cn.name, if wide { 24 } else { 15 })),
            ];
            if wide {
                cells.push(Cell::from(cn.code.clone()));
            }
            cells.extend([
                Cell::from(format!("{:.3}", cn.totals.eigenvector)),
                Cell::from(format!("{:.3}", cn.totals.geometric_mean)),
                Cell::from(format!("{:.3}", cn.totals.column_average)),
                Cell::from(pt),
                Cell::from(pr),
            ]);
            Row::new(cells)
        })
        .collect();
    let mut widths = vec![
        Constraint::Length(3),
        Constraint::Length(if wide { 24 } else { 15 }),
    ];
    let mut header = vec!["rk", "concept"];
    if wide {
        widths.push(Constraint::Length(14));
        header.push("code");
    }
    widths.extend([
        Constraint::Length(8),
        Constraint::Length(8),
        Constraint::Length(8),
        Constraint::Length(10),
        Constraint::Length(4),
    ]);
    header.extend(["eigenvec", "geo-mean", "col-avg", "printed", "p.rk"]);
    let t = Table::new(rows, widths)
        .header(Row::new(header).bold())
        .row_highlight_style(sel_style())
        .highlight_symbol("▶");
    let block = Block::bordered().title(format!(
        " {} concepts · sorted by {} (s) · rk by {} ",
        a.concepts.len(),
        app.sort.label(),
        a.method.label()
    ));
    super::scroll::table(f, area, block, t, 1, app.sel[1], a.concepts.len());
}

fn mark(c: &audit::Cell) -> &'static str {
    match (c.reproduces, c.correct) {
        (_, true) => " ",
        (true, false) => "*",
        (false, false) => "!",
    }
}

fn printed(f: &mut Frame, area: Rect, app: &Screen, a: &AhpResults) {
    let Some(p) = &a.printed else {
        f.render_widget(
            Paragraph::new("this study has no printed tables to audit").block(Block::bordered()),
            area,
        );
        return;
    };
    let n = a.criteria.labels.len();
    let wide = area.width as usize >= 16 + 10 * n + 30;
    let [top, bottom] = if wide {
        [area, Rect::default()]
    } else {
        Layout::vertical([Constraint::Min(5), Constraint::Length(n as u16 + 3)]).areas(area)
    };
    let rows: Vec<Row> = p
        .concepts
        .iter()
        .map(|cv| {
            let mut cells = vec![Cell::from(short(&cv.name, 16))];
            if wide {
                cells.extend(
                    cv.wtd_scores
                        .iter()
                        .map(|x| Cell::from(format!("{}{}", x.printed, mark(x)))),
                );
            }
            cells.extend([
                Cell::from(format!("{}{}", cv.total.printed, mark(&cv.total))),
                Cell::from(format!("{:.4}", cv.total.recomputed)),
                Cell::from(format!("{:>3}", cv.printed_rank)),
                Cell::from(format!("{:>3}", cv.recomputed_rank)),
            ]);
            Row::new(cells)
        })
        .collect();
    let mut widths = vec![Constraint::Length(16)];
    let mut header: Vec<String> = vec!["concept".into()];
    if wide {
        widths.extend(std::iter::repeat_n(Constraint::Length(10), n));
        header.extend(a.criteria.labels.iter().map(|l| short(l, 9)));
    }
    widths.extend([
        Constraint::Length(11),
        Constraint::Length(10),
        Constraint::Length(4),
        Constraint::Length(4),
    ]);
    header.extend([
        "printed".into(),
        "recomputed".into(),
        "p.rk".into(),
        "r.rk".into(),
    ]);
    // "5 rows use the weight of 'Current TRL'", grouped by the weight actually applied.
    let mut wrong_rows: Vec<String> = Vec::new();
    let mut sources: Vec<&String> = a
        .criteria
        .labels
        .iter()
        .zip(&p.applied_from)
        .filter(|(l, f)| l != f)
        .map(|(_, f)| f)
        .collect();
    let mut seen = Vec::new();
    sources.retain(|f| {
        if seen.contains(f) {
            false
        } else {
            seen.push(*f);
            true
        }
    });
    for src in sources {
        let k = a
            .criteria
            .labels
            .iter()
            .zip(&p.applied_from)
            .filter(|(l, f)| l != f && f == &src)
            .count();
        wrong_rows.push(format!("{k} row(s) use the weight of '{}'", short(src, 20)));
    }
    let title = format!(
        " as printed · {}/{} cells reproduced · * = wrong but reproduced ",
        p.reproduced_cells, p.total_cells
    );
    let t = Table::new(rows, widths)
        .header(Row::new(header).bold())
        .row_highlight_style(sel_style())
        .highlight_symbol("▶");
    let block = Block::bordered().title(title).title_bottom(format!(
        " weight applied: {} ",
        if wrong_rows.is_empty() {
            "each row its own".to_string()
        } else {
            wrong_rows.join("; ")
        }
    ));
    super::scroll::table(f, top, block, t, 1, app.sel[2], p.concepts.len());
    if !wide {
        let j = app.sel[2].min(p.concepts.len().saturating_sub(1));
        let Some(cv) = p.concepts.get(j) else {
            return;
        };
        let rows: Vec<Row> = cv
            .wtd_scores
            .iter()
            .enumerate()
            .map(|(i, x)| {
                Row::new(vec![
                    Cell::from(short(&a.criteria.labels[i], 30)),
                    Cell::from(format!("{}{}", x.printed, mark(x))),
                    Cell::from(format!("{:.7}", x.reproduced)),
                    Cell::from(format!("{:.7}", x.recomputed)),
                ])
            })
            .collect();
        let t = Table::new(
            rows,
            [
                Constraint::Length(30),
                Constraint::Length(11),
                Constraint::Length(11),
                Constraint::Length(11),
            ],
        )
        .header(Row::new(["Wtd Score of", "printed", "reproduced", "correct"]).bold())
        .block(Block::bordered().title(format!(" {} ", cv.name)));
        f.render_widget(t, bottom);
    }
}

fn audit_view(f: &mut Frame, area: Rect, app: &Screen, a: &AhpResults) {
    if a.audit.is_empty() {
        f.render_widget(
            Paragraph::new("no printed tables: nothing to audit").block(Block::bordered()),
            area,
        );
        return;
    }
    let [top, bottom] =
        Layout::vertical([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(area);
    let w = top.width.saturating_sub(10) as usize;
    let items: Vec<ListItem> = a
        .audit
        .iter()
        .map(|fd| {
            let (tag, st) = match fd.severity {
                Severity::Error => ("ERR ", Style::new().fg(Color::Red)),
                Severity::Warning => ("WARN", Style::new().fg(Color::Yellow)),
                Severity::Ok => ("ok  ", Style::new().fg(Color::Green)),
            };
            ListItem::new(Line::from(vec![
                Span::styled(tag, st.bold()),
                Span::raw(" "),
                Span::raw(short(&fd.what, w)),
            ]))
        })
        .collect();
    let errors = a
        .audit
        .iter()
        .filter(|x| x.severity == Severity::Error)
        .count();
    let warns = a
        .audit
        .iter()
        .filter(|x| x.severity == Severity::Warning)
        .count();
    let list = List::new(items)
        .highlight_style(sel_style())
        .highlight_symbol("▶");
    let block = Block::bordered().title(format!(
        " audit of the printed tables · {errors} errors · {warns} warnings "
    ));
    super::scroll::list(f, top, block, list, app.sel[3], a.audit.len());
    let fd = &a.audit[app.sel[3].min(a.audit.len() - 1)];
    let mut lines = vec![Line::from(fd.what.clone()).bold()];
    if !fd.cause.is_empty() {
        lines.push(Line::from(format!("likely cause: {}", fd.cause)));
    }
    let max_cells = bottom.height.saturating_sub(2 + lines.len() as u16 + 1) as usize;
    for d in fd.cells.iter().take(max_cells) {
        lines.push(Line::from(format!(
            "{}: printed {} recomputed {:.6} ({:+.6})",
            d.cell, d.printed, d.recomputed, d.difference
        )));
    }
    if fd.cells.len() > max_cells {
        lines.push(
            Line::from(format!(
                "… {} more cells (mxer run --format json lists all)",
                fd.cells.len() - max_cells
            ))
            .dim(),
        );
    }
    f.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: true })
            .block(Block::bordered().title(" finding ")),
        bottom,
    );
}

const PALETTE: [Color; 6] = [
    Color::Cyan,
    Color::Yellow,
    Color::Magenta,
    Color::Green,
    Color::Red,
    Color::Blue,
];

fn sensitivity(f: &mut Frame, area: Rect, app: &Screen, a: &AhpResults) {
    let s = &a.sensitivity;
    let n = s.thresholds.len() as u16;
    let [top, bottom] =
        Layout::vertical([Constraint::Length(n + 3), Constraint::Min(6)]).areas(area);
    let name_w = area.width.saturating_sub(44).clamp(10, 40) as usize;
    let rows: Vec<Row> = s
        .thresholds
        .iter()
        .map(|t| {
            Row::new(vec![
                Cell::from(short(&t.criterion, name_w)),
                Cell::from(format!("{:.3}", t.weight)),
                Cell::from(format!("[{:.3}, {:.3}]", t.low, t.high)),
                Cell::from(short(
                    t.above.as_deref().or(t.below.as_deref()).unwrap_or("-"),
                    16,
                )),
            ])
        })
        .collect();
    let mc = &s.monte_carlo;
    let best = (0..a.concepts.len())
        .max_by(|&x, &y| mc.p_first[x].total_cmp(&mc.p_first[y]))
        .unwrap_or(0);
    let title = format!(
        " leader {} · Monte Carlo {}{}: P(first) {:.3} {} ",
        short(&s.leader, 14),
        mc.samples,
        if mc.complete { "" } else { " (cancelled)" },
        mc.p_first.get(best).copied().unwrap_or(0.0),
        short(&a.concepts[best].name, 12)
    );
    let t = Table::new(
        rows,
        [
            Constraint::Length(name_w as u16),
            Constraint::Length(6),
            Constraint::Length(15),
            Constraint::Length(16),
        ],
    )
    .header(Row::new(["criterion", "weight", "leader stays", "overtaken by"]).bold())
    .row_highlight_style(sel_style())
    .highlight_symbol("▶");
    let n = s.sweeps.len();
    super::scroll::table(f, top, Block::bordered().title(title), t, 1, app.sel[4], n);

    // Sweep chart of the selected criterion: the five best concepts now.
    let k = app.sel[4].min(s.sweeps.len().saturating_sub(1));
    let Some(sw) = s.sweeps.get(k) else { return };
    // Every concept that leads somewhere along the sweep, then the best now, up to the
    // palette's six; the legend is a line of its own under the chart (ratatui's legend box
    // hides itself when small and covers the curves when not).
    let mut best5: Vec<usize> = Vec::new();
    for q in 0..sw.x.len() {
        let lead = (0..a.concepts.len())
            .filter(|&j| sw.totals.get(j).is_some_and(|t| t.len() > q))
            .max_by(|&x, &y| sw.totals[x][q].total_cmp(&sw.totals[y][q]));
        if let Some(j) = lead {
            if !best5.contains(&j) {
                best5.push(j);
            }
        }
    }
    for j in a.order_by(a.method) {
        if best5.len() >= 5 {
            break;
        }
        if !best5.contains(&j) {
            best5.push(j);
        }
    }
    best5.truncate(PALETTE.len());
    let series: Vec<Vec<(f64, f64)>> = best5
        .iter()
        .map(|&j| {
            sw.x.iter()
                .copied()
                .zip(sw.totals[j].iter().copied())
                .collect()
        })
        .collect();
    let (lo, hi) = series
        .iter()
        .flatten()
        .fold((f64::MAX, f64::MIN), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    let marker: Vec<(f64, f64)> = (0..=10)
        .map(|q| (sw.weight, lo + (hi - lo) * q as f64 / 10.0))
        .collect();
    let mut datasets: Vec<Dataset> = series
        .iter()
        .zip(&best5)
        .enumerate()
        .map(|(q, (pts, &j))| {
            Dataset::default()
                .name(short(&a.concepts[j].name, 14))
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(Style::new().fg(PALETTE[q % PALETTE.len()]))
                .data(pts)
        })
        .collect();
    datasets.push(
        Dataset::default()
            .marker(Marker::Dot)
            .style(Style::new().dim())
            .data(&marker),
    );
    let chart = Chart::new(datasets)
        .block(Block::bordered().title(format!(
            " totals vs weight of {} (others rescaled) ",
            short(&sw.criterion, 30)
        )))
        .x_axis(Axis::default().bounds([0.0, 1.0]).labels(["0", "0.5", "1"]))
        .y_axis(
            Axis::default()
                .bounds([lo, hi])
                .labels([format!("{lo:.1}"), format!("{hi:.1}")]),
        )
        .legend_position(None);
    let legend: Vec<Span> = best5
        .iter()
        .enumerate()
        .flat_map(|(q, &j)| {
            [
                Span::styled("━━ ", Style::new().fg(PALETTE[q % PALETTE.len()])),
                Span::raw(format!("{}   ", a.concepts[j].name)),
            ]
        })
        .chain([
            Span::styled("··· ", Style::new().dim()),
            Span::raw("weight now"),
        ])
        .collect();
    let legend = super::scroll::wrap(&Line::from(legend), bottom.width.max(10) as usize);
    let [plot, key] =
        Layout::vertical([Constraint::Min(3), Constraint::Length(legend.len() as u16)])
            .areas(bottom);
    f.render_widget(chart, plot);
    f.render_widget(Paragraph::new(legend), key);
}

fn genealogy(f: &mut Frame, area: Rect, app: &Screen, a: &AhpResults) {
    let Some(g) = &a.genealogy else {
        f.render_widget(
            Paragraph::new("this study has no genealogy chart").block(Block::bordered()),
            area,
        );
        return;
    };
    let [top, bottom] = Layout::vertical([Constraint::Min(5), Constraint::Length(5)]).areas(area);
    let w = top.width.saturating_sub(4) as usize;
    let items: Vec<ListItem> = g
        .tree
        .iter()
        .map(|row| {
            let indent = "  ".repeat(row.depth);
            let (head, st) = match row.kind {
                NodeKind::Family => (
                    format!("{indent}{} {}", row.code, row.name),
                    Style::new().bold(),
                ),
                NodeKind::Subgroup => (
                    format!("{indent}.{} {}", row.code, row.name),
                    Style::new().fg(Color::Cyan),
                ),
                NodeKind::Concept => (
                    format!("{indent}- {} [{}]", row.name, row.code),
                    Style::new(),
                ),
            };
            let tail = row
                .trade
                .as_ref()
                .map(|t| format!("  #{} {:.2}", t.rank, t.total))
                .unwrap_or_default();
            ListItem::new(Line::from(vec![
                Span::styled(short(&head, w.saturating_sub(tail.len())), st),
                Span::styled(tail, Style::new().fg(Color::Green)),
            ]))
        })
        .collect();
    let list = List::new(items)
        .highlight_style(sel_style())
        .highlight_symbol("▶");
    let block = Block::bordered()
        .title(" genealogy: families 01-09 · sub-groups · concepts (#rank score) ");
    super::scroll::list(f, top, block, list, app.sel[5], g.tree.len());
    let Some(row) = g.tree.get(app.sel[5]).or(g.tree.last()) else {
        return;
    };
    let mut lines = vec![Line::from(format!("{} {}", row.name, row.code)).bold()];
    if !row.missing.is_empty() {
        lines.push(Line::from(format!(
            "code lacks: {}",
            row.missing.join("; ")
        )));
    }
    if !row.crosses.is_empty() {
        lines.push(Line::from(format!(
            "crosses over to: {}",
            row.crosses.join(", ")
        )));
    }
    if let Some(t) = &row.trade {
        lines.push(Line::from(format!(
            "trade study: {} rank {} total {:.4} (Enter opens it)",
            t.concept, t.rank, t.total
        )));
    }
    f.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: true })
            .block(Block::bordered()),
        bottom,
    );
}
