//! The interface system of one parameter set on a condensed model: the process-zone
//! Newton and the Woodbury update that removes failed points (module doc of `solver`).
//!
//! ```text
//! A = I + S diag(k) Ψ,  M = A⁻¹ S,  h = A⁻¹ g₁           (k = K₀ per sub-point unknown)
//! residual on the node unknowns D next to active sub-points Q:
//!     F_D(v, λ) = v_D − λ h_D + M_{D,Q} r_Q(v),   r = τ(v) − k v
//! Jacobian:  J = I + M_{D,Q} (T_Q − diag k_Q) Ψ_{Q,D}   (column −h_D for λ under separation control)
//! fold of failed points P:  M ← M + M_{:,P} (diag(1/k_P) − Ψ_P M_{:,P})⁻¹ Ψ_P M,  h likewise
//! ```
//! A Newton iteration allocates nothing once its workspace has grown to the largest process
//! zone; only a step in which points fail allocates (the Woodbury fold, rare events).
use std::sync::{Arc, Mutex};

use faer::linalg::solvers::SolveCore;
use faer::{Accum, Mat};

use super::controller::{Increment, NotConverged, Stepper};
use super::dense::DenseLu;
use super::sensitivity::{SensitivityTrack, SensitivityWorkspace};
use super::{CondensedModel, CurvePoint, ProcessZone, RunError};
use crate::cohesive::{CohesiveLaw, LawState};

/// Buffers of the process-zone Newton, grown once and reused by every iteration.
#[derive(Debug, Default)]
pub(super) struct NewtonWorkspace {
    /// Node unknowns iterated on (ascending).
    pub(super) du: Vec<usize>,
    /// Position of each node unknown in `du` (valid for the entries of `du`).
    pub(super) pos: Vec<usize>,
    /// Sub-point unknowns of the active set, their r = τ − k v, the tangents per sub-point.
    qu: Vec<usize>,
    r: Vec<f64>,
    pub(super) tangents: Vec<[[f64; 2]; 2]>,
    /// Residual, then the Newton correction.
    f: Vec<f64>,
    /// Jacobian, column-major, then its LU factors.
    pub(super) jac: Vec<f64>,
    pub(super) lu: DenseLu,
}

/// M = A⁻¹ S and h = A⁻¹ g₁ with A = I + S diag(k) Ψ for the stiffnesses `k` per sub-point
/// unknown (one dense LU).
///
/// # Errors
/// [`RunError::SingularInterface`] when A is singular.
fn interface_operators(model: &CondensedModel, k: &[f64]) -> Result<(Mat<f64>, Vec<f64>), RunError> {
    let nc = model.ops.nc;
    let (ni, nq) = (model.g1.len(), model.s.ncols());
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
    if h.iter()
        .chain(m.col_iter().flat_map(|c| c.iter()))
        .any(|x| !x.is_finite())
    {
        return Err(RunError::SingularInterface);
    }
    Ok((m, h))
}

/// Which separation path following controls ([`InterfaceSystem::control_unknown`]).
#[derive(Clone, Copy, Debug, PartialEq)]
enum ControlRule {
    /// The most separated unfailed point: the first choice. On a bridging law's long
    /// bridged crack it is at the mouth, whose separation grows smoothly with the load line.
    MostSeparated,
    /// The most separated point ahead of the crack tip (for a bridging law, whose tip part
    /// has not failed), as the beam model controls: the retry when the first choice's
    /// Newton fails. The crack mouth closes while the tip part snaps back, and a larger mouth
    /// separation then has no equilibrium near the state (the runs that stalled or stopped
    /// on it, docs/composites.md, step 6). Only a retry: the direct sensitivities along
    /// steps that control the tip part of a bridging law are right (they agree with central
    /// differences of whole runs on the same step sequence) but large, the points of a fixed
    /// tip-step sequence moving along the curve (δ̇ −26 mm, Ṗ −145 N per unit of ln G₁ at
    /// 10 mm, against 3.2 mm and 20 N under the first choice), and a band's rate at a fixed
    /// opening cancels them through the slope between neighbouring points (docs/limitations.md),
    /// so the first choice stays the rule where it converges.
    /// For the bilinear family both rules pick the same point.
    AheadOfTip,
}

/// Bytes the cached interface operators of one model may take ([`OperatorCache`]).
const OPERATOR_CACHE_BYTES: usize = 64 << 20;

