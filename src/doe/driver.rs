//! The fit over k = 2…5 factors (any law parameters, by name): sequential central
//! composite designs, response surfaces and the argmin refinement, with every forward run
//! cached for the whole process.
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use serde::Serialize;

use super::design::quadratic_terms;
use super::refine::{
    gauss_newton, log_priors, nelder_mead, objective, residuals_of, search_box, Derivatives, GaussNewtonOutcome,
    GaussNewtonReport, Linearization, Prior, Problem, Refinement, Target,
};
use super::starts::{
    distinct_best, halton_screen, RefinementStart, MAX_STARTS, MIN_START_DISTANCE, SCREEN_RUNS_PER_FACTOR,
};
use super::uncertainty::{analyse, Uncertainty};
use super::{
    Canonical, Ccd, CcdKind, Core, ForwardModel, ObjectiveParts, ParamVector, QuadraticSurface, Region, RunStore,
    StationaryKind,
};
use crate::error::InputError;
use crate::par::{join, map_indexed, Par};
use crate::solver::{Curve, RunError};

/// Most openings n of Eq. 5.2 (a record has fewer samples than this in any real test; the
/// comparison costs O(n) per run).
pub const MAX_POINTS: usize = 100_000;

/// Controls of a fit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitOptions {
    /// Initial region (coded ±1): the factors, by law parameter name, and their ranges.
    pub region: Region,
    /// Design variant.
    pub kind: CcdKind,
    /// Factorial core of the design (the smallest resolution V one by default).
    pub core: Core,
    /// Centre replicates (≥ 1; the model is deterministic, so replicates only weigh the centre).
    pub centre: usize,
    /// Displacements n of Eq. 5.2. Requirement: ≥ 10.
    pub n_points: usize,
    /// Budget of forward runs for the designs (sequential RSM stops when it is spent).
    pub max_design_runs: usize,
    /// How the surface optimum is refined.
    pub refinement: Refinement,
    /// How the Gauss–Newton refinement differentiates.
    pub derivatives: Derivatives,
    /// Nelder–Mead iterations of the refinement.
    pub refine_iterations: u64,
    /// Gauss–Newton refinements from distinct starts (1: from the surface optimum alone;
    /// more: a space-filling screen of the given ranges supplies the others, module doc of
    /// `starts`). Requirement: 1 ≤ starts ≤ 16, more than 1 only with Gauss–Newton.
    pub starts: usize,
    /// Estimate the uncertainty of the refined optimum (module doc of `uncertainty`).
    pub uncertainty: bool,
    /// Gaussian priors on ln θ of some factors (module doc of `refine`).
    pub priors: Vec<Prior>,
    /// Design points serial or in parallel.
    #[serde(skip)]
    pub par: Par,
}

impl FitOptions {
    /// Defaults around `region`: rotatable CCD with the default core, one centre point,
    /// n = 100, a budget of 3 designs (27 runs for two factors), the Gauss–Newton refinement
    /// with the uncertainty (for Nelder–Mead 60 iterations per factor beyond the first, 60
    /// for two factors) from the surface optimum alone, no priors.
    pub fn new(region: Region) -> Self {
        let k = region.dim();
        let runs = Ccd::new(CcdKind::Rotatable, k, Core::Auto, 1).map_or(0, |d| d.runs());
        Self {
            region,
            kind: CcdKind::Rotatable,
            core: Core::Auto,
            centre: 1,
            n_points: 100,
            max_design_runs: 3 * runs,
            refinement: Refinement::GaussNewton,
            derivatives: Derivatives::Direct,
            refine_iterations: 60 * k.saturating_sub(1).max(1) as u64,
            starts: 1,
            uncertainty: true,
            priors: Vec::new(),
            par: Par::default(),
        }
    }

    /// The design of these options.
    ///
    /// # Errors
    /// [`Ccd::new`]'s.
    pub fn design(&self) -> Result<Ccd, InputError> {
        Ccd::new(self.kind, self.region.dim(), self.core, self.centre)
    }

    /// Checks the ranges (again: the region's fields are public), the design and the budget.
    ///
    /// # Errors
    /// [`InputError::Requirement`] naming the field.
    pub fn validate(&self) -> Result<(), InputError> {
        Region::from_factors(self.region.factors.clone()).map_err(|e| InputError::Requirement {
            field: "region",
            requirement: "0 < lo < hi for every factor",
            value: e.to_string(),
        })?;
        InputError::require(
            (1..=100).contains(&self.centre),
            "centre",
            "1 ≤ centre points ≤ 100",
            self.centre,
        )?;
        InputError::require(
            (10..=MAX_POINTS).contains(&self.n_points),
            "n_points",
            "10 ≤ n ≤ 100000",
            self.n_points,
        )?;
        if self.region.dim() > 1 {
            let design = self.design()?;
            InputError::require(
                self.max_design_runs >= design.runs(),
                "max_design_runs (--max-runs)",
                "≥ the runs of one design (n_f factorial + 2k axial + centre points)",
                format!(
                    "{} runs, but one design over {} factors takes {} ({} + {} + {})",
                    self.max_design_runs,
                    design.factors,
                    design.runs(),
                    design.factorial_points(),
                    2 * design.factors,
                    design.centre
                ),
            )?;
        }
        InputError::require(
            self.refine_iterations <= 10_000,
            "refine_iterations",
            "≤ 10000",
            self.refine_iterations,
        )?;
        InputError::require(
            (1..=MAX_STARTS).contains(&self.starts),
            "starts",
            "1 ≤ refinement starts ≤ 16",
            self.starts,
        )?;
        InputError::require(
            self.starts == 1 || self.refinement == Refinement::GaussNewton,
            "refinement",
            "gauss-newton with several starts (Nelder–Mead refines the surface optimum alone)",
            format!("{} starts with nelder-mead", self.starts),
        )?;
        // each refinement sets the priors' weight w = Y₀/N_eff at its own start (module doc
        // of `refine`): the penalized objectives of different starts are not comparable
        InputError::require(
            self.starts == 1 || self.priors.is_empty(),
            "starts",
            "one start with priors (each start would weigh the priors by its own Y)",
            format!("{} starts with {} prior(s)", self.starts, self.priors.len()),
        )?;
        let names = self.region.names();
        for (i, p) in self.priors.iter().enumerate() {
            p.validate()?;
            InputError::require(
                names.contains(&p.name),
                "prior",
                "a prior on a fitted parameter (a design factor)",
                format!("{} (the factors: {})", p.name, names.join(", ")),
            )?;
            InputError::require(
                self.priors[..i].iter().all(|q| q.name != p.name),
                "prior",
                "at most one prior per parameter",
                &p.name,
            )?;
        }
        InputError::require(
            self.priors.is_empty() || self.refinement == Refinement::GaussNewton,
            "refinement",
            "gauss-newton with priors (Nelder–Mead minimizes Eq. 5.2 alone)",
            format!("{} prior(s) with nelder-mead", self.priors.len()),
        )?;
        InputError::require(
            self.region.dim() > 1 || self.refinement == Refinement::GaussNewton,
            "refinement",
            "gauss-newton for one factor (Nelder–Mead refines in the box of a design)",
            "nelder-mead with one factor",
        )
    }
}

