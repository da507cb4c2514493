//! The seam between a specimen's forward model and everything above the solver.
//!
//! ```text
//! set up once per geometry (assembly, factorization, condensation …)  →  impl SpecimenModel
//! run(law, stepping) → Curve            as often as the identification needs
//! fingerprint()                         identity of model kind + discretization (cache keys)
//! ```
use std::hash::{DefaultHasher, Hash};

use super::controller::{run_steps, Schedule, SeparationLimit};
use super::interface::InterfaceSystem;
use super::sensitivity::SensitivityTrack;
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
    fn run(&self, law: &dyn CohesiveLaw, stepping: &SteppingParams) -> Result<Curve, RunError> {
        self.run_with_sensitivities(law, stepping, &[])
    }

    /// [`Self::run`] with the direct sensitivities of the curve to the law parameters
    /// `parameters` (indices into [`CohesiveLaw::parameters`]) in [`Curve::sensitivity`]
    /// (`solver::sensitivity`); none asked for, none computed. The curve itself is the
    /// same as [`Self::run`]'s.
    ///
    /// # Errors
    /// As [`Self::run`]; an index past the law's parameters is an input error.
    fn run_with_sensitivities(
        &self,
        law: &dyn CohesiveLaw,
        stepping: &SteppingParams,
        parameters: &[usize],
    ) -> Result<Curve, RunError>;

    /// Sizes and timings of the setup.
    fn setup_stats(&self) -> SetupStats;

    /// Finest separation-node spacing on the crack path \[mm\].
    fn node_spacing_mm(&self) -> f64;

    /// A hash of everything the curve depends on besides the law and the stepping (the
    /// model kind, its discretization, materials and geometry): two models with equal
    /// fingerprints give the same curves. Stable within a process (a run-cache key part).
    fn fingerprint(&self) -> u64;

    /// The undamaged load-line compliance C = δ/F \[mm/N\] with the initial stiffness of
    /// `law`: a two-step run to half the law's mode I onset opening v₀, so that no point of
    /// the cohesive line leaves the linear branch (every separation is below the load-line
    /// opening in an opening test). The model is linear there, so any such opening gives
    /// the same C: the compliance that a record's initial linear part is matched against.
    ///
    /// # Errors
    /// The run's [`RunError`]; [`InputError::Requirement`] when the run damaged the
    /// interface or gave no positive load (a test that does not open the interface).
    fn elastic_compliance(&self, law: &dyn CohesiveLaw) -> Result<f64, RunError> {
        let opening = 0.5 * law.onset_opening()[0];
        let stepping = SteppingParams {
            // an elastic run has no process zone to resolve
            min_process_zone_nodes: 0,
            ..SteppingParams::new(opening, 2)
        };
        let curve = self.run(law, &stepping)?;
        let last = curve
            .points
            .last()
            .copied()
            .filter(|p| p.load_n > 0.0 && p.dissipated_nmm == 0.0);
        let last = last.ok_or_else(|| InputError::Requirement {
            field: "elastic run",
            requirement: "a positive load with an undamaged interface at half the onset opening",
            value: format!(
                "{:?}",
                curve.points.last().map(|p| (p.opening_mm, p.load_n, p.dissipated_nmm))
            ),
        })?;
        Ok(last.opening_mm / last.load_n)
    }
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
    run_with_sensitivities(model, law, params, &[])
}

/// [`run`] with the direct sensitivities to the law parameters `parameters`
/// ([`SpecimenModel::run_with_sensitivities`]).
///
/// # Errors
/// As [`run`]; an index past the law's parameters.
pub fn run_with_sensitivities(
    model: &CondensedModel,
    law: &dyn CohesiveLaw,
    params: &SteppingParams,
    parameters: &[usize],
) -> Result<Curve, RunError> {
    params.validate()?;
    check_parameters(law, parameters)?;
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
    // separation control: a tenth of the mode I softening range (of the shortest part) by default
    let schedule = Schedule {
        lambda_max,
        separation_step: Some(params.control_step_mm.unwrap_or(0.1 * law.softening_range())),
        separation_limit: SeparationLimit::Nominal,
        a0: model.line.nodes[0],
        node_spacing_mm: model.node_spacing_mm(),
    };
    if !parameters.is_empty() {
        let unknowns = model.g1.len();
        system.sensitivity = Some(SensitivityTrack::new(
            law,
            parameters,
            model.ops.sub.len(),
            unknowns,
            lambda_max,
        ));
    }
    let mut curve = run_steps(&mut system, params, schedule)?;
    curve.stats.seconds_parameter_setup = seconds_parameter_setup;
    curve.sensitivity = system.sensitivity.take().map(SensitivityTrack::finish);
    Ok(curve)
}

