//! The capture-window tab: a live scatter of the error points in the tip frame as samples
//! finish (one panel per capture definition, with both ellipses once the campaign is
//! done), the ellipse tables, and the campaign's set-up (Table 2, nominal run, warnings).

use std::any::Any;
use std::sync::mpsc::{channel, Receiver};
use std::time::Instant;

use ratatui::crossterm::event::KeyCode;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::Line;
use ratatui::widgets::canvas::{Canvas, Context, Points};
use ratatui::widgets::{Block, Paragraph};
use ratatui::Frame;

use super::draw::polyline;
use super::number::fit;
use super::scroll::{self, Viewport};
use super::tab::{
    done_status, standard_job, Cmd, Ctx, JobOut, JobRefused, JobSpec, RunningInfo, Tab, TabFor,
    TabKey, TabView,
};
use crate::capture::ellipse::outline;
use crate::capture::{CaptureBench, CaptureLive, CaptureResults, Definition};
use crate::catalogue::{Member, Results, Scenario, WorkbenchId};

pub const CAPTURE_VIEWS: [&str; 6] = [
    "Windows",
    "Ellipses",
    "Portraits",
    "Capture event",
    "Survey",
    "Set-up",
];

const SCALING: u16 = 1;
const KEYS: [TabKey; 1] = [TabKey::new(
    KeyCode::Char('v'),
    "v",
    SCALING,
    "next variance scaling (all / 100 % / 200 % ...)",
)];

const COLOURS: [Color; 4] = [Color::Red, Color::Cyan, Color::Green, Color::Yellow];
/// The capture-event windows: EOP, CAP, ORB, Table 3 case 1, case 2.
const EVENT_COLOURS: [Color; 5] = [
    Color::Red,
    Color::Cyan,
    Color::Green,
    Color::Yellow,
    Color::LightBlue,
];

/// The capture tab's state.
pub struct CaptureTab {
    pub results: Option<CaptureResults>,
    /// Finished samples of the running (or last) campaign: (scaling, EOP/CAP/ORB errors).
    pub points: Vec<(f64, [[f64; 2]; 3])>,
    /// Which scaling the scatter shows (None = all).
    pub scaling: Option<usize>,
    scalings: Vec<f64>,
    total: usize,
    started: Option<Instant>,
    rx: Option<Receiver<CaptureLive>>,
    /// What each text view showed at the last frame (for scrolling), by view.
    vp: [Viewport; 6],
}

impl TabFor for CaptureBench {
    fn tab() -> Box<dyn Tab> {
        Box::new(CaptureTab {
            results: None,
            points: Vec::new(),
            scaling: None,
            scalings: vec![100.0],
            total: 0,
            started: None,
            rx: None,
            vp: Default::default(),
        })
    }
}