/// A cached forward run: the curve, or the run's error.
pub type CachedRun = Result<Arc<Curve>, Arc<RunError>>;

/// Why a design point has no objective value.
#[derive(Clone, Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PointError {
    /// The forward run failed.
    #[error("{0}")]
    Run(Arc<RunError>),
    /// The curve cannot be compared with the experiment.
    #[error(transparent)]
    Compare(#[from] InputError),
    /// The forward run stopped before the record's last opening (its loading does not reach
    /// it): the comparison of Eq. 5.2 needs the whole record.
    #[error(
        "the run ended at {end_mm:.4} mm, {:.4} mm before the record's last opening ({last_mm:.4} mm): \
         raise loading.max_opening_mm or let the fit extend it (the workflow's fit covers the record by itself)",
        last_mm - end_mm
    )]
    EndsEarly {
        /// Largest opening of the run \[mm\].
        end_mm: f64,
        /// Last opening of the record \[mm\].
        last_mm: f64,
    },
}

/// A fit that stopped before a result: the design runs made so far (each failed run with
/// its reason), the notes, and why it stopped. The outputs of a fit are written from it all
/// the same (`design.csv`, `fit.json`), so that the reasons are not lost.
#[derive(Clone, Debug, Serialize)]
pub struct DesignFailure {
    /// λ of the fit.
    pub lambda: f64,
    /// Every design point evaluated, all stages.
    pub design: Vec<DesignPoint>,
    /// What the sequential RSM did up to the stop.
    pub notes: Vec<String>,
    /// Why the fit stopped.
    #[serde(serialize_with = "serialize_display")]
    pub error: InputError,
}

fn serialize_display<S: serde::Serializer>(e: &InputError, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(e)
}

impl From<FitError> for InputError {
    /// The requirement that stopped the fit (the design's runs dropped).
    fn from(e: FitError) -> Self {
        match e {
            FitError::Input(e) => e,
            FitError::Design(f) => f.error,
        }
    }
}

/// Failure of [`fit`] and [`sweep`].
#[derive(Clone, Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// Options or λ outside their ranges (nothing ran).
    #[error(transparent)]
    Input(#[from] InputError),
    /// A design without enough runs for its surface: what ran, with each failure's reason.
    #[error("{}", .0.error)]
    Design(Box<DesignFailure>),
}

/// Key of a cached run: the forward model's identity (model, discretization, loading,
/// base law parameters), the fitted parameters' names and their values' bit patterns.
type RunKey = (u64, Vec<String>, Vec<u64>);

/// Forward runs shared by every fit of a process. The key includes the model's identity, so
/// one cache can serve several models (a ladder, the SSPH and the beam model) without ever
/// returning one model's curve for another. Behind the memory, an optional persistent
/// [`RunStore`] shares the runs across processes and days.
#[derive(Default)]
pub struct RunCache {
    runs: Mutex<HashMap<RunKey, CachedRun>>,
    computed: AtomicUsize,
    hits: AtomicUsize,
    disk: Option<RunStore>,
    disk_hits: AtomicUsize,
}

impl RunCache {
    /// A cache in memory backed by `disk` (memory only for None).
    pub fn with_store(disk: Option<RunStore>) -> Self {
        Self {
            disk,
            ..Self::default()
        }
    }

    /// The curve of `model` for the parameters `p`: from memory, else from the persistent
    /// store, else computed once and stored (failures in memory only).
    pub fn curve(&self, model: &dyn ForwardModel, p: &ParamVector) -> CachedRun {
        self.fetch(model, p, false)
    }

    /// The curve of `model` for `p` with its direct sensitivities to `p`'s parameters
    /// ([`ForwardModel::simulate_with_sensitivities`]): from memory or the persistent store
    /// when a run with them is there, else computed and cached in place of the plain one (the
    /// same curve). None when the model has none.
    pub fn curve_with_sensitivities(&self, model: &dyn ForwardModel, p: &ParamVector) -> Option<CachedRun> {
        model.has_sensitivities().then(|| self.fetch(model, p, true))
    }

    fn fetch(&self, model: &dyn ForwardModel, p: &ParamVector, sensitivities: bool) -> CachedRun {
        let key = (
            model.identity(),
            p.names.clone(),
            p.values.iter().map(|v| v.to_bits()).collect(),
        );
        let cached = self.runs.lock().map(|m| m.get(&key).cloned()).ok().flatten();
        // a failed run fails with or without sensitivities
        if let Some(c) = cached.filter(|c| !sensitivities || c.as_ref().map_or(true, |c| c.sensitivity.is_some())) {
            self.hits.fetch_add(1, Ordering::Relaxed);
            return c;
        }
        let stored = (self.disk.as_ref())
            .and_then(|d| d.get(model, p))
            .filter(|c| !sensitivities || c.sensitivity.is_some());
        if stored.is_some() {
            self.disk_hits.fetch_add(1, Ordering::Relaxed);
        }
        let c = match stored {
            Some(curve) => Ok(Arc::new(curve)),
            None => {
                let run = if sensitivities {
                    model.simulate_with_sensitivities(p)
                } else {
                    model.simulate(p)
                };
                let c = run.map(Arc::new).map_err(Arc::new);
                self.computed.fetch_add(1, Ordering::Relaxed);
                if let (Some(d), Ok(curve)) = (&self.disk, &c) {
                    d.put(model, p, curve);
                }
                c
            }
        };
        if let Ok(mut m) = self.runs.lock() {
            m.insert(key, c.clone());
        }
        c
    }

    /// Forward runs computed so far (misses of memory and disk).
    pub fn forward_runs(&self) -> usize {
        self.computed.load(Ordering::Relaxed)
    }

    /// Requests answered from memory.
    pub fn hits(&self) -> usize {
        self.hits.load(Ordering::Relaxed)
    }

    /// Requests answered from the persistent store.
    pub fn disk_hits(&self) -> usize {
        self.disk_hits.load(Ordering::Relaxed)
    }
}

/// One evaluated design point.
#[derive(Clone, Debug, Serialize)]
pub struct DesignPoint {
    /// Design (stage) index.
    pub stage: usize,
    /// Coded point in its stage's region.
    pub coded: Vec<f64>,
    /// The natural values of the factors.
    #[serde(rename = "parameters")]
    pub params: ParamVector,
    /// E_f, E_p (NaN when the forward run failed).
    pub e_f: f64,
    /// E_p.
    pub e_p: f64,
    /// Y at the fit's λ.
    pub y: f64,
    /// The forward run's error, if it failed.
    pub error: Option<String>,
}

/// One design with its surface.
#[derive(Clone, Debug, Serialize)]
pub struct Stage {
    /// Region of the design.
    pub region: Region,
    /// Surface fitted to its points.
    pub surface: QuadraticSurface,
    /// Its canonical analysis: eigenvalues and axes of the quadratic part, the stationary
    /// point (coded) and its nature (minimum, maximum, saddle or ridge).
    pub canonical: Canonical,
    /// Whether a minimum lies inside the design's extent.
    pub minimum_inside: bool,
}