/// M = A⁻¹S and h = A⁻¹g₁ for one pair of initial stiffnesses.
type Operators = Arc<(Mat<f64>, Vec<f64>)>;

/// The interface operators of the (K₀_I, K₀_II) pairs a model ran last, most recent first,
/// within [`OPERATOR_CACHE_BYTES`]: A = I + S diag(k) Ψ depends on the law through K₀ alone,
/// and the points of a design share K₀ levels (five per factor in a central composite
/// design, shared by the points that vary τ_cr), so a run at a K₀ seen before copies M and h
/// instead of factorizing A (a fifth of a run of the paper's model). The operators are
/// computed by the same code either way: a cached run's curve is the uncached one's, bit for
/// bit.
#[derive(Default)]
pub(super) struct OperatorCache(Mutex<Vec<([u64; 2], Operators)>>);

impl OperatorCache {
    /// The operators for the stiffness pair `key` (bit patterns), computed by `compute` when
    /// not cached (outside the lock: runs with other K₀ do not wait).
    fn get_or_compute(
        &self,
        key: [u64; 2],
        compute: impl FnOnce() -> Result<(Mat<f64>, Vec<f64>), RunError>,
    ) -> Result<Operators, RunError> {
        let lock = || self.0.lock().unwrap_or_else(|e| e.into_inner());
        {
            let mut cache = lock();
            if let Some(k) = cache.iter().position(|e| e.0 == key) {
                let hit = cache.remove(k);
                cache.insert(0, hit.clone());
                return Ok(hit.1);
            }
        }
        let fresh: Operators = Arc::new(compute()?);
        let bytes = 8 * (fresh.0.nrows() * fresh.0.ncols() + fresh.1.len());
        let mut cache = lock();
        if !cache.iter().any(|e| e.0 == key) {
            cache.insert(0, (key, fresh.clone()));
            cache.truncate(OPERATOR_CACHE_BYTES / bytes.max(1));
        }
        Ok(fresh)
    }

    /// Stiffness pairs held.
    #[cfg(test)]
    fn len(&self) -> usize {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).len()
    }
}

/// The nonlinear state of one run on a condensed model.
pub(crate) struct InterfaceSystem<'a> {
    pub(super) model: &'a CondensedModel,
    pub(super) law: &'a dyn CohesiveLaw,
    /// Separation components per point (1 mirror, 2 otherwise).
    pub(super) nc: usize,
    /// Stiffness of each sub-point unknown inside A (K₀, or 0 once the point failed).
    pub(super) k: Vec<f64>,
    /// M = A⁻¹ S (node unknowns × sub-point unknowns) and h = A⁻¹ g₁.
    pub(super) m: Mat<f64>,
    pub(super) h: Vec<f64>,
    /// Per sub-point: committed history.
    pub(super) state: Vec<LawState>,
    /// Per sub-point: energy dissipated per unit area so far, (mode I, mode II) parts,
    /// accumulated step by step with the closed form of the law at each step's mode mix and
    /// split by its mode shares (exact on proportional steps, so exact in pure modes;
    /// path-dependent mixes are summed, not guessed from the end state).
    pub(super) dissipated: Vec<[f64; 2]>,
    /// Per sub-point: failed with its stiffness removed from A.
    pub(super) folded: Vec<bool>,
    /// Sub-points iterated on, and membership.
    pub(super) active: Vec<usize>,
    pub(super) in_active: Vec<bool>,
    /// Node unknowns and λ at the last accepted step, and of the trial step.
    pub(super) v: Vec<f64>,
    pub(super) lambda: f64,
    trial_v: Vec<f64>,
    trial_lambda: f64,
    /// Newton controls.
    tolerance: f64,
    max_iterations: usize,
    /// Reconstruct the bulk for the T-stress at every accepted step.
    pub(super) t_stress: bool,
    pub(super) ws: NewtonWorkspace,
    /// The unknown whose separation the trial step prescribed (None: λ prescribed).
    pub(super) trial_control: Option<usize>,
    /// Direct sensitivities, when the run follows them, and their buffers.
    pub(super) sensitivity: Option<SensitivityTrack>,
    pub(super) sensitivity_ws: SensitivityWorkspace,
    /// Sub-point tractions of the accepted state (recording buffer).
    pub(super) tau: Vec<f64>,
}

