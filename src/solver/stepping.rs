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
    /// Final load-line displacement of the driven arm [mm] instead of the opening: the arm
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
    /// Increment of the controlled separation [mm] (default (v_f − v₀)/10 of mode I).
    #[serde(default)]
    pub control_step_mm: Option<f64>,
    /// Fewest separation nodes the developed process zone must span once the crack grows;
    /// a run with fewer stops with [`SolverError::UnresolvedProcessZone`] naming the spacing
    /// to use (see the README's stress tests for how the peak error grows below it).
    /// 0 switches the check off. Requirement: ≤ 1000.
    #[serde(default = "SteppingParams::default_process_zone_nodes")]
    pub min_process_zone_nodes: usize,
    /// Largest energy-balance error |W − ½ΣFδ − D|/W accepted along the curve; a run above
    /// it stops with [`SolverError::EnergyBalance`] (a curve that does not conserve energy is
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
         (residual {residual:.3e}); use more steps or a finer cohesive spacing, loading.path_following = true if \
         the load drops suddenly, and a regular particle grid with support_factor ≤ 3.5 (README: stress tests)"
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
        /// Opening reached [mm].
        opening_mm: f64,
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
        /// Length of the softening zone [mm].
        length_mm: f64,
        /// Nodes it spans.
        nodes: usize,
        /// Nodes required.
        required: usize,
        /// The current node spacing on the crack path [mm].
        spacing_mm: f64,
        /// A spacing that would give `required` nodes [mm].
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
        /// Position of the point [mm].
        x_mm: f64,
    },
}

/// Mutable state of a run on a condensed model (see the module doc of `solver`).
struct State<'a> {
    model: &'a CondensedModel,
    law: MixedModeLaw,
    nc: usize,
    /// Stiffness of each sub-point unknown inside A (K0, or 0 once the point failed).
    k: Vec<f64>,
    /// M = A⁻¹ S (node unknowns × sub-point unknowns) and h = A⁻¹ g₁.
    m: Mat<f64>,
    h: Vec<f64>,
    /// Per sub-point: committed damage, folded (failed, stiffness removed), active.
    damage: Vec<f64>,
    /// Per sub-point: energy dissipated per unit area so far, (mode I, mode II) parts,
    /// accumulated step by step with the closed form of the law at each step's mode mix and
    /// split by its mode shares (exact on proportional steps, so exact in pure modes;
    /// path-dependent mixes are summed, not guessed from the end state).
    dissipated: Vec<[f64; 2]>,
    folded: Vec<bool>,
    active: Vec<usize>,
    in_active: Vec<bool>,
    /// Node unknowns at the last converged step.
    v: Vec<f64>,
}

impl<'a> State<'a> {
    /// Separation (δn, δs) at sub-point q from node values `v`.
    fn delta(&self, v: &[f64], q: usize) -> [f64; 2] {
        let sp = &self.model.ops.sub[q];
        let (a, b) = (sp.node * self.nc, (sp.node + 1) * self.nc);
        let mut d = [0.0; 2];
        for c in 0..self.nc {
            d[c] = sp.psi[0] * v[a + c] + sp.psi[1] * v[b + c];
        }
        d
    }

    fn respond(&self, v: &[f64], q: usize) -> crate::cohesive::LawResponse {
        self.law.respond(self.delta(v, q), self.damage[q])
    }

    /// The softening zone (0 < d < 1, not failed) of the committed state.
    fn softening_zone(&self) -> super::ProcessZone {
        super::ProcessZone::of(
            self.active
                .iter()
                .filter(|&&q| !self.folded[q] && self.damage[q] > 0.0 && self.damage[q] < 1.0)
                .map(|&q| {
                    let sp = &self.model.ops.sub[q];
                    (sp.x, sp.node, sp.node + 1)
                }),
        )
    }