/// An optimum with its true objective.
#[derive(Clone, Debug, Serialize)]
pub struct Optimum {
    /// The fitted parameters by name (for the paper's fit `tau_i` \[MPa\], `k0_i` \[N/mm³\]).
    #[serde(rename = "parameters")]
    pub params: ParamVector,
    /// Y = λE_f + (1−λ)E_p from a forward run at the point.
    pub y: f64,
    /// E_f.
    pub e_f: f64,
    /// E_p.
    pub e_p: f64,
    /// E_f, E_p and the computed peak of each record of a joint fit, in the order of the
    /// records (empty for one record); `e_f`, `e_p` are their means.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub per_record: Vec<ObjectiveParts>,
}

/// The result of one fit at one λ.
#[derive(Clone, Debug, Serialize)]
pub struct FitResult {
    /// λ of Eq. 5.2.
    pub lambda: f64,
    /// Forward model description.
    pub model: String,
    /// Records fitted jointly (1: a single fit).
    pub records: usize,
    /// The factors (law parameter names), in the order of the coded coordinates.
    pub factors: Vec<String>,
    /// The design of every stage (variant, factors, core, centre points); None for one
    /// factor (no design).
    pub design_kind: Option<Ccd>,
    /// The generator of a fractional core, e.g. `E = ABCD`.
    pub generator: Option<String>,
    /// P_exp (smoothed) and the raw largest sample \[N\].
    pub p_exp_n: f64,
    /// Largest sample of the record \[N\].
    pub p_exp_raw_n: f64,
    /// Every design point, all stages.
    pub design: Vec<DesignPoint>,
    /// The designs.
    pub stages: Vec<Stage>,
    /// Minimum of the last response surface.
    pub surface_optimum: Optimum,
    /// The refinement's optimum on the true objective (Gauss–Newton or Nelder–Mead).
    pub refined: Optimum,
    /// [lo, hi] per factor that the refinement and the profiles searched (`refine::search_box`:
    /// the given ranges and the last design's box, widened by 2 on each side).
    pub search_box: Vec<[f64; 2]>,
    /// What the Gauss–Newton refinement did (None for Nelder–Mead); of the chosen start's
    /// refinement when there are several.
    pub gauss_newton: Option<GaussNewtonReport>,
    /// The screen of a multi-start fit (`FitOptions::starts` > 1): its runs, coded in the
    /// given ranges (those of design 0, whose index they carry). Empty for one start.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub screen: Vec<DesignPoint>,
    /// Every refinement of a multi-start fit: where it started and ended, its Y. Empty for
    /// one start.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub refinement_starts: Vec<RefinementStart>,
    /// Standard errors, 95 % profile intervals and verdicts (`uncertainty`, per parameter)
    /// and their basis (`uncertainty_basis`); None when not asked for or not computable.
    #[serde(flatten)]
    pub uncertainty: Option<Uncertainty>,
    /// The Gaussian priors of the fit (module doc of `refine`).
    pub priors: Vec<Prior>,
    /// What the sequential RSM did.
    pub notes: Vec<String>,
    /// The refined optimum lies outside the ranges the fit was given (an extrapolation the
    /// notes describe; the ranges do not contain what the record supports).
    pub extrapolated: bool,
    /// Forward runs computed in the process so far (cache).
    pub forward_runs: usize,
    /// Requests answered from the memory cache so far.
    pub cache_hits: usize,
    /// Requests answered from the persistent run cache so far.
    pub cache_disk_hits: usize,
    /// Wall time of this fit \[s\].
    pub seconds: f64,
}

/// Where on the ray from the design centre to an inadmissible point the point is put: this
/// fraction of the way from the centre to the admissible boundary (10 % of the distance
/// left as a margin, so that the pulled point's law is not a degenerate one with v_f ≈ v₀).
pub const PULL_MARGIN: f64 = 0.9;

/// The admissible design of coded points `coded` in `region`, in two steps, and how many
/// points each step moved:
///
/// 1. **Positivity.** Every coordinate whose natural value would be ≤ 0 (an axial point of a
///    wide linearly coded range) moves to half the range's lower end.
/// 2. **The law.** A point where the law does not exist (`admissible` false: for the bilinear
///    law v_f ≤ v₀, τ_cr² ≥ 2 G_Ic K₀) moves along the ray from the design centre toward it,
///    to [`PULL_MARGIN`] of the centre's distance to the admissible boundary. The boundary
///    is the first crossing along the ray, found by a scan in 64 steps and 40 bisections
///    (the admissible set need not be convex in the coded variables). A centre that is not
///    admissible itself leaves the points as they are: their runs fail with the law's
///    reason.
///
/// The surface is fitted at the moved coded points.
fn admissible_design(
    region: &Region,
    coded: &[Vec<f64>],
    admissible: &dyn Fn(&[f64]) -> bool,
) -> (Vec<Vec<f64>>, [usize; 2]) {
    let lower: Vec<f64> = region.factors.iter().map(|f| 0.5 * f.range[0]).collect();
    let floor = region.coded(&lower);
    let centre_ok = admissible(&region.natural(&vec![0.0; region.dim()]));
    let ok = |x: &[f64]| admissible(&region.natural(x));
    let mut moved = [0, 0];
    let points = coded
        .iter()
        .map(|x| {
            let p = region.natural(x);
            let mut y = x.clone();
            for c in 0..y.len() {
                if p[c] <= 0.0 {
                    y[c] = floor[c];
                }
            }
            moved[0] += usize::from(&y != x);
            if !centre_ok || ok(&y) {
                return y;
            }
            let at = |t: f64| -> Vec<f64> { y.iter().map(|v| t * v).collect() };
            const SCAN: usize = 64;
            let first_out = (1..=SCAN)
                .map(|k| k as f64 / SCAN as f64)
                .find(|&t| !ok(&at(t)))
                .unwrap_or(1.0);
            let (mut lo, mut hi) = (first_out - 1.0 / SCAN as f64, first_out);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if ok(&at(mid)) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            moved[1] += 1;
            at(PULL_MARGIN * lo)
        })
        .collect();
    (points, moved)
}

/// Why the law at `p` does not exist for some record, None when it does for all.
fn inadmissible(targets: &[Target], p: &ParamVector) -> Option<RunError> {
    targets.iter().find_map(|t| t.model.admissible(p).err())
}

/// [`admissible_design`] for the records' laws, with the notes of design `stage` describing
/// what moved (the law's reason for the first point step 2 moved).
fn stage_design(targets: &[Target], region: &Region, coded: &[Vec<f64>], stage: usize) -> (Vec<Vec<f64>>, Vec<String>) {
    let names = region.names();
    let admissible = |p: &[f64]| inadmissible(targets, &ParamVector::new(&names, p)).is_none();
    let (points, [positive, law]) = admissible_design(region, coded, &admissible);
    let mut notes = Vec::new();
    if positive > 0 {
        notes.push(format!(
            "design {stage}: {positive} point(s) beyond a parameter ≤ 0 pulled in to half the range's lower end"
        ));
    }
    if law > 0 {
        let why = coded
            .iter()
            .map(|x| ParamVector::new(&names, &region.natural(x)))
            .find_map(|p| inadmissible(targets, &p))
            .map_or(String::new(), |e| format!(" (e.g. {e})"));
        notes.push(format!(
            "design {stage}: {law} point(s) where the law is not admissible pulled in along the ray from the \
             design centre to {:.0} % of the way to the admissible boundary{why}",
            100.0 * PULL_MARGIN
        ));
    }
    (points, notes)
}

