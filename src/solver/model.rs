//! The seam between a specimen's forward model and everything above the solver.
//!
//! ```text
//! set up once per geometry (assembly, factorization, condensation …)  →  impl SpecimenModel
//! run(law, stepping) → Curve            as often as the identification needs
//! fingerprint()                         identity of model kind + discretization (cache keys)
//! ```
use std::hash::{DefaultHasher, Hash};

use super::controller::{run_steps, Schedule};
use super::interface::InterfaceSystem;
use super::{BeamModel, CondensedModel, Curve, RunError, SetupStats, SteppingParams};
use crate::cohesive::CohesiveLaw;
use crate::error::InputError;

/// A forward model of a specimen, set up once per geometry and run with any cohesive law.
/// Implementations are deterministic: the same law and stepping give the same curve.
pub trait SpecimenModel: Send + Sync {
    /// The load–displacement curve for `law` under `stepping`, covering the stepping's range
    /// or failing with an error (never a short curve).
    ///
    /// # Errors
    /// [`RunError`]; Newton failures carry the converged part of the curve.
    fn run(&self, law: &dyn CohesiveLaw, stepping: &SteppingParams) -> Result<Curve, RunError>;

    /// Sizes and timings of the setup.
    fn setup_stats(&self) -> SetupStats;

    /// Finest separation-node spacing on the crack path [mm].
    fn node_spacing_mm(&self) -> f64;

    /// A hash of everything the curve depends on besides the law and the stepping (the
    /// model kind, its discretization, materials and geometry): two models with equal
    /// fingerprints give the same curves. Stable within a process (a run-cache key part).
    fn fingerprint(&self) -> u64;
}

/// Hash of a slice of floats by their bit patterns.
pub(crate) fn hash_floats(hasher: &mut DefaultHasher, values: impl IntoIterator<Item = f64>) {
    for v in values {
        v.to_bits().hash(hasher);
    }
}

/// Runs the load–displacement curve of `model` for the cohesive `law` under `params`.
///
/// # Errors
/// [`RunError`]: bad stepping input, a singular interface system, Newton failures (with the
/// partial curve), the trust checks of [`Curve::check_trustworthy`].
///
/// # References
/// Eqs. A.29 and A.32 (cohesive term), A.10–A.15 (law); the condensation is described in
/// the module doc of `solver`.
pub fn run(model: &CondensedModel, law: &dyn CohesiveLaw, params: &SteppingParams) -> Result<Curve, RunError> {
    params.validate()?;
    let t0 = std::time::Instant::now();
    let mut system = InterfaceSystem::new(model, law, params.tolerance, params.max_iterations, params.t_stress)?;
    let seconds_parameter_setup = t0.elapsed().as_secs_f64();
    let lambda_max = match params.max_arm_displacement_mm {
        Some(d) => {
            d / model
                .arms
                .iter()
                .map(|a| a.displacement_per_lambda.abs())
                .fold(0.0, f64::max)
        }
        None => params.max_opening_mm / model.opening_per_lambda,
    };
    if !(lambda_max.is_finite() && lambda_max > 0.0) {
        return Err(InputError::Requirement {
            field: "loading",
            requirement:
                "a final opening reached by a positive load parameter (give max_arm_displacement_mm when δ₁ + δ₂ does not grow)",
            value: format!("{lambda_max}"),
        }
        .into());
    }
    // separation control: a tenth of the mode I softening range by default
    let [v0, vf] = [law.onset_opening()[0], law.failure_opening()[0]];
    let schedule = Schedule {
        lambda_max,
        separation_step: Some(params.control_step_mm.unwrap_or(0.1 * (vf - v0))),
        a0: model.line.nodes[0],
        node_spacing_mm: model.node_spacing_mm(),
    };
    let mut curve = run_steps(&mut system, params, schedule)?;
    curve.stats.seconds_parameter_setup = seconds_parameter_setup;
    Ok(curve)
}

impl SpecimenModel for CondensedModel {
    fn run(&self, law: &dyn CohesiveLaw, stepping: &SteppingParams) -> Result<Curve, RunError> {
        run(self, law, stepping)
    }

    fn setup_stats(&self) -> SetupStats {
        self.stats()
    }

    fn node_spacing_mm(&self) -> f64 {
        CondensedModel::node_spacing_mm(self)
    }

    fn fingerprint(&self) -> u64 {
        self.fingerprint
    }
}

impl SpecimenModel for BeamModel {
    fn run(&self, law: &dyn CohesiveLaw, stepping: &SteppingParams) -> Result<Curve, RunError> {
        BeamModel::run(self, law, stepping)
    }

    fn setup_stats(&self) -> SetupStats {
        SetupStats {
            n_interface: self.n_nodes(),
            n_dofs: 2 * self.n_nodes(),
            ..SetupStats::default()
        }
    }

    fn node_spacing_mm(&self) -> f64 {
        BeamModel::node_spacing_mm(self)
    }

    fn fingerprint(&self) -> u64 {
        BeamModel::fingerprint(self)
    }
}
