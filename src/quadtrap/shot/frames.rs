//! Display frames: a snapshot of the mechanism built from a state and its probe, for the
//! animation and the recording.

use nalgebra::Vector3;
use serde::Serialize;

use crate::quadtrap::model::{
    payload_capsule, rot, trap_capsule, Params, PayloadPart, Probe, TrapPart, PQ, PR, S,
};

use super::G0;

/// A snapshot of the mechanism for animation and recording (lab frame, m; z up; the
/// attachment point at the origin).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShotFrame {
    pub t_s: f64,
    /// Block centres, nodes 1..4.
    pub blocks: [[f64; 3]; 4],
    /// Bar end points, bars 1..4.
    pub bars: [[[f64; 3]; 2]; 4],
    /// Plates: (x-flank point, notch, y-flank point), nodes 1..4.
    pub plates: [[[f64; 3]; 3]; 4],
    /// Payload: base centre, top centre, knob centre.
    pub payload_base: [f64; 3],
    pub payload_top: [f64; 3],
    pub knob: [f64; 3],
    pub payload_radius_m: f64,
    pub knob_radius_m: f64,
    /// Contact points and forces on the payload, N.
    pub contacts: Vec<([f64; 3], [f64; 3])>,
    /// The nine accelerometer channels (true specific force), g.
    pub accel_g: [f64; 9],
    /// Half-sides, m.
    pub a_m: f64,
    pub b_m: f64,
    pub released: bool,
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Build a frame from a state and its probe.
pub fn frame_of(p: &Params, t: f64, y: &[f64], pb: &Probe, released: bool) -> ShotFrame {
    let o = Vector3::new(y[0], y[1], y[2]);
    let r = rot(&y[3..7]);
    let s = &y[S..S + 6];
    let mut blocks = [[0.0; 3]; 4];
    for (k, b) in blocks.iter_mut().enumerate() {
        *b = arr(&(o + r * p.body_offset(k, s)));
    }
    let mut bars = [[[0.0; 3]; 2]; 4];
    for (k, b) in bars.iter_mut().enumerate() {
        let c = trap_capsule(p, TrapPart::Bar(k as u8 + 1), &o, &r, s);
        *b = [arr(&c.p0), arr(&c.p1)];
    }
    let mut plates = [[[0.0; 3]; 3]; 4];
    for (k, pl) in plates.iter_mut().enumerate() {
        let ex = trap_capsule(p, TrapPart::Plate(k as u8 + 1, false), &o, &r, s);
        let ey = trap_capsule(p, TrapPart::Plate(k as u8 + 1, true), &o, &r, s);
        *pl = [arr(&ex.p0), arr(&ex.p1), arr(&ey.p0)];
    }
    let pr = Vector3::new(y[PR], y[PR + 1], y[PR + 2]);
    let pq = rot(&y[PQ..PQ + 4]);
    let base = pr + pq * (-p.cm_pay);
    let boom = payload_capsule(p, PayloadPart::Boom, &pr, &pq);
    let knob = payload_capsule(p, PayloadPart::Knob, &pr, &pq);
    let mut accel = [0.0; 9];
    for k in 0..3 {
        accel[k] = pb.node1[k] / G0;
        accel[3 + k] = pb.node3[k] / G0;
        accel[6 + k] = pb.payload[k] / G0;
    }
    ShotFrame {
        t_s: t,
        blocks,
        bars,
        plates,
        payload_base: arr(&base),
        payload_top: arr(&boom.p0),
        knob: arr(&knob.p0),
        payload_radius_m: p.pay_body.radius,
        knob_radius_m: knob.radius,
        contacts: pb
            .contacts
            .iter()
            .map(|c| (arr(&c.point), arr(&c.force)))
            .collect(),
        accel_g: accel,
        a_m: pb.a,
        b_m: pb.b,
        released,
    }
}