impl<'a> InterfaceSystem<'a> {
    /// Forms A = I + S diag(k) Ψ for `law`'s stiffnesses and solves M = A⁻¹ S, h = A⁻¹ g₁
    /// (one dense LU per pair of initial stiffnesses: the model's [`OperatorCache`] keeps
    /// the last ones).
    ///
    /// # Errors
    /// [`RunError::SingularInterface`] when A is singular.
    pub(crate) fn new(
        model: &'a CondensedModel,
        law: &'a dyn CohesiveLaw,
        tolerance: f64,
        max_iterations: usize,
        t_stress: bool,
    ) -> Result<Self, RunError> {
        let nc = model.ops.nc;
        let (ni, nq) = (model.g1.len(), model.s.ncols());
        let [k0_i, k0_ii] = law.initial_stiffness();
        let k: Vec<f64> = (0..nq).map(|e| if e % nc == 0 { k0_i } else { k0_ii }).collect();
        let operators =
            (model.operators).get_or_compute([k0_i.to_bits(), k0_ii.to_bits()], || interface_operators(model, &k))?;
        let (m, h) = (operators.0.clone(), operators.1.clone());
        let n_sub = model.ops.sub.len();
        Ok(Self {
            model,
            law,
            nc,
            k,
            m,
            h,
            state: vec![LawState::INTACT; n_sub],
            dissipated: vec![[0.0; 2]; n_sub],
            folded: vec![false; n_sub],
            active: Vec::new(),
            in_active: vec![false; n_sub],
            v: vec![0.0; ni],
            lambda: 0.0,
            trial_v: vec![0.0; ni],
            trial_lambda: 0.0,
            tolerance,
            max_iterations,
            t_stress,
            ws: NewtonWorkspace {
                pos: vec![usize::MAX; ni],
                ..NewtonWorkspace::default()
            },
            trial_control: None,
            sensitivity: None,
            sensitivity_ws: SensitivityWorkspace::default(),
            tau: vec![0.0; n_sub * nc],
        })
    }

    /// Separation (δn, δs) at sub-point q from node values `v`.
    pub(super) fn delta(&self, v: &[f64], q: usize) -> [f64; 2] {
        let sp = &self.model.ops.sub[q];
        let (a, b) = (sp.node * self.nc, (sp.node + 1) * self.nc);
        let mut d = [0.0; 2];
        for c in 0..self.nc {
            d[c] = sp.psi[0] * v[a + c] + sp.psi[1] * v[b + c];
        }
        d
    }

    /// Fills `ws.du` with the node unknowns touched by the active sub-points, ascending.
    pub(super) fn node_unknowns(&self, ws: &mut NewtonWorkspace) {
        let nc = self.nc;
        ws.du.clear();
        for &q in &self.active {
            let node = self.model.ops.sub[q].node;
            ws.du.extend(node * nc..(node + 2) * nc);
        }
        ws.du.sort_unstable();
        ws.du.dedup();
    }

    /// Fills `ws.qu`, `ws.r` (r = τ − k v) and `ws.tangents` for the active sub-points at
    /// node values `v`.
    pub(super) fn linearize(&self, v: &[f64], ws: &mut NewtonWorkspace) {
        let nc = self.nc;
        ws.qu.clear();
        ws.r.clear();
        ws.tangents.clear();
        for &q in &self.active {
            let d = self.delta(v, q);
            let resp = self.law.respond(d, self.state[q]);
            for c in 0..nc {
                let e = q * nc + c;
                ws.qu.push(e);
                ws.r.push(resp.traction[c] - self.k[e] * d[c]);
            }
            ws.tangents.push(resp.tangent);
        }
    }

    /// Fills `ws.f` with F_a = v_a − λ h_a + Σ_e M_ae r_e over `ws.du` (after
    /// [`Self::linearize`]); returns (max |F|, the separation scale max(v₀, max |v_D|)).
    fn residual(&self, lambda: f64, v: &[f64], ws: &mut NewtonWorkspace) -> (f64, f64) {
        ws.f.clear();
        let mut vmax = self.law.onset_opening()[0];
        for &i in &ws.du {
            let mut s = v[i] - lambda * self.h[i];
            for (b, &e) in ws.qu.iter().enumerate() {
                s += self.m[(i, e)] * ws.r[b];
            }
            ws.f.push(s);
            vmax = vmax.max(v[i].abs());
        }
        (ws.f.iter().fold(0.0f64, |m, x| m.max(x.abs())), vmax)
    }

