//! Run time against error: ladders of discretizations of a DCB case.
//!
//! Each level is built and run once with the case's own law (and optionally a second time
//! with another law on the same setup, the cost of one more design point). Errors are
//! relative to the ladder's finest level (its last) and, when given, to a reference curve.
pub mod identification;
pub mod stress;

use std::time::Instant;

use serde::Serialize;

use crate::cohesive::CohesiveLaw;
use crate::error::BulkError;
use crate::par::Par;
use crate::solver::{relative_load_misfit, Curve, RunError, RunStats, SetupStats, SpecimenModel};
use crate::specimen::DcbConfig;

/// The forward model and particle layout of a ladder.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Family {
    /// SSPH/MLPG with particles graded from the crack path to the coarse spacing.
    Graded,
    /// SSPH/MLPG with one spacing everywhere (adherend and cohesive line).
    Uniform,
    /// The Timoshenko beam on the cohesive foundation (nodes at the cohesive spacing over
    /// the crack path).
    Beam,
}

/// One level of a ladder: the spacings that matter for cost and accuracy \[mm\].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Level {
    /// The model and layout.
    pub family: Family,
    /// Coarse adherend spacing (dx, dy).
    pub adherend: [f64; 2],
    /// Adherend dx over the crack path.
    pub crack_path_dx: f64,
    /// Cohesive spacing dxc.
    pub cohesive: f64,
}

impl Level {
    /// `dx,dy,dx_path,dxc` for tables (the beam: `beam dxc`).
    pub fn label(&self) -> String {
        match self.family {
            Family::Beam => format!("beam {}", self.cohesive),
            _ => format!(
                "{},{},{},{}",
                self.adherend[0], self.adherend[1], self.crack_path_dx, self.cohesive
            ),
        }
    }

    /// Whether this level is `base`'s own discretization (the graded family applies only
    /// the spacings, so its level of `base`'s spacings is `base` itself).
    pub fn is_default_of(&self, base: &DcbConfig) -> bool {
        let d = &base.discretization;
        self.family == Family::Graded
            && self.adherend == d.adherend
            && self.crack_path_dx == d.crack_path_dx.unwrap_or(d.adherend[0])
            && self.cohesive == d.cohesive
    }

    /// `base` with this level's spacings.
    pub fn apply(&self, base: &DcbConfig) -> DcbConfig {
        let mut cfg = base.clone();
        let d = &mut cfg.discretization;
        d.adherend = self.adherend;
        d.crack_path_dx = Some(self.crack_path_dx);
        d.cohesive = self.cohesive;
        if self.family == Family::Uniform {
            d.cohesive_coarse = Some(self.cohesive);
            d.cohesive_nodes = Some(0.25 * self.adherend[0]);
        }
        cfg
    }
}

/// Levels of `family` from (dx, dy, dx_path, dxc) rows.
fn levels(family: Family, rows: &[[f64; 4]]) -> Vec<Level> {
    rows.iter()
        .map(|s| Level {
            family,
            adherend: [s[0], s[1]],
            crack_path_dx: s[2],
            cohesive: s[3],
        })
        .collect()
}

/// Uniform SSPH ladder, coarsest first: one spacing everywhere, dxc = dx/4 (the default's
/// ratio), over a factor 26 in particles (the scaling study).
pub fn uniform_ladder() -> Vec<Level> {
    levels(
        Family::Uniform,
        &[
            [4.0, 2.0, 4.0, 1.0],
            [2.0, 1.0, 2.0, 0.5],
            [1.5, 0.75, 1.5, 0.375],
            [1.0, 0.5, 1.0, 0.25],
            [0.75, 0.375, 0.75, 0.1875],
        ],
    )
}

/// Beam-model ladder over the cohesive (node) spacing, coarsest first.
pub fn beam_ladder() -> Vec<Level> {
    levels(
        Family::Beam,
        &[
            [4.0, 2.0, 4.0, 1.0],
            [4.0, 2.0, 4.0, 0.5],
            [4.0, 2.0, 4.0, 0.25],
            [4.0, 2.0, 4.0, 0.125],
            [4.0, 2.0, 4.0, 0.0625],
        ],
    )
}

