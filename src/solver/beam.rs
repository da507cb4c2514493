//! The fast beam model: one Timoshenko arm on the bilinear cohesive foundation (pure mode I
//! by symmetry), for tests, previews and a coarse first stage of a fit.
//!
//! ```text
//! arm: EI = E′h³/12, κGA = (5/6) G h per unit width; 2-node elements, w and θ linear,
//!      bending ∫EI θ′², shear ∫κGA (w′ − θ)² with one-point (reduced) integration
//! foundation: nodal springs on [a₀, L] with tributary lengths t_i: f_i = t_i τ(2 w_i)
//! load line (x = 0): w = λ prescribed; far end: w = θ = 0; opening δ = 2λ
//! path following (`loading.path_following`): once a node is damaged, each step prescribes the
//!   separation increment Δs of the most separated damaged node c ahead of the crack tip
//!   instead of λ:
//!   K Δu + k_λ Δλ = −R,  2 Δw_c = Δs − g  (bordered; two solves with one factorization)
//! ```
//!
//! Path following matters for laws whose tip part is brittle against the arm (a trilinear law
//! with a strong, short tip part, e.g. τ₁ ≥ 50 MPa on the Hartlen laminate): as a tip node
//! fails, the load–opening path turns back by a sliver (a snap-back of one node), under
//! opening control no neighbouring equilibrium exists, the step is cut to round-off and the
//! run stalls at its step budget. Separation control of the tip passes the turning point; its
//! step is bounded by the load step ([`SeparationLimit::LoadStep`]), so that a run takes
//! about as many steps as under opening control.

use super::controller::{run_steps, Increment, NotConverged, Schedule, SeparationLimit, Stepper};
use super::model::{check_parameters, hash_floats};
use super::sensitivity::SensitivityTrack;
use super::{Curve, CurvePoint, ProcessZone, RunError, SteppingParams};
use crate::cohesive::{CohesiveLaw, LawState};
use crate::error::InputError;

/// A Timoshenko arm on a cohesive foundation.
#[derive(Clone, Debug)]
pub struct BeamModel {
    x: Vec<f64>,
    ei: f64,
    kga: f64,
    /// Tributary length of each node on the bonded part (0 on the pre-crack).
    trib: Vec<f64>,
    a0: f64,
    width: f64,
}

impl BeamModel {
    /// An arm of thickness `h`, plane-strain modulus `e_prime`, shear modulus `g`, nodes `x`
    /// (from the load line, increasing, the last at the clamp), bonded from `a0`, width `width`.
    pub fn new(h: f64, e_prime: f64, g: f64, x: Vec<f64>, a0: f64, width: f64) -> Result<Self, InputError> {
        InputError::require(
            x.len() >= 3 && x.windows(2).all(|w| w[1] > w[0]),
            "beam nodes",
            "≥ 3 increasing",
            x.len(),
        )?;
        InputError::require(
            h > 0.0 && e_prime > 0.0 && g > 0.0 && width > 0.0,
            "beam",
            "positive h, E′, G, B",
            h,
        )?;
        let n = x.len();
        let mut trib = vec![0.0; n];
        for i in 0..n - 1 {
            // each element's bonded part is shared by its two nodes
            let (l, r) = (x[i].max(a0), x[i + 1].max(a0));
            if r > l {
                trib[i] += 0.5 * (r - l);
                trib[i + 1] += 0.5 * (r - l);
            }
        }
        Ok(Self {
            x,
            ei: e_prime * h.powi(3) / 12.0,
            kga: 5.0 / 6.0 * g * h,
            trib,
            a0,
            width,
        })
    }

    /// Elastic stiffness triplets over the free dofs (w₀ prescribed, last node clamped).
    /// Free dof numbering: θ₀ → 0, then (w_i, θ_i) for i = 1..n−2 → 1 + 2(i−1) + {0, 1}.
    fn dof(&self, node: usize, comp: usize) -> Option<usize> {
        let n = self.x.len();
        match (node, comp) {
            (0, 0) => None,
            (0, 1) => Some(0),
            (i, _) if i == n - 1 => None,
            (i, c) => Some(1 + 2 * (i - 1) + c),
        }
    }

    fn n_free(&self) -> usize {
        1 + 2 * (self.x.len() - 2)
    }

