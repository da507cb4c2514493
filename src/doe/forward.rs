//! The seam between the identification driver and the forward model: thin adapters that
//! turn the fitted parameters into a law and run a [`SpecimenModel`].
//!
//! ```text
//! p = {name: value} ──► base law with the named parameters replaced ──► SpecimenModel::run ──► Curve
//! τ_II              ──► base law with tau_ii replaced                ──► SpecimenModel::run (to just past δ₁)
//! ```
use std::hash::{DefaultHasher, Hash, Hasher};
use std::sync::OnceLock;

use super::mode2::Mode2Forward;
use super::run_store::canonical_model;
use super::ParamVector;
use crate::cohesive::{BilinearLaw, CohesiveLaw, CohesiveParams};
use crate::error::{BulkError, InputError};
use crate::par::Par;
use crate::solver::{Curve, RunError, SpecimenModel, SteppingParams};
use crate::specimen::DcbConfig;

/// A forward model as the fit sees it: named law parameters in, load–displacement curve
/// out. The driver knows nothing else about it. Implementations are deterministic (the run
/// cache relies on it).
pub trait ForwardModel: Sync {
    /// The names of the law's parameters, any of which the fit may vary (for the bilinear
    /// law `k0_i, tau_i, g_ic, k0_ii, tau_ii, g_iic`).
    fn parameter_names(&self) -> Vec<String>;
    /// The curve for the law with the parameters of `p` replaced (the others fixed),
    /// covering the model's loading range or failing with an error.
    ///
    /// # Errors
    /// [`RunError`], an invalid law or an unknown parameter name included.
    fn simulate(&self, p: &ParamVector) -> Result<Curve, RunError>;
    /// Whether [`Self::simulate_with_sensitivities`] gives the curve's direct sensitivities
    /// (false, the default: the refinement differentiates by finite differences of whole
    /// runs).
    fn has_sensitivities(&self) -> bool {
        false
    }
    /// [`Self::simulate`] with the direct sensitivities of the curve to the parameters of
    /// `p`, in `p`'s order ([`Curve::sensitivity`]), where [`Self::has_sensitivities`]; the
    /// plain curve otherwise (the default).
    ///
    /// # Errors
    /// As [`Self::simulate`].
    fn simulate_with_sensitivities(&self, p: &ParamVector) -> Result<Curve, RunError> {
        self.simulate(p)
    }
    /// Whether the law at `p` exists, by the law's own validation (for the bilinear law:
    /// every value finite and > 0, and the failure opening v_f = 2G_Ic/τ_cr beyond the onset
    /// v₀ = τ_cr/K₀, i.e. τ_cr² < 2 G_Ic K₀); the error says why not. The driver keeps its
    /// design points and its refinement inside this region.
    ///
    /// # Errors
    /// [`RunError`] with the law's reason.
    fn admissible(&self, p: &ParamVector) -> Result<(), RunError>;
    /// A short description (model, discretization) for reports.
    fn describe(&self) -> String;
    /// A hash of the model, its discretization, the loading and the law's base parameters:
    /// the run cache keys every curve by it and by the fitted parameters.
    fn identity(&self) -> u64;
    /// The canonical serialization of everything [`Self::identity`] covers, stable across
    /// processes and builds of one crate version: the persistent run cache
    /// ([`super::RunStore`]) keys its entries by it. None (the default): the model's runs are
    /// cached in memory only.
    fn canonical_identity(&self) -> Option<&[u8]> {
        None
    }
    /// The same specimen and law on a coarser discretization, with the factor F that turns
    /// a two-level difference into the estimated error of this model's curve,
    /// f_exact − f ≈ F (f − f_coarse) (Richardson: F = 1/(r^p − 1) for a spacing ratio r
    /// and order p): the discretization term of the uncertainty (`doe::uncertainty`).
    /// None (the default): not estimated.
    fn coarser(&self) -> Option<(&dyn ForwardModel, f64)> {
        None
    }
}