/// The ladder of the paper specimen's benchmarks, coarsest first; the third is the default
/// of the shipped configs. Square particles (dx = dy, the crack path at the same dx) on every
/// level: a grid with dx/dy = 2 adds a positive anisotropy error of about +0.5 point to the
/// peak that refining at the same aspect ratio removes only slowly (docs/error_budget.md), so
/// a ladder refining at dx = dy converges from one side and its finest level is a fair
/// stand-in for the converged curve. The cohesive spacing stays at dx/4 or finer (at least
/// 4 traction points per particle spacing).
pub fn standard_ladder() -> Vec<Level> {
    levels(
        Family::Graded,
        &[
            [2.0, 2.0, 2.0, 0.5],
            [1.5, 1.5, 1.5, 0.25],
            [1.0, 1.0, 1.0, 0.25],
            [0.75, 0.75, 0.75, 0.125],
            [0.5, 0.5, 0.5, 0.125],
        ],
    )
}

/// The measurements of one level.
#[derive(Clone, Debug, Serialize)]
pub struct LadderRun {
    /// The level.
    pub level: Level,
    /// Sizes and setup phases.
    pub setup: SetupStats,
    /// Setup (assembly, factorization, condensation) \[s\].
    pub seconds_setup: f64,
    /// First run (parameter setup and stepping) \[s\].
    pub seconds_run: f64,
    /// A run with the second law on the same setup \[s\] (NaN without one).
    pub seconds_second_run: f64,
    /// Peak load of the top arm \[N\].
    pub peak_load_n: f64,
    /// Relative peak error against the finest level (of the ladder, or the one given to
    /// [`relate_to_finest`]).
    pub peak_error_vs_finest: f64,
    /// E_f (Eq. 5.2) against the same finest run.
    pub e_f_vs_finest: f64,
    /// Relative peak error against the reference (NaN without one).
    pub peak_error_vs_reference: f64,
    /// E_f (Eq. 5.2) against the reference (NaN without one).
    pub e_f_vs_reference: f64,
    /// Largest energy-balance error along the curve.
    pub energy_balance_error: f64,
    /// Whether the level is the case config's own discretization (the shipped default).
    pub is_config_default: bool,
    /// Solver statistics of the first run.
    pub stats: RunStats,
    /// The curve of the first run.
    #[serde(skip)]
    pub curve: Curve,
}

impl LadderRun {
    /// Setup plus first run \[s\]: the cost of one curve from scratch.
    pub fn seconds_total(&self) -> f64 {
        self.seconds_setup + self.seconds_run
    }

    /// The error the Pareto front is drawn in: |peak error| against the finest level.
    pub fn front_error(&self) -> f64 {
        self.peak_error_vs_finest.abs()
    }
}

/// The runs of `runs` (one case, every family) that are both faster and more accurate than
/// `run` ([`LadderRun::front_error`]): empty when `run` is on the time–error Pareto front.
/// The finest level itself (error 0 by definition) is not a competitor.
pub fn dominating<'a>(run: &LadderRun, runs: &[&'a LadderRun]) -> Vec<&'a LadderRun> {
    runs.iter()
        .copied()
        .filter(|r| r.peak_error_vs_finest != 0.0 && r.peak_error_vs_finest.is_finite())
        .filter(|r| r.seconds_total() < run.seconds_total() && r.front_error() < run.front_error())
        .collect()
}

/// Error of a ladder run: which level failed and why.
#[derive(Debug, thiserror::Error)]
pub enum LadderError {
    /// Building the model failed.
    #[error("level {level}: {source}")]
    Build {
        /// The level's label.
        level: String,
        /// The cause.
        source: BulkError,
    },
    /// A run failed.
    #[error("level {level}: {source}")]
    Run {
        /// The level's label.
        level: String,
        /// The cause.
        source: RunError,
    },
}