    /// Fills `ws.jac` (column-major, |du|²) with J = I + M_{D,Q} R′, R′ = (T − k) ψ, and the
    /// column −h_D in place of the controlled unknown `slot` (after [`Self::linearize`]).
    pub(super) fn jacobian(&self, slot: Option<usize>, ws: &mut NewtonWorkspace) {
        let (n, nc) = (ws.du.len(), self.nc);
        ws.jac.clear();
        ws.jac.resize(n * n, 0.0);
        for a in 0..n {
            ws.jac[a * n + a] = 1.0;
        }
        for (k, &q) in self.active.iter().enumerate() {
            let sp = &self.model.ops.sub[q];
            for ce in 0..nc {
                let e = q * nc + ce;
                let col_m = self.m.col(e);
                for c in 0..nc {
                    let t = ws.tangents[k][ce][c] - if ce == c { self.k[e] } else { 0.0 };
                    if t == 0.0 {
                        continue;
                    }
                    for (side, psi) in [(sp.node, sp.psi[0]), (sp.node + 1, sp.psi[1])] {
                        let b = ws.pos[side * nc + c];
                        let coef = t * psi;
                        let col = &mut ws.jac[b * n..(b + 1) * n];
                        for (a, &i) in ws.du.iter().enumerate() {
                            col[a] += col_m[i] * coef;
                        }
                    }
                }
            }
        }
        if let Some(c) = slot {
            for (a, &i) in ws.du.iter().enumerate() {
                ws.jac[c * n + a] = -self.h[i];
            }
        }
    }

    /// Newton on the node unknowns next to the active sub-points; `v` holds the initial
    /// guess. Under displacement control λ is given; under separation control (`control` =
    /// (unknown, target)) that unknown is fixed at its target and λ is solved for instead.
    fn newton(
        &self,
        lambda: &mut f64,
        v: &mut [f64],
        control: Option<(usize, f64)>,
        ws: &mut NewtonWorkspace,
    ) -> Result<usize, f64> {
        self.node_unknowns(ws);
        let n = ws.du.len();
        let slot = control.and_then(|(i, _)| ws.du.iter().position(|&j| j == i));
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
        for (a, &i) in ws.du.iter().enumerate() {
            ws.pos[i] = a;
        }
        let mut last = f64::INFINITY;
        for it in 0..=self.max_iterations {
            self.linearize(v, ws);
            let (norm, vmax) = self.residual(*lambda, v, ws);
            if !norm.is_finite() {
                return Err(f64::NAN);
            }
            if norm <= self.tolerance * vmax {
                return Ok(it);
            }
            if it == self.max_iterations || norm > 1e6 * last.max(self.tolerance * vmax) {
                return Err(norm);
            }
            last = norm;
            self.jacobian(slot, ws);
            for x in ws.f.iter_mut() {
                *x = -*x;
            }
            ws.lu.solve_in_place(&mut ws.jac, n, &mut ws.f).ok_or(f64::NAN)?;
            for (a, &i) in ws.du.iter().enumerate() {
                if Some(a) == slot {
                    *lambda += ws.f[a];
                } else {
                    v[i] += ws.f[a];
                }
            }
        }
        Err(last)
    }

    /// v = λ h − M_{:,Q} r_Q for all node unknowns (after [`Self::linearize`]).
    fn full_field(&self, lambda: f64, v: &mut [f64], ws: &NewtonWorkspace) {
        for (vi, hi) in v.iter_mut().zip(&self.h) {
            *vi = lambda * hi;
        }
        for (&e, &r) in ws.qu.iter().zip(&ws.r) {
            if r != 0.0 {
                let col = self.m.col(e);
                for (i, vi) in v.iter_mut().enumerate() {
                    *vi -= col[i] * r;
                }
            }
        }
    }

