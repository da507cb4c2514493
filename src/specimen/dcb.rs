//! Double cantilever beam specimens (§4.3, §5.1) from a TOML config.
//!
//! ```text
//!   load line (x₁ = 0)            crack tip (x₁ = a₀)                     clamp (x₁ = L − x_LL)
//!   ↑ δ₁  ┌──────────────────────────┬────────────────────────────────────────┐  ┐
//!         │ upper arm (h, E, ν)      │                                        │  │ h
//!   ──────┴────── pre-crack ─────────┴══════ cohesive line (bonded) ══════════┘  ┘ ← x₂ = 0
//!   (mode I: mirror image below; δ = δ₁ + δ₂ = 2 u₂ at the load line)
//! ```
//! x₁ runs from the load line (the overhang beyond it carries no load and is not modelled),
//! so a₀ is measured from the load line as in DESIGN.md. The load line moves vertically as a
//! whole (u₂ = λ on the whole cross-section, u₁ and rotation free); the far end face is
//! clamped. Particles are graded along x₁: `crack_path_dx` over the crack path (from a
//! little behind a₀ to the predicted final crack length, see [`DcbConfig::fine_zone`]),
//! growing geometrically (ratio `grading`) to the coarse `adherend[0]` elsewhere. The cohesive
//! line is graded the same way between `cohesive` and `cohesive_coarse`.
use serde::{Deserialize, Serialize};

use crate::cohesive::{BilinearLaw, CohesiveParams};
use crate::error::{BulkError, InputError};
use crate::geometry::{uniform_coordinates, Body, Edge, Layer, ParticleSet};
use crate::material::{Elastic, Plane};
use crate::par::Par;
use crate::reduction::{Beam, ReductionError};
use crate::solver::{BeamModel, CohesiveLine, CondensedModel, Coupling, LoadArm, LoadOutput, SteppingParams};
use crate::weak_form::{ComponentBc, EdgeCondition, ElasticModel, MlpgParams, ModelSpec};

/// Geometry of the specimen [mm].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DcbGeometry {
    /// Thickness h of one arm. Requirement: > 0.
    pub arm_thickness_mm: f64,
    /// Width B. Requirement: > 0.
    pub width_mm: f64,
    /// Total length L. Requirement: > load_line + crack_length.
    pub length_mm: f64,
    /// Distance x_LL of the load line from the cracked end. Requirement: ≥ 0.
    #[serde(default)]
    pub load_line_mm: f64,
    /// Initial crack a₀ from the load line. Requirement: > 0.
    pub crack_length_mm: f64,
    /// Displacement ratio R = Δδ₁/Δδ₂ of the two load lines (+1 pure mode I, −1 pure mode
    /// II; DESIGN.md). R = 1 uses the symmetry (one arm); otherwise both arms are modelled.
    /// The arm that moves most is driven: δ₁ = λ, δ₂ = λ/R for |R| ≥ 1, δ₂ = λ, δ₁ = Rλ for
    /// |R| < 1 (so R and 1/R are the same test with the arms swapped). Requirement: finite.
    #[serde(default = "DcbGeometry::default_ratio")]
    pub ratio_r: f64,
    /// Vise: the bonded end is clamped over this length on the outer faces of both arms
    /// [mm]; absent = the far end face is clamped.
    #[serde(default)]
    pub clamp_length_mm: Option<f64>,
    /// Crack-length correction Δ of Eqs. 3.2–3.3 for the CBT mode mixity of the simulated
    /// curve [mm]; absent = fitted from the curve's own C^{1/3} against a (pure mode II has
    /// no mode I compliance and needs it; the paper takes Δ from the mode I test).
    #[serde(default)]
    pub crack_correction_mm: Option<f64>,
}

impl DcbGeometry {
    fn default_ratio() -> f64 {
        1.0
    }
}

/// A (dx, dy) pair from a config: exactly two numbers (a third value is refused, not dropped).
fn exactly_two<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    <[f64; 2]>::try_from(v.as_slice())
        .map_err(|_| serde::de::Error::custom(format!("expected 2 values [dx, dy], got {}: {v:?}", v.len())))
}

/// Memory a model may take before it is refused (a third of the machine's 24 GB).
pub const MEMORY_LIMIT_BYTES: f64 = 8e9;

/// Rough size of a DCB model before it is built: particles, interface unknowns (node and
/// traction), and the memory they take.
///
/// ```text
/// bytes ≈ 20 kB × particles                      (sparse rows, basis data, LU fill)
///       + 8 B × (n_i² + 2 n_i n_q)               (the dense condensed S, M and A: n_i node, n_q traction unknowns)
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SizeEstimate {
    /// Particles over all bodies.
    pub particles: f64,
    /// Separation node unknowns n_i.
    pub interface_unknowns: f64,
    /// Traction sub-point unknowns n_q.
    pub traction_unknowns: f64,
    /// Bytes.
    pub bytes: f64,
}