/// Runs `ladder` (coarsest first, finest last) on `base`: law of the config, then `second`
/// (if any) on the same setup; `reference` gives the reference columns; `done` is called
/// after each level (progress).
///
/// # Errors
/// [`LadderError`] naming the level whose build or run failed.
pub fn run_ladder(
    base: &DcbConfig,
    ladder: &[Level],
    law: &dyn CohesiveLaw,
    second: Option<&dyn CohesiveLaw>,
    reference: Option<&[(f64, f64)]>,
    done: &dyn Fn(),
) -> Result<Vec<LadderRun>, LadderError> {
    let p_ref = reference.map_or(f64::NAN, |r| r.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max));
    let mut runs = Vec::with_capacity(ladder.len());
    for level in ladder {
        let cfg = level.apply(base);
        let label = level.label();
        let build_err = |source| LadderError::Build {
            level: label.clone(),
            source,
        };
        let run_err = |source| LadderError::Run {
            level: label.clone(),
            source,
        };
        let t0 = Instant::now();
        let model: Box<dyn SpecimenModel> = match level.family {
            Family::Beam => cfg.beam_model().map_err(|e| build_err(e.into()))?,
            _ => cfg.ssph_model(Par::default()).map_err(build_err)?,
        };
        let seconds_setup = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let curve = model.run(law, &cfg.loading).map_err(run_err)?;
        let seconds_run = t1.elapsed().as_secs_f64();
        let seconds_second_run = match second {
            Some(l) => {
                let t2 = Instant::now();
                model.run(l, &cfg.loading).map_err(run_err)?;
                t2.elapsed().as_secs_f64()
            }
            None => f64::NAN,
        };
        let peak_load_n = curve.peak().map_or(f64::NAN, |p| p.load_n);
        runs.push(LadderRun {
            level: *level,
            setup: model.setup_stats(),
            seconds_setup,
            seconds_run,
            seconds_second_run,
            peak_load_n,
            peak_error_vs_finest: f64::NAN,
            e_f_vs_finest: f64::NAN,
            peak_error_vs_reference: peak_load_n / p_ref - 1.0,
            e_f_vs_reference: reference
                .and_then(|r| relative_load_misfit(r, &curve, 100))
                .unwrap_or(f64::NAN),
            energy_balance_error: curve.energy_balance_error(),
            is_config_default: level.is_default_of(base),
            stats: curve.stats,
            curve,
        });
        done();
    }
    if let Some(finest) = runs.last().map(|r| r.curve.clone()) {
        relate_to_finest(&mut runs, &finest);
    }
    Ok(runs)
}

/// Sets the errors against the `finest` curve: relative peak error and E_f.
pub fn relate_to_finest(runs: &mut [LadderRun], finest: &Curve) {
    let peak = finest.peak().map_or(f64::NAN, |p| p.load_n);
    let points: Vec<(f64, f64)> = finest.points.iter().map(|p| (p.opening_mm, p.load_n)).collect();
    for r in runs {
        r.peak_error_vs_finest = r.peak_load_n / peak - 1.0;
        r.e_f_vs_finest = relative_load_misfit(&points, &r.curve, 100).unwrap_or(f64::NAN);
    }
}

/// The ladders named in `names` (graded, uniform, beam), graded first: the errors of every
/// family are measured against the finest graded level.
///
/// # Errors
/// [`crate::error::InputError`] when graded is missing or a name is unknown.
pub fn named_ladders(names: &[String]) -> Result<Vec<(&'static str, Vec<Level>)>, crate::error::InputError> {
    let all = [
        ("graded", standard_ladder()),
        ("uniform", uniform_ladder()),
        ("beam", beam_ladder()),
    ];
    for n in names {
        crate::error::InputError::require(
            all.iter().any(|(a, _)| a == n),
            "families",
            "graded, uniform or beam",
            n,
        )?;
    }
    crate::error::InputError::require(
        names.iter().any(|n| n == "graded"),
        "families",
        "graded among them (the errors are measured against its finest level)",
        names.join(","),
    )?;
    Ok(all.into_iter().filter(|(a, _)| names.iter().any(|n| n == a)).collect())
}

