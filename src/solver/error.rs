//! Failure of a forward run.
use super::Curve;
use crate::error::{BulkError, InputError};

/// Failure of a forward run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// Bad input.
    #[error(transparent)]
    Input(#[from] InputError),
    /// Bulk or basis failure.
    #[error(transparent)]
    Bulk(#[from] BulkError),
    /// Newton failed even after the allowed step cuts.
    #[error(
        "Newton did not converge at opening {opening_mm:.6} mm (step {step}) after {cutbacks} step cuts \
         (residual {residual:.3e}); use more steps or a finer cohesive spacing, loading.path_following = true if \
         the load drops suddenly, and a regular particle grid with support_factor ≤ 3.5 (docs/stress.md); a law \
         with a very short softening range (a strong tip part of a trilinear law) can turn the path back where \
         no separation control passes: lower its strength, or run the beam model (--model beam, \
         docs/composites.md)"
    )]
    NoConvergence {
        /// Step index.
        step: usize,
        /// Opening of the failed attempt \[mm\].
        opening_mm: f64,
        /// Cuts made.
        cutbacks: usize,
        /// Last residual.
        residual: f64,
        /// The converged steps up to the failure (what a user sees of how far it got).
        partial: Box<Curve>,
    },
    /// The stepping (path following, or displacement control cut again and again) did not
    /// reach the final opening within the step budget.
    #[error(
        "load stepping stopped after {steps} steps (50 × loading.steps) at opening {opening_mm:.6} mm without \
         reaching the final opening: the steps were cut again and again; use a finer cohesive spacing or more \
         load steps, and with path following raise control_step_mm or lower max_opening_mm"
    )]
    PathNotCompleted {
        /// Steps taken.
        steps: usize,
        /// Opening reached \[mm\].
        opening_mm: f64,
        /// The converged steps up to the stop.
        partial: Box<Curve>,
    },
    /// The developed process zone spans too few separation nodes for the softening to be
    /// resolved (the curve would be wrong without a sign of it).
    #[error(
        "process zone {length_mm:.3} mm holds {nodes} separation nodes (spacing {spacing_mm:.3} mm), at least \
         {required} are needed: use a node spacing ≤ {suggested_mm:.3} mm over the crack path \
         (discretization.cohesive_nodes, or crack_path_dx ≤ {crack_path_dx:.3} mm; beam model: discretization.cohesive)",
        crack_path_dx = 4.0 * suggested_mm
    )]
    UnresolvedProcessZone {
        /// Length of the softening zone \[mm\].
        length_mm: f64,
        /// Nodes it spans.
        nodes: usize,
        /// Nodes required.
        required: usize,
        /// The current node spacing on the crack path \[mm\].
        spacing_mm: f64,
        /// A spacing that would give `required` nodes \[mm\].
        suggested_mm: f64,
    },
    /// The curve does not conserve energy within the tolerance.
    #[error(
        "the energy balance W = ½ΣFδ + D is off by {percent:.2} % (tolerance {tolerance_percent:.2} %): the curve \
         is not trustworthy; use more load steps (loading.steps), a regular graded particle grid (no jitter) \
         with support_factor ≤ 3.5, or finer particles",
        percent = 100.0 * error,
        tolerance_percent = 100.0 * tolerance
    )]
    EnergyBalance {
        /// The largest relative error along the curve.
        error: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// The interface system A = I + S diag(K₀) Ψ of a parameter set is singular.
    #[error("the interface system I + S diag(K0) Ψ is singular for these cohesive parameters (K0 too large for the discretization?)")]
    SingularInterface,
    /// Removing the stiffness of failed points left the interface system singular.
    #[error("removing the stiffness of the failed point at x₁ = {x_mm:.4} mm makes the system singular (nothing holds the body)")]
    Singular {
        /// Position of the point \[mm\].
        x_mm: f64,
    },
}

impl RunError {
    /// The converged part of the curve when the stepping stopped early (Newton failure,
    /// step budget spent), None for the other failures.
    pub fn partial_curve(&self) -> Option<&Curve> {
        match self {
            RunError::NoConvergence { partial, .. } | RunError::PathNotCompleted { partial, .. } => Some(partial),
            _ => None,
        }
    }
}