impl Tab for CaptureTab {
    fn id(&self) -> WorkbenchId {
        CaptureBench::ID
    }
    fn views(&self) -> &'static [&'static str] {
        &CAPTURE_VIEWS
    }
    fn keys(&self) -> &'static [TabKey] {
        &KEYS
    }
    fn hint(&self) -> &'static str {
        "v:variance scaling"
    }
    fn on_select(&mut self, entry: usize, _v: &mut TabView, ctx: &Ctx) {
        self.results = None;
        self.points.clear();
        self.scaling = None;
        if let Some(s) = ctx.entries[entry].scenario::<CaptureBench>() {
            self.scalings = s.campaign.variance_scalings_pct.clone();
        }
    }
    fn run_job(&mut self, s: &Scenario, entry: usize, ctx: &Ctx) -> Result<JobSpec, JobRefused> {
        let sc = CaptureBench::scenario(s)
            .ok_or(JobRefused::WrongWorkbench {
                expected: "capture",
            })?
            .clone();
        self.scalings = sc.campaign.variance_scalings_pct.clone();
        self.total = sc.campaign.samples * self.scalings.len();
        self.points.clear();
        self.results = None;
        self.started = Some(Instant::now());
        let (tx, rx) = channel();
        self.rx = Some(rx);
        let wake = ctx.wake.clone();
        Ok(standard_job::<CaptureBench>(
            sc,
            entry,
            ctx.record.clone(),
            move |m: &CaptureLive, _| {
                let _ = tx.send(m.clone());
                wake();
            },
        ))
    }
    fn on_key(&mut self, id: u16, _v: &mut TabView, _ctx: &Ctx) -> Cmd {
        if id != SCALING {
            return Cmd::None;
        }
        self.scaling = match self.scaling {
            None => Some(0),
            Some(k) if k + 1 < self.scalings.len() => Some(k + 1),
            Some(_) => None,
        };
        Cmd::Status(match self.scaling {
            None => "showing every variance scaling".into(),
            Some(k) => format!("showing the {} % variance scaling", self.scalings[k]),
        })
    }
    fn poll(&mut self) -> bool {
        let Some(rx) = &self.rx else {
            return false;
        };
        let mut changed = false;
        for m in rx.try_iter() {
            changed = true;
            if let Ok(o) = &m.outcome {
                self.points.push((
                    o.scaling_pct,
                    [0, 1, 2].map(|k| [o.errors[k].x_m, o.errors[k].y_m]),
                ));
            }
        }
        changed
    }
    fn on_done(&mut self, out: JobOut, entry: Option<usize>, v: &TabView) -> String {
        let status = done_status(out.results.as_ref(), out.recorded.as_ref());
        self.poll();
        if entry == v.current {
            if let Some(Results::Capture(r)) = out.results {
                // Index order (the live points came in completion order).
                if let Some(c) = &r.campaign {
                    self.points = c
                        .ok()
                        .map(|(_, o)| {
                            (
                                o.scaling_pct,
                                [0, 1, 2].map(|k| [o.errors[k].x_m, o.errors[k].y_m]),
                            )
                        })
                        .collect();
                }
                let err = r.error.clone();
                self.results = Some(*r);
                if let Some(e) = err {
                    return format!("campaign failed: {e}");
                }
            }
        }
        status
    }
    /// The samples done and their rate (the ETA is the status line's one, from the
    /// progress model).
    fn status_extra(&self, _r: &RunningInfo) -> (String, String) {
        let done = self.points.len();
        let rate = self
            .started
            .map(|t| done as f64 / t.elapsed().as_secs_f64().max(1e-3))
            .unwrap_or(0.0);
        (
            format!(" · {rate:.1} samples/s"),
            " · x cancel keeps finished samples".into(),
        )
    }
    fn rows(&self, view: usize, _ctx: &Ctx) -> usize {
        // The text views scroll (their selection is the first line shown).
        self.vp.get(view).map_or(0, Viewport::rows)
    }
    fn draw(&self, f: &mut Frame, area: Rect, v: &TabView, ctx: &Ctx) {
        let at = v.sel(v.view);
        match v.view {
            0 => self.draw_windows(f, area, ctx),
            1 => self.draw_ellipses(f, area, at),
            2 => self.draw_portraits(f, area),
            3 => self.draw_event(f, area, at),
            4 => self.draw_survey(f, area, at),
            _ => self.draw_setup(f, area, at),
        }
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

impl CaptureTab {
    fn shown(&self, s: f64) -> Option<usize> {
        let k = self.scalings.iter().position(|&x| x == s)?;
        match self.scaling {
            None => Some(k),
            Some(j) if j == k => Some(k),
            _ => None,
        }
    }

    fn draw_windows(&self, f: &mut Frame, area: Rect, ctx: &Ctx) {
        if self.points.is_empty() {
            let msg = if ctx.running.is_some() {
                "nominal run and first samples..."
            } else {
                "Enter runs the campaign (o picks a scenario)"
            };
            f.render_widget(
                Paragraph::new(msg).block(Block::bordered().title("capture windows")),
                area,
            );
            return;
        }
        let cols = Layout::horizontal([Constraint::Ratio(1, 3); 3]).split(area);
        for (k, d) in Definition::ALL.iter().enumerate() {
            let pts: Vec<(usize, f64, f64)> = self
                .points
                .iter()
                .filter_map(|(s, e)| self.shown(*s).map(|j| (j, e[k][0], e[k][1])))
                .collect();
            let ells: Vec<(usize, Vec<[f64; 2]>, bool)> = self
                .results
                .iter()
                .flat_map(|r| r.windows.iter())
                .filter(|w| w.definition == *d)
                .filter_map(|w| self.shown(w.scaling_pct).map(|j| (j, w)))
                .flat_map(|(j, w)| {
                    let mut v = Vec::new();
                    if let Some(e) = &w.report {
                        if e.a_m.is_finite() {
                            v.push((
                                j,
                                outline(e.centroid_m, e.a_m, e.b_m, e.theta_deg, 48),
                                true,
                            ));
                        }
                    }
                    if let Some(e) = &w.covariance {
                        v.push((j, outline(e.mean_m, e.a_m, e.b_m, e.theta_deg, 48), false));
                    }
                    v
                })
                .collect();
            // the view holds every point and every ellipse drawn over them
            let ext = |i: usize| {
                let from_points = pts
                    .iter()
                    .map(|p| if i == 0 { p.1.abs() } else { p.2.abs() });
                let from_ellipses = ells
                    .iter()
                    .flat_map(|(_, o, _)| o.iter().map(move |v| v[i].abs()));
                from_points
                    .chain(from_ellipses)
                    .filter(|v| v.is_finite())
                    .fold(1e-3_f64, f64::max)
                    * 1.15
            };
            let (xm, ym) = (ext(0), ext(1));
            // The windows are long and thin (~15:1): each axis keeps its own metres, and the
            // frame says so (the stretch of y against x, in metres per Braille dot).
            let title = format!("{} x±{} y±{} m", d.label(), fit(xm, 5), fit(ym, 5));
            let stretch_y = stretch(cols[k], 2.0 * xm, 2.0 * ym);
            let canvas = centred_canvas(title.clone(), xm, ym)
                .block(
                    Block::bordered()
                        .title(title)
                        .title_bottom(Line::from(scale_note(stretch_y)).right_aligned()),
                )
                .paint(|c| {
                    for (j, o, report) in &ells {
                        let col = if *report {
                            COLOURS[j % COLOURS.len()]
                        } else {
                            Color::DarkGray
                        };
                        let pts: Vec<(f64, f64)> = o.iter().map(|v| (v[0], v[1])).collect();
                        polyline(c, &pts, col);
                    }
                    for j in 0..self.scalings.len() {
                        let p: Vec<(f64, f64)> = pts
                            .iter()
                            .filter(|q| q.0 == j)
                            .map(|q| (q.1, q.2))
                            .collect();
                        c.draw(&Points {
                            coords: &p,
                            color: COLOURS[j % COLOURS.len()],
                        });
                    }
                });
            f.render_widget(canvas, cols[k]);
        }
    }

    /// Figs. 4-6: per case, mean strain rate against mean strain, and the rotation rate
    /// against time from capture; before capture grey, after in colour.
    fn draw_portraits(&self, f: &mut Frame, area: Rect) {
        let cases = self.results.as_ref().map_or(&[][..], |r| &r.portraits[..]);
        if cases.is_empty() {
            f.render_widget(
                Paragraph::new(
                    "no phase portraits yet (phase_portraits: true runs them after the campaign)",
                )
                .block(Block::bordered().title("phase portraits")),
                area,
            );
            return;
        }
        let rows = Layout::vertical(vec![Constraint::Ratio(1, cases.len() as u32); cases.len()])
            .split(area);
        for (k, c) in cases.iter().enumerate() {
            let cols = Layout::horizontal([Constraint::Ratio(1, 2); 2]).split(rows[k]);
            let p = &c.portrait;
            let all = || p.before.iter().chain(p.after.iter());
            let bounds = |f: &dyn Fn(&crate::capture::flight::SeriesPoint) -> f64| {
                let lo = all().map(f).fold(f64::INFINITY, f64::min);
                let hi = all().map(f).fold(f64::NEG_INFINITY, f64::max);
                let pad = 0.05 * (hi - lo).max(1e-12);
                [lo - pad, hi + pad]
            };
            let xs = bounds(&|q| q.mean_strain);
            let ys = bounds(&|q| q.mean_strain_rate_per_s);
            let b: Vec<(f64, f64)> = p
                .before
                .iter()
                .map(|q| (q.mean_strain, q.mean_strain_rate_per_s))
                .collect();
            let a: Vec<(f64, f64)> = p
                .after
                .iter()
                .map(|q| (q.mean_strain, q.mean_strain_rate_per_s))
                .collect();
            let strain = Canvas::default()
                .block(Block::bordered().title(format!(
                    "{} ({:.1} m): strain rate (1/s) vs mean strain",
                    c.label, c.error_m
                )))
                .marker(Marker::Braille)
                .x_bounds(xs)
                .y_bounds(ys)
                .paint(|ctx| {
                    ctx.draw(&Points {
                        coords: &b,
                        color: Color::DarkGray,
                    });
                    ctx.draw(&Points {
                        coords: &a,
                        color: COLOURS[k % COLOURS.len()],
                    });
                });
            f.render_widget(strain, cols[0]);
            let tc = p.t_capture_s;
            let ts = bounds(&|q| q.t_s - tc);
            let ws = bounds(&|q| q.chord_rate_rad_s);
            let b: Vec<(f64, f64)> = p
                .before
                .iter()
                .map(|q| (q.t_s - tc, q.chord_rate_rad_s))
                .collect();
            let a: Vec<(f64, f64)> = p
                .after
                .iter()
                .map(|q| (q.t_s - tc, q.chord_rate_rad_s))
                .collect();
            let rot = Canvas::default()
                .block(
                    Block::bordered()
                        .title("rotation rate (rad/s) vs time from capture (s)")
                        .title_bottom(format!(
                            " t {} to {} s, rate {} to {} rad/s ",
                            fit(ts[0], 5),
                            fit(ts[1], 5),
                            fit(ws[0], 5),
                            fit(ws[1], 5)
                        )),
                )
                .marker(Marker::Braille)
                .x_bounds(ts)
                .y_bounds(ws)
                .paint(|ctx| {
                    ctx.draw(&Points {
                        coords: &b,
                        color: Color::DarkGray,
                    });
                    ctx.draw(&Points {
                        coords: &a,
                        color: COLOURS[k % COLOURS.len()],
                    });
                });
            f.render_widget(rot, cols[1]);
        }
    }

    /// Section A 1.2: the tip's path seen from the payload (x local horizontal, y local
    /// vertical) over the seconds around capture, for the elastic nominal and the rigid ideal
    /// rendezvous, with the windows (where the tip may be relative to the payload, the
    /// ellipses reflected through the payload) over it, and the time inside each window.
    fn draw_event(&self, f: &mut Frame, area: Rect, at: usize) {
        let Some(k) = self.results.as_ref().and_then(|r| r.kinematics.as_ref()) else {
            f.render_widget(
                Paragraph::new("no capture-event kinematics yet (a whole campaign computes them)")
                    .block(Block::bordered().title("capture event (A 1.2)")),
                area,
            );
            return;
        };
        let rows = Layout::vertical([
            Constraint::Min(8),
            Constraint::Length(k.windows.len() as u16 + 4),
        ])
        .split(area);
        let cols = Layout::horizontal([Constraint::Ratio(1, 2); 2]).split(rows[0]);
        for (i, p) in [&k.elastic, &k.rigid].into_iter().enumerate() {
            let pad = |r: [f64; 2]| {
                let w = (r[1] - r[0]).max(1.0);
                [r[0] - 0.1 * w, r[1] + 0.1 * w]
            };
            // Equal metres on both axes (the path's shape is the point): widen the
            // shorter range about its centre.
            let (xs, ys) = equal_metres(cols[i], pad(p.x_range_m), pad(p.y_range_m));
            let path: Vec<(f64, f64)> = p.points.iter().map(|q| (q.x_m, q.y_m)).collect();
            let shapes: Vec<Vec<[f64; 2]>> = k
                .windows
                .iter()
                .map(|w| {
                    outline(
                        [-w.centre_m[0], -w.centre_m[1]],
                        w.a_m,
                        w.b_m,
                        w.theta_deg,
                        96,
                    )
                })
                .collect();
            let title = format!(
                "{}: tip seen from the payload, ±{:.0} s (m)",
                p.label, k.table_half_s
            );
            let canvas = Canvas::default()
                .block(Block::bordered().title(title))
                .marker(Marker::Braille)
                .x_bounds(xs)
                .y_bounds(ys)
                .paint(|c| {
                    for (j, o) in shapes.iter().enumerate() {
                        let pts: Vec<(f64, f64)> = o.iter().map(|v| (v[0], v[1])).collect();
                        polyline(c, &pts, EVENT_COLOURS[j % EVENT_COLOURS.len()]);
                    }
                    c.draw(&Points {
                        coords: &path,
                        color: Color::White,
                    });
                    c.draw(&Points {
                        coords: &[(0.0, 0.0)],
                        color: Color::Magenta,
                    });
                });
            f.render_widget(canvas, cols[i]);
        }
        let show = |t: &crate::capture::kinematics::TimeInside| match t.duration_s {
            Some(d) => format!("{d:.2} s"),
            None if t.entry_s.is_none() && t.exit_s.is_none() => "not inside".into(),
            None => format!("> {:.0} s", 2.0 * k.track_half_s),
        };
        // Columns as narrow as their contents, so no number is cut at 80 columns.
        let lw = k
            .windows
            .iter()
            .map(|w| w.label.chars().count())
            .chain([22])
            .max()
            .unwrap_or(22);
        let mut lines = vec![Line::raw(format!(
            "{:<lw$} {:>10} {:>12}",
            "time inside the window", "elastic", "rigid ideal"
        ))];
        for (j, w) in k.windows.iter().enumerate() {
            lines.push(Line::styled(
                format!(
                    "{:<lw$} {:>10} {:>12}",
                    w.label,
                    show(&k.elastic.time_inside[j]),
                    show(&k.rigid.time_inside[j])
                ),
                Style::new().fg(EVENT_COLOURS[j % EVENT_COLOURS.len()]),
            ));
        }
        lines.push(Line::raw(format!(
            "at capture: elastic {:.1} m/s, {:.1} m/s²; rigid {:.1} m/s, {:.1} m/s²",
            k.elastic.speed_at_capture_m_s,
            k.elastic.acceleration_at_capture_m_s2,
            k.rigid.speed_at_capture_m_s,
            k.rigid.acceleration_at_capture_m_s2
        )));
        scroll::text(
            f,
            rows[1],
            Block::bordered().title("windows (colours as drawn)"),
            lines,
            at,
            &self.vp[3],
        );
    }

    /// Section C Fig. 4: the first samples' tip paths around capture in the nominal tip
    /// frame, each with its point at t_c (its EOP error) and its point nearest the zero-error
    /// point (its CAP error, rebuilt from the path), and the rebuilt CAP distance beside the
    /// campaign's. Zoomed, as in the recording, on the EOP points (a path is ~15 km long).
    fn draw_survey(&self, f: &mut Frame, area: Rect, first: usize) {
        let paths = self.results.as_ref().map_or(&[][..], |r| &r.tip_paths[..]);
        if paths.is_empty() {
            f.render_widget(
                Paragraph::new("no tip-path survey yet (a whole campaign flies it)")
                    .block(Block::bordered().title("tip-path survey (C Fig. 4)")),
                area,
            );
            return;
        }
        // The path at time t from t_c, linear between its points (0.01 s apart: the chord
        // is within ~a h²/8 ≈ 0.3 mm of the path; drawing, not measuring).
        let at = |p: &crate::capture::window::TipPath, t: f64| {
            let w = p.points.windows(2).find(|w| w[0].0 <= t && t <= w[1].0)?;
            let u = (t - w[0].0) / (w[1].0 - w[0].0).max(f64::MIN_POSITIVE);
            Some([0, 1].map(|i| w[0].1[i] + u * (w[1].1[i] - w[0].1[i])))
        };
        let eop: Vec<(f64, f64)> = paths
            .iter()
            .filter_map(|p| at(p, 0.0))
            .map(|q| (q[0], q[1]))
            .collect();
        let cap: Vec<(f64, f64)> = paths
            .iter()
            .filter_map(|p| at(p, p.cap_time_rebuilt_s))
            .map(|q| (q[0], q[1]))
            .collect();
        // y (across the tether, along the paths) holds every EOP and CAP point; x (along the
        // tether) the paths' spread inside that band, tens to hundreds of metres.
        let ym = eop
            .iter()
            .chain(&cap)
            .map(|q| q.1.abs())
            .filter(|v| v.is_finite())
            .fold(1.0f64, f64::max)
            * 1.2;
        let xm = paths
            .iter()
            .flat_map(|p| p.points.iter())
            .filter(|q| q.1[1].abs() <= ym)
            .map(|q| q.1[0].abs())
            .chain(eop.iter().chain(&cap).map(|q| q.0.abs()))
            .filter(|v| v.is_finite())
            .fold(1.0f64, f64::max)
            * 1.2;
        let cols = Layout::horizontal([Constraint::Min(20), Constraint::Length(46)]).split(area);
        let lines: Vec<Vec<(f64, f64)>> = paths
            .iter()
            .map(|p| p.points.iter().map(|q| (q.1[0], q.1[1])).collect())
            .collect();
        let title = format!(
            "{} tip paths over ±{:.0} s, nominal tip frame: x∈±{:.0} m (tether), y∈±{:.0} m",
            paths.len(),
            crate::capture::window::SURVEY_HALF_S,
            xm,
            ym
        );
        let canvas = centred_canvas(title, xm, ym).paint(|c| {
            for l in &lines {
                polyline(c, l, Color::DarkGray);
            }
            c.draw(&Points {
                coords: &eop,
                color: COLOURS[0],
            });
            c.draw(&Points {
                coords: &cap,
                color: COLOURS[1],
            });
            c.draw(&Points {
                coords: &[(0.0, 0.0)],
                color: Color::Magenta,
            });
        });
        f.render_widget(canvas, cols[0]);
        let mut rows = vec![
            Line::raw(format!(
                "{:>6} {:>9} {:>9} {:>9} {:>7}",
                "sample", "EOP m", "CAP m", "campaign", "t_CAP s"
            )),
            Line::raw(format!(
                "{:>6} {:>9} {:>9} {:>9} {:>7}",
                "", "(at t_c)", "(path)", "CAP m", ""
            )),
        ];
        for p in paths {
            rows.push(Line::raw(format!(
                "{:>6} {:>9.1} {:>9.2} {:>9.2} {:>7.3}",
                p.index,
                p.eop_distance_m,
                p.cap_distance_rebuilt_m,
                p.cap_distance_campaign_m,
                p.cap_time_rebuilt_s
            )));
        }
        rows.push(Line::raw(""));
        rows.push(Line::styled(
            "red: the tip at t_c (EOP)",
            Style::new().fg(COLOURS[0]),
        ));
        rows.push(Line::styled(
            "cyan: the point nearest (0, 0) (CAP)",
            Style::new().fg(COLOURS[1]),
        ));
        rows.push(Line::raw("magenta: zero error (the nominal tip)").magenta());
        scroll::text(
            f,
            cols[1],
            Block::bordered().title("EOP and CAP rebuilt from the paths"),
            rows,
            first,
            &self.vp[4],
        );
    }

    fn draw_ellipses(&self, f: &mut Frame, area: Rect, at: usize) {
        let text = match &self.results {
            Some(r) => crate::report::capture_table(r),
            None => "no results yet: Enter runs the campaign".into(),
        };
        // The windows part of the table (from the report's ellipse on).
        let body: String = match text.find("Report's ellipse") {
            Some(i) => text[i..].to_string(),
            None => text,
        };
        scroll::text(
            f,
            area,
            Block::bordered().title("error ellipses (report's, covariance)"),
            body.lines().map(|l| Line::raw(l.to_string())).collect(),
            at,
            &self.vp[1],
        );
    }

    fn draw_setup(&self, f: &mut Frame, area: Rect, at: usize) {
        let text = match &self.results {
            Some(r) => {
                let t = crate::report::capture_table(r);
                match t.find("\nReport's ellipse") {
                    Some(i) => t[..i].to_string(),
                    None => t,
                }
            }
            None => "no results yet: Enter runs the campaign".into(),
        };
        let mut lines: Vec<Line> = text.lines().map(|l| Line::raw(l.to_string())).collect();
        if let Some(r) = &self.results {
            for w in &r.warnings {
                lines.push(Line::styled(format!("WARNING: {w}"), Style::new().yellow()));
            }
        }
        scroll::text(
            f,
            area,
            Block::bordered().title("Table 2, nominal run, campaign"),
            lines,
            at,
            &self.vp[5],
        );
    }
}

/// Metres per Braille dot along x over metres per dot along y, for ranges `xr` and `yr` drawn
/// in the bordered `area` (a dot is square: a cell is 2 dots wide and 4 tall, and about
/// twice as tall as wide). Above 1, y is stretched against x.
fn stretch(area: Rect, xr: f64, yr: f64) -> f64 {
    let dx = 2.0 * area.width.saturating_sub(2).max(1) as f64;
    let dy = 4.0 * area.height.saturating_sub(2).max(1) as f64;
    (xr / dx) / (yr / dy).max(f64::MIN_POSITIVE)
}

/// The bottom-border note of a canvas whose axes keep their own metres.
fn scale_note(k: f64) -> String {
    if (0.9..=1.1).contains(&k) {
        " equal metres ".into()
    } else if k > 1.0 {
        format!(" not to scale: y ×{} ", fit(k, 4))
    } else {
        format!(" not to scale: x ×{} ", fit(1.0 / k, 4))
    }
}

/// `xs` and `ys` widened (the shorter about its centre) so that a metre spans as many dots
/// along x as along y in the bordered `area`.
fn equal_metres(area: Rect, xs: [f64; 2], ys: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    let k = stretch(area, xs[1] - xs[0], ys[1] - ys[0]);
    let widen = |r: [f64; 2], f: f64| {
        let (c, h) = (0.5 * (r[0] + r[1]), 0.5 * (r[1] - r[0]) * f);
        [c - h, c + h]
    };
    if k > 1.0 {
        (xs, widen(ys, k))
    } else {
        (widen(xs, 1.0 / k), ys)
    }
}

/// A bordered Braille canvas over [−xm, xm] × [−ym, ym] (the windows and the survey).
fn centred_canvas<'a, F: Fn(&mut Context)>(title: String, xm: f64, ym: f64) -> Canvas<'a, F> {
    Canvas::default()
        .block(Block::bordered().title(title))
        .marker(Marker::Braille)
        .x_bounds([-xm, xm])
        .y_bounds([-ym, ym])
}