    /// Node unknowns touched by the active sub-points, ascending.
    fn node_unknowns(&self) -> Vec<usize> {
        let mut nodes: Vec<usize> = self
            .active
            .iter()
            .flat_map(|&q| [self.model.ops.sub[q].node, self.model.ops.sub[q].node + 1])
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        let nc = self.nc;
        nodes
            .into_iter()
            .flat_map(|n| (0..nc).map(move |c| n * nc + c))
            .collect()
    }

    /// Sub-point unknowns of the active set, their r = τ − k v at node values `v`, and the
    /// law's tangent per active sub-point.
    fn linearize(&self, v: &[f64]) -> (Vec<usize>, Vec<f64>, Vec<[[f64; 2]; 2]>) {
        let nc = self.nc;
        let mut qu = Vec::with_capacity(self.active.len() * nc);
        let mut r = Vec::with_capacity(self.active.len() * nc);
        let mut tan = Vec::with_capacity(self.active.len());
        for &q in &self.active {
            let d = self.delta(v, q);
            let resp = self.law.respond(d, self.damage[q]);
            for c in 0..nc {
                let e = q * nc + c;
                qu.push(e);
                r.push(resp.traction[c] - self.k[e] * d[c]);
            }
            tan.push(resp.tangent);
        }
        (qu, r, tan)
    }

    /// v = λ h − M_{:,Q} r_Q for all node unknowns.
    fn full_field(&self, lambda: f64, qu: &[usize], r: &[f64], v: &mut [f64]) {
        for (i, vi) in v.iter_mut().enumerate() {
            *vi = lambda * self.h[i];
        }
        for (a, &e) in qu.iter().enumerate() {
            if r[a] != 0.0 {
                let col = self.m.col(e);
                for (i, vi) in v.iter_mut().enumerate() {
                    *vi -= col[i] * r[a];
                }
            }
        }
    }

    /// The separation component (normal or shear) of largest magnitude among the nodes next
    /// to unfailed damaged sub-points: the local crack-opening (or sliding) control.
    fn control_unknown(&self) -> Option<usize> {
        let nc = self.nc;
        self.active
            .iter()
            .filter(|&&q| !self.folded[q] && self.damage[q] < 1.0)
            .flat_map(|&q| [self.model.ops.sub[q].node, self.model.ops.sub[q].node + 1])
            .flat_map(|n| (0..nc).map(move |c| n * nc + c))
            .max_by(|&a, &b| self.v[a].abs().total_cmp(&self.v[b].abs()))
    }

