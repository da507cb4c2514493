//! Load stepping for one parameter set: Newton on the process zone, step cutting.
use std::time::Instant;

use faer::linalg::solvers::SolveCore;
use faer::{Accum, Mat};
use serde::{Deserialize, Serialize};

use super::{CondensedModel, Curve, CurvePoint};
use crate::cohesive::MixedModeLaw;
use crate::error::{InputError, SolveError};

/// Load-stepping controls.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteppingParams {
    /// Final load-line opening δ₁ + δ₂ [mm]. Requirement: > 0.
    pub max_opening_mm: f64,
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
    /// Path following: once the interface is damaged, control the normal separation of the
    /// most open unfailed point (local crack-opening control) instead of the load-line
    /// displacement, so that a snap-back (decreasing opening) is traced.
    #[serde(default)]
    pub path_following: bool,
    /// Increment of the controlled separation [mm] (default (v_f − v₀)/10 of mode I).
    #[serde(default)]
    pub control_step_mm: Option<f64>,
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

    /// Controls with default tolerances.
    pub fn new(max_opening_mm: f64, steps: usize) -> Self {
        Self {
            max_opening_mm,
            steps,
            tolerance: Self::default_tolerance(),
            max_iterations: Self::default_iterations(),
            max_cutbacks: Self::default_cutbacks(),
            t_stress: false,
            path_following: false,
            control_step_mm: None,
        }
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
        if let Some(c) = self.control_step_mm {
            InputError::require(c.is_finite() && c > 0.0, "control_step_mm", "> 0", c)?;
        }
        Ok(())
    }
}

/// Failure of a forward run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SolverError {
    /// Bad input.
    #[error(transparent)]
    Input(#[from] InputError),
    /// Bulk or basis failure.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// Newton failed even after the allowed step cuts.
    #[error(
        "Newton did not converge at opening {opening_mm:.6} mm (step {step}) after {cutbacks} step cuts \
         (residual {residual:.3e}); use more steps or a finer cohesive spacing"
    )]
    NoConvergence {
        /// Step index.
        step: usize,
        /// Opening of the failed attempt [mm].
        opening_mm: f64,
        /// Cuts made.
        cutbacks: usize,
        /// Last residual.
        residual: f64,
    },
    /// Path following did not reach the final opening within the step budget.
    #[error(
        "path following stopped after {steps} steps at opening {opening_mm:.6} mm without reaching the final \
         opening; raise control_step_mm or lower max_opening_mm"
    )]
    PathNotCompleted {
        /// Steps taken.
        steps: usize,
        /// Opening reached [mm].
        opening_mm: f64,
    },
    /// Removing the stiffness of failed points left the interface system singular.
    #[error("removing the stiffness of the failed point at x₁ = {x_mm:.4} mm makes the system singular (nothing holds the body)")]
    Singular {
        /// Position of the point [mm].
        x_mm: f64,
    },
}

/// Mutable state of a run on a condensed model.
struct State<'a> {
    model: &'a CondensedModel,
    law: MixedModeLaw,
    nc: usize,
    /// Current stiffness of each unknown inside A (K0, or 0 once the point failed).
    k: Vec<f64>,
    m: Mat<f64>,
    h: Vec<f64>,
    damage: Vec<f64>,
    folded: Vec<bool>,
    active: Vec<usize>,
    in_active: Vec<bool>,
    /// All unknowns at the last converged step, and the trial ones.
    v: Vec<f64>,
}

impl<'a> State<'a> {
    fn delta(&self, v: &[f64], g: usize) -> [f64; 2] {
        if self.nc == 1 {
            [v[g], 0.0]
        } else {
            [v[2 * g], v[2 * g + 1]]
        }
    }

    /// Traction of point g (per unknown) and its tangent, with committed damage.
    fn respond(&self, v: &[f64], g: usize) -> crate::cohesive::LawResponse {
        self.law.respond(self.delta(v, g), self.damage[g])
    }

