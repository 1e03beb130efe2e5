//! Validation of a parsed quad-trap scenario: field paths, ranges and hints.

use super::*;
use crate::quadtrap::contact::nonneg;
use crate::validate::{Checker, Validate};

impl Validate for QuadTrapScenario {
    fn validate(&self, c: &mut Checker) {
        if self.name.trim().is_empty() {
            c.fail("name", "is empty", "a short name", "");
        }
        c.finite_in("gravity_m_s2", self.gravity_m_s2, 0.1, 100.0, "m/s^2");
        c.at("trap", |c| self.trap.validate(c));
        c.at("payload", |c| self.payload.validate(c));
        c.at("contact", |c| {
            c.at("payload", |c| self.contact.payload.validate(c));
            c.at("friction", |c| self.contact.friction.validate(c));
            c.at("stop", |c| self.contact.stop.validate(c));
            c.at("interlock", |c| self.contact.interlock.validate(c));
        });
        c.at("launch", |c| self.launch.validate(c));
        c.at("sensors", |c| self.sensors.validate(c));
        c.at("integrator", |c| {
            c.finite_in("rtol", self.integrator.rtol, 1e-13, 1e-2, "");
            c.finite_in("atol", self.integrator.atol, 1e-13, 1e-2, "");
            c.finite_in("dt_min_s", self.integrator.dt_min_s, 1e-15, 1e-3, "s");
            if self.integrator.max_steps < 1000 {
                c.fail(
                    "max_steps",
                    format!("is {}", self.integrator.max_steps),
                    "an integer >= 1000",
                    "a 30 s shot needs a few thousand steps",
                );
            }
        });
        let record = self.sensors.record_s();
        c.at("trigger", |c| match &self.trigger {
            Trigger::FixedDelay { delay_s } => {
                delay_s.validate_in(c, "delay_s", 0.0, 1e3, "s");
                if delay_s.mean() >= record && record.is_finite() {
                    c.fail(
                        "delay_s",
                        format!("has mean {} s, not shorter than the record", delay_s.mean()),
                        format!("a delay below the {record} s record"),
                        "the trap must fire during the record (sensors.samples / sample_rate_hz)",
                    );
                }
            }
            Trigger::TunedDelay { offset_s } => {
                offset_s.validate_in(c, "offset_s", -10.0, 10.0, "s");
                if offset_s.mean().abs() >= record && record.is_finite() {
                    c.fail(
                        "offset_s",
                        format!("has mean {} s, beyond the record", offset_s.mean()),
                        format!("|offset| below the {record} s record"),
                        "",
                    );
                }
            }
            Trigger::Ranger(r) => r.validate(c),
        });
        c.at("study", |c| match &self.study {
            Study::Shot(e) => e.validate(c),
            Study::Series {
                shots,
                convergence_shots,
                ..
            } => {
                if *shots == 0 || *shots > MAX_SHOTS {
                    c.fail(
                        "shots",
                        format!("is {shots}"),
                        format!("an integer in 1..={MAX_SHOTS}"),
                        "QT1 had about 50 shots",
                    );
                }
                if *convergence_shots > *shots {
                    c.fail(
                        "convergence_shots",
                        format!("is {convergence_shots}, more than the {shots} shots"),
                        "at most `shots`",
                        "",
                    );
                }
            }
            Study::DesignChecks(d) => d.validate(c),
            Study::Acceptance(a) => a.validate(c),
            Study::Capture(k) => k.validate(c),
            Study::Sensitivity(s) => {
                s.shot.validate(c);
                if s.factors.is_empty() || s.factors.iter().any(|f| !(*f > 0.0 && f.is_finite())) {
                    c.fail(
                        "factors",
                        format!("is {:?}", s.factors),
                        "a non-empty list of finite factors > 0",
                        "e.g. [0.5, 2.0]",
                    );
                }
                if s.shots > 2000 {
                    c.fail(
                        "shots",
                        format!("is {}", s.shots),
                        "at most 2000 per variation",
                        "",
                    );
                }
            }
        });
        // Cross-field: the knob must be able to reach the plates, the body must not.
        let p = &self.payload;
        let l = &self.launch;
        if p.boom_length_m.is_finite() && l.apex_above_plates_m.is_finite() {
            let body_top_at_apex = l.apex_above_plates_m - p.boom_length_m;
            if body_top_at_apex > -p.knob_radius_m {
                c.fail(
                    "launch.apex_above_plates_m",
                    format!(
                        "is {} m with a {} m boom: the payload body would rise into the plates",
                        l.apex_above_plates_m, p.boom_length_m
                    ),
                    "an apex below the boom length",
                    "lower the apex or lengthen the boom",
                );
            }
        }
    }
}

