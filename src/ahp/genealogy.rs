//! Capture-concept genealogy (report section A 2.0): the CCM naming scheme of Table 2 and
//! the family tree of the genealogy chart.
//!
//! A full name is `CCM.Txxyz.Pxxyz.P/A`: `T` = mechanism group on the tether, `P` = group on
//! the payload, `xx` two digits naming the family (01-09), `y` an alphanumeric sub-group,
//! `z` an alphanumeric sub-sub-group, and a final `P` (passive) or `A` (active). The report
//! prints many incomplete forms, all accepted here: no `CCM` prefix (`.T08.P02a`, `T073`),
//! a placeholder family `xx` (`CCM.Txx.P05b.A`), a placeholder sub-group `x` (`P03x`), a
//! missing payload group (`T073`), a missing P/A suffix, and bare sub-group labels of the
//! chart (`.074`, `.07n`). [`CcmCode::missing`] says what a code lacks.

use serde::{Deserialize, Serialize};

use crate::validate::{Checker, Validate};

/// Which side of the rendezvous carries the mechanism group.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Side {
    Tether,
    Payload,
    /// A bare chart label such as `.074` (no `T`/`P` letter).
    Unmarked,
}

/// One `Txxyz` / `Pxxyz` group.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Group {
    pub side: Side,
    /// Family digits `01`..`99`; None for the placeholder `xx`.
    pub family: Option<String>,
    /// Sub-group `y`; None when absent or the placeholder `x`.
    pub subgroup: Option<char>,
    /// True when `y` is printed as the placeholder `x`.
    pub subgroup_placeholder: bool,
    /// Sub-sub-group `z` (may be several characters, e.g. `31` in `T03d31`).
    pub subsubgroup: Option<String>,
}

