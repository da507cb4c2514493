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

use crate::analysis::ElasticaArms;
use crate::cohesive::{BilinearLaw, CohesiveLaw, CohesiveParams, TrilinearLaw, TrilinearParams};
use crate::error::{BulkError, InputError};
use crate::io::RecordDefaults;
use crate::material::{Elastic, Material, Plane};
use crate::par::Par;
use crate::reduction::{Beam, ReductionError};
use crate::solver::{SpecimenModel, SteppingParams};
use crate::weak_form::MlpgParams;

/// Geometry of the specimen \[mm\].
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
    /// \[mm\]; absent = the far end face is clamped.
    #[serde(default)]
    pub clamp_length_mm: Option<f64>,
    /// Crack-length correction Δ of Eqs. 3.2–3.3 for the CBT mode mixity of the simulated
    /// curve \[mm\]; absent = fitted from the curve's own C^{1/3} against a (pure mode II has
    /// no mode I compliance and needs it; the paper takes Δ from the mode I test).
    #[serde(default)]
    pub crack_correction_mm: Option<f64>,
}

impl DcbGeometry {
    fn default_ratio() -> f64 {
        1.0
    }
}

/// A pair from a config ((dx, dy), a range [low, high]): exactly two numbers (a third value
/// is refused, not dropped).
pub(crate) fn exactly_two<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    <[f64; 2]>::try_from(v.as_slice())
        .map_err(|_| serde::de::Error::custom(format!("expected 2 values, got {}: {v:?}", v.len())))
}

/// An optional pair ([`exactly_two`]); with `#[serde(default)]`, absent is None.
pub(crate) fn exactly_two_if_given<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
    exactly_two(d).map(Some)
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
    /// Thickness t \[mm\]. Requirement: > 0.
    pub thickness_mm: f64,
    /// Young's modulus \[MPa\].
    pub e: f64,
    /// Poisson's ratio.
    pub nu: f64,
    /// Particle spacing (dx, dy) in the layer \[mm\]; dy also sets the first adherend rows.
    #[serde(deserialize_with = "exactly_two")]
    pub spacing: [f64; 2],
}

/// The family of the cohesive law of a config.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LawFamily {
    /// The bilinear mixed-mode law (A.9–A.15), the default.
    #[default]
    Bilinear,
    /// The trilinear bridging law of mode I (`cohesive/trilinear.rs`): `tau_mpa`, `g_ic_n_per_mm`
    /// are the tip part's τ₁, G₁, `tau_bridge_mpa`, `g_bridge_n_per_mm` the bridging part's.
    Trilinear,
}

/// Mode I cohesive parameters (mode II ones default to the same values).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DcbCohesive {
    /// The law's family (default bilinear).
    #[serde(default, skip_serializing_if = "is_bilinear")]
    pub law: LawFamily,
    /// τ_cr \[MPa\] (of the trilinear law: the tip part's τ₁).
    pub tau_mpa: f64,
    /// K₀ \[N/mm³\] (of the trilinear law: of the whole law, K₁ + K₂).
    pub k0_n_per_mm3: f64,
    /// G_Ic \[N/mm\] (of the trilinear law: the tip part's G₁, the initiation G).
    pub g_ic_n_per_mm: f64,
    /// The trilinear law's bridging stress τ₂ \[MPa\]. Requirement: given for `law =
    /// "trilinear"` only, 0 < τ₂ < τ₁.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau_bridge_mpa: Option<f64>,
    /// The trilinear law's bridging energy G₂ \[N/mm\] (the plateau of the R-curve is G₁ + G₂).
    /// Requirement: given for `law = "trilinear"` only, > 0, with 2G₂/τ₂ > 2G₁/τ₁.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub g_bridge_n_per_mm: Option<f64>,
    /// The exponent n of a power-law bridging part, τ₂ (1 − x)ⁿ beyond the onset
    /// (`cohesive/trilinear.rs`); absent: the linear bridging part. Requirement: for `law =
    /// "trilinear"` only, 0.5 ≤ n ≤ 5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bridge_exponent: Option<f64>,
    /// Mode II τ_II \[MPa\] (default: τ_cr).
    #[serde(default)]
    pub tau_ii_mpa: Option<f64>,
    /// Mode II K₀_II \[N/mm³\] (default: K₀).
    #[serde(default)]
    pub k0_ii_n_per_mm3: Option<f64>,
    /// G_IIc \[N/mm\] (default: G_Ic).
    #[serde(default)]
    pub g_iic_n_per_mm: Option<f64>,
}

