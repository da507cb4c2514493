//! Refinement of the response-surface optimum on the true objective of Eq. 5.2: a
//! Gauss–Newton / Levenberg–Marquardt iteration on the curve residuals in log-parameters
//! (the default), or the earlier Nelder–Mead simplex; for one record or several (a joint
//! fit, each record's Y weighted equally).
//!
//! ```text
//! u = ln θ (the fitted parameters, any k of the law's)
//! r_m(u) ∈ Rⁿ: (f_exp − f_num)/‖f_exp‖ at the n openings of Eq. 5.2 of record m   ‖r_m‖ = E_f,m
//! e_m(u) = (P_exp − P_num)/P_exp                                                 |e_m| = E_p,m
//! Y(u) = (1/M) Σ_m λ ‖r_m(u)‖ + (1 − λ) |e_m(u)|                                (5.2, M records)
//!        + ½ w Σ_j ((u_j − μ_j)/s_j)²                                            (Gaussian priors)
//! step: δ = argmin of the same with r_m + J_m δ, e_m + g_mᵀδ, u + δ, plus ½ μ ‖δ‖²
//! accept when the true Y falls by ≥ 10 % of the model's fall; μ ← μ/3 or × 4; ‖δ‖∞ ≤ ln 2 (MAX_STEP_LOG)
//! ```
//! **Why not plain Gauss–Newton on a sum of squares.** Y is a norm plus an absolute value,
//! not a sum of squares, and the optimum of the paper's objective usually sits on the kink
//! E_p = 0 (the computed peak equals P_exp). Squaring the two terms would move the optimum.
//! The step above linearizes the residuals inside Y itself (the prox-linear or composite
//! Gauss–Newton method; with λ = 1 and one record it is Levenberg–Marquardt on ‖r‖). The
//! model is convex; it is minimized by Newton's method on its smoothed form
//! (‖x‖ → √(‖x‖² + ε²), |x| → √(x² + ε²)) with ε lowered by decades to 10⁻⁸ of the
//! residuals' scale, each level warm-started from the last: the result is the model's
//! minimum to O(ε) in value, for any number of records and kinks. argmin's Gauss–Newton
//! solves sums of squares only, so the step is written here.
//!
//! **E_p's derivative.** P_num is a maximum over the record's openings: piecewise smooth, its
//! derivative jumps when the largest sample moves. The value of e stays that of Eq. 5.2 (so
//! that both refinements minimize the same Y), its derivative g is that of the smoothed
//! peak P̃_num (the smoother of P_exp applied to the computed loads at the record's
//! openings), a smooth function whose derivative is that of the peak envelope.
//!
//! **Priors.** A Gaussian prior on ln θ_j (median e^μ_j, standard deviation s_j) is a
//! negative log-density ½ z_j², z_j = (u_j − μ_j)/s_j, in units of the load likelihood of
//! `uncertainty`; Y is not a likelihood, so the prior enters Y with the weight w = Y₀/N_eff
//! (Y₀ and the effective sample count N_eff of the records at the start): for λ = 1 one
//! unit of the log-likelihood changes Y = E_f by Y/N_eff to first order (E_f² is the sum
//! of squares over ‖f_exp‖², S_min ≈ N σ², Δ(−ln L) = ΔS/(2cσ²)), so the refined point is
//! the posterior mode for λ = 1 and the same trade-off for any λ (a choice). The designs'
//! surfaces are of Eq. 5.2 alone: their optimum is only the start.
//!
//! **Derivatives.** By default ([`Derivatives::Direct`]) J and g come from the direct
//! sensitivities of the forward curves (`solver::sensitivity`): one run per record and
//! linearization, its curve points' rates (δ̇, Ṗ) turned into the rates of the same residuals
//! ([`TargetCurve::residual_rates`]), times θ for ln θ. A model without sensitivities
//! ([`ForwardModel::has_sensitivities`]), or [`Derivatives::FiniteDifferences`], takes finite
//! differences of whole forward runs in u, step [`FD_STEP`]: forward differences (k runs per
//! record in parallel, rayon) while iterating, central ones (k more) at the optimum for the
//! uncertainty. The step 0.5 % in θ is large against the small jumps of a computed curve
//! whose step sequence moves with the parameters and small enough that the O(h²) truncation
//! error (2.5e-5 relative) is below the noise of any record.
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::driver::PointError;
use super::objective::Residuals;
use super::{ForwardModel, ParamVector, Region, RunCache, TargetCurve};
use crate::error::InputError;
use crate::par::{map_indexed, Par};

/// Central-difference step of the sensitivities in ln θ (module doc).
pub const FD_STEP: f64 = 5e-3;

/// Linearizations of one Gauss–Newton refinement at most.
pub const MAX_LINEARIZATIONS: usize = 25;

/// Converged when an accepted step moves every ln θ by less than this (0.01 %).
pub const STEP_TOLERANCE: f64 = 1e-4;

/// Largest trial step in any ln θ (a factor 2): the linearization is a local model, and a
/// far step can land where a forward run is very long (a brittle law on a fine loading).
pub const MAX_STEP_LOG: f64 = std::f64::consts::LN_2;

/// Converged when the linearized model promises a decrease of Y below this fraction of Y:
/// along K₀'s flat valley Y changes by parts in 10⁴ over ±10 %, far inside the parameter's
/// statistical uncertainty, and chasing it costs a linearization per 10⁻⁴.
pub const PREDICTED_TOLERANCE: f64 = 1e-3;

