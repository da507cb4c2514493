//! The manufactured-solution study of §4.1 (Eq. 4.1, Fig. 3).
use std::time::Instant;

use serde::Serialize;

use super::{relative_l2_errors, FieldErrors};
use crate::error::{BulkError, InputError};
use crate::par::Par;
use crate::samples;
use crate::specimen::{manufactured_spec, ExactField, MmsBeamField};
use crate::weak_form::{AssemblyStats, ElasticModel, MlpgParams, SolveTimings};

/// The paper's three grids (not a uniform refinement: rates among them mean nothing).
pub const PAPER_GRIDS: [[usize; 2]; 3] = [[11, 9], [21, 9], [21, 11]];
/// The default halving chain of the study's convergence rates.
pub const HALVING_CHAIN: [[usize; 2]; 4] = [[21, 11], [41, 21], [81, 41], [161, 81]];
/// Sample cells for the L2 errors (midpoints of a 400 × 40 grid).
pub const ERROR_CELLS: [usize; 2] = [400, 40];

/// One grid of the study.
#[derive(Clone, Debug, Serialize)]
pub struct MmsLevel {
    /// Particles along x₁.
    pub nx: usize,
    /// Particles along x₂.
    pub ny: usize,
    /// nx × ny.
    pub n_particles: usize,
    /// Relative L2 errors.
    #[serde(flatten)]
    pub errors: FieldErrors,
    /// Build and solve, wall seconds (without error sampling).
    pub seconds: f64,
    /// Breakdown of the build.
    pub assembly: AssemblyStats,
    /// Timings of the sparse LU solve.
    pub solve: SolveTimings,
}

/// Values along the lines of Fig. 3 for one grid.
#[derive(Clone, Debug, Serialize)]
pub struct MmsProfiles {
    /// u₂ at x₂ = H/2 for the x₁ of [`MmsProfiles::x1`].
    pub u2: Vec<f64>,
    /// σ₁₁ at x₁ = L/2 for the x₂ of [`MmsProfiles::x2`].
    pub s11: Vec<f64>,
    /// σ₁₂ at x₁ = L/2.
    pub s12: Vec<f64>,
}

impl MmsProfiles {
    /// Sample abscissae x₁ along x₂ = H/2.
    pub fn x1() -> Vec<f64> {
        (0..=100).map(|i| 0.1 * i as f64).collect()
    }

    /// Sample ordinates x₂ along x₁ = L/2.
    pub fn x2() -> Vec<f64> {
        (0..=50).map(|i| 0.02 * i as f64).collect()
    }

    /// The exact profiles.
    pub fn exact() -> Self {
        let f = MmsBeamField { l: 10.0, h: 1.0 };
        let body = samples::mms_beam_body();
        let plane = MlpgParams::default().plane;
        Self {
            u2: Self::x1().iter().map(|&x| f.displacement([x, 0.5])[1]).collect(),
            s11: Self::x2()
                .iter()
                .map(|&y| f.stress(&body, plane, [5.0, y])[0])
                .collect(),
            s12: Self::x2()
                .iter()
                .map(|&y| f.stress(&body, plane, [5.0, y])[2])
                .collect(),
        }
    }
}

/// The whole study: levels, rates over the halving chain, parameters.
#[derive(Clone, Debug, Serialize)]
pub struct MmsStudy {
    /// Numerical parameters used.
    pub params: MlpgParams,
    /// One entry per grid.
    pub levels: Vec<MmsLevel>,
    /// Observed rates between uniformly refined grids ([`convergence_rates`]: log₂(e_k / e_{k+1})
    /// over [`HALVING_CHAIN`]), for u and σ.
    pub rates: Vec<ConvergenceRate>,
}

/// Rate between two consecutive grids of the halving chain.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ConvergenceRate {
    /// Coarser grid.
    pub from: [usize; 2],
    /// Finer grid (both spacings divided by the same factor; halved on the chain).
    pub to: [usize; 2],
    /// Rate of the displacement error.
    pub rate_u: f64,
    /// Rate of the stress error.
    pub rate_sigma: f64,
}

/// Solves the MMS problem on an nx × ny grid (jittered by `jitter` × spacing) and measures
/// the errors; also returns the Fig. 3 profiles.
pub fn run_mms_level(
    nx: usize,
    ny: usize,
    jitter: f64,
    params: MlpgParams,
    par: Par,
) -> Result<(MmsLevel, MmsProfiles), BulkError> {
    run_mms_level_of(samples::mms_case(nx, ny, jitter)?, [nx, ny], params, par)
}

/// The orthotropic manufactured solution: Eq. 4.1 on the §4.1 beam made of
/// [`samples::LAMINATE`] (E₁/E₂ = 3.2, E₁/G₁₂ = 8.4), the body force from A.18 with the
/// orthotropic D, in the plane of `params` — the same errors and rates as [`run_mms_level`].
pub fn run_orthotropic_mms_level(
    nx: usize,
    ny: usize,
    jitter: f64,
    params: MlpgParams,
    par: Par,
) -> Result<(MmsLevel, MmsProfiles), BulkError> {
    let case = samples::mms_case_of(samples::LAMINATE.into(), nx, ny, jitter)?;
    run_mms_level_of(case, [nx, ny], params, par)
}

