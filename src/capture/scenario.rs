//! The capture-window scenario file (`scenarios/capture_*.ron`, top-level `Capture(...)`):
//! the section C system (Table 2), the dispersions (Table 1), the model resolution, the
//! capture search and the campaign size. SI units in field names; documented defaults.

use serde::{Deserialize, Serialize};

use crate::integrate::IntegratorConfig;
use crate::tether::TetherModel;
use crate::validate::{Checker, Validate};

/// Most samples per variance scaling (`campaign.samples`): 100,000 (at the report's
/// resolution about 11 h of one core per 100,000; more is a job for `--shard`).
pub const MAX_SAMPLES: usize = 100_000;

/// One capture-window study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptureScenario {
    /// Short identifier shown in lists.
    pub name: String,
    /// One line: what this scenario is for.
    pub description: String,
    /// The tether and payload system (section C Table 2).
    pub system: CaptureSystem,
    /// The parameter dispersions (section C Table 1).
    pub dispersions: Dispersions,
    /// Discretisation and integrator of every sample.
    pub model: CaptureModel,
    /// How each sample's tether starts and what is held fixed across samples
    /// (`capture::start`; issue 16 item 1). Default: section C's uniform strain at the
    /// nominal spin rate (reproduces the report's campaigns bit for bit). Left out of the
    /// serialised form (and so of the campaign hash) when default, so the hashes of
    /// campaigns from before this field stay.
    #[serde(default, skip_serializing_if = "super::start::is_default")]
    pub start: super::start::StartConfig,
    /// Error sources beyond the Table 1 parameters (`capture::sources`; issue 16 item 2),
    /// each off by default (the report models none); left out of the hash when all off.
    #[serde(default, skip_serializing_if = "super::sources::ErrorSources::all_off")]
    pub errors: super::sources::ErrorSources,
    /// How capture is searched for.
    #[serde(default)]
    pub search: SearchConfig,
    /// Samples, seed and variance scalings.
    pub campaign: CampaignConfig,
    /// Optional convergence study: a few samples re-run with dt halved and n doubled.
    /// Default: none.
    #[serde(default)]
    pub convergence: Option<ConvergenceConfig>,
    /// Phase portraits (Figs. 4-6): the minimum-, median- and maximum-error samples (ORB,
    /// first scaling) flown through capture with the first payload attached. Default true.
    #[serde(default = "yes")]
    pub phase_portraits: bool,
    /// Run only this contiguous block of sample indices (`mxer run --shard i/N` sets it;
    /// not part of the campaign hash). Default: none = every sample.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<crate::campaign::Shard>,
    /// Sample indices already finished, ascending (`mxer run --resume FILE` sets them from
    /// a partial shard): the run leaves them out. Not in the file; not hashed.
    #[serde(skip)]
    pub done: Vec<usize>,
}

impl CaptureScenario {
    /// The scenario without its shard: what the campaign hash is taken of.
    pub fn unsharded(&self) -> CaptureScenario {
        CaptureScenario {
            shard: None,
            done: Vec::new(),
            ..self.clone()
        }
    }
    /// Samples in the whole campaign: samples x variance scalings.
    pub fn total_samples(&self) -> usize {
        self.campaign.samples * self.campaign.variance_scalings_pct.len()
    }
}

/// Section C Table 2, "Tether" and "Tether Facility Orbit" columns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptureSystem {
    /// Ballast (facility) mass at the upper end, kg (Table 2: 11,000).
    pub ballast_mass_kg: f64,
    /// Capture-mechanism mass at the tip, kg (Table 2: 250).
    pub capture_mass_kg: f64,
    /// Payload masses, kg (Table 2: 1000, 2500); used when the payload is attached at capture.
    pub payload_masses_kg: Vec<f64>,
    /// Unstretched tether length, m (Table 2: 90,000).
    pub length_m: f64,
    /// Cross-section, m^2 (Table 2: 1.9635e-5).
    pub area_m2: f64,
    /// Material density, kg/m^3 (Table 2: 970); mass per length = density x area.
    pub density_kg_m3: f64,
    /// Young's modulus, Pa (none in the report: see `modulus_source`).
    pub youngs_modulus_pa: f64,
    /// Where the modulus came from.
    pub modulus_source: String,
    /// Facility orbit perigee radius, m (Table 2: 6,785,136).
    pub perigee_radius_m: f64,
    /// Facility orbit apogee radius, m (Table 2: 14,823,136).
    pub apogee_radius_m: f64,
    /// Gravitational parameter, m^3/s^2 (Table 2 prints 3.986e14).
    pub mu_m3_s2: f64,
    /// Spin rate magnitude, rad/s. Table 2 prints -0.013881192 ("lower tip slower than the
    /// CM"); in the engine's frame (orbit normal +z) that is a prograde spin, so the file
    /// carries +0.013881192 (the tether workbench's convention).
    pub spin_rate_rad_s: f64,
    /// Uniform strain of the initial state (section C: "uniform strain (0.4 % strain) one
    /// orbit prior to capture"), dimensionless.
    pub initial_strain: f64,
}

