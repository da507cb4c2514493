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
//!
//! **A power-law bridging part** (`bridge_exponent` n given; the family keeps its name): the
//! bridging part softens as a power of the opening beyond v₀ instead of linearly, the form of
//! the bridging laws of fibre composites (Sørensen & Jacobsen 1998, σ = σ₀(1 − δ/δ₀)ⁿ):
//!
//! ```text
//! m = √(⟨δn⟩² + δs²), κ its largest value, x = (κ − v₀)/(v_f2 − v₀)
//! envelope σ₂(κ) = K₂ κ (κ ≤ v₀),  τ₂ (1 − x)ⁿ (v₀ < κ < v_f2),  0 beyond
//! damage d₂ = 1 − σ₂(κ)/(K₂ κ) = 1 − (v₀/κ)(1 − x)ⁿ, traction (1 − d₂) K₂ δ (secant unloading)
//! G₂ = ½ τ₂ v₀ + τ₂ (v_f2 − v₀)/(n + 1)  ⇒  v_f2 = v₀ + (n + 1)(G₂ − ½ τ₂ v₀)/τ₂
//! dissipated to κ: ½ K₂ v₀² + τ₂ (v_f2 − v₀)(1 − (1 − x)ⁿ⁺¹)/(n + 1) − ½ (1 − d₂) K₂ κ²
//! ```
//! n = 1 is the linear part (the same curve, by other arithmetic: round-off apart); n > 1
//! releases G₂ at small openings and leaves a long tail (an R-curve that rises fast and keeps
//! rising), n < 1 holds the bridging stress and drops it near v_f2 (its slope there is
//! unbounded, hence n ≥ 0.5). Without `bridge_exponent` the bridging part is the bilinear one
//! above, bit for bit the law of before.
//! **Mode II** is not part of the law (an assumption that keeps the mixed-mode checks
//! exact): each part is a bilinear law with the same constants in mode II, so a sliding
//! separation follows the same curve and A.14 holds with G_IIc = G_Ic = G₁ + G₂; the
//! configs refuse the trilinear law for R ≠ 1 and with mode II parameters.
//!
//! # References
//! Eqs. A.10–A.15 (each part); Dávila, Rose & Camanho (2009), superposed bilinear laws for
//! fibre bridging; Sørensen & Jacobsen (1998), power-law bridging laws of fibre composites
//! measured from DCB tests; DESIGN.md ("a trilinear mode I law is the parallel sum of two bilinear
//! laws sharing the opening").
use serde::{Deserialize, Serialize};

use super::bilinear::{effective_separation, secant_traction, traction_and_damage};
use super::dual::{Dual, Scalar};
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
    /// R-curve. Requirement: > 0 and v_f2 = 2G₂/τ₂ > v_f1 (with an exponent n: G₂ > ½ τ₂ v₀
    /// and v_f2 = v₀ + (n + 1)(G₂ − ½ τ₂ v₀)/τ₂ > v_f1).
    pub g_bridge: f64,
    /// Exponent n of the bridging part's power-law softening (module doc); None: the linear
    /// bridging part of the trilinear law. Requirement: 0.5 ≤ n ≤ 5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bridge_exponent: Option<f64>,
}

/// The bridging part: a bilinear law, or a power-law softening (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Bridge {
    Linear(BilinearLaw),
    Power(PowerSoftening),
}

/// The power-law softening part: initial stiffness K, onset v₀, failure v_f, exponent n.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PowerSoftening {
    k: f64,
    v0: f64,
    vf: f64,
    n: f64,
}

/// The validated trilinear law (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrilinearLaw {
    p: TrilinearParams,
    tip: BilinearLaw,
    bridge: Bridge,
}

/// The trilinear law's parameter names, in the order of its parameter vector (the fields of
/// [`TrilinearParams`]); with a power-law bridging part the exponent follows,
/// [`POWER_BRIDGE_NAMES`].
pub const TRILINEAR_NAMES: [&str; 5] = ["k0", "tau_tip", "g_tip", "tau_bridge", "g_bridge"];

/// The parameter names of the trilinear law with a power-law bridging part.
pub const POWER_BRIDGE_NAMES: [&str; 6] = ["k0", "tau_tip", "g_tip", "tau_bridge", "g_bridge", "bridge_exponent"];