impl Group {
    /// `family + y + z`, the key used to place a concept in the tree (`074b`, `03d31`).
    pub fn key(&self) -> Option<String> {
        let mut k = self.family.clone()?;
        if let Some(y) = self.subgroup {
            k.push(y);
            if let Some(z) = &self.subsubgroup {
                k.push_str(z);
            }
        }
        Some(k)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Mode {
    Passive,
    Active,
}

/// A parsed CCM code.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct CcmCode {
    pub raw: String,
    pub has_prefix: bool,
    pub tether: Option<Group>,
    pub payload: Option<Group>,
    /// A bare sub-group label (`.074`).
    pub label: Option<Group>,
    pub mode: Option<Mode>,
}

/// Why a CCM code cannot be read (section E's code grammar `CCM.Txxyz.Pxxyz.P/A`).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CodeError {
    #[error("is empty")]
    Empty,
    #[error("{raw:?} has no group after the CCM prefix")]
    NoGroup { raw: String },
    #[error("{raw:?}: {seg:?} follows the P/A suffix, which must come last")]
    AfterMode { raw: String, seg: String },
    /// Two groups of one side (`tether` or `payload`).
    #[error("{raw:?} has two {side} groups")]
    TwoGroups { raw: String, side: &'static str },
    #[error("{raw:?}: cannot read {seg:?} (expected Txxyz, Pxxyz, or a final P or A)")]
    Unreadable { raw: String, seg: String },
    #[error("group {seg:?} needs two family digits (01-09 or the placeholder xx)")]
    ShortGroup { seg: String },
    #[error("group {seg:?}: family {family:?} is not two digits or xx")]
    BadFamily { seg: String, family: String },
    #[error("group {seg:?}: {bad:?} is not a letter or digit")]
    BadChar { seg: String, bad: char },
}

fn parse_group(body: &str, side: Side, seg: &str) -> Result<Group, CodeError> {
    let chars: Vec<char> = body.chars().collect();
    if chars.len() < 2 {
        return Err(CodeError::ShortGroup { seg: seg.into() });
    }
    let fam: String = chars[..2].iter().collect();
    let family = if fam.eq_ignore_ascii_case("xx") {
        None
    } else if fam.chars().all(|c| c.is_ascii_digit()) {
        Some(fam)
    } else {
        return Err(CodeError::BadFamily {
            seg: seg.into(),
            family: fam,
        });
    };
    let rest = &chars[2..];
    if let Some(bad) = rest.iter().find(|c| !c.is_ascii_alphanumeric()) {
        return Err(CodeError::BadChar {
            seg: seg.into(),
            bad: *bad,
        });
    }
    if family.is_none() && !rest.is_empty() && rest.iter().collect::<String>() != "x" {
        // `Txx` with a sub-group makes no sense, but the chart never prints it; accept it.
    }
    let (subgroup, placeholder) = match rest.first() {
        None => (None, false),
        Some('x') if rest.len() == 1 => (None, true),
        Some(c) => (Some(c.to_ascii_lowercase()), false),
    };
    let subsubgroup = if rest.len() > 1 {
        Some(rest[1..].iter().collect::<String>().to_ascii_lowercase())
    } else {
        None
    };
    Ok(Group {
        side,
        family,
        subgroup,
        subgroup_placeholder: placeholder,
        subsubgroup,
    })
}

impl CcmCode {
    /// Parse any form the report prints; Err says what cannot be read.
    pub fn parse(raw: &str) -> Result<CcmCode, CodeError> {
        let s = raw.trim();
        if s.is_empty() {
            return Err(CodeError::Empty);
        }
        let (has_prefix, rest) = match s.strip_prefix("CCM") {
            Some(r) => (true, r),
            None => (false, s),
        };
        let segs: Vec<&str> = rest.split('.').filter(|p| !p.is_empty()).collect();
        if segs.is_empty() {
            return Err(CodeError::NoGroup { raw: raw.into() });
        }
        let mut code = CcmCode {
            raw: raw.to_string(),
            has_prefix,
            tether: None,
            payload: None,
            label: None,
            mode: None,
        };
        for (k, seg) in segs.iter().enumerate() {
            let last = k + 1 == segs.len();
            if code.mode.is_some() {
                return Err(CodeError::AfterMode {
                    raw: raw.into(),
                    seg: seg.to_string(),
                });
            }
            match *seg {
                "P" | "A" if last && k > 0 => {
                    code.mode = Some(if *seg == "P" {
                        Mode::Passive
                    } else {
                        Mode::Active
                    });
                }
                _ if seg.starts_with('T') => {
                    if code.tether.is_some() {
                        return Err(CodeError::TwoGroups {
                            raw: raw.into(),
                            side: "tether",
                        });
                    }
                    code.tether = Some(parse_group(&seg[1..], Side::Tether, seg)?);
                }
                _ if seg.starts_with('P') => {
                    if code.payload.is_some() {
                        return Err(CodeError::TwoGroups {
                            raw: raw.into(),
                            side: "payload",
                        });
                    }
                    code.payload = Some(parse_group(&seg[1..], Side::Payload, seg)?);
                }
                _ if seg.starts_with(|c: char| c.is_ascii_digit()) && segs.len() == 1 => {
                    code.label = Some(parse_group(seg, Side::Unmarked, seg)?);
                }
                _ => {
                    return Err(CodeError::Unreadable {
                        raw: raw.into(),
                        seg: seg.to_string(),
                    })
                }
            }
        }
        Ok(code)
    }

    /// What the code lacks against the full form `CCM.Txxyz.Pxxyz.P/A`.
    pub fn missing(&self) -> Vec<String> {
        let mut m = Vec::new();
        if self.label.is_some() {
            m.push("a sub-group label only (no T/P groups, no P/A)".to_string());
            return m;
        }
        if !self.has_prefix {
            m.push("no CCM prefix".into());
        }
        for (g, side, letter) in [
            (&self.tether, "tether", 'T'),
            (&self.payload, "payload", 'P'),
        ] {
            match g {
                None => m.push(format!("no {side} group ({letter}xx)")),
                Some(g) => {
                    if g.family.is_none() {
                        m.push(format!("{side} family unspecified ({letter}xx)"));
                    }
                    if g.subgroup_placeholder {
                        m.push(format!("{side} sub-group unspecified (x)"));
                    }
                }
            }
        }
        if self.mode.is_none() {
            m.push("no P/A (passive/active) suffix".into());
        }
        m
    }