/// Converged, too, when the linearized model promises a decrease of Y below this: E_f and
/// E_p are relative errors, and 10⁻⁵ is 0.001 % of the load, a hundredth of the peak's
/// discretization error on the default level. Where Y tends to 0 (λ = 0: E_p alone, which
/// a curve through the peak zeroes) the relative test above never ends the refinement.
pub const PREDICTED_FLOOR: f64 = 1e-5;

/// How the response-surface optimum is refined.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Refinement {
    /// Composite Gauss–Newton / Levenberg–Marquardt on the residuals of Eq. 5.2 (module doc).
    #[default]
    GaussNewton,
    /// Nelder–Mead (argmin) on Y in the coded coordinates of the last design's box.
    NelderMead,
}

/// How the Gauss–Newton refinement differentiates the residuals (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Derivatives {
    /// The direct sensitivities of the forward curves, one run per record, where every
    /// record's model has them ([`ForwardModel::has_sensitivities`]); finite differences for
    /// the others.
    #[default]
    Direct,
    /// Finite differences of whole runs in ln θ (k + 1 or 2k + 1 runs per record).
    FiniteDifferences,
}

/// A Gaussian prior on the logarithm of a fitted parameter (module doc).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Prior {
    /// The parameter's name (one of the fit's factors).
    pub name: String,
    /// The prior's median e^μ, in the parameter's unit. Requirement: finite and > 0.
    pub median: f64,
    /// The standard deviation s of ln θ (0.2: about ±20 %). Requirement: 1e-6 ≤ s ≤ 10.
    pub sd_log: f64,
}

impl Prior {
    /// Checks the median and the width.
    ///
    /// # Errors
    /// [`InputError::Requirement`] naming `prior`.
    pub fn validate(&self) -> Result<(), InputError> {
        InputError::require(
            self.median.is_finite() && self.median > 0.0,
            "prior",
            "a finite median > 0",
            format!("{} median {}", self.name, self.median),
        )?;
        InputError::require(
            self.sd_log.is_finite() && (1e-6..=10.0).contains(&self.sd_log),
            "prior",
            "a standard deviation of ln θ with 1e-6 ≤ s ≤ 10 (a zero width is a fixed parameter: use --fix)",
            format!("{} s {}", self.name, self.sd_log),
        )
    }
}

/// One record of a fit: the forward model of its specimen and the record.
#[derive(Clone, Copy)]
pub struct Target<'a> {
    /// The forward model of the record's specimen.
    pub model: &'a dyn ForwardModel,
    /// The record.
    pub exp: &'a TargetCurve,
}

/// The priors of `names` in ln θ, (μ_j, s_j) per fitted parameter (None: no prior).
pub(super) fn log_priors(names: &[String], priors: &[Prior]) -> Vec<Option<(f64, f64)>> {
    names
        .iter()
        .map(|n| priors.iter().find(|p| &p.name == n).map(|p| (p.median.ln(), p.sd_log)))
        .collect()
}

/// Factor by which the search box of the refinement and the profiles extends the fit's
/// ranges (and the last design's box) on each side: far outside them a forward run can take
/// minutes (a brittle law on a fine loading) and says nothing the ranges were meant to.
pub const SEARCH_MARGIN: f64 = 2.0;

/// The search box of a fit: per parameter, [lo, hi] of `given` and `last` (the last
/// design's box) together, widened by [`SEARCH_MARGIN`] on each side.
pub(super) fn search_box(given: &Region, last: &Region) -> Vec<[f64; 2]> {
    (given.factors.iter().zip(&last.factors))
        .map(|(g, l)| {
            [
                g.range[0].min(l.range[0]) / SEARCH_MARGIN,
                g.range[1].max(l.range[1]) * SEARCH_MARGIN,
            ]
        })
        .collect()
}

/// What a refinement compares: forward models (through the run cache) against records at
/// the n openings of Eq. 5.2, with the fitted parameters' names, priors and search box.
#[derive(Clone, Copy)]
pub(super) struct Problem<'a> {
    pub targets: &'a [Target<'a>],
    pub names: &'a [String],
    pub priors: &'a [Option<(f64, f64)>],
    /// [lo, hi] per parameter: trial points outside are not run ([`search_box`]).
    pub bounds: &'a [[f64; 2]],
    pub n: usize,
    pub cache: &'a RunCache,
    pub derivatives: Derivatives,
}