/// A continuum adhesive layer of thickness t with the cohesive line at its mid-plane.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdhesiveLayer {
    /// Thickness t [mm]. Requirement: > 0.
    pub thickness_mm: f64,
    /// Young's modulus [MPa].
    pub e: f64,
    /// Poisson's ratio.
    pub nu: f64,
    /// Particle spacing (dx, dy) in the layer [mm]; dy also sets the first adherend rows.
    #[serde(deserialize_with = "exactly_two")]
    pub spacing: [f64; 2],
}

/// Mode I cohesive parameters (mode II ones default to the same values).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DcbCohesive {
    /// τ_cr [MPa].
    pub tau_mpa: f64,
    /// K₀ [N/mm³].
    pub k0_n_per_mm3: f64,
    /// G_Ic [N/mm].
    pub g_ic_n_per_mm: f64,
    /// Mode II τ_II [MPa] (default: τ_cr).
    #[serde(default)]
    pub tau_ii_mpa: Option<f64>,
    /// Mode II K₀_II [N/mm³] (default: K₀).
    #[serde(default)]
    pub k0_ii_n_per_mm3: Option<f64>,
    /// G_IIc [N/mm] (default: G_Ic).
    #[serde(default)]
    pub g_iic_n_per_mm: Option<f64>,
}

/// Particle spacings [mm] (Table 2 names) and grading.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DcbDiscretization {
    /// Coarse adherend spacing (dx, dy). Requirement: both > 0, dy ≤ h/2.
    #[serde(deserialize_with = "exactly_two")]
    pub adherend: [f64; 2],
    /// Adherend dx over the crack path (default: `adherend[0]`, a uniform grid).
    #[serde(default)]
    pub crack_path_dx: Option<f64>,
    /// Cohesive-line spacing dxc over the crack path (traction integration points; refined to
    /// a quarter of `crack_path_dx` if coarser). Requirement: > 0.
    pub cohesive: f64,
    /// Cohesive-line spacing elsewhere (default: the coarse adherend dx).
    #[serde(default)]
    pub cohesive_coarse: Option<f64>,
    /// Spacing of the separation unknowns on the crack path (default: a quarter of
    /// `crack_path_dx`, at least `cohesive`); the traction is integrated at `cohesive`.
    #[serde(default)]
    pub cohesive_nodes: Option<f64>,
    /// Largest ratio of consecutive spacings in the transitions. Requirement: 1 < r ≤ 2.
    #[serde(default = "DcbDiscretization::default_grading")]
    pub grading: f64,
    /// End of the fine zone, from the load line (default: predicted by beam theory).
    #[serde(default)]
    pub fine_zone_end_mm: Option<f64>,
    /// Gauss points per cohesive segment. Requirement: 1 ≤ n ≤ 4.
    #[serde(default = "DcbDiscretization::default_points")]
    pub points_per_segment: usize,
    /// Random offset of every particle, at most this fraction of its spacing in each
    /// direction (particles on edges move along them; a stress test of the basis).
    /// Requirement: 0 ≤ jitter < 0.5.
    #[serde(default)]
    pub jitter: f64,
    /// Seed of the jitter.
    #[serde(default = "DcbDiscretization::default_seed")]
    pub jitter_seed: u64,
}

impl DcbDiscretization {
    fn default_grading() -> f64 {
        1.2
    }
    fn default_points() -> usize {
        1
    }
    fn default_seed() -> u64 {
        1
    }
}

/// A whole DCB case: specimen, materials, law, discretization and loading.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DcbConfig {
    /// Geometry.
    pub specimen: DcbGeometry,
    /// Adherend material.
    pub adherend: Elastic,
    /// Continuum adhesive layer; absent = zero thickness (cohesive line at the interface).
    #[serde(default)]
    pub adhesive: Option<AdhesiveLayer>,
    /// Cohesive law (mode I).
    pub cohesive: DcbCohesive,
    /// Particles.
    pub discretization: DcbDiscretization,
    /// Load stepping.
    pub loading: SteppingParams,
    /// MLPG parameters (defaults of the MMS study).
    #[serde(default)]
    pub numerics: Option<MlpgParams>,
}