impl DcbCohesive {
    /// Sets the law parameter named `name`: one of the bilinear law's
    /// ([`crate::cohesive::BILINEAR_NAMES`]) or the trilinear law's
    /// ([`crate::cohesive::TRILINEAR_NAMES`]: `k0`, `tau_tip`, `g_tip` are the fields the two
    /// share, `tau_bridge`, `g_bridge` the bridging part's, `bridge_exponent` its power-law
    /// softening's, [`crate::cohesive::POWER_BRIDGE_NAMES`]); false, and nothing changed, for
    /// another name. Whether the values form the config's law is [`DcbConfig::validate`]'s.
    pub fn set(&mut self, name: &str, value: f64) -> bool {
        match name {
            "tau_i" | "tau_tip" => self.tau_mpa = value,
            "k0_i" | "k0" => self.k0_n_per_mm3 = value,
            "g_ic" | "g_tip" => self.g_ic_n_per_mm = value,
            "tau_ii" => self.tau_ii_mpa = Some(value),
            "k0_ii" => self.k0_ii_n_per_mm3 = Some(value),
            "g_iic" => self.g_iic_n_per_mm = Some(value),
            "tau_bridge" => self.tau_bridge_mpa = Some(value),
            "g_bridge" => self.g_bridge_n_per_mm = Some(value),
            "bridge_exponent" => self.bridge_exponent = Some(value),
            _ => return false,
        }
        true
    }
}

/// Particle spacings \[mm\] (Table 2 names) and grading.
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
    /// Start of the fine zone, from the load line (default: a₀ − h/2). 0 puts the whole
    /// free arm on the crack-path dx: the free arm's bending carries most of the compliance,
    /// and a coarse dx there with dx/dy = 2 was the largest part of the paper specimen's
    /// +0.4 % peak error (docs/error_budget.md). Requirement: 0 ≤ start ≤ a₀.
    #[serde(default)]
    pub fine_zone_start_mm: Option<f64>,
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
    /// Relative peak-load error the spacings are for (`src/specimen/spacing.rs`): without
    /// `adherend` and `cohesive` it chooses them; with them it is the bar of the a-posteriori
    /// check (the same run on spacings × 1.5). Requirement: 1e-5 ≤ tolerance ≤ 0.05.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Whether `adherend` and `cohesive` were chosen from `tolerance` (set when the config is
    /// read): a fit whose parameters move the process zone beyond what they resolve chooses
    /// again. Not a config key.
    #[serde(skip)]
    pub spacing_from_tolerance: bool,
}

fn is_bilinear(f: &LawFamily) -> bool {
    *f == LawFamily::Bilinear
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

/// How the forward models treat the arms' rotation (`[kinematics]` of a config).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Kinematics {
    /// `"linear"` (small deflection, the default) or `"elastica"`: the linear model's curve
    /// mapped onto the elastica at each crack state ([`crate::analysis::ElasticaArms`]), for
    /// records whose opening reaches a large fraction of the crack (the warning of
    /// [`crate::analysis::LargeOpening`]). Mode I specimens of identical arms only.
    #[serde(default)]
    pub arms: ArmKinematics,
}

impl Kinematics {
    /// Whether the arms are linear (the default, left out of a written config).
    pub fn is_linear(&self) -> bool {
        self.arms == ArmKinematics::Linear
    }
}

/// The arms' kinematics ([`Kinematics::arms`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ArmKinematics {
    /// Small deflection: both models as they are.
    #[default]
    Linear,
    /// The curve mapped onto the elastica (large deflection).
    Elastica,
}

