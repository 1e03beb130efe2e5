//! Viewer layouts (blueprints) with deterministic ids, and the view properties every
//! recording needs to read at a glance.
//!
//! rerun's `Blueprint` builder draws a random UUID for every view and container and a random
//! store id for the blueprint, so two recordings of the same scenario never compare equal
//! (`rerun rrd compare`). This module logs the same blueprint archetypes (`ViewBlueprint`,
//! `ViewContents`, `ContainerBlueprint`, `ViewportBlueprint`, as `re_sdk`'s
//! `blueprint/{view,container,api}.rs` do) with ids hashed from the recording id and the
//! node's position in the tree, and adds what the builder cannot set from Rust: a time
//! series view's x range (the whole run, not the viewer's default window) and y range.

use rerun::external::re_log_types::BlueprintActivationCommand;
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, EyeControls3D, PlotLegend, ScalarAxis, TimeAxis, TimePanelBlueprint,
    ViewBlueprint, ViewContents, ViewportBlueprint, VisualBounds2D,
};
use rerun::external::re_sdk_types::blueprint::components::{
    ColumnShare, ContainerKind, IncludedContent, PanelState, QueryExpression, RootContainer,
    RowShare, ViewClass,
};
use rerun::external::re_sdk_types::{components, datatypes};
use rerun::{RecordingStream, RecordingStreamBuilder, StoreKind};

use super::APP_ID;

/// One node of a layout: a container of nodes, or a view.
pub enum Node {
    Horizontal(Vec<Node>, Option<Vec<f32>>),
    Vertical(Vec<Node>, Option<Vec<f32>>),
    Tabs(Vec<Node>),
    Grid(Vec<Node>),
    View(View),
    /// A layout whose data is all static (no timeline to scrub): the viewer's time panel
    /// starts collapsed instead of taking a quarter of the screen, empty. Only at the root.
    Static(Box<Node>),
}

impl Node {
    pub fn horizontal(children: impl IntoIterator<Item = Node>) -> Node {
        Node::Horizontal(children.into_iter().collect(), None)
    }
    pub fn vertical(children: impl IntoIterator<Item = Node>) -> Node {
        Node::Vertical(children.into_iter().collect(), None)
    }
    pub fn tabs(children: impl IntoIterator<Item = Node>) -> Node {
        Node::Tabs(children.into_iter().collect())
    }
    pub fn grid(children: impl IntoIterator<Item = Node>) -> Node {
        Node::Grid(children.into_iter().collect())
    }
    /// The same layout with the viewer's time panel collapsed (all its data is static).
    pub fn without_time(self) -> Node {
        Node::Static(Box::new(self))
    }
    /// Relative widths (horizontal) or heights (vertical) of the children.
    pub fn with_shares(self, shares: impl Into<Vec<f32>>) -> Node {
        match self {
            Node::Horizontal(c, _) => Node::Horizontal(c, Some(shares.into())),
            Node::Vertical(c, _) => Node::Vertical(c, Some(shares.into())),
            other => other,
        }
    }
}

impl From<View> for Node {
    fn from(v: View) -> Node {
        Node::View(v)
    }
}

/// A view: its class, title, origin and contents, and the properties we set.
pub struct View {
    class: &'static str,
    name: String,
    origin: String,
    contents: Vec<String>,
    /// Time series: show the whole run on the x axis.
    whole_time: bool,
    /// Time series: open on this window of the timeline, in seconds (the event), instead.
    time_window: Option<[f64; 2]>,
    /// Time series: fixed y range.
    y_range: Option<[f64; 2]>,
    /// 3D: the camera's position and look target.
    eye: Option<([f32; 3], [f32; 3])>,
    /// 2D: the visible x and y ranges.
    bounds2d: Option<([f64; 2], [f64; 2])>,
}