/// Coordinates from `a` to `b` with spacing `fine` on [z0, z1] growing by at most `ratio`
/// per particle to `coarse` away from it. The marched sequence is stretched linearly so
/// that it ends exactly at `b` (every spacing changes by less than half the last one
/// divided by b − a).
pub fn graded_line(a: f64, b: f64, zone: [f64; 2], fine: f64, coarse: f64, ratio: f64) -> Vec<f64> {
    let target = |x: f64| {
        let dist = if x < zone[0] {
            zone[0] - x
        } else if x > zone[1] {
            x - zone[1]
        } else {
            0.0
        };
        (fine + (ratio - 1.0) * dist).min(coarse.max(fine))
    };
    let mut xs = vec![a];
    let mut x = a;
    loop {
        let h = target(x + 0.5 * target(x));
        if x + h >= b {
            // end at whichever of x and x + h is closer to b, then stretch
            if b - x > 0.5 * h || xs.len() == 1 {
                xs.push(x + h);
            }
            break;
        }
        x += h;
        xs.push(x);
    }
    let last = xs[xs.len() - 1];
    let stretch = (b - a) / (last - a);
    let n = xs.len();
    for (k, v) in xs.iter_mut().enumerate() {
        *v = if k + 1 == n { b } else { a + (*v - a) * stretch };
    }
    xs
}

