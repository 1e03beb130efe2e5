//! The mechanism's equations of motion: a reduced-coordinate rigid multibody model of the
//! quad trap (report A 5.7.1) and the free payload, with compliant contact between them.
//!
//! **Trap coordinates.** The four bearing blocks each carry two tubes at 90° through which
//! two bars slide, so (rigid tubes, no play) every block and bar keeps one orientation, that
//! of a *frame*, and the blocks always form a rectangle in that frame. The trap's
//! configuration is therefore
//! - the frame's origin `o` (the rectangle's centre at block level) and orientation `R`
//!   (a unit quaternion), 6 DOF;
//! - the rectangle's half-sides `a` (along frame x) and `b` (along y), 2 DOF;
//! - each bar's slide `u_k` along its own axis through its two blocks, 4 DOF.
//!
//! This parametrisation satisfies the mechanism's four closed loops (bar through two blocks)
//! identically, so there are no constraint forces to solve and no drift. Numbering (ours: the
//! report's Fig. 5.8.3-1 is not in the text): node k sits in quadrant k, node 1 at (+a, +b),
//! counter-clockwise; bar k joins nodes k and k+1 (bar 1: y = +b along x; bar 2: x = −a; bar 3:
//! y = −b; bar 4: x = +a). The y-bars run `tube_offset` above the x-bars.
//!
//! Body i's centre is at `ρ_i(s) = ρ_i0 + E_i s` in the frame (`s = (a, b, u_1..u_4)`; E_i
//! constant, two ±1 entries). With generalised speeds `w = (v, ω, ṡ)` (v, ω: the frame's
//! velocity and angular velocity in frame axes), body velocities are `J_i w` with
//! `J_i = [I | −[ρ_i]× | E_i]`, and Kane's equations give
//! `M(s) ẇ = Σ_i J_iᵀ (F_i − m_i β_i) + [0; Σ_i(τ_i − ω × I_i ω); 0] + Q_s`,
//! `M = Σ_i m_i J_iᵀ J_i + diag(0, Σ I_i, 0)`, `β_i = ω × v + ω × (ω × ρ_i) + 2 ω × E_i ṡ`.
//! `Q_s` holds the internal forces on the shape coordinates: closing springs (A 5.7.1), bearing
//! damping ("damping was added ... to mimic the friction introduced by the bearings",
//! 5.8.3.3.2) and rolling friction, end-fitting stops and the plate interlock stop.
//!
//! **Wires.** Four guy wires from the attachment point (the tether tip, the origin of the lab
//! frame, z up) to the block centres: tension-only springs with damping, so they go slack when
//! the boom lifts the trap (5.8.3.3.2: some payloads are "trapped while still rising").
//!
//! **Payload.** A free rigid body (Newton-Euler, quaternion attitude) with an optional flywheel
//! (a constant spin angular momentum along its axis: gyroscopic term `ω × h`) and quadratic drag.
//!
//! **Contact.** Capsules: payload body, boom and knob against bars, bearing tubes and plate
//! edges (analytic closest points, `geometry.rs`), normal force from the scenario's law
//! (`contact.rs`) with regularised Coulomb friction, applied at the mid-point of the overlap.
//!
//! **Sensors.** An accelerometer reads specific force `a − g` in its own axes (block: frame
//! axes; payload: body axes), not coordinate acceleration: +1 g hanging at rest, ~0 in free
//! fall.

use nalgebra::{Matrix3, Quaternion, SMatrix, SVector, UnitQuaternion, Vector3};

use super::contact::{ContactLaw, Friction};
use super::geometry::{bounding_sphere, proximity, Capsule};
use super::scaling::TrapScale;
use super::scenario::QuadTrapScenario;
use crate::integrate::OdeSystem;

/// State layout.
pub const N_STATE: usize = 38;
pub const O: usize = 0;
pub const Q: usize = 3;
pub const S: usize = 7;
pub const V: usize = 13;
pub const W: usize = 16;
pub const SD: usize = 19;
pub const PR: usize = 25;
pub const PQ: usize = 28;
pub const PV: usize = 32;
pub const PW: usize = 35;

/// Signs of block k's corner (nodes 1..4 = k 0..3).
pub const SX: [f64; 4] = [1.0, -1.0, -1.0, 1.0];
pub const SY: [f64; 4] = [1.0, 1.0, -1.0, -1.0];

/// Density of air for the payload's drag, kg/m³.
pub const AIR_DENSITY: f64 = 1.2;

/// One of the trap's contact shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum TrapPart {
    /// Spreader bar 1..4.
    Bar(u8),
    /// Bearing tube of node 1..4 along frame x (false) or y (true).
    Tube(u8, bool),
    /// Plate edge of node 1..4: the flank along x (false) or along y (true).
    Plate(u8, bool),
    /// The flat face of node 1..4's plate (the knob resting on it).
    Face(u8),
}

impl TrapPart {
    pub fn name(self) -> String {
        match self {
            TrapPart::Bar(k) => format!("bar {k}"),
            TrapPart::Tube(k, y) => format!("node {k} tube {}", if y { "y" } else { "x" }),
            TrapPart::Plate(k, y) => format!("plate {k} {}-flank", if y { "y" } else { "x" }),
            TrapPart::Face(k) => format!("plate {k} face"),
        }
    }
    /// The bar this part is, or the node whose block carries it.
    pub fn short(self) -> String {
        match self {
            TrapPart::Bar(k) => format!("bar {k}"),
            TrapPart::Tube(k, _) => format!("node {k}"),
            TrapPart::Plate(k, _) | TrapPart::Face(k) => format!("plate {k}"),
        }
    }
    /// Index of the trap body carrying it (blocks 0..3, bars 4..7).
    fn body(self) -> usize {
        match self {
            TrapPart::Bar(k) => 3 + k as usize,
            TrapPart::Tube(k, _) | TrapPart::Plate(k, _) | TrapPart::Face(k) => k as usize - 1,
        }
    }
}

/// The payload's contact shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum PayloadPart {
    Body,
    Boom,
    Knob,
}

impl PayloadPart {
    pub fn name(self) -> &'static str {
        match self {
            PayloadPart::Body => "body",
            PayloadPart::Boom => "boom",
            PayloadPart::Knob => "knob",
        }
    }
}

/// Trap parts per payload part.
pub const N_TRAP_PARTS: usize = 24;
/// The trap's parts in a fixed order (pair index = payload part x 24 + this index).
pub const TRAP_PARTS: [TrapPart; N_TRAP_PARTS] = [
    TrapPart::Bar(1),
    TrapPart::Bar(2),
    TrapPart::Bar(3),
    TrapPart::Bar(4),
    TrapPart::Tube(1, false),
    TrapPart::Tube(1, true),
    TrapPart::Tube(2, false),
    TrapPart::Tube(2, true),
    TrapPart::Tube(3, false),
    TrapPart::Tube(3, true),
    TrapPart::Tube(4, false),
    TrapPart::Tube(4, true),
    TrapPart::Plate(1, false),
    TrapPart::Plate(1, true),
    TrapPart::Plate(2, false),
    TrapPart::Plate(2, true),
    TrapPart::Plate(3, false),
    TrapPart::Plate(3, true),
    TrapPart::Plate(4, false),
    TrapPart::Plate(4, true),
    TrapPart::Face(1),
    TrapPart::Face(2),
    TrapPart::Face(3),
    TrapPart::Face(4),
];
pub const PAYLOAD_PARTS: [PayloadPart; 3] =
    [PayloadPart::Body, PayloadPart::Boom, PayloadPart::Knob];