impl View {
    fn new(class: &'static str, name: &str, origin: &str) -> View {
        View {
            class,
            name: name.into(),
            origin: origin.into(),
            contents: vec!["$origin/**".into()],
            whole_time: false,
            time_window: None,
            y_range: None,
            eye: None,
            bounds2d: None,
        }
    }
    /// A time-series view over the whole run (put one quantity or one unit in it, and its
    /// unit in `name`).
    pub fn time_series(name: &str, origin: &str) -> View {
        View {
            whole_time: true,
            ..View::new("TimeSeries", name, origin)
        }
    }
    pub fn bar_chart(name: &str, origin: &str) -> View {
        View::new("BarChart", name, origin)
    }
    pub fn spatial3d(name: &str, origin: &str) -> View {
        View::new("3D", name, origin)
    }
    pub fn spatial2d(name: &str, origin: &str) -> View {
        View::new("2D", name, origin)
    }
    pub fn text(name: &str, origin: &str) -> View {
        View::new("TextDocument", name, origin)
    }
    pub fn graph(name: &str, origin: &str) -> View {
        View::new("Graph", name, origin)
    }
    /// Query expressions (`+ /path/**`, `- /path`), replacing `$origin/**`.
    pub fn with_contents(mut self, q: impl IntoIterator<Item = impl Into<String>>) -> View {
        self.contents = q.into_iter().map(Into::into).collect();
        self
    }
    /// The camera of a 3D view: where it sits and what it looks at (z up).
    pub fn with_eye(mut self, position: [f32; 3], target: [f32; 3]) -> View {
        self.eye = Some((position, target));
        self
    }
    /// The visible x and y ranges of a 2D view (the view otherwise fits the data's bounds,
    /// which leave out labels).
    pub fn with_bounds2d(mut self, x: [f64; 2], y: [f64; 2]) -> View {
        self.bounds2d = Some((x, y));
        self
    }
    /// A time-series view that opens on `[t0, t1]` seconds of its (duration) timeline, the
    /// event, rather than the whole run; the viewer still scrolls out to all of it.
    pub fn with_time_window(mut self, t0: f64, t1: f64) -> View {
        self.time_window = Some([t0, t1]);
        self
    }
    /// A fixed y range for a time-series view.
    pub fn with_y_range(mut self, lo: f64, hi: f64) -> View {
        self.y_range = Some([lo, hi]);
        self
    }
}

/// A stable UUID for the node at `path` of the layout of recording `rid`: two FNV-1a
/// hashes of the key, formatted as a version-4-looking UUID.
fn uuid(rid: &str, path: &str) -> [u8; 16] {
    let key = format!("{rid}/{path}");
    let a = crate::campaign::fnv1a(key.as_bytes());
    let b = crate::campaign::fnv1a(format!("{key}#2").as_bytes());
    let mut bytes = [0u8; 16];
    bytes[..8].copy_from_slice(&a.to_be_bytes());
    bytes[8..].copy_from_slice(&b.to_be_bytes());
    bytes[6] = (bytes[6] & 0x0f) | 0x40;
    bytes[8] = (bytes[8] & 0x3f) | 0x80;
    bytes
}

fn uuid_text(b: &[u8; 16]) -> String {
    let h: Vec<String> = b.iter().map(|x| format!("{x:02x}")).collect();
    format!(
        "{}-{}-{}-{}-{}",
        h[0..4].concat(),
        h[4..6].concat(),
        h[6..8].concat(),
        h[8..10].concat(),
        h[10..16].concat()
    )
}

/// Log `node` (at tree position `path`) to the blueprint stream; returns its blueprint
/// entity path.
fn log_node(
    bp: &RecordingStream,
    rid: &str,
    path: &str,
    node: &Node,
) -> Result<String, rerun::RecordingStreamError> {
    let id = uuid_text(&uuid(rid, path));
    let (kind, children, shares) = match node {
        Node::View(v) => {
            let vp = format!("view/{id}");
            bp.log(
                format!("{vp}/ViewContents"),
                &ViewContents::new(v.contents.iter().map(|q| QueryExpression(q.clone().into()))),
            )?;
            bp.log(
                vp.as_str(),
                &ViewBlueprint::new(ViewClass(v.class.into()))
                    .with_display_name(components::Name(v.name.clone().into()))
                    .with_space_origin(v.origin.clone()),
            )?;
            if v.whole_time {
                let range = match v.time_window {
                    Some([t0, t1]) => {
                        let ns = |t: f64| {
                            datatypes::TimeRangeBoundary::Absolute(datatypes::TimeInt(
                                (t * 1e9).round() as i64,
                            ))
                        };
                        datatypes::TimeRange {
                            start: ns(t0),
                            end: ns(t1),
                        }
                    }
                    None => datatypes::TimeRange::EVERYTHING,
                };
                bp.log(
                    format!("{vp}/TimeAxis"),
                    &TimeAxis::new()
                        .with_view_range(rerun::blueprint::components::TimeRange(range)),
                )?;
                bp.log(
                    format!("{vp}/PlotLegend"),
                    &PlotLegend::new().with_visible(true),
                )?;
            }
            if let Some((pos, target)) = v.eye {
                bp.log(
                    format!("{vp}/EyeControls3D"),
                    &EyeControls3D::new()
                        .with_position(pos)
                        .with_look_target(target)
                        .with_eye_up([0.0, 0.0, 1.0]),
                )?;
            }
            if let Some((x, y)) = v.bounds2d {
                bp.log(
                    format!("{vp}/VisualBounds2D"),
                    &VisualBounds2D::new(rerun::blueprint::components::VisualBounds2D(
                        datatypes::Range2D {
                            x_range: datatypes::Range1D(x),
                            y_range: datatypes::Range1D(y),
                        },
                    )),
                )?;
            }
            if let Some(r) = v.y_range {
                bp.log(
                    format!("{vp}/ScalarAxis"),
                    &ScalarAxis::new().with_range(datatypes::Range1D(r)),
                )?;
            }
            return Ok(vp);
        }
        Node::Horizontal(c, s) => (ContainerKind::Horizontal, c, s.as_ref()),
        Node::Vertical(c, s) => (ContainerKind::Vertical, c, s.as_ref()),
        Node::Tabs(c) => (ContainerKind::Tabs, c, None),
        Node::Grid(c) => (ContainerKind::Grid, c, None),
        Node::Static(inner) => return log_node(bp, rid, path, inner),
    };
    let mut paths = Vec::new();
    for (k, child) in children.iter().enumerate() {
        paths.push(log_node(bp, rid, &format!("{path}/{k}"), child)?);
    }
    let mut arch = ContainerBlueprint::new(kind)
        .with_contents(paths.iter().map(|p| IncludedContent(p.clone().into())));
    if let Some(s) = shares {
        arch = match kind {
            ContainerKind::Horizontal => {
                arch.with_col_shares(s.iter().map(|&x| ColumnShare(datatypes::Float32(x))))
            }
            _ => arch.with_row_shares(s.iter().map(|&x| RowShare(datatypes::Float32(x)))),
        };
    }
    let cp = format!("container/{id}");
    bp.log(cp.as_str(), &arch)?;
    Ok(cp)
}