    /// Stiffness of element `e` on (w, θ) of its two nodes: bending on θ, EI/l [[1, −1],
    /// [−1, 1]]; shear κGA l bᵀb, b = [−1/l, −1/2, 1/l, −1/2].
    fn element_stiffness(&self, e: usize) -> [[f64; 4]; 4] {
        let l = self.x[e + 1] - self.x[e];
        let b = [-1.0 / l, -0.5, 1.0 / l, -0.5];
        let mut k = [[0.0; 4]; 4];
        for r in 0..4 {
            for c in 0..4 {
                k[r][c] = self.kga * l * b[r] * b[c];
            }
        }
        let kb = self.ei / l;
        k[1][1] += kb;
        k[3][3] += kb;
        k[1][3] -= kb;
        k[3][1] -= kb;
        k
    }

    /// Internal force of the element stiffness for all dofs (w, θ per node) of `u`.
    fn element_forces(&self, u: &[f64], out: &mut [f64], tri: Option<&mut Vec<(usize, usize, f64)>>) {
        out.iter_mut().for_each(|v| *v = 0.0);
        let mut tri = tri;
        for e in 0..self.x.len() - 1 {
            let idx = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3];
            let k = self.element_stiffness(e);
            for r in 0..4 {
                out[idx[r]] += (0..4).map(|c| k[r][c] * u[idx[c]]).sum::<f64>();
                if let Some(t) = tri.as_deref_mut() {
                    for c in 0..4 {
                        t.push((idx[r], idx[c], k[r][c]));
                    }
                }
            }
        }
    }

    /// The internal force on the deflection of the loaded end (node 0) per unit width: the
    /// load of the arm, from the first element alone (the only one on that dof).
    fn end_force(&self, u: &[f64]) -> f64 {
        let k = self.element_stiffness(0);
        (0..4).map(|c| k[0][c] * u[c]).sum()
    }

    /// Nodes of the arm.
    pub fn n_nodes(&self) -> usize {
        self.x.len()
    }

    /// Finest node spacing on the bonded part \[mm\].
    pub fn node_spacing_mm(&self) -> f64 {
        self.x
            .windows(2)
            .filter(|w| w[0] >= self.a0)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min)
    }

    /// Hash of the arm's data ([`super::SpecimenModel::fingerprint`]).
    pub fn fingerprint(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::hash::DefaultHasher::new();
        "timoshenko beam".hash(&mut h);
        let data = self.x.iter().chain(&self.trib).copied();
        hash_floats(&mut h, data.chain([self.ei, self.kga, self.a0, self.width]));
        h.finish()
    }

    /// The curve for `law` under `stepping` (displacement control with step cutting, the
    /// controller shared with the SSPH model).
    ///
    /// # Errors
    /// [`RunError`] as [`super::run`].
    pub fn run(&self, law: &dyn CohesiveLaw, stepping: &SteppingParams) -> Result<Curve, RunError> {
        self.run_with_sensitivities(law, stepping, &[])
    }

    /// [`Self::run`] with the direct sensitivities to the law parameters `parameters`
    /// ([`super::SpecimenModel::run_with_sensitivities`]).
    ///
    /// # Errors
    /// As [`Self::run`]; an index past the law's parameters.
    pub fn run_with_sensitivities(
        &self,
        law: &dyn CohesiveLaw,
        stepping: &SteppingParams,
        parameters: &[usize],
    ) -> Result<Curve, RunError> {
        stepping.validate()?;
        check_parameters(law, parameters)?;
        let lambda_max = 0.5 * stepping.max_opening_mm;
        let mut arm = self.state(law, stepping, parameters, lambda_max);
        let schedule = Schedule {
            lambda_max,
            // separation control: a tenth of the mode I softening range, as the SSPH model's
            separation_step: Some(stepping.control_step_mm.unwrap_or(0.1 * law.softening_range())),
            separation_limit: SeparationLimit::LoadStep,
            a0: self.a0,
            node_spacing_mm: self.node_spacing_mm(),
        };
        let mut curve = run_steps(&mut arm, stepping, schedule)?;
        curve.sensitivity = arm.sensitivity.take().map(SensitivityTrack::finish);
        Ok(curve)
    }

    /// The unloaded state of a run of `law` to `lambda_max` that follows the sensitivities
    /// to `parameters` (none: no track).
    fn state<'a>(
        &'a self,
        law: &'a dyn CohesiveLaw,
        stepping: &SteppingParams,
        parameters: &[usize],
        lambda_max: f64,
    ) -> BeamState<'a> {
        let n = self.x.len();
        BeamState {
            model: self,
            law,
            tolerance: stepping.tolerance,
            max_iterations: stepping.max_iterations,
            u: vec![0.0; 2 * n],
            trial: vec![0.0; 2 * n],
            state: vec![LawState::INTACT; n],
            dissipated: vec![0.0; n],
            lambda: 0.0,
            trial_lambda: 0.0,
            trial_control: None,
            ws: BeamWorkspace::new(n, self.n_free()),
            sensitivity: (!parameters.is_empty()).then(|| SensitivityTrack::new(law, parameters, n, 2 * n, lambda_max)),
        }
    }
}