/// Whether every index of `parameters` names a parameter of `law`.
///
/// # Errors
/// [`InputError::Requirement`] naming the law's parameters.
pub(super) fn check_parameters(law: &dyn CohesiveLaw, parameters: &[usize]) -> Result<(), InputError> {
    let names = law.parameter_names();
    InputError::require(
        parameters.iter().all(|&j| j < names.len()),
        "sensitivity parameters",
        "indices of the law's parameters",
        format!("{parameters:?} of {}", names.join(", ")),
    )
}

impl SpecimenModel for CondensedModel {
    fn run_with_sensitivities(
        &self,
        law: &dyn CohesiveLaw,
        stepping: &SteppingParams,
        parameters: &[usize],
    ) -> Result<Curve, RunError> {
        run_with_sensitivities(self, law, stepping, parameters)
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
    fn run_with_sensitivities(
        &self,
        law: &dyn CohesiveLaw,
        stepping: &SteppingParams,
        parameters: &[usize],
    ) -> Result<Curve, RunError> {
        BeamModel::run_with_sensitivities(self, law, stepping, parameters)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cohesive::{BilinearLaw, CohesiveParams};

    /// A nearly Euler–Bernoulli arm of a DCB on a Winkler foundation: the arm of `BeamModel`
    /// with G = 10⁴E, whose shear compliance relative to bending, 3EI/(κGA a²) =
    /// 0.3 (E/G)(h/a)², is 2e-6 for h/a = 1/4; nodes every `dx` from the load line to `length`.
    fn shear_rigid_arm(h: f64, e: f64, a0: f64, length: f64, dx: f64) -> BeamModel {
        let n = (length / dx).round() as usize;
        let x: Vec<f64> = (0..=n).map(|i| length * i as f64 / n as f64).collect();
        BeamModel::new(h, e, 1e4 * e, x, a0, 25.0).unwrap()
    }

    #[test]
    fn elastic_compliance_of_an_arm_on_a_winkler_foundation_is_kanninens() {
        // Kanninen's DCB: a cantilever of length a on a semi-infinite Winkler foundation of
        // stiffness k per unit length, λ⁴ = k/(4EI); the end deflection under P is
        //   w = P/(3EI) (a³ + 3a²/λ + 3a/λ² + 3/(2λ³)),
        // and the opening of the two arms is 2w. Per unit width, k = 2K₀ (the traction is
        // K₀ times the opening 2w). Linear elements have an O((λ·dx)²) error, 3e-5 here;
        // the foundation is 10/λ long, so its finite length is e^(−10)-close to semi-infinite.
        let (h, e, a0, b, k0): (f64, f64, f64, f64, f64) = (12.7, 70000.0, 50.0, 25.0, 2940.0);
        let ei = e * h.powi(3) / 12.0;
        let lambda = (2.0 * k0 / (4.0 * ei)).powf(0.25);
        let length = a0 + 10.0 / lambda;
        let dx = 0.05;
        let arm = shear_rigid_arm(h, e, a0, length, dx);
        let law = BilinearLaw::new(CohesiveParams::isotropic(k0, 11.6, 0.4663)).unwrap();
        let c = arm.elastic_compliance(&law).unwrap_or_else(|e| panic!("{e}"));
        let l = 1.0 / lambda;
        let exact = 2.0 / (3.0 * ei * b) * (a0.powi(3) + 3.0 * a0 * a0 * l + 3.0 * a0 * l * l + 1.5 * l.powi(3));
        let bound = 10.0 * (lambda * dx).powi(2) + 1e-5;
        assert!(
            (c / exact - 1.0).abs() < bound,
            "C {c:e} against {exact:e} (bound {bound:e})"
        );
    }

    #[test]
    fn elastic_compliance_does_not_depend_on_the_strength() {
        // the elastic branch is K₀ alone: τ_cr only moves the onset, so C is the same
        let arm = shear_rigid_arm(12.7, 70000.0, 50.0, 150.0, 0.5);
        let c = |tau: f64| {
            let law = BilinearLaw::new(CohesiveParams::isotropic(2940.0, tau, 0.4663)).unwrap();
            arm.elastic_compliance(&law).unwrap_or_else(|e| panic!("{e}"))
        };
        assert!((c(5.0) / c(20.0) - 1.0).abs() < 1e-12);
    }
}