/// Send `root` as the recording's active and default layout, under ids derived from
/// `recording_id`.
pub fn send(rec: &RecordingStream, root: &Node, recording_id: &str) -> Result<(), super::LogError> {
    use super::LogError;
    let bp_rid = format!("{recording_id}-blueprint");
    let (bp, storage) = RecordingStreamBuilder::new(APP_ID)
        .recording_id(bp_rid.clone())
        .send_properties(false)
        .blueprint()
        .batcher_config(super::BATCHING)
        .memory()
        .map_err(LogError::at("the layout's stream"))?;
    bp.set_log_time_enabled(false);
    bp.set_log_tick_enabled(false);
    // The viewer finds blueprint data on this timeline.
    bp.set_time_sequence("blueprint", 0);
    // A static layout: the time panel starts collapsed.
    let root = match root {
        Node::Static(inner) => {
            bp.log(
                "time_panel",
                &TimePanelBlueprint::new().with_state(PanelState::Collapsed),
            )
            .map_err(LogError::at("the time panel"))?;
            inner.as_ref()
        }
        other => other,
    };
    // A view at the root must sit in a container.
    let root_id = uuid(&bp_rid, "root");
    match root {
        Node::View(_) => {
            let vpath =
                log_node(&bp, &bp_rid, "root/0", root).map_err(LogError::at("layout root/0"))?;
            bp.log(
                format!("container/{}", uuid_text(&root_id)),
                &ContainerBlueprint::new(ContainerKind::Tabs)
                    .with_contents([IncludedContent(vpath.into())]),
            )
            .map_err(LogError::at("layout root container"))?;
        }
        _ => {
            log_node(&bp, &bp_rid, "root", root).map_err(LogError::at("layout root"))?;
        }
    }
    bp.log(
        "viewport",
        &ViewportBlueprint::new()
            .with_root_container(RootContainer(datatypes::Uuid { bytes: root_id })),
    )
    .map_err(LogError::at("viewport"))?;
    let msgs: Vec<_> = storage
        .take()
        .into_iter()
        .filter(|m| m.store_id().kind() == StoreKind::Blueprint)
        .collect();
    let id = msgs
        .first()
        .map(|m| m.store_id().clone())
        .ok_or(LogError::EmptyLayout)?;
    rec.send_blueprint(
        msgs,
        BlueprintActivationCommand {
            blueprint_id: id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_stable_and_distinct() {
        let a = uuid_text(&uuid("mxer-1", "root/0"));
        assert_eq!(a, uuid_text(&uuid("mxer-1", "root/0")));
        assert_ne!(a, uuid_text(&uuid("mxer-1", "root/1")));
        assert_ne!(a, uuid_text(&uuid("mxer-2", "root/0")));
        assert_eq!(a.len(), 36);
        assert_eq!(&a[14..15], "4", "version nibble");
    }
}