impl<'a> Problem<'a> {
    /// The problem of a fit with options `opts` (its n and derivatives) over `bounds`.
    pub(super) fn of_fit(
        targets: &'a [Target<'a>],
        names: &'a [String],
        priors: &'a [Option<(f64, f64)>],
        bounds: &'a [[f64; 2]],
        opts: &super::FitOptions,
        cache: &'a RunCache,
    ) -> Self {
        Self {
            targets,
            names,
            priors,
            bounds,
            n: opts.n_points,
            cache,
            derivatives: opts.derivatives,
        }
    }

    /// The named point of natural values `p`.
    pub(super) fn point(&self, p: &[f64]) -> ParamVector {
        ParamVector::new(self.names, p)
    }

    /// The residuals of every record at natural `p`, or why there are none: a failed or
    /// short run, non-finite values.
    pub(super) fn residuals(&self, p: &[f64]) -> Result<Vec<Residuals>, PointError> {
        let point = self.point(p);
        self.targets
            .iter()
            .map(|t| residuals_of(t.model, t.exp, self.n, self.cache, &point))
            .collect()
    }

    /// Whether every record's law exists at `p` (its model admits the parameters).
    pub(super) fn admissible(&self, p: &[f64]) -> bool {
        let point = self.point(p);
        self.targets.iter().all(|t| t.model.admissible(&point).is_ok())
    }

    /// Whether `p` lies in the search box.
    pub(super) fn inside(&self, p: &[f64]) -> bool {
        (p.iter().zip(self.bounds)).all(|(v, b)| (b[0]..=b[1]).contains(v))
    }

    /// The residuals of an admissible `p` inside the search box, None outside it, where a
    /// record's law does not exist or a run fails.
    pub(super) fn trial(&self, p: &[f64]) -> Option<Vec<Residuals>> {
        self.trial_runs(p, false)
    }

    /// [`Self::trial`], whose runs carry the sensitivities when `with_sensitivities`.
    fn trial_runs(&self, p: &[f64], with_sensitivities: bool) -> Option<Vec<Residuals>> {
        if !self.inside(p) || !self.admissible(p) {
            return None;
        }
        let point = self.point(p);
        if with_sensitivities {
            for t in self.targets {
                // the residuals below read the cached run, or its failure
                let _ = self.cache.curve_with_sensitivities(t.model, &point);
            }
        }
        self.residuals(p).ok()
    }

    /// Whether the linearizations take the direct sensitivities ([`Derivatives::Direct`] and
    /// every record's model has them).
    fn direct(&self) -> bool {
        self.derivatives == Derivatives::Direct && self.targets.iter().all(|t| t.model.has_sensitivities())
    }

    /// [`Self::trial`] for a Gauss–Newton step: with direct derivatives the trial's runs carry
    /// the sensitivities, so that the linearization at an accepted step is the cached run
    /// (one run of about 1.35 × a plain one per record instead of 2.35 ×; a rejected step
    /// costs the 0.35 × more).
    pub(super) fn step_trial(&self, p: &[f64]) -> Option<Vec<Residuals>> {
        self.trial_runs(p, self.direct())
    }

    /// ½ Σ z_j² of the priors at the log-point `u` (0 without priors).
    pub(super) fn prior_penalty(&self, u: &[f64]) -> f64 {
        (self.priors.iter().zip(u))
            .filter_map(|(p, &x)| p.map(|(mu, s)| 0.5 * ((x - mu) / s).powi(2)))
            .sum()
    }

    /// The residuals at `p` and their derivatives by finite differences in ln θ, central
    /// (2k + 1 runs per record) or forward (k + 1), the runs in parallel under `par`
    /// (module doc). A central linearization after a forward one at the same point adds k
    /// runs per record (the cache holds the others).
    ///
    /// # Errors
    /// The first failed run's [`PointError`].
    pub(super) fn linearize(&self, p: &[f64], central: bool, par: Par) -> Result<Linearization, PointError> {
        if self.direct() {
            return self.linearize_direct(p, par);
        }
        self.linearize_with_step(p, central, FD_STEP, par)
    }

    /// The residuals at `p` and their derivatives in ln θ from the direct sensitivities of
    /// the forward curves ([`TargetCurve::residual_rates`]): one run per record, in parallel
    /// under `par`, as accurate as the central differences (marked central).
    ///
    /// # Errors
    /// The first failed run's [`PointError`].
    fn linearize_direct(&self, p: &[f64], par: Par) -> Result<Linearization, PointError> {
        let point = self.point(p);
        let records = map_indexed(self.targets.len(), par, |m| {
            let t = &self.targets[m];
            // `direct` holds: every model has sensitivities
            let missing = || {
                PointError::from(InputError::Requirement {
                    field: "forward run",
                    requirement: "the direct sensitivities of the curve",
                    value: t.model.describe(),
                })
            };
            let curve = (self.cache.curve_with_sensitivities(t.model, &point))
                .ok_or_else(missing)?
                .map_err(PointError::Run)?;
            let rates = curve.sensitivity.as_ref().ok_or_else(missing)?;
            // the run with sensitivities is the cached curve of `p`
            let residuals = residuals_of(t.model, t.exp, self.n, self.cache, &point)?;
            let num: Vec<(f64, f64)> = curve.points.iter().map(|c| (c.opening_mm, c.load_n)).collect();
            let mut d = RecordSensitivity::default();
            for (j, &theta) in p.iter().enumerate() {
                let rates_j: Vec<(f64, f64)> = (0..num.len()).map(|i| rates.rate(i, j)).collect();
                let r = t.exp.residual_rates(&num, &rates_j, self.n);
                // ∂/∂ln θ = θ ∂/∂θ
                d.fit.push(r.fit.iter().map(|x| theta * x).collect());
                d.samples.push(r.samples.iter().map(|x| theta * x).collect());
                d.peak.push(theta * r.smooth_peak);
            }
            Ok((residuals, d))
        });
        let (base, d) = records
            .into_iter()
            .collect::<Result<Vec<_>, PointError>>()?
            .into_iter()
            .unzip();
        Ok(Linearization {
            point: p.to_vec(),
            central: true,
            base,
            d,
        })
    }

    /// [`Self::linearize`] with the step `step` in ln θ.
    pub(super) fn linearize_with_step(
        &self,
        p: &[f64],
        central: bool,
        step: f64,
        par: Par,
    ) -> Result<Linearization, PointError> {
        let signs: &[f64] = if central { &[1.0, -1.0] } else { &[1.0] };
        let per = signs.len();
        let k = p.len();
        let shifted = |i: usize| -> Vec<f64> {
            let mut q = p.to_vec();
            if i > 0 {
                let (j, sign) = ((i - 1) / per, signs[(i - 1) % per]);
                q[j] *= (sign * step).exp();
            }
            q
        };
        let runs = map_indexed(1 + per * k, par, |i| self.residuals(&shifted(i)));
        let runs = runs.into_iter().collect::<Result<Vec<_>, _>>()?;
        let h = per as f64 * step;
        let diff = |a: &[f64], b: &[f64]| -> Vec<f64> { a.iter().zip(b).map(|(x, y)| (x - y) / h).collect() };
        let records = (0..self.targets.len())
            .map(|m| {
                let base = &runs[0][m];
                let mut d = RecordSensitivity::default();
                for j in 0..k {
                    let up = &runs[1 + per * j][m];
                    let down = if central { &runs[2 + per * j][m] } else { base };
                    d.fit.push(diff(&up.fit, &down.fit));
                    d.samples.push(diff(&up.samples, &down.samples));
                    d.peak.push((up.smooth_peak - down.smooth_peak) / h);
                }
                d
            })
            .collect();
        Ok(Linearization {
            point: p.to_vec(),
            central,
            base: runs.into_iter().next().unwrap_or_default(),
            d: records,
        })
    }
}

