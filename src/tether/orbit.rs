//! The orbit set-up shared by the tether and the capture-window workbenches: the Kepler
//! figures of the facility orbit (section B Table 3 = section C Table 2, "Tether Facility
//! Orbit") and the rigid-tether rendezvous they imply (the capture tip at perigee against a
//! payload on a circular orbit, section C Table 2 "Payload orbit").
//!
//! [`rendezvous`] is pure (no I/O, no state): facility orbit (perigee, apogee, mu) and a
//! rigid tether (length, mass per length, end masses, spin rate) in, [`Rendezvous`] out.
//!
//! The rigid picture: the tether is a straight rod along the local vertical at perigee,
//! ballast (end 0) up, capture mass (end 1) down, spinning about the CM so that the lower tip
//! moves *slower* than the CM (the report's negative omega; a prograde spin in our frame, see
//! the `tether` module docs). The tip then sits d below the CM, at radius r_p - d, moving at
//! v_p - |omega| d horizontally. A payload on a circular orbit at that radius moves at
//! sqrt(mu / (r_p - d)); the rendezvous is exact when the two speeds agree.
//!
//! Finding (tested in `tests/tether_kepler.rs`): the tables' omega and payload radius satisfy
//! the rendezvous with d = r_p - r_payload = 90,860.26 m, i.e. a CM-to-tip distance longer
//! than the 90 km tether itself; with the tables' own masses the rigid CM sits 9,997 m
//! (Table 3: 10 t ballast, 500 kg capture mass) or 7,683 m (section C: 11 t, 250 kg) below the
//! ballast, so the rigid tip is ~80-82 km below the CM and ~9-11 km *above* the payload orbit.
//! The report does not say how it chose omega; [`Rendezvous::rate_for_rendezvous_rad_s`]
//! gives the rate that would make the rigid tip meet a circular payload at its own radius.

use serde::{Deserialize, Serialize};

use super::init::initial_state;
use super::kepler::{
    circular_speed_and_period, payload_radius_for_rate, KeplerOrbit, MU_EARTH_REPORT,
    MU_EARTH_TABLES,
};
use super::scenario::{EndBody, TetherScenario};
use super::TetherError;
use crate::validate::Violation;

/// The printed entries of section B Table 3 / section C Table 2 (facility orbit, omega and
/// the section C payload orbit), to compare the computed figures with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrintedOrbitTable {
    pub mu_m3_s2: f64,
    pub perigee_radius_m: f64,
    pub apogee_radius_m: f64,
    pub period_s: f64,
    pub semi_major_axis_m: f64,
    pub eccentricity: f64,
    pub perigee_speed_m_s: f64,
    pub apogee_speed_m_s: f64,
    /// "omega of tether fac.", rad/s (printed negative: lower tip slower than the CM).
    pub omega_rad_s: f64,
    /// Section C Table 2 payload orbit radius, m.
    pub payload_radius_m: f64,
    /// Section C Table 2 payload "Vp", m/s.
    pub payload_speed_m_s: f64,
    /// Section C Table 2 payload "Time for one orbit", s.
    pub payload_period_s: f64,
}

/// The printed table (both tables share these numbers).
pub const PRINTED_TABLE: PrintedOrbitTable = PrintedOrbitTable {
    mu_m3_s2: 3.986e14,
    perigee_radius_m: 6_785_136.00,
    apogee_radius_m: 14_823_136.00,
    period_s: 11_176.25,
    semi_major_axis_m: 10_804_136.00,
    eccentricity: 0.371_987_172,
    perigee_speed_m_s: 8_977.690_593,
    apogee_speed_m_s: 4_109.444_293,
    omega_rad_s: -0.013_881_192,
    payload_radius_m: 6_694_275.739,
    payload_speed_m_s: 7_716.441_86,
    payload_period_s: 5_450.876_936,
};

