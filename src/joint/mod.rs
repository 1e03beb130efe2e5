//! The spatial-joint workbench (report section A 4.7): the 3-5R parallel pointing joint of
//! the Carpal Wrist family. Pure engine: typed scenario in, typed results out.
//!
//! - [`kinematics`]: geometry, forward kinematics by the midplane construction, closed-form
//!   inverse kinematics with branch by continuity, rates, Jacobian, singularity measures;
//! - [`scenario`]: the scenario schema and its validation;
//! - [`workspace`], [`tracking`], [`loads`], [`thrust`], [`operator`]: the studies.

pub mod bench;
pub mod error;
pub mod kinematics;
pub mod loads;
pub mod operator;
pub mod scenario;
pub mod skeleton;
pub mod thrust;
pub mod tracking;
pub mod workspace;

use serde::{Deserialize, Serialize};

pub use bench::JointBench;
pub use error::JointError;
pub use kinematics::{Geometry, Measures, Pose, Unreachable};
pub use scenario::{JointScenario, LengthUnit, PoseSpec};

use crate::check::CheckLine;
use crate::monitor::Monitor;

/// The design as run (angles in degrees), for the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Design {
    pub length_unit: String,
    pub base_radius: f64,
    pub link_length: f64,
    pub leg_azimuths_deg: [f64; 3],
    pub actuator_zero_deg: [f64; 3],
    pub theta_range_deg: [f64; 2],
    pub plunge_range: [f64; 2],
    pub plunge_nominal: f64,
    pub characteristic_length: f64,
    /// Radius of the circle the knees (leg midpoints) sweep at the home pose.
    pub home_knee_radius: f64,
    /// Model angle of every leg at the home pose (tilt 0, nominal plunge), deg.
    pub home_theta_deg: f64,
    pub singularity_margin: f64,
}

/// One evaluated pose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseResult {
    /// What was asked, as text (e.g. "tilt 45°, az 0°, P 3.3").
    pub input: String,
    pub reachable: bool,
    /// Why not, when not reachable.
    pub why: Option<String>,
    /// Actuator readings (deg).
    pub actuator_deg: Option<[f64; 3]>,
    /// Model angles θ (deg).
    pub theta_deg: Option<[f64; 3]>,
    pub centre: Option<[f64; 3]>,
    pub pointing: Option<[f64; 3]>,
    pub tilt_deg: Option<f64>,
    pub azimuth_deg: Option<f64>,
    pub plunge: Option<f64>,
    pub measures: Option<Measures>,
    /// All four measures at or above the scenario's singularity margin.
    pub singularity_free: bool,
}

/// Everything a run produces.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointResults {
    pub name: String,
    pub description: String,
    pub source: String,
    pub design: Design,
    pub poses: Vec<PoseResult>,
    pub workspace: Option<workspace::WorkspaceResult>,
    pub tracking: Option<tracking::TrackingResult>,
    pub loads: Option<loads::LoadsResult>,
    pub thrust: Option<thrust::ThrustResult>,
    /// The report's claims, checked (not gating).
    pub claims: Vec<CheckLine>,
    pub cancelled: bool,
}

impl JointResults {
    /// The title: "Spatial joint: <name>", without doubling a name that already starts with
    /// the workbench's title.
    pub fn title(&self) -> String {
        let name = self.name.trim();
        let head = "spatial joint";
        let stripped = match name.get(..head.len()) {
            Some(h) if h.eq_ignore_ascii_case(head) => name[head.len()..]
                .trim_start_matches([':', ' ', '-', '—'])
                .trim(),
            _ => name,
        };
        if stripped.is_empty() {
            "Spatial joint".to_string()
        } else {
            format!("Spatial joint: {stripped}")
        }
    }
}

fn v(x: &kinematics::V3) -> [f64; 3] {
    [x.x, x.y, x.z]
}

/// Evaluate one pose.
pub fn evaluate(g: &Geometry, spec: &PoseSpec, plunge_nominal: f64, margin: f64) -> PoseResult {
    let unit_free = |x: f64| format!("{x:.4}");
    let (input, solved) = match spec {
        PoseSpec::Pointing {
            tilt_deg,
            azimuth_deg,
            plunge,
        } => {
            let p = plunge.unwrap_or(plunge_nominal);
            let input = format!("tilt {tilt_deg}°, az {azimuth_deg}°, P {}", unit_free(p));
            let solved = match Pose::from_angles(tilt_deg.to_radians(), azimuth_deg.to_radians(), p)
            {
                None => Err(JointError::from(Unreachable::Undefined)),
                Some(pose) => kinematics::reach(g, &pose, None)
                    .map(|th| (th, pose))
                    .map_err(JointError::from),
            };
            (input, solved)
        }
        PoseSpec::Actuators { deg } => {
            let deg = scenario::arr3(deg);
            let input = format!("actuators [{}, {}, {}]°", deg[0], deg[1], deg[2]);
            let theta = g.from_readings(&deg.map(f64::to_radians));
            let solved = match kinematics::forward(g, &theta) {
                Err(e) => Err(JointError::from(e)),
                Ok(pose) => {
                    let outside = theta
                        .iter()
                        .position(|t| *t < g.theta_min || *t > g.theta_max);
                    match outside {
                        Some(i) => Err(JointError::from(Unreachable::ActuatorLimit {
                            leg: i,
                            theta_deg: theta[i].to_degrees(),
                        })),
                        None => {
                            let p = pose.plunge();
                            if p < g.plunge_min || p > g.plunge_max {
                                Err(JointError::from(Unreachable::PlungeRange { plunge: p }))
                            } else {
                                Ok((theta, pose))
                            }
                        }
                    }
                }
            };
            (input, solved)
        }
    };
    match solved {
        Ok((theta, pose)) => {
            let m = kinematics::measures(g, &theta, &pose);
            PoseResult {
                input,
                reachable: true,
                why: None,
                actuator_deg: Some(g.readings(&theta).map(f64::to_degrees)),
                theta_deg: Some(theta.map(f64::to_degrees)),
                centre: Some(v(&pose.centre())),
                pointing: Some(v(&pose.pointing())),
                tilt_deg: Some(pose.tilt().to_degrees()),
                azimuth_deg: Some(pose.azimuth().to_degrees()),
                plunge: Some(pose.plunge()),
                singularity_free: m.min() >= margin,
                measures: Some(m),
            }
        }
        Err(why) => PoseResult {
            input,
            reachable: false,
            why: Some(why.to_string()),
            actuator_deg: None,
            theta_deg: None,
            centre: None,
            pointing: None,
            tilt_deg: None,
            azimuth_deg: None,
            plunge: None,
            measures: None,
            singularity_free: false,
        },
    }
}