    /// The normal-separation unknown of the most open active, unfailed point (the crack
    /// tip's process zone), if any.
    fn control_unknown(&self) -> Option<usize> {
        self.active
            .iter()
            .filter(|&&g| !self.folded[g] && self.damage[g] < 1.0)
            .max_by(|&&a, &&b| self.v[a * self.nc].total_cmp(&self.v[b * self.nc]))
            .map(|&g| g * self.nc)
    }

    fn unknowns(&self) -> Vec<usize> {
        let nc = self.nc;
        self.active
            .iter()
            .flat_map(|&g| (0..nc).map(move |c| g * nc + c))
            .collect()
    }

    /// r_i = τ_i − k_i v_i on the active unknowns.
    fn residual_terms(&self, v: &[f64]) -> Vec<f64> {
        let mut r = Vec::with_capacity(self.active.len() * self.nc);
        for &g in &self.active {
            let t = self.respond(v, g).traction;
            for c in 0..self.nc {
                let i = g * self.nc + c;
                r.push(t[c] - self.k[i] * v[i]);
            }
        }
        r
    }

    /// v = λ h − M_{:,D} r_D for all unknowns.
    fn full_field(&self, lambda: f64, du: &[usize], r: &[f64], v: &mut [f64]) {
        for (i, vi) in v.iter_mut().enumerate() {
            *vi = lambda * self.h[i];
        }
        for (a, &j) in du.iter().enumerate() {
            if r[a] != 0.0 {
                let col = self.m.col(j);
                for (i, vi) in v.iter_mut().enumerate() {
                    *vi -= col[i] * r[a];
                }
            }
        }
    }

    /// Newton on the active unknowns at load λ; `v` holds the initial guess for them.
    /// Newton on the active unknowns; `v` holds the initial guess. Under displacement
    /// control λ is given; under opening control (`control` = (unknown, target)) that
    /// unknown is fixed at its target and λ is solved for instead (its Jacobian column is
    /// ∂F/∂λ = −h).
    fn newton(
        &self,
        lambda: &mut f64,
        v: &mut [f64],
        control: Option<(usize, f64)>,
        tol: f64,
        max_it: usize,
    ) -> Result<usize, f64> {
        let du = self.unknowns();
        let n = du.len();
        let slot = control.and_then(|(i, _)| du.iter().position(|&j| j == i));
        if let Some((i, target)) = control {
            v[i] = target;
            if slot.is_none() {
                // no active point holds the control: linear, v_c = λ h_c
                if self.h[i].abs() < f64::MIN_POSITIVE {
                    return Err(f64::NAN);
                }
                *lambda = target / self.h[i];
            }
        }
        if n == 0 {
            return Ok(0);
        }
        let scale = self.law.params().tau_i / self.law.params().k0_i;
        let mut last = f64::INFINITY;
        for it in 0..=max_it {
            let mut r = Vec::with_capacity(n);
            let mut tan = Vec::with_capacity(n);
            for &g in &self.active {
                let resp = self.respond(v, g);
                for c in 0..self.nc {
                    let i = g * self.nc + c;
                    r.push(resp.traction[c] - self.k[i] * v[i]);
                    tan.push(resp.tangent[c]);
                }
            }
            // F_a = v_a − λ h_a + Σ_b M_ab r_b
            let mut f = vec![0.0; n];
            let mut vmax = scale;
            for (a, &i) in du.iter().enumerate() {
                let mut s = v[i] - *lambda * self.h[i];
                for (b, &j) in du.iter().enumerate() {
                    s += self.m[(i, j)] * r[b];
                }
                f[a] = s;
                vmax = vmax.max(v[i].abs());
            }
            let norm = f.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if !norm.is_finite() {
                return Err(f64::NAN);
            }
            if norm <= tol * vmax {
                return Ok(it);
            }
            if it == max_it || norm > 1e6 * last.max(tol * vmax) {
                return Err(norm);
            }
            last = norm;
            // J_ab = δ_ab + Σ_c M_ac (T_cb − k_b δ_cb), T block diagonal per point
            let nc = self.nc;
            let mut jac = Mat::<f64>::zeros(n, n);
            for (b, &j) in du.iter().enumerate() {
                let (point, cb) = (b / nc, b % nc);
                for a in 0..n {
                    let mut s = if a == b { 1.0 } else { 0.0 };
                    for cc in 0..nc {
                        let c_idx = point * nc + cc;
                        let t = tan[c_idx][cb] - if cc == cb { self.k[j] } else { 0.0 };
                        if t != 0.0 {
                            s += self.m[(du[a], du[c_idx])] * t;
                        }
                    }
                    jac[(a, b)] = s;
                }
            }
            if let Some(c) = slot {
                for a in 0..n {
                    jac[(a, c)] = -self.h[du[a]];
                }
            }
            let mut rhs = Mat::<f64>::from_fn(n, 1, |a, _| -f[a]);
            jac.partial_piv_lu()
                .solve_in_place_with_conj(faer::Conj::No, rhs.as_mut());
            for (a, &i) in du.iter().enumerate() {
                if Some(a) == slot {
                    *lambda += rhs[(a, 0)];
                } else {
                    v[i] += rhs[(a, 0)];
                }
            }
        }
        Err(last)
    }