/// The law of `p`, its errors as run input errors.
fn valid_law(p: CohesiveParams) -> Result<BilinearLaw, RunError> {
    BilinearLaw::new(p).map_err(|e| {
        RunError::from(InputError::Requirement {
            field: "cohesive parameters",
            requirement: "a valid bilinear law",
            value: e.to_string(),
        })
    })
}

/// Hash of a specimen model, a law (its family and base values) and a stepping.
fn identity_of(model: &dyn SpecimenModel, family: &str, base: &[f64], stepping: &SteppingParams) -> u64 {
    let mut h = DefaultHasher::new();
    model.fingerprint().hash(&mut h);
    family.hash(&mut h);
    for v in base {
        v.to_bits().hash(&mut h);
    }
    // the stepping's serialized form names every field, so none is forgotten
    serde_json::to_string(stepping).unwrap_or_default().hash(&mut h);
    h.finish()
}

/// The law family of a config and the base values of all its parameters (in the family's
/// [`CohesiveLaw::parameter_names`] order): the config's own law ([`DcbConfig::law`]:
/// bilinear, or trilinear with `law = "trilinear"`), whose values the fitted ones replace
/// by name.
///
/// # Errors
/// [`InputError`] when the config's law is not valid.
pub fn config_law(cfg: &DcbConfig) -> Result<(Box<dyn CohesiveLaw>, Vec<f64>), InputError> {
    let law = cfg.law()?;
    let base = law.parameters();
    Ok((law, base))
}

/// ", elastica arms" when `cfg` maps its curves onto the elastica, else nothing (the
/// models' descriptions).
fn arms_label(cfg: &DcbConfig) -> &'static str {
    if cfg.kinematics.is_linear() {
        ""
    } else {
        ", elastica arms"
    }
}

/// Mode I identification on any specimen model (the condensed SSPH DCB, the beam model) and
/// any law family: the model is set up once and reused by every run; each run takes the
/// base parameter vector, replaces the fitted ones by name, and builds the law through
/// `with_changed` of [`CohesiveLaw`] (so a new family needs no change here).
pub struct ModeIForward {
    model: Box<dyn SpecimenModel>,
    /// A valid member of the law family (its own values are not used).
    family: Box<dyn CohesiveLaw>,
    /// The base values of every parameter, in the family's order (not necessarily a valid
    /// law: the fitted ones replace some).
    base: Vec<f64>,
    stepping: SteppingParams,
    description: String,
    /// [`ForwardModel::canonical_identity`]: set by the constructors from a config.
    canonical: Option<Vec<u8>>,
    /// [`ForwardModel::coarser`]: the coarser level, built on first use, and its Richardson
    /// factor.
    coarser: Option<CoarserLevel>,
}

/// How a coarser level is built, once (a failed build leaves no coarser level: its caller's
/// own check reports why).
type CoarserBuild = Box<dyn Fn() -> Result<ModeIForward, String> + Send + Sync>;

/// The coarser level of a [`ModeIForward`]: built on the first [`ForwardModel::coarser`],
/// so that a fit can build it beside its sequential refinement instead of before its
/// design (`driver::fit`).
struct CoarserLevel {
    build: CoarserBuild,
    model: OnceLock<Option<Box<ModeIForward>>>,
    factor: f64,
}

impl ModeIForward {
    /// Wraps a set-up model; `family` is any valid law of the family to fit, `base` the
    /// values of all its parameters ([`CohesiveLaw::parameter_names`] order) that the
    /// fitted ones replace.
    ///
    /// # Errors
    /// [`InputError`] when `base` has not one value per parameter.
    pub fn new(
        model: Box<dyn SpecimenModel>,
        family: Box<dyn CohesiveLaw>,
        base: Vec<f64>,
        stepping: SteppingParams,
        description: String,
    ) -> Result<Self, InputError> {
        InputError::require(
            base.len() == family.parameter_names().len(),
            "law parameters",
            "one base value per parameter of the law",
            format!("{} values for {}", base.len(), family.parameter_names().join(", ")),
        )?;
        Ok(Self {
            model,
            family,
            base,
            stepping,
            description,
            canonical: None,
            coarser: None,
        })
    }