/// The design summary.
pub fn design(s: &JointScenario) -> Design {
    let g = s.geometry.geometry();
    let home = Pose::from_angles(0.0, 0.0, s.geometry.plunge_nominal)
        .and_then(|p| kinematics::inverse(&g, &p, None).ok());
    let (knee, th) = match home {
        Some(t) => {
            let m = g.midpoints(&t);
            (m[0].xy().norm(), t[0].to_degrees())
        }
        None => (f64::NAN, f64::NAN),
    };
    Design {
        length_unit: s.length_unit.label().into(),
        base_radius: g.base_radius,
        link_length: g.link_length,
        leg_azimuths_deg: scenario::arr3(&s.geometry.leg_azimuths_deg),
        actuator_zero_deg: scenario::arr3(&s.geometry.actuator_zero_deg),
        theta_range_deg: [s.geometry.theta_min_deg, s.geometry.theta_max_deg],
        plunge_range: [g.plunge_min, g.plunge_max],
        plunge_nominal: s.geometry.plunge_nominal,
        characteristic_length: g.char_length,
        home_knee_radius: knee,
        home_theta_deg: th,
        singularity_margin: s.singularity_margin,
    }
}

/// Run a scenario: the poses, then each study it asks for.
pub fn run(s: &JointScenario, monitor: &dyn Monitor) -> JointResults {
    let g = s.geometry.geometry();
    let poses: Vec<PoseResult> = s
        .poses
        .iter()
        .map(|p| evaluate(&g, p, s.geometry.plunge_nominal, s.singularity_margin))
        .collect();
    let mut claims = Vec::new();
    let mut cancelled = false;
    let workspace = s.workspace.as_ref().map(|w| {
        monitor.report(0.05, "workspace map");
        let r = workspace::map(
            &g,
            w,
            s.singularity_margin,
            s.geometry.plunge_nominal,
            monitor,
        );
        cancelled |= r.cancelled;
        claims.extend(workspace::claims(&r));
        r
    });
    let tracking = if cancelled || monitor.is_cancelled() {
        cancelled = true;
        None
    } else {
        s.sun_tracking.as_ref().map(|t| {
            monitor.report(0.7, "sun tracking");
            let r = tracking::track(&g, t, s.geometry.plunge_nominal, s.geometry.working_radius);
            claims.extend(tracking::claims(&r, s.length_unit.label()));
            r
        })
    };
    let loads = if cancelled || monitor.is_cancelled() {
        cancelled = true;
        None
    } else {
        s.loads.as_ref().map(|l| {
            monitor.report(0.8, "loads");
            let mut r = loads::sweep(&g, l, s.geometry.plunge_nominal, s.length_unit);
            r.map = l.workspace.as_ref().map(|w| {
                monitor.report(0.85, "loads over the workspace");
                loads::workspace_map(
                    &g,
                    l,
                    w,
                    s.singularity_margin,
                    s.geometry.plunge_nominal,
                    s.length_unit,
                )
            });
            r.actuator = l.actuator.as_ref().map(|a| {
                let mut demands = vec![(
                    format!(
                        "tilt {}°, full azimuth turn (the report's case)",
                        l.tilt_deg
                    ),
                    r.peak_torque_lbf_in,
                )];
                if let Some(m) = &r.map {
                    demands.push((
                        "workspace, tilt ≤ 90°, singularity-free".to_string(),
                        m.hemisphere_torque.value,
                    ));
                }
                loads::rate(a, &demands)
            });
            r
        })
    };
    let thrust = if cancelled || monitor.is_cancelled() {
        cancelled = true;
        None
    } else {
        s.thrust.as_ref().map(|t| {
            monitor.report(0.95, "thrust from torques");
            thrust::map(
                &g,
                t,
                s.singularity_margin,
                s.geometry.plunge_nominal,
                s.length_unit,
            )
        })
    };
    monitor.report(1.0, "done");
    JointResults {
        name: s.name.clone(),
        description: s.description.clone(),
        source: s.source.clone(),
        design: design(s),
        poses,
        workspace,
        tracking,
        loads,
        thrust,
        claims,
        cancelled,
    }
}