/// The error of design `stage` with too few successful runs among its `total`: how many
/// failed, and the most common reason. Messages are grouped by their text with the numbers
/// left out; runs that ended before the record's last opening form one group, reported with
/// the largest shortfall and what to raise.
fn too_few_runs(failures: &[&PointError], total: usize, stage: usize, k: usize) -> InputError {
    InputError::Requirement {
        field: "design",
        requirement: "at least (k+1)(k+2)/2 design runs with values for the quadratic surface (Eq. 5.1)",
        value: format!(
            "{} of {total} runs of design {stage} failed{}; {} needed for k = {k}",
            failures.len(),
            most_common_failure(failures),
            quadratic_terms(k)
        ),
    }
}

/// The design error when the runs that succeeded are enough in number but leave the
/// quadratic undetermined (`surface_error`: the surface fit's own), e.g. a face of the
/// design whose runs all failed.
fn undetermined_surface(failures: &[&PointError], total: usize, stage: usize, surface_error: InputError) -> InputError {
    InputError::Requirement {
        field: "design",
        requirement: "design runs whose values determine every term of the quadratic surface (Eq. 5.1)",
        value: format!(
            "{} of {total} runs of design {stage} failed{}, and the others do not determine it ({surface_error})",
            failures.len(),
            most_common_failure(failures)
        ),
    }
}

/// The coded point of the lowest Y among the runs of design `stage` (its centre if none).
fn best_point(design: &[DesignPoint], stage: usize, k: usize) -> Vec<f64> {
    (design.iter())
        .filter(|d| d.stage == stage && d.y.is_finite())
        .min_by(|a, b| a.y.total_cmp(&b.y))
        .map_or_else(|| vec![0.0; k], |d| d.coded.clone())
}

/// "; most common (n runs): reason" of failed design runs (empty for none).
fn most_common_failure(failures: &[&PointError]) -> String {
    let shape = |e: &PointError| match e {
        PointError::EndsEarly { .. } => "ends early".to_string(),
        e => e
            .to_string()
            .chars()
            .filter(|c| !c.is_ascii_digit() && *c != '.')
            .collect::<String>(),
    };
    let mut groups: Vec<(String, Vec<&PointError>)> = Vec::new();
    for &e in failures {
        let s = shape(e);
        match groups.iter_mut().find(|g| g.0 == s) {
            Some(g) => g.1.push(e),
            None => groups.push((s, vec![e])),
        }
    }
    groups.iter().max_by_key(|g| g.1.len()).map_or(String::new(), |(_, g)| {
        let short = g
            .iter()
            .filter_map(|e| match e {
                PointError::EndsEarly { end_mm, last_mm } => Some((last_mm - end_mm, *last_mm)),
                _ => None,
            })
            .reduce(|a, b| if b.0 > a.0 { b } else { a });
        match short {
            Some((short, last)) => format!(
                "; most common ({} runs): ended up to {short:.4} mm before the record's last opening \
                 ({last:.4} mm): raise loading.max_opening_mm or let the fit extend it",
                g.len()
            ),
            None => format!("; most common ({} runs): {}", g.len(), g[0]),
        }
    })
}

/// Objective parts at the parameters `p`: the mean over the records of E_f and of E_p (Y is
/// then the mean of the records' Y, each weighted equally), and each record's; or why
/// there are none.
fn evaluate(
    targets: &[Target],
    n: usize,
    cache: &RunCache,
    p: &ParamVector,
) -> Result<(ObjectiveParts, Vec<ObjectiveParts>), PointError> {
    let per_record = targets
        .iter()
        .map(|t| {
            let r = residuals_of(t.model, t.exp, n, cache, p)?;
            Ok(ObjectiveParts {
                e_f: objective(std::slice::from_ref(&r), 1.0),
                e_p: objective(std::slice::from_ref(&r), 0.0),
                p_num: r.p_num,
            })
        })
        .collect::<Result<Vec<_>, PointError>>()?;
    let m = per_record.len().max(1) as f64;
    let mean = ObjectiveParts {
        e_f: per_record.iter().map(|o| o.e_f).sum::<f64>() / m,
        e_p: per_record.iter().map(|o| o.e_p).sum::<f64>() / m,
        p_num: per_record.first().map_or(f64::NAN, |o| o.p_num),
    };
    Ok((mean, per_record))
}

/// The design points of `stage` with their objective values at `lambda`, or the reason
/// each failed.
fn design_points(
    stage: usize,
    coded: &[Vec<f64>],
    natural: &[ParamVector],
    parts: &[Result<ObjectiveParts, PointError>],
    lambda: f64,
) -> Vec<DesignPoint> {
    parts
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let (e_f, e_p, y, error) = match r {
                Ok(o) => (o.e_f, o.e_p, o.y(lambda), None),
                Err(e) => (f64::NAN, f64::NAN, f64::NAN, Some(e.to_string())),
            };
            DesignPoint {
                stage,
                coded: coded[i].clone(),
                params: natural[i].clone(),
                e_f,
                e_p,
                y,
                error,
            }
        })
        .collect()
}

/// Every factor of `region` a parameter of `model`'s law.
fn check_factors(model: &dyn ForwardModel, region: &Region) -> Result<(), InputError> {
    let names = model.parameter_names();
    for f in &region.factors {
        InputError::require(
            names.contains(&f.name),
            "factor",
            "a parameter of the law",
            format!("'{}' (the law's parameters: {})", f.name, names.join(", ")),
        )?;
    }
    Ok(())
}

/// The checks of a fit's inputs shared by [`fit`] and [`sweep`]: the options, at least one
/// record, every factor a parameter of every record's law.
fn check_inputs(targets: &[Target], opts: &FitOptions) -> Result<(), InputError> {
    opts.validate()?;
    InputError::require(!targets.is_empty(), "records", "at least one record to fit", 0)?;
    targets.iter().try_for_each(|t| check_factors(t.model, &opts.region))
}

/// What the sequential designs of [`fit`] leave for the refinement.
struct Designs {
    /// The refinement's start (natural values): the last surface's minimum, pulled in.
    start: Vec<f64>,
    /// The last design's box (Nelder–Mead's bound).
    box_region: Region,
    /// Every design point.
    design: Vec<DesignPoint>,
    /// The designs with their surfaces.
    stages: Vec<Stage>,
}