impl DcbConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), InputError> {
        let g = &self.specimen;
        let pos = |v: f64| v.is_finite() && v > 0.0;
        InputError::require(
            pos(g.arm_thickness_mm),
            "specimen.arm_thickness_mm",
            "> 0",
            g.arm_thickness_mm,
        )?;
        InputError::require(pos(g.width_mm), "specimen.width_mm", "> 0", g.width_mm)?;
        InputError::require(
            pos(g.crack_length_mm),
            "specimen.crack_length_mm",
            "> 0",
            g.crack_length_mm,
        )?;
        InputError::require(g.load_line_mm >= 0.0, "specimen.load_line_mm", "≥ 0", g.load_line_mm)?;
        InputError::require(
            g.length_mm > g.load_line_mm + g.crack_length_mm + g.arm_thickness_mm,
            "specimen.length_mm",
            "> load_line + crack_length + arm_thickness (a bonded ligament)",
            g.length_mm,
        )?;
        self.adherend.validate()?;
        InputError::require(
            g.ratio_r.is_finite(),
            "specimen.ratio_r",
            "finite (for R = −1 give loading.max_arm_displacement_mm)",
            g.ratio_r,
        )?;
        InputError::require(
            g.ratio_r != -1.0 || self.loading.max_arm_displacement_mm.is_some(),
            "loading.max_arm_displacement_mm",
            "given for pure mode II (R = −1: the opening δ₁ + δ₂ stays zero)",
            "absent",
        )?;
        if let Some(c) = g.clamp_length_mm {
            InputError::require(
                c > 0.0 && c < g.length_mm - g.load_line_mm - g.crack_length_mm,
                "specimen.clamp_length_mm",
                "0 < clamp < bonded length",
                c,
            )?;
            InputError::require(
                self.adhesive.is_none(),
                "adhesive",
                "zero thickness with a vise clamp (two-arm model)",
                "layer",
            )?;
        }
        InputError::require(
            g.ratio_r == 1.0 || self.adhesive.is_none(),
            "adhesive",
            "zero thickness for R ≠ 1 (the two-arm model has no continuum layer yet)",
            "layer",
        )?;
        let d = &self.discretization;
        InputError::require(
            pos(d.adherend[0]) && pos(d.adherend[1]),
            "discretization.adherend",
            "dx, dy > 0",
            format!("{:?}", d.adherend),
        )?;
        InputError::require(
            d.adherend[1] <= 0.5 * g.arm_thickness_mm,
            "discretization.adherend",
            "dy ≤ h/2 (at least 3 rows)",
            d.adherend[1],
        )?;
        InputError::require(pos(d.cohesive), "discretization.cohesive", "> 0", d.cohesive)?;
        InputError::require(
            (0.0..0.5).contains(&d.jitter),
            "discretization.jitter",
            "0 ≤ jitter < 0.5 (fraction of the spacing)",
            d.jitter,
        )?;
        InputError::require(
            d.grading > 1.0 && d.grading <= 2.0,
            "discretization.grading",
            "1 < r ≤ 2",
            d.grading,
        )?;
        if let Some(v) = d.crack_path_dx {
            InputError::require(pos(v), "discretization.crack_path_dx", "> 0", v)?;
        }
        if let Some(v) = d.cohesive_coarse {
            InputError::require(pos(v), "discretization.cohesive_coarse", "> 0", v)?;
        }
        if let Some(v) = d.cohesive_nodes {
            InputError::require(pos(v), "discretization.cohesive_nodes", "> 0", v)?;
        }
        if let Some(a) = &self.adhesive {
            InputError::require(pos(a.thickness_mm), "adhesive.thickness_mm", "> 0", a.thickness_mm)?;
            Elastic::new(a.e, a.nu)?;
            InputError::require(
                pos(a.spacing[0]) && pos(a.spacing[1]),
                "adhesive.spacing",
                "dx, dy > 0",
                format!("{:?}", a.spacing),
            )?;
        }
        BilinearLaw::new(self.cohesive_params()).map_err(|e| InputError::Requirement {
            field: "cohesive",
            requirement: "a valid bilinear law",
            value: e.to_string(),
        })?;
        self.loading.validate()?;
        if let Some(n) = &self.numerics {
            n.validate()?;
        }
        let size = self.size_estimate();
        InputError::require(
            size.bytes <= MEMORY_LIMIT_BYTES,
            "discretization",
            "a model that fits in memory (estimate ≤ 8 GB): coarsen the spacings",
            format!(
                "{:.3e} particles, {:.3e} interface × {:.3e} traction unknowns, about {:.0} GB",
                size.particles,
                size.interface_unknowns,
                size.traction_unknowns,
                size.bytes / 1e9
            ),
        )
    }

    /// The size of the model [`Self::build`] would make, from the spacings alone (cheap: no
    /// coordinate is generated), for refusing a discretization that cannot fit in memory.
    pub fn size_estimate(&self) -> SizeEstimate {
        let (g, d) = (&self.specimen, &self.discretization);
        let lm = self.modelled_length();
        let [z0, z1] = self.fine_zone();
        let fine = (z1 - z0).max(0.0);
        let dx_fine = d.crack_path_dx.unwrap_or(d.adherend[0]).min(d.adherend[0]);
        let columns = fine / dx_fine + (lm - fine).max(0.0) / d.adherend[0] + 1.0;
        let layer_rows = self.adhesive.map_or(0.0, |a| 0.5 * a.thickness_mm / a.spacing[1]);
        let rows = g.arm_thickness_mm / d.adherend[1] + 1.0 + layer_rows;
        let arms = if self.is_two_arm() { 2.0 } else { 1.0 };
        let traction = d.cohesive.min(0.25 * dx_fine);
        let node = d.cohesive_nodes.unwrap_or(0.25 * dx_fine).max(traction);
        let coarse = d.cohesive_coarse.unwrap_or(d.adherend[0]).max(node);
        let bonded = (lm - g.crack_length_mm).max(0.0);
        let components = if self.is_two_arm() { 2.0 } else { 1.0 };
        let ni = components * (fine / node + (bonded - fine).max(0.0) / coarse + 1.0);
        let nq = components * d.points_per_segment as f64 * (fine / traction + (bonded - fine).max(0.0) / coarse);
        let particles = arms * columns * rows;
        SizeEstimate {
            particles,
            interface_unknowns: ni,
            traction_unknowns: nq,
            bytes: 2e4 * particles + 8.0 * (ni * ni + 2.0 * ni * nq),
        }
    }

    /// The cohesive parameters (mode II defaults to mode I).
    pub fn cohesive_params(&self) -> CohesiveParams {
        let c = self.cohesive;
        CohesiveParams {
            k0_i: c.k0_n_per_mm3,
            tau_i: c.tau_mpa,
            g_ic: c.g_ic_n_per_mm,
            k0_ii: c.k0_ii_n_per_mm3.unwrap_or(c.k0_n_per_mm3),
            tau_ii: c.tau_ii_mpa.unwrap_or(c.tau_mpa),
            g_iic: c.g_iic_n_per_mm.unwrap_or(c.g_ic_n_per_mm),
        }
    }

    /// The beam of the CBT reduction of this specimen: B, h and the modulus of beam theory
    /// in the simulation's plane state (E′ = E/(1−ν²) in plane strain).
    pub fn cbt_beam(&self) -> Result<Beam, ReductionError> {
        let Elastic { e, nu } = self.adherend;
        let plane = self.numerics.unwrap_or_default().plane;
        let modulus = match plane {
            Plane::Strain => e / (1.0 - nu * nu),
            Plane::Stress => e,
        };
        Beam::new(self.specimen.width_mm, self.specimen.arm_thickness_mm, modulus)
    }

    /// This case with the loading ending just past `end_mm` at the config's step density
    /// (at least 20 steps): forward runs that cover an experiment's range.
    pub fn covering(&self, end_mm: f64) -> Self {
        let mut cfg = self.clone();
        let per_mm = cfg.loading.steps as f64 / cfg.loading.max_opening_mm;
        cfg.loading.max_opening_mm = end_mm * 1.001;
        cfg.loading.steps = ((per_mm * cfg.loading.max_opening_mm).ceil() as usize).max(20);
        cfg
    }

    /// Modelled arm length from the load line to the clamp [mm].
    pub fn modelled_length(&self) -> f64 {
        self.specimen.length_mm - self.specimen.load_line_mm
    }

    /// The fine zone [start, end] along x₁: from a₀ − h/2 to the crack length that corrected
    /// beam theory predicts at the final opening, (a + 0.67h)² = 3 (δ/2) √(E′I/G_c), plus the
    /// process-zone length of a slender DCB, l_cz ≈ (E′h³G_c/τ²)^¼ (the process zone runs
    /// ahead of the crack tip and must stay on fine particles).
    pub fn fine_zone(&self) -> [f64; 2] {
        let g = &self.specimen;
        let h = g.arm_thickness_mm;
        let e = self.adherend.e / (1.0 - self.adherend.nu * self.adherend.nu);
        let i = h.powi(3) / 12.0;
        let predicted =
            (3.0 * 0.5 * self.loading.max_opening_mm * (e * i / self.cohesive.g_ic_n_per_mm).sqrt()).sqrt() - 0.67 * h;
        let end = self
            .discretization
            .fine_zone_end_mm
            .unwrap_or(predicted.max(g.crack_length_mm) + 2.0 * h);
        [(g.crack_length_mm - 0.5 * h).max(0.0), end.min(self.modelled_length())]
    }

    /// Builds and condenses the mode I (mirror) model. Only the geometry and the
    /// discretization are used: the cohesive parameters enter at [`crate::solver::run`].
    pub fn build(&self, par: Par) -> Result<CondensedModel, BulkError> {
        self.validate()?;
        let g = &self.specimen;
        let d = &self.discretization;
        let (h, lm) = (g.arm_thickness_mm, self.modelled_length());
        let zone = self.fine_zone();
        let dx_fine = d.crack_path_dx.unwrap_or(d.adherend[0]).min(d.adherend[0]);
        let xs = graded_line(0.0, lm, zone, dx_fine, d.adherend[0], d.grading);
        let rows =
            |y0: f64, y1: f64, dy: f64| uniform_coordinates(y0, y1, ((y1 - y0) / dy).round().max(1.0) as usize + 1);
        let (body, ys) = match &self.adhesive {
            None => (
                Body::rectangle([0.0, lm], [0.0, h], self.adherend)?,
                rows(0.0, h, d.adherend[1])?,
            ),
            Some(a) => {
                let half = 0.5 * a.thickness_mm;
                let layers = vec![
                    Layer {
                        y_bottom: 0.0,
                        y_top: half,
                        material: Elastic::new(a.e, a.nu)?,
                    },
                    Layer {
                        y_bottom: half,
                        y_top: half + h,
                        material: self.adherend,
                    },
                ];
                let lower = rows(0.0, half, a.spacing[1])?;
                let upper = graded_line(
                    half,
                    half + h,
                    [half, half],
                    a.spacing[1].max(half / 2.0),
                    d.adherend[1],
                    d.grading,
                );
                (
                    Body::layered([0.0, lm], layers)?,
                    lower.into_iter().chain(upper.into_iter().skip(1)).collect(),
                )
            }
        };
        let [y0, y1] = body.y_range();
        let params = self.numerics.unwrap_or_default();
        let coarse_c = d.cohesive_coarse.unwrap_or(d.adherend[0]);
        // Separation unknowns at about a quarter of the crack-path particle spacing (what the
        // bulk resolves), never finer than the traction spacing. The traction is integrated
        // at dxc, but at least 4 points per particle spacing: a test function spans 2β = 1.5
        // spacings and must see several traction points (with dx = dxc = 0.25 and one point
        // per spacing the paper specimen loses 8.5 % of its peak and 7 % of its energy).
        let traction_spacing = d.cohesive.min(0.25 * dx_fine);
        let node_spacing = d.cohesive_nodes.unwrap_or(0.25 * dx_fine).max(traction_spacing);
        let sub_segments = (node_spacing / traction_spacing - 1e-9).ceil().max(1.0) as usize;
        let nodes = graded_line(
            g.crack_length_mm,
            lm,
            zone,
            node_spacing,
            coarse_c.max(node_spacing),
            d.grading,
        );
        if self.is_two_arm() {
            return self.build_two_arms(par, &xs, &ys, params, nodes, sub_segments);
        }
        let particles = self.particles(&body, &xs, &ys)?;
        let boundary = vec![
            EdgeCondition {
                edge: Edge::Left,
                range: [y0, y1],
                components: [ComponentBc::traction(0.0), ComponentBc::displacement(1.0)],
            },
            EdgeCondition {
                edge: Edge::Right,
                range: [y0, y1],
                components: [ComponentBc::displacement(0.0), ComponentBc::displacement(0.0)],
            },
        ];
        let spec = ModelSpec {
            body,
            particles,
            params,
            boundary,
            body_force: None,
        };
        let model = ElasticModel::build(spec, par)?;
        let line = CohesiveLine {
            y: 0.0,
            nodes,
            sub_segments,
            points_per_segment: d.points_per_segment,
            coupling: Coupling::Mirror { body: 0 },
        };
        let load = LoadOutput {
            body: 0,
            component: 1,
            edge: Edge::Left,
            range: [y0, y1],
        };
        let arm = LoadArm {
            output: load,
            sign: 1.0,
            displacement_per_lambda: 1.0,
        };
        CondensedModel::new(vec![model], line, vec![arm], g.width_mm, 2.0, par)
    }
}