/// The range of the bridging exponent n ([`TrilinearParams::bridge_exponent`]).
pub const BRIDGE_EXPONENT_RANGE: [f64; 2] = [0.5, 5.0];

/// The failure opening v_f2 = v₀ + (n + 1)(G₂ − ½ τ₂ v₀)/τ₂ of a power-law bridging part
/// (module doc), over [`Scalar`] for its rates.
fn power_failure_opening<S: Scalar>(v0: S, tau: S, g: S, n: S) -> S {
    v0 + (n + 1.0) * (g - tau * v0 * 0.5) / tau
}

/// Traction and damage of a power-law softening part with `p` = (K, v₀, v_f, n) at
/// separation `delta` from the committed damage `d_old` (module doc), written once over
/// [`Scalar`] as the bilinear law's `traction_and_damage`: the same constants in both modes
/// on the effective separation, contact (δn ≤ 0) elastic.
fn power_traction_and_damage<S: Scalar>(p: &[S; 4], delta: [S; 2], d_old: S) -> ([S; 2], S) {
    let [k, v0, vf, n] = *p;
    let mut d = d_old;
    if let Some((m, _)) = effective_separation(delta) {
        if m.value() > v0.value() {
            let x = (m - v0) / (vf - v0);
            // 1 − d = (v₀/κ)(1 − x)ⁿ (x rounding to 1 within an ulp of v_f is failure: ln 0)
            let trial = if x.value() < 1.0 {
                -(v0 / m * ((-x + 1.0).ln() * n).exp()) + 1.0
            } else {
                S::constant(1.0)
            };
            if trial.value() > d_old.value() {
                d = trial;
            }
        }
    }
    (secant_traction([k, k], delta, d), d)
}

impl PowerSoftening {
    fn values(&self) -> [f64; 4] {
        [self.k, self.v0, self.vf, self.n]
    }

    /// Traction, consistent tangent (dual numbers along δn, δs) and damage.
    fn respond(&self, delta: [f64; 2], d_old: f64) -> LawResponse {
        let p = self.values().map(Dual::<2>::constant);
        let delta = [Dual::new(delta[0], [1.0, 0.0]), Dual::new(delta[1], [0.0, 1.0])];
        let ([tn, ts], d) = power_traction_and_damage(&p, delta, Dual::constant(d_old));
        LawResponse {
            traction: [tn.v, ts.v],
            tangent: [tn.d, ts.d],
            state: LawState([d.v, 0.0]),
        }
    }