/// Solves a manufactured case on the §4.1 beam (an `nx` × `ny` grid) and measures its
/// errors and profiles.
fn run_mms_level_of(
    case: crate::specimen::ManufacturedCase,
    [nx, ny]: [usize; 2],
    params: MlpgParams,
    par: Par,
) -> Result<(MmsLevel, MmsProfiles), BulkError> {
    let t0 = Instant::now();
    let model = ElasticModel::build(manufactured_spec(&case, params), par)?;
    let solution = model.solve()?;
    let seconds = t0.elapsed().as_secs_f64();
    let errors = relative_l2_errors(&solution, case.field.as_ref(), ERROR_CELLS, par)?;
    let fields = |x: [f64; 2]| solution.fields(x).map_err(BulkError::Post);
    let profiles = MmsProfiles {
        u2: MmsProfiles::x1()
            .iter()
            .map(|&x| Ok(fields([x, 0.5])?.displacement[1]))
            .collect::<Result<_, BulkError>>()?,
        s11: MmsProfiles::x2()
            .iter()
            .map(|&y| Ok(fields([5.0, y])?.stress[0]))
            .collect::<Result<_, BulkError>>()?,
        s12: MmsProfiles::x2()
            .iter()
            .map(|&y| Ok(fields([5.0, y])?.stress[2]))
            .collect::<Result<_, BulkError>>()?,
    };
    let level = MmsLevel {
        nx,
        ny,
        n_particles: nx * ny,
        errors,
        seconds,
        assembly: model.stats(),
        solve: solution.timings,
    };
    Ok((level, profiles))
}

/// Rates between each grid of `levels` and the next finer one that refines it uniformly
/// (both spacings divided by the same r > 1: (nx − 1)/(ny − 1) equal), ln(e_a/e_b)/ln r, for
/// u and σ; the [`HALVING_CHAIN`] gives log₂ of the error ratios. Grids no other one refines
/// uniformly (the paper's three) have none.
pub fn convergence_rates(levels: &[MmsLevel]) -> Vec<ConvergenceRate> {
    let cells = |l: &MmsLevel| [l.nx - 1, l.ny - 1];
    (levels.iter())
        .filter_map(|a| {
            let [ax, ay] = cells(a);
            let b = (levels.iter())
                .filter(|b| {
                    let [bx, by] = cells(b);
                    bx > ax && bx * ay == by * ax
                })
                .min_by_key(|b| b.nx)?;
            let ln_r = (cells(b)[0] as f64 / ax as f64).ln();
            Some(ConvergenceRate {
                from: [a.nx, a.ny],
                to: [b.nx, b.ny],
                rate_u: (a.errors.err_u_l2 / b.errors.err_u_l2).ln() / ln_r,
                rate_sigma: (a.errors.err_sigma_l2 / b.errors.err_sigma_l2).ln() / ln_r,
            })
        })
        .collect()
}

/// One row of the parameter-sensitivity study: one parameter changed from the defaults.
#[derive(Clone, Debug, Serialize)]
pub struct SensitivityRow {
    /// Name of the parameter varied.
    pub parameter: &'static str,
    /// Its value.
    pub value: f64,
    /// The level (errors and timings) per grid.
    pub levels: Vec<MmsLevel>,
    /// Rates over consecutive grids of the halving chain.
    pub rates: Vec<ConvergenceRate>,
}

/// The one-at-a-time variations of the sensitivity study around `base`.
pub fn sensitivity_variations(base: MlpgParams) -> Vec<(&'static str, f64, MlpgParams)> {
    let mut out = Vec::new();
    for v in [2.25, 2.5, 3.0, 3.5, 4.0] {
        let mut p = base;
        p.approx.support_factor = v;
        out.push(("support_factor", v, p));
    }
    for v in [0.5, 0.75, 1.0] {
        let mut p = base;
        p.subdomain_factor = v;
        out.push(("subdomain_factor", v, p));
    }
    for v in [0.3, 0.5, 0.7, 1.0] {
        let mut p = base;
        p.approx.kernel.shape = v;
        out.push(("kernel_shape", v, p));
    }
    for v in [3usize, 4, 6, 9] {
        let mut p = base;
        p.quadrature_points = v;
        out.push(("quadrature_points", v as f64, p));
    }
    for v in [1e1, 1e2, 1e4, 1e6, 1e8] {
        let mut p = base;
        p.penalty_factor = v;
        out.push(("penalty_factor", v, p));
    }
    out
}

/// Runs every variation of [`sensitivity_variations`] on `grids` (on a cloud jittered by
/// `jitter`), calling `progress` after each run.
pub fn run_sensitivity(
    base: MlpgParams,
    grids: &[[usize; 2]],
    jitter: f64,
    par: Par,
    progress: &dyn Fn(),
) -> Result<Vec<SensitivityRow>, BulkError> {
    sensitivity_variations(base)
        .into_iter()
        .map(|(parameter, value, params)| {
            let levels = grids
                .iter()
                .map(|g| {
                    let level = run_mms_level(g[0], g[1], jitter, params, par).map(|(l, _)| l);
                    progress();
                    level
                })
                .collect::<Result<Vec<_>, _>>()?;
            let rates = convergence_rates(&levels);
            Ok(SensitivityRow {
                parameter,
                value,
                levels,
                rates,
            })
        })
        .collect()
}