    /// This model with the coarser level that `build` makes (the same specimen and law on a
    /// coarser discretization) and the Richardson factor `factor` as its
    /// [`ForwardModel::coarser`], built on the first call of that (the identity, and so the
    /// run cache, stays this model's).
    pub fn with_coarser(
        self,
        build: impl Fn() -> Result<ModeIForward, String> + Send + Sync + 'static,
        factor: f64,
    ) -> Self {
        Self {
            coarser: Some(CoarserLevel {
                build: Box::new(build),
                model: OnceLock::new(),
                factor,
            }),
            ..self
        }
    }

    /// The model of a config, with its law ([`config_law`]).
    fn of_config(
        model: Box<dyn SpecimenModel>,
        cfg: &DcbConfig,
        stepping: SteppingParams,
        description: String,
    ) -> Result<Self, InputError> {
        let (family, base) = config_law(cfg)?;
        Self::new(model, family, base, stepping, description)
    }

    /// The condensed SSPH/MLPG model of `cfg` (its law supplies the parameters not fitted).
    ///
    /// # Errors
    /// The build's [`BulkError`].
    pub fn ssph(cfg: &DcbConfig, par: Par) -> Result<Self, BulkError> {
        let d = cfg.discretization;
        let description = format!(
            "ssph: adherend {:?}, crack path dx {:?}, dxc {}, {} steps to {:.3} mm{}",
            d.adherend,
            d.crack_path_dx,
            d.cohesive,
            cfg.loading.steps,
            cfg.loading.max_opening_mm,
            arms_label(cfg)
        );
        Ok(Self {
            canonical: Some(canonical_model("ssph", cfg)),
            ..Self::of_config(cfg.ssph_model(par)?, cfg, cfg.loading, description)?
        })
    }

    /// The beam model of `cfg` (Timoshenko arm on the cohesive foundation).
    ///
    /// # Errors
    /// The build's [`InputError`].
    pub fn beam(cfg: &DcbConfig) -> Result<Self, InputError> {
        let description = format!(
            "beam: Timoshenko arm on the cohesive foundation, dx {}, {} steps{}",
            cfg.discretization.cohesive,
            cfg.loading.steps,
            arms_label(cfg)
        );
        Ok(Self {
            canonical: Some(canonical_model("beam", cfg)),
            ..Self::of_config(cfg.beam_model()?, cfg, cfg.loading, description)?
        })
    }

    /// The specimen model.
    pub fn model(&self) -> &dyn SpecimenModel {
        self.model.as_ref()
    }

    /// The law of `p`: the base values with the named ones replaced.
    ///
    /// # Errors
    /// [`RunError`] for an unknown name or an invalid law.
    pub fn law(&self, p: &ParamVector) -> Result<Box<dyn CohesiveLaw>, RunError> {
        let names = self.family.parameter_names();
        let changes: Vec<(&str, f64)> = names
            .iter()
            .copied()
            .zip(self.base.iter().copied())
            .chain(p.pairs())
            .collect();
        self.family.with_changed(&changes).map_err(|e| {
            RunError::from(InputError::Requirement {
                field: "cohesive parameters",
                requirement: "a valid law",
                value: e.to_string(),
            })
        })
    }
}

impl ForwardModel for ModeIForward {
    fn parameter_names(&self) -> Vec<String> {
        self.family.parameter_names().iter().map(|n| n.to_string()).collect()
    }

    fn simulate(&self, p: &ParamVector) -> Result<Curve, RunError> {
        self.model.run(self.law(p)?.as_ref(), &self.stepping)
    }

    fn has_sensitivities(&self) -> bool {
        true
    }