impl CaptureSystem {
    /// Nominal mass per length, kg/m.
    pub fn mass_per_length_kg_m(&self) -> f64 {
        self.density_kg_m3 * self.area_m2
    }
}

/// How the area and mass-per-length dispersions combine (density is fixed in Table 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum AreaMassCoupling {
    /// Area moves EA only; mass per length has its own, independent draw (density then is
    /// not exactly fixed: Table 1 lists both as independent parameters).
    #[default]
    Independent,
    /// Density fixed: mass per length = density x area, so the area draw moves both EA and
    /// the mass per length, and the separate mass-per-length draw is applied on top.
    DensityFixed,
}

/// Section C Table 1: the "% Variation" column, read as *percent* of the nominal value
/// (0.01 = 0.01 %; reading the numbers as fractions would make the modulus vary by 200 %).
/// Each parameter is normal, mean at nominal, sigma = `sigma_fraction` x max variation,
/// independent of the others.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dispersions {
    /// Capture mechanism mass, % (Table 1: 0.01).
    pub capture_mass_pct: f64,
    /// Ballast mass, % (0.01).
    pub ballast_mass_pct: f64,
    /// Total tether length, % (0.01).
    pub length_pct: f64,
    /// Cross-sectional area, % (1).
    pub area_pct: f64,
    /// Elastic modulus, % (2).
    pub modulus_pct: f64,
    /// Mass moment of inertia, % (0.01). Drawn (so the streams match the table) but the
    /// point-mass end bodies of this model have no rotational inertia: it cannot feel it.
    pub moment_of_inertia_pct: f64,
    /// Mass per unit length, % (0.01).
    pub mass_per_length_pct: f64,
    /// sigma as a fraction of the maximum variation. Default 1/3 (section C: "1/3 the
    /// maximum variation").
    #[serde(default = "third")]
    pub sigma_fraction: f64,
    /// Default `Independent`.
    #[serde(default)]
    pub area_mass: AreaMassCoupling,
}

fn yes() -> bool {
    true
}

fn third() -> f64 {
    1.0 / 3.0
}

/// Names of the seven Table 1 parameters, in draw order.
pub const PARAMETERS: [&str; 7] = [
    "capture mass",
    "ballast mass",
    "length",
    "area",
    "modulus",
    "moment of inertia",
    "mass per length",
];

impl Dispersions {
    /// The seven maximum variations, %, in [`PARAMETERS`] order.
    pub fn max_pct(&self) -> [f64; 7] {
        [
            self.capture_mass_pct,
            self.ballast_mass_pct,
            self.length_pct,
            self.area_pct,
            self.modulus_pct,
            self.moment_of_inertia_pct,
            self.mass_per_length_pct,
        ]
    }
}

/// Discretisation and integrator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptureModel {
    /// Tether formulation (default `ContinuumStaggered`: second order, no odd-even null
    /// space; `Continuum` is the report's collocated 3-point scheme).
    #[serde(default = "staggered")]
    pub formulation: TetherModel,
    /// Nodes including both ends.
    pub nodes: usize,
    pub integrator: IntegratorConfig,
}

fn staggered() -> TetherModel {
    TetherModel::ContinuumStaggered
}

/// The capture search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchConfig {
    /// Half-width of the closest-approach search around the nominal capture time, s.
    /// Default: none = half a spin period, pi / spin rate (226 s for Table 2): tip passes
    /// come once per spin period, so the window holds exactly one pass.
    #[serde(default)]
    pub half_window_s: Option<f64>,
    /// Time tolerance of the closest-approach root, s. Default 1e-6.
    #[serde(default = "t_tol")]
    pub t_tol_s: f64,
    /// Most refinement runs of the start spin phase (`signal::find_root` on the campaign's model,
    /// after a coarse scan; see `window::start_phase`). Default 12.
    #[serde(default = "phase_iterations")]
    pub phase_iterations: usize,
    /// The nominal tip's angle from straight down at t_c that ends the refinement, rad.
    /// Default 1e-7 (8 mm at the 82 km tip radius about the CM).
    #[serde(default = "phase_tol")]
    pub phase_tol_rad: f64,
}