pub const N_PAIRS: usize = 3 * N_TRAP_PARTS;

/// Everything the equations need, in SI, derived once from a scenario.
#[derive(Clone, Debug)]
pub struct Params {
    pub g: f64,
    /// The trap's own length and time units (bar length / 1 m, sqrt(L g0 / g)): every
    /// hard-coded length, speed and time of the model and the shot is in these units
    /// ([`super::scaling`]), so a Froude copy reads them scaled.
    pub scale: TrapScale,
    // Trap.
    pub m_block: f64,
    pub m_bar: f64,
    pub i_block: Vector3<f64>,
    pub i_bar_x: Vector3<f64>,
    pub i_bar_y: Vector3<f64>,
    pub bar_len: f64,
    pub r_bar: f64,
    pub tube_len: f64,
    pub r_tube: f64,
    pub z_xbar: f64,
    pub z_ybar: f64,
    pub a_open: f64,
    /// Largest |position of a block along a bar| from the bar's centre (end fittings).
    pub e_max: f64,
    /// Interlock: smallest half-side.
    pub a_min: f64,
    /// Play of the interlock latch, m.
    pub latch_play: f64,
    pub flank: f64,
    pub notch: f64,
    pub groove: f64,
    pub plate_r: f64,
    /// Plate levels of nodes 1..4 (frame z).
    pub z_plate: [f64; 4],
    pub wire_len: f64,
    pub k_wire: f64,
    pub c_wire: f64,
    pub k_spring: f64,
    pub spring_slack: f64,
    pub c_slide: f64,
    pub f_slide: f64,
    /// Regularisation speed of the bearing friction, m/s.
    pub v_slide: f64,
    // Payload (body frame: origin at the base centre, +z along the axis).
    pub m_pay: f64,
    /// Centre of mass in the body frame.
    pub cm_pay: Vector3<f64>,
    pub i_pay: Vector3<f64>,
    pub h_fly: f64,
    pub drag_k: f64,
    /// Payload capsules relative to the centre of mass (body axes).
    pub pay_body: Capsule,
    pub pay_boom: Capsule,
    pub pay_knob: Capsule,
    /// The boom's yield and fully plastic bending moments at its root, N m.
    pub boom_m_yield: f64,
    pub boom_m_plastic: f64,
    /// The boom's bending stiffness EI, N m².
    pub boom_ei: f64,
    // Contact.
    pub law: ContactLaw,
    pub friction: Friction,
    pub stop: ContactLaw,
    pub interlock: ContactLaw,
}

impl Params {
    pub fn from_scenario(s: &QuadTrapScenario) -> Self {
        let t = &s.trap;
        let p = &s.payload;
        let r_bar = t.bar_diameter_m / 2.0;
        // Thin-walled tube inertia: axial m r², transverse m L²/12 + m r²/2.
        let ax = t.bar_mass_kg * r_bar * r_bar;
        let tr = t.bar_mass_kg * (t.bar_length_m.powi(2) / 12.0 + r_bar * r_bar / 2.0);
        let ib = t.block_mass_kg * t.block_size_m.powi(2) / 6.0;
        let r_tube = t.tube_diameter_m / 2.0;
        let z_x = -t.tube_offset_m / 2.0;
        let z_y = t.tube_offset_m / 2.0;
        let u = TrapScale::of(s);
        // The plates sit 2 mm (trap units) below the tubes.
        let z_p0 = z_x - r_tube - t.plate.thickness_m / 2.0 - 0.002 * u.len;
        let z_plate = [
            z_p0,
            z_p0 - t.plate.level_step_m,
            z_p0,
            z_p0 - t.plate.level_step_m,
        ];
        // Payload: body (solid cylinder), boom (rod) and knob (sphere) on the axis.
        let (rb, hb) = (p.diameter_m / 2.0, p.height_m);
        let m_body = p.mass_kg;
        let m_boom = p.boom_mass_kg;
        let m_knob = p.knob_mass_kg;
        let z_body = hb / 2.0;
        let z_boom = hb + p.boom_length_m / 2.0;
        let z_knob = hb + p.boom_length_m;
        let m = m_body + m_boom + m_knob;
        let z_cm = (m_body * z_body + m_boom * z_boom + m_knob * z_knob) / m;
        let i_axial = 0.5 * m_body * rb * rb
            + 0.5 * m_boom * (p.boom_diameter_m / 2.0).powi(2)
            + 0.4 * m_knob * p.knob_radius_m.powi(2);
        let i_trans = m_body * (3.0 * rb * rb + hb * hb) / 12.0
            + m_body * (z_body - z_cm).powi(2)
            + m_boom * p.boom_length_m.powi(2) / 12.0
            + m_boom * (z_boom - z_cm).powi(2)
            + 0.4 * m_knob * p.knob_radius_m.powi(2)
            + m_knob * (z_knob - z_cm).powi(2);
        let cm = Vector3::new(0.0, 0.0, z_cm);
        let at = |z: f64| Vector3::new(0.0, 0.0, z) - cm;
        let body_r = rb.min(hb / 2.0);
        Params {
            g: s.gravity_m_s2,
            scale: u,
            m_block: t.block_mass_kg,
            m_bar: t.bar_mass_kg,
            i_block: Vector3::new(ib, ib, ib),
            i_bar_x: Vector3::new(ax, tr, tr),
            i_bar_y: Vector3::new(tr, ax, tr),
            bar_len: t.bar_length_m,
            r_bar,
            tube_len: t.tube_length_m,
            r_tube,
            z_xbar: z_x,
            z_ybar: z_y,
            a_open: t.open_side_m / 2.0,
            e_max: t.bar_length_m / 2.0 - t.fitting_length_m,
            a_min: (t.plate.notch_depth_m + t.plate.groove_radius_m) / std::f64::consts::SQRT_2,
            latch_play: t.plate.latch_play_m,
            flank: t.plate.flank_m,
            notch: t.plate.notch_depth_m,
            groove: t.plate.groove_radius_m,
            plate_r: t.plate.thickness_m / 2.0,
            z_plate,
            wire_len: t.wire_length_m,
            k_wire: t.wire_stiffness_n_m,
            c_wire: t.wire_damping_n_s_m,
            k_spring: t.spring_rate_n_m,
            spring_slack: t.spring_slack_side_m,
            c_slide: t.slide_damping_n_s_m,
            f_slide: t.slide_friction_n,
            v_slide: 0.01 * u.speed(),
            m_pay: m,
            cm_pay: cm,
            i_pay: Vector3::new(i_trans, i_trans, i_axial),
            h_fly: p.flywheel_angular_momentum_kg_m2_s,
            drag_k: 0.5 * AIR_DENSITY * p.drag_area_m2,
            pay_body: Capsule {
                p0: at(body_r),
                p1: at(hb - body_r),
                radius: body_r,
            },
            pay_boom: Capsule {
                p0: at(hb),
                p1: at(hb + p.boom_length_m),
                radius: p.boom_diameter_m / 2.0,
            },
            pay_knob: Capsule {
                p0: at(z_knob),
                p1: at(z_knob),
                radius: p.knob_radius_m,
            },
            boom_m_yield: p.boom_yield_strength_pa
                * std::f64::consts::PI
                * p.boom_diameter_m.powi(3)
                / 32.0,
            boom_m_plastic: p.boom_yield_strength_pa * p.boom_diameter_m.powi(3) / 6.0,
            boom_ei: p.boom_modulus_pa * std::f64::consts::PI * p.boom_diameter_m.powi(4) / 64.0,
            law: s.contact.payload.clone(),
            friction: s.contact.friction.clone(),
            stop: s.contact.stop.clone(),
            interlock: s.contact.interlock.clone(),
        }
    }