impl Validate for ShotErrors {
    fn validate(&self, c: &mut Checker) {
        let fields = [
            ("offset_x_m", self.offset_x_m, 10.0),
            ("offset_y_m", self.offset_y_m, 10.0),
            ("velocity_x_m_s", self.velocity_x_m_s, 20.0),
            ("velocity_y_m_s", self.velocity_y_m_s, 20.0),
            ("speed_error_m_s", self.speed_error_m_s, 20.0),
            ("tilt_x_deg", self.tilt_x_deg, 60.0),
            ("tilt_y_deg", self.tilt_y_deg, 60.0),
            ("tilt_rate_x_deg_s", self.tilt_rate_x_deg_s, 1000.0),
            ("tilt_rate_y_deg_s", self.tilt_rate_y_deg_s, 1000.0),
            ("timing_s", self.timing_s, 10.0),
            ("trigger_error_s", self.trigger_error_s, 10.0),
        ];
        for (f, v, lim) in fields {
            if let Some(x) = v {
                c.finite_in(f, x, -lim, lim, "");
            }
        }
    }
}

impl Validate for Trap {
    fn validate(&self, c: &mut Checker) {
        for (f, v, u) in [
            ("bar_length_m", self.bar_length_m, "m"),
            ("bar_diameter_m", self.bar_diameter_m, "m"),
            ("bar_mass_kg", self.bar_mass_kg, "kg"),
            ("block_mass_kg", self.block_mass_kg, "kg"),
            ("block_size_m", self.block_size_m, "m"),
            ("open_side_m", self.open_side_m, "m"),
            ("tube_length_m", self.tube_length_m, "m"),
            ("tube_diameter_m", self.tube_diameter_m, "m"),
            ("wire_length_m", self.wire_length_m, "m"),
            ("wire_stiffness_n_m", self.wire_stiffness_n_m, "N/m"),
        ] {
            c.positive(f, v, u);
        }
        for (f, v, u) in [
            ("fitting_length_m", self.fitting_length_m, "m"),
            ("tube_offset_m", self.tube_offset_m, "m"),
            ("wire_damping_n_s_m", self.wire_damping_n_s_m, "N s/m"),
            ("spring_rate_n_m", self.spring_rate_n_m, "N/m"),
            ("spring_slack_side_m", self.spring_slack_side_m, "m"),
            ("slide_damping_n_s_m", self.slide_damping_n_s_m, "N s/m"),
            ("slide_friction_n", self.slide_friction_n, "N"),
            ("solenoid_delay_s", self.solenoid_delay_s, "s"),
        ] {
            nonneg(c, f, v, u);
        }
        let reach = self.bar_length_m / 2.0 - self.fitting_length_m;
        if self.open_side_m / 2.0 > reach + 1e-9 && reach.is_finite() {
            c.fail(
                "open_side_m",
                format!(
                    "is {} m: the blocks would sit beyond the end fittings ({} m from the centre)",
                    self.open_side_m, reach
                ),
                format!(
                    "open_side_m <= bar_length_m - 2 fitting_length_m = {}",
                    2.0 * reach
                ),
                "shorten the open side or the fittings",
            );
        }
        // The wires must reach the open corners (a release angle below 90°).
        let r_open = self.open_side_m / 2.0 * std::f64::consts::SQRT_2;
        if self.wire_length_m.is_finite() && self.wire_length_m <= r_open * 1.02 {
            c.fail(
                "wire_length_m",
                format!(
                    "is {} m: the open corners are {r_open:.3} m from the axis, so the release \
                     angle asin(r/l) would be {}",
                    self.wire_length_m,
                    if self.wire_length_m > r_open {
                        format!("{:.1}°", (r_open / self.wire_length_m).asin().to_degrees())
                    } else {
                        "undefined (the wires do not reach)".into()
                    }
                ),
                format!(
                    "a wire longer than 1.02 x the corner radius ({:.3} m), i.e. a release \
                     angle below about 78.5°",
                    1.02 * r_open
                ),
                "lengthen the wires or close the open square",
            );
        }
        c.at("plate", |c| {
            let p = &self.plate;
            for (f, v) in [
                ("flank_m", p.flank_m),
                ("notch_depth_m", p.notch_depth_m),
                ("groove_radius_m", p.groove_radius_m),
                ("thickness_m", p.thickness_m),
            ] {
                c.positive(f, v, "m");
            }
            nonneg(c, "level_step_m", p.level_step_m, "m");
            nonneg(c, "latch_play_m", p.latch_play_m, "m");
            if p.flank_m <= std::f64::consts::SQRT_2 * p.notch_depth_m {
                c.fail(
                    "flank_m",
                    format!(
                        "is {} m: the V would not be concave (needs flank > √2 x notch depth = {:.4} m)",
                        p.flank_m,
                        std::f64::consts::SQRT_2 * p.notch_depth_m
                    ),
                    "flank_m > √2 notch_depth_m",
                    "a plate whose edge bulges towards the centre pushes the boom away from its notch",
                );
            }
            let a_min = (p.notch_depth_m + p.groove_radius_m) / std::f64::consts::SQRT_2;
            if a_min >= self.open_side_m / 2.0 {
                c.fail(
                    "notch_depth_m",
                    format!(
                        "gives a closed half-side {a_min:.4} m, not below the open half-side {} m",
                        self.open_side_m / 2.0
                    ),
                    "(notch_depth_m + groove_radius_m)/√2 < open_side_m/2",
                    "the trap would have no travel",
                );
            }
        });
    }
}