/// How a node responds to parameter changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum NodeKind {
    /// Intact on the elastic branch (δ ≤ v₀, or in contact): linearly, K̇₀ δ.
    Elastic,
    /// Failed and open: not at all.
    Failed,
    /// Through the law.
    Damaged,
}

impl NodeKind {
    /// The kind of a node of `law` with committed history `state` at opening `delta`.
    fn of(law: &dyn CohesiveLaw, state: LawState, delta: f64) -> Self {
        if state == LawState::INTACT && delta <= law.onset_opening()[0] {
            Self::Elastic
        } else if delta > 0.0 && law.damage(state) >= 1.0 {
            Self::Failed
        } else {
            Self::Damaged
        }
    }
}

/// Buffers of the beam's Newton, allocated once per run.
struct BeamWorkspace {
    fint: Vec<f64>,
    triplets: Vec<(usize, usize, f64)>,
    residual: Vec<f64>,
    /// ∂R/∂λ over the free dofs (the stiffness column of w₀), then its solve K⁻¹(−∂R/∂λ).
    load_column: Vec<f64>,
    band: Banded,
    /// Sensitivities: −∂R/∂θ_j over the free dofs, then its solve.
    rate_rhs: Vec<f64>,
    /// Sensitivities: each node's [`NodeKind`] at the accepted state, and for a damaged one
    /// the rate of its history along a unit opening rate (no parameter varied).
    kinds: Vec<NodeKind>,
    history_per_opening: Vec<[f64; 2]>,
}

impl BeamWorkspace {
    fn new(n_nodes: usize, n_free: usize) -> Self {
        Self {
            fint: vec![0.0; 2 * n_nodes],
            triplets: Vec::with_capacity(16 * n_nodes),
            residual: vec![0.0; n_free],
            load_column: vec![0.0; n_free],
            band: Banded::zeros(n_free, 3),
            rate_rhs: vec![0.0; n_free],
            kinds: vec![NodeKind::Elastic; n_nodes],
            history_per_opening: vec![[0.0; 2]; n_nodes],
        }
    }
}

/// The nonlinear state of one run of the beam model.
struct BeamState<'a> {
    model: &'a BeamModel,
    law: &'a dyn CohesiveLaw,
    tolerance: f64,
    max_iterations: usize,
    /// (w, θ) per node at the accepted step and of the trial step.
    u: Vec<f64>,
    trial: Vec<f64>,
    /// Committed history per node.
    state: Vec<LawState>,
    /// Energy per unit area dissipated per node so far (mode I) \[N/mm\].
    dissipated: Vec<f64>,
    lambda: f64,
    trial_lambda: f64,
    /// The node whose separation the trial step prescribed (None: λ prescribed).
    trial_control: Option<usize>,
    ws: BeamWorkspace,
    /// Direct sensitivities, when the run follows them.
    sensitivity: Option<SensitivityTrack>,
}