/// A rigid tether for the rendezvous: a uniform rod with point masses at its ends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RigidTetherSpec {
    /// Length between the end bodies, m (unstretched, or stretched for an elastic estimate).
    pub length_m: f64,
    /// Mass per length, kg/m.
    pub mass_per_length_kg_m: f64,
    /// Upper end (ballast / facility, end 0), kg.
    pub ballast_mass_kg: f64,
    /// Lower end (capture mass, end 1), kg.
    pub tip_mass_kg: f64,
    /// Spin rate magnitude, rad/s, in the sense that makes the lower tip slower than the CM
    /// (the report prints it as -0.013881192; this workbench's scenarios carry +0.013881192).
    pub spin_rate_rad_s: f64,
}

/// The facility orbit's derived figures and the rigid-tether rendezvous at perigee.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rendezvous {
    /// Period, e, a, perigee and apogee speeds.
    pub orbit: KeplerOrbit,
    /// CM distance below the ballast (rigid, unstretched rod), m.
    pub cm_below_ballast_m: f64,
    /// d: tip distance below the CM, m.
    pub cm_to_tip_m: f64,
    /// Tip radius at perigee, r_p - d, m.
    pub tip_radius_m: f64,
    /// Tip speed at perigee, v_p - omega d (horizontal), m/s.
    pub tip_speed_m_s: f64,
    /// Circular-orbit speed at the tip radius, sqrt(mu / (r_p - d)), m/s.
    pub circular_speed_at_tip_m_s: f64,
    /// Circular-orbit period at the tip radius, s.
    pub circular_period_at_tip_s: f64,
    /// tip speed - circular speed at the tip radius, m/s (0 = exact rendezvous).
    pub speed_mismatch_m_s: f64,
    /// The spin rate that would make the rigid tip meet a circular payload at its own
    /// radius: (v_p - sqrt(mu/(r_p - d))) / d, rad/s.
    pub rate_for_rendezvous_rad_s: f64,
    /// The payload radius at which the given spin rate gives an exact rendezvous (whatever
    /// the tether geometry): sqrt(mu/r) = v_p - omega (r_p - r), m. (How the tables'
    /// 6,694,275.739 m follows from their omega.)
    pub payload_radius_for_rate_m: f64,
    /// r_p minus that radius: the CM-to-tip distance the rate implies, m.
    pub implied_cm_to_tip_m: f64,
    /// Circular speed and period at `payload_radius_for_rate_m`.
    pub payload_speed_m_s: f64,
    pub payload_period_s: f64,
}

fn bad(problem: String, expected: &str, hint: &str) -> TetherError {
    TetherError::Invalid(vec![Violation {
        path: "rendezvous".into(),
        problem,
        expected: expected.into(),
        hint: hint.into(),
    }])
}