/// A whole DCB case: specimen, materials, law, discretization and loading.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DcbConfig {
    /// Geometry.
    pub specimen: DcbGeometry,
    /// Adherend material: isotropic (`e`, `nu`) or `kind = "orthotropic"` (`e1_mpa` along the
    /// arm, `e2_mpa` through the thickness, `g12_mpa`, `nu12`; `nu23` in plane strain).
    pub adherend: Material,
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
    /// The arms' kinematics (linear by default).
    #[serde(default, skip_serializing_if = "Kinematics::is_linear")]
    pub kinematics: Kinematics,
    /// How this specimen's records are read and cleaned (`[record]`: `delimiter`, `columns`,
    /// `toe`): the defaults of every command that reads a record against the config.
    #[serde(default, skip_serializing_if = "RecordDefaults::is_empty")]
    pub record: RecordDefaults,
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
        self.adherend.validate_plane(self.numerics.unwrap_or_default().plane)?;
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
            self.kinematics.is_linear() || (g.ratio_r == 1.0 && self.loading.max_arm_displacement_mm.is_none()),
            "kinematics.arms",
            "\"linear\" unless the test is pure mode I of identical arms (ratio_r = 1, run to loading.max_opening_mm)",
            format!(
                "\"elastica\" with ratio_r = {}, max_arm_displacement_mm {:?}",
                g.ratio_r, self.loading.max_arm_displacement_mm
            ),
        )?;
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
        if let Some(t) = d.tolerance {
            super::spacing::check_tolerance(t, "discretization.tolerance")?;
        }
        if let Some(v) = d.cohesive_coarse {
            InputError::require(pos(v), "discretization.cohesive_coarse", "> 0", v)?;
        }
        if let Some(v) = d.cohesive_nodes {
            InputError::require(pos(v), "discretization.cohesive_nodes", "> 0", v)?;
        }
        if let Some(v) = d.fine_zone_start_mm {
            InputError::require(
                (0.0..=g.crack_length_mm).contains(&v),
                "discretization.fine_zone_start_mm",
                "0 ≤ start ≤ a₀",
                v,
            )?;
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
        self.validate_law()?;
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

    /// Checks the `[cohesive]` table against its family: a bilinear law without bridging
    /// fields; a trilinear one with both, without mode II fields, in pure mode I (R = 1), and
    /// valid ([`TrilinearLaw::new`]).
    fn validate_law(&self) -> Result<(), InputError> {
        let c = &self.cohesive;
        match c.law {
            LawFamily::Bilinear => {
                InputError::require(
                    c.tau_bridge_mpa.is_none() && c.g_bridge_n_per_mm.is_none() && c.bridge_exponent.is_none(),
                    "cohesive.law",
                    "\"trilinear\" with tau_bridge_mpa, g_bridge_n_per_mm, bridge_exponent (the bilinear law has no bridging part)",
                    "bilinear",
                )?;
                BilinearLaw::new(self.cohesive_params()).map_err(|e| InputError::Requirement {
                    field: "cohesive",
                    requirement: "a valid bilinear law",
                    value: e.to_string(),
                })?;
            }
            LawFamily::Trilinear => {
                InputError::require(
                    c.tau_bridge_mpa.is_some() && c.g_bridge_n_per_mm.is_some(),
                    "cohesive.tau_bridge_mpa, cohesive.g_bridge_n_per_mm",
                    "both given for law = \"trilinear\" (τ₂ and G₂ of the bridging part)",
                    "absent",
                )?;
                InputError::require(
                    c.tau_ii_mpa.is_none() && c.k0_ii_n_per_mm3.is_none() && c.g_iic_n_per_mm.is_none(),
                    "cohesive.law",
                    "no mode II parameters with the trilinear law (it is a mode I law)",
                    "trilinear with tau_ii_mpa, k0_ii_n_per_mm3 or g_iic_n_per_mm",
                )?;
                InputError::require(
                    self.specimen.ratio_r == 1.0,
                    "cohesive.law",
                    "pure mode I (specimen.ratio_r = 1) with the trilinear law (it is a mode I law)",
                    self.specimen.ratio_r,
                )?;
                self.trilinear_law()?;
            }
        }
        Ok(())
    }

    /// The law of the config as the solvers take it: bilinear or trilinear.
    ///
    /// # Errors
    /// [`InputError::Requirement`] when the parameters do not make a valid law.
    pub fn law(&self) -> Result<Box<dyn CohesiveLaw>, InputError> {
        match self.cohesive.law {
            LawFamily::Bilinear => Ok(Box::new(BilinearLaw::new(self.cohesive_params()).map_err(|e| {
                InputError::Requirement {
                    field: "cohesive",
                    requirement: "a valid bilinear law",
                    value: e.to_string(),
                }
            })?)),
            LawFamily::Trilinear => Ok(Box::new(self.trilinear_law()?)),
        }
    }

    /// The trilinear law of the `[cohesive]` table (τ₂, G₂ absent count as 0: refused).
    fn trilinear_law(&self) -> Result<TrilinearLaw, InputError> {
        let c = &self.cohesive;
        TrilinearLaw::new(TrilinearParams {
            k0: c.k0_n_per_mm3,
            tau_tip: c.tau_mpa,
            g_tip: c.g_ic_n_per_mm,
            tau_bridge: c.tau_bridge_mpa.unwrap_or(0.0),
            g_bridge: c.g_bridge_n_per_mm.unwrap_or(0.0),
            bridge_exponent: c.bridge_exponent,
        })
        .map_err(|e| InputError::Requirement {
            field: "cohesive",
            requirement: "a valid trilinear law",
            value: e.to_string(),
        })
    }

    /// The mode II fields a specimen loaded in mode II (ratio_r ≠ 1) takes from mode I
    /// because the config does not give them (the defaults of [`Self::cohesive_params`]):
    /// empty for pure mode I and for a config that gives all three.
    pub fn mode_ii_defaulted(&self) -> Vec<&'static str> {
        let c = &self.cohesive;
        if self.specimen.ratio_r == 1.0 {
            return Vec::new();
        }
        [
            ("cohesive.tau_ii_mpa", c.tau_ii_mpa),
            ("cohesive.k0_ii_n_per_mm3", c.k0_ii_n_per_mm3),
            ("cohesive.g_iic_n_per_mm", c.g_iic_n_per_mm),
        ]
        .into_iter()
        .filter_map(|(name, v)| v.is_none().then_some(name))
        .collect()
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
    /// in the simulation's plane state (E′ = E/(1−ν²) in plane strain; an orthotropic arm's
    /// E′ along x₁, [`crate::material::Orthotropic::beam_modulus`]).
    pub fn cbt_beam(&self) -> Result<Beam, ReductionError> {
        Beam::new(
            self.specimen.width_mm,
            self.specimen.arm_thickness_mm,
            self.plane_beam_modulus(),
        )
    }

    /// E′ of beam theory in the simulation's plane state (the SSPH model's arm).
    fn plane_beam_modulus(&self) -> f64 {
        let plane = self.numerics.unwrap_or_default().plane;
        match self.adherend {
            Material::Isotropic(Elastic { e, nu }) => match plane {
                Plane::Strain => e / (1.0 - nu * nu),
                Plane::Stress => e,
            },
            Material::Orthotropic(o) => o.beam_modulus(plane),
        }
    }

    /// The SSPH model of this config ([`Self::build`]) with its arms' kinematics.
    ///
    /// # Errors
    /// The build's [`BulkError`].
    pub fn ssph_model(&self, par: Par) -> Result<Box<dyn SpecimenModel>, BulkError> {
        Ok(self.with_kinematics(Box::new(self.build(par)?), self.plane_beam_modulus()))
    }

    /// The beam model of this config ([`Self::build_beam`]) with its arms' kinematics.
    ///
    /// # Errors
    /// The build's [`InputError`].
    pub fn beam_model(&self) -> Result<Box<dyn SpecimenModel>, InputError> {
        Ok(self.with_kinematics(Box::new(self.build_beam()?), self.plane_beam_modulus()))
    }

    /// `model` with the arms' kinematics of this config ([`Kinematics`]): itself for linear
    /// arms, wrapped in [`ElasticaArms`] with the bending stiffness E′Bh³/12 of the model's
    /// own arm modulus `modulus` ([`Self::plane_beam_modulus`], of both models).
    fn with_kinematics(&self, model: Box<dyn SpecimenModel>, modulus: f64) -> Box<dyn SpecimenModel> {
        match self.kinematics.arms {
            ArmKinematics::Linear => model,
            ArmKinematics::Elastica => {
                let g = &self.specimen;
                let bending_stiffness = modulus * g.width_mm * g.arm_thickness_mm.powi(3) / 12.0;
                Box::new(ElasticaArms::new(model, bending_stiffness, g.crack_length_mm))
            }
        }
    }

    /// Williams' crack-length correction of the arm \[mm\]: the isotropic χ(ν) h or the
    /// orthotropic one with E₁, E₂, G₁₂ ([`crate::reduction::williams_delta_orthotropic`]).
    pub fn williams_delta(&self) -> f64 {
        let h = self.specimen.arm_thickness_mm;
        match self.adherend {
            Material::Isotropic(m) => crate::reduction::williams_delta(h, m.nu),
            Material::Orthotropic(o) => crate::reduction::williams_delta_orthotropic(h, o.e1, o.e2, o.g12),
        }
    }

    /// The modulus E′ and shear modulus G of the beam model's Timoshenko arm: E′ of the
    /// config's plane as the SSPH model's arm has it ([`Self::plane_beam_modulus`]: E/(1−ν²)
    /// in plane strain, E in plane stress; an orthotropic arm's
    /// [`crate::material::Orthotropic::beam_modulus`]), and E/(2(1+ν)) or G₁₂ (the shear
    /// correction κ = 5/6 is the beam model's). Until stop 31 the isotropic arm took
    /// E/(1−ν²) in plane stress too, 1/(1−ν²) stiffer than the SSPH model of its config.
    pub fn arm_moduli(&self) -> (f64, f64) {
        let shear = match self.adherend {
            Material::Isotropic(Elastic { e, nu }) => e / (2.0 * (1.0 + nu)),
            Material::Orthotropic(o) => o.g12,
        };
        (self.plane_beam_modulus(), shear)
    }

    /// This case with the loading ending just past `end_mm` at the config's step density
    /// (at least 20 steps): forward runs that cover an experiment's range. The fine zone
    /// ([`Self::fine_zone`]) follows the new final opening to where the crack will run,
    /// unless `discretization.fine_zone_end_mm` fixes it.
    pub fn covering(&self, end_mm: f64) -> Self {
        let mut cfg = self.clone();
        let per_mm = cfg.loading.steps as f64 / cfg.loading.max_opening_mm;
        cfg.loading.max_opening_mm = end_mm * 1.001;
        cfg.loading.steps = ((per_mm * cfg.loading.max_opening_mm).ceil() as usize).max(20);
        cfg
    }

    /// Modelled arm length from the load line to the clamp \[mm\].
    pub fn modelled_length(&self) -> f64 {
        self.specimen.length_mm - self.specimen.load_line_mm
    }

    /// The fine zone [start, end] along x₁: from a₀ − h/2 (or `fine_zone_start_mm`) to the crack length that corrected
    /// beam theory predicts at the final opening, (a + 0.67h)² = 3 (δ/2) √(E′I/G_c), plus two
    /// arm thicknesses 2h (the process zone runs ahead of the crack tip and must stay on fine
    /// particles). G_c is `cohesive.g_ic_n_per_mm`: for a trilinear law its tip part's G₁
    /// alone, which predicts a longer crack than G₁ + G₂ does, so the zone errs long.
    pub fn fine_zone(&self) -> [f64; 2] {
        let g = &self.specimen;
        let h = g.arm_thickness_mm;
        let e = self.arm_moduli().0;
        let i = h.powi(3) / 12.0;
        let predicted =
            (3.0 * 0.5 * self.loading.max_opening_mm * (e * i / self.cohesive.g_ic_n_per_mm).sqrt()).sqrt() - 0.67 * h;
        let end = self
            .discretization
            .fine_zone_end_mm
            .unwrap_or(predicted.max(g.crack_length_mm) + 2.0 * h);
        let start = self
            .discretization
            .fine_zone_start_mm
            .unwrap_or((g.crack_length_mm - 0.5 * h).max(0.0));
        [start, end.min(self.modelled_length())]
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

    #[test]
    fn the_beam_model_takes_the_configs_plane_and_refuses_an_adhesive_layer() {
        let mut cfg = config(include_str!("../../configs/paper_mode1_a50.toml"));
        let Material::Isotropic(Elastic { e, nu }) = cfg.adherend else {
            panic!("isotropic")
        };
        assert_eq!(
            cfg.arm_moduli(),
            (e / (1.0 - nu * nu), e / (2.0 * (1.0 + nu))),
            "plane strain"
        );
        cfg.numerics = Some(MlpgParams {
            plane: Plane::Stress,
            ..cfg.numerics.unwrap_or_default()
        });
        assert_eq!(cfg.arm_moduli().0, e, "plane stress: the SSPH arm's E′");
        assert_eq!(cfg.cbt_beam().unwrap().modulus, e);
        let layered = config(include_str!("../../configs/paper_mode1_a50_adhesive.toml"));
        let e = layered.build_beam().unwrap_err().to_string();
        assert!(e.contains("--model beam") && e.contains("[adhesive] layer"), "{e}");
    }

    #[test]
    fn a_mode_ii_loaded_config_names_the_mode_ii_fields_it_takes_from_mode_i() {
        let mixed = config(include_str!("../../configs/mixed_R-2_a80.toml"));
        assert!(
            mixed.mode_ii_defaulted().is_empty(),
            "the shipped config gives all three"
        );
        let mut bare = mixed.clone();
        (bare.cohesive.tau_ii_mpa, bare.cohesive.g_iic_n_per_mm) = (None, None);
        assert_eq!(
            bare.mode_ii_defaulted(),
            ["cohesive.tau_ii_mpa", "cohesive.g_iic_n_per_mm"]
        );
        assert_eq!(bare.cohesive_params().tau_ii, bare.cohesive.tau_mpa);
        let mode_i = config(include_str!("../../configs/paper_mode1_a50.toml"));
        assert!(mode_i.mode_ii_defaulted().is_empty(), "pure mode I has no mode II");
    }

    /// The isotropic adherend of a shipped config.
    fn isotropic(c: &mut DcbConfig) -> &mut Elastic {
        match &mut c.adherend {
            Material::Isotropic(m) => m,
            Material::Orthotropic(_) => panic!("an isotropic config expected"),
        }
    }

    /// Every requirement of [`DcbConfig::validate`], triggered one at a time on a valid
    /// config: the error names the field and the requirement that failed.
    #[test]
    fn every_requirement_names_its_field() {
        let plain = config(include_str!("../../configs/paper_mode1_a50.toml"));
        let layered = config(include_str!("../../configs/paper_mode1_a50_adhesive.toml"));
        let two_arm = config(include_str!("../../configs/mixed_R-2_a80.toml"));
        let cases: [(&DcbConfig, Breakage<DcbConfig>); 33] = [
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
            (&plain, ("E", "E > 0", |c| isotropic(c).e = 0.0)),
            (&plain, ("nu", "0 ≤ ν < 0.5", |c| isotropic(c).nu = 0.5)),
            (&plain, ("nu", "nearly incompressible", |c| isotropic(c).nu = 0.4999)),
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
                ("kinematics.arms", "pure mode I of identical arms", |c| {
                    c.kinematics.arms = ArmKinematics::Elastica;
                    c.specimen.ratio_r = -2.0;
                }),
            ),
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
                ("discretization.fine_zone_start_mm", "0 ≤ start ≤ a₀", |c| {
                    c.discretization.fine_zone_start_mm = Some(-1.0)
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
    fn every_bilinear_parameter_is_set_by_its_name() {
        let base = config(include_str!("../../configs/paper_mode1_a50.toml"));
        for (k, name) in crate::cohesive::BILINEAR_NAMES.iter().enumerate() {
            let mut cfg = base.clone();
            assert!(cfg.cohesive.set(name, 123.5), "{name}");
            let (values, unchanged) = (cfg.cohesive_params().values(), base.cohesive_params().values());
            assert_eq!(values[k], 123.5, "{name}");
            // the paper config gives no mode II values: they follow mode I's
            let follows = |j: usize| k < 3 && j == k + 3;
            for j in (0..6).filter(|&j| j != k) {
                let expected = if follows(j) { 123.5 } else { unchanged[j] };
                assert_eq!(values[j], expected, "{name}: value {j}");
            }
        }
        let mut cfg = base.clone();
        assert!(!cfg.cohesive.set("tau_cr", 1.0));
        assert_eq!(cfg, base);
        // the trilinear law's names reach the same fields and the bridging part's
        let mut tri = base.clone();
        for (name, value) in crate::cohesive::TRILINEAR_NAMES
            .iter()
            .zip([5000.0, 20.0, 0.35, 2.0, 0.65])
        {
            assert!(tri.cohesive.set(name, value), "{name}");
        }
        let c = tri.cohesive;
        assert_eq!(
            (
                c.k0_n_per_mm3,
                c.tau_mpa,
                c.g_ic_n_per_mm,
                c.tau_bridge_mpa,
                c.g_bridge_n_per_mm
            ),
            (5000.0, 20.0, 0.35, Some(2.0), Some(0.65))
        );
        // the exponent of a power-law bridging part: the law of a trilinear config takes it
        // as its sixth parameter; a bilinear config with it is refused
        assert!(tri.cohesive.set("bridge_exponent", 2.0));
        assert_eq!(tri.cohesive.bridge_exponent, Some(2.0));
        tri.cohesive.law = LawFamily::Trilinear;
        let law = tri.law().unwrap();
        assert_eq!(law.parameter_names(), crate::cohesive::POWER_BRIDGE_NAMES);
        assert_eq!(law.parameters()[5], 2.0);
        let mut bilinear = base.clone();
        bilinear.cohesive.bridge_exponent = Some(2.0);
        let e = bilinear.validate().unwrap_err().to_string();
        assert!(e.contains("the bilinear law has no bridging part"), "{e}");
    }

    #[test]
    fn a_spacing_pair_takes_exactly_two_values() {
        let text = include_str!("../../configs/paper_mode1_a50.toml");
        for (pair, count) in [("[1.0, 1.0, 3.0]", 3), ("[1.0]", 1)] {
            let broken = text.replace("adherend = [1.0, 1.0]", &format!("adherend = {pair}"));
            assert_ne!(broken, text);
            let e = toml::from_str::<DcbConfig>(&broken).unwrap_err().to_string();
            assert!(e.contains(&format!("expected 2 values, got {count}")), "{e}");
        }
    }

    #[test]
    fn the_size_estimate_brackets_the_built_model() {
        // within a factor 1.5 of the particles and interface unknowns actually built
        let cfg = config(include_str!("../../configs/paper_mode1_a50.toml"));
        let size = cfg.size_estimate();
        let built = cfg.build(crate::par::Par::Seq).unwrap().stats();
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

    /// The fit's config covers a record by [`DcbConfig::covering`], and the fine zone follows
    /// the new loading to where the crack will run: at the record's last opening δ, by the
    /// beam theory of the reduction ([`Beam`], crack correction Δ = 0.67 h), the crack has
    /// grown to the a where G(P = δ/C(a), a) = G_Ic (G falls as a grows at fixed δ; before
    /// propagation a = a₀). The fine zone ends beyond it (up to the modelled length), and
    /// the uncovered config's fine zone does not reach the crack of a longer record.
    #[test]
    fn the_fine_zone_of_a_covered_config_reaches_the_crack_of_beam_theory() {
        use crate::reduction::GiMethod;
        let cfg = config(include_str!("../../configs/paper_mode1_a50.toml"));
        let beam = Beam::new(cfg.specimen.width_mm, cfg.specimen.arm_thickness_mm, cfg.arm_moduli().0).unwrap();
        let (a0, h, g_c) = (
            cfg.specimen.crack_length_mm,
            cfg.specimen.arm_thickness_mm,
            cfg.cohesive.g_ic_n_per_mm,
        );
        let crack_at = |delta: f64| {
            let g = |a: f64| {
                let p = delta / beam.compliance(a, 0.67 * h);
                beam.g_i(GiMethod::Modulus, p, delta, a, 0.67 * h)
            };
            let (mut lo, mut hi) = (a0, cfg.modelled_length());
            if g(lo) <= g_c {
                return a0;
            }
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if g(mid) > g_c {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        for last in [0.3, 1.0, 2.0, 4.0, 6.0] {
            let a = crack_at(last).min(cfg.modelled_length());
            let end = cfg.covering(last).fine_zone()[1];
            assert!(
                end >= a - 1e-6,
                "record to {last} mm: crack at {a:.2} mm, fine zone to {end:.2} mm"
            );
        }
        // the config's own loading ends at 3 mm: its fine zone is too short for a 6 mm record
        assert!(cfg.loading.max_opening_mm < 6.0);
        assert!(
            cfg.fine_zone()[1] < crack_at(6.0),
            "{:?} against {}",
            cfg.fine_zone(),
            crack_at(6.0)
        );
    }
}