    fn simulate_with_sensitivities(&self, p: &ParamVector) -> Result<Curve, RunError> {
        let names = self.family.parameter_names();
        let indices = p
            .names
            .iter()
            .map(|n| names.iter().position(|m| m == n))
            .collect::<Option<Vec<usize>>>()
            .ok_or_else(|| InputError::Requirement {
                field: "fitted parameters",
                requirement: "parameters of the law",
                value: format!("{:?} of {}", p.names, names.join(", ")),
            })?;
        self.model
            .run_with_sensitivities(self.law(p)?.as_ref(), &self.stepping, &indices)
    }

    fn admissible(&self, p: &ParamVector) -> Result<(), RunError> {
        self.law(p).map(|_| ())
    }

    fn describe(&self) -> String {
        self.description.clone()
    }

    fn identity(&self) -> u64 {
        identity_of(self.model.as_ref(), self.family.name(), &self.base, &self.stepping)
    }

    fn canonical_identity(&self) -> Option<&[u8]> {
        self.canonical.as_deref()
    }

    fn coarser(&self) -> Option<(&dyn ForwardModel, f64)> {
        let level = self.coarser.as_ref()?;
        let model = level
            .model
            .get_or_init(|| (level.build)().ok().map(Box::new))
            .as_deref()?;
        Some((model as &dyn ForwardModel, level.factor))
    }
}

/// The SSPH/MLPG DCB model in pure mode II (R = −1) for the τ_II fit: the condensed setup
/// is built once; each run steps to just past the requested δ₁ at the config's step size.
pub struct DcbMode2Forward {
    model: Box<dyn SpecimenModel>,
    base: CohesiveParams,
    stepping: SteppingParams,
    /// Nominal δ₁ step of the config \[mm\].
    step_mm: f64,
}

impl DcbMode2Forward {
    /// Builds the model of a pure mode II config (`specimen.ratio_r = −1`).
    ///
    /// # Errors
    /// [`RunError`] for another R, a config without `loading.max_arm_displacement_mm`,
    /// or a failed build.
    pub fn from_config(cfg: &DcbConfig, par: Par) -> Result<Self, RunError> {
        InputError::require(
            cfg.specimen.ratio_r == -1.0,
            "specimen.ratio_r",
            "−1 for the mode II fit",
            cfg.specimen.ratio_r,
        )?;
        let end = cfg.loading.max_arm_displacement_mm.ok_or(InputError::Requirement {
            field: "loading.max_arm_displacement_mm",
            requirement: "given for pure mode II (sets the step size of the fit runs)",
            value: "absent".into(),
        })?;
        Ok(Self {
            model: Box::new(cfg.build(par)?),
            base: cfg.cohesive_params(),
            stepping: cfg.loading,
            step_mm: end / cfg.loading.steps as f64,
        })
    }

    /// The law parameters (τ_II replaced per run).
    pub fn params(&self) -> CohesiveParams {
        self.base
    }

    /// The full curve at `tau_ii` with the config's own loading (for reports).
    ///
    /// # Errors
    /// [`RunError`].
    pub fn full_curve(&self, tau_ii: f64) -> Result<Curve, RunError> {
        let law = valid_law(CohesiveParams { tau_ii, ..self.base })?;
        self.model.run(&law, &self.stepping)
    }
}

impl Mode2Forward for DcbMode2Forward {
    fn simulate(&self, tau_ii: f64, end_delta1_mm: f64) -> Result<Curve, RunError> {
        let law = valid_law(CohesiveParams { tau_ii, ..self.base })?;
        let end = 1.02 * end_delta1_mm;
        let stepping = SteppingParams {
            max_arm_displacement_mm: Some(end),
            steps: ((end / self.step_mm).ceil() as usize).max(10),
            ..self.stepping
        };
        self.model.run(&law, &stepping)
    }

    fn tau_ii_limit(&self) -> f64 {
        (2.0 * self.base.g_iic * self.base.k0_ii).sqrt()
    }
}