    /// Total trap mass, kg.
    pub fn trap_mass(&self) -> f64 {
        4.0 * (self.m_block + self.m_bar)
    }

    /// Body i's mass and inertia (frame axes).
    fn body_mass(&self, i: usize) -> (f64, Vector3<f64>) {
        match i {
            0..=3 => (self.m_block, self.i_block),
            4 | 6 => (self.m_bar, self.i_bar_x),
            _ => (self.m_bar, self.i_bar_y),
        }
    }

    /// Body i's centre in the frame for shape coordinates `s`.
    pub fn body_offset(&self, i: usize, s: &[f64]) -> Vector3<f64> {
        let (a, b) = (s[0], s[1]);
        match i {
            0..=3 => Vector3::new(SX[i] * a, SY[i] * b, 0.0),
            4 => Vector3::new(s[2], b, self.z_xbar),
            5 => Vector3::new(-a, s[3], self.z_ybar),
            6 => Vector3::new(s[4], -b, self.z_xbar),
            _ => Vector3::new(a, s[5], self.z_ybar),
        }
    }
}

/// Body i's shape Jacobian: two entries (shape index, axis, sign).
fn shape_entries(i: usize) -> [(usize, usize, f64); 2] {
    match i {
        0..=3 => [(0, 0, SX[i]), (1, 1, SY[i])],
        4 => [(1, 1, 1.0), (2, 0, 1.0)],
        5 => [(0, 0, -1.0), (3, 1, 1.0)],
        6 => [(1, 1, -1.0), (4, 0, 1.0)],
        _ => [(0, 0, 1.0), (5, 1, 1.0)],
    }
}

fn skew_t_skew(r: &Vector3<f64>) -> Matrix3<f64> {
    // [r]×ᵀ [r]× = |r|² I − r rᵀ
    Matrix3::identity() * r.norm_squared() - r * r.transpose()
}

/// Which parts of the model move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mode {
    /// The trap moves (false: frozen at its initial state, e.g. hanging at rest before the
    /// payload comes near it).
    pub trap_active: bool,
    /// The solenoids hold the trap open: shape coordinates fixed.
    pub locked: bool,
    /// The payload moves (false: on the launcher, or at rest on the fall-arrest pad).
    pub payload_active: bool,
    /// Payload-trap contact is evaluated (false while they are known to be far apart).
    pub contact: bool,
    /// The plates have interlocked along a (index 0) or b (1): a latch holds the half-side
    /// within `latch_play` of the interlock.
    pub latch: [bool; 2],
}

/// One active contact, for the probe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    pub pair: usize,
    /// Lab-frame point and force on the payload, N.
    pub point: Vector3<f64>,
    pub force: Vector3<f64>,
    pub normal_force: f64,
    pub penetration: f64,
}

/// Outputs at one state (the "probe"): what sensors, event detection and views need.
#[derive(Clone, Debug)]
pub struct Probe {
    /// Specific force at node 1 and node 3 (frame axes) and in the payload (body axes), m/s².
    pub node1: Vector3<f64>,
    pub node3: Vector3<f64>,
    pub payload: Vector3<f64>,
    /// Gap and its rate (d gap/dt) of every payload-trap pair (f64::INFINITY when culled).
    pub gap: [f64; N_PAIRS],
    pub gap_rate: [f64; N_PAIRS],
    pub contacts: Vec<ContactPoint>,
    pub wire_tension: [f64; 4],
    /// Stop forces: interlock (a, b) and end fittings (any), N.
    pub interlock_force: f64,
    pub fitting_force: f64,
    /// Largest penetration of the interlock (or its latch) and of an end fitting, m, with the
    /// penetration rate there, m/s (the closing speed the stop absorbs).
    pub interlock_pen: (f64, f64),
    pub fitting_pen: (f64, f64),
    /// Mechanical energy (kinetic + gravity + elastic), J.
    pub energy: f64,
    /// Knob centre above the upper plate level, along the frame normal, m.
    pub knob_above_plates: f64,
    /// Where the boom's axis crosses the upper plate level, frame x, y, m (None: parallel).
    pub boom_at_plates: Option<(f64, f64)>,
    /// Half-sides.
    pub a: f64,
    pub b: f64,
}

impl Default for Probe {
    fn default() -> Self {
        Self {
            node1: Vector3::zeros(),
            node3: Vector3::zeros(),
            payload: Vector3::zeros(),
            gap: [f64::INFINITY; N_PAIRS],
            gap_rate: [0.0; N_PAIRS],
            contacts: Vec::new(),
            wire_tension: [0.0; 4],
            interlock_force: 0.0,
            fitting_force: 0.0,
            interlock_pen: (0.0, 0.0),
            fitting_pen: (0.0, 0.0),
            energy: 0.0,
            knob_above_plates: 0.0,
            boom_at_plates: None,
            a: 0.0,
            b: 0.0,
        }
    }
}

/// The ODE system of one shot.
#[derive(Clone, Debug)]
pub struct Model {
    pub p: Params,
    pub mode: Mode,
    /// Count of right-hand-side evaluations (for the benchmark).
    pub rhs_count: u64,
}

/// Rotation of a quaternion stored `[w, x, y, z]`.
pub fn rot(y: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(y[0], y[1], y[2], y[3]))
}

/// `q̇ = ½ q ⊗ (0, ω)` for `q = [w, x, y, z]` and body rate ω.
fn quat_rate(q: &[f64], w: &Vector3<f64>, out: &mut [f64]) {
    let (qw, qx, qy, qz) = (q[0], q[1], q[2], q[3]);
    out[0] = 0.5 * (-qx * w.x - qy * w.y - qz * w.z);
    out[1] = 0.5 * (qw * w.x + qy * w.z - qz * w.y);
    out[2] = 0.5 * (qw * w.y - qx * w.z + qz * w.x);
    out[3] = 0.5 * (qw * w.z + qx * w.y - qy * w.x);
}

fn v3(y: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(y[i], y[i + 1], y[i + 2])
}

/// The lab-frame capsule of trap part `part` for a trap pose.
pub fn trap_capsule(
    p: &Params,
    part: TrapPart,
    o: &Vector3<f64>,
    r: &UnitQuaternion<f64>,
    s: &[f64],
) -> Capsule {
    let local = trap_capsule_frame(p, part, s);
    Capsule {
        p0: o + r * local.p0,
        p1: o + r * local.p1,
        radius: local.radius,
    }
}