impl BeamState<'_> {
    /// The residual R, the tangent K_T (banded, not factorized) and the load column ∂R/∂λ
    /// over the free dofs at the trial state.
    fn assemble(&mut self) {
        let m = self.model;
        let ws = &mut self.ws;
        let u = &self.trial;
        ws.triplets.clear();
        m.element_forces(u, &mut ws.fint, Some(&mut ws.triplets));
        ws.residual.iter_mut().for_each(|r| *r = 0.0);
        ws.load_column.iter_mut().for_each(|r| *r = 0.0);
        ws.band.clear();
        for &(r, c, v) in &ws.triplets {
            match (m.dof(r / 2, r % 2), m.dof(c / 2, c % 2)) {
                (Some(fr), Some(fc)) => ws.band.add(fr, fc, v),
                // column of w₀ = λ (global dof 0)
                (Some(fr), None) if c == 0 => ws.load_column[fr] += v,
                _ => {}
            }
        }
        for (k, f) in ws.fint.iter().enumerate() {
            if let Some(fk) = m.dof(k / 2, k % 2) {
                ws.residual[fk] += f;
            }
        }
        for i in 0..m.x.len() {
            if m.trib[i] > 0.0 {
                if let Some(fw) = m.dof(i, 0) {
                    let r = self.law.respond([2.0 * u[2 * i], 0.0], self.state[i]);
                    ws.residual[fw] += m.trib[i] * r.traction[0];
                    ws.band.add(fw, fw, m.trib[i] * 2.0 * r.tangent[0][0]);
                }
            }
        }
    }

    /// Newton on the free dofs: with w₀ = u[0] = λ fixed (`control` None), or with λ an
    /// unknown and the deflection of node `c` prescribed (`control` Some((c, w_c)), the
    /// bordered system of the module doc). Banded LU of the tangent per iteration
    /// (half-bandwidth 3). Allocates nothing.
    fn newton(&mut self, control: Option<(usize, f64)>) -> Result<usize, f64> {
        let m = self.model;
        let n = m.x.len();
        let scale = self.law.initial_stiffness()[0] * self.law.onset_opening()[0];
        for it in 0..=self.max_iterations {
            self.assemble();
            let ws = &mut self.ws;
            let u = &mut self.trial;
            let norm = ws.residual.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if !norm.is_finite() {
                return Err(f64::NAN);
            }
            // the constraint is linear: it holds to round-off after the first correction
            let constraint = control.map_or(0.0, |(c, target)| (u[2 * c] - target).abs() / target.abs().max(1e-300));
            if norm <= self.tolerance * scale * m.x[n - 1] && constraint <= 1e-12 {
                return Ok(it);
            }
            if it == self.max_iterations {
                return Err(norm);
            }
            ws.residual.iter_mut().for_each(|r| *r = -*r);
            ws.band.factor_in_place().ok_or(f64::NAN)?;
            ws.band.solve_factored(&mut ws.residual);
            if let Some((c, target)) = control {
                // Δu = a + Δλ b with K a = −R, K b = −∂R/∂λ; Δλ from 2 Δw_c = 2 (target − w_c)
                ws.load_column.iter_mut().for_each(|r| *r = -*r);
                ws.band.solve_factored(&mut ws.load_column);
                let fc = m.dof(c, 0).ok_or(f64::NAN)?;
                let b = ws.load_column[fc];
                if b.abs() < f64::MIN_POSITIVE {
                    return Err(f64::NAN);
                }
                let d_lambda = (target - u[2 * c] - ws.residual[fc]) / b;
                for (a, b) in ws.residual.iter_mut().zip(&ws.load_column) {
                    *a += d_lambda * b;
                }
                u[0] += d_lambda;
            }
            for node in 0..n {
                for c in 0..2 {
                    if let Some(f) = m.dof(node, c) {
                        u[2 * node + c] += ws.residual[f];
                    }
                }
            }
        }
        Err(f64::INFINITY)
    }

    /// Propagates the sensitivities to the accepted, not yet committed, state
    /// (`solver::sensitivity`): K_T u̇ = −∂R/∂θ_j − k_λ λ̇ with λ̇ = 0 under opening control,
    /// from ẇ_c = 0 under separation control (the bordered solve of Newton); records
    /// Ṗ = B (K u̇)₀ and δ̇ = 2λ̇, and replaces the history rates. Nothing without a track.
    ///
    /// # Errors
    /// [`RunError::Singular`] for a singular tangent.
    fn propagate_sensitivity(&mut self) -> Result<(), RunError> {
        let Some(mut track) = self.sensitivity.take() else {
            return Ok(());
        };
        let m = self.model;
        let k = track.parameters.len();
        let singular = || RunError::Singular { x_mm: m.a0 };
        // Newton returns right after assembling at the state it accepts: the tangent and the
        // load column of the accepted state are still in the workspace, not factorized
        let ws = &mut self.ws;
        ws.band.factor_in_place().ok_or_else(singular)?;
        // b = K⁻¹(−∂R/∂λ): u̇ = a + λ̇ b with K a = −∂R/∂θ_j
        ws.load_column.iter_mut().for_each(|r| *r = -*r);
        ws.band.solve_factored(&mut ws.load_column);
        // the controlled node and its free dof
        let control = match self.trial_control {
            Some(c) => Some((c, m.dof(c, 0).ok_or_else(singular)?)),
            None => None,
        };
        // the history rate is linear in the direction: ṡ_new = (its part at a fixed opening,
        // from the parameter and ṡ, taken with the traction rate below) + (this) × δ̇
        let none = self.law.parameters().len();
        for i in 0..m.x.len() {
            let delta = [2.0 * self.u[2 * i], 0.0];
            ws.kinds[i] = NodeKind::of(self.law, self.state[i], delta[0]);
            if ws.kinds[i] == NodeKind::Damaged {
                ws.history_per_opening[i] =
                    (self.law.response_rate(delta, self.state[i], none, [1.0, 0.0], [0.0; 2])).state;
            }
        }
        for j in 0..k {
            let param = track.parameters[j];
            ws.rate_rhs.iter_mut().for_each(|r| *r = 0.0);
            for i in (0..m.x.len()).filter(|&i| m.trib[i] > 0.0) {
                let delta = [2.0 * self.u[2 * i], 0.0];
                let rate = match ws.kinds[i] {
                    NodeKind::Elastic => track.stiffness_rate[j][0] * delta[0],
                    NodeKind::Failed => 0.0,
                    NodeKind::Damaged => {
                        let s = &mut track.state_rate[i * k + j];
                        let at_fixed_opening = self.law.response_rate(delta, self.state[i], param, [0.0; 2], *s);
                        *s = at_fixed_opening.state;
                        at_fixed_opening.traction[0]
                    }
                };
                if let Some(fw) = m.dof(i, 0) {
                    ws.rate_rhs[fw] = -m.trib[i] * rate;
                }
            }
            ws.band.solve_factored(&mut ws.rate_rhs);
            // opening control: λ prescribed (its rate carried by a fixed Δλ); separation
            // control: w_c is its accepted value plus a fixed Δs, ẇ_c = ρ = a_c + λ̇ b_c
            let lambda_rate = match control {
                Some((c, fc)) if ws.load_column[fc].abs() >= f64::MIN_POSITIVE => {
                    (track.rate_of_unknown(2 * c, j) - ws.rate_rhs[fc]) / ws.load_column[fc]
                }
                Some(_) => return Err(singular()),
                None => track.prescribed_lambda_rate(self.lambda, j),
            };
            let u_rate = track.unknown_rates_mut(j);
            for node in 0..m.x.len() {
                for c in 0..2 {
                    u_rate[2 * node + c] = match m.dof(node, c) {
                        Some(f) => ws.rate_rhs[f] + lambda_rate * ws.load_column[f],
                        // w₀ = λ; the clamp is fixed
                        None if node == 0 && c == 0 => lambda_rate,
                        None => 0.0,
                    };
                }
            }
            let load_rate = m.width * m.end_force(u_rate);
            track.lambda_rate[j] = lambda_rate;
            for i in 0..m.x.len() {
                // the history of an elastic or failed node does not move
                if m.trib[i] > 0.0 && ws.kinds[i] == NodeKind::Damaged {
                    let opening_rate = 2.0 * track.rate_of_unknown(2 * i, j);
                    let s = &mut track.state_rate[i * k + j];
                    for (c, slope) in ws.history_per_opening[i].iter().enumerate() {
                        s[c] += slope * opening_rate;
                    }
                }
            }
            track.push(2.0 * lambda_rate, load_rate);
        }
        self.sensitivity = Some(track);
        Ok(())
    }

    /// The most separated damaged node ahead of the crack tip (d > 0, not
    /// [`CohesiveLaw::is_cracked`]): the local opening control of path following. For a
    /// bilinear law it is the SSPH model's choice (the most separated softening point); for a
    /// bridging law it is the tip part's, where the snap-back happens (a node of the bridging
    /// zone behind the tip would not pass it).
    fn control_node(&self) -> Option<usize> {
        let m = self.model;
        (0..m.x.len())
            .filter(|&i| m.trib[i] > 0.0 && m.dof(i, 0).is_some())
            .filter(|&i| self.law.damage(self.state[i]) > 0.0 && !self.law.is_cracked(self.state[i]))
            .max_by(|&a, &b| self.u[2 * a].total_cmp(&self.u[2 * b]))
    }
}