/// The sequential response-surface designs of [`fit`] (§5.1): designs until the surface
/// has a minimum inside its region or the budget is spent. `Err` holds the design failure.
fn sequential_designs(
    targets: &[Target],
    lambda: f64,
    opts: &FitOptions,
    cache: &RunCache,
    progress: &(dyn Fn() + Sync),
    notes: &mut Vec<String>,
) -> Result<Designs, FitError> {
    let ccd = opts.design()?;
    let (k, names) = (opts.region.dim(), opts.region.names());
    let named = |p: &[f64]| ParamVector::new(&names, p);
    let mut region = opts.region.clone();
    let (mut design, mut stages) = (Vec::new(), Vec::<Stage>::new());
    if let Some(g) = ccd.generator() {
        notes.push(format!("design core: 2^({k}−1) half fraction, {g} (resolution V)"));
    }
    let coded_ccd = ccd.points();
    let extent = ccd.extent();
    let mut runs_used = 0;
    let surface_x = loop {
        let stage = stages.len();
        let (coded, pulled) = stage_design(targets, &region, &coded_ccd, stage);
        notes.extend(pulled);
        let natural: Vec<ParamVector> = coded.iter().map(|x| named(&region.natural(x))).collect();
        let parts = map_indexed(natural.len(), opts.par, |i| {
            let r = evaluate(targets, opts.n_points, cache, &natural[i]).map(|(mean, _)| mean);
            progress();
            r
        });
        runs_used += natural.len();
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        let failures: Vec<&PointError> = parts.iter().filter_map(|r| r.as_ref().err()).collect();
        for (i, d) in design_points(stage, &coded, &natural, &parts, lambda)
            .into_iter()
            .enumerate()
        {
            if d.error.is_none() {
                xs.push(coded[i].clone());
                ys.push(d.y);
            }
            design.push(d);
        }
        let surface = if xs.len() < quadratic_terms(k) {
            Err(too_few_runs(&failures, parts.len(), stage, k))
        } else {
            QuadraticSurface::fit(&xs, &ys).map_err(|e| undetermined_surface(&failures, parts.len(), stage, e))
        };
        let surface = match (surface, stages.last()) {
            (Ok(surface), _) => surface,
            // a later design that failed (its region reaches where runs fail): the previous
            // design's best point starts the refinement, as when the budget is spent
            (Err(error), Some(previous)) => {
                notes.push(format!(
                    "design {stage} stopped: {error}; the best point of design {} starts the refinement",
                    stage - 1
                ));
                region = previous.region.clone();
                break best_point(&design, stage - 1, k);
            }
            (Err(error), None) => {
                return Err(FitError::Design(Box::new(DesignFailure {
                    lambda,
                    design,
                    notes: std::mem::take(notes),
                    error,
                })))
            }
        };
        let canonical = surface.canonical();
        let (xs_stat, kind) = (canonical.stationary.clone(), canonical.kind);
        let inside = kind == StationaryKind::Minimum && xs_stat.iter().all(|v| v.abs() <= extent);
        stages.push(Stage {
            region: region.clone(),
            surface,
            canonical,
            minimum_inside: inside,
        });
        if inside {
            notes.push(format!("design {stage}: minimum of the surface inside the region"));
            break xs_stat;
        }
        // Not a minimum inside: recentre on the best design point, shrink if it is the centre.
        let best = best_point(&design, stage, k);
        if runs_used + coded_ccd.len() > opts.max_design_runs {
            notes.push(format!("design {stage}: {kind:?} not inside the region and the budget of {} runs is spent; using the best design point", opts.max_design_runs));
            break best;
        }
        let is_centre = best.iter().all(|v| *v == 0.0);
        let factor = if is_centre { 0.5 } else { 1.0 };
        let mut next = region.recentred(&best, factor);
        // keep every design point physical: shrink about the (physical) new centre
        let mut shrink = 1.0;
        while coded_ccd.iter().any(|x| next.natural(x).iter().any(|v| *v <= 0.0)) && shrink > 1e-3 {
            shrink *= 0.7;
            next = region.recentred(&best, factor * shrink);
        }
        notes.push(format!(
            "design {stage}: {kind:?} not inside the region; recentred on coded {best:?}, size × {:.3}",
            factor * shrink
        ));
        region = next;
    };
    let clamped: Vec<f64> = surface_x.iter().map(|v| v.clamp(-extent, extent)).collect();
    // the surface's minimum may lie where the law does not exist: pulled in like a design point
    let (start, _) = stage_design(targets, &region, &[clamped], stages.len() - 1);
    let box_region = region.recentred(&vec![0.0; k], extent);
    Ok(Designs {
        start: region.natural(&start[0]),
        box_region,
        design,
        stages,
    })
}

/// Fits the factors of `opts.region` (law parameters by name; the paper's τ_cr and K₀ by
/// default) at weight `lambda` to the records of `targets` (one, or several for a joint
/// fit: Y is the mean of the records' Y of Eq. 5.2): sequential designs and their response
/// surfaces (none for one factor: the refinement starts at the centre of its range), the
/// refinement (Gauss–Newton by default, module doc of `refine`), and the uncertainty of
/// the refined optimum (module doc of `uncertainty`) when `opts.uncertainty`.
///
/// # References
/// §5.1, Eqs. 5.1–5.2; the sequential RSM and the refinement are described in the module doc
/// of `doe` and in docs/identification.md.
pub fn fit(
    targets: &[Target],
    lambda: f64,
    opts: &FitOptions,
    cache: &RunCache,
    progress: &(dyn Fn() + Sync),
) -> Result<FitResult, FitError> {
    fit_from(targets, lambda, opts, cache, progress, None)
}

/// A fit at another λ of the same records (a sweep's): its refined optimum (natural
/// values) and its λ.
type WarmStart<'a> = (&'a [f64], f64);