impl Validate for Payload {
    fn validate(&self, c: &mut Checker) {
        for (f, v, u) in [
            ("mass_kg", self.mass_kg, "kg"),
            ("diameter_m", self.diameter_m, "m"),
            ("height_m", self.height_m, "m"),
            ("boom_length_m", self.boom_length_m, "m"),
            ("boom_diameter_m", self.boom_diameter_m, "m"),
            ("boom_mass_kg", self.boom_mass_kg, "kg"),
            ("knob_radius_m", self.knob_radius_m, "m"),
            ("boom_yield_strength_pa", self.boom_yield_strength_pa, "Pa"),
            ("boom_modulus_pa", self.boom_modulus_pa, "Pa"),
        ] {
            c.positive(f, v, u);
        }
        nonneg(c, "knob_mass_kg", self.knob_mass_kg, "kg");
        nonneg(c, "drag_area_m2", self.drag_area_m2, "m^2");
        c.finite_in(
            "flywheel_angular_momentum_kg_m2_s",
            self.flywheel_angular_momentum_kg_m2_s,
            -1e6,
            1e6,
            "kg m^2/s",
        );
        if self.knob_radius_m < self.boom_diameter_m / 2.0 {
            c.fail(
                "knob_radius_m",
                format!(
                    "is {} m, smaller than the boom radius {} m",
                    self.knob_radius_m,
                    self.boom_diameter_m / 2.0
                ),
                "knob_radius_m >= boom_diameter_m / 2",
                "the knob is the boom's stop; it must be at least as wide as the boom",
            );
        }
    }
}

