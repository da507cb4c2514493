//! What the records support: standard errors, 95 % profile-likelihood intervals, the
//! correlation of the fitted parameters and an identifiability verdict in words, with the
//! forward model's discretization error in the budget.
//!
//! ```text
//! ρ_m,i(u) = f_exp,i − f_num(δ_i; θ = e^u)      load residuals at record m's N_m samples
//! J_m = ∂ρ_m/∂u (the refinement's sensitivities)
//! noise of record m, at the linearized weighted least-squares centre e_m = ρ_m + J_m z₀:
//!     variance function v_i = α_m + β_m f_i² (absolute and relative noise, f_i the model's
//!     load at sample i; α, β ≥ 0 by least squares of e_i² on (1, f_i²), two passes),
//!     weights w_i = 1/g_i, g_i = √(max(v_i, 10⁻⁴ max v)/mean v)     (G_m = diag g_i)
//!     ẽ = G⁻¹e:  σ_m² = ‖ẽ‖²/(N_m − k),  r₁ = Σ ẽ_i ẽ_{i+1}/Σ ẽ_i² (clipped to [0, 0.95]),
//!     c_m = (1 + r₁)/(1 − r₁),  a_m = c_m σ_m²,  N_eff,m = N_m/c_m   (AR(1))
//! S(u) = Σ_m ‖T_m G_m⁻¹ ρ_m(u)‖²/a_m + Σ_j ((u_j − μ_j)/s_j)²        (priors; T_m below)
//! covariance C = (J̃ᵀJ̃)⁻¹ of the stacked, scaled J̃;  standard error of θ_j: θ_j √C_jj
//! profile: S_p(u_j) = min over the others of S;  95 %: S_p − S_min ≤ χ²₁(0.95) = 3.841
//! ```
//! **The likelihood is that of the load residuals.** Eq. 5.2 weighs E_f against E_p by λ, a
//! choice of the analyst, not a noise model; the records' information about the parameters
//! is in their samples. The intervals are therefore those of the least-squares likelihood of
//! the records' loads (the same for every λ), and the estimate reported beside them is the
//! fit's at its λ (the verdict says when that estimate lies outside its interval). Each
//! record has its own noise level a_m: a joint fit adds the records' log-likelihoods.
//!
//! **The noise need not be uniform.** A test machine's load has an absolute part (the load
//! cell's resolution, constant) and often a relative part (growing with the load), and the
//! synthetic records of `../shared/data` carry multiplicative noise. With one pooled σ the
//! samples near the peak, which pin τ_cr and carry the largest noise under a relative part,
//! would be taken as more precise than they are (falsely narrow τ_cr intervals: measured 84 %
//! coverage at 1.5 % multiplicative noise), and the samples of the initial slope, which pin
//! K₀, as less precise (too wide). The variance function v = α + βf² covers both limits and
//! each record estimates its own α, β; the floor 10⁻⁴ max v keeps the first samples at zero
//! load, where v → 0 under purely relative noise, from taking the whole weight.
//!
//! **Neighbouring samples are not independent.** A misfit of the model's shape, or smoothing
//! in the test machine, leaves residuals of one sign over runs of samples; white noise
//! would make σ² the variance of one sample and N the count of independent ones. The lag-1
//! autocorrelation r₁ turns N into the effective N_eff of an AR(1) series and inflates the
//! variance by c; a model that does not describe the record (r₁ → 1) gets wide intervals
//! instead of falsely narrow ones.
//!
//! **Do the records agree?** A joint fit takes its records as specimens of one law. Records
//! of two materials, or of a specimen whose config is wrong, fit jointly at a compromise
//! whose misfit each record's noise estimate absorbs, and the joint interval would then hold
//! neither truth. So each record m gets its own estimate, linearized at the centre,
//! u_m = u₀ + z_m with z_m = argmin ‖W_m(ρ_m + J_m z)‖ (its own noise a_m from the residual
//! of that step, its information I_m = J̃_mᵀJ̃_m/a_m), and the homogeneity statistic
//! Q = Σ_m (u_m − ū)ᵀ I_m (u_m − ū), ū = (Σ I_m)⁻¹ Σ I_m u_m, which is χ² with k(M − 1)
//! degrees of freedom when the records share one law; above its 0.99 quantile the fit warns
//! (`record_agreement` of the basis). The linearization is the joint centre's, so a record
//! far from it gets an approximate own estimate; the test is one of consistency, not a
//! replacement for fitting the records apart.
//!
//! **The discretization error in the budget.** With a coarser model (the same specimen on
//! the coarser level of the a-posteriori check, [`super::ForwardModel::coarser`]) one more
//! run at the estimate gives the Richardson estimate of this model's error at the samples,
//! Δ = F (f − f_coarse) ≈ f_exact − f. The estimate's shift by it is the least-squares step
//! +J⁺Δ (what fitting with the exact model instead would move: ρ_exact = ρ − Δ), and the
//! likelihood takes the discretization error as a random-sign error of Δ's shape and size:
//! Σ = a I + ΔΔᵀ, i.e. ‖ρ‖²_Σ = ‖Tρ‖²/a with T = I − κΔΔᵀ, κ = (1 − √(a/(a + ‖Δ‖²)))/‖Δ‖²,
//! applied to every residual and Jacobian column. The profile intervals then hold both
//! sources; the standard errors and the correlation are the noise's (and the priors')
//! alone, and the verdict compares the shift with 1.96 standard errors to say which
//! dominates. Without a coarser model, Δ = 0 and T = I.
//!
//! **The centre.** The fit's estimate minimizes Eq. 5.2, not S: with λ < 1 the peak term
//! pulls it off the likelihood's minimum, for K₀ by several standard errors, and a profile
//! walked on the frozen Jacobian of a point so far away is far from quadratic (measured on
//! `experiments/mode1.csv`: S_p − S_min of −0.6 to 2.9 at ±1.96 standard errors, 16 profile
//! runs). The noise, Jacobian and centre are therefore computed again at the linearized
//! centre u₀ + J̃⁺ρ̃ when it lies more than [`RECENTRE_TOLERANCE`] standard errors from the
//! linearization point (at most [`MAX_RECENTRING`] times, one run with sensitivities per
//! record each; the Richardson Δ stays the one at the estimate: it changes little over the
//! intervals). There S_p − S_min is 3.7–4.1 at ±1.96 standard errors and the profiles take
//! 6 runs.
//!
//! **The profile** walks out from the centre along each parameter, the others at their
//! linear regression on it (C_oj/C_jj) plus the corrections found so far; at each point one
//! forward run per record and the inner minimum over the others of the linearized residual
//! ‖ρ̃ + J̃_o z‖ (J̃_o from the refinement: a frozen inner Jacobian, so one run per record and
//! profile point), within the search box: the regression clamped to it, the inner step held
//! at the box's bounds where it would leave it (an active set: such a parameter is held at its
//! bound and the others solved again). √q = √(S_p − S_min) is about linear in the offset t (exactly, for a
//! quadratic S): the first point is at the quadratic prediction t = 1.96 standard errors,
//! each next one where the line through the origin's side of the last points reaches
//! √χ²₁(0.95) (10 % beyond it, the step grown 1.25–4 ×). A point within
//! [`PROFILE_TOLERANCE`] of the threshold in √q ends the side by interpolation (one run per
//! side for a nearly quadratic profile); a point past it is refined by [`SECANT_STEPS`]
//! secant step on √q and a last interpolation. A side that has not crossed within a factor
//! [`PROFILE_REACH`] of the estimate, or before it leaves the search box (`refine::search_box`: the ranges and
//! the last design widened by 2), is unbounded (`null`): the records do not bound the
//! parameter on that side there.
//! A side whose runs fail, or whose law ends (a record's model refuses the parameters: the
//! end found by bisection on the law's existence, no runs), ends there, also `null`, with the
//! reason in the verdict. A centre outside the search box (a direction the records barely
//! bound, whose Gauss–Newton step runs far) or where the law does not exist starts the
//! profiles from the last linearization point instead, S there taken as S_min
//! (`profiles_from_estimate`).
use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::objective::Residuals;
use super::params::{significant as sig, symbol_and_unit};
use super::refine::{logs, residuals_of, Linearization, Problem};
use crate::par::{map_indexed, Par};

