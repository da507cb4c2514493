//! Run time against error of the identification: the whole fit (or λ sweep) of §5.1 at
//! each level of a discretization ladder. The error of a level is that of its identified
//! parameters against the fit on the finest graded level, per λ:
//! max(|τ − τ*|/τ*, |K₀ − K₀*|/K₀*), and its objective at the optimum.
use std::time::Instant;

use serde::Serialize;

use super::{Family, Level};
use crate::doe::{fit, sweep, FitOptions, ModeIForward, RunCache, Target, TargetCurve};
use crate::error::{BulkError, InputError};
use crate::par::Par;
use crate::specimen::DcbConfig;

/// The optimum of one λ at one level.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct LevelOptimum {
    /// λ of Eq. 5.2.
    pub lambda: f64,
    /// τ_cr \[MPa\].
    pub tau_cr_mpa: f64,
    /// K₀ \[N/mm³\].
    pub k0_n_per_mm3: f64,
    /// Y at the optimum.
    pub y: f64,
    /// E_f at the optimum.
    pub e_f: f64,
    /// Relative τ_cr difference against the reference level's optimum at this λ.
    pub tau_error: f64,
    /// Relative K₀ difference against the reference level's optimum at this λ.
    pub k0_error: f64,
}

/// One level's identification.
#[derive(Clone, Debug, Serialize)]
pub struct IdentificationRun {
    /// The level.
    pub level: Level,
    /// Particles (SSPH) or nodes (beam).
    pub size: usize,
    /// Model setup (assembly, factorization, condensation) \[s\].
    pub seconds_setup: f64,
    /// The fits (designs, refinement) \[s\].
    pub seconds_fit: f64,
    /// Forward runs computed.
    pub forward_runs: usize,
    /// Per λ.
    pub optima: Vec<LevelOptimum>,
}

impl IdentificationRun {
    /// Setup plus fits \[s\].
    pub fn seconds_total(&self) -> f64 {
        self.seconds_setup + self.seconds_fit
    }

    /// The largest relative parameter difference over λ (τ_cr and K₀).
    pub fn parameter_error(&self) -> f64 {
        self.optima
            .iter()
            .map(|o| o.tau_error.abs().max(o.k0_error.abs()))
            .fold(0.0, f64::max)
    }

    /// The largest relative τ_cr difference over λ.
    pub fn tau_error(&self) -> f64 {
        self.optima.iter().map(|o| o.tau_error.abs()).fold(0.0, f64::max)
    }
}

/// Error of an identification ladder: which level failed and why.
#[derive(Debug, thiserror::Error)]
#[error("level {level}: {source}")]
pub struct IdentificationError {
    /// The level's label.
    pub level: String,
    /// The cause: the model's build (a bulk error wraps the config's input errors) or the fit.
    pub source: BulkError,
}

