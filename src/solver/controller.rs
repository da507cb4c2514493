//! The step controller shared by every specimen model: displacement control with step
//! cutting, or separation control (path following) once the interface is damaged.
//!
//! ```text
//! nominal step Δλ = λ_max / steps;  separation step Δs (path following)
//! converged in ≤ 6 iterations → Δλ, Δs ← min(1.5 ×, nominal)
//!   (Δs under `SeparationLimit::LoadStep`: ← Δs · min(1.5, q(Δλ_nominal / |Δλ|))
//!    after every accepted step, at most one softening range, so that a step moves λ by
//!    about the nominal step; a separation step with |Δλ| > 2 Δλ_nominal is retried with
//!    Δs · q(Δλ_nominal / |Δλ|) and counts as a cut; q(x) = 2^(⌊4 log₂ x⌋/4) keeps the
//!    step sequence fixed under small changes of the law, see `power_of_two_below`)
//! not converged               → Δλ, Δs ← ½ ×; more than max_cutbacks cuts in a row → error
//! more than 50 × steps steps  → error (a path that never completes)
//! ```
//! Both errors carry the converged part of the curve. A finished curve must pass
//! [`Curve::check_trustworthy`] (process-zone resolution, energy balance); a curve that
//! already violates the energy balance when Newton fails reports that, the deeper failure.
use std::time::Instant;

use super::{Curve, CurvePoint, ProcessZone, RunError, SteppingParams};

/// What a step prescribes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Increment {
    /// The load parameter λ to reach.
    Load(f64),
    /// Separation control: the increment of the largest separation component of the most
    /// separated unfailed point \[mm\]; λ is an unknown.
    Separation(f64),
}

/// A failed Newton solve: its last residual and the load parameter it was trying.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct NotConverged {
    /// The last residual norm (NaN for a non-finite one).
    pub(crate) residual: f64,
    /// λ of the attempt.
    pub(crate) lambda: f64,
}

/// One specimen model's nonlinear state, as the controller drives it.
pub(crate) trait Stepper {
    /// λ of the last accepted state.
    fn lambda(&self) -> f64;
    /// λ of the last solved trial state.
    fn trial_lambda(&self) -> f64;
    /// Load-line opening δ₁ + δ₂ at `lambda` \[mm\].
    fn opening_at(&self, lambda: f64) -> f64;
    /// Whether a separation can be controlled now (some point is damaged but not failed).
    fn can_control_separation(&self) -> bool;
    /// Solves the trial state of `increment` from the accepted one.
    fn solve(&mut self, increment: Increment) -> Result<usize, NotConverged>;
    /// Accepts the trial state: commits the history and returns its curve point
    /// (`previous`: the last accepted point, for the external work).
    fn accept(&mut self, iterations: usize, previous: &CurvePoint) -> Result<CurvePoint, RunError>;
    /// The softening zone (0 < d < 1) of the accepted state.
    fn softening_zone(&self) -> ProcessZone;
    /// Unknowns the last Newton solve iterated on.
    fn active_unknowns(&self) -> usize;
    /// Points failed so far.
    fn failed_points(&self) -> usize;
}

/// The load path of a run.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Schedule {
    /// λ at the end of the run.
    pub(crate) lambda_max: f64,
    /// Nominal separation increment under path following \[mm\] (None: displacement control only).
    pub(crate) separation_step: Option<f64>,
    /// What bounds the separation increment.
    pub(crate) separation_limit: SeparationLimit,
    /// Initial crack length \[mm\].
    pub(crate) a0: f64,
    /// Finest separation-node spacing on the crack path \[mm\] (process-zone check).
    pub(crate) node_spacing_mm: f64,
}

/// Under [`SeparationLimit::LoadStep`], the largest separation step in nominal ones: ten
/// tenths, one softening range, so that a controlled point passes its softening in one step
/// at most (larger steps skip the load drop of a snap-back and break the energy balance).
const LOAD_STEP_SEPARATION_CAP: f64 = 10.0;

/// The largest power of 2^¼ ≤ `x` (x > 0): the factors by which [`SeparationLimit::LoadStep`]
/// scales the separation step. Scaling by the ratio itself would make the step sizes, and so
/// the curve's sampling, continuous functions of the law parameters, which the direct
/// sensitivities (`solver::sensitivity`, exact for a fixed sequence of steps) would miss;
/// quantized factors keep the sequence fixed under small parameter changes, and quarter
/// powers keep each step within 19 % of the ratio's.
fn power_of_two_below(x: f64) -> f64 {
    2f64.powf((4.0 * x.log2()).floor() / 4.0)
}

/// Whether a solved `increment` moved λ by `d_lambda`, more than twice the `nominal` step
/// that [`SeparationLimit::LoadStep`] allows.
fn too_far(limit: SeparationLimit, increment: Increment, d_lambda: f64, nominal: f64) -> bool {
    limit == SeparationLimit::LoadStep
        && matches!(increment, Increment::Separation(_))
        && d_lambda.abs() > 2.0 * nominal
}