/// Trap part `part` in frame coordinates.
pub fn trap_capsule_frame(p: &Params, part: TrapPart, s: &[f64]) -> Capsule {
    let half = p.bar_len / 2.0;
    match part {
        TrapPart::Bar(k) => {
            let c = p.body_offset(3 + k as usize, s);
            let d = if k % 2 == 1 {
                Vector3::new(half, 0.0, 0.0)
            } else {
                Vector3::new(0.0, half, 0.0)
            };
            Capsule {
                p0: c - d,
                p1: c + d,
                radius: p.r_bar,
            }
        }
        TrapPart::Tube(k, along_y) => {
            let i = k as usize - 1;
            let c = p.body_offset(i, s);
            let ht = p.tube_len / 2.0;
            let (d, z) = if along_y {
                (Vector3::new(0.0, ht, 0.0), p.z_ybar)
            } else {
                (Vector3::new(ht, 0.0, 0.0), p.z_xbar)
            };
            let c = Vector3::new(c.x, c.y, z);
            Capsule {
                p0: c - d,
                p1: c + d,
                radius: p.r_tube,
            }
        }
        TrapPart::Plate(k, along_y) => {
            let i = k as usize - 1;
            let c = p.body_offset(i, s);
            let z = p.z_plate[i];
            let n = p.notch / std::f64::consts::SQRT_2;
            let notch = Vector3::new(c.x - SX[i] * n, c.y - SY[i] * n, z);
            let flank = if along_y {
                Vector3::new(c.x, c.y - SY[i] * p.flank, z)
            } else {
                Vector3::new(c.x - SX[i] * p.flank, c.y, z)
            };
            Capsule {
                p0: flank,
                p1: notch,
                radius: p.plate_r,
            }
        }
        TrapPart::Face(k) => {
            // A zero-length capsule at the face's centroid whose radius covers the face (only
            // its bounding sphere is used: the contact itself is `face_proximity`).
            let v = plate_face(p, k, s);
            let c = (v[0] + v[1] + v[2] + v[3]) / 4.0;
            let r = v.iter().map(|x| (x - c).norm()).fold(0.0, f64::max);
            Capsule {
                p0: c,
                p1: c,
                radius: r + p.plate_r,
            }
        }
    }
}

/// The corner plate of node k (frame coordinates): the polygon corner - x-flank - notch -
/// y-flank, a dart whose reflex angle is at the notch.
pub fn plate_face(p: &Params, k: u8, s: &[f64]) -> [Vector3<f64>; 4] {
    let i = k as usize - 1;
    let c = p.body_offset(i, s);
    let z = p.z_plate[i];
    let n = p.notch / std::f64::consts::SQRT_2;
    [
        Vector3::new(c.x, c.y, z),
        Vector3::new(c.x - SX[i] * p.flank, c.y, z),
        Vector3::new(c.x - SX[i] * n, c.y - SY[i] * n, z),
        Vector3::new(c.x, c.y - SY[i] * p.flank, z),
    ]
}

/// A sphere (centre `q`, radius `rq`, frame coordinates) against plate k's face: the gap
/// along the face normal when the centre projects inside the polygon (the edges, as capsules,
/// handle the rest). Normal points from the plate to the sphere.
pub fn face_proximity(
    p: &Params,
    k: u8,
    s: &[f64],
    q: &Vector3<f64>,
    rq: f64,
) -> Option<(Vector3<f64>, Vector3<f64>, f64)> {
    let v = plate_face(p, k, s);
    // Even-odd point-in-polygon test in the plate plane (frame x, y).
    let mut inside = false;
    let mut j = 3;
    for i in 0..4 {
        let (xi, yi, xj, yj) = (v[i].x, v[i].y, v[j].x, v[j].y);
        if (yi > q.y) != (yj > q.y) && q.x < (xj - xi) * (q.y - yi) / (yj - yi) + xi {
            inside = !inside;
        }
        j = i;
    }
    if !inside {
        return None;
    }
    let h = q.z - v[0].z;
    let normal = Vector3::new(0.0, 0.0, if h >= 0.0 { 1.0 } else { -1.0 });
    let on = Vector3::new(q.x, q.y, v[0].z);
    Some((on, normal, h.abs() - rq - p.plate_r))
}

/// A payload part in the lab frame.
pub fn payload_capsule(
    p: &Params,
    part: PayloadPart,
    r: &Vector3<f64>,
    q: &UnitQuaternion<f64>,
) -> Capsule {
    let c = match part {
        PayloadPart::Body => &p.pay_body,
        PayloadPart::Boom => &p.pay_boom,
        PayloadPart::Knob => &p.pay_knob,
    };
    Capsule {
        p0: r + q * c.p0,
        p1: r + q * c.p1,
        radius: c.radius,
    }
}

/// The state read once per evaluation: the trap frame's pose and shape, its speeds (frame
/// axes; the shape rates zero while locked), gravity in lab and frame axes, and the
/// payload's pose and speeds (body rate in body axes).
struct Kinematics<'y> {
    g_lab: Vector3<f64>,
    o: Vector3<f64>,
    r: Matrix3<f64>,
    rt: Matrix3<f64>,
    s: &'y [f64],
    v: Vector3<f64>,
    w: Vector3<f64>,
    sd: [f64; 6],
    g_f: Vector3<f64>,
    pr: Vector3<f64>,
    pq: Matrix3<f64>,
    pqt: Matrix3<f64>,
    pv: Vector3<f64>,
    pw: Vector3<f64>,
}

impl<'y> Kinematics<'y> {
    fn of(p: &Params, mode: Mode, y: &'y [f64]) -> Self {
        let g_lab = Vector3::new(0.0, 0.0, -p.g);
        let r = rot(&y[Q..Q + 4]).to_rotation_matrix().into_inner();
        let rt = r.transpose();
        let sd = if mode.locked {
            [0.0; 6]
        } else {
            [y[SD], y[SD + 1], y[SD + 2], y[SD + 3], y[SD + 4], y[SD + 5]]
        };
        let pq = rot(&y[PQ..PQ + 4]).to_rotation_matrix().into_inner();
        Self {
            g_lab,
            o: v3(y, O),
            r,
            rt,
            s: &y[S..S + 6],
            v: v3(y, V),
            w: v3(y, W),
            sd,
            g_f: rt * g_lab,
            pr: v3(y, PR),
            pq,
            pqt: pq.transpose(),
            pv: v3(y, PV),
            pw: v3(y, PW),
        }
    }

    /// Velocity (frame axes) of the point at frame position `rho` on trap body `i`:
    /// `J_i w` with the body's shape entries.
    #[inline]
    fn point_vel(&self, i: usize, rho: &Vector3<f64>) -> Vector3<f64> {
        let mut u = self.v + self.w.cross(rho);
        for (j, ax, sg) in shape_entries(i) {
            u[ax] += sg * self.sd[j];
        }
        u
    }
}

/// What one evaluation accumulates: the generalised force `Q` on the trap, the force (lab)
/// and torque (body axes) on the payload, and the probe's sums (energy, wire tensions, stop
/// forces and the deepest stop penetrations with their rates).
struct Loads {
    qv: SVector<f64, 12>,
    f_pay: Vector3<f64>,
    tau_pay: Vector3<f64>,
    energy: f64,
    wire_t: [f64; 4],
    interlock_f: f64,
    fitting_f: f64,
    interlock_pen: (f64, f64),
    fitting_pen: (f64, f64),
}