/// Fits `exp` at every λ of `lambdas` on each level of `ladder` (the config covering the
/// experiment's range); `done` is called after each level.
///
/// # Errors
/// [`IdentificationError`] naming the level whose build or fit failed.
pub fn run_identification_ladder(
    base: &DcbConfig,
    ladder: &[Level],
    exp: &TargetCurve,
    lambdas: &[f64],
    opts: &FitOptions,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<IdentificationRun>, IdentificationError> {
    let mut runs = Vec::with_capacity(ladder.len());
    for level in ladder {
        let fail = |source: BulkError| IdentificationError {
            level: level.label(),
            source,
        };
        let cfg = level.apply(base).covering(exp.range()[1]);
        let t0 = Instant::now();
        let model = match level.family {
            Family::Beam => ModeIForward::beam(&cfg).map_err(|e| fail(e.into()))?,
            _ => ModeIForward::ssph(&cfg, Par::default()).map_err(fail)?,
        };
        // size: beam nodes, or SSPH particles
        let setup = model.model().setup_stats();
        let size = if level.family == Family::Beam {
            setup.n_interface
        } else {
            setup.n_particles
        };
        let seconds_setup = t0.elapsed().as_secs_f64();
        let cache = RunCache::default();
        let t1 = Instant::now();
        // one λ: a plain fit, whose design points run in parallel
        let targets = [Target { model: &model, exp }];
        let results = match lambdas {
            [lambda] => fit(&targets, *lambda, opts, &cache, &|| {}).map(|r| vec![r]),
            _ => sweep(&targets, lambdas, opts, &cache, &|| {}),
        }
        .map_err(|e| fail(InputError::from(e).into()))?;
        let seconds_fit = t1.elapsed().as_secs_f64();
        runs.push(IdentificationRun {
            level: *level,
            size,
            seconds_setup,
            seconds_fit,
            forward_runs: cache.forward_runs(),
            optima: results
                .iter()
                .map(|r| LevelOptimum {
                    lambda: r.lambda,
                    // the ladder fits the paper's two factors
                    tau_cr_mpa: r.refined.params.get(crate::doe::TAU_I).unwrap_or(f64::NAN),
                    k0_n_per_mm3: r.refined.params.get(crate::doe::K0_I).unwrap_or(f64::NAN),
                    y: r.refined.y,
                    e_f: r.refined.e_f,
                    tau_error: f64::NAN,
                    k0_error: f64::NAN,
                })
                .collect(),
        });
        done();
    }
    Ok(runs)
}

/// Sets the parameter errors of `runs` against the optima of `reference` (same λ order).
///
/// # Errors
/// [`InputError`] when the λ lists differ.
pub fn relate_identification(runs: &mut [IdentificationRun], reference: &[LevelOptimum]) -> Result<(), InputError> {
    for r in runs {
        InputError::require(
            r.optima.len() == reference.len() && r.optima.iter().zip(reference).all(|(a, b)| a.lambda == b.lambda),
            "identification ladder",
            "the same λ values on every level",
            r.optima.len(),
        )?;
        for (o, star) in r.optima.iter_mut().zip(reference) {
            o.tau_error = o.tau_cr_mpa / star.tau_cr_mpa - 1.0;
            o.k0_error = o.k0_n_per_mm3 / star.k0_n_per_mm3 - 1.0;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::standard_ladder;

    fn run(level: Level, optima: &[(f64, f64, f64)]) -> IdentificationRun {
        IdentificationRun {
            level,
            size: 1,
            seconds_setup: 1.0,
            seconds_fit: 2.0,
            forward_runs: 10,
            optima: optima
                .iter()
                .map(|&(lambda, tau, k0)| LevelOptimum {
                    lambda,
                    tau_cr_mpa: tau,
                    k0_n_per_mm3: k0,
                    y: 0.0,
                    e_f: 0.0,
                    tau_error: f64::NAN,
                    k0_error: f64::NAN,
                })
                .collect(),
        }
    }

    #[test]
    fn parameter_errors_are_relative_to_the_reference_optimum_of_the_same_lambda() {
        let l = standard_ladder()[0];
        let reference = run(l, &[(0.0, 10.0, 2000.0), (1.0, 12.0, 3000.0)]);
        let mut runs = vec![run(l, &[(0.0, 11.0, 1900.0), (1.0, 12.0, 3300.0)])];
        relate_identification(&mut runs, &reference.optima).unwrap();
        let o = &runs[0].optima;
        assert!((o[0].tau_error - 0.1).abs() < 1e-12 && (o[0].k0_error + 0.05).abs() < 1e-12);
        assert!((o[1].k0_error - 0.1).abs() < 1e-12);
        assert!((runs[0].parameter_error() - 0.1).abs() < 1e-12);
        assert!((runs[0].tau_error() - 0.1).abs() < 1e-12);
        assert_eq!(runs[0].seconds_total(), 3.0);
        let mut other = vec![run(l, &[(0.5, 11.0, 1900.0), (1.0, 12.0, 3300.0)])];
        assert!(relate_identification(&mut other, &reference.optima).is_err());
    }
}