/// [`fit`], whose refinement starts at `warm`, the optimum of a fit at another λ whose
/// runs are cached, where that has a lower Y at `lambda` than the surface optimum (without
/// priors; the surface optimum is reported all the same).
fn fit_from(
    targets: &[Target],
    lambda: f64,
    opts: &FitOptions,
    cache: &RunCache,
    progress: &(dyn Fn() + Sync),
    warm: Option<WarmStart>,
) -> Result<FitResult, FitError> {
    super::check_lambda(lambda)?;
    check_inputs(targets, opts)?;
    let t0 = Instant::now();
    let (k, names) = (opts.region.dim(), opts.region.names());
    let named = |p: &[f64]| ParamVector::new(&names, p);
    let mut notes = Vec::new();
    let mut first_start = "surface optimum".to_string();
    let Designs {
        start,
        box_region,
        design,
        stages,
    } = if k == 1 {
        notes.push(format!(
            "one factor ({}): no design; the refinement starts at the centre of its range",
            names[0]
        ));
        let centre = opts.region.natural(&[0.0]);
        first_start = "centre of the range".into();
        if let Some(e) = inadmissible(targets, &named(&centre)) {
            return Err(FitError::Input(InputError::Requirement {
                field: "factor",
                requirement: "a law that exists at the centre of the one factor's range (with the other \
                              parameters fixed or from the config)",
                value: format!("{}: {e}", named(&centre).describe()),
            }));
        }
        Designs {
            start: centre,
            box_region: opts.region.clone(),
            design: Vec::new(),
            stages: Vec::new(),
        }
    } else {
        sequential_designs(targets, lambda, opts, cache, progress, &mut notes)?
    };
    let to_opt = |p: &[f64]| -> Optimum {
        let params = named(p);
        match evaluate(targets, opts.n_points, cache, &params) {
            Ok((o, per_record)) => Optimum {
                params,
                y: o.y(lambda),
                e_f: o.e_f,
                e_p: o.e_p,
                per_record: if targets.len() > 1 { per_record } else { Vec::new() },
            },
            Err(_) => Optimum {
                params,
                y: f64::NAN,
                e_f: f64::NAN,
                e_p: f64::NAN,
                per_record: Vec::new(),
            },
        }
    };
    let priors = log_priors(&names, &opts.priors);
    let bounds = search_box(&opts.region, &box_region);
    let problem = Problem::of_fit(targets, &names, &priors, &bounds, opts, cache);
    let surface_start = start.clone();
    let prior_free = priors.iter().all(Option::is_none);
    let start = match warm {
        Some((w, other)) if prior_free && problem.inside(w) && to_opt(w).y < to_opt(&start).y => {
            notes.push(format!(
                "the refinement starts at the optimum of λ = {other} (a lower Y than the surface optimum's)"
            ));
            first_start = format!("optimum of λ = {other}");
            w.to_vec()
        }
        _ => start,
    };
    let screen = if opts.starts > 1 {
        screen_runs(targets, lambda, opts, cache, progress)
    } else {
        Vec::new()
    };
    let (mut gauss_newton_report, mut last_linearization) = (None, None);
    let mut refinement_starts = Vec::new();
    // the refinement's runs are sequential: the coarser levels of the uncertainty's
    // discretization term are built beside it
    let (refined_point, ()) = join(
        opts.par,
        || match opts.refinement {
            Refinement::GaussNewton => {
                let mut starts = vec![(first_start, start.clone())];
                starts.extend(further_starts(opts, &problem, &start, &design, &screen));
                let (best, report) = multi_start(problem, lambda, &starts, opts, &mut notes);
                refinement_starts = report;
                best.map(|outcome| {
                    gauss_newton_report = Some(outcome.report);
                    last_linearization = Some(outcome.linearization);
                    outcome.point
                })
            }
            Refinement::NelderMead => {
                // inside the last design's extent (a parameter may reach ≤ 0 for a wide linear
                // range: the objective's barrier keeps the simplex off such points, with those
                // where the law is not admissible)
                let p = nelder_mead(problem, lambda, box_region, &start, opts.refine_iterations);
                if p.is_none() {
                    notes.push("refinement failed; reporting the surface optimum".into());
                }
                p
            }
        },
        || build_coarser_levels(targets, opts.uncertainty),
    );
    // after the refinement, whose linearization at the start ran it with its sensitivities
    let surface_optimum = to_opt(&surface_start);
    // the priors pull the Gauss–Newton optimum off Eq. 5.2's: it stands even when its Y is
    // larger than the start's
    let refined = match refined_point.map(|p| to_opt(&p)) {
        Some(o) if o.y.is_finite() && (!prior_free || o.y <= surface_optimum.y || !surface_optimum.y.is_finite()) => o,
        _ => surface_optimum.clone(),
    };
    let uncertainty = if opts.uncertainty {
        match uncertainty_at(problem, last_linearization, &refined.params.values, opts.par) {
            Ok(u) => Some(u),
            Err(e) => {
                notes.push(format!("no uncertainty: the sensitivities at the optimum failed ({e})"));
                None
            }
        }
    } else {
        None
    };
    let extrapolated = !opts.region.contains(&refined.params.values);
    if extrapolated {
        let ranges: Vec<String> = (opts.region.factors.iter())
            .map(|f| format!("{} {}–{}", f.name, f.range[0], f.range[1]))
            .collect();
        notes.push(format!(
            "EXTRAPOLATION: the refined optimum ({}) lies outside the given ranges ({}): the sequential \
             designs left them; widen the ranges and fit again before trusting it",
            refined.params.describe(),
            ranges.join(", ")
        ));
    }
    let ccd = (k > 1).then(|| opts.design()).transpose()?;
    Ok(FitResult {
        lambda,
        model: targets[0].model.describe(),
        records: targets.len(),
        factors: names.clone(),
        generator: ccd.as_ref().and_then(Ccd::generator),
        design_kind: ccd,
        p_exp_n: targets[0].exp.peak_n,
        p_exp_raw_n: targets[0].exp.raw_peak_n,
        design,
        stages,
        surface_optimum,
        refined,
        search_box: bounds.clone(),
        gauss_newton: gauss_newton_report,
        screen,
        refinement_starts,
        uncertainty,
        priors: opts.priors.clone(),
        notes,
        extrapolated,
        forward_runs: cache.forward_runs(),
        cache_hits: cache.hits(),
        cache_disk_hits: cache.disk_hits(),
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// The screen of a multi-start fit (module doc of `starts`): its runs at `lambda`, coded in
/// the given ranges, in parallel under `opts.par`.
fn screen_runs(
    targets: &[Target],
    lambda: f64,
    opts: &FitOptions,
    cache: &RunCache,
    progress: &(dyn Fn() + Sync),
) -> Vec<DesignPoint> {
    let (k, names) = (opts.region.dim(), opts.region.names());
    let coded = halton_screen(k, SCREEN_RUNS_PER_FACTOR * k);
    let natural: Vec<ParamVector> = (coded.iter())
        .map(|x| ParamVector::new(&names, &opts.region.natural(x)))
        .collect();
    let parts = map_indexed(natural.len(), opts.par, |i| {
        let r = evaluate(targets, opts.n_points, cache, &natural[i]).map(|(mean, _)| mean);
        progress();
        r
    });
    design_points(0, &coded, &natural, &parts, lambda)
}

/// The further starts of a multi-start refinement after `first` (module doc of `starts`):
/// the `opts.starts − 1` best distinct design and screen points inside the search box,
/// labelled by where they come from. Empty for one start.
fn further_starts(
    opts: &FitOptions,
    problem: &Problem,
    first: &[f64],
    design: &[DesignPoint],
    screen: &[DesignPoint],
) -> Vec<(String, Vec<f64>)> {
    if opts.starts <= 1 {
        return Vec::new();
    }
    let pool: Vec<(String, &DesignPoint)> = (design.iter().map(|d| (format!("point of design {}", d.stage), d)))
        .chain(screen.iter().map(|d| ("screen point".to_string(), d)))
        .filter(|(_, d)| problem.inside(&d.params.values))
        .collect();
    let candidates: Vec<(Vec<f64>, f64)> = (pool.iter())
        .map(|(_, d)| (opts.region.coded(&d.params.values), d.y))
        .collect();
    let taken = [opts.region.coded(first)];
    distinct_best(&candidates, &taken, opts.starts - 1, MIN_START_DISTANCE)
        .into_iter()
        .map(|i| (pool[i].0.clone(), pool[i].1.params.values.clone()))
        .collect()
}

/// Gauss–Newton refinements from every start of `starts` (label, natural point), in
/// parallel under `opts.par`: the outcome of lowest objective (None when every one failed
/// at its start) and, for several starts, what each did. The notes say why a refinement
/// failed, and for several starts which one the fit reports.
fn multi_start(
    problem: Problem,
    lambda: f64,
    starts: &[(String, Vec<f64>)],
    opts: &FitOptions,
    notes: &mut Vec<String>,
) -> (Option<GaussNewtonOutcome>, Vec<RefinementStart>) {
    let mut outcomes = map_indexed(starts.len(), opts.par, |i| {
        gauss_newton(problem, lambda, &starts[i].1, opts.par)
    });
    let objective_of = |r: &Result<GaussNewtonOutcome, PointError>| match r {
        Ok(o) if o.objective.is_finite() => o.objective,
        _ => f64::INFINITY,
    };
    let best = (0..outcomes.len())
        .filter(|&i| objective_of(&outcomes[i]).is_finite())
        .min_by(|&a, &b| objective_of(&outcomes[a]).total_cmp(&objective_of(&outcomes[b])));
    if starts.len() == 1 {
        return match outcomes.pop() {
            Some(Ok(outcome)) => (Some(outcome), Vec::new()),
            Some(Err(e)) => {
                notes.push(format!(
                    "Gauss–Newton refinement failed at its start ({e}); reporting the surface optimum"
                ));
                (None, Vec::new())
            }
            None => (None, Vec::new()),
        };
    }
    let report: Vec<RefinementStart> = (starts.iter().zip(&outcomes).enumerate())
        .map(|(i, ((from, start), r))| RefinementStart {
            from: from.clone(),
            start: problem.point(start),
            refined: r.as_ref().ok().map(|o| problem.point(&o.point)),
            y: r.as_ref().map_or(f64::NAN, |o| o.objective),
            converged: r.as_ref().is_ok_and(|o| o.report.converged),
            chosen: best == Some(i),
        })
        .collect();
    let ys: Vec<String> = (report.iter())
        .map(|s| match &s.refined {
            Some(_) => format!("{:.5} from the {}", s.y, s.from),
            None => format!("failed from the {}", s.from),
        })
        .collect();
    let found = if starts.len() < opts.starts {
        format!(
            " ({} asked for: the design and screen points left no more at {MIN_START_DISTANCE} coded from each other)",
            opts.starts
        )
    } else {
        String::new()
    };
    notes.push(format!(
        "multi-start: {} Gauss–Newton refinements{found}; Y {}; {}",
        starts.len(),
        ys.join(", "),
        match best {
            Some(i) => format!("the fit reports the one from the {}", starts[i].0),
            None => "every one failed at its start: reporting the surface optimum".into(),
        }
    ));
    let chosen = best.and_then(|i| outcomes.swap_remove(i).ok());
    (chosen, report)
}

/// Builds every record's coarser level ([`ForwardModel::coarser`], built on first use) when
/// the uncertainty's discretization term will need it: called beside work that leaves a
/// core idle.
fn build_coarser_levels(targets: &[Target], uncertainty: bool) {
    if uncertainty {
        for t in targets {
            t.model.coarser();
        }
    }
}

/// Runs every record's coarser level at `optimum` into `cache` when the uncertainty built
/// those levels: the workflow's a-posteriori discretization check of a fit runs the same
/// (cached) run, and a sweep computes it where a core is free.
fn prefetch_checks(targets: &[Target], uncertainty: bool, cache: &RunCache, optimum: &ParamVector) {
    if uncertainty {
        for t in targets {
            if let Some((coarser, _)) = t.model.coarser() {
                // a failed run is cached as such: the check reports it
                let _ = cache.curve(coarser, optimum);
            }
        }
    }
}

/// The uncertainty at `estimate` from the central linearization at `lin`'s point when that
/// lies within 1 % of it (its forward runs cached), else from a new one at `estimate`.
fn uncertainty_at(
    problem: Problem,
    lin: Option<Linearization>,
    estimate: &[f64],
    par: Par,
) -> Result<Uncertainty, PointError> {
    // within 1 % the Jacobian of a refinement that stopped one small step short serves
    let close = |l: &Linearization| (l.point.iter().zip(estimate)).all(|(a, b)| (a / b).ln().abs() < 1e-2);
    let lin = match lin {
        Some(l) if l.central && close(&l) => l,
        Some(l) if close(&l) => problem.linearize(&l.point, true, par)?,
        _ => problem.linearize(estimate, true, par)?,
    };
    Ok(analyse(problem, &lin, estimate, par))
}

/// The λ of `czm-fit --exp` without `--lambda`: a sweep computes its uncertainty at the fit
/// of the λ nearest it, so that the sweep's intervals are that fit's.
pub const DEFAULT_LAMBDA: f64 = 0.5;

/// Fits at every λ with one shared cache. The first design does not depend on λ: its runs
/// are computed once, in parallel. Then the fit at the λ nearest [`DEFAULT_LAMBDA`] and,
/// beside it, the coarser levels and the fits at the larger λ one after the other (their
/// refinements are sequential by nature; each starts from the last optimum when that has a
/// lower Y, and its a-posteriori check's coarser runs follow it); then that fit's
/// uncertainty and, beside it, the fits at the smaller λ in the same way from its optimum.
/// Each fit has serial design stages. The uncertainty (the likelihood of the records' loads,
/// the same for every λ) is computed once, at that fit's estimate as a fit at that λ computes
/// it, and given to every fit with its own estimate.
pub fn sweep(
    targets: &[Target],
    lambdas: &[f64],
    opts: &FitOptions,
    cache: &RunCache,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<FitResult>, FitError> {
    check_inputs(targets, opts)?;
    let names = opts.region.names();
    let first: Vec<ParamVector> = if opts.region.dim() > 1 {
        let (coded, _) = stage_design(targets, &opts.region, &opts.design()?.points(), 0);
        (coded.iter())
            .map(|x| ParamVector::new(&names, &opts.region.natural(x)))
            .collect()
    } else {
        Vec::new()
    };
    // the first design's runs on every core
    map_indexed(first.len() * targets.len(), opts.par, |i| {
        let (p, t) = (i / targets.len(), i % targets.len());
        let c = cache.curve(targets[t].model, &first[p]);
        progress();
        c
    });
    let inner = FitOptions {
        par: Par::Seq,
        uncertainty: false,
        ..opts.clone()
    };
    // the fit at the λ nearest DEFAULT_LAMBDA (its uncertainty is the sweep's) beside the
    // coarser levels and the fits at the larger λ; then its uncertainty beside the fits at the
    // smaller λ, which start from its optimum (each fit's refinement is sequential: the two
    // cores are kept busy, and no thread waits for another's result)
    let distance = |l: f64| (l - DEFAULT_LAMBDA).abs();
    let Some(anchor) = (0..lambdas.len()).min_by(|&a, &b| distance(lambdas[a]).total_cmp(&distance(lambdas[b]))) else {
        return Ok(Vec::new());
    };
    let (mut above, mut below): (Vec<usize>, Vec<usize>) = (0..lambdas.len())
        .filter(|&i| i != anchor)
        .partition(|&i| lambdas[i] > lambdas[anchor]);
    above.sort_by(|&a, &b| lambdas[a].total_cmp(&lambdas[b]));
    below.sort_by(|&a, &b| lambdas[b].total_cmp(&lambdas[a]));
    // one after the other, each refinement from the last optimum when that is better than its
    // surface's (the optima of neighbouring λ lie close: a refinement of a few cached runs),
    // each followed by its a-posteriori check's coarser runs
    let chain = |order: &[usize], from: Option<(Vec<f64>, f64)>| {
        let mut last_optimum = from;
        let mut fits = Vec::with_capacity(order.len());
        for &i in order {
            let warm = last_optimum.as_ref().map(|(p, l)| (p.as_slice(), *l));
            let r = fit_from(targets, lambdas[i], &inner, cache, progress, warm);
            if let Ok(r) = &r {
                last_optimum = Some((r.refined.params.values.clone(), lambdas[i]));
                prefetch_checks(targets, opts.uncertainty, cache, &r.refined.params);
            }
            fits.push((i, r));
        }
        fits
    };
    let (anchor_fit, upper) = join(
        opts.par,
        || fit(targets, lambdas[anchor], &inner, cache, progress),
        || {
            // the uncertainty's discretization term needs them after the fit beside
            build_coarser_levels(targets, opts.uncertainty);
            chain(&above, None)
        },
    );
    let priors = log_priors(&names, &opts.priors);
    let anchor_optimum = anchor_fit
        .as_ref()
        .ok()
        .map(|r| (r.refined.params.values.clone(), lambdas[anchor]));
    let (uncertainty, lower) = join(
        opts.par,
        || match (&anchor_fit, opts.uncertainty) {
            (Ok(r), true) => {
                // the box of the fit whose estimate the uncertainty is computed at
                let problem = Problem::of_fit(targets, &names, &priors, &r.search_box, opts, cache);
                Some(uncertainty_at(problem, None, &r.refined.params.values, opts.par))
            }
            _ => None,
        },
        || chain(&below, anchor_optimum),
    );
    let mut by_index: Vec<(usize, Result<FitResult, FitError>)> = std::iter::once((anchor, anchor_fit))
        .chain(upper)
        .chain(lower)
        .collect();
    by_index.sort_by_key(|(i, _)| *i);
    let mut results = by_index.into_iter().map(|(_, r)| r).collect::<Result<Vec<_>, _>>()?;
    match uncertainty {
        Some(Ok(u)) => {
            for r in &mut results {
                r.uncertainty = Some(u.with_estimate(&r.refined.params.values));
            }
        }
        Some(Err(e)) => {
            for r in &mut results {
                r.notes
                    .push(format!("no uncertainty: the sensitivities at the optimum failed ({e})"));
            }
        }
        None => {}
    }
    Ok(results)
}

#[cfg(test)]
mod tests {
    use super::super::Scale;
    use super::*;
    use crate::error::{check_requirements, Breakage};

    /// Every requirement of [`FitOptions::validate`], one at a time on valid options.
    #[test]
    fn every_requirement_names_its_field() {
        let base = FitOptions::new(Region::new([8.0, 16.0], [1500.0, 4500.0]).unwrap());
        let cases: [Breakage<FitOptions>; 13] = [
            ("region", "0 < lo < hi", |o| o.region.factors[0].range = [16.0, 8.0]),
            ("region", "0 < lo < hi", |o| o.region.factors[1].range = [0.0, 10.0]),
            ("centre", "1 ≤ centre points ≤ 100", |o| o.centre = 0),
            ("n_points", "10 ≤ n ≤ 100000", |o| o.n_points = 9),
            ("n_points", "10 ≤ n ≤ 100000", |o| o.n_points = usize::MAX),
            ("max_design_runs (--max-runs)", "≥ the runs of one design", |o| {
                o.max_design_runs = 8
            }),
            ("max_design_runs (--max-runs)", "≥ the runs of one design", |o| {
                o.centre = 5;
                o.max_design_runs = 12;
            }),
            ("refine_iterations", "≤ 10000", |o| o.refine_iterations = 10_001),
            ("core", "only for 5 factors", |o| o.core = Core::Half),
            ("starts", "1 ≤ refinement starts ≤ 16", |o| o.starts = 0),
            ("starts", "1 ≤ refinement starts ≤ 16", |o| o.starts = 17),
            ("refinement", "gauss-newton with several starts", |o| {
                o.starts = 2;
                o.refinement = Refinement::NelderMead;
            }),
            ("starts", "one start with priors", |o| {
                o.starts = 2;
                o.priors = vec![Prior {
                    name: "tau_i".into(),
                    median: 12.0,
                    sd_log: 0.3,
                }];
            }),
        ];
        check_requirements(&base, &cases, FitOptions::validate);
    }

    /// A design over more factors than the run budget allows is refused with the runs one
    /// design takes; the defaults budget three designs for every k.
    #[test]
    fn a_budget_below_one_design_over_k_factors_is_refused() {
        let factors = |k: usize| -> Region {
            let names = ["tau_i", "k0_i", "g_ic", "tau_ii", "k0_ii"];
            Region::from_factors(
                (0..k)
                    .map(|i| super::super::Factor::new(names[i], [1.0, 2.0], Scale::Linear))
                    .collect(),
            )
            .unwrap()
        };
        for (k, runs) in [(2, 9), (3, 15), (4, 25), (5, 27)] {
            let opts = FitOptions::new(factors(k));
            assert_eq!(opts.max_design_runs, 3 * runs, "k = {k}");
            opts.validate().unwrap();
            let tight = FitOptions {
                max_design_runs: runs - 1,
                ..opts
            };
            let e = tight.validate().unwrap_err().to_string();
            assert!(
                e.contains("max_design_runs") && e.contains(&format!("one design over {k} factors takes {runs}")),
                "{e}"
            );
        }
    }

    /// The two pull-in steps on a design over τ_cr 8–16 MPa, K₀ 100–4500 N/mm³ with the
    /// bilinear law's condition τ² < 2 G_Ic K₀ (G_Ic = 0.4663 N/mm): admissible points stay,
    /// the others end on their ray from the centre at [`PULL_MARGIN`] of the boundary's
    /// distance; a linear K₀ coding first lifts the negative axial point.
    #[test]
    fn inadmissible_points_move_along_their_ray_to_the_margin() {
        let g = 0.4663;
        let law = |p: &[f64]| p[0] > 0.0 && p[1] > 0.0 && p[0] * p[0] < 2.0 * g * p[1];
        let ccd = Ccd::two_factor(CcdKind::Rotatable, 1).points();
        for region in [
            Region::new([8.0, 16.0], [100.0, 4500.0]).unwrap(),
            Region::new([8.0, 16.0], [100.0, 4500.0])
                .unwrap()
                .with_scale(super::super::K0_I, Scale::Linear),
        ] {
            let (points, moved) = admissible_design(&region, &ccd, &law);
            assert!(moved[1] > 0, "{region:?}: nothing to pull in");
            let linear = region.factors[1].scale == Scale::Linear;
            assert_eq!(
                moved[0],
                usize::from(linear),
                "{region:?}: only the linear coding goes below 0"
            );
            for (x, y) in ccd.iter().zip(&points) {
                assert!(law(&region.natural(y)), "{region:?}: {y:?} not admissible");
                if law(&region.natural(x)) {
                    assert_eq!(x, y, "an admissible point stays");
                    continue;
                }
                if region.natural(x)[1] <= 0.0 {
                    continue; // lifted first, then pulled along its own ray
                }
                // on the ray: y = t·x, and y / PULL_MARGIN lies on the boundary
                let t = if x[0] != 0.0 { y[0] / x[0] } else { y[1] / x[1] };
                assert!((y[0] - t * x[0]).abs() < 1e-12 && (y[1] - t * x[1]).abs() < 1e-12);
                let b = [y[0] / PULL_MARGIN, y[1] / PULL_MARGIN];
                let near = |f: f64| law(&region.natural(&[b[0] * f, b[1] * f]));
                assert!(near(1.0 - 1e-6) && !near(1.0 + 1e-6), "{region:?}: {x:?} → {y:?}");
            }
        }
    }
}
