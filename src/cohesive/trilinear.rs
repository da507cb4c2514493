//! The trilinear (bridging) law: two bilinear laws superposed on the same separation, a tip
//! part and a bridging part (fibre bridging behind a delamination tip), pure mode I.
//!
//! ```text
//! parts k = tip, bridge: bilinear laws (A.10–A.12) with τ_k, G_k and K_k = τ_k/v₀,
//!                        all starting to soften at the same opening v₀ = (τ₁ + τ₂)/K₀
//! t(δ) = t_tip(δ; d₁) + t_bridge(δ; d₂),  ∂t/∂δ the sum,  history (d₁, d₂) in LawState
//! initial stiffness K₀ = K₁ + K₂,  peak τ₁ + τ₂ at v₀
//! failure openings v_f1 = 2G₁/τ₁ < v_f2 = 2G₂/τ₂ (the bridging part lasts longer)
//! dissipation at failure G₁ + G₂ (each part dissipates its own G_k)
//! overall damage (K₁d₁ + K₂d₂)/K₀ (1 when both parts have failed)
//! crack (the visible tip): the tip part has failed, d₁ = 1, while the bridging part still
//!        carries traction behind it
//! ```
//! Opening (δn > 0) against the traction: linear to τ₁ + τ₂ at v₀, down to τ₂(v_f2 − v_f1)/(v_f2 − v₀)
//! at v_f1, to zero at v_f2 — three lines, hence the name. Unloading is secant in each part.
//! **Mode II** is not part of the law (an assumption that keeps the mixed-mode checks
//! exact): each part is a bilinear law with the same constants in mode II, so a sliding
//! separation follows the same curve and A.14 holds with G_IIc = G_Ic = G₁ + G₂; the
//! configs refuse the trilinear law for R ≠ 1 and with mode II parameters.
//!
//! # References
//! Eqs. A.10–A.15 (each part); Dávila, Rose & Camanho (2009), superposed bilinear laws for
//! fibre bridging; DESIGN.md ("a trilinear mode I law is the parallel sum of two bilinear
//! laws sharing the opening").
use serde::{Deserialize, Serialize};

use super::bilinear::traction_and_damage;
use super::dual::Dual;
use super::{BilinearLaw, CohesiveError, CohesiveLaw, CohesiveParams, LawResponse, LawState, ResponseRate};

/// Parameters of the trilinear law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrilinearParams {
    /// Initial stiffness K₀ of the whole law \[N/mm³\]. Requirement: > 0.
    pub k0: f64,
    /// Peak stress τ₁ of the tip part \[MPa\]. Requirement: > τ₂.
    pub tau_tip: f64,
    /// Fracture energy G₁ of the tip part (the initiation G) \[N/mm\]. Requirement: v_f1 = 2G₁/τ₁ > v₀.
    pub g_tip: f64,
    /// Peak stress τ₂ of the bridging part \[MPa\]. Requirement: 0 < τ₂ < τ₁.
    pub tau_bridge: f64,
    /// Fracture energy G₂ of the bridging part \[N/mm\]; G₁ + G₂ is the plateau of the
    /// R-curve. Requirement: > 0 and v_f2 = 2G₂/τ₂ > v_f1.
    pub g_bridge: f64,
}

/// The validated trilinear law (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrilinearLaw {
    p: TrilinearParams,
    tip: BilinearLaw,
    bridge: BilinearLaw,
}

/// The order of [`CohesiveLaw::parameters`] of the trilinear law: the fields of [`TrilinearParams`].
/// The trilinear law's parameter names, in the order of its parameter vector.
pub const TRILINEAR_NAMES: [&str; 5] = ["k0", "tau_tip", "g_tip", "tau_bridge", "g_bridge"];

impl TrilinearLaw {
    /// Validates the parameters: all finite and > 0, τ₂ < τ₁, each part softens
    /// (v_f > v₀) and the bridging part fails last (v_f2 > v_f1).
    pub fn new(p: TrilinearParams) -> Result<Self, CohesiveError> {
        let requirement = |field, requirement, value| {
            Err(CohesiveError::Requirement {
                field,
                requirement,
                value,
            })
        };
        for (field, value) in TRILINEAR_NAMES
            .iter()
            .zip([p.k0, p.tau_tip, p.g_tip, p.tau_bridge, p.g_bridge])
        {
            if !(value.is_finite() && value > 0.0) {
                return requirement(field, "finite and > 0", value);
            }
        }
        if p.tau_bridge >= p.tau_tip {
            return requirement(
                "tau_bridge",
                "τ₂ < τ₁ = tau_tip (the bridging part is the weaker one)",
                p.tau_bridge,
            );
        }
        let v0 = (p.tau_tip + p.tau_bridge) / p.k0;
        let (vf_tip, vf_bridge) = (2.0 * p.g_tip / p.tau_tip, 2.0 * p.g_bridge / p.tau_bridge);
        if vf_tip <= v0 {
            return requirement(
                "g_tip",
                "v_f1 = 2G₁/τ₁ > v₀ = (τ₁ + τ₂)/K₀ (the tip part must soften)",
                p.g_tip,
            );
        }
        if vf_bridge <= vf_tip {
            return requirement(
                "g_bridge",
                "v_f2 = 2G₂/τ₂ > v_f1 = 2G₁/τ₁ (the bridging part fails last: G₂/τ₂ > G₁/τ₁)",
                p.g_bridge,
            );
        }
        let part = |tau: f64, g: f64| BilinearLaw::new(CohesiveParams::isotropic(tau / v0, tau, g));
        Ok(Self {
            p,
            tip: part(p.tau_tip, p.g_tip)?,
            bridge: part(p.tau_bridge, p.g_bridge)?,
        })
    }