impl Loads {
    /// Payload gravity and quadratic drag; nothing else yet.
    fn new(p: &Params, k: &Kinematics) -> Self {
        let mut f_pay = k.g_lab * p.m_pay;
        if p.drag_k > 0.0 {
            f_pay -= k.pv * (p.drag_k * k.pv.norm());
        }
        Self {
            qv: SVector::<f64, 12>::zeros(),
            f_pay,
            tau_pay: Vector3::zeros(),
            energy: 0.0,
            wire_t: [0.0; 4],
            interlock_f: 0.0,
            fitting_f: 0.0,
            interlock_pen: (0.0, 0.0),
            fitting_pen: (0.0, 0.0),
        }
    }

    /// A point force `f` (frame axes) on trap body `i` at frame point `rho`: `J_iᵀ f`.
    #[inline]
    fn add_point(&mut self, i: usize, rho: &Vector3<f64>, f: &Vector3<f64>) {
        let qv = &mut self.qv;
        qv[0] += f.x;
        qv[1] += f.y;
        qv[2] += f.z;
        let t = rho.cross(f);
        qv[3] += t.x;
        qv[4] += t.y;
        qv[5] += t.z;
        for (j, ax, sg) in shape_entries(i) {
            qv[6 + j] += sg * f[ax];
        }
    }
}

/// What the contact scan gives the probe: the gap and its rate of every payload-trap pair
/// (infinite when culled), and the active contacts (`None` without a probe).
struct Gaps {
    gap: [f64; N_PAIRS],
    rate: [f64; N_PAIRS],
    contacts: Option<Vec<ContactPoint>>,
}

/// The accelerations of one evaluation: the trap's generalised ẇ and the payload's CM.
struct Accelerations {
    wdot: SVector<f64, 12>,
    pacc: Vector3<f64>,
}

impl Model {
    pub fn new(p: Params) -> Self {
        Self {
            p,
            mode: Mode {
                trap_active: true,
                locked: true,
                payload_active: true,
                contact: true,
                latch: [false; 2],
            },
            rhs_count: 0,
        }
    }

    /// Evaluate the right-hand side, and the probe outputs if asked: the state's kinematics,
    /// then the generalised forces (trap inertia and gravity, wires, internal shape forces,
    /// payload-trap contact), then the accelerations of trap and payload, then the probe.
    pub fn eval(&self, y: &[f64], dy: &mut [f64], probe: Option<&mut Probe>) {
        let p = &self.p;
        let mode = self.mode;
        dy.iter_mut().for_each(|x| *x = 0.0);
        let kin = Kinematics::of(p, mode, y);
        let mut loads = Loads::new(p, &kin);
        // --- Trap: mass matrix, bias and gravity.
        let mut m = SMatrix::<f64, 12, 12>::zeros();
        let rho = self.trap_inertia(&kin, probe.is_some(), &mut m, &mut loads);
        self.wires(&kin, &rho, &mut loads);
        if !mode.locked {
            self.shape_forces(&kin, &mut loads);
        }
        // --- Payload-trap contact.
        let mut gaps = Gaps {
            gap: [f64::INFINITY; N_PAIRS],
            rate: [0.0; N_PAIRS],
            contacts: probe.as_ref().map(|_| Vec::<ContactPoint>::new()),
        };
        if mode.contact {
            self.contacts(&kin, probe.is_some(), &mut loads, &mut gaps);
        }
        let acc = Accelerations {
            wdot: self.trap_accelerations(y, &kin, &m, &loads.qv, dy),
            pacc: self.payload_accelerations(y, &kin, &loads, dy),
        };
        if let Some(pb) = probe {
            self.fill_probe(pb, &kin, &rho, &acc, loads, gaps);
        }
    }

    /// Trap inertia: the mass matrix `M(s)` into `m` (every body when the trap moves or a
    /// probe is wanted) and, into `loads`, each body's gravity less its bias `m_i β_i`, the
    /// gyroscopic torques and (for the probe) kinetic and gravity energy. Returns the body
    /// centres `ρ_i(s)` in the frame.
    fn trap_inertia(
        &self,
        kin: &Kinematics,
        with_probe: bool,
        m: &mut SMatrix<f64, 12, 12>,
        loads: &mut Loads,
    ) -> [Vector3<f64>; 8] {
        let p = &self.p;
        let (s, v, w, sd) = (kin.s, kin.v, kin.w, &kin.sd);
        let mut rho = [Vector3::zeros(); 8];
        for (i, rho_i) in rho.iter_mut().enumerate() {
            let (mi, ii) = p.body_mass(i);
            let ri = p.body_offset(i, s);
            *rho_i = ri;
            if !self.mode.trap_active && !with_probe {
                continue;
            }
            let e = shape_entries(i);
            // Mass matrix.
            for k in 0..3 {
                m[(k, k)] += mi;
            }
            // v-ω block: −m [ρ]×.
            m[(0, 4)] += mi * ri.z;
            m[(0, 5)] -= mi * ri.y;
            m[(1, 3)] -= mi * ri.z;
            m[(1, 5)] += mi * ri.x;
            m[(2, 3)] += mi * ri.y;
            m[(2, 4)] -= mi * ri.x;
            let ww = skew_t_skew(&ri) * mi + Matrix3::from_diagonal(&ii);
            for a in 0..3 {
                for b in 0..3 {
                    m[(3 + a, 3 + b)] += ww[(a, b)];
                }
            }
            let mut esd = Vector3::zeros();
            for &(j, ax, sg) in &e {
                let c = 6 + j;
                m[(ax, c)] += mi * sg;
                let mut ea = Vector3::zeros();
                ea[ax] = sg;
                let rc = ri.cross(&ea) * mi;
                m[(3, c)] += rc.x;
                m[(4, c)] += rc.y;
                m[(5, c)] += rc.z;
                m[(c, c)] += mi;
                esd[ax] += sg * sd[j];
            }
            let beta = w.cross(&v) + w.cross(&w.cross(&ri)) + w.cross(&esd) * 2.0;
            let f = (kin.g_f - beta) * mi;
            loads.add_point(i, &ri, &f);
            let iw = ii.component_mul(&w);
            let gyro = w.cross(&iw);
            loads.qv[3] -= gyro.x;
            loads.qv[4] -= gyro.y;
            loads.qv[5] -= gyro.z;
            if with_probe {
                // Kinetic energy from the body's lab velocity and spin; gravity potential.
                let vel = kin.point_vel(i, &ri);
                loads.energy += 0.5 * mi * vel.norm_squared() + 0.5 * w.dot(&iw);
                loads.energy -= mi * (kin.r * ri + kin.o).dot(&kin.g_lab);
            }
        }
        // Lower triangle of the v-ω and ω/v-s blocks.
        for a in 0..12 {
            for b in (a + 1)..12 {
                m[(b, a)] = m[(a, b)];
            }
        }
        rho
    }

    /// Wires: tension-only springs with damping from the origin to the block centres.
    fn wires(&self, kin: &Kinematics, rho: &[Vector3<f64>; 8], loads: &mut Loads) {
        let p = &self.p;
        for (i, rho_i) in rho.iter().enumerate().take(4) {
            let c = kin.o + kin.r * *rho_i;
            let d = c.norm();
            if d > p.wire_len {
                let vel = kin.r * kin.point_vel(i, rho_i);
                let ddot = c.dot(&vel) / d;
                let stretch = d - p.wire_len;
                let t = (p.k_wire * stretch + p.c_wire * ddot).max(0.0);
                loads.wire_t[i] = t;
                let f_lab = -c * (t / d);
                loads.add_point(i, rho_i, &(kin.rt * f_lab));
                loads.energy += 0.5 * p.k_wire * stretch * stretch;
            }
        }
    }

