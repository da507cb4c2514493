//! Load-stepping controls of a forward run, shared by every specimen model.
use serde::{Deserialize, Serialize};

use crate::error::InputError;

/// Load-stepping controls.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteppingParams {
    /// Final load-line opening δ₁ + δ₂ \[mm\]. Requirement: > 0.
    pub max_opening_mm: f64,
    /// Final load-line displacement of the driven arm \[mm\] instead of the opening: the arm
    /// that moves most, δ₁ for |R| ≥ 1, δ₂ for |R| < 1 (needed for pure mode II, R = −1,
    /// whose opening stays zero). Requirement: > 0.
    #[serde(default, alias = "max_delta1_mm")]
    pub max_arm_displacement_mm: Option<f64>,
    /// Nominal number of equal steps (also the largest step). Requirement: 2 ≤ steps ≤ 100000.
    pub steps: usize,
    /// Relative Newton tolerance on the interface residual. Requirement: 1e-14 ≤ tol ≤ 1e-4.
    #[serde(default = "SteppingParams::default_tolerance")]
    pub tolerance: f64,
    /// Newton iterations before a step is cut. Requirement: 3 ≤ n ≤ 200.
    #[serde(default = "SteppingParams::default_iterations")]
    pub max_iterations: usize,
    /// Consecutive halvings of a step before the run stops. Requirement: ≤ 40.
    #[serde(default = "SteppingParams::default_cutbacks")]
    pub max_cutbacks: usize,
    /// Reconstruct the bulk at every step for the T-stress (costs one dense product per step).
    #[serde(default)]
    pub t_stress: bool,
    /// Path following: once the interface is damaged, control the largest separation
    /// component (opening or sliding) of the most separated unfailed point instead of the
    /// load-line displacement, so that a snap-back is traced.
    #[serde(default)]
    pub path_following: bool,
    /// Increment of the controlled separation \[mm\] (default (v_f − v₀)/10 of mode I).
    #[serde(default)]
    pub control_step_mm: Option<f64>,
    /// Fewest separation nodes the developed process zone must span once the crack grows;
    /// a run with fewer stops with [`RunError::UnresolvedProcessZone`](super::RunError::UnresolvedProcessZone) naming the spacing
    /// to use (see docs/stress.md for how the peak error grows below it).
    /// 0 switches the check off. Requirement: ≤ 1000.
    #[serde(default = "SteppingParams::default_process_zone_nodes")]
    pub min_process_zone_nodes: usize,
    /// Largest energy-balance error |W − ½ΣFδ − D|/W accepted along the curve; a run above
    /// it stops with [`RunError::EnergyBalance`](super::RunError::EnergyBalance) (a curve that does not conserve energy is
    /// not trusted). Requirement: 0 < e ≤ 1 (1: no check).
    #[serde(default = "SteppingParams::default_energy_tolerance")]
    pub max_energy_error: f64,
}

impl SteppingParams {
    fn default_tolerance() -> f64 {
        1e-9
    }
    fn default_iterations() -> usize {
        30
    }
    fn default_cutbacks() -> usize {
        16
    }
    fn default_process_zone_nodes() -> usize {
        PROCESS_ZONE_NODES
    }
    fn default_energy_tolerance() -> f64 {
        ENERGY_TOLERANCE
    }

    /// Controls with default tolerances.
    pub fn new(max_opening_mm: f64, steps: usize) -> Self {
        Self {
            max_opening_mm,
            max_arm_displacement_mm: None,
            steps,
            tolerance: Self::default_tolerance(),
            max_iterations: Self::default_iterations(),
            max_cutbacks: Self::default_cutbacks(),
            t_stress: false,
            path_following: false,
            control_step_mm: None,
            min_process_zone_nodes: PROCESS_ZONE_NODES,
            max_energy_error: ENERGY_TOLERANCE,
        }
    }

    /// Most steps (cut ones included) a run may take before it stops: 50 × `steps`.
    pub fn step_budget(&self) -> usize {
        50 * self.steps
    }

    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), InputError> {
        InputError::require(
            self.max_opening_mm.is_finite() && self.max_opening_mm > 0.0,
            "max_opening_mm",
            "> 0",
            self.max_opening_mm,
        )?;
        InputError::require(
            (2..=100_000).contains(&self.steps),
            "steps",
            "2 ≤ steps ≤ 100000",
            self.steps,
        )?;
        InputError::require(
            (1e-14..=1e-4).contains(&self.tolerance),
            "tolerance",
            "1e-14 ≤ tol ≤ 1e-4",
            self.tolerance,
        )?;
        InputError::require(
            (3..=200).contains(&self.max_iterations),
            "max_iterations",
            "3 ≤ n ≤ 200",
            self.max_iterations,
        )?;
        InputError::require(self.max_cutbacks <= 40, "max_cutbacks", "≤ 40", self.max_cutbacks)?;
        if let Some(d) = self.max_arm_displacement_mm {
            InputError::require(d.is_finite() && d > 0.0, "max_arm_displacement_mm", "> 0", d)?;
        }
        if let Some(c) = self.control_step_mm {
            InputError::require(c.is_finite() && c > 0.0, "control_step_mm", "> 0", c)?;
        }
        InputError::require(
            self.max_energy_error > 0.0 && self.max_energy_error <= 1.0,
            "max_energy_error",
            "0 < e ≤ 1 (1: no check)",
            self.max_energy_error,
        )?;
        InputError::require(
            self.min_process_zone_nodes <= 1000,
            "min_process_zone_nodes",
            "≤ 1000 (0: no check)",
            self.min_process_zone_nodes,
        )?;
        Ok(())
    }
}

/// Default of [`SteppingParams::min_process_zone_nodes`].
pub const PROCESS_ZONE_NODES: usize = 5;

/// Default of [`SteppingParams::max_energy_error`]: twice the largest error of the shipped
/// cases and ladder levels (0.99 % on the coarsest ladder level).
pub const ENERGY_TOLERANCE: f64 = 0.02;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{check_requirements, Breakage};

    /// Every requirement of [`SteppingParams::validate`], one at a time on valid controls.
    #[test]
    fn every_requirement_names_its_field() {
        let base = SteppingParams::new(3.0, 150);
        let cases: [Breakage<SteppingParams>; 11] = [
            ("max_opening_mm", "> 0", |p| p.max_opening_mm = 0.0),
            ("max_opening_mm", "> 0", |p| p.max_opening_mm = f64::NAN),
            ("steps", "2 ≤ steps ≤ 100000", |p| p.steps = 1),
            ("steps", "2 ≤ steps ≤ 100000", |p| p.steps = 100_001),
            ("tolerance", "1e-14 ≤ tol ≤ 1e-4", |p| p.tolerance = 1e-3),
            ("max_iterations", "3 ≤ n ≤ 200", |p| p.max_iterations = 2),
            ("max_cutbacks", "≤ 40", |p| p.max_cutbacks = 41),
            ("max_arm_displacement_mm", "> 0", |p| {
                p.max_arm_displacement_mm = Some(-1.0)
            }),
            ("control_step_mm", "> 0", |p| p.control_step_mm = Some(0.0)),
            ("max_energy_error", "0 < e ≤ 1", |p| p.max_energy_error = 0.0),
            ("min_process_zone_nodes", "≤ 1000", |p| {
                p.min_process_zone_nodes = 1001
            }),
        ];
        check_requirements(&base, &cases, SteppingParams::validate);
    }
}