/// χ²₁ quantile at 0.95.
pub const CHI2_1_95: f64 = 3.841_458_820_694_124;

/// A profile side not crossed within this factor of the estimate is unbounded.
pub const PROFILE_REACH: f64 = 10.0;

/// Secant steps on √(S_p − S_min) after the bracket (each one run per record); the last
/// interpolation is reported without a run.
pub const SECANT_STEPS: usize = 1;

/// A profile point whose √(S_p − S_min) lies within this fraction of √χ²₁(0.95) ends its
/// side by interpolation, without a secant step: the bound then moves by about this
/// fraction of the distance to the previous point times the curvature of √q, far below
/// the interval's own sampling error.
pub const PROFILE_TOLERANCE: f64 = 0.02;

/// The likelihood is linearized again at its centre when that lies more than this many
/// standard errors from the linearization point in some parameter (module doc).
pub const RECENTRE_TOLERANCE: f64 = 0.5;

/// Linearizations at the likelihood's centre at most (each one run per record with
/// sensitivities).
pub const MAX_RECENTRING: usize = 2;

/// Largest lag-1 autocorrelation used (c ≤ 39).
pub const MAX_AUTOCORRELATION: f64 = 0.95;

/// One parameter's uncertainty (`result.uncertainty.<name>` of `fit.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParameterUncertainty {
    /// The fit's estimate.
    pub estimate: f64,
    /// Standard error from the Gauss–Newton covariance (noise and priors, module doc), in
    /// the parameter's unit.
    pub std_error: f64,
    /// The 95 % profile-likelihood interval, `null` for a side the records do not bound;
    /// with the discretization error in the likelihood when it was estimated (module doc).
    pub profile_95: [Option<f64>; 2],
    /// The estimate's shift by the estimated discretization error, +J⁺Δ in the parameter's
    /// unit (None: not estimated).
    pub discretization_shift: Option<f64>,
    /// What the records support, in words.
    pub verdict: String,
}

/// Whether the records of a joint fit share one law (`result.uncertainty_basis.record_agreement`;
/// module doc, "Do the records agree?").
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecordAgreement {
    /// Each record's own estimate, linearized at the likelihood's centre, by parameter, in the
    /// order of the fit's records.
    pub per_record: Vec<BTreeMap<String, f64>>,
    /// Q = Σ_m (u_m − ū)ᵀ I_m (u_m − ū), u in ln θ.
    pub statistic: f64,
    /// k (M − 1): k parameters, M records.
    pub degrees_of_freedom: usize,
    /// χ² at 0.99 for those degrees of freedom ([`chi2_99`]): above it the records
    /// disagree.
    pub threshold_99: f64,
}

impl RecordAgreement {
    /// True when Q exceeds its 0.99 quantile: the records' own estimates differ beyond their
    /// noise.
    pub fn disagree(&self) -> bool {
        self.statistic > self.threshold_99
    }
}

/// The 0.99 quantile of χ² with `nu` degrees of freedom: exact for ν = 1 ((Φ⁻¹(0.995))²) and
/// ν = 2 (−2 ln 0.01), the Wilson–Hilferty cube beyond (within 0.3 % of the exact quantile
/// from ν = 3 on: 11.37 against 11.34 at ν = 3, 15.09 against 15.09 at ν = 5).
pub fn chi2_99(nu: usize) -> f64 {
    const Z_99: f64 = 2.326_347_874_040_841;
    match nu {
        0 | 1 => 6.634_896_601_021_214,
        2 => -2.0 * 0.01f64.ln(),
        _ => {
            let nu = nu as f64;
            let c = 2.0 / (9.0 * nu);
            nu * (1.0 - c + Z_99 * c.sqrt()).powi(3)
        }
    }
}

/// One record's part of the likelihood (`result.uncertainty_basis.records`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecordNoise {
    /// Samples N.
    pub samples: usize,
    /// σ: the RMS load residual at the likelihood's centre \[N\].
    pub sigma_n: f64,
    /// √α of the variance function v = α + β f²: the absolute part of the noise \[N\].
    pub noise_absolute_n: f64,
    /// √β: the relative part of the noise (a fraction of the load).
    pub noise_relative: f64,
    /// Lag-1 autocorrelation r₁ of the residuals (clipped to [0, 0.95]).
    pub lag1_autocorrelation: f64,
    /// N_eff = N (1 − r₁)/(1 + r₁).
    pub effective_samples: f64,
    /// RMS of the estimated discretization error Δ at the samples \[N\] (None: not estimated).
    pub discretization_rms_n: Option<f64>,
}

/// How the intervals were obtained (`result.uncertainty_basis` of `fit.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UncertaintyBasis {
    /// Each record's noise, in the order of the fit's records.
    pub records: Vec<RecordNoise>,
    /// The coarser model of the discretization estimate, and its Richardson factor.
    pub coarser_model: Option<(String, f64)>,
    /// Whether the records share one law (joint fits only; module doc).
    pub record_agreement: Option<RecordAgreement>,
    /// The likelihood's (linearized) centre, by parameter.
    pub centre: BTreeMap<String, f64>,
    /// S_p − S_min at the 95 % bound (S in units of each record's a_m).
    pub threshold: f64,
    /// Correlation of the estimates (in ln θ, from the noise and priors), row-major over
    /// `parameters`.
    pub correlation: Vec<Vec<f64>>,
    /// Covariance of ln θ (noise, priors and discretization), row-major over `parameters`.
    pub covariance_log: Vec<Vec<f64>>,
    /// Names of the fitted parameters (the order of `correlation`).
    pub parameters: Vec<String>,
    /// Gaussian priors in ln θ by parameter: (median, s).
    pub priors: BTreeMap<String, (f64, f64)>,
    /// Forward runs of the profiles.
    pub profile_runs: usize,
    /// Linearizations at the likelihood's centre (module doc), each one run per record.
    pub centre_linearizations: usize,
    /// The linearized centre lay outside the search box (a direction the records barely
    /// bound) or where the law does not exist, so the profiles started from the last
    /// linearization point, the fit's estimate unless recentred, with S there as S_min
    /// (module doc).
    pub profiles_from_estimate: bool,
}

/// The uncertainty of a fit: per fitted parameter, and its basis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Uncertainty {
    /// Per fitted parameter, by its name in `refined`.
    #[serde(rename = "uncertainty")]
    pub parameters: BTreeMap<String, ParameterUncertainty>,
    /// The statistics behind them.
    #[serde(rename = "uncertainty_basis")]
    pub basis: UncertaintyBasis,
}