    /// Groups that both codes print with a family, compared part by part; returns the
    /// differences as text (empty = consistent as far as both go).
    pub fn conflicts_with(&self, other: &CcmCode) -> Vec<String> {
        let mut out = Vec::new();
        for (a, b, side) in [
            (&self.tether, &other.tether, "tether"),
            (&self.payload, &other.payload, "payload"),
        ] {
            let (Some(a), Some(b)) = (a, b) else { continue };
            if let (Some(fa), Some(fb)) = (&a.family, &b.family) {
                if fa != fb {
                    out.push(format!("{side} family {fa} vs {fb}"));
                    continue;
                }
            }
            if let (Some(ya), Some(yb)) = (a.subgroup, b.subgroup) {
                if ya != yb {
                    out.push(format!("{side} sub-group {ya} vs {yb}"));
                    continue;
                }
            }
            if a.subsubgroup != b.subsubgroup && a.subgroup.is_some() && b.subgroup.is_some() {
                out.push(format!(
                    "{side} sub-sub-group {} vs {}",
                    a.subsubgroup.as_deref().unwrap_or("(none)"),
                    b.subsubgroup.as_deref().unwrap_or("(none)")
                ));
            }
        }
        if let (Some(a), Some(b)) = (self.mode, other.mode) {
            if a != b {
                out.push(format!("mode {a:?} vs {b:?}"));
            }
        }
        out
    }
}

/// The genealogy chart as transcribed from the report (page 17-18 chart).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenealogyChart {
    /// Concept families 01-09.
    pub families: Vec<ChartFamily>,
    /// Labelled sub-groups (`02a` Passive Fliers, `074` Modified Iris, ...).
    pub subgroups: Vec<ChartSubgroup>,
    pub concepts: Vec<ChartConcept>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChartFamily {
    /// Two digits, e.g. "07".
    pub code: String,
    pub name: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChartSubgroup {
    /// Family digits plus sub-group characters, e.g. "02a", "03d2", "074".
    pub code: String,
    pub name: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChartConcept {
    pub name: String,
    /// The CCM code as printed on the chart.
    pub code: String,
    /// Name of the family or sub-group to hang it under when its code is ambiguous
    /// (overrides the code-based placement; say why in `note`).
    #[serde(default)]
    pub parent: Option<String>,
    #[serde(default)]
    pub note: String,
}

impl Validate for GenealogyChart {
    fn validate(&self, c: &mut Checker) {
        for (i, f) in self.families.iter().enumerate() {
            if f.code.len() != 2 || !f.code.chars().all(|ch| ch.is_ascii_digit()) {
                c.fail(
                    &format!("families[{i}].code"),
                    format!("is {:?}", f.code),
                    "two digits, e.g. \"07\"",
                    "",
                );
            }
            if self.families[..i].iter().any(|o| o.code == f.code) {
                c.fail(
                    &format!("families[{i}].code"),
                    format!("repeats {:?}", f.code),
                    "unique family codes",
                    "",
                );
            }
        }
        for (i, s) in self.subgroups.iter().enumerate() {
            let fam = s.code.get(..2).unwrap_or("");
            if s.code.len() < 3 || !self.families.iter().any(|f| f.code == fam) {
                c.fail(
                    &format!("subgroups[{i}].code"),
                    format!("is {:?}", s.code),
                    "a family code followed by sub-group characters, e.g. \"02a\"",
                    "its first two digits must name a family in `families`",
                );
            }
        }
        for (i, k) in self.concepts.iter().enumerate() {
            if let Err(e) = CcmCode::parse(&k.code) {
                c.fail(
                    &format!("concepts[{i}].code"),
                    e.to_string(),
                    "a CCM code such as CCM.T074b.P03x.P",
                    "",
                );
            }
            if let Some(p) = &k.parent {
                if !self.families.iter().any(|f| &f.name == p)
                    && !self.subgroups.iter().any(|s| &s.name == p)
                {
                    c.fail(
                        &format!("concepts[{i}].parent"),
                        format!("names {p:?}"),
                        "the name of a family or sub-group",
                        "",
                    );
                }
            }
        }
    }
}

/// What a tree row is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum NodeKind {
    Family,
    Subgroup,
    Concept,
}

/// The trade-study entry linked to a chart node.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TradeLink {
    pub concept: String,
    pub total: f64,
    pub rank: usize,
}

/// One row of the family tree, in display (depth-first) order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TreeRow {
    pub depth: usize,
    pub kind: NodeKind,
    pub name: String,
    pub code: String,
    /// What the code lacks (concepts only).
    pub missing: Vec<String>,
    /// Other families the concept crosses over to (its other group).
    pub crosses: Vec<String>,
    pub trade: Option<TradeLink>,
}