fn t_tol() -> f64 {
    1e-6
}
fn phase_iterations() -> usize {
    12
}
fn phase_tol() -> f64 {
    1e-7
}

impl Default for SearchConfig {
    fn default() -> Self {
        Self {
            half_window_s: None,
            t_tol_s: t_tol(),
            phase_iterations: phase_iterations(),
            phase_tol_rad: phase_tol(),
        }
    }
}

/// Campaign size and seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignConfig {
    /// Samples per variance scaling (the report: 250), 1..=[`MAX_SAMPLES`].
    pub samples: usize,
    /// Master seed: sample i draws from stream i (`Rng::for_sample(seed, i)`).
    pub seed: u64,
    /// Variance scalings, % of the Table 1 variance sigma^2 (the report: 100, 200, 333).
    /// sigma is multiplied by sqrt(pct/100). Sample i of every scaling uses the same
    /// normal deviates (common random numbers), so the overlay shows each point move.
    /// Default [100].
    #[serde(default = "scalings")]
    pub variance_scalings_pct: Vec<f64>,
}

fn scalings() -> Vec<f64> {
    vec![100.0]
}

/// Convergence study: the first `samples` samples of the 100 % scaling re-run at
/// (dt/2, n), (dt, 2n-1) and (dt/2, 2n-1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConvergenceConfig {
    /// Samples re-run at each resolution (1..=500): the first `samples` of the first
    /// variance scaling. A few show one sample's numerical error; some 40 also compare the
    /// window's statistics (covariance axes with their 95 % intervals) across resolutions.
    pub samples: usize,
}

impl Validate for CaptureScenario {
    fn validate(&self, c: &mut Checker) {
        if self.name.trim().is_empty() {
            c.fail("name", "is empty", "a short identifier", "");
        }
        c.at("system", |c| self.system.validate(c));
        c.at("dispersions", |c| self.dispersions.validate(c));
        c.at("model", |c| self.model.validate(c));
        c.at("start", |c| self.start.validate(c));
        c.at("errors", |c| self.errors.validate(c));
        c.at("search", |c| {
            if let Some(w) = self.search.half_window_s {
                c.finite_in("half_window_s", w, 1.0, 5000.0, "s");
            }
            c.finite_in("t_tol_s", self.search.t_tol_s, 1e-12, 1.0, "s");
            if !(1..=50).contains(&self.search.phase_iterations) {
                c.fail(
                    "phase_iterations",
                    format!("is {}", self.search.phase_iterations),
                    "an integer in 1..=50",
                    "12 puts the nominal tip within 1e-7 rad of its lowest point",
                );
            }
            c.finite_in(
                "phase_tol_rad",
                self.search.phase_tol_rad,
                1e-12,
                1e-2,
                "rad",
            );
        });
        c.at("campaign", |c| self.campaign.validate(c));
        if let Some(sh) = self.shard {
            if sh.count == 0 || sh.index >= sh.count || sh.count > self.total_samples().max(1) {
                c.fail(
                    "shard",
                    format!("is {}/{}", sh.index, sh.count),
                    format!(
                        "i/N with 0 <= i < N <= {} (the campaign's samples)",
                        self.total_samples()
                    ),
                    "e.g. --shard 0/4 .. 3/4 for four shards",
                );
            }
        }
        if let Some(k) = &self.convergence {
            c.at("convergence", |c| {
                if !(1..=500).contains(&k.samples) {
                    c.fail(
                        "samples",
                        format!("is {}", k.samples),
                        "an integer in 1..=500",
                        "a few samples show one sample's numerical error, some 40 the window's; each costs about 7 runs",
                    );
                }
                // (issue 18 item 8: 100 with 12 samples was cut to 12 without a word)
                else if k.samples > self.campaign.samples {
                    c.fail(
                        "samples",
                        format!(
                            "is {}, more than the campaign's {} samples per scaling",
                            k.samples, self.campaign.samples
                        ),
                        format!("an integer in 1..={}", self.campaign.samples.min(500)),
                        "the study re-runs the first samples of the first scaling; lower it or \
                         raise campaign.samples",
                    );
                }
            });
        }
    }
}