/// The grids of `czm-fit verify mms`: the paper's three, then the halving chain.
pub fn default_grids() -> Vec<[usize; 2]> {
    let mut g: Vec<[usize; 2]> = PAPER_GRIDS.to_vec();
    g.extend(HALVING_CHAIN.iter().filter(|h| !PAPER_GRIDS.contains(h)));
    g
}

/// Largest grid of [`run_mms_study`] (the memory limit of a DCB model at 20 kB per particle).
pub const MAX_GRID_PARTICLES: f64 = 4e5;

/// Runs the MMS problem on every grid and computes the rates; `progress` is called after
/// each grid.
///
/// # Errors
/// [`BulkError::Input`] for a grid above `MAX_GRID_PARTICLES` or repeated (before anything
/// is built), and the build's and solve's errors.
pub fn run_mms_study(
    grids: &[[usize; 2]],
    jitter: f64,
    params: MlpgParams,
    par: Par,
    progress: &dyn Fn(),
) -> Result<(MmsStudy, Vec<MmsProfiles>), BulkError> {
    for (k, g) in grids.iter().enumerate() {
        // about 20 kB per particle (sparse rows, basis data, LU fill): refuse what cannot fit
        InputError::require(
            (g[0] as f64) * (g[1] as f64) <= MAX_GRID_PARTICLES,
            "grid",
            "nx·ny ≤ 400000 particles (about 8 GB at 20 kB each)",
            format!("{}x{}", g[0], g[1]),
        )?;
        // a repeat would run twice and draw one point twice
        InputError::require(
            !grids[..k].contains(g),
            "grid",
            "each grid once",
            format!("{}x{}", g[0], g[1]),
        )?;
    }
    let mut levels = Vec::with_capacity(grids.len());
    let mut profiles = Vec::with_capacity(grids.len());
    for g in grids {
        let (l, p) = run_mms_level(g[0], g[1], jitter, params, par)?;
        levels.push(l);
        profiles.push(p);
        progress();
    }
    let rates = convergence_rates(&levels);
    Ok((MmsStudy { params, levels, rates }, profiles))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A level of grid `g` whose errors follow e = C hᵖ (h = 1/(nx − 1)).
    fn level(g: [usize; 2], p: f64) -> MmsLevel {
        let e = (1.0 / (g[0] - 1) as f64).powf(p);
        MmsLevel {
            nx: g[0],
            ny: g[1],
            n_particles: g[0] * g[1],
            errors: FieldErrors {
                err_u_l2: e,
                err_sigma_l2: 2.0 * e,
                err_s11_l2: e,
                err_s22_l2: e,
                err_s12_l2: e,
            },
            seconds: 0.0,
            assembly: AssemblyStats::default(),
            solve: SolveTimings::default(),
        }
    }

    /// Rates come from every pair of grids that refines uniformly (both spacings by one
    /// factor, halved or not), the next finer one of each, exactly p for e = C hᵖ; grids no
    /// other refines uniformly give none (a user's 11×9, 21×17, 41×33 gave no rate at all).
    #[test]
    fn rates_come_from_grids_that_refine_uniformly() {
        let grids = [[11, 9], [21, 9], [21, 17], [41, 33], [31, 25], [21, 11], [41, 21]];
        let levels: Vec<MmsLevel> = grids.iter().map(|&g| level(g, 2.0)).collect();
        let rates = convergence_rates(&levels);
        let pairs: Vec<_> = rates.iter().map(|r| (r.from, r.to)).collect();
        assert_eq!(
            pairs,
            [
                ([11, 9], [21, 17]),
                ([21, 17], [31, 25]),
                ([31, 25], [41, 33]),
                ([21, 11], [41, 21])
            ]
        );
        for r in &rates {
            assert!(
                (r.rate_u - 2.0).abs() < 1e-12 && (r.rate_sigma - 2.0).abs() < 1e-12,
                "{r:?}"
            );
        }
        assert!(convergence_rates(&PAPER_GRIDS.map(|g| level(g, 2.0))).is_empty());
    }

    #[test]
    fn a_grid_too_large_for_memory_or_repeated_is_refused_before_anything_is_built() {
        let refused = |grids: &[[usize; 2]]| {
            run_mms_study(grids, 0.0, MlpgParams::default(), Par::Seq, &|| {})
                .unwrap_err()
                .to_string()
        };
        let e = refused(&[[21, 11], [100_000, 100_000]]);
        assert!(e.contains("nx·ny ≤ 400000") && e.contains("100000x100000"), "{e}");
        let e = refused(&[[21, 11], [41, 21], [21, 11]]);
        assert!(e.contains("each grid once") && e.contains("21x11"), "{e}");
    }
}