    /// Newton, then adds newly damaged (and closing failed) points and repeats.
    fn solve_step(
        &mut self,
        lambda: &mut f64,
        v: &mut [f64],
        control: Option<(usize, f64)>,
        tol: f64,
        max_it: usize,
    ) -> Result<usize, f64> {
        let mut iterations = 0;
        for _pass in 0..10_000 {
            iterations += self.newton(lambda, v, control, tol, max_it)?;
            let du = self.unknowns();
            let r = self.residual_terms(v);
            self.full_field(*lambda, &du, &r, v);
            if let Some((i, target)) = control {
                v[i] = target;
            }
            let mut added = false;
            for g in 0..self.in_active.len() {
                if self.in_active[g] {
                    continue;
                }
                let d = self.delta(v, g);
                let enters = if self.folded[g] {
                    d[0] < 0.0
                } else {
                    self.law.respond(d, 0.0).damage > 0.0
                };
                if enters {
                    self.in_active[g] = true;
                    self.active.push(g);
                    added = true;
                }
            }
            if !added {
                self.active.sort_unstable();
                return Ok(iterations);
            }
        }
        Err(f64::INFINITY)
    }

    /// Commits damage and folds the failed open points out of A (Woodbury update of M, h).
    fn commit(&mut self) -> Result<(), SolverError> {
        let mut fold = Vec::new();
        for &g in &self.active {
            let resp = self.respond(&self.v, g);
            self.damage[g] = resp.damage;
            if resp.damage >= 1.0 && self.delta(&self.v, g)[0] >= 0.0 && !self.folded[g] {
                fold.push(g);
            }
        }
        if fold.is_empty() {
            return Ok(());
        }
        let nc = self.nc;
        let p: Vec<usize> = fold.iter().flat_map(|&g| (0..nc).map(move |c| g * nc + c)).collect();
        let (ni, q) = (self.h.len(), p.len());
        // M ← M + M_{:,P} (diag(1/k_P) − M_PP)⁻¹ M_{P,:},  h ← h + M_{:,P} (…)⁻¹ h_P
        let cmat = Mat::<f64>::from_fn(
            q,
            q,
            |a, b| if a == b { 1.0 / self.k[p[a]] } else { 0.0 } - self.m[(p[a], p[b])],
        );
        if !(0..q).all(|a| cmat[(a, a)].is_finite()) {
            return Err(SolverError::Singular {
                x_mm: self.model.ops.x[fold[0]],
            });
        }
        let mut z = Mat::<f64>::from_fn(q, ni + 1, |a, j| if j < ni { self.m[(p[a], j)] } else { self.h[p[a]] });
        let lu = cmat.partial_piv_lu();
        lu.solve_in_place_with_conj(faer::Conj::No, z.as_mut());
        if z.col_iter().any(|c| c.iter().any(|x| !x.is_finite())) {
            return Err(SolverError::Singular {
                x_mm: self.model.ops.x[fold[0]],
            });
        }
        let u = Mat::<f64>::from_fn(ni, q, |i, a| self.m[(i, p[a])]);
        faer::linalg::matmul::matmul(
            self.m.as_mut(),
            Accum::Add,
            u.as_ref(),
            z.as_ref().subcols(0, ni),
            1.0,
            faer::Par::Seq,
        );
        for i in 0..ni {
            let dh: f64 = (0..q).map(|a| u[(i, a)] * z[(a, ni)]).sum();
            self.h[i] += dh;
        }
        for &i in &p {
            self.k[i] = 0.0;
        }
        for &g in &fold {
            self.folded[g] = true;
            self.in_active[g] = false;
        }
        let mut active = std::mem::take(&mut self.active);
        active.retain(|&g| !self.folded[g] || self.delta(&self.v, g)[0] < 0.0);
        for &g in &active {
            self.in_active[g] = true;
        }
        self.active = active;
        Ok(())
    }
}

