//! The seam between the identification driver and the forward model.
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
    let p = CohesiveParams {
        tau_i: tau_cr,
        k0_i: k0,
        ..*base
    };
    MixedModeLaw::new(p).map_err(|e| {
        SolverError::from(InputError::Requirement {
            field: "cohesive parameters",
            requirement: "a valid bilinear law",
            value: e.to_string(),
        })
    })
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