    /// Internal forces on the shape coordinates of the released trap (`Q_s`): closing
    /// springs, bearing damping and rolling friction, end-fitting stops, the plate interlock
    /// and its latch.
    fn shape_forces(&self, kin: &Kinematics, loads: &mut Loads) {
        let p = &self.p;
        let (s, sd) = (kin.s, &kin.sd);
        let (a, b) = (s[0], s[1]);
        let (ad, bd) = (sd[0], sd[1]);
        // Closing springs: tension k (side − slack) >= 0 on each bar's two blocks.
        for (coord, half) in [(0usize, a), (1, b)] {
            let side = 2.0 * half;
            let ext = side - p.spring_slack;
            if ext > 0.0 {
                let t = p.k_spring * ext;
                loads.qv[6 + coord] -= 4.0 * t;
                loads.energy += 2.0 * 0.5 * p.k_spring * ext * ext;
            }
        }
        // Bearings: viscous + regularised rolling friction on each block-on-bar slide.
        // Bars 1, 3 (u index 2, 4) carry the a-blocks; bars 2, 4 (3, 5) the b-blocks.
        for (ui, coord) in [(2usize, 0usize), (4, 0), (3, 1), (5, 1)] {
            let hd = sd[coord];
            let ud = sd[ui];
            loads.qv[6 + coord] -= 2.0 * p.c_slide * hd;
            loads.qv[6 + ui] -= 2.0 * p.c_slide * ud;
            if p.f_slide > 0.0 {
                for sign in [1.0, -1.0] {
                    // Block at +half (sign 1) or −half on this bar: slide rate sign*hd − ud.
                    let vrel = sign * hd - ud;
                    let f = p.f_slide * smooth_sign(vrel, p.v_slide);
                    loads.qv[6 + coord] -= sign * f;
                    loads.qv[6 + ui] += f;
                }
            }
            // End fittings: |±half − u| <= e_max; gap = e_max − (half ∓ u).
            let half = s[coord];
            let u = s[ui];
            for sign in [1.0, -1.0] {
                let gap = p.e_max - (half - sign * u);
                if gap < 0.0 {
                    let rate = hd - sign * ud; // d(penetration)/dt
                    let f = p.stop.force(-gap, rate);
                    loads.fitting_f += f;
                    if -gap > loads.fitting_pen.0 {
                        loads.fitting_pen = (-gap, rate);
                    }
                    loads.qv[6 + coord] -= f;
                    loads.qv[6 + ui] += sign * f;
                    loads.energy += elastic_energy(&p.stop, -gap);
                }
            }
        }
        // Plate interlock: a, b >= a_min; once interlocked, the latch holds a, b <=
        // a_min + play (the meshed plates do not let the trap spring open again).
        for (coord, half, hd) in [(0usize, a, ad), (1, b, bd)] {
            let gap = half - p.a_min;
            if gap < 0.0 {
                let f = p.interlock.force(-gap, -hd);
                loads.interlock_f += f;
                if -gap > loads.interlock_pen.0 {
                    loads.interlock_pen = (-gap, -hd);
                }
                loads.qv[6 + coord] += f;
                loads.energy += elastic_energy(&p.interlock, -gap);
            }
            if self.mode.latch[coord] {
                let gap = p.a_min + p.latch_play - half;
                if gap < 0.0 {
                    let f = p.interlock.force(-gap, hd);
                    loads.interlock_f += f;
                    if -gap > loads.interlock_pen.0 {
                        loads.interlock_pen = (-gap, hd);
                    }
                    loads.qv[6 + coord] -= f;
                    loads.energy += elastic_energy(&p.interlock, -gap);
                }
            }
        }
    }

    /// Payload-trap contact: every payload part against every trap part, culled by bounding
    /// spheres; the overlapping pairs' normal and friction forces into `loads` (on the
    /// payload, and −f on the trap at the contact point). With `want_gaps` (the probe), the
    /// gaps and their rates of the pairs within 2 cm into `gaps`, and the contacts into
    /// `gaps.contacts`.
    fn contacts(&self, kin: &Kinematics, want_gaps: bool, loads: &mut Loads, gaps: &mut Gaps) {
        let p = &self.p;
        let (o, r, rt) = (kin.o, &kin.r, &kin.rt);
        let (pr, pq, pqt, pv, pw) = (kin.pr, &kin.pq, &kin.pqt, kin.pv, kin.pw);
        let (pay_caps, pay_sph) = payload_capsules(p, kin);
        // Cull: the right-hand side needs only overlapping pairs; the probe (once per step)
        // wants the gaps of pairs within 2 cm, for contact onsets (a step moves a pair by at
        // most a quarter of the thinnest contact, 2-3 mm).
        let margin = if want_gaps { 0.02 * p.scale.len } else { 0.0 };
        for (ti, part) in TRAP_PARTS.iter().enumerate() {
            let tc = trap_capsule_lab(p, kin, *part);
            let tsph = bounding_sphere(&tc);
            for (pi, pc) in pay_caps.iter().enumerate() {
                let Some(px) =
                    pair_proximity(p, kin, *part, &tc, tsph, pi, pc, pay_sph[pi], margin)
                else {
                    continue;
                };
                let pair = pi * N_TRAP_PARTS + ti;
                if px.gap >= 0.0 && !want_gaps {
                    continue;
                }
                let bi = part.body();
                // Contact point: middle of the overlap (or of the gap).
                let rb = if matches!(part, TrapPart::Face(_)) {
                    p.plate_r
                } else {
                    tc.radius
                };
                let point = px.on_b + px.normal * (rb + 0.5 * px.gap);
                let rho_c = rt * (point - o);
                let vt_lab = r * kin.point_vel(bi, &rho_c);
                let vp_lab = pv + pq * pw.cross(&(pqt * (point - pr)));
                let vrel = vp_lab - vt_lab;
                let gap_rate = px.normal.dot(&vrel);
                if want_gaps {
                    gaps.gap[pair] = px.gap;
                    gaps.rate[pair] = gap_rate;
                }
                if px.gap >= 0.0 {
                    continue;
                }
                let delta = -px.gap;
                let fn_ = p.law.force(delta, -gap_rate);
                let vt = vrel - px.normal * gap_rate;
                let vts = vt.norm();
                let mut f = px.normal * fn_;
                if vts > 1e-12 * p.scale.speed() && fn_ > 0.0 {
                    f -= vt * (p.friction.coefficient(vts) * fn_ / vts);
                }
                // On the payload: force and torque (body axes) about its CM.
                loads.f_pay += f;
                let arm = point - pr;
                loads.tau_pay += pqt * arm.cross(&f);
                // On the trap: −f at the point.
                loads.add_point(bi, &rho_c, &(rt * (-f)));
                loads.energy += elastic_energy(&p.law, delta);
                if let Some(cs) = gaps.contacts.as_mut() {
                    cs.push(ContactPoint {
                        pair,
                        point,
                        force: f,
                        normal_force: fn_,
                        penetration: delta,
                    });
                }
            }
        }
    }