/// Placement of one chart concept.
fn place(chart: &GenealogyChart, code: &CcmCode) -> Option<usize> {
    // Node index space: families 0..F, sub-groups F..F+S.
    let nf = chart.families.len();
    let mut best: Option<(usize, usize)> = None; // (depth, node)
    for g in [&code.tether, &code.payload, &code.label]
        .into_iter()
        .flatten()
    {
        let Some(key) = g.key() else { continue };
        let mut cand: Option<(usize, usize)> = None;
        if let Some(fi) = chart
            .families
            .iter()
            .position(|f| Some(&f.code) == g.family.as_ref())
        {
            cand = Some((1, fi));
        }
        // Deepest (longest code) sub-group that prefixes the key; first declared wins ties.
        let mut best_len = 0;
        for (si, s) in chart.subgroups.iter().enumerate() {
            if key.starts_with(&s.code) && s.code.len() > best_len {
                best_len = s.code.len();
                cand = Some((1 + s.code.len(), nf + si));
            }
        }
        if let Some(c) = cand {
            if best.is_none_or(|b| c.0 > b.0) {
                best = Some(c);
            }
        }
    }
    best.map(|b| b.1)
}

/// The tree's sub-group edges: the children of each node (families `0..nf`, then the
/// sub-groups). A sub-group's parent is the longest other sub-group code that is a proper
/// prefix of its own, else its family.
fn subgroup_children(chart: &GenealogyChart) -> Vec<Vec<usize>> {
    let nf = chart.families.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); nf + chart.subgroups.len()];
    for (si, s) in chart.subgroups.iter().enumerate() {
        let mut parent = chart
            .families
            .iter()
            .position(|f| s.code.starts_with(&f.code));
        let mut best = 0;
        for (oi, o) in chart.subgroups.iter().enumerate() {
            if oi != si
                && o.code.len() < s.code.len()
                && s.code.starts_with(&o.code)
                && o.code.len() > best
            {
                best = o.code.len();
                parent = Some(nf + oi);
            }
        }
        if let Some(p) = parent {
            children[p].push(nf + si);
        }
    }
    children
}

/// The concepts under each node (by their named parent, else by their code), and those no
/// node takes.
fn place_concepts(chart: &GenealogyChart) -> (Vec<Vec<usize>>, Vec<usize>) {
    let nf = chart.families.len();
    let name_to_node = |name: &str| -> Option<usize> {
        chart
            .families
            .iter()
            .position(|f| f.name == name)
            .or_else(|| {
                chart
                    .subgroups
                    .iter()
                    .position(|s| s.name == name)
                    .map(|i| nf + i)
            })
    };
    let mut concept_children: Vec<Vec<usize>> = vec![Vec::new(); nf + chart.subgroups.len()];
    let mut unplaced = Vec::new();
    for (ci, k) in chart.concepts.iter().enumerate() {
        let node = match &k.parent {
            Some(p) => name_to_node(p),
            None => CcmCode::parse(&k.code).ok().and_then(|c| place(chart, &c)),
        };
        match node {
            Some(n) => concept_children[n].push(ci),
            None => unplaced.push(ci),
        }
    }
    (concept_children, unplaced)
}