impl Stepper for BeamState<'_> {
    fn lambda(&self) -> f64 {
        self.lambda
    }

    fn trial_lambda(&self) -> f64 {
        self.trial_lambda
    }

    fn opening_at(&self, lambda: f64) -> f64 {
        2.0 * lambda
    }

    fn can_control_separation(&self) -> bool {
        self.control_node().is_some()
    }

    fn solve(&mut self, increment: Increment) -> Result<usize, NotConverged> {
        self.trial.copy_from_slice(&self.u);
        let control = match increment {
            Increment::Load(target) => {
                self.trial[0] = target;
                None
            }
            Increment::Separation(step) => {
                let c = self.control_node().ok_or(NotConverged {
                    residual: f64::NAN,
                    lambda: self.lambda,
                })?;
                // the separation is 2w
                Some((c, self.u[2 * c] + 0.5 * step))
            }
        };
        self.trial_control = control.map(|(c, _)| c);
        let result = self.newton(control);
        self.trial_lambda = self.trial[0];
        result.map_err(|residual| NotConverged {
            residual,
            lambda: self.trial_lambda,
        })
    }

    fn accept(&mut self, iterations: usize, previous: &CurvePoint) -> Result<CurvePoint, RunError> {
        let m = self.model;
        self.u.copy_from_slice(&self.trial);
        self.lambda = self.trial_lambda;
        self.propagate_sensitivity()?;
        let (mut crack, mut zone, mut diss) = (m.a0, m.a0, 0.0);
        let mut tip = [f64::NAN; 2];
        for i in 0..m.x.len() {
            if m.trib[i] == 0.0 {
                continue;
            }
            let delta = [2.0 * self.u[2 * i], 0.0];
            let new = self.law.respond(delta, self.state[i]).state;
            self.dissipated[i] += self.law.dissipated(delta, new) - self.law.dissipated(delta, self.state[i]);
            self.state[i] = new;
            let d = self.law.damage(new);
            if d > 0.0 {
                zone = zone.max(m.x[i]);
                diss += m.trib[i] * self.dissipated[i];
                if self.law.is_cracked(new) && m.x[i] > crack {
                    crack = m.x[i];
                    // pure mode I: the failed point's own dissipation, measured like the SSPH model's
                    tip = [self.dissipated[i], 0.0];
                }
            }
        }
        let load = m.width * m.end_force(&self.u);
        let opening = 2.0 * self.lambda;
        Ok(CurvePoint {
            opening_mm: opening,
            load_n: load,
            delta1_mm: self.lambda,
            delta2_mm: self.lambda,
            load2_n: load,
            crack_length_mm: crack,
            process_zone_mm: zone,
            t_stress_mpa: f64::NAN,
            dissipated_nmm: m.width * diss,
            // the beam model is pure mode I
            dissipated_by_mode_nmm: [m.width * diss, 0.0],
            tip_dissipated_n_per_mm: tip,
            external_work_nmm: previous.external_work_nmm
                + 0.5 * (previous.load_n + load) * (opening - previous.opening_mm),
            mean_separation_mm: [f64::NAN; 2],
            newton_iterations: iterations,
            path_controlled: false,
        })
    }

    fn softening_zone(&self) -> ProcessZone {
        let m = self.model;
        ProcessZone::of((0..m.x.len()).filter_map(|i| {
            let d = self.law.damage(self.state[i]);
            (m.trib[i] > 0.0 && d > 0.0 && d < 1.0).then_some((m.x[i], i, i))
        }))
    }

    fn active_unknowns(&self) -> usize {
        self.model.n_free()
    }

    fn failed_points(&self) -> usize {
        let m = self.model;
        (0..m.x.len())
            .filter(|&i| m.trib[i] > 0.0 && self.law.damage(self.state[i]) >= 1.0)
            .count()
    }
}

