//! Direct sensitivities of a forward curve to the law's parameters (issue 14, item 1): the
//! converged step equations differentiated at each accepted state, with the history's
//! rates carried from step to step.
//!
//! ```text
//! condensed model:  G(v, λ; θ) = v − λ g₁ + S τ(Ψv; θ, s) = 0,  F = A⁻¹ G = v − λ h + M r
//!   at G = 0: dF = A⁻¹ dG, so for any θ_j (K₀ included, although A, M, h depend on it)
//!   (I + M (T − k) Ψ) v̇ − h λ̇ = −M p_j,   p_j = ∂τ/∂θ_j at fixed separations, s carried
//!   rows D (the process-zone unknowns): the Newton Jacobian, the control's column −h_D under
//!   separation control (v̇_c = 0, λ̇ unknown), λ̇ = 0 under opening control
//!   rows outside D: v̇ = λ̇ h − M p_j − M_{:,Q} (T − k) Ψ v̇_D
//! beam model:  R(u, λ; θ) = K u + k_λ λ + t_i τ(2w_i; θ, s) = 0
//!   K_T u̇ = −∂R/∂θ_j − k_λ λ̇,  λ̇ = 0 or from 2 ẇ_c = 0 (the bordered solve)
//! both:  ṡ = the law's rate of the history along (θ_j, δ̇, ṡ_committed);  Ṗ from the
//!        traction rates; δ̇ = λ̇ ∂δ/∂λ
//! ```
//! The rates are exact derivatives of the discrete curve for a fixed sequence of controls
//! (the steps' prescribed λ or separation): what central differences of whole runs converge
//! to while their step sequences stay the same. One factorization serves every parameter;
//! the cost is a few matrix–vector products per parameter and step.
use super::interface::{InterfaceSystem, NewtonWorkspace};
use super::{CurveSensitivity, RunError};
use crate::cohesive::{CohesiveLaw, LawState};

/// The sensitivities of one run as they are propagated: the law parameters followed, the
/// history rates of the committed state, and the rates of every accepted curve point.
#[derive(Debug)]
pub(super) struct SensitivityTrack {
    /// Law parameter indices.
    pub(super) parameters: Vec<usize>,
    /// Rates of the committed history, row-major (history point, parameter).
    pub(super) state_rate: Vec<[f64; 2]>,
    /// Per parameter, (∂K₀_I/∂θ_j, ∂K₀_II/∂θ_j): the rate of an intact point's traction is
    /// K₀ δ̇ + K̇₀ δ.
    pub(super) stiffness_rate: Vec<[f64; 2]>,
    /// The run's final λ: an opening-controlled step to it prescribes λ absolutely.
    lambda_max: f64,
    /// Per parameter, λ̇ of the accepted state.
    pub(super) lambda_rate: Vec<f64>,
    /// Rates of the accepted state's unknowns, column-major (unknown, parameter).
    unknown_rate: Vec<f64>,
    curve: CurveSensitivity,
}

impl SensitivityTrack {
    /// A track of the parameters `parameters` of `law` over `points` history points and
    /// `unknowns` unknowns of a run to `lambda_max`, from the unloaded state (all rates zero,
    /// its curve point included).
    pub(super) fn new(
        law: &dyn CohesiveLaw,
        parameters: &[usize],
        points: usize,
        unknowns: usize,
        lambda_max: f64,
    ) -> Self {
        let k = parameters.len();
        // the elastic branch is linear in δ: the traction rate at a separation ε below the
        // onset, over ε, is K̇₀ exactly
        let eps = law.onset_opening().map(|v| 1e-3 * v);
        let stiffness_rate = parameters
            .iter()
            .map(|&j| {
                let normal = law.response_rate([eps[0], 0.0], LawState::INTACT, j, [0.0; 2], [0.0; 2]);
                let shear = law.response_rate([0.0, eps[1]], LawState::INTACT, j, [0.0; 2], [0.0; 2]);
                [normal.traction[0] / eps[0], shear.traction[1] / eps[1]]
            })
            .collect();
        Self {
            parameters: parameters.to_vec(),
            state_rate: vec![[0.0; 2]; points * k],
            stiffness_rate,
            lambda_max,
            lambda_rate: vec![0.0; k],
            unknown_rate: vec![0.0; unknowns * k],
            curve: CurveSensitivity {
                parameters: parameters.to_vec(),
                opening: vec![0.0; k],
                load: vec![0.0; k],
            },
        }
    }

    /// λ̇ of a trial step under opening control to `target` for the parameter in position
    /// `j`: the controller steps λ by a fixed Δλ from the accepted state (the rate carries
    /// over) except for its last step, clamped to λ_max (zero rate).
    pub(super) fn prescribed_lambda_rate(&self, target: f64, j: usize) -> f64 {
        if target >= self.lambda_max {
            0.0
        } else {
            self.lambda_rate[j]
        }
    }