/// A profile's bound and how its walk ended.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Bound {
    /// Crossed at this ln θ.
    At(f64),
    /// Not crossed within [`PROFILE_REACH`] of the estimate or the search box.
    Unbounded,
    /// Runs failed beyond this ln θ before a crossing.
    RunsFail(f64),
    /// The law does not exist beyond this ln θ (a record's model refuses the next point's
    /// parameters, e.g. a bridging exponent past its range) before a crossing.
    LawEnds(f64),
}

/// The linear least-squares solution of min ‖ρ + J z‖ (SVD, for a nearly singular JᵀJ).
fn least_squares(j: &DMatrix<f64>, rho: &DVector<f64>) -> DVector<f64> {
    if j.ncols() == 0 {
        return DVector::zeros(0);
    }
    j.clone()
        .svd(true, true)
        .solve(&(-rho), 1e-12)
        .unwrap_or_else(|_| DVector::zeros(j.ncols()))
}

/// Lag-1 autocorrelation of `e`, clipped to [0, [`MAX_AUTOCORRELATION`]].
pub(super) fn lag1_autocorrelation(e: &[f64]) -> f64 {
    let s0: f64 = e.iter().map(|x| x * x).sum();
    let s1: f64 = e.windows(2).map(|w| w[0] * w[1]).sum();
    if s0 > 0.0 {
        (s1 / s0).clamp(0.0, MAX_AUTOCORRELATION)
    } else {
        0.0
    }
}

/// N_eff = N (1 − r₁)/(1 + r₁) of residuals `e` (module doc).
pub(super) fn effective_samples(e: &[f64]) -> f64 {
    let r1 = lag1_autocorrelation(e);
    e.len() as f64 * (1.0 - r1) / (1.0 + r1)
}

/// The map T = I − κ ΔΔᵀ with TᵀT = a Σ⁻¹ for Σ = a I + ΔΔᵀ (module doc): κ = (1 −
/// √(a/(a + ‖Δ‖²)))/‖Δ‖².
#[derive(Clone, Debug)]
struct Whitening {
    delta: DVector<f64>,
    kappa: f64,
}

impl Whitening {
    fn new(delta: DVector<f64>, a: f64) -> Option<Self> {
        let d2 = delta.norm_squared();
        (d2 > 0.0 && a > 0.0).then(|| Self {
            kappa: (1.0 - (a / (a + d2)).sqrt()) / d2,
            delta,
        })
    }

    fn apply(&self, v: &DVector<f64>) -> DVector<f64> {
        v - &self.delta * (self.kappa * self.delta.dot(v))
    }
}

/// The likelihood of module doc as a map of residuals to one stacked, scaled vector whose
/// squared norm is S: per record T_m G_m⁻¹/√a_m, then one row per prior.
struct Likelihood {
    /// 1/√a_m per record.
    scale: Vec<f64>,
    /// The weights w_i = 1/g_i of each record's samples (G_m⁻¹).
    weights: Vec<DVector<f64>>,
    /// T_m per record (None: Δ not estimated, T = I).
    whitening: Vec<Option<Whitening>>,
    /// (μ_j, s_j) per parameter.
    priors: Vec<Option<(f64, f64)>>,
}

impl Likelihood {
    fn record(&self, m: usize, v: &DVector<f64>) -> DVector<f64> {
        let weighted = v.component_mul(&self.weights[m]);
        let w = self.whitening[m]
            .as_ref()
            .map_or_else(|| weighted.clone(), |t| t.apply(&weighted));
        w * self.scale[m]
    }

    /// The stacked residual vector of `rs` at the log-point `u`.
    fn residual(&self, rs: &[Residuals], u: &[f64]) -> DVector<f64> {
        let mut parts: Vec<f64> = Vec::new();
        for (m, r) in rs.iter().enumerate() {
            parts.extend(self.record(m, &DVector::from_column_slice(&r.samples)).iter());
        }
        for (p, &x) in self.priors.iter().zip(u) {
            if let Some((mu, s)) = p {
                parts.push((x - mu) / s);
            }
        }
        DVector::from_vec(parts)
    }

    /// The stacked Jacobian of `lin` (the prior rows: 1/s_j).
    fn jacobian(&self, lin: &Linearization) -> DMatrix<f64> {
        let k = lin.point.len();
        let columns: Vec<DVector<f64>> = (0..k)
            .map(|j| {
                let mut col: Vec<f64> = Vec::new();
                for (m, d) in lin.d.iter().enumerate() {
                    col.extend(self.record(m, &DVector::from_column_slice(&d.samples[j])).iter());
                }
                for (i, p) in self.priors.iter().enumerate() {
                    if let Some((_, s)) = p {
                        col.push(if i == j { 1.0 / s } else { 0.0 });
                    }
                }
                DVector::from_vec(col)
            })
            .collect();
        DMatrix::from_columns(&columns)
    }
}

/// The likelihood of module doc linearized at one point: the noise of each record, the
/// stacked residual and Jacobian, and the linearized centre.
struct Local {
    /// (α, β) of each record's variance function.
    variance: Vec<(f64, f64)>,
    /// Each record's residuals at the centre of the unweighted noise estimate \[N\].
    centre_residuals: Vec<Vec<f64>>,
    /// (σ², r₁, a) per record.
    noise: Vec<(f64, f64, f64)>,
    /// Covariance in ln θ of the noise and priors alone.
    noise_cov: DMatrix<f64>,
    /// Standard errors in ln θ of the noise and priors alone.
    se_noise: Vec<f64>,
    /// The estimate's shift in ln θ by the discretization error (None: not estimated).
    shift: Option<DVector<f64>>,
    likelihood: Likelihood,
    /// The linearized minimum of S in ln θ, and S there.
    centre: DVector<f64>,
    s_min: f64,
    /// The stacked Jacobian and the covariance in ln θ (noise, priors, discretization).
    jac: DMatrix<f64>,
    cov: DMatrix<f64>,
}