/// Runs the load–displacement curve of `model` for the cohesive `law` under `params`.
///
/// # References
/// Eqs. A.29 and A.32 (cohesive term), A.10–A.15 (law); the condensation is described in
/// the module doc of `solver`.
pub fn run(model: &CondensedModel, law: &MixedModeLaw, params: &SteppingParams) -> Result<Curve, SolverError> {
    params.validate()?;
    let t0 = Instant::now();
    let nc = model.ops.nc;
    let ni = model.g1.len();
    let n_points = ni / nc;
    let p = law.params();
    let k: Vec<f64> = (0..ni).map(|i| if i % nc == 0 { p.k0_i } else { p.k0_ii }).collect();
    let a = Mat::<f64>::from_fn(ni, ni, |i, j| if i == j { 1.0 } else { 0.0 } + model.s[(i, j)] * k[j]);
    let lu = a.partial_piv_lu();
    let mut mh = Mat::<f64>::from_fn(ni, ni + 1, |i, j| if j < ni { model.s[(i, j)] } else { model.g1[i] });
    lu.solve_in_place_with_conj(faer::Conj::No, mh.as_mut());
    let m = mh.as_ref().subcols(0, ni).to_owned();
    let h: Vec<f64> = (0..ni).map(|i| mh[(i, ni)]).collect();
    if h.iter().any(|x| !x.is_finite()) {
        return Err(SolverError::Singular { x_mm: f64::NAN });
    }
    let seconds_parameter_setup = t0.elapsed().as_secs_f64();
    let mut st = State {
        model,
        law: *law,
        nc,
        k,
        m,
        h,
        damage: vec![0.0; n_points],
        folded: vec![false; n_points],
        active: Vec::new(),
        in_active: vec![false; n_points],
        v: vec![0.0; ni],
    };
    let t1 = Instant::now();
    let a0 = model.line.breaks[0];
    let lambda_max = params.max_opening_mm / model.opening_per_lambda;
    let nominal = lambda_max / params.steps as f64;
    let mut curve = Curve::default();
    curve.points.push(CurvePoint {
        displacement_mm: 0.0,
        load_n: 0.0,
        crack_length_mm: a0,
        process_zone_mm: a0,
        t_stress_mpa: f64::NAN,
        dissipated_nmm: 0.0,
        external_work_nmm: 0.0,
        mean_separation_mm: [0.0; 2],
        newton_iterations: 0,
        path_controlled: false,
    });
    let (mut lambda, mut step, mut cuts_in_row) = (0.0f64, nominal, 0usize);
    // Opening control: increments of the separation of the most open unfailed point.
    let v_scale = p.tau_i / p.k0_i;
    let control_nominal = params
        .control_step_mm
        .unwrap_or(0.1 * (2.0 * p.g_ic / p.tau_i - v_scale));
    let mut control_step = control_nominal;
    let max_steps = 50 * params.steps;
    let mut trial_v = vec![0.0; ni];
    while lambda < lambda_max * (1.0 - 1e-12) {
        if curve.stats.steps >= max_steps {
            return Err(SolverError::PathNotCompleted {
                steps: max_steps,
                opening_mm: lambda * model.opening_per_lambda,
            });
        }
        let control = if params.path_following {
            st.control_unknown()
        } else {
            None
        };
        let mut trial_lambda = lambda;
        let control = control.map(|i| (i, st.v[i] + control_step));
        if control.is_none() {
            trial_lambda = (lambda + step).min(lambda_max);
        }
        for (i, t) in trial_v.iter_mut().enumerate() {
            *t = st.v[i] + (trial_lambda - lambda) * st.h[i];
        }
        match st.solve_step(
            &mut trial_lambda,
            &mut trial_v,
            control,
            params.tolerance,
            params.max_iterations,
        ) {
            Ok(iterations) => {
                st.v.clone_from(&trial_v);
                st.commit()?;
                lambda = trial_lambda;
                curve.stats.steps += 1;
                curve.stats.newton_iterations += iterations;
                curve.stats.max_active = curve.stats.max_active.max(st.active.len() * nc);
                let mut point = record(&st, lambda, iterations, curve.points.last(), params.t_stress)?;
                point.path_controlled = control.is_some();
                curve.points.push(point);
                cuts_in_row = 0;
                if iterations <= 6 {
                    step = (step * 1.5).min(nominal);
                    control_step = (control_step * 1.5).min(control_nominal);
                }
            }
            Err(residual) => {
                curve.stats.cutbacks += 1;
                cuts_in_row += 1;
                if cuts_in_row > params.max_cutbacks {
                    return Err(SolverError::NoConvergence {
                        step: curve.stats.steps + 1,
                        opening_mm: trial_lambda * model.opening_per_lambda,
                        cutbacks: cuts_in_row - 1,
                        residual,
                    });
                }
                step *= 0.5;
                control_step *= 0.5;
            }
        }
    }
    curve.stats.failed_points = st.folded.iter().filter(|f| **f).count();
    curve.stats.seconds_parameter_setup = seconds_parameter_setup;
    curve.stats.seconds_stepping = t1.elapsed().as_secs_f64();
    Ok(curve)
}