    /// The rate of unknown `i` of the accepted state for the parameter in position `j` (a
    /// separation-controlled step prescribes an unknown's accepted value plus a fixed Δs:
    /// its rate carries over).
    pub(super) fn rate_of_unknown(&self, i: usize, j: usize) -> f64 {
        self.unknown_rate[j * self.unknowns() + i]
    }

    /// The rates of the unknowns of the parameter in position `j`, to be overwritten with
    /// those of the new accepted state.
    pub(super) fn unknown_rates_mut(&mut self, j: usize) -> &mut [f64] {
        let n = self.unknowns();
        &mut self.unknown_rate[j * n..(j + 1) * n]
    }

    /// Unknowns per parameter.
    fn unknowns(&self) -> usize {
        self.unknown_rate.len() / self.parameters.len()
    }

    /// Records the rates (δ̇, Ṗ) of an accepted point for its next parameter (called once per
    /// parameter and point, in order).
    pub(super) fn push(&mut self, opening: f64, load: f64) {
        self.curve.opening.push(opening);
        self.curve.load.push(load);
    }

    /// The curve's sensitivities.
    pub(super) fn finish(self) -> CurveSensitivity {
        self.curve
    }
}

/// Buffers of the condensed model's sensitivity solve, grown once.
#[derive(Debug, Default)]
pub(super) struct SensitivityWorkspace {
    /// ∂τ/∂θ_j at fixed separations per sub-point unknown.
    p: Vec<f64>,
    /// M p_j per node unknown and parameter, column-major (unknown, parameter).
    b: Vec<f64>,
    /// Right-hand sides, then the solutions, of the process-zone system (n × k).
    x: Vec<f64>,
    /// v̇ per node unknown for one parameter.
    v_rate: Vec<f64>,
}