    /// The largest effective separation κ at which the damage is `d` ∈ (0, 1): the root of
    /// (v₀/κ)(1 − x)ⁿ = 1 − d, decreasing in x ∈ [0, 1], by bisection to round-off.
    fn opening_at_damage(&self, d: f64) -> f64 {
        let intact = |x: f64| self.v0 / (self.v0 + x * (self.vf - self.v0)) * (1.0 - x).powf(self.n);
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        while hi - lo > f64::EPSILON {
            let mid = 0.5 * (lo + hi);
            if intact(mid) > 1.0 - d {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.v0 + 0.5 * (lo + hi) * (self.vf - self.v0)
    }

    /// Energy dissipated per unit area to reach damage `d` (module doc; the same curve in
    /// every mode, so the mix does not enter).
    fn dissipated(&self, d: f64) -> f64 {
        if d <= 0.0 {
            return 0.0;
        }
        let tau = self.k * self.v0;
        let tail = tau * (self.vf - self.v0) / (self.n + 1.0);
        if d >= 1.0 {
            return 0.5 * tau * self.v0 + tail;
        }
        let kappa = self.opening_at_damage(d);
        let x = (kappa - self.v0) / (self.vf - self.v0);
        0.5 * tau * self.v0 + tail * (1.0 - (1.0 - x).powf(self.n + 1.0)) - 0.5 * (1.0 - d) * self.k * kappa * kappa
    }
}

impl Bridge {
    fn respond(&self, delta: [f64; 2], d_old: f64) -> LawResponse {
        match self {
            Self::Linear(law) => law.respond(delta, LawState([d_old, 0.0])),
            Self::Power(part) => part.respond(delta, d_old),
        }
    }

    fn dissipated(&self, delta: [f64; 2], d: f64) -> f64 {
        match self {
            Self::Linear(law) => law.dissipated(delta, LawState([d, 0.0])),
            Self::Power(part) => part.dissipated(d),
        }
    }

    fn failure_opening(&self) -> [f64; 2] {
        match self {
            Self::Linear(law) => law.failure_opening(),
            Self::Power(part) => [part.vf; 2],
        }
    }
}

impl TrilinearLaw {
    /// Validates the parameters: all finite and > 0, τ₂ < τ₁, each part softens
    /// (v_f > v₀), the bridging part fails last (v_f2 > v_f1) and its exponent, if any, lies
    /// in [`BRIDGE_EXPONENT_RANGE`].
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
        let vf_tip = 2.0 * p.g_tip / p.tau_tip;
        let vf_bridge = match p.bridge_exponent {
            None => 2.0 * p.g_bridge / p.tau_bridge,
            Some(n) => {
                let [lo, hi] = BRIDGE_EXPONENT_RANGE;
                if !(lo..=hi).contains(&n) {
                    return requirement("bridge_exponent", "0.5 ≤ n ≤ 5", n);
                }
                if p.g_bridge <= 0.5 * p.tau_bridge * v0 {
                    return requirement("g_bridge", "G₂ > ½ τ₂ v₀ (the bridging part must soften)", p.g_bridge);
                }
                power_failure_opening(v0, p.tau_bridge, p.g_bridge, n)
            }
        };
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
                "v_f2 > v_f1 = 2G₁/τ₁ (the bridging part fails last; linear: G₂/τ₂ > G₁/τ₁)",
                p.g_bridge,
            );
        }
        let part = |tau: f64, g: f64| BilinearLaw::new(CohesiveParams::isotropic(tau / v0, tau, g));
        let bridge = match p.bridge_exponent {
            None => Bridge::Linear(part(p.tau_bridge, p.g_bridge)?),
            Some(n) => Bridge::Power(PowerSoftening {
                k: p.tau_bridge / v0,
                v0,
                vf: vf_bridge,
                n,
            }),
        };
        Ok(Self {
            p,
            tip: part(p.tau_tip, p.g_tip)?,
            bridge,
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
        let bridge = self.bridge.respond(delta, committed.0[1]);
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
        // the parts' parameters as functions of (K₀, τ₁, G₁, τ₂, G₂[, n]): K_k = τ_k/v₀,
        // v₀ = (τ₁ + τ₂)/K₀ (n one past the five without an exponent: no direction)
        let p = self.p;
        let [k0, tau_tip, g_tip, tau_bridge, g_bridge, n] = Dual::seeded(
            [
                p.k0,
                p.tau_tip,
                p.g_tip,
                p.tau_bridge,
                p.g_bridge,
                p.bridge_exponent.unwrap_or(1.0),
            ],
            parameter,
        );
        let v0 = (tau_tip + tau_bridge) / k0;
        let part = |tau: Dual<1>, g: Dual<1>| [tau / v0, tau, g, tau / v0, tau, g];
        let delta = Dual::moving(delta, delta_rate);
        let [d_tip, d_bridge] = Dual::moving(committed.0, committed_rate);
        let (t1, d1) = traction_and_damage(&part(tau_tip, g_tip), delta, d_tip);
        let (t2, d2) = match self.bridge {
            Bridge::Linear(_) => traction_and_damage(&part(tau_bridge, g_bridge), delta, d_bridge),
            Bridge::Power(_) => {
                let vf = power_failure_opening(v0, tau_bridge, g_bridge, n);
                power_traction_and_damage(&[tau_bridge / v0, v0, vf, n], delta, d_bridge)
            }
        };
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
        self.tip.dissipated(delta, LawState([state.0[0], 0.0])) + self.bridge.dissipated(delta, state.0[1])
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
        match self.bridge {
            Bridge::Linear(_) => &TRILINEAR_NAMES,
            Bridge::Power(_) => &POWER_BRIDGE_NAMES,
        }
    }

    fn parameters(&self) -> Vec<f64> {
        let p = self.p;
        let mut values = vec![p.k0, p.tau_tip, p.g_tip, p.tau_bridge, p.g_bridge];
        values.extend(p.bridge_exponent);
        values
    }

    /// The same family (a power-law bridging part stays one).
    fn with_parameters(&self, values: &[f64]) -> Result<Box<dyn CohesiveLaw>, CohesiveError> {
        let names = self.parameter_names();
        if values.len() != names.len() {
            return Err(CohesiveError::ParameterCount {
                law: self.name(),
                got: values.len(),
                expected: names.len(),
                names: names.join(", "),
            });
        }
        Ok(Box::new(Self::new(TrilinearParams {
            k0: values[0],
            tau_tip: values[1],
            g_tip: values[2],
            tau_bridge: values[3],
            g_bridge: values[4],
            bridge_exponent: values.get(5).copied(),
        })?))
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// A bridging law like the `hartlen_dcb` records': initiation 0.35 N/mm, plateau 1.0 N/mm.
    pub(in crate::cohesive) const BRIDGING: TrilinearParams = TrilinearParams {
        k0: 10_000.0,
        tau_tip: 20.0,
        g_tip: 0.35,
        tau_bridge: 1.0,
        g_bridge: 0.65,
        bridge_exponent: None,
    };

    /// [`BRIDGING`] with a power-law bridging part of exponent `n`.
    fn power(n: f64) -> TrilinearParams {
        TrilinearParams {
            bridge_exponent: Some(n),
            ..BRIDGING
        }
    }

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
            (with(|p| *p = power(0.3)), "bridge_exponent: requirement 0.5 ≤ n ≤ 5"),
            (with(|p| *p = power(6.0)), "bridge_exponent: requirement 0.5 ≤ n ≤ 5"),
            (
                with(|p| *p = power(f64::NAN)),
                "bridge_exponent: requirement 0.5 ≤ n ≤ 5",
            ),
            // ½ τ₂ v₀ = 1.05e-3 N/mm: nothing left to soften
            (
                with(|p| {
                    *p = TrilinearParams {
                        g_bridge: 1e-3,
                        ..power(2.0)
                    }
                }),
                "G₂ > ½ τ₂ v₀",
            ),
            (
                with(|p| {
                    *p = TrilinearParams {
                        g_bridge: 0.01,
                        ..power(2.0)
                    }
                }),
                "the bridging part fails last",
            ),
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

    /// The closed-form traction of the power-law law along an opening (module doc).
    fn power_envelope(p: TrilinearParams, v: f64) -> f64 {
        let n = p.bridge_exponent.unwrap();
        let v0 = (p.tau_tip + p.tau_bridge) / p.k0;
        let (vf1, vf2) = (
            2.0 * p.g_tip / p.tau_tip,
            v0 + (n + 1.0) * (p.g_bridge - 0.5 * p.tau_bridge * v0) / p.tau_bridge,
        );
        let tip = if v <= v0 {
            p.tau_tip * v / v0
        } else {
            (p.tau_tip * (vf1 - v) / (vf1 - v0)).max(0.0)
        };
        let bridge = if v <= v0 {
            p.tau_bridge * v / v0
        } else if v < vf2 {
            p.tau_bridge * (1.0 - (v - v0) / (vf2 - v0)).powf(n)
        } else {
            0.0
        };
        tip + bridge
    }

    #[test]
    fn a_power_law_bridging_part_follows_its_envelope_and_dissipates_what_it_releases() {
        // along an opening to beyond v_f2: the traction is the closed form to round-off; at
        // each of 40 states the trapezoidal ∫t dδ (200 000 steps: O(step²) on the curved part,
        // below 1e-7 of G) less the elastic energy ½ t κ the secant would return equals
        // `dissipated`, and at failure G₁ + G₂
        for n in [0.6, 1.0, 2.5] {
            let p = power(n);
            let law = TrilinearLaw::new(p).unwrap();
            let vf2 = law.failure_opening()[0];
            let (steps, end) = (200_000, 1.05 * vf2);
            let (mut state, mut prev, mut work) = (LawState::INTACT, 0.0, 0.0);
            for i in 1..=steps {
                let v = end * i as f64 / steps as f64;
                let r = law.respond([v, 0.0], state);
                let exact = power_envelope(p, v);
                assert!(
                    (r.traction[0] - exact).abs() <= 1e-12 * (p.tau_tip + p.tau_bridge),
                    "n {n}, v = {v}: {} vs {exact}",
                    r.traction[0]
                );
                work += 0.5 * (prev + r.traction[0]) * end / steps as f64;
                (prev, state) = (r.traction[0], r.state);
                if i % (steps / 40) == 0 {
                    let stored = 0.5 * r.traction[0] * v;
                    let dissipated = law.dissipated([1.0, 0.0], state);
                    assert!(
                        (dissipated - (work - stored)).abs() <= 1e-7 * (p.g_tip + p.g_bridge),
                        "n {n}, v = {v}: dissipated {dissipated} against {}",
                        work - stored
                    );
                }
                assert_eq!(law.is_cracked(state), v >= 2.0 * p.g_tip / p.tau_tip, "v = {v}");
            }
            assert_eq!(law.damage(state), 1.0);
            assert!((work - (p.g_tip + p.g_bridge)).abs() < 1e-7, "n {n}: ∫t dδ = {work}");
        }
    }

    #[test]
    fn the_exponent_one_is_the_linear_bridging_part_to_round_off() {
        // the same curve by the power-law arithmetic: tractions, tangents, dissipation and the
        // parameter rates of the five shared parameters agree to round-off along an opening
        // with an unloading half-way; the exponent's own rate is that of τ₂ (1 − x)ⁿ with
        // v_f2 moving as (v_f2 − v₀)/(n + 1) per unit n (G₂ held), at n = 1
        // τ₂ ((1 − x) ln(1 − x) + x/2)
        let (linear, power) = (
            TrilinearLaw::new(BRIDGING).unwrap(),
            TrilinearLaw::new(power(1.0)).unwrap(),
        );
        assert_eq!(power.parameter_names().len(), 6);
        assert_eq!(linear.parameter_names().len(), 5);
        assert!((linear.failure_opening()[0] - power.failure_opening()[0]).abs() < 1e-14);
        let (mut sl, mut sp) = (LawState::INTACT, LawState::INTACT);
        let vf2 = linear.failure_opening()[0];
        let v0 = linear.onset_opening()[0];
        for i in 1..=400 {
            let v = 1.1 * vf2 * i as f64 / 400.0;
            for delta in [[v, 0.3 * v], [0.5 * v, 0.0]] {
                let (a, b) = (linear.respond(delta, sl), power.respond(delta, sp));
                for c in 0..2 {
                    assert!((a.traction[c] - b.traction[c]).abs() < 1e-12 * 21.0, "{delta:?}");
                    for j in 0..2 {
                        assert!(
                            (a.tangent[c][j] - b.tangent[c][j]).abs() < 1e-9 * BRIDGING.k0,
                            "{delta:?}"
                        );
                    }
                }
                assert!((a.state.0[1] - b.state.0[1]).abs() < 1e-12, "{delta:?}");
                for j in 0..5 {
                    let (ra, rb) = (
                        linear.response_rate(delta, sl, j, [0.0; 2], [0.0; 2]),
                        power.response_rate(delta, sp, j, [0.0; 2], [0.0; 2]),
                    );
                    assert!(
                        (ra.traction[0] - rb.traction[0]).abs() < 1e-9 * 21.0,
                        "θ_{j} at {delta:?}"
                    );
                }
            }
            let delta = [v, 0.3 * v];
            sl = linear.respond(delta, sl).state;
            sp = power.respond(delta, sp).state;
            let m = (v * v + 0.09 * v * v).sqrt();
            if m > v0 && m < vf2 && sp.0[1] < 1.0 {
                let x = (m - v0) / (vf2 - v0);
                let rate = power.response_rate([m, 0.0], LawState([sp.0[0], 0.0]), 5, [0.0; 2], [0.0; 2]);
                let bridge_rate = BRIDGING.tau_bridge * ((1.0 - x) * (1.0 - x).ln() + 0.5 * x);
                assert!(
                    (rate.traction[0] - bridge_rate).abs() < 1e-9,
                    "m {m}: ∂t/∂n = {} against {bridge_rate}",
                    rate.traction[0]
                );
            }
            assert!((linear.dissipated(delta, sl) - power.dissipated(delta, sp)).abs() < 1e-12);
        }
    }
}