/// Least-squares slope of log y against log x: the exponent of y ∝ x^p.
pub fn scaling_exponent(x: &[f64], y: &[f64]) -> Option<f64> {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    crate::reduction::fit_line(&lx, &ly).map(|l| l.slope)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_ladders_keep_graded_first_and_refuse_unknown_or_missing_graded() {
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let l = named_ladders(&names(&["beam", "graded"])).unwrap();
        assert_eq!(l.iter().map(|x| x.0).collect::<Vec<_>>(), ["graded", "beam"]);
        assert!(l.iter().all(|x| x.1.len() >= 5));
        let e = named_ladders(&names(&["beam"])).unwrap_err().to_string();
        assert!(e.contains("graded"), "{e}");
        let e = named_ladders(&names(&["graded", "fem"])).unwrap_err().to_string();
        assert!(e.contains("fem") && e.contains("uniform"), "{e}");
    }

    #[test]
    fn covering_an_experiment_keeps_the_step_density() {
        let cfg: DcbConfig = toml::from_str(include_str!("../../configs/paper_mode1_a50.toml")).unwrap();
        let c = cfg.covering(2.0);
        assert!((c.loading.max_opening_mm - 2.002).abs() < 1e-12);
        // 150 steps over 3 mm: 50 per mm
        assert_eq!(c.loading.steps, (50.0f64 * 2.002).ceil() as usize);
        assert_eq!(cfg.covering(0.1).loading.steps, 20);
    }

    #[test]
    fn the_scaling_exponent_of_a_power_law_is_its_power() {
        let x = [100.0, 400.0, 1600.0, 6400.0];
        let y: Vec<f64> = x.iter().map(|v: &f64| 3e-4 * v.powf(1.37)).collect();
        assert!((scaling_exponent(&x, &y).unwrap() - 1.37).abs() < 1e-12);
    }

    #[test]
    fn the_uniform_ladder_spans_a_factor_16_in_particles_and_keeps_dxc_at_dx_over_4() {
        let l = uniform_ladder();
        let (coarse, fine) = (l[0].adherend, l[l.len() - 1].adherend);
        assert!(coarse[0] * coarse[1] / (fine[0] * fine[1]) >= 16.0);
        for v in &l {
            assert_eq!(v.family, Family::Uniform);
            assert_eq!(v.cohesive, 0.25 * v.adherend[0]);
            assert_eq!(v.crack_path_dx, v.adherend[0]);
        }
        let cfg = l[0].apply(&toml::from_str(include_str!("../../configs/paper_mode1_a50.toml")).unwrap());
        assert_eq!(cfg.discretization.cohesive_coarse, Some(l[0].cohesive));
    }

    #[test]
    fn the_standard_ladder_refines_monotonically_and_holds_the_default() {
        let l = standard_ladder();
        assert!(l.len() >= 5);
        for w in l.windows(2) {
            let (a, b) = (w[0], w[1]);
            assert!(b.adherend[0] <= a.adherend[0] && b.crack_path_dx <= a.crack_path_dx && b.cohesive <= a.cohesive);
            assert_ne!(a, b);
        }
        let default: DcbConfig = toml::from_str(include_str!("../../configs/paper_mode1_a50.toml")).unwrap();
        let defaults: Vec<usize> = (0..l.len()).filter(|&k| l[k].is_default_of(&default)).collect();
        assert_eq!(defaults, [2]);
        assert_eq!(
            l[2].apply(&default).discretization.adherend,
            default.discretization.adherend
        );
        assert!(!uniform_ladder().iter().any(|u| u.is_default_of(&default)));
    }

    /// A run of `seconds` and peak error `error` against the finest level.
    fn run_at(seconds: f64, error: f64) -> LadderRun {
        LadderRun {
            level: standard_ladder()[0],
            setup: SetupStats::default(),
            seconds_setup: seconds,
            seconds_run: 0.0,
            seconds_second_run: f64::NAN,
            peak_load_n: f64::NAN,
            peak_error_vs_finest: error,
            e_f_vs_finest: f64::NAN,
            peak_error_vs_reference: f64::NAN,
            e_f_vs_reference: f64::NAN,
            energy_balance_error: f64::NAN,
            is_config_default: false,
            stats: RunStats::default(),
            curve: Curve::default(),
        }
    }

    #[test]
    fn a_run_is_dominated_only_by_one_both_faster_and_more_accurate() {
        let (slow_fine, fast_coarse, both_better, finest) = (
            run_at(2.0, 1e-4),
            run_at(0.1, 5e-3),
            run_at(0.4, -5e-4),
            run_at(9.0, 0.0),
        );
        let candidate = run_at(0.5, 1e-3);
        let all = [&slow_fine, &fast_coarse, &candidate, &finest];
        assert!(
            dominating(&candidate, &all).is_empty(),
            "neither a slower finer nor a faster coarser run dominates"
        );
        let all = [&slow_fine, &fast_coarse, &candidate, &both_better, &finest];
        let by = dominating(&candidate, &all);
        assert_eq!(by.len(), 1);
        assert_eq!(by[0].peak_error_vs_finest, -5e-4, "|error| counts, not its sign");
    }
}