/// The row of concept `ci` at `depth` under a node of family `node_family`: what its code
/// lacks, and the other families its groups cross into.
fn concept_row(
    chart: &GenealogyChart,
    link: &dyn Fn(&str) -> Option<TradeLink>,
    ci: usize,
    depth: usize,
    node_family: Option<&str>,
) -> TreeRow {
    let k = &chart.concepts[ci];
    let parsed = CcmCode::parse(&k.code).ok();
    let missing = parsed
        .as_ref()
        .map(|c| c.missing())
        .unwrap_or_else(|| vec!["unreadable code".into()]);
    let crosses = parsed
        .iter()
        .flat_map(|c| [&c.tether, &c.payload])
        .flatten()
        .filter_map(|g| g.family.clone())
        .filter(|f| Some(f.as_str()) != node_family)
        .filter_map(|f| {
            chart
                .families
                .iter()
                .find(|x| x.code == f)
                .map(|x| format!("{} {}", x.code, x.name))
        })
        .collect();
    TreeRow {
        depth,
        kind: NodeKind::Concept,
        name: k.name.clone(),
        code: k.code.clone(),
        missing,
        crosses,
        trade: link(&k.name),
    }
}

/// Build the tree: families, sub-groups nested by code prefix, concepts under the deepest
/// family or sub-group that matches either of their groups (tether first on ties), or under
/// their explicit `parent`. `links` maps chart names to trade-study results.
pub fn build_tree(chart: &GenealogyChart, links: &[(String, TradeLink)]) -> Vec<TreeRow> {
    let nf = chart.families.len();
    let children = subgroup_children(chart);
    let (concept_children, unplaced) = place_concepts(chart);
    let link = |name: &str| {
        links
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, l)| l.clone())
    };
    let mut rows = Vec::new();
    let row_of = |ci: usize, depth: usize, node_family: Option<&str>| {
        concept_row(chart, &link, ci, depth, node_family)
    };
    struct Walk<'a> {
        chart: &'a GenealogyChart,
        children: &'a [Vec<usize>],
        concept_children: &'a [Vec<usize>],
        concept_row: &'a dyn Fn(usize, usize, Option<&str>) -> TreeRow,
        link: &'a dyn Fn(&str) -> Option<TradeLink>,
    }
    impl Walk<'_> {
        fn walk(&self, node: usize, depth: usize, rows: &mut Vec<TreeRow>) {
            let nf = self.chart.families.len();
            let (kind, name, code) = if node < nf {
                (
                    NodeKind::Family,
                    self.chart.families[node].name.clone(),
                    self.chart.families[node].code.clone(),
                )
            } else {
                let s = &self.chart.subgroups[node - nf];
                (NodeKind::Subgroup, s.name.clone(), s.code.clone())
            };
            let fam = code.get(..2).map(str::to_string);
            let trade = (self.link)(&name);
            rows.push(TreeRow {
                depth,
                kind,
                name,
                code,
                missing: vec![],
                crosses: vec![],
                trade,
            });
            for &ci in &self.concept_children[node] {
                rows.push((self.concept_row)(ci, depth + 1, fam.as_deref()));
            }
            for &ch in &self.children[node] {
                self.walk(ch, depth + 1, rows);
            }
        }
    }
    let w = Walk {
        chart,
        children: &children,
        concept_children: &concept_children,
        concept_row: &row_of,
        link: &link,
    };
    for fi in 0..nf {
        w.walk(fi, 0, &mut rows);
    }
    if !unplaced.is_empty() {
        rows.push(TreeRow {
            depth: 0,
            kind: NodeKind::Family,
            name: "(no family matches the code)".into(),
            code: String::new(),
            missing: vec![],
            crosses: vec![],
            trade: None,
        });
        for ci in unplaced {
            rows.push(row_of(ci, 1, None));
        }
    }
    rows
}