/// What bounds the separation increment Δs of path following.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum SeparationLimit {
    /// Δs ≤ the nominal separation step (a tenth of the softening range by default): every
    /// softening point is resolved in time (the SSPH model).
    Nominal,
    /// Δs grows while the load parameter moves less than its nominal step per step, and
    /// shrinks when it moves more: the resolution of the load path the config asks for,
    /// with separation control only to pass snap-backs (the beam model, whose nodes fail
    /// by the hundred during propagation).
    LoadStep,
}

/// Steps `stepper` from the unloaded state to `schedule.lambda_max` under `params`.
///
/// # Errors
/// [`RunError::NoConvergence`] and [`RunError::PathNotCompleted`] with the partial curve,
/// the checks of [`Curve::check_trustworthy`], and the stepper's own errors.
pub(crate) fn run_steps(
    stepper: &mut dyn Stepper,
    params: &SteppingParams,
    schedule: Schedule,
) -> Result<Curve, RunError> {
    let t0 = Instant::now();
    let nominal = schedule.lambda_max / params.steps as f64;
    let separation_nominal = schedule.separation_step.filter(|_| params.path_following);
    let mut curve = Curve::default();
    curve.points.push(CurvePoint::unloaded(schedule.a0));
    let (mut step, mut separation_step, mut cuts_in_row) = (nominal, separation_nominal.unwrap_or(0.0), 0);
    while stepper.lambda() < schedule.lambda_max * (1.0 - 1e-12) {
        if curve.stats.steps >= params.step_budget() {
            return Err(RunError::PathNotCompleted {
                steps: curve.stats.steps,
                opening_mm: stepper.opening_at(stepper.lambda()),
                partial: Box::new(curve),
            });
        }
        let increment = if separation_nominal.is_some() && stepper.can_control_separation() {
            Increment::Separation(separation_step)
        } else {
            Increment::Load((stepper.lambda() + step).min(schedule.lambda_max))
        };
        let lambda_before = stepper.lambda();
        match stepper.solve(increment) {
            Ok(_)
                if too_far(
                    schedule.separation_limit,
                    increment,
                    stepper.trial_lambda() - lambda_before,
                    nominal,
                ) =>
            {
                // a separation step that moved λ by more than twice the nominal step: not
                // accepted, retried with the separation step that would move it by one
                curve.stats.cutbacks += 1;
                cuts_in_row += 1;
                separation_step *= power_of_two_below(nominal / (stepper.trial_lambda() - lambda_before).abs());
            }
            Ok(iterations) => {
                let previous = *curve.points.last().expect("starts with the unloaded state");
                let mut point = stepper.accept(iterations, &previous)?;
                point.path_controlled = matches!(increment, Increment::Separation(_));
                let stats = &mut curve.stats;
                stats.steps += 1;
                stats.newton_iterations += iterations;
                stats.max_active = stats.max_active.max(stepper.active_unknowns());
                if point.crack_length_mm > schedule.a0 {
                    stats.process_zone = stats.process_zone.longer(stepper.softening_zone());
                }
                let d_lambda = (stepper.lambda() - lambda_before).abs();
                curve.points.push(point);
                cuts_in_row = 0;
                let grow = if iterations <= 6 { 1.5 } else { 1.0 };
                step = (step * grow).min(nominal);
                separation_step = match schedule.separation_limit {
                    SeparationLimit::Nominal => (separation_step * grow).min(separation_nominal.unwrap_or(0.0)),
                    SeparationLimit::LoadStep => {
                        let load_limit = if point.path_controlled && d_lambda > 0.0 {
                            power_of_two_below(nominal / d_lambda)
                        } else {
                            grow
                        };
                        (separation_step * grow.min(load_limit))
                            .min(LOAD_STEP_SEPARATION_CAP * separation_nominal.unwrap_or(0.0))
                    }
                };
            }
            Err(failure) => {
                curve.stats.cutbacks += 1;
                cuts_in_row += 1;
                if cuts_in_row > params.max_cutbacks {
                    curve.check_energy(params.max_energy_error)?;
                    return Err(RunError::NoConvergence {
                        step: curve.stats.steps + 1,
                        opening_mm: stepper.opening_at(failure.lambda),
                        cutbacks: cuts_in_row - 1,
                        residual: failure.residual,
                        partial: Box::new(curve),
                    });
                }
                step *= 0.5;
                separation_step *= 0.5;
            }
        }
    }
    curve.stats.failed_points = stepper.failed_points();
    curve.stats.seconds_stepping = t0.elapsed().as_secs_f64();
    curve.check_trustworthy(params, schedule.node_spacing_mm)?;
    Ok(curve)
}