impl DcbConfig {
    /// The tensor grid of `xs` × `ys` in `body`, jittered if the discretization asks.
    fn particles(&self, body: &Body, xs: &[f64], ys: &[f64]) -> Result<ParticleSet, InputError> {
        let d = &self.discretization;
        let grid = ParticleSet::tensor(xs, ys)?;
        if d.jitter > 0.0 {
            grid.jittered(body, d.jitter, d.jitter_seed)
        } else {
            Ok(grid)
        }
    }

    /// Whether both arms are modelled (R ≠ 1 or a vise clamp).
    pub fn is_two_arm(&self) -> bool {
        self.specimen.ratio_r != 1.0 || self.specimen.clamp_length_mm.is_some()
    }

    /// Load-line displacements (δ₁, δ₂) per unit load parameter λ: the arm that moves most
    /// is driven, (1, 1/R) for |R| ≥ 1 and (R, 1) for |R| < 1.
    pub fn arm_displacements_per_lambda(&self) -> [f64; 2] {
        let r = self.specimen.ratio_r;
        if r.abs() >= 1.0 {
            [1.0, 1.0 / r]
        } else {
            [r, 1.0]
        }
    }

    /// Both arms with their own particles on the cohesive line x₂ = 0: δ₁ on the upper
    /// arm's load line, δ₂ (downward positive) on the lower one, in the ratio R
    /// ([`Self::arm_displacements_per_lambda`]); the far end face, or the outer faces over the
    /// clamp length (vise), clamped.
    fn build_two_arms(
        &self,
        par: Par,
        xs: &[f64],
        ys: &[f64],
        params: MlpgParams,
        nodes: Vec<f64>,
        sub_segments: usize,
    ) -> Result<CondensedModel, BulkError> {
        let g = &self.specimen;
        let (h, lm) = (g.arm_thickness_mm, self.modelled_length());
        let per_lambda = self.arm_displacements_per_lambda();
        let clamp = |edge: Edge| {
            let range = match g.clamp_length_mm {
                Some(c) => [lm - c, lm],
                None => [-h, h],
            };
            EdgeCondition {
                edge,
                range,
                components: [ComponentBc::displacement(0.0), ComponentBc::displacement(0.0)],
            }
        };
        let arm = |upper: bool| -> Result<ElasticModel, BulkError> {
            let y = if upper { [0.0, h] } else { [-h, 0.0] };
            let body = Body::rectangle([0.0, lm], y, self.adherend)?;
            let arm_ys: Vec<f64> = if upper {
                ys.to_vec()
            } else {
                ys.iter().rev().map(|v| -v).collect()
            };
            let particles = self.particles(&body, xs, &arm_ys)?;
            // prescribed upward u₂ on the load line: δ₁ up on the upper arm, −δ₂ on the lower
            let load = if upper { per_lambda[0] } else { -per_lambda[1] };
            let mut boundary = vec![EdgeCondition {
                edge: Edge::Left,
                range: y,
                components: [ComponentBc::traction(0.0), ComponentBc::displacement(load)],
            }];
            boundary.push(match (g.clamp_length_mm, upper) {
                (Some(_), true) => clamp(Edge::Top),
                (Some(_), false) => clamp(Edge::Bottom),
                (None, _) => EdgeCondition {
                    range: y,
                    ..clamp(Edge::Right)
                },
            });
            ElasticModel::build(
                ModelSpec {
                    body,
                    particles,
                    params,
                    boundary,
                    body_force: None,
                },
                par,
            )
        };
        let bodies = vec![arm(true)?, arm(false)?];
        let line = CohesiveLine {
            y: 0.0,
            nodes,
            sub_segments,
            points_per_segment: self.discretization.points_per_segment,
            coupling: Coupling::TwoBodies { upper: 0, lower: 1 },
        };
        let load = LoadOutput {
            body: 0,
            component: 1,
            edge: Edge::Left,
            range: [0.0, h],
        };
        // F₂ is downward positive: minus the upward t₂ resultant on the lower load line
        let lower = LoadOutput {
            body: 1,
            component: 1,
            edge: Edge::Left,
            range: [-h, 0.0],
        };
        let arms = vec![
            LoadArm {
                output: load,
                sign: 1.0,
                displacement_per_lambda: per_lambda[0],
            },
            LoadArm {
                output: lower,
                sign: -1.0,
                displacement_per_lambda: per_lambda[1],
            },
        ];
        CondensedModel::new(bodies, line, arms, g.width_mm, per_lambda[0] + per_lambda[1], par)
    }