    /// Trap accelerations `ẇ = M⁻¹ Q` (the locked trap: the frame's 6 only) and the trap's
    /// rates into `dy`. Returns ẇ (zero while the trap is frozen).
    fn trap_accelerations(
        &self,
        y: &[f64],
        kin: &Kinematics,
        m: &SMatrix<f64, 12, 12>,
        qv: &SVector<f64, 12>,
        dy: &mut [f64],
    ) -> SVector<f64, 12> {
        let mode = self.mode;
        let mut wdot = SVector::<f64, 12>::zeros();
        if mode.trap_active {
            if mode.locked {
                let m6 = m.fixed_view::<6, 6>(0, 0).into_owned();
                let q6 = qv.fixed_rows::<6>(0).into_owned();
                if let Some(ch) = m6.cholesky() {
                    let x = ch.solve(&q6);
                    wdot.fixed_rows_mut::<6>(0).copy_from(&x);
                }
            } else if let Some(ch) = m.cholesky() {
                wdot = ch.solve(qv);
            }
            let od = kin.r * kin.v;
            dy[O] = od.x;
            dy[O + 1] = od.y;
            dy[O + 2] = od.z;
            quat_rate(&y[Q..Q + 4], &kin.w, &mut dy[Q..Q + 4]);
            if !mode.locked {
                dy[S..S + 6].copy_from_slice(&kin.sd);
            }
            for i in 0..12 {
                if mode.locked && i >= 6 {
                    break;
                }
                dy[V + i] = wdot[i];
            }
        }
        wdot
    }

    /// Payload accelerations (Newton-Euler with the flywheel's gyroscopic term) and rates
    /// into `dy`. Returns the CM acceleration (zero while the payload is at rest).
    fn payload_accelerations(
        &self,
        y: &[f64],
        kin: &Kinematics,
        loads: &Loads,
        dy: &mut [f64],
    ) -> Vector3<f64> {
        let p = &self.p;
        let (pv, pw) = (kin.pv, kin.pw);
        let mut pacc = Vector3::zeros();
        if self.mode.payload_active {
            pacc = loads.f_pay / p.m_pay;
            dy[PR] = pv.x;
            dy[PR + 1] = pv.y;
            dy[PR + 2] = pv.z;
            quat_rate(&y[PQ..PQ + 4], &pw, &mut dy[PQ..PQ + 4]);
            let h = p.i_pay.component_mul(&pw) + Vector3::new(0.0, 0.0, p.h_fly);
            let wd = (loads.tau_pay - pw.cross(&h)).component_div(&p.i_pay);
            dy[PV] = pacc.x;
            dy[PV + 1] = pacc.y;
            dy[PV + 2] = pacc.z;
            dy[PW] = wd.x;
            dy[PW + 1] = wd.y;
            dy[PW + 2] = wd.z;
        }
        pacc
    }

    /// The probe: specific force at the accelerometers, gaps, contacts, stop forces, energy,
    /// and the knob and boom relative to the plates.
    fn fill_probe(
        &self,
        pb: &mut Probe,
        kin: &Kinematics,
        rho: &[Vector3<f64>; 8],
        acc: &Accelerations,
        loads: Loads,
        gaps: Gaps,
    ) {
        let (wdot, pacc) = (&acc.wdot, acc.pacc);
        let p = &self.p;
        let mode = self.mode;
        let (o, rt, s, v, w, sd) = (kin.o, &kin.rt, kin.s, kin.v, kin.w, &kin.sd);
        let (pr, pq, pqt, pv, pw, g_f, g_lab) = (
            kin.pr, &kin.pq, &kin.pqt, kin.pv, kin.pw, kin.g_f, kin.g_lab,
        );
        let spec = |i: usize| -> Vector3<f64> {
            if !mode.trap_active {
                return -g_f;
            }
            let ri = rho[i];
            let mut acc = Vector3::new(wdot[0], wdot[1], wdot[2])
                + Vector3::new(wdot[3], wdot[4], wdot[5]).cross(&ri);
            let mut esd = Vector3::zeros();
            for (j, ax, sg) in shape_entries(i) {
                acc[ax] += sg * wdot[6 + j];
                esd[ax] += sg * sd[j];
            }
            acc += w.cross(&v) + w.cross(&w.cross(&ri)) + w.cross(&esd) * 2.0;
            acc - g_f
        };
        pb.node1 = spec(0);
        pb.node3 = spec(2);
        pb.payload = pqt * (pacc - g_lab);
        if !mode.payload_active {
            pb.payload = pqt * (-g_lab);
        }
        pb.gap = gaps.gap;
        pb.gap_rate = gaps.rate;
        pb.contacts = gaps.contacts.unwrap_or_default();
        pb.wire_tension = loads.wire_t;
        pb.interlock_force = loads.interlock_f;
        pb.fitting_force = loads.fitting_f;
        pb.interlock_pen = loads.interlock_pen;
        pb.fitting_pen = loads.fitting_pen;
        // Payload energy.
        let mut energy = loads.energy;
        let iw = p.i_pay.component_mul(&pw);
        energy += 0.5 * p.m_pay * pv.norm_squared() + 0.5 * pw.dot(&iw) - p.m_pay * pr.dot(&g_lab);
        pb.energy = energy;
        // Knob and boom relative to the plates, in the frame.
        let knob = pr + pq * p.pay_knob.p0;
        let kf = rt * (knob - o);
        pb.knob_above_plates = kf.z - p.z_plate[0];
        let boom = Capsule {
            p0: pr + pq * p.pay_boom.p0,
            p1: pr + pq * p.pay_boom.p1,
            radius: p.pay_boom.radius,
        };
        let b0 = rt * (boom.p0 - o);
        let b1 = rt * (boom.p1 - o);
        let dz = b1.z - b0.z;
        pb.boom_at_plates = if dz.abs() > 1e-9 * p.scale.len {
            let t = (p.z_plate[0] - b0.z) / dz;
            let x = b0 + (b1 - b0) * t;
            Some((x.x, x.y))
        } else {
            None
        };
        pb.a = s[0];
        pb.b = s[1];
    }

    /// The gaps of every payload-trap pair at `y`, exactly as the probe computes them
    /// ([`Probe::gap`]: the same culling within 2 cm L, INFINITY when culled or out of
    /// contact range), with no mass matrix, loads or solve: the event search's function.
    pub fn gaps(&self, y: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|g| *g = f64::INFINITY);
        if !self.mode.contact {
            return;
        }
        let p = &self.p;
        let kin = Kinematics::of(p, self.mode, y);
        let (pay_caps, pay_sph) = payload_capsules(p, &kin);
        let margin = 0.02 * p.scale.len;
        for (ti, part) in TRAP_PARTS.iter().enumerate() {
            let tc = trap_capsule_lab(p, &kin, *part);
            let tsph = bounding_sphere(&tc);
            for (pi, pc) in pay_caps.iter().enumerate() {
                if let Some(px) =
                    pair_proximity(p, &kin, *part, &tc, tsph, pi, pc, pay_sph[pi], margin)
                {
                    out[pi * N_TRAP_PARTS + ti] = px.gap;
                }
            }
        }
    }

    /// The probe at one state (one right-hand-side evaluation).
    pub fn probe(&self, y: &[f64]) -> (Probe, [f64; N_STATE]) {
        let mut pb = Probe::default();
        let mut dy = [0.0; N_STATE];
        self.eval(y, &mut dy, Some(&mut pb));
        (pb, dy)
    }
}