impl InterfaceSystem<'_> {
    /// The traction rate at sub-point `q` along (θ_j, the separation rate `delta_rate`, the
    /// committed history's rate), and the history's rate (None where it stays zero): an
    /// intact point is linear, τ̇ = K₀ δ̇ + K̇₀ δ (K̇₀ of the track), a failed open one carries
    /// nothing, the others ask the law.
    fn traction_rate(
        &self,
        track: &SensitivityTrack,
        q: usize,
        j: usize,
        delta_rate: [f64; 2],
    ) -> ([f64; 2], Option<[f64; 2]>) {
        let delta = self.delta(&self.v, q);
        if self.in_active[q] {
            let k = track.parameters.len();
            let rate = self.law.response_rate(
                delta,
                self.state[q],
                track.parameters[j],
                delta_rate,
                track.state_rate[q * k + j],
            );
            return (rate.traction, Some(rate.state));
        }
        if self.folded[q] {
            return ([0.0; 2], None);
        }
        let (k0, k0_rate) = (self.law.initial_stiffness(), track.stiffness_rate[j]);
        (
            std::array::from_fn(|c| k0[c] * delta_rate[c] + k0_rate[c] * delta[c]),
            None,
        )
    }

    /// Propagates the sensitivities to the accepted, not yet committed, state (module doc):
    /// records the point's rates and replaces the history rates by those of the state that
    /// [`Self::commit`] is about to store. Nothing to do without a track.
    ///
    /// # Errors
    /// [`RunError::SingularInterface`] when the process-zone system is singular.
    pub(super) fn propagate_sensitivity(&mut self) -> Result<(), RunError> {
        let Some(mut track) = self.sensitivity.take() else {
            return Ok(());
        };
        let mut ws = std::mem::take(&mut self.ws);
        let mut sw = std::mem::take(&mut self.sensitivity_ws);
        let result = self.sensitivity_step(&mut track, &mut ws, &mut sw);
        (self.ws, self.sensitivity_ws, self.sensitivity) = (ws, sw, Some(track));
        result
    }

    fn sensitivity_step(
        &self,
        track: &mut SensitivityTrack,
        ws: &mut NewtonWorkspace,
        sw: &mut SensitivityWorkspace,
    ) -> Result<(), RunError> {
        let (nc, ni, k) = (self.nc, self.h.len(), track.parameters.len());
        let n_sub = self.model.ops.sub.len();
        // b_j = M p_j
        sw.p.resize(n_sub * nc, 0.0);
        sw.b.clear();
        sw.b.resize(ni * k, 0.0);
        for j in 0..k {
            for q in 0..n_sub {
                let rate = self.traction_rate(track, q, j, [0.0; 2]).0;
                sw.p[q * nc..(q + 1) * nc].copy_from_slice(&rate[..nc]);
            }
            let b = &mut sw.b[j * ni..(j + 1) * ni];
            for (e, &pe) in sw.p.iter().enumerate() {
                if pe != 0.0 {
                    for (bi, mi) in b.iter_mut().zip(self.m.col(e).iter()) {
                        *bi += mi * pe;
                    }
                }
            }
        }
        // the process-zone rows: the Newton Jacobian at the converged state, all parameters
        self.node_unknowns(ws);
        let n = ws.du.len();
        for (a, &i) in ws.du.iter().enumerate() {
            ws.pos[i] = a;
        }
        let slot = self.trial_control.and_then(|i| ws.du.iter().position(|&j| j == i));
        if self.trial_control.is_some() && slot.is_none() && n > 0 {
            // the controlled unknown is always a process-zone one (`control_unknown`)
            return Err(RunError::SingularInterface);
        }
        // the controlled unknown's rate ρ_j (its accepted value plus a fixed Δs) moves to the
        // right-hand side with its Jacobian column; λ̇ takes the column's place
        if n > 0 {
            self.linearize(&self.v, ws);
            self.jacobian(None, ws);
        }
        sw.x.clear();
        for j in 0..k {
            let rho = self.trial_control.map_or(0.0, |c| track.rate_of_unknown(c, j));
            sw.x.extend(ws.du.iter().enumerate().map(|(a, &i)| {
                let column = slot.map_or(0.0, |c| ws.jac[c * n + a]);
                -sw.b[j * ni + i] - column * rho
            }));
        }
        if n > 0 {
            if let Some(c) = slot {
                for (a, &i) in ws.du.iter().enumerate() {
                    ws.jac[c * n + a] = -self.h[i];
                }
            }
            ws.lu
                .solve_many_in_place(&mut ws.jac, n, &mut sw.x, k)
                .ok_or(RunError::SingularInterface)?;
        }
        let model = self.model;
        sw.v_rate.resize(ni, 0.0);
        for j in 0..k {
            let b = &sw.b[j * ni..(j + 1) * ni];
            let x = &sw.x[j * n..(j + 1) * n];
            // read before this parameter's rates are replaced below
            let rho = self.trial_control.map_or(0.0, |c| track.rate_of_unknown(c, j));
            let lambda_rate = match (self.trial_control, slot) {
                (None, _) => track.prescribed_lambda_rate(self.lambda, j),
                (Some(_), Some(s)) => x[s],
                // no process zone: row c of v̇ = λ̇ h − M p reads ρ = λ̇ h_c − b_c
                (Some(c), None) => (rho + b[c]) / self.h[c],
            };
            // v̇ = λ̇ h − M p − M_{:,Q} (T − k) Ψ v̇_D, the process-zone rows from the solve
            let d_rate = |a: usize| if Some(a) == slot { rho } else { x[a] };
            for (a, &i) in ws.du.iter().enumerate() {
                sw.v_rate[i] = d_rate(a);
            }
            for (kq, &q) in self.active.iter().enumerate() {
                let d = self.delta(&sw.v_rate, q);
                for ce in 0..nc {
                    let e = q * nc + ce;
                    let w: f64 = (0..nc)
                        .map(|c| (ws.tangents[kq][ce][c] - if ce == c { self.k[e] } else { 0.0 }) * d[c])
                        .sum();
                    sw.p[e] = w;
                }
            }
            let v_rate = &mut sw.v_rate;
            for (i, vi) in v_rate.iter_mut().enumerate() {
                *vi = lambda_rate * self.h[i] - b[i];
            }
            for &q in &self.active {
                for ce in 0..nc {
                    let e = q * nc + ce;
                    if sw.p[e] != 0.0 {
                        for (vi, mi) in v_rate.iter_mut().zip(self.m.col(e).iter()) {
                            *vi -= mi * sw.p[e];
                        }
                    }
                }
            }
            for (a, &i) in ws.du.iter().enumerate() {
                v_rate[i] = d_rate(a);
            }
            if let Some(c) = self.trial_control {
                v_rate[c] = rho;
            }
            // traction and history rates along (θ_j, δ̇, ṡ), the load rate from the tractions
            let mut load_rate = lambda_rate * model.f_b[0];
            for q in 0..n_sub {
                let (rate, state_rate) = self.traction_rate(track, q, j, self.delta(v_rate, q));
                if let Some(s) = state_rate {
                    track.state_rate[q * k + j] = s;
                }
                for c in 0..nc {
                    load_rate -= model.s_f[0][q * nc + c] * rate[c];
                }
            }
            track.push(lambda_rate * model.opening_per_lambda, model.width * load_rate);
            track.lambda_rate[j] = lambda_rate;
            track.unknown_rates_mut(j).copy_from_slice(v_rate);
        }
        Ok(())
    }
}