/// Facility orbit (perigee and apogee radius from the Earth's centre, m; mu, m^3/s^2) and a
/// rigid tether: the Table 3 derived figures and the rendezvous they imply (see the module
/// docs). Errors name the offending input.
pub fn rendezvous(
    perigee_radius_m: f64,
    apogee_radius_m: f64,
    mu_m3_s2: f64,
    tether: &RigidTetherSpec,
) -> Result<Rendezvous, TetherError> {
    let orbit = KeplerOrbit::from_perigee_apogee(perigee_radius_m, apogee_radius_m, mu_m3_s2)?;
    let t = tether;
    let ok = |x: f64| x.is_finite() && x >= 0.0;
    if !(ok(t.length_m) && t.length_m > 0.0) {
        return Err(bad(
            format!("length_m is {}", t.length_m),
            "a finite length > 0 m",
            "the tether length between the end bodies",
        ));
    }
    if !(ok(t.mass_per_length_kg_m) && ok(t.ballast_mass_kg) && ok(t.tip_mass_kg)) {
        return Err(bad(
            format!(
                "masses {} kg/m, {} kg, {} kg",
                t.mass_per_length_kg_m, t.ballast_mass_kg, t.tip_mass_kg
            ),
            "finite, >= 0",
            "mass per length and end masses",
        ));
    }
    let l = t.length_m;
    let mt = t.ballast_mass_kg + t.tip_mass_kg + t.mass_per_length_kg_m * l;
    if mt <= 0.0 {
        return Err(bad("total mass is 0".into(), "some mass", ""));
    }
    let w = t.spin_rate_rad_s;
    if !(w.is_finite() && w > 0.0) {
        return Err(bad(
            format!("spin_rate_rad_s is {w}"),
            "a finite rate > 0 rad/s (magnitude; the sense slows the lower tip)",
            "Table 3 prints -0.013881192: pass 0.013881192",
        ));
    }
    let rp = orbit.perigee_radius_m;
    let vp = orbit.perigee_speed_m_s;
    let xc = (t.tip_mass_kg * l + 0.5 * t.mass_per_length_kg_m * l * l) / mt;
    let d = l - xc;
    if d >= rp {
        return Err(bad(
            format!("the tip would be {d} m below a CM at {rp} m"),
            "a tether shorter than the perigee radius",
            "",
        ));
    }
    let r_tip = rp - d;
    let (vc, pc) = circular_speed_and_period(r_tip, mu_m3_s2);
    let v_tip = vp - w * d;
    let r_pay = payload_radius_for_rate(rp, vp, w, mu_m3_s2);
    let (vpay, ppay) = circular_speed_and_period(r_pay, mu_m3_s2);
    Ok(Rendezvous {
        orbit,
        cm_below_ballast_m: xc,
        cm_to_tip_m: d,
        tip_radius_m: r_tip,
        tip_speed_m_s: v_tip,
        circular_speed_at_tip_m_s: vc,
        circular_period_at_tip_s: pc,
        speed_mismatch_m_s: v_tip - vc,
        rate_for_rendezvous_rad_s: (vp - vc) / d,
        payload_radius_for_rate_m: r_pay,
        implied_cm_to_tip_m: rp - r_pay,
        payload_speed_m_s: vpay,
        payload_period_s: ppay,
    })
}

/// The orbit set-up a scenario in orbit implies, as `mxer run` shows it: the Table 3
/// figures with the printed mu and with the mu that reproduces the tables' digits, the
/// rigid-tether rendezvous, and where the scenario's elastic tip actually starts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OrbitSetup {
    /// The tables' printed entries, for comparison.
    pub printed: PrintedOrbitTable,
    /// With mu = 3.986e14 (as printed).
    pub mu_printed: Rendezvous,
    /// With mu = 3.9860044e14 (reproduces the derived entries to their digits).
    pub mu_tables: Rendezvous,
    /// The scenario's own mu, m^3/s^2 (what the run uses).
    pub scenario_mu_m3_s2: f64,
    /// The scenario's initial state (t = 0, CM at perigee): tip distance below the CM, m.
    pub elastic_cm_to_tip_m: f64,
    /// Its tip radius, m, and tip speed, m/s.
    pub elastic_tip_radius_m: f64,
    pub elastic_tip_speed_m_s: f64,
    /// elastic minus rigid CM-to-tip distance (the stretch below the CM), m.
    pub elastic_stretch_below_cm_m: f64,
    /// The payload orbit the scenario's rate implies (circular), radius m and speed m/s.
    pub payload_radius_m: f64,
    pub payload_speed_m_s: f64,
    /// The report's rendezvous claims, checked, not gating.
    pub claims: Vec<crate::check::CheckLine>,
    /// By how much and why the elastic tip misses the rigid rendezvous.
    pub explanation: String,
}

/// The orbit set-up of a scenario in orbit (`PointEarth` with an orbit, massive ends, a
/// non-zero spin rate); `None` for anything else. Pure: builds the initial state only.
pub fn orbit_setup(s: &TetherScenario) -> Option<Result<OrbitSetup, TetherError>> {
    let (Some(mu), Some(o)) = (s.environment.central_mu(), &s.initial.orbit) else {
        return None;
    };
    let (EndBody::Mass(m0), EndBody::Mass(m1)) = (&s.end_0, &s.end_1) else {
        return None;
    };
    let w = s.initial.rotation_rate_rad_s;
    if w == 0.0 {
        return None;
    }
    Some(orbit_setup_inner(
        s,
        mu,
        o.perigee_radius_m,
        o.apogee_radius_m,
        *m0,
        *m1,
    ))
}