/// The payload's capsules in the lab (body, boom, knob) and their bounding spheres.
fn payload_capsules(p: &Params, kin: &Kinematics) -> ([Capsule; 3], [(Vector3<f64>, f64); 3]) {
    let (pr, pq) = (kin.pr, &kin.pq);
    let cap = |c: &Capsule| Capsule {
        p0: pr + pq * c.p0,
        p1: pr + pq * c.p1,
        radius: c.radius,
    };
    let caps = [cap(&p.pay_body), cap(&p.pay_boom), cap(&p.pay_knob)];
    let sph = caps.map(|c| bounding_sphere(&c));
    (caps, sph)
}

/// A trap part's capsule in the lab.
fn trap_capsule_lab(p: &Params, kin: &Kinematics, part: TrapPart) -> Capsule {
    let local = trap_capsule_frame(p, part, kin.s);
    Capsule {
        p0: kin.o + kin.r * local.p0,
        p1: kin.o + kin.r * local.p1,
        radius: local.radius,
    }
}

/// One payload-trap pair's proximity: None when culled (bounding spheres more than `margin`
/// apart) or when a plate face meets a part other than the knob.
#[allow(clippy::too_many_arguments)]
fn pair_proximity(
    p: &Params,
    kin: &Kinematics,
    part: TrapPart,
    tc: &Capsule,
    (tcen, trad): (Vector3<f64>, f64),
    pi: usize,
    pc: &Capsule,
    (pcen, prad): (Vector3<f64>, f64),
    margin: f64,
) -> Option<super::geometry::Proximity> {
    if (pcen - tcen).norm_squared() > (prad + trad + margin).powi(2) {
        return None;
    }
    // A short trap part against a long payload part: the trap part's bounding sphere
    // against the payload core segment.
    if trad < prad
        && super::geometry::point_segment_distance(&tcen, &pc.p0, &pc.p1)
            > pc.radius + trad + margin
    {
        return None;
    }
    if let TrapPart::Face(k) = part {
        // Faces only against the knob (the boom meets a plate at its edges).
        if PAYLOAD_PARTS[pi] != PayloadPart::Knob {
            return None;
        }
        let (o, r, rt) = (kin.o, &kin.r, &kin.rt);
        let qf = rt * (pc.p0 - o);
        face_proximity(p, k, kin.s, &qf, pc.radius).map(|(on, n, gap)| super::geometry::Proximity {
            on_a: o + r * (qf - n * pc.radius),
            on_b: o + r * on,
            s: 0.0,
            t: 0.0,
            gap,
            normal: r * n,
        })
    } else {
        Some(proximity(pc, tc))
    }
}

/// Elastic energy stored by a law's spring part at penetration δ: k δ^(e+1)/(e+1).
fn elastic_energy(law: &ContactLaw, delta: f64) -> f64 {
    let (k, e) = law.stiffness_and_exponent();
    k * delta.powf(e + 1.0) / (e + 1.0)
}

/// A smooth sign: STEP-ramped through ±v0.
fn smooth_sign(v: f64, v0: f64) -> f64 {
    super::contact::step(v, -v0, -1.0, v0, 1.0)
}

impl OdeSystem for Model {
    fn dim(&self) -> usize {
        N_STATE
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        self.rhs_count += 1;
        self.eval(y, dydt, None);
    }
}

/// Static equilibrium of the trap hanging open at rest (locked, R = I): the depth `h` of the
/// block plane below the attachment point at which the four wires carry the trap's weight,
/// `4 k (d − l) h/d = M g` with `d = sqrt(r² + h²)`, by Newton's method. Returns (h, wire
/// tension).
pub fn hanging_equilibrium(p: &Params) -> (f64, f64) {
    hanging_equilibrium_at(p, p.a_open)
}

/// [`hanging_equilibrium`] with the blocks at half-side `a` (e.g. closed: `a_min`).
pub fn hanging_equilibrium_at(p: &Params, a: f64) -> (f64, f64) {
    let r = a * std::f64::consts::SQRT_2;
    let mg = p.trap_mass() * p.g;
    // Start from the unstretched geometry.
    let mut h = (p.wire_len * p.wire_len - r * r)
        .max(1e-6 * p.scale.len * p.scale.len)
        .sqrt();
    let mut last_step = f64::INFINITY;
    for _ in 0..60 {
        let d = (r * r + h * h).sqrt();
        let f = 4.0 * p.k_wire * (d - p.wire_len) * h / d - mg;
        // df/dh = 4k [ (h/d)² + (d−l) (1/d − h²/d³) ]
        let df =
            4.0 * p.k_wire * ((h / d).powi(2) + (d - p.wire_len) * (1.0 / d - h * h / d.powi(3)));
        let step = f / df;
        h -= step;
        last_step = step;
        if step.abs() < 1e-15 {
            break;
        }
    }
    // Safeguard: Newton that did not settle to round-off of h (or left the reals) gives way
    // to the shared bracketing root finder on [0, h_hi], where f(0) = −Mg < 0 and
    // f(h_hi) > 0: at h_hi = 2 (l + Mg/4k + r), d − l >= Mg/2k and h/d >= 2/3, so
    // 4k (d − l) h/d >= 4Mg/3. NaN when even that finds no root (k = 0, non-finite inputs).
    let settled = last_step.abs() <= 1e-15f64.max(8.0 * f64::EPSILON * h.abs());
    if !h.is_finite() || !settled {
        let balance = |h: f64| {
            let d = (r * r + h * h).sqrt();
            4.0 * p.k_wire * (d - p.wire_len) * h / d - mg
        };
        let h_hi = 2.0 * (p.wire_len + mg / (4.0 * p.k_wire) + r);
        let tol = crate::signal::RootTol::width(0.0);
        h = crate::signal::find_root_of(balance, 0.0, h_hi, tol).map_or(f64::NAN, |x| x.x);
    }
    let d = (r * r + h * h).sqrt();
    (h, p.k_wire * (d - p.wire_len))
}

/// The initial state: trap hanging open at rest at its equilibrium, payload at `pr` with
/// attitude `pq`, velocity `pv` and body rate `pw`.
pub fn initial_state(
    p: &Params,
    pr: Vector3<f64>,
    pq: UnitQuaternion<f64>,
    pv: Vector3<f64>,
    pw: Vector3<f64>,
) -> [f64; N_STATE] {
    let (h, _) = hanging_equilibrium(p);
    let mut y = [0.0; N_STATE];
    // The frame origin is the block plane's centre; the trap's CM is not at the origin (bars
    // at ±tube_offset/2), but by symmetry the equilibrium keeps R = I.
    y[O + 2] = -h;
    y[Q] = 1.0;
    y[S] = p.a_open;
    y[S + 1] = p.a_open;
    let q = pq.quaternion();
    y[PR] = pr.x;
    y[PR + 1] = pr.y;
    y[PR + 2] = pr.z;
    y[PQ] = q.w;
    y[PQ + 1] = q.i;
    y[PQ + 2] = q.j;
    y[PQ + 3] = q.k;
    y[PV] = pv.x;
    y[PV + 1] = pv.y;
    y[PV + 2] = pv.z;
    y[PW] = pw.x;
    y[PW + 1] = pw.y;
    y[PW + 2] = pw.z;
    y
}