/// The residuals of one record at `p` (a failed or short run, non-finite values: the
/// [`PointError`]).
pub(super) fn residuals_of(
    model: &dyn ForwardModel,
    exp: &TargetCurve,
    n: usize,
    cache: &RunCache,
    p: &ParamVector,
) -> Result<Residuals, PointError> {
    let curve = cache.curve(model, p).map_err(PointError::Run)?;
    let (end_mm, last_mm) = (
        curve.points.iter().map(|c| c.opening_mm).fold(0.0, f64::max),
        exp.range()[1],
    );
    if end_mm < last_mm * (1.0 - 1e-9) {
        return Err(PointError::EndsEarly { end_mm, last_mm });
    }
    let num: Vec<(f64, f64)> = curve.points.iter().map(|c| (c.opening_mm, c.load_n)).collect();
    let r = exp.residuals(&num, n)?;
    let finite = r.fit.iter().chain(&r.samples).all(|x| x.is_finite()) && r.peak.is_finite();
    InputError::require(
        finite && r.smooth_peak.is_finite(),
        "objective",
        "finite residuals of Eq. 5.2",
        format!("E_p {}", r.peak),
    )?;
    Ok(r)
}

/// Y = (1/M) Σ λ E_f,m + (1 − λ) E_p,m of the records' residuals `rs` (Eq. 5.2, each record
/// weighted equally).
pub(super) fn objective(rs: &[Residuals], lambda: f64) -> f64 {
    let sum: f64 = rs
        .iter()
        .map(|r| lambda * norm(&r.fit) + (1.0 - lambda) * r.peak.abs())
        .sum();
    sum / rs.len().max(1) as f64
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// ln of every value.
pub(super) fn logs(p: &[f64]) -> Vec<f64> {
    p.iter().map(|v| v.ln()).collect()
}

/// The derivatives of one record's residuals, one entry per fitted parameter.
#[derive(Clone, Debug, Default)]
pub(super) struct RecordSensitivity {
    /// ∂r/∂u_j of the Eq. 5.2 residuals.
    pub fit: Vec<Vec<f64>>,
    /// ∂ẽ/∂u_j of the smoothed peak residual.
    pub peak: Vec<f64>,
    /// ∂(f_exp − f_num)/∂u_j at the record's samples \[N\].
    pub samples: Vec<Vec<f64>>,
}

/// The residuals at a point and their finite-difference derivatives in ln θ.
#[derive(Clone, Debug)]
pub(super) struct Linearization {
    /// The natural point.
    pub point: Vec<f64>,
    /// Central differences (else forward).
    pub central: bool,
    /// The residuals of every record at the point.
    pub base: Vec<Residuals>,
    /// Their derivatives, per record.
    pub d: Vec<RecordSensitivity>,
}

/// One record's part of the model of Y: w (λ‖r + Jδ‖ + (1 − λ)|e + gᵀδ|).
struct RecordModel {
    r: DVector<f64>,
    j: DMatrix<f64>,
    e: f64,
    g: DVector<f64>,
}

/// The model of Y at a linearization (module doc): the records' parts, each weighted 1/M,
/// and the priors' quadratic ½ w Σ ((u + δ − μ)/s)².
struct StepModel {
    lambda: f64,
    records: Vec<RecordModel>,
    /// (u_j − μ_j, s_j) of the parameters with a prior.
    priors: Vec<(usize, f64, f64)>,
    prior_weight: f64,
}

impl StepModel {
    fn of(lin: &Linearization, lambda: f64, priors: &[Option<(f64, f64)>], prior_weight: f64) -> Self {
        let k = lin.point.len();
        let records = (lin.base.iter().zip(&lin.d))
            .map(|(b, d)| RecordModel {
                r: DVector::from_column_slice(&b.fit),
                j: DMatrix::from_fn(b.fit.len(), k, |i, c| d.fit[c][i]),
                e: b.peak,
                g: DVector::from_column_slice(&d.peak),
            })
            .collect();
        let priors = (priors.iter().enumerate())
            .filter_map(|(j, p)| p.map(|(mu, s)| (j, lin.point[j].ln() - mu, s)))
            .collect();
        Self {
            lambda,
            records,
            priors,
            prior_weight,
        }
    }

    fn dim(&self) -> usize {
        self.records.first().map_or(0, |r| r.g.len())
    }

    /// The model's value at δ with the norms smoothed by `eps` (exact for eps = 0), and
    /// with `mu` its gradient and Hessian.
    fn smoothed(&self, d: &DVector<f64>, eps: f64, mu: f64) -> (f64, DVector<f64>, DMatrix<f64>) {
        let k = d.len();
        let w = 1.0 / self.records.len().max(1) as f64;
        let (mut f, mut grad, mut hess) = (0.5 * mu * d.norm_squared(), d * mu, DMatrix::identity(k, k) * mu);
        for m in &self.records {
            let v = &m.r + &m.j * d;
            let nv = (v.norm_squared() + eps * eps).sqrt();
            f += w * self.lambda * nv;
            if nv > 0.0 && self.lambda > 0.0 {
                let jv = m.j.transpose() * &v;
                grad += &jv * (w * self.lambda / nv);
                hess += (m.j.transpose() * &m.j / nv - &jv * jv.transpose() / nv.powi(3)) * (w * self.lambda);
            }
            let s = m.e + m.g.dot(d);
            let ns = (s * s + eps * eps).sqrt();
            f += w * (1.0 - self.lambda) * ns;
            if ns > 0.0 && self.lambda < 1.0 {
                grad += &m.g * (w * (1.0 - self.lambda) * s / ns);
                hess += &m.g * m.g.transpose() * (w * (1.0 - self.lambda) * eps * eps / ns.powi(3));
            }
        }
        for &(j, z0, s) in &self.priors {
            let z = (z0 + d[j]) / s;
            f += 0.5 * self.prior_weight * z * z;
            grad[j] += self.prior_weight * z / s;
            hess[(j, j)] += self.prior_weight / (s * s);
        }
        (f, grad, hess)
    }

    /// The model of Y at δ (no smoothing, no damping).
    fn value(&self, d: &DVector<f64>) -> f64 {
        self.smoothed(d, 0.0, 0.0).0
    }

    /// The minimizer of the model plus ½μ‖δ‖² (module doc): Newton's method with
    /// backtracking on the smoothed model, ε lowered by decades.
    fn step(&self, mu: f64) -> DVector<f64> {
        let k = self.dim();
        let scale = (self.records.iter())
            .map(|m| m.r.norm().max(m.e.abs()))
            .fold(0.0, f64::max)
            .max(1e-12);
        let mut d = DVector::zeros(k);
        for level in 2..=10 {
            let eps = scale * 10f64.powi(-level);
            for _ in 0..100 {
                let (f0, grad, hess) = self.smoothed(&d, eps, mu);
                let Some(step) = hess.lu().solve(&(-&grad)) else {
                    break;
                };
                let slope = grad.dot(&step);
                if slope >= 0.0 {
                    break;
                }
                let mut t = 1.0;
                while t > 1e-12 && self.smoothed(&(&d + &step * t), eps, mu).0 > f0 + 1e-4 * t * slope {
                    t *= 0.5;
                }
                d += &step * t;
                if (&step * t).amax() < 1e-13 {
                    break;
                }
            }
        }
        d
    }
}

/// What a Gauss–Newton refinement did.
#[derive(Clone, Debug, Serialize)]
pub struct GaussNewtonReport {
    /// Linearizations (Jacobians) computed.
    pub linearizations: usize,
    /// Trial steps (accepted or not).
    pub trial_steps: usize,
    /// Whether the last accepted step was below `STEP_TOLERANCE` (or the model predicted no
    /// decrease): false when the iteration ran out of linearizations.
    pub converged: bool,
    /// The weight w of the priors in Y (module doc; None without priors).
    pub prior_weight: Option<f64>,
}

/// The Gauss–Newton refinement's optimum, its linearization (at the last point linearized:
/// the optimum itself, or a point within [`STEP_TOLERANCE`] of it) and its report.
pub(super) struct GaussNewtonOutcome {
    pub point: Vec<f64>,
    /// Y at `point` (with priors: the penalized objective the iteration minimized).
    pub objective: f64,
    pub linearization: Linearization,
    pub report: GaussNewtonReport,
}

/// Refines `start` by the composite Gauss–Newton iteration of the module doc. A trial point
/// where a law is not admissible, or whose run fails, is a rejected step.
///
/// # Errors
/// The [`PointError`] of a linearization whose runs fail (at the start: the caller reports
/// the start instead).
pub(super) fn gauss_newton(
    problem: Problem,
    lambda: f64,
    start: &[f64],
    par: Par,
) -> Result<GaussNewtonOutcome, PointError> {
    let mut point = start.to_vec();
    let mut lin = problem.linearize(&point, false, par)?;
    let has_prior = problem.priors.iter().any(Option::is_some);
    let prior_weight = if has_prior {
        let n_eff: f64 = lin
            .base
            .iter()
            .map(|r| super::uncertainty::effective_samples(&r.samples))
            .sum();
        objective(&lin.base, lambda) / n_eff.max(1.0)
    } else {
        0.0
    };
    let total = |rs: &[Residuals], p: &[f64]| objective(rs, lambda) + prior_weight * problem.prior_penalty(&logs(p));
    let mut y = total(&lin.base, &point);
    let mut report = GaussNewtonReport {
        linearizations: 1,
        trial_steps: 0,
        converged: false,
        prior_weight: has_prior.then_some(prior_weight),
    };
    let mut mu = {
        let m = StepModel::of(&lin, lambda, problem.priors, prior_weight);
        let h: f64 = (m.records.iter())
            .map(|r| {
                lambda * r.j.norm_squared() / r.r.norm().max(1e-12)
                    + (1.0 - lambda) * r.g.norm_squared() / r.e.abs().max(1e-4)
            })
            .sum();
        1e-3 * (h / m.records.len().max(1) as f64).max(1e-12)
    };
    'outer: loop {
        let m = StepModel::of(&lin, lambda, problem.priors, prior_weight);
        for _ in 0..30 {
            let mut d = m.step(mu);
            // a step beyond the trust box is shortened along its direction
            if d.amax() > MAX_STEP_LOG {
                d *= MAX_STEP_LOG / d.amax();
            }
            let predicted = m.value(&DVector::zeros(d.len())) - m.value(&d);
            if predicted.is_nan() || predicted <= (PREDICTED_TOLERANCE * y).max(PREDICTED_FLOOR) {
                report.converged = true;
                break 'outer;
            }
            report.trial_steps += 1;
            let trial: Vec<f64> = point.iter().zip(d.iter()).map(|(p, s)| p * s.exp()).collect();
            let Some(trial_r) = problem.step_trial(&trial) else {
                mu *= 4.0;
                continue;
            };
            let y_trial = total(&trial_r, &trial);
            let ratio = (y - y_trial) / predicted;
            if ratio < 0.1 {
                mu *= 4.0;
                continue;
            }
            if ratio > 0.75 {
                mu /= 3.0;
            }
            (point, y) = (trial, y_trial);
            if d.amax() < STEP_TOLERANCE {
                report.converged = true;
                break 'outer;
            }
            if report.linearizations == MAX_LINEARIZATIONS {
                break 'outer;
            }
            lin = problem.linearize(&point, false, par)?;
            report.linearizations += 1;
            continue 'outer;
        }
        // thirty rejected steps in a row: the model cannot find a decrease
        report.converged = true;
        break;
    }
    Ok(GaussNewtonOutcome {
        point,
        objective: y,
        linearization: lin,
        report,
    })
}