/// A banded matrix (half-bandwidth `b`) with Gaussian elimination without pivoting: the
/// beam's tangent is dominated by its positive-definite stiffness (the softening springs
/// are orders of magnitude softer), so no pivoting is needed; a vanishing pivot is refused.
struct Banded {
    n: usize,
    b: usize,
    a: Vec<f64>,
}

impl Banded {
    fn zeros(n: usize, b: usize) -> Self {
        Self {
            n,
            b,
            a: vec![0.0; n * (2 * b + 1)],
        }
    }

    fn idx(&self, r: usize, c: usize) -> usize {
        r * (2 * self.b + 1) + (c + self.b - r)
    }

    fn clear(&mut self) {
        self.a.iter_mut().for_each(|x| *x = 0.0);
    }

    fn add(&mut self, r: usize, c: usize, v: f64) {
        let k = self.idx(r, c);
        self.a[k] += v;
    }

    /// LU in place: U on and above the diagonal, L's multipliers below it. None for a
    /// vanishing or non-finite pivot.
    fn factor_in_place(&mut self) -> Option<()> {
        let (n, b) = (self.n, self.b);
        for k in 0..n {
            let p = self.a[self.idx(k, k)];
            if p.abs() < 1e-300 || !p.is_finite() {
                return None;
            }
            for r in k + 1..(k + b + 1).min(n) {
                let kr = self.idx(r, k);
                let f = self.a[kr] / p;
                self.a[kr] = f;
                if f == 0.0 {
                    continue;
                }
                for c in k + 1..(k + b + 1).min(n) {
                    let v = self.a[self.idx(k, c)];
                    let t = self.idx(r, c);
                    self.a[t] -= f * v;
                }
            }
        }
        Some(())
    }

