//! The seam between the identification driver and the forward model.
use super::mode2::Mode2Forward;
use crate::cohesive::{CohesiveParams, MixedModeLaw};
use crate::error::InputError;
use crate::solver::{run, BeamModel, CondensedModel, Curve, SolverError, SteppingParams};

/// A forward model: cohesive parameters in, load–displacement curve out. The driver knows
/// nothing else about it. Implementations must be deterministic (the run cache relies on it).
pub trait ForwardModel: Sync {
    /// The curve for critical cohesive stress `tau_cr` [MPa] and initial stiffness `k0`
    /// [N/mm³] (mode I), covering the model's loading range or failing with an error.
    fn simulate(&self, tau_cr: f64, k0: f64) -> Result<Curve, SolverError>;
    /// A short description (model, discretization) for reports and the cache key.
    fn describe(&self) -> String;
}

/// The law of `base` with the mode I strength and stiffness replaced.
fn mode_i_law(base: &CohesiveParams, tau_cr: f64, k0: f64) -> Result<MixedModeLaw, SolverError> {
    valid_law(CohesiveParams {
        tau_i: tau_cr,
        k0_i: k0,
        ..*base
    })
}

/// The law of `p`, its errors as solver input errors.
fn valid_law(p: CohesiveParams) -> Result<MixedModeLaw, SolverError> {
    MixedModeLaw::new(p).map_err(|e| {
        SolverError::from(InputError::Requirement {
            field: "cohesive parameters",
            requirement: "a valid bilinear law",
            value: e.to_string(),
        })
    })
}

/// The SSPH/MLPG DCB model in pure mode II (R = −1) for the τ_II fit: the condensed setup
/// is built once; each run steps to just past the requested δ₁ at the config's step size.
pub struct DcbMode2Forward {
    model: CondensedModel,
    base: CohesiveParams,
    stepping: SteppingParams,
    /// Nominal δ₁ step of the config [mm].
    step_mm: f64,
}

impl DcbMode2Forward {
    /// Builds the model of a pure mode II config (`specimen.ratio_r = −1`).
    ///
    /// # Errors
    /// [`SolverError`] for another R, a config without `loading.max_arm_displacement_mm`,
    /// or a failed build.
    pub fn from_config(cfg: &crate::specimen::DcbConfig, par: crate::par::Par) -> Result<Self, SolverError> {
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
        let model = cfg.build(par)?;
        Ok(Self {
            model,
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
    pub fn full_curve(&self, tau_ii: f64) -> Result<Curve, SolverError> {
        let law = valid_law(CohesiveParams { tau_ii, ..self.base })?;
        run(&self.model, &law, &self.stepping)
    }
}

impl Mode2Forward for DcbMode2Forward {
    fn simulate(&self, tau_ii: f64, end_delta1_mm: f64) -> Result<Curve, SolverError> {
        let law = valid_law(CohesiveParams { tau_ii, ..self.base })?;
        let end = 1.02 * end_delta1_mm;
        let stepping = SteppingParams {
            max_arm_displacement_mm: Some(end),
            steps: ((end / self.step_mm).ceil() as usize).max(10),
            ..self.stepping
        };
        run(&self.model, &law, &stepping)
    }

    fn tau_ii_limit(&self) -> f64 {
        (2.0 * self.base.g_iic * self.base.k0_ii).sqrt()
    }
}

/// The SSPH/MLPG DCB model: the condensed setup is built once and reused by every run.
pub struct DcbForward {
    model: CondensedModel,
    base: CohesiveParams,
    stepping: SteppingParams,
    description: String,
}

impl DcbForward {
    /// Wraps a condensed model; `base` supplies G_Ic and the mode II values.
    pub fn new(model: CondensedModel, base: CohesiveParams, stepping: SteppingParams, description: String) -> Self {
        Self {
            model,
            base,
            stepping,
            description,
        }
    }

    /// Builds the condensed model of `cfg` (its law supplies G_Ic and the mode II values).
    ///
    /// # Errors
    /// The build's [`SolveError`](crate::error::SolveError).
    pub fn from_config(
        cfg: &crate::specimen::DcbConfig,
        par: crate::par::Par,
    ) -> Result<Self, crate::error::SolveError> {
        let d = cfg.discretization;
        let description = format!(
            "ssph: adherend {:?}, crack path dx {:?}, dxc {}, {} steps to {:.3} mm",
            d.adherend, d.crack_path_dx, d.cohesive, cfg.loading.steps, cfg.loading.max_opening_mm
        );
        Ok(Self::new(
            cfg.build(par)?,
            cfg.cohesive_params(),
            cfg.loading,
            description,
        ))
    }

    /// The condensed model.
    pub fn model(&self) -> &CondensedModel {
        &self.model
    }
}

impl ForwardModel for DcbForward {
    fn simulate(&self, tau_cr: f64, k0: f64) -> Result<Curve, SolverError> {
        run(&self.model, &mode_i_law(&self.base, tau_cr, k0)?, &self.stepping)
    }

    fn describe(&self) -> String {
        self.description.clone()
    }
}

/// The fast beam model (Timoshenko arm on the cohesive foundation) as a forward model.
pub struct BeamForward {
    model: BeamModel,
    base: CohesiveParams,
    stepping: SteppingParams,
}

impl BeamForward {
    /// Wraps a beam model; `base` supplies G_Ic and the mode II values.
    pub fn new(model: BeamModel, base: CohesiveParams, stepping: SteppingParams) -> Self {
        Self { model, base, stepping }
    }

    /// Nodes of the beam.
    pub fn n_nodes(&self) -> usize {
        self.model.n_nodes()
    }

    /// Builds the beam model of `cfg`.
    ///
    /// # Errors
    /// The build's [`InputError`].
    pub fn from_config(cfg: &crate::specimen::DcbConfig) -> Result<Self, InputError> {
        Ok(Self::new(cfg.build_beam()?, cfg.cohesive_params(), cfg.loading))
    }
}

impl ForwardModel for BeamForward {
    fn simulate(&self, tau_cr: f64, k0: f64) -> Result<Curve, SolverError> {
        self.model.run(&mode_i_law(&self.base, tau_cr, k0)?, &self.stepping)
    }

    fn describe(&self) -> String {
        format!(
            "beam: Timoshenko arm on the cohesive foundation, {} steps",
            self.stepping.steps
        )
    }
}