/// Y at a coded point of a box region for Nelder–Mead; outside the box (the bound) Y grows
/// with the distance. Where a law is not admissible ([`ForwardModel::admissible`]) the
/// cost is +∞ without a forward run: Nelder–Mead replaces such a vertex (a barrier, not a
/// projection: the simplex never steps onto such a point as its best).
struct BoxObjective<'a> {
    problem: Problem<'a>,
    lambda: f64,
    region: Region,
}

impl CostFunction for BoxObjective<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Self::Param) -> Result<f64, argmin::core::Error> {
        let outside: f64 = x.iter().map(|v| (v.abs() - 1.0).max(0.0)).sum();
        let clamped: Vec<f64> = x.iter().map(|v| v.clamp(-1.0, 1.0)).collect();
        let y = (self.problem.trial(&self.region.natural(&clamped)))
            .map(|r| objective(&r, self.lambda))
            .unwrap_or(f64::INFINITY);
        Ok(y + outside)
    }
}

/// Nelder–Mead (argmin) on Y in the coded coordinates of `box_region` (every parameter on
/// one scale) from `start`, `iterations` at most: the start and one vertex a step 0.1 along
/// each axis; the best vertex, or None when argmin fails.
pub(super) fn nelder_mead(
    problem: Problem,
    lambda: f64,
    box_region: Region,
    start: &[f64],
    iterations: u64,
) -> Option<Vec<f64>> {
    let s0 = box_region.coded(start);
    let h = 0.1;
    let simplex: Vec<Vec<f64>> = std::iter::once(s0.clone())
        .chain((0..s0.len()).map(|i| {
            let mut v = s0.clone();
            v[i] += h;
            v
        }))
        .collect();
    let objective = BoxObjective {
        problem,
        lambda,
        region: box_region.clone(),
    };
    let solver = NelderMead::new(simplex).with_sd_tolerance(1e-9).ok()?;
    let res = Executor::new(objective, solver)
        .configure(|st| st.max_iters(iterations))
        .run()
        .ok()?;
    let best = res.state().get_best_param().cloned().unwrap_or(s0);
    Some(box_region.natural(&best.iter().map(|v| v.clamp(-1.0, 1.0)).collect::<Vec<_>>()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(r: Vec<f64>, j: Vec<Vec<f64>>, e: f64, g: Vec<f64>) -> RecordModel {
        let (n, k) = (r.len(), g.len());
        RecordModel {
            r: DVector::from_vec(r),
            j: DMatrix::from_fn(n, k, |i, c| j[c][i]),
            e,
            g: DVector::from_vec(g),
        }
    }

    fn model(records: Vec<RecordModel>, lambda: f64) -> StepModel {
        StepModel {
            lambda,
            records,
            priors: Vec::new(),
            prior_weight: 0.0,
        }
    }

    fn one(e: f64, g: Vec<f64>) -> RecordModel {
        record(
            vec![0.3, -0.2, 0.1, 0.05],
            vec![vec![1.0, 0.5, -0.2, 0.1], vec![0.2, -0.4, 0.3, 0.6]],
            e,
            g,
        )
    }

    /// The grid minimum of `m` + ½μ‖δ‖² over [−1, 1]² at spacing 0.0025.
    fn grid_minimum(m: &StepModel, mu: f64) -> f64 {
        let total = |x: &DVector<f64>| m.value(x) + 0.5 * mu * x.norm_squared();
        let mut best = f64::INFINITY;
        for a in -400..=400 {
            for b in -400..=400 {
                best = best.min(total(&DVector::from_vec(vec![a as f64 * 0.0025, b as f64 * 0.0025])));
            }
        }
        best
    }

    /// The step's minimum against a fine grid of the same convex function (kinks
    /// included), for one record at several λ and for two records whose peaks pull apart
    /// (two kinks): the grid's best value is never below the step's, and the step is at
    /// most the grid's resolution better (the function is Lipschitz with constant ≲ 2 here:
    /// the grid misses the true minimum by ≤ 2 · 0.0025 · √2 / 2).
    #[test]
    fn the_composite_step_is_the_minimum_of_its_model() {
        let cases = [
            // E_f and E_p pulling apart: the minimum sits on the kink
            (vec![one(0.05, vec![0.8, 0.3])], 0.5),
            // E_f alone (λ = 1): least squares
            (vec![one(0.05, vec![0.8, 0.3])], 1.0),
            // E_p alone (λ = 0): the kink nearest the start
            (vec![one(0.05, vec![0.8, 0.3])], 0.0),
            // a weak peak gradient: the minimum off the kink
            (vec![one(0.05, vec![0.01, 0.0])], 0.9),
            // two records (a joint fit): two kinks in different directions
            (vec![one(0.05, vec![0.8, 0.3]), one(-0.1, vec![-0.2, 0.9])], 0.3),
        ];
        for (records, lambda) in cases {
            let m = model(records, lambda);
            let mu = 1e-3;
            let d = m.step(mu);
            let best = m.value(&d) + 0.5 * mu * d.norm_squared();
            let grid = grid_minimum(&m, mu);
            assert!(best <= grid + 1e-9, "λ {lambda}: step {best} against grid {grid}");
            assert!(best >= grid - 4e-3, "λ {lambda}: step {best} against grid {grid}");
        }
    }

    /// One parameter: the step against a grid of 10⁻⁵ (the kink is a point).
    #[test]
    fn the_composite_step_of_one_parameter_is_its_minimum() {
        for (e, lambda) in [(0.05, 0.5), (0.05, 0.0), (0.05, 1.0), (-0.2, 0.3)] {
            let m = model(
                vec![record(vec![0.3, -0.2, 0.1], vec![vec![1.0, 0.5, -0.2]], e, vec![0.8])],
                lambda,
            );
            let mu = 1e-3;
            let d = m.step(mu);
            let total = |x: f64| m.value(&DVector::from_vec(vec![x])) + 0.5 * mu * x * x;
            let grid = (-100_000..=100_000)
                .map(|k| total(k as f64 * 1e-5))
                .fold(f64::INFINITY, f64::min);
            assert!(total(d[0]) <= grid + 1e-9, "λ {lambda}: {} against {grid}", total(d[0]));
        }
    }

    /// A prior alone (λ = 1, residuals that do not depend on the parameter): the step lands
    /// on the prior's median, u + δ = μ, up to the damping μ_LM/(μ_LM + w/s²).
    #[test]
    fn a_prior_pulls_the_step_to_its_median() {
        let mut m = model(vec![record(vec![0.3, -0.2], vec![vec![0.0, 0.0]], 0.0, vec![0.0])], 1.0);
        // u − μ = 0.4, s = 0.2, w = 0.05
        m.priors = vec![(0, 0.4, 0.2)];
        m.prior_weight = 0.05;
        let mu = 1e-6;
        let d = m.step(mu);
        let expected = -0.4 * (0.05 / 0.04) / (0.05 / 0.04 + mu);
        assert!((d[0] - expected).abs() < 1e-9, "{} against {expected}", d[0]);
    }

    #[test]
    fn priors_are_validated_and_found_by_name() {
        let p = Prior {
            name: "k0_i".into(),
            median: 3846.0,
            sd_log: 0.3,
        };
        p.validate().unwrap();
        for bad in [
            Prior {
                sd_log: 0.0,
                ..p.clone()
            },
            Prior {
                median: -1.0,
                ..p.clone()
            },
            Prior {
                sd_log: f64::NAN,
                ..p.clone()
            },
        ] {
            let e = bad.validate().unwrap_err().to_string();
            assert!(e.contains("prior"), "{e}");
        }
        let names = vec!["tau_i".to_string(), "k0_i".to_string()];
        let lp = log_priors(&names, &[p]);
        assert_eq!(lp[0], None);
        assert_eq!(lp[1], Some((3846f64.ln(), 0.3)));
    }
    /// Central differences of whole runs at the FD step h and at h/2 for the beam and the
    /// coarse SSPH model, on the model's own curve at (11.6, 2940), compared in three parts of
    /// the record: elastic (δ < 0.3 mm), around the peak (0.45–0.9 mm) and propagating
    /// (δ > 1.5 mm). On a smooth curve their difference is ¾ of D(h)'s truncation error
    /// h² f‴/6 ≈ 4e-6 f‴ for h = 5e-3, below 1e-3 of the column's norm (the scale at which it
    /// enters JᵀJ) for f‴ ≲ 100 f′. A computed curve is only piecewise smooth in θ: each
    /// node's damage onset and failure moves by discrete steps, a kink whose O(h) error is
    /// what is measured, largest where the derivative itself is nearly zero (τ_cr in the
    /// propagating part, which G_Ic alone sets). The bound, 5e-2 of the column, is what the
    /// uncertainty can bear: the error moves a standard error by at most that much, against
    /// the 6 % sampling error of a σ from N_eff ≈ 150 samples; the Gauss–Newton steps are
    /// checked on the true Y and need only a descent direction. This is the measured
    /// accuracy of the finite-difference shortcut. The direct linearization (the curves'
    /// own sensitivities, `solver::sensitivity`, verified to 1e-5 there) must agree with
    /// D(h/2) within the same bound, in every part, for E_f's residuals and the smoothed
    /// peak: what checks its wiring (the order of the parameters, the ln θ scaling, the signs
    /// of the residuals, the interpolation of the rates).
    #[test]
    fn finite_difference_sensitivities_converge_with_the_step() {
        use crate::doe::ModeIForward;
        use crate::specimen::DcbConfig;
        let mut cfg: DcbConfig = toml::from_str(include_str!("../../configs/paper_mode1_a50.toml")).unwrap();
        cfg.loading.max_opening_mm = 3.05;
        cfg.loading.steps = 100;
        let beam = ModeIForward::beam(&cfg).unwrap();
        cfg.discretization.adherend = [2.0, 2.0];
        cfg.discretization.crack_path_dx = Some(2.0);
        cfg.discretization.cohesive = 0.5;
        let ssph = ModeIForward::ssph(&cfg, Par::default()).unwrap();
        let names = vec!["tau_i".to_string(), "k0_i".to_string()];
        let p = [11.6, 2940.0];
        for model in [&beam as &dyn ForwardModel, &ssph] {
            let c = model.simulate(&ParamVector::new(&names, &p)).unwrap();
            let pts: Vec<(f64, f64)> = (1..=200)
                .map(|i| 0.015 * i as f64)
                .map(|d| (d, c.load_at(d).unwrap()))
                .collect();
            let exp = TargetCurve::new(pts).unwrap();
            let cache = RunCache::default();
            let targets = [Target { model, exp: &exp }];
            let problem = Problem {
                targets: &targets,
                names: &names,
                priors: &[None, None],
                bounds: &[[1.0, 100.0], [10.0, 1e5]],
                n: 100,
                cache: &cache,
                derivatives: Derivatives::FiniteDifferences,
            };
            let at_step = |h: f64| problem.linearize_with_step(&p, true, h, Par::default()).unwrap();
            let (a, b) = (at_step(FD_STEP), at_step(0.5 * FD_STEP));
            let direct = Problem {
                derivatives: Derivatives::Direct,
                ..problem
            }
            .linearize(&p, false, Par::default())
            .unwrap();
            assert!(direct.central, "a direct linearization is as good as a central one");
            for j in 0..2 {
                let of_column =
                    |x: &[f64], y: &[f64]| norm(&x.iter().zip(y).map(|(p, q)| p - q).collect::<Vec<_>>()) / norm(y);
                let (fit, samples) = (
                    of_column(&direct.d[0].fit[j], &b.d[0].fit[j]),
                    of_column(&direct.d[0].samples[j], &b.d[0].samples[j]),
                );
                let peak = (direct.d[0].peak[j] - b.d[0].peak[j]).abs() / b.d[0].peak[j].abs().max(1e-3);
                println!(
                    "{} θ{j}: direct against D(h/2): fit {fit:.2e}, samples {samples:.2e} of the column, peak {peak:.2e}",
                    model.describe()
                );
                assert!(fit < 5e-2 && samples < 5e-2 && peak < 5e-2, "{} θ{j}", model.describe());
                for (name, range) in [("elastic", 0.0..0.3), ("peak", 0.45..0.9), ("propagating", 1.5..3.1)] {
                    let part = |d: &[f64]| -> Vec<f64> {
                        (exp.points.iter().zip(d))
                            .filter(|(q, _)| range.contains(&q.0))
                            .map(|(_, v)| *v)
                            .collect()
                    };
                    let (x, y) = (part(&a.d[0].samples[j]), part(&b.d[0].samples[j]));
                    let diff = norm(&x.iter().zip(&y).map(|(p, q)| p - q).collect::<Vec<_>>());
                    let (rel, of_column) = (diff / norm(&y), diff / norm(&b.d[0].samples[j]));
                    println!(
                        "{} θ{j} {name}: |D(h) − D(h/2)| = {rel:.2e} of the part, {of_column:.2e} of the column",
                        model.describe()
                    );
                    assert!(of_column < 5e-2, "{} θ{j} {name}: {of_column:e}", model.describe());
                }
            }
        }
    }
}