    /// Solves with the factors of [`Self::factor_in_place`], `x` the right-hand side.
    fn solve_factored(&self, x: &mut [f64]) {
        let (n, b) = (self.n, self.b);
        for k in 0..n {
            for r in k + 1..(k + b + 1).min(n) {
                x[r] -= self.a[self.idx(r, k)] * x[k];
            }
        }
        for k in (0..n).rev() {
            let mut s = x[k];
            for c in k + 1..(k + b + 1).min(n) {
                s -= self.a[self.idx(k, c)] * x[c];
            }
            x[k] = s / self.a[self.idx(k, k)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::CurveSensitivity;

    /// Drives `beam` through a fixed sequence of steps: opening control in steps of 0.05 mm
    /// until a node is damaged, then `separation_steps` separation-controlled steps of `ds`
    /// (the same sequence for neighbouring laws). Returns the points and, for `parameters`,
    /// the sensitivities.
    fn drive(
        beam: &BeamModel,
        law: &dyn CohesiveLaw,
        stepping: &SteppingParams,
        parameters: &[usize],
        (separation_steps, ds): (usize, f64),
    ) -> (Vec<CurvePoint>, Option<CurveSensitivity>) {
        let mut arm = beam.state(law, stepping, parameters, 1e3);
        let mut points = vec![CurvePoint::unloaded(beam.a0)];
        let mut separations = 0;
        while separations < separation_steps {
            let increment = if arm.can_control_separation() {
                separations += 1;
                Increment::Separation(ds)
            } else {
                Increment::Load(arm.lambda() + 0.025)
            };
            let iterations = arm.solve(increment).unwrap_or_else(|e| panic!("{increment:?}: {e:?}"));
            let previous = *points.last().unwrap();
            points.push(arm.accept(iterations, &previous).unwrap());
        }
        (points, arm.sensitivity.map(SensitivityTrack::finish))
    }

    #[test]
    fn sensitivities_through_snap_backs_match_central_differences_of_the_same_steps() {
        // The Hartlen laminate with a strong, brittle tip (τ₁ = 80 MPa): opening control to
        // the onset, then 600 separation steps of one tip softening range; the crack advances in
        // snap-backs (the opening falls back). Every parameter of the trilinear law, against
        // central differences of the same steps.
        let mut cfg = crate::io::read_dcb_config(std::path::Path::new("configs/hartlen_dcb01.toml")).unwrap();
        // the arm this test's step sequence was set for (the config's series modulus of stop
        // 25): 600 steps then reach three snap-backs whatever the shipped config's calibration
        cfg.adherend = crate::material::Orthotropic::new(35_018.0, 11_086.0, 4_151.0, 0.3)
            .unwrap()
            .into();
        (
            cfg.cohesive.tau_mpa,
            cfg.cohesive.g_ic_n_per_mm,
            cfg.cohesive.k0_n_per_mm3,
        ) = (80.0, 0.38, 10_000.0);
        (cfg.cohesive.tau_bridge_mpa, cfg.cohesive.g_bridge_n_per_mm) = (Some(0.45), Some(0.5));
        // the linear bridging part, whatever the config carries
        cfg.cohesive.bridge_exponent = None;
        cfg.loading.tolerance = 1e-13;
        let beam = cfg.build_beam().unwrap();
        let law = cfg.law().unwrap();
        let sequence = (600, law.softening_range());
        let theta = law.parameters();
        let parameters: Vec<usize> = (0..theta.len()).collect();
        let (points, rates) = drive(&beam, law.as_ref(), &cfg.loading, &parameters, sequence);
        let rates = rates.unwrap();
        let snaps: Vec<usize> = (1..points.len())
            .filter(|&i| points[i].opening_mm < points[i - 1].opening_mm)
            .collect();
        assert!(snaps.len() >= 3, "{} snap-backs", snaps.len());
        // h = 1e-4: the differences' noise (Newton tolerance / h) is ~1e-6 of the largest
        // rate and the O(h²) truncation below it. Where the neighbouring laws cross a kink (a
        // node reaching its failure opening within ±h) the curve has no derivative and the
        // differences do not converge: a point that misses is compared again with h/10, and
        // left out if the two differences disagree by more than their noise (at most 5 % of
        // the points)
        let fd = |j: usize, h: f64| {
            let shifted = |sign: f64| {
                let mut t = theta.clone();
                t[j] = theta[j] * (1.0 + sign * h);
                drive(
                    &beam,
                    law.with_parameters(&t).unwrap().as_ref(),
                    &cfg.loading,
                    &[],
                    sequence,
                )
                .0
            };
            let (up, down) = (shifted(1.0), shifted(-1.0));
            let step = 2.0 * h * theta[j];
            (up.iter().zip(&down))
                .map(|(u, d)| ((u.opening_mm - d.opening_mm) / step, (u.load_n - d.load_n) / step))
                .collect::<Vec<_>>()
        };
        // relative to the largest rate over the curve, 1e-5 in every state. After the first
        // snap-back the curve is a sawtooth of node failures whose teeth move with the
        // parameters (G₁ above all): near a tooth the O(h²) truncation of h = 1e-4 reaches 2e-4
        // (measured). A point that misses against h = 1e-4 is compared with h = 1e-5 when that
        // difference is not across a kink, i.e. agrees to 1e-4 with h = 1e-4 or with h = 1e-6
        // (its truncation is then ≤ 1e-6 and its noise, Newton tolerance / h, ~1e-7; h = 1e-6
        // itself is too noisy for a reference, ~1e-5). Where neither agrees a kink lies within
        // ±h (no derivative there) and the point is left out
        let tolerance = 1e-5;
        let steps = [1e-4, 1e-5, 1e-6];
        let mut skipped = 0;
        for j in 0..theta.len() {
            let scale = (0..points.len()).fold([0.0f64; 2], |m, k| {
                let (o, l) = rates.rate(k, j);
                [m[0].max(o.abs()), m[1].max(l.abs())]
            });
            let error = |a: (f64, f64), b: (f64, f64)| ((a.0 - b.0).abs() / scale[0]).max((a.1 - b.1).abs() / scale[1]);
            let mut differences: Vec<Option<Vec<(f64, f64)>>> = vec![None; steps.len()];
            let (mut worst_after_snap, mut skipped_here, mut refined) = (0.0f64, 0, 0);
            for k in 1..points.len() {
                let direct = rates.rate(k, j);
                assert!(
                    direct.0.is_finite() && direct.1.is_finite(),
                    "θ_{j} step {k}: {direct:?}"
                );
                let coarse = differences[0].get_or_insert_with(|| fd(j, steps[0]))[k];
                let mut e = error(direct, coarse);
                if e > tolerance {
                    let mid = differences[1].get_or_insert_with(|| fd(j, steps[1]))[k];
                    let smooth = error(coarse, mid) <= 1e-4
                        || error(mid, differences[2].get_or_insert_with(|| fd(j, steps[2]))[k]) <= 1e-4;
                    if !smooth {
                        skipped_here += 1;
                        continue;
                    }
                    let reference = mid;
                    refined += 1;
                    e = error(direct, reference);
                    assert!(
                        e <= tolerance,
                        "θ_{j} step {k}: rates {direct:?} against {reference:?} (h = 1e-5) and {coarse:?} (h = 1e-4)"
                    );
                }
                if k > snaps[0] {
                    worst_after_snap = worst_after_snap.max(e);
                }
            }
            println!(
                "θ_{j}: largest error after the first snap-back {worst_after_snap:.1e} ({refined} points against \
                 h = 1e-5), {skipped_here} points at kinks"
            );
            skipped += skipped_here;
        }
        println!("{skipped} of {} points skipped at kinks", theta.len() * points.len());
        // a point within ±h of a kink for all three steps is rare (measured: 2 of 3270)
        assert!(skipped * 100 <= theta.len() * points.len(), "{skipped} points at kinks");
    }
}
