//! The joint's drawable skeleton at a pose (for the TUI canvas and the recorder): the base
//! and distal plates as circles through their joints, the legs base joint → midpoint →
//! distal joint, the midplane's triangle and the pointing axis.

use super::kinematics::{self, Geometry, Pose, V3};

/// Points of one pose's drawing, in the base frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    /// Base plate outline (closed: the first point repeated at the end).
    pub base_circle: Vec<V3>,
    /// Distal plate outline (closed).
    pub distal_circle: Vec<V3>,
    pub base_joints: [V3; 3],
    pub midpoints: [V3; 3],
    pub distal_joints: [V3; 3],
    pub centre: V3,
    /// Tip of the pointing axis drawn from the distal centre (one base radius long ×1.5).
    pub pointing_tip: V3,
}

/// The skeleton at actuator angles `theta`; None where forward kinematics fails.
pub fn skeleton(g: &Geometry, theta: &[f64; 3]) -> Option<Skeleton> {
    let pose: Pose = kinematics::forward(g, theta).ok()?;
    let legs = g.legs();
    let m = g.midpoints(theta);
    let n_pts = 48;
    let circle = |f: &dyn Fn(&V3) -> V3| -> Vec<V3> {
        (0..=n_pts)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n_pts as f64;
                f(&(V3::new(a.cos(), a.sin(), 0.0) * g.base_radius))
            })
            .collect()
    };
    let c = pose.centre();
    Some(Skeleton {
        base_circle: circle(&|x| *x),
        distal_circle: circle(&|x| pose.mirror(x)),
        base_joints: [0, 1, 2].map(|i| legs[i].base),
        midpoints: m,
        distal_joints: [0, 1, 2].map(|i| pose.mirror(&legs[i].base)),
        centre: c,
        pointing_tip: c + pose.pointing() * (1.5 * g.base_radius),
    })
}