    /// Newton, then adds newly damaged (and closing failed) sub-points and repeats.
    fn solve_step(
        &mut self,
        lambda: &mut f64,
        v: &mut [f64],
        control: Option<(usize, f64)>,
        ws: &mut NewtonWorkspace,
    ) -> Result<usize, f64> {
        let mut iterations = 0;
        let elastic_limit = {
            let [v_i, v_ii] = self.law.onset_opening();
            if self.nc == 1 {
                v_i
            } else {
                v_i.min(v_ii)
            }
        };
        for _pass in 0..10_000 {
            iterations += self.newton(lambda, v, control, ws)?;
            self.linearize(v, ws);
            self.full_field(*lambda, v, ws);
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
                    // below the smaller pure-mode onset no mix is damaged ([`CohesiveLaw::onset_opening`])
                    let open = d[0].max(0.0);
                    open * open + d[1] * d[1] > elastic_limit * elastic_limit
                        && self.law.damage(self.law.respond(d, LawState::INTACT).state) > 0.0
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

    /// The separation component (normal or shear) of largest magnitude among the nodes next
    /// to active sub-points that `rule` admits: the local crack-opening (or sliding) control.
    fn control_unknown(&self, rule: ControlRule) -> Option<usize> {
        let nc = self.nc;
        self.active
            .iter()
            .filter(|&&q| {
                !self.folded[q]
                    && match rule {
                        ControlRule::MostSeparated => self.law.damage(self.state[q]) < 1.0,
                        ControlRule::AheadOfTip => !self.law.is_cracked(self.state[q]),
                    }
            })
            .flat_map(|&q| [self.model.ops.sub[q].node, self.model.ops.sub[q].node + 1])
            .flat_map(|n| (0..nc).map(move |c| n * nc + c))
            .max_by(|&a, &b| self.v[a].abs().total_cmp(&self.v[b].abs()))
    }

    /// Solves the trial state from the accepted one with the separation of unknown `i`
    /// stepped by `step` (away from zero) and λ an unknown.
    fn solve_controlled(&mut self, i: Option<usize>, step: f64) -> Result<usize, NotConverged> {
        let i = i.ok_or(NotConverged {
            residual: f64::NAN,
            lambda: self.lambda,
        })?;
        self.solve_from(self.lambda, Some((i, self.v[i] + step.copysign(self.v[i]))))
    }

    /// Solves the trial state from the accepted one: λ starts at `lambda` (the target of an
    /// opening-controlled step); `control` = (unknown, target) fixes a separation instead.
    fn solve_from(&mut self, mut lambda: f64, control: Option<(usize, f64)>) -> Result<usize, NotConverged> {
        let mut v = std::mem::take(&mut self.trial_v);
        for ((t, vi), hi) in v.iter_mut().zip(&self.v).zip(&self.h) {
            *t = vi + (lambda - self.lambda) * hi;
        }
        self.trial_control = control.map(|(i, _)| i);
        let mut ws = std::mem::take(&mut self.ws);
        let result = self.solve_step(&mut lambda, &mut v, control, &mut ws);
        self.ws = ws;
        self.trial_v = v;
        self.trial_lambda = lambda;
        result.map_err(|residual| NotConverged { residual, lambda })
    }

    /// Commits the history of the accepted state and folds the failed open sub-points out
    /// of A (Woodbury, module doc).
    fn commit(&mut self) -> Result<(), RunError> {
        let mut fold = Vec::new();
        for &q in &self.active {
            let delta = self.delta(&self.v, q);
            let resp = self.law.respond(delta, self.state[q]);
            if resp.state != self.state[q] {
                let released = self.law.dissipated(delta, resp.state) - self.law.dissipated(delta, self.state[q]);
                let shares = self.law.mode_shares(delta);
                for (d, s) in self.dissipated[q].iter_mut().zip(shares) {
                    *d += s * released;
                }
            }
            self.state[q] = resp.state;
            if self.law.damage(resp.state) >= 1.0 && delta[0] >= 0.0 && !self.folded[q] {
                fold.push(q);
            }
        }
        if fold.is_empty() {
            return Ok(());
        }
        let nc = self.nc;
        let p: Vec<usize> = fold.iter().flat_map(|&q| (0..nc).map(move |c| q * nc + c)).collect();
        self.fold(&p).map_err(|()| RunError::Singular {
            x_mm: self.model.ops.sub[fold[0]].x,
        })?;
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

    /// Removes the stiffness of the sub-point unknowns `p` from A by the Woodbury update of
    /// M and h (module doc); Err when the capacitance matrix is singular.
    fn fold(&mut self, p: &[usize]) -> Result<(), ()> {
        let nc = self.nc;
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
        if !(0..np).all(|a| cmat[(a, a)].is_finite()) {
            return Err(());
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
            return Err(());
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
        for &e in p {
            self.k[e] = 0.0;
        }
        Ok(())
    }
}

impl Stepper for InterfaceSystem<'_> {
    fn lambda(&self) -> f64 {
        self.lambda
    }

    fn trial_lambda(&self) -> f64 {
        self.trial_lambda
    }

    fn opening_at(&self, lambda: f64) -> f64 {
        lambda * self.model.opening_per_lambda
    }

    fn can_control_separation(&self) -> bool {
        self.control_unknown(ControlRule::MostSeparated).is_some()
    }

    /// A separation step controls the most separated unfailed point; when its Newton fails
    /// and the most separated point ahead of the crack tip is another one, the step is
    /// retried controlling that point ([`ControlRule`]).
    fn solve(&mut self, increment: Increment) -> Result<usize, NotConverged> {
        match increment {
            Increment::Load(target) => self.solve_from(target, None),
            Increment::Separation(step) => {
                let first = self.control_unknown(ControlRule::MostSeparated);
                match self.solve_controlled(first, step) {
                    Err(failure) => match self.control_unknown(ControlRule::AheadOfTip) {
                        Some(tip) if Some(tip) != first => self.solve_controlled(Some(tip), step),
                        _ => Err(failure),
                    },
                    converged => converged,
                }
            }
        }
    }

    fn accept(&mut self, iterations: usize, previous: &CurvePoint) -> Result<CurvePoint, RunError> {
        self.v.copy_from_slice(&self.trial_v);
        self.lambda = self.trial_lambda;
        self.propagate_sensitivity()?;
        self.commit()?;
        self.record(iterations, previous)
    }

    fn softening_zone(&self) -> ProcessZone {
        ProcessZone::of(
            self.active
                .iter()
                .filter(|&&q| {
                    let d = self.law.damage(self.state[q]);
                    !self.folded[q] && d > 0.0 && d < 1.0
                })
                .map(|&q| {
                    let sp = &self.model.ops.sub[q];
                    (sp.x, sp.node, sp.node + 1)
                }),
        )
    }

    fn active_unknowns(&self) -> usize {
        self.active.len() * self.nc
    }

    fn failed_points(&self) -> usize {
        self.folded.iter().filter(|f| **f).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cohesive::{BilinearLaw, CohesiveParams};
    use crate::par::Par;
    use crate::specimen::DcbConfig;

    /// The paper specimen (a₀ = 50) on a coarse discretization: 4 × 2 mm adherend particles,
    /// 0.5 mm separation nodes; about 0.1 s to set up.
    fn coarse_dcb() -> (CondensedModel, BilinearLaw) {
        let mut cfg: DcbConfig = toml::from_str(include_str!("../../configs/paper_mode1_a50.toml")).unwrap();
        cfg.discretization.adherend = [4.0, 2.0];
        cfg.discretization.crack_path_dx = Some(2.0);
        cfg.discretization.cohesive = 0.5;
        let law = BilinearLaw::new(cfg.cohesive_params()).unwrap();
        (cfg.build(Par::Seq).unwrap(), law)
    }

    /// Steps displacement-controlled to opening `opening_mm` in steps of 0.02 mm.
    fn step_to(system: &mut InterfaceSystem<'_>, opening_mm: f64) {
        let mut point = CurvePoint::unloaded(system.model.line.nodes[0]);
        while system.opening_at(system.lambda) < opening_mm - 1e-12 {
            let target = (system.lambda + 0.02 / system.model.opening_per_lambda)
                .min(opening_mm / system.model.opening_per_lambda);
            let iterations = system.solve(Increment::Load(target)).unwrap();
            point = system.accept(iterations, &point).unwrap();
        }
    }

    #[test]
    fn the_condensed_jacobian_matches_central_differences_in_the_softening_zone() {
        // at a trial state past a converged one: every active point is on its loading branch,
        // so the residual is smooth there; h = 1e-7 v₀ gives a truncation error O(h²) far
        // below the 1e-6 tolerance relative to the largest entry
        let (model, law) = coarse_dcb();
        let mut system = InterfaceSystem::new(&model, &law, 1e-9, 30, false).unwrap();
        step_to(&mut system, 1.2);
        assert!(system.folded.iter().any(|&f| f), "the crack has not grown yet");
        let target = system.lambda + 0.01 / model.opening_per_lambda;
        system.solve(Increment::Load(target)).unwrap();
        let damaged = system
            .active
            .iter()
            .filter(|&&q| {
                let d = system.delta(&system.trial_v, q);
                law.damage(law.respond(d, system.state[q]).state) > law.damage(system.state[q])
            })
            .count();
        assert!(damaged >= 5, "only {damaged} softening points");
        let mut ws = NewtonWorkspace {
            pos: vec![usize::MAX; system.h.len()],
            ..NewtonWorkspace::default()
        };
        let v = system.trial_v.clone();
        system.node_unknowns(&mut ws);
        for (a, &i) in ws.du.iter().enumerate() {
            ws.pos[i] = a;
        }
        // the λ column (separation control) in place of the first unknown's
        for slot in [None, Some(0)] {
            system.linearize(&v, &mut ws);
            system.jacobian(slot, &mut ws);
            let (n, jac) = (ws.du.len(), ws.jac.clone());
            let largest = jac.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let h = 1e-7 * law.onset_opening()[0];
            for b in 0..n {
                let column = |sign: f64, ws: &mut NewtonWorkspace| {
                    let (mut vp, mut lp) = (v.clone(), target);
                    if slot == Some(b) {
                        lp += sign * h;
                    } else {
                        vp[ws.du[b]] += sign * h;
                    }
                    system.linearize(&vp, ws);
                    system.residual(lp, &vp, ws);
                    ws.f.clone()
                };
                let (up, down) = (column(1.0, &mut ws), column(-1.0, &mut ws));
                for a in 0..n {
                    let fd = (up[a] - down[a]) / (2.0 * h);
                    assert!(
                        (jac[b * n + a] - fd).abs() <= 1e-6 * largest,
                        "slot {slot:?}: J[{a}][{b}] = {} against {fd}",
                        jac[b * n + a]
                    );
                }
            }
        }
    }

    #[test]
    fn a_run_at_a_cached_initial_stiffness_is_the_uncached_run() {
        // K₀ = 2940, then 2000, then 2940 again: the third run copies the first one's
        // operators and must give its curve bit for bit, as a model that never saw K₀ does
        let (model, law) = coarse_dcb();
        let other = BilinearLaw::new(CohesiveParams {
            k0_i: 2000.0,
            k0_ii: 2000.0,
            ..law.params()
        })
        .unwrap();
        let run = |m: &CondensedModel, l: &BilinearLaw| {
            let mut system = InterfaceSystem::new(m, l, 1e-9, 30, false).unwrap();
            step_to(&mut system, 1.2);
            (system.v.clone(), system.lambda, system.m.clone())
        };
        let first = run(&model, &law);
        run(&model, &other);
        assert_eq!(model.operators.len(), 2);
        let again = run(&model, &law);
        assert_eq!(model.operators.len(), 2);
        let (fresh_model, _) = coarse_dcb();
        let fresh = run(&fresh_model, &law);
        for (a, b) in [(&first, &again), (&first, &fresh)] {
            assert!(a.0.iter().zip(&b.0).all(|(x, y)| x.to_bits() == y.to_bits()));
            assert_eq!(a.1.to_bits(), b.1.to_bits());
            assert!((0..a.2.ncols()).all(|j| (0..a.2.nrows()).all(|i| a.2[(i, j)].to_bits() == b.2[(i, j)].to_bits())));
        }
    }

    #[test]
    fn the_woodbury_fold_equals_a_fresh_factorization() {
        // M and h after the failed points were folded out one step at a time, against
        // A = I + S diag(k) Ψ formed and factorized afresh with their stiffness removed:
        // round-off of a few updates, well below 1e-9 of the largest entry
        let (model, law) = coarse_dcb();
        let mut system = InterfaceSystem::new(&model, &law, 1e-9, 30, false).unwrap();
        step_to(&mut system, 1.6);
        let folded = system.folded.iter().filter(|&&f| f).count();
        assert!(folded >= 10, "only {folded} failed points");
        assert!(system.k.iter().filter(|&&k| k == 0.0).count() == folded * system.nc);
        let (m, h) = interface_operators(&model, &system.k).unwrap();
        let scale = m
            .col_iter()
            .flat_map(|c| c.iter().copied())
            .fold(0.0f64, |a, x| a.max(x.abs()));
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                assert!((m[(i, j)] - system.m[(i, j)]).abs() <= 1e-9 * scale, "M[{i}][{j}]");
            }
        }
        let h_scale = h.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        for (a, b) in h.iter().zip(&system.h) {
            assert!((a - b).abs() <= 1e-9 * h_scale);
        }
    }
}
