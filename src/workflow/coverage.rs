//! The coverage study of the uncertainty (`czm-fit bench uncertainty`): how often the 95 %
//! profile intervals of a fit contain the truth, on many synthetic records with independent
//! noise realizations.
//!
//! ```text
//! truth θ* = (τ_cr, K₀) of the config ──► finer model (spacings / FINER_RATIO) ──► f*(δ) at 200 openings
//! for each noise level σ, record i:  f_i = f*(1 + σ ε_i), ε_i ~ N(0, 1) (seeded)
//!     fit with the config's model (its Richardson discretization term from the coarser level)
//!     covered_j += [θ*_j ∈ profile_95,j]   (an unbounded side contains everything beyond it)
//! coverage_j = covered_j / N  (binomial standard error √(p(1−p)/N))
//! ```
//! The records come from a finer discretization than the one fitted, so the fitted model
//! differs from the data's source by its discretization error, as a real test differs from
//! any model; the intervals hold that error only through the Richardson term of
//! `doe::uncertainty`. Each fit uses λ = 1 by default (the likelihood's own estimate: the
//! intervals are of the load likelihood, whatever λ the estimate is fitted at).
use serde::Serialize;

use super::calibrate::{forward_model, with_coarser_level};
use super::fit::{with_identification_threads, ForwardKind};
use super::{Progress, WorkflowError};
use crate::doe::{fit, with_noise, FitOptions, ForwardModel, ParamVector, Region, RunCache, Target, TargetCurve};
use crate::error::InputError;
use crate::io::read_dcb_config;
use crate::par::{map_indexed, Par};

/// The records' source is the config's discretization with every spacing divided by this.
pub const FINER_RATIO: f64 = 2.0;

/// Openings of a synthetic record (even, over the config's loading range).
pub const RECORD_POINTS: usize = 200;

/// A coverage study.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoverageJob {
    /// The DCB case: its law holds the truth, its discretization is the fitted model's.
    pub config: std::path::PathBuf,
    /// The forward model of the fits (and, on the finer discretization, of the records).
    #[serde(skip)]
    pub model: ForwardKind,
    /// Relative noise levels σ on the load. Requirement: each 0 < σ ≤ 0.2.
    pub noise: Vec<f64>,
    /// Records per noise level. Requirement: 1 ≤ N ≤ 10000.
    pub records: usize,
    /// λ of the fits.
    pub lambda: f64,
    /// τ_cr range of the fits \[MPa\].
    pub tau_range: [f64; 2],
    /// K₀ range of the fits \[N/mm³\].
    pub k0_range: [f64; 2],
    /// Seed of the first record's noise (record i of level k: seed + 1000 k + i).
    pub seed: u64,
}

/// One fit of the study.
#[derive(Clone, Debug, Serialize)]
pub struct CoverageFit {
    /// The noise level.
    pub noise: f64,
    /// The record's index within its level.
    pub record: usize,
    /// The fitted parameters.
    pub estimate: ParamVector,
    /// The 95 % profile intervals, per parameter in the estimate's order.
    pub intervals: Vec<[Option<f64>; 2]>,
    /// Whether each interval contains the truth.
    pub covered: Vec<bool>,
    /// Forward runs of the fit.
    pub forward_runs: usize,
}

/// The coverage of one parameter at one noise level.
#[derive(Clone, Debug, Serialize)]
pub struct CoverageRow {
    /// The noise level σ.
    pub noise: f64,
    /// The parameter.
    pub parameter: String,
    /// Its truth.
    pub truth: f64,
    /// Fits whose interval contains the truth.
    pub covered: usize,
    /// Fits with an uncertainty.
    pub fits: usize,
    /// covered / fits.
    pub coverage: f64,
    /// The binomial standard error of the coverage.
    pub standard_error: f64,
    /// Median relative half-width of the bounded intervals.
    pub median_half_width: f64,
    /// Fits with a side the data do not bound.
    pub one_sided: usize,
}

/// The study's result.
#[derive(Clone, Debug, Serialize)]
pub struct CoverageRun {
    /// The job.
    pub job: CoverageJob,
    /// The fitted model, and the records' finer one.
    pub models: [String; 2],
    /// Per noise level and parameter.
    pub rows: Vec<CoverageRow>,
    /// Every fit.
    pub fits: Vec<CoverageFit>,
    /// Wall time \[s\].
    pub seconds: f64,
}