/// The curve point of the converged state at load λ.
fn record(
    st: &State<'_>,
    lambda: f64,
    iterations: usize,
    prev: Option<&CurvePoint>,
    t_stress: bool,
) -> Result<CurvePoint, SolverError> {
    let model = st.model;
    let nc = st.nc;
    let n_points = st.damage.len();
    let mut tau = vec![0.0; n_points * nc];
    let (mut dissipated, mut crack, mut zone) = (0.0, model.line.breaks[0], model.line.breaks[0]);
    let (mut mean, mut length) = ([0.0; 2], 0.0);
    for g in 0..n_points {
        let delta = st.delta(&st.v, g);
        let w = model.ops.w[g];
        mean = [mean[0] + w * delta[0], mean[1] + w * delta[1]];
        length += w;
        let t = st.law.respond(delta, st.damage[g]).traction;
        tau[g * nc..(g + 1) * nc].copy_from_slice(&t[..nc]);
        let d = st.damage[g];
        if d > 0.0 {
            let x = model.ops.x[g];
            dissipated += model.ops.w[g] * st.law.dissipated(st.delta(&st.v, g), d);
            zone = f64::max(zone, x);
            if d >= 1.0 {
                crack = f64::max(crack, x);
            }
        }
    }
    let b = model.width;
    let load = b * (lambda * model.f_b - model.s_f.iter().zip(&tau).map(|(s, t)| s * t).sum::<f64>());
    let opening = lambda * model.opening_per_lambda;
    let work = prev.map_or(0.0, |p| {
        p.external_work_nmm + 0.5 * (p.load_n + load) * (opening - p.displacement_mm)
    });
    let t_stress_mpa = if t_stress {
        let u = model.reconstruct(lambda, &tau);
        let body = model.load.body;
        let off = model.offsets[body];
        let n = model.bodies[body].rhs().len();
        let sol = model.bodies[body].solution_from(u[off..off + n].to_vec())?;
        let x = [crack + 0.01, model.line.y];
        sol.fields(x).map_err(SolveError::Post)?.stress[0]
    } else {
        f64::NAN
    };
    Ok(CurvePoint {
        displacement_mm: opening,
        load_n: load,
        crack_length_mm: crack,
        process_zone_mm: zone,
        t_stress_mpa,
        dissipated_nmm: b * dissipated,
        external_work_nmm: work,
        mean_separation_mm: [mean[0] / length, mean[1] / length],
        newton_iterations: iterations,
        path_controlled: false,
    })
}
