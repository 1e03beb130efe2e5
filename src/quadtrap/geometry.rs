//! Analytic capsule geometry: every contact shape of the quad trap is a capsule (a segment
//! swept by a sphere: bars, plate edges, the boom, the payload body) or a sphere (the boom's
//! knob = a capsule of zero length), so one closest-points routine between two segments gives
//! every signed gap. This is why parry3d is not needed (issue 10, "Dependencies").
//!
//! Closest points of two segments: Ericson, *Real-Time Collision Detection* (2005), sec.
//! 5.1.9, with its clamping for parallel and degenerate (point) segments.

use nalgebra::Vector3;

/// A capsule: the segment `p0`-`p1` swept by a sphere of `radius` (p0 == p1: a sphere).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    pub p0: Vector3<f64>,
    pub p1: Vector3<f64>,
    pub radius: f64,
}

/// Closest points between two capsules' core segments and the signed gap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proximity {
    /// Closest point on the first core segment.
    pub on_a: Vector3<f64>,
    /// Closest point on the second core segment.
    pub on_b: Vector3<f64>,
    /// Parameters of the closest points along each segment, in [0, 1].
    pub s: f64,
    pub t: f64,
    /// Distance between the core segments minus both radii (< 0: overlapping).
    pub gap: f64,
    /// Unit normal from the second capsule towards the first (along `on_a - on_b`; an
    /// arbitrary perpendicular when the cores intersect).
    pub normal: Vector3<f64>,
}

/// Parameters (s, t) of the closest points of segments p1 + s d1 and p2 + t d2, s, t in
/// [0, 1] (Ericson 5.1.9).
pub fn closest_params(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> (f64, f64) {
    const EPS: f64 = 1e-14;
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.dot(&d1);
    let e = d2.dot(&d2);
    let f = d2.dot(&r);
    if a <= EPS && e <= EPS {
        return (0.0, 0.0);
    }
    if a <= EPS {
        return (0.0, (f / e).clamp(0.0, 1.0));
    }
    let c = d1.dot(&r);
    if e <= EPS {
        return ((-c / a).clamp(0.0, 1.0), 0.0);
    }
    let b = d1.dot(&d2);
    let denom = a * e - b * b;
    let mut s = if denom > EPS * a * e {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    (s, t)
}

/// Closest points and signed gap of two capsules.
pub fn proximity(a: &Capsule, b: &Capsule) -> Proximity {
    let (s, t) = closest_params(&a.p0, &a.p1, &b.p0, &b.p1);
    let on_a = a.p0 + (a.p1 - a.p0) * s;
    let on_b = b.p0 + (b.p1 - b.p0) * t;
    let d = on_a - on_b;
    let dist = d.norm();
    let normal = if dist > 1e-12 {
        d / dist
    } else {
        // Cores intersect: any direction perpendicular to the first core will do (the
        // force then separates them sideways); fall back to z for a point.
        let ax = a.p1 - a.p0;
        let trial = if ax.x.abs() < 0.9 * ax.norm() {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let n = ax.cross(&trial);
        if n.norm() > 1e-12 {
            n.normalize()
        } else {
            Vector3::z()
        }
    };
    Proximity {
        on_a,
        on_b,
        s,
        t,
        gap: dist - a.radius - b.radius,
        normal,
    }
}

/// Distance from point `p` to the segment `a`-`b`.
pub fn point_segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let (_, t) = closest_params(p, p, a, b);
    (p - (a + (b - a) * t)).norm()
}

/// Bounding sphere of a capsule: centre and radius.
pub fn bounding_sphere(c: &Capsule) -> (Vector3<f64>, f64) {
    let centre = (c.p0 + c.p1) * 0.5;
    (centre, 0.5 * (c.p1 - c.p0).norm() + c.radius)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    #[test]
    fn crossing_segments_meet_at_their_crossing() {
        // Two perpendicular segments 0.3 apart in z: closest points at the crossing.
        let a = Capsule {
            p0: v(-1.0, 0.2, 0.3),
            p1: v(1.0, 0.2, 0.3),
            radius: 0.05,
        };
        let b = Capsule {
            p0: v(0.4, -1.0, 0.0),
            p1: v(0.4, 1.0, 0.0),
            radius: 0.1,
        };
        let p = proximity(&a, &b);
        assert!((p.on_a - v(0.4, 0.2, 0.3)).norm() < 1e-14);
        assert!((p.on_b - v(0.4, 0.2, 0.0)).norm() < 1e-14);
        assert!((p.gap - (0.3 - 0.15)).abs() < 1e-14);
        assert!((p.normal - v(0.0, 0.0, 1.0)).norm() < 1e-14);
    }

    #[test]
    fn parallel_and_end_to_end_and_point_cases() {
        // Parallel, overlapping in x: distance is the offset.
        let a = Capsule {
            p0: v(0.0, 0.0, 0.0),
            p1: v(1.0, 0.0, 0.0),
            radius: 0.0,
        };
        let b = Capsule {
            p0: v(0.5, 0.7, 0.0),
            p1: v(2.0, 0.7, 0.0),
            radius: 0.0,
        };
        assert!((proximity(&a, &b).gap - 0.7).abs() < 1e-14);
        // Collinear, end to end with a gap of 0.25.
        let c = Capsule {
            p0: v(1.25, 0.0, 0.0),
            p1: v(3.0, 0.0, 0.0),
            radius: 0.0,
        };
        assert!((proximity(&a, &c).gap - 0.25).abs() < 1e-14);
        // A sphere (zero-length capsule) against a segment, beyond its end.
        let s = Capsule {
            p0: v(-0.3, 0.4, 0.0),
            p1: v(-0.3, 0.4, 0.0),
            radius: 0.1,
        };
        let p = proximity(&s, &a);
        assert!((p.gap - (0.5 - 0.1)).abs() < 1e-14);
        assert!((p.on_b - v(0.0, 0.0, 0.0)).norm() < 1e-14);
        assert!((point_segment_distance(&v(0.5, 0.0, 2.0), &a.p0, &a.p1) - 2.0).abs() < 1e-14);
    }

    #[test]
    fn brute_force_agrees_on_random_segments() {
        let mut r = crate::rng::Rng::seed(5);
        let mut u = || 2.0 * r.uniform() - 1.0;
        for _ in 0..300 {
            let a = Capsule {
                p0: v(u(), u(), u()),
                p1: v(u(), u(), u()),
                radius: 0.0,
            };
            let b = Capsule {
                p0: v(u(), u(), u()),
                p1: v(u(), u(), u()),
                radius: 0.0,
            };
            let p = proximity(&a, &b);
            // Dense grid minimum is an upper bound that approaches the exact distance.
            let n = 200;
            let mut best = f64::INFINITY;
            for i in 0..=n {
                let pa = a.p0 + (a.p1 - a.p0) * (i as f64 / n as f64);
                best = best.min(point_segment_distance(&pa, &b.p0, &b.p1));
            }
            assert!(p.gap <= best + 1e-12, "{} > {best}", p.gap);
            // Grid spacing |d1|/n bounds the grid's excess over the minimum.
            assert!(best - p.gap <= (a.p1 - a.p0).norm() / n as f64 + 1e-12);
        }
    }
}