fn orbit_setup_inner(
    s: &TetherScenario,
    mu: f64,
    rp: f64,
    ra: f64,
    m0: f64,
    m1: f64,
) -> Result<OrbitSetup, TetherError> {
    use crate::check::CheckLine;
    let w = s.initial.rotation_rate_rad_s.abs();
    let spec = RigidTetherSpec {
        length_m: s.tether.length_m,
        mass_per_length_kg_m: s.tether.mass_per_length_kg_m,
        ballast_mass_kg: m0,
        tip_mass_kg: m1,
        spin_rate_rad_s: w,
    };
    let mu_printed = rendezvous(rp, ra, MU_EARTH_REPORT, &spec)?;
    let mu_tables = rendezvous(rp, ra, MU_EARTH_TABLES, &spec)?;
    let own = rendezvous(rp, ra, mu, &spec)?;
    let masses = super::cases::node_masses_of(s);
    let lay = initial_state(s, &masses)?;
    let n = lay.r.len();
    let tip = lay.r[n - 1];
    let vt = lay.v[n - 1];
    let norm = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let d_el = norm([tip[0] - lay.cm[0], tip[1] - lay.cm[1], tip[2] - lay.cm[2]]);
    let r_tip = norm(tip);
    let v_tip = norm(vt);
    let r_pay = own.payload_radius_for_rate_m;
    let v_pay = own.payload_speed_m_s;
    let stretch = d_el - own.cm_to_tip_m;
    // A capture mechanism's window is metres wide and the payload crosses it in about six
    // seconds (section A 1.2, section C): 1 m and 1 m/s are the scale of a rendezvous.
    let claims = vec![
        CheckLine::near(
            "report: rigid tip (scenario masses) on the payload orbit at perigee: tip radius − payload radius",
            own.tip_radius_m - r_pay,
            0.0,
            1.0,
            "m",
            "Table 3 / section C Table 2: omega and payload orbit radius; window of metres (A 1.2)",
        ),
        CheckLine::near(
            "report: elastic tip (initial state) on the payload orbit: tip radius − payload radius",
            r_tip - r_pay,
            0.0,
            1.0,
            "m",
            "same; the run's own initial state at perigee",
        ),
        CheckLine::near(
            "report: elastic tip speed − payload speed at perigee",
            v_tip - v_pay,
            0.0,
            1.0,
            "m/s",
            "a relative speed that crosses a metres-wide window in ~6 s (A 1.2)",
        ),
    ];
    let explanation = format!(
        "The tables' omega ({:.9} rad/s) and payload orbit ({:.3} m) meet only if the tip is {:.2} m below the CM. \
         A rigid rod with this scenario's masses ({m0} kg ballast, {m1} kg tip, {:.1} kg of tether) has its CM {:.1} m below \
         the ballast, so its tip is {:.1} m below the CM, {:.1} m above the payload orbit, and moves {:.3} m/s faster than a \
         circular payload at its own radius (the rate for an exact rigid rendezvous there is {:.9} rad/s). \
         The elastic tether stretches under the spin load (steady rotation, section 5.0), putting the tip {:.1} m further \
         down: {:.1} m from the payload orbit, moving {:.3} m/s relative to the payload. The report's rigid numbers do not \
         describe its elastic tether; the capture window is measured about the nominal elastic tip instead.",
        -w,
        r_pay,
        own.implied_cm_to_tip_m,
        s.tether.mass_per_length_kg_m * s.tether.length_m,
        own.cm_below_ballast_m,
        own.cm_to_tip_m,
        own.tip_radius_m - r_pay,
        own.speed_mismatch_m_s,
        own.rate_for_rendezvous_rad_s,
        stretch,
        r_tip - r_pay,
        v_tip - v_pay,
    );
    Ok(OrbitSetup {
        printed: PRINTED_TABLE,
        mu_printed,
        mu_tables,
        scenario_mu_m3_s2: mu,
        elastic_cm_to_tip_m: d_el,
        elastic_tip_radius_m: r_tip,
        elastic_tip_speed_m_s: v_tip,
        elastic_stretch_below_cm_m: stretch,
        payload_radius_m: r_pay,
        payload_speed_m_s: v_pay,
        claims,
        explanation,
    })
}