    /// The parameters.
    pub fn params(&self) -> TrilinearParams {
        self.p
    }

    /// The stiffness shares (K₁/K₀, K₂/K₀) = (τ₁, τ₂)/(τ₁ + τ₂).
    fn shares(&self) -> [f64; 2] {
        let sum = self.p.tau_tip + self.p.tau_bridge;
        [self.p.tau_tip / sum, self.p.tau_bridge / sum]
    }
}

impl CohesiveLaw for TrilinearLaw {
    fn name(&self) -> &'static str {
        "trilinear"
    }

    fn respond(&self, delta: [f64; 2], committed: LawState) -> LawResponse {
        let tip = self.tip.respond(delta, LawState([committed.0[0], 0.0]));
        let bridge = self.bridge.respond(delta, LawState([committed.0[1], 0.0]));
        let mut tangent = tip.tangent;
        for (row, other) in tangent.iter_mut().zip(bridge.tangent) {
            row[0] += other[0];
            row[1] += other[1];
        }
        LawResponse {
            traction: [
                tip.traction[0] + bridge.traction[0],
                tip.traction[1] + bridge.traction[1],
            ],
            tangent,
            state: LawState([tip.state.0[0], bridge.state.0[0]]),
        }
    }

    fn response_rate(
        &self,
        delta: [f64; 2],
        committed: LawState,
        parameter: usize,
        delta_rate: [f64; 2],
        committed_rate: [f64; 2],
    ) -> ResponseRate {
        // the parts' parameters as functions of (K₀, τ₁, G₁, τ₂, G₂): K_k = τ_k/v₀, v₀ = (τ₁ + τ₂)/K₀
        let p = self.p;
        let [k0, tau_tip, g_tip, tau_bridge, g_bridge] =
            Dual::seeded([p.k0, p.tau_tip, p.g_tip, p.tau_bridge, p.g_bridge], parameter);
        let v0 = (tau_tip + tau_bridge) / k0;
        let part = |tau: Dual<1>, g: Dual<1>| [tau / v0, tau, g, tau / v0, tau, g];
        let delta = Dual::moving(delta, delta_rate);
        let [d_tip, d_bridge] = Dual::moving(committed.0, committed_rate);
        let (t1, d1) = traction_and_damage(&part(tau_tip, g_tip), delta, d_tip);
        let (t2, d2) = traction_and_damage(&part(tau_bridge, g_bridge), delta, d_bridge);
        ResponseRate {
            traction: [(t1[0] + t2[0]).d[0], (t1[1] + t2[1]).d[0]],
            state: [d1.d[0], d2.d[0]],
        }
    }

    fn damage(&self, state: LawState) -> f64 {
        let [s1, s2] = self.shares();
        // both 1 gives exactly 1: the tip share plus the rest
        if state.0 == [1.0, 1.0] {
            return 1.0;
        }
        s1 * state.0[0] + s2 * state.0[1]
    }

    fn is_cracked(&self, state: LawState) -> bool {
        state.0[0] >= 1.0
    }

    fn dissipated(&self, delta: [f64; 2], state: LawState) -> f64 {
        self.tip.dissipated(delta, LawState([state.0[0], 0.0]))
            + self.bridge.dissipated(delta, LawState([state.0[1], 0.0]))
    }

    fn mode_shares(&self, delta: [f64; 2]) -> [f64; 2] {
        // both parts have K_II/K_I = 1: the same shares
        self.tip.mode_shares(delta)
    }

    fn initial_stiffness(&self) -> [f64; 2] {
        [self.p.k0, self.p.k0]
    }

    fn fracture_energy(&self) -> [f64; 2] {
        let g = self.p.g_tip + self.p.g_bridge;
        [g, g]
    }

    fn onset_opening(&self) -> [f64; 2] {
        self.tip.onset_opening()
    }

    fn failure_opening(&self) -> [f64; 2] {
        self.bridge.failure_opening()
    }

    fn softening_range(&self) -> f64 {
        self.tip.softening_range()
    }

    fn parameter_names(&self) -> &'static [&'static str] {
        &TRILINEAR_NAMES
    }

    fn parameters(&self) -> Vec<f64> {
        let p = self.p;
        vec![p.k0, p.tau_tip, p.g_tip, p.tau_bridge, p.g_bridge]
    }

    fn with_parameters(&self, values: &[f64]) -> Result<Box<dyn CohesiveLaw>, CohesiveError> {
        let &[k0, tau_tip, g_tip, tau_bridge, g_bridge] = values else {
            return Err(CohesiveError::ParameterCount {
                law: self.name(),
                got: values.len(),
                expected: TRILINEAR_NAMES.len(),
                names: TRILINEAR_NAMES.join(", "),
            });
        };
        Ok(Box::new(Self::new(TrilinearParams {
            k0,
            tau_tip,
            g_tip,
            tau_bridge,
            g_bridge,
        })?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bridging law like the `hartlen_dcb` records': initiation 0.35 N/mm, plateau 1.0 N/mm.
    const BRIDGING: TrilinearParams = TrilinearParams {
        k0: 10_000.0,
        tau_tip: 20.0,
        g_tip: 0.35,
        tau_bridge: 1.0,
        g_bridge: 0.65,
    };

    #[test]
    fn bad_parameters_are_refused_with_what_is_allowed() {
        let with = |f: fn(&mut TrilinearParams)| {
            let mut p = BRIDGING;
            f(&mut p);
            TrilinearLaw::new(p).unwrap_err().to_string()
        };
        for (e, says) in [
            (with(|p| p.tau_bridge = 20.0), "τ₂ < τ₁"),
            (with(|p| p.tau_bridge = 25.0), "τ₂ < τ₁"),
            (with(|p| p.g_bridge = 0.0), "g_bridge: requirement finite and > 0"),
            (with(|p| p.g_bridge = -0.1), "g_bridge: requirement finite and > 0"),
            (with(|p| p.k0 = f64::NAN), "k0: requirement finite and > 0"),
            (with(|p| p.g_tip = 0.02), "the tip part must soften"),
            // G₂/τ₂ = 0.01 < G₁/τ₁ = 0.0175: the bridging part would fail first
            (with(|p| p.g_bridge = 0.01), "the bridging part fails last"),
        ] {
            assert!(e.contains(says), "{e}");
        }
    }

    #[test]
    fn the_opening_curve_has_three_lines_and_dissipates_g1_plus_g2() {
        let law = TrilinearLaw::new(BRIDGING).unwrap();
        let p = BRIDGING;
        let v0 = (p.tau_tip + p.tau_bridge) / p.k0;
        let (vf1, vf2) = (2.0 * p.g_tip / p.tau_tip, 2.0 * p.g_bridge / p.tau_bridge);
        let exact = |v: f64| {
            let part = |tau: f64, vf: f64| {
                if v <= v0 {
                    tau * v / v0
                } else if v < vf {
                    tau * (vf - v) / (vf - v0)
                } else {
                    0.0
                }
            };
            part(p.tau_tip, vf1) + part(p.tau_bridge, vf2)
        };
        let mut state = LawState::INTACT;
        let (n, end) = (200_000, 1.1 * vf2);
        let (mut work, mut prev) = (0.0, 0.0);
        for i in 1..=n {
            let v = end * i as f64 / n as f64;
            let r = law.respond([v, 0.0], state);
            assert!(
                (r.traction[0] - exact(v)).abs() <= 1e-12 * (p.tau_tip + p.tau_bridge),
                "v = {v}: {} vs {}",
                r.traction[0],
                exact(v)
            );
            work += 0.5 * (prev + r.traction[0]) * end / n as f64;
            (prev, state) = (r.traction[0], r.state);
            // the visible crack once the tip part has failed, before the bridging part has
            assert_eq!(law.is_cracked(state), v >= vf1, "v = {v}");
            assert_eq!(law.damage(state) >= 1.0, v >= vf2, "v = {v}");
        }
        assert!((work - (p.g_tip + p.g_bridge)).abs() < 1e-6, "∫t dδ = {work}");
        assert!((law.dissipated([1.0, 0.0], state) - (p.g_tip + p.g_bridge)).abs() < 1e-12);
        assert!((law.softening_range() - (vf1 - v0)).abs() < 1e-15);
        // the kink at v_f1: the bridging traction alone
        let at_vf1 = exact(vf1);
        assert!((at_vf1 - p.tau_bridge * (vf2 - vf1) / (vf2 - v0)).abs() < 1e-12);
    }
}