impl Validate for CaptureSystem {
    fn validate(&self, c: &mut Checker) {
        c.positive("ballast_mass_kg", self.ballast_mass_kg, "kg");
        c.positive("capture_mass_kg", self.capture_mass_kg, "kg");
        for (i, m) in self.payload_masses_kg.iter().enumerate() {
            c.at("payload_masses_kg", |c| {
                c.positive(&format!("[{i}]"), *m, "kg")
            });
        }
        if self.payload_masses_kg.is_empty() {
            c.fail(
                "payload_masses_kg",
                "is empty",
                "at least one payload mass",
                "Table 2: [1000.0, 2500.0]",
            );
        }
        c.finite_in("length_m", self.length_m, 100.0, 1.0e6, "m");
        c.positive("area_m2", self.area_m2, "m^2");
        c.positive("density_kg_m3", self.density_kg_m3, "kg/m^3");
        c.finite_in("youngs_modulus_pa", self.youngs_modulus_pa, 1e6, 1e13, "Pa");
        if self.modulus_source.trim().is_empty() {
            c.fail(
                "modulus_source",
                "is empty",
                "where the modulus comes from",
                "the report states no modulus; name your source",
            );
        }
        let rp_ok = c.finite_in("perigee_radius_m", self.perigee_radius_m, 6.4e6, 1e9, "m");
        let ra_ok = c.finite_in("apogee_radius_m", self.apogee_radius_m, 6.4e6, 1e9, "m");
        if rp_ok && ra_ok && self.apogee_radius_m < self.perigee_radius_m {
            c.fail(
                "apogee_radius_m",
                format!("is below perigee_radius_m = {}", self.perigee_radius_m),
                "apogee >= perigee",
                "radii from the Earth's centre",
            );
        }
        c.finite_in("mu_m3_s2", self.mu_m3_s2, 1e10, 1e18, "m^3/s^2");
        if !(self.spin_rate_rad_s.is_finite() && self.spin_rate_rad_s > 0.0) {
            c.fail(
                "spin_rate_rad_s",
                format!("is {}", self.spin_rate_rad_s),
                "a finite rate > 0 rad/s",
                "Table 2 prints -0.013881192 (lower tip slower than the CM): write 0.013881192",
            );
        }
        c.finite_in("initial_strain", self.initial_strain, 0.0, 0.03, "");
    }
}

impl Validate for Dispersions {
    fn validate(&self, c: &mut Checker) {
        for (name, v) in [
            "capture_mass_pct",
            "ballast_mass_pct",
            "length_pct",
            "area_pct",
            "modulus_pct",
            "moment_of_inertia_pct",
            "mass_per_length_pct",
        ]
        .iter()
        .zip(self.max_pct())
        {
            if !(v.is_finite() && v > 0.0 && v <= 20.0) {
                c.fail(
                    name,
                    format!("is {v}"),
                    "a finite percentage in (0, 20]",
                    "a zero or negative variation gives sigma <= 0; Table 1's column is in percent (0.01 = 0.01 %)",
                );
            }
        }
        if !(self.sigma_fraction.is_finite()
            && self.sigma_fraction > 0.0
            && self.sigma_fraction <= 1.0)
        {
            c.fail(
                "sigma_fraction",
                format!("is {}", self.sigma_fraction),
                "a finite number in (0, 1]",
                "section C: sigma = 1/3 of the maximum variation",
            );
        }
    }
}

impl Validate for CaptureModel {
    fn validate(&self, c: &mut Checker) {
        if !(5..=801).contains(&self.nodes) {
            c.fail(
                "nodes",
                format!("is {}", self.nodes),
                "an integer in 5..=801",
                "the report's resolution is 100; 25 is quick for tests",
            );
        }
        match self.formulation {
            TetherModel::Continuum | TetherModel::ContinuumStaggered | TetherModel::BeadSpring => {}
            TetherModel::ContinuumRigidRelative => c.fail(
                "formulation",
                "is ContinuumRigidRelative",
                "ContinuumStaggered, Continuum or BeadSpring",
                "the rigid-relative form has no dense-output state of the tip in ECI",
            ),
        }
        c.at("integrator", |c| self.integrator.validate(c));
    }
}

impl Validate for CampaignConfig {
    fn validate(&self, c: &mut Checker) {
        if !(1..=MAX_SAMPLES).contains(&self.samples) {
            c.fail(
                "samples",
                format!("is {}", self.samples),
                format!("an integer in 1..={MAX_SAMPLES}"),
                "the report ran 250 per case; split larger campaigns with --shard",
            );
        }
        if self.variance_scalings_pct.is_empty() || self.variance_scalings_pct.len() > 8 {
            c.fail(
                "variance_scalings_pct",
                format!("has {} entries", self.variance_scalings_pct.len()),
                "1 to 8 scalings",
                "the report: [100.0, 200.0, 333.0]",
            );
        }
        for (i, v) in self.variance_scalings_pct.iter().enumerate() {
            c.at("variance_scalings_pct", |c| {
                c.finite_in(&format!("[{i}]"), *v, 1.0, 10_000.0, "%")
            });
        }
    }
}