impl Validate for Launch {
    fn validate(&self, c: &mut Checker) {
        c.positive("trap_height_m", self.trap_height_m, "m");
        c.finite_in(
            "apex_above_plates_m",
            self.apex_above_plates_m,
            -10.0,
            1e3,
            "m",
        );
        c.positive("stroke_m", self.stroke_m, "m");
        nonneg(c, "valve_delay_s", self.valve_delay_s, "s");
        self.offset_x_m
            .validate_in(c, "offset_x_m", -10.0, 10.0, "m");
        self.offset_y_m
            .validate_in(c, "offset_y_m", -10.0, 10.0, "m");
        self.velocity_x_m_s
            .validate_in(c, "velocity_x_m_s", -20.0, 20.0, "m/s");
        self.velocity_y_m_s
            .validate_in(c, "velocity_y_m_s", -20.0, 20.0, "m/s");
        self.speed_error_m_s
            .validate_in(c, "speed_error_m_s", -20.0, 20.0, "m/s");
        self.tilt_x_deg
            .validate_in(c, "tilt_x_deg", -60.0, 60.0, "deg");
        self.tilt_y_deg
            .validate_in(c, "tilt_y_deg", -60.0, 60.0, "deg");
        self.tilt_rate_x_deg_s
            .validate_in(c, "tilt_rate_x_deg_s", -1e3, 1e3, "deg/s");
        self.tilt_rate_y_deg_s
            .validate_in(c, "tilt_rate_y_deg_s", -1e3, 1e3, "deg/s");
        self.timing_s.validate_in(c, "timing_s", -10.0, 10.0, "s");
    }
}

impl Validate for Sensors {
    fn validate(&self, c: &mut Checker) {
        c.finite_in("sample_rate_hz", self.sample_rate_hz, 1.0, 1e5, "Hz");
        if self.samples < 100 || self.samples > 10_000_000 {
            c.fail(
                "samples",
                format!("is {}", self.samples),
                "an integer in 100..=10000000",
                "the report's DAQ took 15000 samples at 500 Hz",
            );
        }
        nonneg(c, "bandwidth_hz", self.bandwidth_hz, "Hz");
        nonneg(c, "noise_g", self.noise_g, "g");
    }
}

impl Validate for AcceptanceStudy {
    fn validate(&self, c: &mut Checker) {
        if self.axes.is_empty() || self.axes.len() > 3 {
            c.fail(
                "axes",
                format!("has {} axes", self.axes.len()),
                "1 to 3 axes",
                "e.g. OffsetX and ArrivalSpeed",
            );
        }
        for (i, a) in self.axes.iter().enumerate() {
            c.at(&format!("axes[{i}]"), |c| {
                let ok =
                    c.finite_in("lo", a.lo, -1e3, 1e3, "") & c.finite_in("hi", a.hi, -1e3, 1e3, "");
                if ok && a.hi <= a.lo {
                    c.fail(
                        "hi",
                        format!("is {}, not above lo = {}", a.hi, a.lo),
                        "hi > lo",
                        "",
                    );
                }
                if a.points < 2 || a.points > 200 {
                    c.fail(
                        "points",
                        format!("is {}", a.points),
                        "an integer in 2..=200",
                        "",
                    );
                }
                if a.axis == Axis::ArrivalSpeed && a.lo < 0.0 {
                    c.fail(
                        "lo",
                        format!("is {} m/s", a.lo),
                        "an arrival speed >= 0",
                        "0 means the knob just reaches the plates",
                    );
                }
            });
            if self.axes[..i].iter().any(|b| b.axis == a.axis) {
                c.fail(
                    &format!("axes[{i}].axis"),
                    format!("repeats {:?}", a.axis),
                    "distinct axes",
                    "",
                );
            }
        }
        if self.refine_levels > 6 {
            c.fail(
                "refine_levels",
                format!("is {}", self.refine_levels),
                "at most 6",
                "each level halves the cell size near the boundary",
            );
        }
        if self.max_shots == 0 || self.max_shots > MAX_SHOTS {
            c.fail(
                "max_shots",
                format!("is {}", self.max_shots),
                format!("an integer in 1..={MAX_SHOTS}"),
                "",
            );
        }
    }
}