impl Local {
    /// The likelihood at `lin`, with the discretization errors `delta` of the records.
    fn at(problem: Problem, lin: &Linearization, delta: Option<&[DVector<f64>]>) -> Self {
        let k = lin.point.len();
        let u_lin = DVector::from_vec(logs(&lin.point));
        // the model's loads at each record's samples, for the variance function
        let loads: Vec<Vec<f64>> = (problem.targets.iter().zip(&lin.base))
            .map(|(t, r)| model_loads(t, r))
            .collect();
        // the noise of each record, from the least-squares residuals at the centre: unweighted,
        // then weighted by the variance function of the first pass (module doc)
        let mut weights: Vec<DVector<f64>> = (lin.base.iter())
            .map(|r| DVector::from_element(r.samples.len(), 1.0))
            .collect();
        let mut variance = vec![(0.0, 0.0); lin.base.len()];
        let mut centre_residuals: Vec<Vec<f64>> = Vec::new();
        for _pass in 0..2 {
            let plain = Likelihood {
                scale: vec![1.0; lin.base.len()],
                weights: weights.clone(),
                whitening: vec![None; lin.base.len()],
                priors: vec![None; k],
            };
            let z0 = least_squares(&plain.jacobian(lin), &plain.residual(&lin.base, u_lin.as_slice()));
            centre_residuals = (lin.base.iter().zip(&lin.d))
                .map(|(r, d)| {
                    (0..r.samples.len())
                        .map(|i| r.samples[i] + (0..k).map(|j| d.samples[j][i] * z0[j]).sum::<f64>())
                        .collect()
                })
                .collect();
            for (m, e) in centre_residuals.iter().enumerate() {
                variance[m] = variance_function(e, &loads[m]);
                weights[m] = noise_weights(variance[m], &loads[m]);
            }
        }
        let noise: Vec<(f64, f64, f64)> = (centre_residuals.iter().zip(&weights))
            .map(|(e, w)| {
                let e: Vec<f64> = e.iter().zip(w.iter()).map(|(x, w)| x * w).collect();
                let r1 = lag1_autocorrelation(&e);
                let sigma2 = e.iter().map(|x| x * x).sum::<f64>() / (e.len().saturating_sub(k).max(1)) as f64;
                (sigma2, r1, (1.0 + r1) / (1.0 - r1) * sigma2)
            })
            .collect();
        let scale: Vec<f64> = noise.iter().map(|n| 1.0 / n.2.sqrt().max(f64::MIN_POSITIVE)).collect();
        let noise_only = Likelihood {
            scale: scale.clone(),
            weights: weights.clone(),
            whitening: vec![None; lin.base.len()],
            priors: problem.priors.to_vec(),
        };
        let jac_noise = noise_only.jacobian(lin);
        let noise_cov = covariance(&jac_noise);
        let se_noise: Vec<f64> = (0..k).map(|c| noise_cov[(c, c)].max(0.0).sqrt()).collect();
        // the discretization error: its parameter shift, and the likelihood that includes it
        let shift = delta.map(|ds| {
            let stacked: Vec<f64> = (ds.iter().enumerate())
                .flat_map(|(m, d)| noise_only.record(m, d).iter().copied().collect::<Vec<_>>())
                .chain(problem.priors.iter().flatten().map(|_| 0.0))
                .collect();
            -least_squares(&jac_noise, &DVector::from_vec(stacked))
        });
        let likelihood = Likelihood {
            whitening: match delta {
                Some(ds) => (ds.iter().zip(&noise).zip(&weights))
                    .map(|((d, n), w)| Whitening::new(d.component_mul(w), n.2))
                    .collect(),
                None => vec![None; lin.base.len()],
            },
            ..noise_only
        };
        let rho = likelihood.residual(&lin.base, u_lin.as_slice());
        let jac = likelihood.jacobian(lin);
        let step = least_squares(&jac, &rho);
        let centre = &u_lin + &step;
        let s_min = (&rho + &jac * &step).norm_squared();
        let cov = covariance(&jac);
        Self {
            variance,
            centre_residuals,
            noise,
            noise_cov,
            se_noise,
            shift,
            likelihood,
            centre,
            s_min,
            jac,
            cov,
        }
    }

    /// Moves the centre to the linearization point `lin` (inside the search box) with S there
    /// as S_min: where a flat direction puts the linearized centre outside the box, no
    /// profile side could start from it (measured: a Gauss–Newton step to a bridging exponent
    /// of 690 left every parameter unbounded without a run). S_p − S_min is then measured
    /// from the estimate, a little below the excess over the true minimum inside the box, so
    /// the bounds err wide.
    fn anchor_at(&mut self, lin: &Linearization) {
        let u = DVector::from_vec(logs(&lin.point));
        self.s_min = self.likelihood.residual(&lin.base, u.as_slice()).norm_squared();
        self.centre = u;
    }
}

/// The walk of one profile side (module doc).
struct Profile<'a> {
    problem: Problem<'a>,
    /// The likelihood at the centre: its centre, S_min, frozen Jacobian and covariance.
    local: &'a Local,
}