    /// Newton on the node unknowns next to the active sub-points; `v` holds the initial
    /// guess. Under displacement control λ is given; under opening control (`control` =
    /// (unknown, target)) that unknown is fixed at its target and λ is solved for instead
    /// (its Jacobian column is ∂F/∂λ = −h).
    fn newton(
        &self,
        lambda: &mut f64,
        v: &mut [f64],
        control: Option<(usize, f64)>,
        tol: f64,
        max_it: usize,
    ) -> Result<usize, f64> {
        let du = self.node_unknowns();
        let n = du.len();
        let slot = control.and_then(|(i, _)| du.iter().position(|&j| j == i));
        if let Some((i, target)) = control {
            v[i] = target;
            if slot.is_none() {
                if self.h[i].abs() < f64::MIN_POSITIVE {
                    return Err(f64::NAN);
                }
                *lambda = target / self.h[i];
            }
        }
        if n == 0 {
            return Ok(0);
        }
        let nc = self.nc;
        let mut pos = vec![usize::MAX; self.h.len()];
        for (a, &i) in du.iter().enumerate() {
            pos[i] = a;
        }
        let scale = self.law.params().tau_i / self.law.params().k0_i;
        let mut last = f64::INFINITY;
        for it in 0..=max_it {
            let (qu, r, tan) = self.linearize(v);
            // F_a = v_a − λ h_a + Σ_e M_ae r_e
            let mut f = vec![0.0; n];
            let mut vmax = scale;
            for (a, &i) in du.iter().enumerate() {
                let mut s = v[i] - *lambda * self.h[i];
                for (b, &e) in qu.iter().enumerate() {
                    s += self.m[(i, e)] * r[b];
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
            // J = I + M_{D,Q} R′,  R′_(q,ce),(node,c) = (T_q − k)_{ce,c} ψ_node
            let mut jac = Mat::<f64>::from_fn(n, n, |a, b| if a == b { 1.0 } else { 0.0 });
            for (k, &q) in self.active.iter().enumerate() {
                let sp = &self.model.ops.sub[q];
                for ce in 0..nc {
                    let e = q * nc + ce;
                    for c in 0..nc {
                        let t = tan[k][ce][c] - if ce == c { self.k[e] } else { 0.0 };
                        if t == 0.0 {
                            continue;
                        }
                        for (side, psi) in [(sp.node, sp.psi[0]), (sp.node + 1, sp.psi[1])] {
                            let b = pos[side * nc + c];
                            let coef = t * psi;
                            let col_m = self.m.col(e);
                            for (a, &i) in du.iter().enumerate() {
                                jac[(a, b)] += col_m[i] * coef;
                            }
                        }
                    }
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

    /// Newton, then adds newly damaged (and closing failed) sub-points and repeats.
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
            let (qu, r, _) = self.linearize(v);
            self.full_field(*lambda, &qu, &r, v);
            if let Some((i, target)) = control {
                v[i] = target;
            }
            let mut added = false;
            for q in 0..self.in_active.len() {
                if self.in_active[q] {
                    continue;
                }
                let d = self.delta(v, q);
                let enters = if self.folded[q] {
                    d[0] < 0.0
                } else {
                    self.law.respond(d, 0.0).damage > 0.0
                };
                if enters {
                    self.in_active[q] = true;
                    self.active.push(q);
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

    /// Commits damage and folds the failed open sub-points out of A:
    /// M ← M + M_{:,P} (diag(1/k_P) − Ψ_P M_{:,P})⁻¹ Ψ_P M,  h likewise (Woodbury).
    fn commit(&mut self) -> Result<(), SolverError> {
        let mut fold = Vec::new();
        for &q in &self.active {
            let resp = self.respond(&self.v, q);
            if resp.damage > self.damage[q] {
                let delta = self.delta(&self.v, q);
                let released = self.law.dissipated(delta, resp.damage) - self.law.dissipated(delta, self.damage[q]);
                let shares = self.law.mode_shares(delta);
                for (d, s) in self.dissipated[q].iter_mut().zip(shares) {
                    *d += s * released;
                }
            }
            self.damage[q] = resp.damage;
            if resp.damage >= 1.0 && self.delta(&self.v, q)[0] >= 0.0 && !self.folded[q] {
                fold.push(q);
            }
        }
        if fold.is_empty() {
            return Ok(());
        }
        let nc = self.nc;
        let p: Vec<usize> = fold.iter().flat_map(|&q| (0..nc).map(move |c| q * nc + c)).collect();
        let (ni, nq, np) = (self.h.len(), self.k.len(), p.len());
        // Ψ_P rows: (q, c) → ψ over the node unknowns of its segment
        let psi_row = |e: usize| {
            let (q, c) = (e / nc, e % nc);
            let sp = &self.model.ops.sub[q];
            [(sp.node * nc + c, sp.psi[0]), ((sp.node + 1) * nc + c, sp.psi[1])]
        };
        let cmat = Mat::<f64>::from_fn(np, np, |a, b| {
            let diag = if a == b { 1.0 / self.k[p[a]] } else { 0.0 };
            diag - psi_row(p[a]).iter().map(|&(i, w)| w * self.m[(i, p[b])]).sum::<f64>()
        });
        let singular = || SolverError::Singular {
            x_mm: self.model.ops.sub[fold[0]].x,
        };
        if !(0..np).all(|a| cmat[(a, a)].is_finite()) {
            return Err(singular());
        }
        // Z = C⁻¹ [Ψ_P M | Ψ_P h]
        let mut z = Mat::<f64>::from_fn(np, nq + 1, |a, j| {
            psi_row(p[a])
                .iter()
                .map(|&(i, w)| w * if j < nq { self.m[(i, j)] } else { self.h[i] })
                .sum::<f64>()
        });
        cmat.partial_piv_lu()
            .solve_in_place_with_conj(faer::Conj::No, z.as_mut());
        if z.col_iter().any(|c| c.iter().any(|x| !x.is_finite())) {
            return Err(singular());
        }
        let u = Mat::<f64>::from_fn(ni, np, |i, a| self.m[(i, p[a])]);
        faer::linalg::matmul::matmul(
            self.m.as_mut(),
            Accum::Add,
            u.as_ref(),
            z.as_ref().subcols(0, nq),
            1.0,
            faer::Par::Seq,
        );
        for i in 0..ni {
            self.h[i] += (0..np).map(|a| u[(i, a)] * z[(a, nq)]).sum::<f64>();
        }
        for &e in &p {
            self.k[e] = 0.0;
        }
        for &q in &fold {
            self.folded[q] = true;
            self.in_active[q] = false;
        }
        let mut active = std::mem::take(&mut self.active);
        active.retain(|&q| !self.folded[q] || self.delta(&self.v, q)[0] < 0.0);
        for &q in &active {
            self.in_active[q] = true;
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
    let (ni, nq) = (model.g1.len(), model.s.ncols());
    let p = law.params();
    let k: Vec<f64> = (0..nq).map(|e| if e % nc == 0 { p.k0_i } else { p.k0_ii }).collect();
    // A = I + S diag(k) Ψ
    let mut a = Mat::<f64>::from_fn(ni, ni, |i, j| if i == j { 1.0 } else { 0.0 });
    for (q, sp) in model.ops.sub.iter().enumerate() {
        for c in 0..nc {
            let e = q * nc + c;
            let col_s = model.s.col(e);
            for (node, psi) in [(sp.node, sp.psi[0]), (sp.node + 1, sp.psi[1])] {
                let coef = k[e] * psi;
                let mut col_a = a.col_mut(node * nc + c);
                for i in 0..ni {
                    col_a[i] += col_s[i] * coef;
                }
            }
        }
    }
    let lu = a.partial_piv_lu();
    let mut mh = Mat::<f64>::from_fn(ni, nq + 1, |i, j| if j < nq { model.s[(i, j)] } else { model.g1[i] });
    lu.solve_in_place_with_conj(faer::Conj::No, mh.as_mut());
    let m = mh.as_ref().subcols(0, nq).to_owned();
    let h: Vec<f64> = (0..ni).map(|i| mh[(i, nq)]).collect();
    if h.iter().any(|x| !x.is_finite()) {
        return Err(SolverError::SingularInterface);
    }
    let seconds_parameter_setup = t0.elapsed().as_secs_f64();
    let n_sub = model.ops.sub.len();
    let mut st = State {
        model,
        law: *law,
        nc,
        k,
        m,
        h,
        damage: vec![0.0; n_sub],
        dissipated: vec![[0.0; 2]; n_sub],
        folded: vec![false; n_sub],
        active: Vec::new(),
        in_active: vec![false; n_sub],
        v: vec![0.0; ni],
    };
    let t1 = Instant::now();
    let a0 = model.line.nodes[0];
    let lambda_max = match params.max_arm_displacement_mm {
        Some(d) => {
            d / model
                .arms
                .iter()
                .map(|a| a.displacement_per_lambda.abs())
                .fold(0.0, f64::max)
        }
        None => params.max_opening_mm / model.opening_per_lambda,
    };
    if !(lambda_max.is_finite() && lambda_max > 0.0) {
        return Err(InputError::Requirement {
            field: "loading",
            requirement:
                "a final opening reached by a positive load parameter (give max_arm_displacement_mm when δ₁ + δ₂ does not grow)",
            value: format!("{lambda_max}"),
        }
        .into());
    }
    let nominal = lambda_max / params.steps as f64;
    let mut curve = Curve::default();
    curve.points.push(CurvePoint::unloaded(a0));
    let (mut lambda, mut step, mut cuts_in_row) = (0.0f64, nominal, 0usize);
    // Opening control: increments of the separation of the most open unfailed point.
    let v_scale = p.tau_i / p.k0_i;
    let control_nominal = params
        .control_step_mm
        .unwrap_or(0.1 * (2.0 * p.g_ic / p.tau_i - v_scale));
    let mut control_step = control_nominal;
    let max_steps = params.step_budget();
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
        let control = control.map(|i| (i, st.v[i] + control_step.copysign(st.v[i])));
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
                if point.crack_length_mm > a0 {
                    curve.stats.process_zone = curve.stats.process_zone.longer(st.softening_zone());
                }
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
                    // a curve that already violates the energy balance is the deeper failure
                    curve.check_energy(params.max_energy_error)?;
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
    let spacing = model
        .line
        .nodes
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    curve.check_trustworthy(params, spacing)?;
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
    let sub = &model.ops.sub;
    let mut tau = vec![0.0; sub.len() * nc];
    let a0 = model.line.nodes[0];
    let (mut dissipated, mut crack, mut zone) = ([0.0; 2], a0, a0);
    let mut tip_dissipated_n_per_mm = [f64::NAN; 2];
    let (mut mean, mut length) = ([0.0; 2], 0.0);
    for (q, sp) in sub.iter().enumerate() {
        let delta = st.delta(&st.v, q);
        mean = [mean[0] + sp.w * delta[0], mean[1] + sp.w * delta[1]];
        length += sp.w;
        let t = st.law.respond(delta, st.damage[q]).traction;
        tau[q * nc..(q + 1) * nc].copy_from_slice(&t[..nc]);
        let d = st.damage[q];
        if d > 0.0 {
            let [di, dii] = st.dissipated[q];
            dissipated = [dissipated[0] + sp.w * di, dissipated[1] + sp.w * dii];
            zone = f64::max(zone, sp.x);
            if d >= 1.0 && sp.x > crack {
                crack = sp.x;
                tip_dissipated_n_per_mm = [di, dii];
            }
        }
    }
    let b = model.width;
    let arm_load =
        |k: usize| b * (lambda * model.f_b[k] - model.s_f[k].iter().zip(&tau).map(|(s, t)| s * t).sum::<f64>());
    let load = arm_load(0);
    let delta1 = lambda * model.arms[0].displacement_per_lambda;
    // the mirror model's image arm carries the same load and displacement
    let (load2, delta2) = match model.arms.get(1) {
        Some(a) => (arm_load(1), lambda * a.displacement_per_lambda),
        None if matches!(model.line.coupling, super::Coupling::Mirror { .. }) => (load, delta1),
        None => (0.0, 0.0),
    };
    let opening = lambda * model.opening_per_lambda;
    let work = prev.map_or(0.0, |p| {
        p.external_work_nmm
            + 0.5 * (p.load_n + load) * (delta1 - p.delta1_mm)
            + 0.5 * (p.load2_n + load2) * (delta2 - p.delta2_mm)
    });
    let t_stress_mpa = if t_stress {
        let u = model.reconstruct(lambda, &tau);
        let body = model.arms[0].output.body;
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
        delta1_mm: delta1,
        delta2_mm: delta2,
        load2_n: load2,
        crack_length_mm: crack,
        process_zone_mm: zone,
        t_stress_mpa,
        dissipated_nmm: b * (dissipated[0] + dissipated[1]),
        dissipated_by_mode_nmm: [b * dissipated[0], b * dissipated[1]],
        tip_dissipated_n_per_mm,
        external_work_nmm: work,
        mean_separation_mm: [mean[0] / length, mean[1] / length],
        newton_iterations: iterations,
        path_controlled: false,
    })
}