fn validate_window(c: &mut Checker, w: &WindowSource) {
    match w {
        WindowSource::Gaussian {
            sigma_axial_m,
            sigma_transverse_m,
            centroid_axial_m,
            centroid_transverse_m,
            angle_deg,
            ..
        } => {
            c.positive("sigma_axial_m", *sigma_axial_m, "m");
            c.positive("sigma_transverse_m", *sigma_transverse_m, "m");
            c.finite_in("centroid_axial_m", *centroid_axial_m, -1e5, 1e5, "m");
            c.finite_in(
                "centroid_transverse_m",
                *centroid_transverse_m,
                -1e5,
                1e5,
                "m",
            );
            c.finite_in("angle_deg", *angle_deg, -180.0, 180.0, "deg");
        }
        WindowSource::Samples { points, .. } => {
            if points.is_empty() {
                c.fail("points", "is empty", "at least one sample", "");
            }
            if let Some(i) = points
                .iter()
                .position(|(a, b)| !a.is_finite() || !b.is_finite())
            {
                c.fail(
                    &format!("points[{i}]"),
                    "is not finite",
                    "finite (axial, transverse) pairs in m",
                    "",
                );
            }
        }
        WindowSource::Export {
            file,
            definition,
            variance_scale_pct,
            ..
        } => {
            if file.trim().is_empty() {
                c.fail(
                    "file",
                    "is empty",
                    "the path of a window export, relative to the scenario file",
                    "e.g. \"windows/capture_quick.window.json\" (write one with `mxer run \
                     scenarios/capture_quick.ron --window-out F.json`)",
                );
            }
            if !WINDOW_DEFINITIONS.contains(&definition.as_str()) {
                c.fail(
                    "definition",
                    format!("is {definition:?}"),
                    "one of \"EOP\", \"CAP\", \"ORB\"",
                    "CAP (closest approach to a fixed payload point) is the trap's: the trap \
                     meets the payload where the tip comes closest to it",
                );
            }
            c.positive("variance_scale_pct", *variance_scale_pct, "%");
        }
    }
}

impl Validate for CaptureStudy {
    fn validate(&self, c: &mut Checker) {
        let windows = [
            ("window", Some(&self.window)),
            ("compare_with", self.compare_with.as_ref()),
        ];
        for (field, w) in windows {
            let Some(w) = w else { continue };
            c.at(field, |c| validate_window(c, w));
        }
        if self.draws == 0 || self.draws > 10_000_000 {
            c.fail(
                "draws",
                format!("is {}", self.draws),
                "an integer in 1..=10000000",
                "",
            );
        }
        nonneg(c, "trigger_sigma_s", self.trigger_sigma_s, "s");
        c.at("map", |c| self.map.validate(c));
        for (f, v) in [
            ("size_factors", &self.size_factors),
            ("window_scales", &self.window_scales),
        ] {
            if v.iter().any(|x| !(*x > 0.0 && x.is_finite())) {
                c.fail(f, format!("is {v:?}"), "finite factors > 0", "");
            }
        }
        if self
            .trigger_sigmas_s
            .iter()
            .any(|x| !(*x >= 0.0 && x.is_finite()))
        {
            c.fail(
                "trigger_sigmas_s",
                format!("is {:?}", self.trigger_sigmas_s),
                "finite sigmas >= 0 s",
                "",
            );
        }
    }
}