impl Profile<'_> {
    /// The search box of parameter `c` in ln θ (a box of a linearly coded factor can reach
    /// below zero, −∞ there).
    fn log_bounds(&self, c: usize) -> [f64; 2] {
        self.problem.bounds[c].map(|b| b.max(0.0).ln())
    }

    /// The log-point at offset `t` of parameter `j`, the others at their regression plus
    /// `offset`, kept within the search box (the profile inside the box: a parameter at the
    /// box's edge, which a barely bounded direction leaves there, would otherwise take every
    /// other profile out of the box at its first point).
    fn log_point(&self, j: usize, t: f64, offset: &DVector<f64>) -> DVector<f64> {
        let mut u = self.local.centre.clone();
        for c in 0..u.len() {
            if c == j {
                u[c] += t;
            } else {
                let [lo, hi] = self.log_bounds(c);
                u[c] = (u[c] + self.local.cov[(c, j)] / self.local.cov[(j, j)] * t + offset[c]).clamp(lo, hi);
            }
        }
        u
    }

    /// [`Self::log_point`] in natural values.
    fn point(&self, j: usize, t: f64, offset: &DVector<f64>) -> Vec<f64> {
        self.log_point(j, t, offset).iter().map(|x| x.exp()).collect()
    }

    /// S_p − S_min at offset `t` of parameter `j` from the centre, with the others at their
    /// regression on it plus `offset`; the others' new offset; None when a run fails.
    fn excess(&self, j: usize, t: f64, offset: &DVector<f64>) -> Option<(f64, DVector<f64>)> {
        let k = self.local.centre.len();
        let u = self.log_point(j, t, offset);
        let point: Vec<f64> = u.iter().map(|x| x.exp()).collect();
        let rs = self.problem.trial(&point)?;
        let rho = self.local.likelihood.residual(&rs, u.as_slice());
        // the inner minimum over the others within the search box (active set: a parameter
        // whose step leaves the box is held at its bound and the rest solved again), so that
        // a direction the records barely bound cannot absorb the residual far outside it
        let mut free: Vec<usize> = (0..k).filter(|&c| c != j).collect();
        let (mut held, mut z_all) = (DVector::zeros(rho.len()), DVector::zeros(k));
        let s = loop {
            let jo = DMatrix::from_fn(rho.len(), free.len(), |i, c| self.local.jac[(i, free[c])]);
            let r = &rho + &held;
            let z = least_squares(&jo, &r);
            let mut leaving = Vec::new();
            for (c, &o) in free.iter().enumerate() {
                let [lo, hi] = self.log_bounds(o);
                let to = u[o] + z[c];
                if !(lo..=hi).contains(&to) {
                    z_all[o] = to.clamp(lo, hi) - u[o];
                    held += self.local.jac.column(o) * z_all[o];
                    leaving.push(o);
                }
            }
            if leaving.is_empty() {
                for (c, &o) in free.iter().enumerate() {
                    z_all[o] = z[c];
                }
                break (r + &jo * &z).norm_squared();
            }
            free.retain(|o| !leaving.contains(o));
        };
        Some((s - self.local.s_min, offset + z_all))
    }

    /// The offset between `inside` (where the law exists) and `outside` (where it does not)
    /// at which parameter `j`'s law ends, by bisection on its existence to 10⁻⁶ in ln θ
    /// (no runs: the records' models only check the parameters).
    fn law_end(&self, j: usize, mut inside: f64, mut outside: f64, offset: &DVector<f64>) -> f64 {
        while (outside - inside).abs() > 1e-6 {
            let mid = 0.5 * (inside + outside);
            if self.problem.admissible(&self.point(j, mid, offset)) {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        inside
    }

    /// The bound of parameter `j` on side `sign` and the runs it took (module doc): the
    /// first point at the quadratic prediction 1.96 standard errors, the next ones where √q,
    /// about linear in t, extrapolates to the threshold (overshooting by 10 %, between 1.25
    /// and 4 times the last step); a point within [`PROFILE_TOLERANCE`] of the threshold in
    /// √q, or one secant step inside the bracket, ends the side by interpolation.
    fn side(&self, j: usize, sign: f64, se: f64) -> (Bound, usize) {
        let reach = PROFILE_REACH.ln();
        let root = CHI2_1_95.sqrt();
        let mut step = (root * se).clamp(1e-4, reach);
        let k = self.local.centre.len();
        let (mut prev_t, mut prev_q, mut offset) = (0.0f64, 0.0f64, DVector::zeros(k));
        let mut runs = 0;
        // t where the line through (a, √qa), (b, √qb) reaches the threshold
        let crossing = |a: f64, qa: f64, b: f64, qb: f64| {
            let (ra, rb) = (qa.max(0.0).sqrt(), qb.max(0.0).sqrt());
            a + (root - ra) * (b - a) / (rb - ra)
        };
        loop {
            let t = sign * step;
            if !self.problem.inside(&self.point(j, t, &offset)) {
                return (Bound::Unbounded, runs);
            }
            runs += 1;
            let Some((q, next)) = self.excess(j, t, &offset) else {
                let bound = if self.problem.admissible(&self.point(j, t, &offset)) {
                    Bound::RunsFail(self.local.centre[j] + prev_t)
                } else {
                    Bound::LawEnds(self.local.centre[j] + self.law_end(j, prev_t, t, &offset))
                };
                return (bound, runs);
            };
            let ratio = q.max(0.0).sqrt() / root;
            if (ratio - 1.0).abs() <= PROFILE_TOLERANCE && q > prev_q {
                return (Bound::At(self.local.centre[j] + crossing(prev_t, prev_q, t, q)), runs);
            }
            if q > CHI2_1_95 {
                let (mut a, mut qa, mut b, mut qb) = (prev_t, prev_q, t, q);
                for _ in 0..SECANT_STEPS {
                    let m = crossing(a, qa, b, qb);
                    runs += 1;
                    let Some((qm, _)) = self.excess(j, m, &offset) else {
                        break;
                    };
                    if qm > CHI2_1_95 {
                        (b, qb) = (m, qm);
                    } else {
                        (a, qa) = (m, qm);
                    }
                }
                return (Bound::At(self.local.centre[j] + crossing(a, qa, b, qb)), runs);
            }
            if step >= reach {
                return (Bound::Unbounded, runs);
            }
            let growth = if ratio > 0.0 {
                (1.1 / ratio).clamp(1.25, 4.0)
            } else {
                4.0
            };
            (prev_t, prev_q, offset) = (t, q, next);
            step = (step * growth).min(reach);
        }
    }
}

/// The verdict on parameter `name` in words.
fn verdict(name: &str, estimate: f64, lo: Bound, hi: Bound) -> String {
    let (sym, unit) = symbol_and_unit(name);
    // " MPa", or nothing for a dimensionless parameter
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    let failed = |b: Bound| match b {
        Bound::RunsFail(u) => format!("; the forward runs fail beyond {}{unit}", sig(u.exp())),
        Bound::LawEnds(u) => format!("; the law does not exist beyond {}{unit}", sig(u.exp())),
        _ => String::new(),
    };
    let why = format!("{}{}", failed(lo), failed(hi));
    let reach = format!("within a factor {PROFILE_REACH} of the estimate and the searched range");
    match (lo, hi) {
        (Bound::At(a), Bound::At(b)) => {
            let (a, b) = (a.exp(), b.exp());
            // the half width about the interval's own centre (the profiles are in ln θ: the
            // geometric mean), not the estimate, which may lie outside it
            let half = 0.5 * (b - a) / (a * b).sqrt();
            let quality = if half < 0.1 {
                "determined by the data"
            } else if half < 0.5 {
                "poorly determined by the data"
            } else {
                "barely determined by the data"
            };
            let outside = if estimate < a || estimate > b {
                " (the fit's estimate lies outside it: the fit minimizes Eq. 5.2's Y, E_p at λ < 1 and E_f at its n \
                 openings, the interval is the likelihood of the record's samples)"
            } else {
                ""
            };
            format!(
                "{sym} in [{}, {}]{unit} (95 %, ±{:.0} %): {quality}{outside}",
                sig(a),
                sig(b),
                100.0 * half
            )
        }
        (Bound::At(a), _) => format!(
            "{sym} ≥ {}{unit} (not bounded above by the data {reach}){why}",
            sig(a.exp())
        ),
        (_, Bound::At(b)) => format!(
            "{sym} ≤ {}{unit} (not bounded below by the data {reach}){why}",
            sig(b.exp())
        ),
        _ => format!("{sym} is not identifiable from the data (no bound {reach}){why}"),
    }
}

/// The covariance (JᵀJ)⁻¹ of a Jacobian `jac` (pseudo-inverse: a flat direction gets a
/// zero, the profile then finds no bound).
fn covariance(jac: &DMatrix<f64>) -> DMatrix<f64> {
    let k = jac.ncols();
    let jtj = jac.transpose() * jac;
    jtj.clone()
        .pseudo_inverse(1e-12 * jtj.norm())
        .unwrap_or_else(|_| DMatrix::zeros(k, k))
}

/// The variance function v = α + β f² of module doc fitted to the squared residuals `e` at
/// loads `f` by least squares with α, β ≥ 0: (α, β).
fn variance_function(e: &[f64], f: &[f64]) -> (f64, f64) {
    let n = e.len() as f64;
    let e2: Vec<f64> = e.iter().map(|x| x * x).collect();
    let f2: Vec<f64> = f.iter().map(|x| x * x).collect();
    let (sf2, sf4) = (f2.iter().sum::<f64>(), f2.iter().map(|x| x * x).sum::<f64>());
    let (se2, se2f2) = (
        e2.iter().sum::<f64>(),
        e2.iter().zip(&f2).map(|(a, b)| a * b).sum::<f64>(),
    );
    let misfit = |(a, b): (f64, f64)| e2.iter().zip(&f2).map(|(x, y)| (x - a - b * y).powi(2)).sum::<f64>();
    let det = n * sf4 - sf2 * sf2;
    if det > 1e-12 * n * sf4 {
        let (alpha, beta) = ((sf4 * se2 - sf2 * se2f2) / det, (n * se2f2 - sf2 * se2) / det);
        if alpha >= 0.0 && beta >= 0.0 {
            return (alpha, beta);
        }
    }
    // the constrained minimum lies on an axis: absolute noise alone or relative noise alone
    let absolute = (se2 / n.max(1.0), 0.0);
    if sf4 > 0.0 && misfit((0.0, se2f2 / sf4)) < misfit(absolute) {
        (0.0, se2f2 / sf4)
    } else {
        absolute
    }
}

/// The weights w_i = 1/g_i of [`variance_function`]'s (α, β) at loads `f` (module doc).
fn noise_weights((alpha, beta): (f64, f64), f: &[f64]) -> DVector<f64> {
    let v: Vec<f64> = f.iter().map(|x| alpha + beta * x * x).collect();
    let (max, mean) = (
        v.iter().copied().fold(0.0, f64::max),
        v.iter().sum::<f64>() / v.len().max(1) as f64,
    );
    if !(max > 0.0 && mean > 0.0) {
        return DVector::from_element(f.len(), 1.0);
    }
    DVector::from_iterator(f.len(), v.iter().map(|&x| (mean / x.max(1e-4 * max)).sqrt()))
}

/// The estimated discretization error Δ = F (f − f_coarse) of every record's run at `point`
/// at its samples \[N\] (None without a coarser model, or when a coarser run fails).
fn discretization_error(problem: Problem, point: &[f64], base: &[Residuals]) -> Option<Vec<DVector<f64>>> {
    let p = problem.point(point);
    (problem.targets.iter().zip(base))
        .map(|(t, r)| {
            let (coarser, factor) = t.model.coarser()?;
            let coarse = residuals_of(coarser, t.exp, problem.n, problem.cache, &p).ok()?;
            // ρ = f_exp − f: f − f_coarse = ρ_coarse − ρ
            Some(DVector::from_iterator(
                r.samples.len(),
                r.samples.iter().zip(&coarse.samples).map(|(f, c)| factor * (c - f)),
            ))
        })
        .collect()
}

/// The uncertainty of the fit whose estimate is `estimate` (module doc), from the central
/// linearization `lin` (at the estimate or within 1 % of it); the profiles' sides run in
/// parallel under `par`.
pub(super) fn analyse(problem: Problem, lin: &Linearization, estimate: &[f64], par: Par) -> Uncertainty {
    let k = lin.point.len();
    // the discretization error at the estimate: it changes little over the intervals, and
    // one coarser run per record serves every linearization below
    let delta = discretization_error(problem, &lin.point, &lin.base);
    let mut local = Local::at(problem, lin, delta.as_deref());
    // the likelihood's centre is a Gauss–Newton step from the fit's estimate (a λ < 1 pulls
    // the estimate off it, by several standard errors for K₀): linearized again there, the
    // profiles start from the likelihood's own minimum, where they are nearly quadratic
    let mut recentred: Option<Linearization> = None;
    let mut centre_runs = 0;
    while centre_runs < MAX_RECENTRING {
        let at = recentred.as_ref().unwrap_or(lin);
        let off = (0..k)
            .map(|c| (local.centre[c] - at.point[c].ln()).abs() / local.cov[(c, c)].max(0.0).sqrt())
            .fold(0.0, f64::max);
        let point: Vec<f64> = local.centre.iter().map(|u| u.exp()).collect();
        // (a zero variance gives NaN: not far)
        let far = off > RECENTRE_TOLERANCE;
        if !far || !problem.inside(&point) || !problem.admissible(&point) {
            break;
        }
        let Ok(next) = problem.linearize(&point, true, par) else {
            break;
        };
        centre_runs += 1;
        local = Local::at(problem, &next, delta.as_deref());
        recentred = Some(next);
    }
    let lin = recentred.as_ref().unwrap_or(lin);
    let centre: Vec<f64> = local.centre.iter().map(|u| u.exp()).collect();
    let profiles_from_estimate = !problem.inside(&centre) || !problem.admissible(&centre);
    if profiles_from_estimate {
        local.anchor_at(lin);
    }
    let profile = Profile { problem, local: &local };
    let se_u: Vec<f64> = (0..k).map(|c| local.cov[(c, c)].max(0.0).sqrt()).collect();
    let sides = map_indexed(2 * k, par, |i| {
        let (c, sign) = (i / 2, if i % 2 == 0 { -1.0 } else { 1.0 });
        profile.side(c, sign, se_u[c])
    });
    let mut parameters = BTreeMap::new();
    for (c, name) in problem.names.iter().enumerate() {
        let (lo, hi) = (sides[2 * c].0, sides[2 * c + 1].0);
        let value = |b: Bound| match b {
            Bound::At(u) => Some(u.exp()),
            _ => None,
        };
        let shift = local.shift.as_ref().map(|s| estimate[c] * s[c].exp_m1());
        parameters.insert(
            name.clone(),
            ParameterUncertainty {
                estimate: estimate[c],
                std_error: estimate[c] * local.se_noise[c],
                profile_95: [value(lo), value(hi)],
                discretization_shift: shift,
                verdict: format!(
                    "{}{}",
                    verdict(name, estimate[c], lo, hi),
                    budget(name, shift, estimate[c] * local.se_noise[c])
                ),
            },
        );
    }
    let correlation = (0..k)
        .map(|a| {
            (0..k)
                .map(|b| local.noise_cov[(a, b)] / (local.se_noise[a] * local.se_noise[b]))
                .collect()
        })
        .collect();
    let records = (lin.base.iter().zip(&local.noise).enumerate())
        .map(|(m, (r, n))| RecordNoise {
            samples: r.samples.len(),
            sigma_n: (local.centre_residuals[m].iter().map(|x| x * x).sum::<f64>() / r.samples.len().max(1) as f64)
                .sqrt(),
            noise_absolute_n: local.variance[m].0.sqrt(),
            noise_relative: local.variance[m].1.sqrt(),
            lag1_autocorrelation: n.1,
            effective_samples: r.samples.len() as f64 * (1.0 - n.1) / (1.0 + n.1),
            discretization_rms_n: (delta.as_ref()).map(|d| d[m].norm() / (r.samples.len() as f64).sqrt()),
        })
        .collect();
    let coarser_model = (problem.targets.first())
        .and_then(|t| t.model.coarser())
        .map(|(m, f)| (m.describe(), f));
    let record_agreement = record_agreement(problem, lin, &local.variance);
    Uncertainty {
        parameters,
        basis: UncertaintyBasis {
            records,
            coarser_model,
            record_agreement,
            centre: (problem.names.iter().cloned())
                .zip(local.centre.iter().map(|u| u.exp()))
                .collect(),
            threshold: CHI2_1_95,
            correlation,
            covariance_log: (0..k).map(|a| (0..k).map(|b| local.cov[(a, b)]).collect()).collect(),
            parameters: problem.names.to_vec(),
            priors: (problem.names.iter().zip(problem.priors))
                .filter_map(|(n, p)| p.map(|(mu, s)| (n.clone(), (mu.exp(), s))))
                .collect(),
            profile_runs: sides.iter().map(|s| s.1).sum(),
            centre_linearizations: centre_runs,
            profiles_from_estimate,
        },
    }
}

/// The model's loads f = f_exp − ρ at a record's samples, for its variance function.
fn model_loads(target: &super::Target, residuals: &Residuals) -> Vec<f64> {
    (target.exp.points.iter().zip(&residuals.samples))
        .map(|(p, rho)| p.1 - rho)
        .collect()
}

/// Each record's own linearized estimate at `lin` and the homogeneity statistic Q of a
/// joint fit (module doc); None for one record.
fn record_agreement(problem: Problem, lin: &Linearization, variance: &[(f64, f64)]) -> Option<RecordAgreement> {
    let (k, records) = (lin.point.len(), lin.base.len());
    if records < 2 || k == 0 {
        return None;
    }
    let u_lin = DVector::from_vec(logs(&lin.point));
    let mut own = Vec::with_capacity(records);
    for (m, (t, (r, d))) in problem.targets.iter().zip(lin.base.iter().zip(&lin.d)).enumerate() {
        let n = r.samples.len();
        let w = noise_weights(variance[m], &model_loads(t, r));
        let jac = DMatrix::from_fn(n, k, |i, j| w[i] * d.samples[j][i]);
        let rho = DVector::from_iterator(n, (0..n).map(|i| w[i] * r.samples[i]));
        let z = least_squares(&jac, &rho);
        let e: Vec<f64> = (&rho + &jac * &z).iter().copied().collect();
        let r1 = lag1_autocorrelation(&e);
        let sigma2 = e.iter().map(|x| x * x).sum::<f64>() / n.saturating_sub(k).max(1) as f64;
        let a = (1.0 + r1) / (1.0 - r1) * sigma2;
        // a record with no residual (a noise-free copy of the model) has no own noise
        if a.is_nan() || a <= 0.0 {
            return None;
        }
        own.push((&u_lin + z, jac.transpose() * &jac / a));
    }
    // the information-weighted mean ū and Q = Σ (u_m − ū)ᵀ I_m (u_m − ū)
    let total: DMatrix<f64> = own.iter().fold(DMatrix::zeros(k, k), |acc, (_, i)| acc + i);
    let weighted: DVector<f64> = own.iter().fold(DVector::zeros(k), |acc, (u, i)| acc + i * u);
    let mean = total.clone().pseudo_inverse(1e-12 * total.norm()).ok()? * weighted;
    let statistic: f64 = own
        .iter()
        .map(|(u, i)| {
            let du = u - &mean;
            du.dot(&(i * &du))
        })
        .sum();
    let degrees_of_freedom = k * (records - 1);
    Some(RecordAgreement {
        per_record: own
            .iter()
            .map(|(u, _)| (problem.names.iter().cloned()).zip(u.iter().map(|x| x.exp())).collect())
            .collect(),
        statistic,
        degrees_of_freedom,
        threshold_99: chi2_99(degrees_of_freedom),
    })
}

/// The sentence of the error budget: the discretization shift against the noise's 1.96
/// standard errors, and which dominates (empty when the shift was not estimated).
fn budget(name: &str, shift: Option<f64>, std_error: f64) -> String {
    let unit = symbol_and_unit(name).1;
    shift.map_or(String::new(), |s| {
        let noise = 1.96 * std_error;
        let dominant = if s.abs() > noise { "discretization" } else { "noise" };
        format!(
            "; discretization shift {} {unit} (Richardson) against the noise's 1.96 standard errors {} {unit}: \
             the {dominant} dominates",
            sig(s),
            sig(noise)
        )
    })
}

/// `points` (opening, load) with independent multiplicative Gaussian noise of relative
/// standard deviation `sigma_rel` on the load (the noise model of the synthetic records of
/// `../shared/data`), reproducible by `seed`.
pub fn with_noise(points: &[(f64, f64)], sigma_rel: f64, seed: u64) -> Vec<(f64, f64)> {
    let mut rng = crate::geometry::SplitMix64(seed);
    points
        .iter()
        .map(|&(d, f)| (d, f * (1.0 + sigma_rel * rng.gaussian())))
        .collect()
}

impl Uncertainty {
    /// The same intervals with the estimates `estimate` (by the fit's parameter order) of
    /// another fit on the same records (a sweep's other λ: the likelihood does not depend
    /// on λ, module doc); the verdicts re-read.
    pub fn with_estimate(&self, estimate: &[f64]) -> Self {
        let mut u = self.clone();
        for (name, &e) in self.basis.parameters.iter().zip(estimate) {
            if let Some(p) = u.parameters.get_mut(name) {
                let ratio = e / p.estimate;
                p.std_error *= ratio;
                p.discretization_shift = p.discretization_shift.map(|s| s * ratio);
                p.estimate = e;
                let bound = |v: Option<f64>| v.map_or(Bound::Unbounded, |x| Bound::At(x.ln()));
                p.verdict = format!(
                    "{}{}",
                    verdict(name, e, bound(p.profile_95[0]), bound(p.profile_95[1])),
                    budget(name, p.discretization_shift, p.std_error)
                );
            }
        }
        u
    }
}

#[cfg(test)]
mod tests {
    use super::super::stand_in::StandIn;
    use super::super::{fit, CcdKind, Factor, FitOptions, Region, RunCache, Scale, Target};

    /// A stand-in forward model with a direction the record barely bounds: P(δ) = a δ −
    /// 20 b δ³ + 10⁻⁴ ln c δ², whose load moves by 10⁻⁴ N per unit of ln c against the
    /// record's 1 % noise.
    const FLAT_THIRD: StandIn = StandIn {
        names: &["a", "b", "c"],
        load: |p, d| p[0] * d - 20.0 * p[1] * d.powi(3) + 1e-4 * p[2].ln() * d * d,
        upper: None,
    };

    /// The uncertainty of a fit of `model` (face-centred design over the log-coded `ranges`,
    /// λ = 1) to its own curve at `truth` with 1 % noise drawn from `seed`.
    fn fit_stand_in(model: &StandIn, truth: &[f64], ranges: &[(&str, [f64; 2])], seed: u64) -> Uncertainty {
        let pts: Vec<(f64, f64)> = StandIn::openings()
            .skip(1)
            .map(|d| (d, (model.load)(truth, d)))
            .collect();
        let exp = super::super::TargetCurve::new(with_noise(&pts, 0.01, seed)).unwrap();
        let factors = ranges.iter().map(|(n, r)| Factor::new(n, *r, Scale::Log)).collect();
        let opts = FitOptions {
            kind: CcdKind::FaceCentred,
            par: Par::Seq,
            ..FitOptions::new(Region::from_factors(factors).unwrap())
        };
        let targets = [Target { model, exp: &exp }];
        let r = fit(&targets, 1.0, &opts, &RunCache::with_store(None), &|| ()).unwrap();
        r.uncertainty.expect("the uncertainty asked for")
    }

    /// The Gauss–Newton step of the flat direction c runs its linearized centre far outside
    /// the search box (ln c of order 10³: the noise's projection over a sensitivity of 10⁻⁴):
    /// the profiles start from the estimate instead, so a and b, which the record determines,
    /// still get bounds around the truth (with the centre outside, every side ended without a
    /// run, all unbounded), and c stays unbounded.
    #[test]
    fn a_centre_outside_the_search_box_profiles_from_the_estimate() {
        let (a, b) = (100.0, 1.0);
        let ranges = [("a", [80.0, 125.0]), ("b", [0.5, 2.0]), ("c", [0.5, 2.0])];
        let u = fit_stand_in(&FLAT_THIRD, &[a, b, 1.0], &ranges, 3);
        println!("centre {:?}, {} profile runs", u.basis.centre, u.basis.profile_runs);
        assert!(u.basis.profiles_from_estimate, "{:?}", u.basis.centre);
        assert!(u.basis.profile_runs > 0);
        for (name, truth) in [("a", a), ("b", b)] {
            let [lo, hi] = u.parameters[name].profile_95;
            let (lo, hi) = (lo.expect(name), hi.expect(name));
            assert!(lo < truth && truth < hi, "{name}: [{lo}, {hi}] against {truth}");
        }
        assert_eq!(u.parameters["c"].profile_95, [None, None]);
    }

    /// A parameter whose law ends inside the search box (c ≤ 1.05, as a bridging exponent
    /// stops at its range's end) and which the record bounds only loosely: its upper profile
    /// ends where the law does, and the verdict says so instead of blaming the runs.
    #[test]
    fn a_profile_that_walks_off_the_law_says_where_it_ends() {
        const LIMITED: StandIn = StandIn {
            names: &["a", "c"],
            load: |p, d| p[0] * d - 20.0 * d.powi(3) + p[1].ln() * d * d,
            upper: Some(("c", 1.05)),
        };
        let u = fit_stand_in(&LIMITED, &[100.0, 1.0], &[("a", [80.0, 125.0]), ("c", [0.6, 1.0])], 5);
        let c = &u.parameters["c"];
        println!("c = {} ± {}: {}", c.estimate, c.std_error, c.verdict);
        assert!(c.estimate <= 1.05, "{}", c.estimate);
        // the linearized centre (c ≈ 1.22) lies where the law does not exist
        assert!(u.basis.profiles_from_estimate, "{:?}", u.basis.centre);
        assert_eq!(c.profile_95[1], None);
        assert!(
            c.verdict.contains("the law does not exist beyond 1.050"),
            "{}",
            c.verdict
        );
        assert!(!c.verdict.contains("runs fail"), "{}", c.verdict);
    }

    use super::*;

    /// The variance function recovers the noise it is fitted to: relative (multiplicative,
    /// as the synthetic records), absolute (a load cell) and both. N = 4000 samples on a
    /// load ramp; the least-squares estimate of a variance from e² has a relative standard
    /// error of about √(2/N)·(a few, for the regression on f²) ≈ 5 %, so 20 % is 4 of them.
    #[test]
    fn variance_function_recovers_relative_and_absolute_noise() {
        let f: Vec<f64> = (0..4000).map(|i| 1000.0 * i as f64 / 3999.0).collect();
        let mut rng = crate::geometry::SplitMix64(7);
        let mut draw = |abs: f64, rel: f64| -> Vec<f64> {
            f.iter()
                .map(|x| (abs * abs + rel * rel * x * x).sqrt() * rng.gaussian())
                .collect()
        };
        let close = |got: f64, want: f64| (got / want - 1.0).abs() < 0.2;
        let (a, b) = variance_function(&draw(0.0, 0.015), &f);
        assert!(
            close(b.sqrt(), 0.015) && a.sqrt() < 0.2 * 0.015 * 1000.0,
            "relative: √α {}, √β {}",
            a.sqrt(),
            b.sqrt()
        );
        let (a, b) = variance_function(&draw(2.0, 0.0), &f);
        assert!(
            close(a.sqrt(), 2.0) && b.sqrt() * 1000.0 < 0.2 * 2.0 * 4.0,
            "absolute: √α {}, √β {}",
            a.sqrt(),
            b.sqrt()
        );
        let (a, b) = variance_function(&draw(5.0, 0.01), &f);
        assert!(
            close(a.sqrt(), 5.0) && close(b.sqrt(), 0.01),
            "both: √α {}, √β {}",
            a.sqrt(),
            b.sqrt()
        );
        // weights: 1/√v relative to the mean variance, the zero-load samples at the floor
        let w = noise_weights((0.0, 1e-4), &f);
        let mean: f64 = f.iter().map(|x| 1e-4 * x * x).sum::<f64>() / f.len() as f64;
        assert!((w[3999] - (mean / (1e-4 * 1e6)).sqrt()).abs() < 1e-12);
        assert!((w[0] - (mean / 1e-2).sqrt()).abs() < 1e-9 * w[0]);
        assert_eq!(noise_weights((0.0, 0.0), &f)[10], 1.0);
    }

    #[test]
    fn lag1_autocorrelation_of_known_series() {
        // alternating signs: negative, clipped to 0; a constant: 1 − 1/N, clipped to 0.95
        let alt: Vec<f64> = (0..100).map(|i| if i % 2 == 0 { 1.0 } else { -1.0 }).collect();
        assert_eq!(lag1_autocorrelation(&alt), 0.0);
        assert_eq!(lag1_autocorrelation(&[1.0; 100]), MAX_AUTOCORRELATION);
        // an AR(1) series with φ = 0.5 from a fixed pseudo-random sequence: r₁ ≈ 0.5 within
        // its sampling error √((1 − φ²)/N) ≈ 0.009 for N = 10⁴ (4 standard errors allowed)
        let mut rng = crate::geometry::SplitMix64(12345);
        let (mut x, mut e) = (0.0, Vec::new());
        for _ in 0..10_000 {
            x = 0.5 * x + rng.gaussian();
            e.push(x);
        }
        assert!(
            (lag1_autocorrelation(&e) - 0.5).abs() < 0.036,
            "{}",
            lag1_autocorrelation(&e)
        );
        // N_eff of white noise is N within the same sampling error
        let white: Vec<f64> = (0..10_000).map(|_| rng.gaussian()).collect();
        assert!((effective_samples(&white) / 1e4 - 1.0).abs() < 0.08);
    }

    #[test]
    fn verdicts_name_the_bounded_sides() {
        let v = verdict("k0_i", 2468.0, Bound::At(1800f64.ln()), Bound::Unbounded);
        assert!(v.starts_with("K₀ ≥ 1800 N/mm³ (not bounded above by the data"), "{v}");
        let v = verdict("tau_i", 11.5, Bound::At(11.3f64.ln()), Bound::At(11.7f64.ln()));
        assert!(
            v.contains("τ_cr in [11.30, 11.70] MPa") && v.contains("determined by the data"),
            "{v}"
        );
        let v = verdict("k0_i", 2468.0, Bound::Unbounded, Bound::RunsFail(5000f64.ln()));
        assert!(v.contains("not identifiable") && v.contains("fail beyond 5000"), "{v}");
        let v = verdict(
            "bridge_exponent",
            4.9,
            Bound::At(2.53f64.ln()),
            Bound::LawEnds(5f64.ln()),
        );
        assert!(v.starts_with("n ≥ 2.530 (not bounded above"), "{v}");
        assert!(v.ends_with("; the law does not exist beyond 5.000"), "{v}");
        let v = verdict("tau_bridge", 2.0, Bound::At(1.5f64.ln()), Bound::At(2.5f64.ln()));
        assert!(v.starts_with("τ₂ in [1.500, 2.500] MPa"), "{v}");
        // the width is the interval's, about its own centre, also for an estimate outside it
        let v = verdict("k0_i", 15582.0, Bound::At(2254f64.ln()), Bound::At(3024f64.ln()));
        assert!(
            v.contains("(95 %, ±15 %): poorly determined") && v.contains("lies outside it"),
            "{v}"
        );
    }

    /// The whitening T satisfies TᵀT = a Σ⁻¹ for Σ = a I + ΔΔᵀ: checked on a 3-vector.
    #[test]
    fn whitening_inverts_the_discretization_covariance() {
        let delta = DVector::from_vec(vec![0.3, -0.1, 0.2]);
        let a = 0.05;
        let w = Whitening::new(delta.clone(), a).unwrap();
        let t = DMatrix::from_columns(
            &(0..3)
                .map(|i| w.apply(&DMatrix::identity(3, 3).column(i).into_owned()))
                .collect::<Vec<_>>(),
        );
        let sigma = DMatrix::identity(3, 3) * a + &delta * delta.transpose();
        let lhs = t.transpose() * &t;
        let rhs = sigma.try_inverse().unwrap() * a;
        assert!((lhs - rhs).amax() < 1e-12);
    }
}