/// Runs the coverage study of `job` (module doc); the records in parallel, each fit serial.
///
/// # Errors
/// A bad job, an unreadable config, a failed run of the truth.
pub fn bench_coverage(job: &CoverageJob, progress: &dyn Progress) -> Result<CoverageRun, WorkflowError> {
    InputError::require(
        (1..=10_000).contains(&job.records),
        "records",
        "1 ≤ records ≤ 10000",
        job.records,
    )?;
    for &s in &job.noise {
        InputError::require(s > 0.0 && s <= 0.2, "noise", "0 < σ ≤ 0.2 for every level", s)?;
    }
    let t0 = std::time::Instant::now();
    let cfg = read_dcb_config(&job.config)?;
    let truth = ParamVector::tau_k0(cfg.cohesive.tau_mpa, cfg.cohesive.k0_n_per_mm3);
    with_identification_threads(Par::default(), || {
        let fine = forward_model(&cfg.spacings_scaled(1.0 / FINER_RATIO), job.model)?;
        let curve = fine.simulate(&truth)?;
        let end = curve.points.iter().map(|p| p.opening_mm).fold(0.0, f64::max);
        let clean: Vec<(f64, f64)> = (1..=RECORD_POINTS)
            .map(|i| end * 0.999 * i as f64 / RECORD_POINTS as f64)
            .filter_map(|d| curve.load_at(d).map(|f| (d, f)))
            .collect();
        let model = with_coarser_level(forward_model(&cfg, job.model)?, &cfg, job.model);
        let region = Region::new(job.tau_range, job.k0_range)?;
        let opts = FitOptions {
            par: Par::Seq,
            ..FitOptions::new(region)
        };
        let total = job.noise.len() * job.records;
        progress.stage("coverage fits", total);
        let fits: Vec<Option<CoverageFit>> = map_indexed(total, Par::default(), |k| {
            let (level, record) = (k / job.records, k % job.records);
            let noise = job.noise[level];
            let seed = job.seed + 1000 * level as u64 + record as u64;
            let exp = TargetCurve::new(with_noise(&clean, noise, seed)).ok()?;
            let cache = RunCache::default();
            let r = fit(
                &[Target {
                    model: &model,
                    exp: &exp,
                }],
                job.lambda,
                &opts,
                &cache,
                &|| {},
            );
            progress.tick();
            let r = r.ok()?;
            let u = r.uncertainty.as_ref()?;
            let intervals: Vec<[Option<f64>; 2]> = (r.factors.iter())
                .map(|n| u.parameters.get(n).map_or([None, None], |p| p.profile_95))
                .collect();
            let covered = (intervals.iter().zip(&truth.values))
                .map(|(b, &t)| b[0].is_none_or(|l| l <= t) && b[1].is_none_or(|h| h >= t))
                .collect();
            Some(CoverageFit {
                noise,
                record,
                estimate: r.refined.params.clone(),
                intervals,
                covered,
                forward_runs: r.forward_runs,
            })
        });
        let fits: Vec<CoverageFit> = fits.into_iter().flatten().collect();
        let mut rows = Vec::new();
        for &noise in &job.noise {
            for (j, (name, truth)) in truth.pairs().enumerate() {
                let level: Vec<&CoverageFit> = fits.iter().filter(|f| f.noise == noise).collect();
                let covered = level.iter().filter(|f| f.covered[j]).count();
                let n = level.len().max(1) as f64;
                let p = covered as f64 / n;
                let mut halves: Vec<f64> = (level.iter())
                    .filter_map(|f| match f.intervals[j] {
                        [Some(a), Some(b)] => Some(0.5 * (b - a) / truth),
                        _ => None,
                    })
                    .collect();
                halves.sort_by(f64::total_cmp);
                rows.push(CoverageRow {
                    noise,
                    parameter: name.to_string(),
                    truth,
                    covered,
                    fits: level.len(),
                    coverage: p,
                    standard_error: (p * (1.0 - p) / n).sqrt(),
                    median_half_width: halves.get(halves.len() / 2).copied().unwrap_or(f64::NAN),
                    one_sided: level
                        .iter()
                        .filter(|f| f.intervals[j].iter().any(Option::is_none))
                        .count(),
                });
            }
        }
        Ok(CoverageRun {
            job: job.clone(),
            models: [model.describe(), fine.describe()],
            rows,
            fits,
            seconds: t0.elapsed().as_secs_f64(),
        })
    })
}