    /// The fast beam model of the same specimen (mode I, zero thickness): Timoshenko arm
    /// with nodes at the cohesive spacing over the fine zone, graded to the coarse adherend dx.
    pub fn build_beam(&self) -> Result<BeamModel, InputError> {
        self.validate()?;
        let g = &self.specimen;
        let d = &self.discretization;
        let (e, nu) = (self.adherend.e, self.adherend.nu);
        let nodes = graded_line(
            0.0,
            self.modelled_length(),
            self.fine_zone(),
            d.cohesive,
            d.adherend[0].max(d.cohesive),
            d.grading,
        );
        BeamModel::new(
            g.arm_thickness_mm,
            e / (1.0 - nu * nu),
            e / (2.0 * (1.0 + nu)),
            nodes,
            g.crack_length_mm,
            g.width_mm,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{check_requirements, Breakage};

    fn config(text: &str) -> DcbConfig {
        let cfg: DcbConfig = toml::from_str(text).unwrap();
        cfg.validate().unwrap();
        cfg
    }

    /// Every requirement of [`DcbConfig::validate`], triggered one at a time on a valid
    /// config: the error names the field and the requirement that failed.
    #[test]
    fn every_requirement_names_its_field() {
        let plain = config(include_str!("../../configs/paper_mode1_a50.toml"));
        let layered = config(include_str!("../../configs/paper_mode1_a50_adhesive.toml"));
        let two_arm = config(include_str!("../../configs/mixed_R-2_a80.toml"));
        let cases: [(&DcbConfig, Breakage<DcbConfig>); 31] = [
            (
                &plain,
                ("specimen.arm_thickness_mm", "> 0", |c| {
                    c.specimen.arm_thickness_mm = 0.0
                }),
            ),
            (&plain, ("specimen.width_mm", "> 0", |c| c.specimen.width_mm = f64::NAN)),
            (
                &plain,
                ("specimen.crack_length_mm", "> 0", |c| c.specimen.crack_length_mm = -1.0),
            ),
            (
                &plain,
                ("specimen.load_line_mm", "≥ 0", |c| c.specimen.load_line_mm = -1.0),
            ),
            (
                &plain,
                ("specimen.length_mm", "a bonded ligament", |c| {
                    c.specimen.length_mm = 60.0
                }),
            ),
            (&plain, ("E", "E > 0", |c| c.adherend.e = 0.0)),
            (&plain, ("nu", "0 ≤ ν < 0.5", |c| c.adherend.nu = 0.5)),
            (&plain, ("nu", "nearly incompressible", |c| c.adherend.nu = 0.4999)),
            (
                &plain,
                ("discretization", "fits in memory", |c| c.discretization.cohesive = 1e-4),
            ),
            (
                &plain,
                ("discretization", "fits in memory", |c| {
                    c.discretization.adherend = [1e-3, 1e-3]
                }),
            ),
            (
                &plain,
                ("specimen.ratio_r", "finite", |c| c.specimen.ratio_r = f64::INFINITY),
            ),
            (
                &plain,
                ("loading.max_arm_displacement_mm", "pure mode II", |c| {
                    c.specimen.ratio_r = -1.0
                }),
            ),
            (
                &two_arm,
                ("specimen.clamp_length_mm", "0 < clamp < bonded length", |c| {
                    c.specimen.clamp_length_mm = Some(1e3)
                }),
            ),
            (
                &layered,
                ("adhesive", "vise clamp", |c| c.specimen.clamp_length_mm = Some(25.0)),
            ),
            (&layered, ("adhesive", "R ≠ 1", |c| c.specimen.ratio_r = -2.0)),
            (
                &plain,
                ("discretization.adherend", "dx, dy > 0", |c| {
                    c.discretization.adherend = [0.0, 1.0]
                }),
            ),
            (
                &plain,
                ("discretization.adherend", "dy ≤ h/2", |c| {
                    c.discretization.adherend = [2.0, 7.0]
                }),
            ),
            (
                &plain,
                ("discretization.cohesive", "> 0", |c| c.discretization.cohesive = 0.0),
            ),
            (
                &plain,
                ("discretization.jitter", "0 ≤ jitter < 0.5", |c| {
                    c.discretization.jitter = 0.5
                }),
            ),
            (
                &plain,
                ("discretization.grading", "1 < r ≤ 2", |c| {
                    c.discretization.grading = 1.0
                }),
            ),
            (
                &plain,
                ("discretization.crack_path_dx", "> 0", |c| {
                    c.discretization.crack_path_dx = Some(-1.0)
                }),
            ),
            (
                &plain,
                ("discretization.cohesive_coarse", "> 0", |c| {
                    c.discretization.cohesive_coarse = Some(0.0)
                }),
            ),
            (
                &plain,
                ("discretization.cohesive_nodes", "> 0", |c| {
                    c.discretization.cohesive_nodes = Some(0.0)
                }),
            ),
            (
                &layered,
                ("adhesive.thickness_mm", "> 0", |c| {
                    c.adhesive.as_mut().unwrap().thickness_mm = 0.0
                }),
            ),
            (&layered, ("E", "E > 0", |c| c.adhesive.as_mut().unwrap().e = -3.0)),
            (
                &layered,
                ("adhesive.spacing", "dx, dy > 0", |c| {
                    c.adhesive.as_mut().unwrap().spacing = [0.5, 0.0]
                }),
            ),
            (
                &plain,
                ("cohesive", "a valid bilinear law", |c| c.cohesive.g_ic_n_per_mm = 1e-6),
            ),
            (
                &plain,
                ("cohesive", "a valid bilinear law", |c| c.cohesive.tau_mpa = 0.0),
            ),
            (&plain, ("steps", "2 ≤ steps ≤ 100000", |c| c.loading.steps = 1)),
            (
                &plain,
                ("support_factor", "1.5 ≤ κ ≤ 6", |c| {
                    let mut n = MlpgParams::default();
                    n.approx.support_factor = 7.0;
                    c.numerics = Some(n);
                }),
            ),
            (
                &plain,
                ("quadrature_points", "2 ≤ n ≤ 20", |c| {
                    c.numerics = Some(MlpgParams {
                        quadrature_points: 1,
                        ..MlpgParams::default()
                    });
                }),
            ),
        ];
        for (base, case) in cases {
            check_requirements(base, &[case], DcbConfig::validate);
        }
    }

    #[test]
    fn a_spacing_pair_takes_exactly_two_values() {
        let text = include_str!("../../configs/paper_mode1_a50.toml");
        for (pair, count) in [("[2.0, 1.0, 3.0]", 3), ("[2.0]", 1)] {
            let broken = text.replace("adherend = [2.0, 1.0]", &format!("adherend = {pair}"));
            assert_ne!(broken, text);
            let e = toml::from_str::<DcbConfig>(&broken).unwrap_err().to_string();
            assert!(e.contains(&format!("expected 2 values [dx, dy], got {count}")), "{e}");
        }
    }

    #[test]
    fn the_size_estimate_brackets_the_built_model() {
        // within a factor 1.5 of the particles and interface unknowns actually built
        let cfg = config(include_str!("../../configs/paper_mode1_a50.toml"));
        let size = cfg.size_estimate();
        let built = cfg.build(Par::Seq).unwrap().stats();
        for (estimate, actual) in [
            (size.particles, built.n_particles as f64),
            (size.interface_unknowns, built.n_interface as f64),
            (size.traction_unknowns, built.n_traction_points as f64),
        ] {
            assert!(
                estimate / actual < 1.5 && actual / estimate < 1.5,
                "{estimate} against {actual}"
            );
        }
    }

    #[test]
    fn graded_line_hits_the_ends_and_respects_the_spacings() {
        let xs = graded_line(0.0, 100.0, [40.0, 60.0], 0.25, 4.0, 1.2);
        assert_eq!(xs[0], 0.0);
        assert_eq!(*xs.last().unwrap(), 100.0);
        for w in xs.windows(2) {
            let hgap = w[1] - w[0];
            assert!(hgap > 0.0 && hgap <= 4.0 * 1.3, "{hgap}");
            // the stretch to end at b shifts the zone by under 2 %
            if w[0] >= 40.0 && w[1] <= 58.0 {
                assert!((hgap - 0.25).abs() < 0.03 * 0.25, "fine gap {hgap} at {}", w[0]);
            }
        }
        for w in xs.windows(3) {
            let r = (w[2] - w[1]) / (w[1] - w[0]);
            assert!(r < 1.35 && r > 1.0 / 1.35, "ratio {r} at {}", w[1]);
        }
    }
}
