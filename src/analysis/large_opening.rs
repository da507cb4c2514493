//! Large openings: how far the linear (small-deflection) arm of both forward models errs
//! when the arms of a DCB rotate by tens of degrees, measured against the elastica.
//!
//! ```text
//! arm: inextensible Euler–Bernoulli cantilever of length a (the crack), clamped at the crack
//!      tip, a vertical load P at the load line (hinges: the load stays vertical)
//! elastica (EI = 1):  θ′ = κ,  κ′ = −P cos θ,  x′ = cos θ,  y′ = sin θ,   s ∈ [0, a]
//!                     θ(0) = 0, κ(0) = κ₀ = P x(a) (the root moment), κ(a) = 0
//! linear arm:         y(a) = P a³/3,  root moment P a
//! opening δ = 2 y(a) (mode I, symmetric arms)
//! ```
//! Two biases of the linear arm at the same opening δ and crack a (the sign: linear/elastica − 1):
//! - **elastic** (before growth, a fixed): the load P of the linear arm for that δ against the
//!   elastica's: the linear arm is softer at large δ/a (the load's lever x(a) shortens);
//! - **propagation** (the crack grows with a fixed root moment M = √(E′I G_c B)): the load at
//!   the same δ with the same M, each at its own crack length — the crack of the elastica is
//!   a (arc length, the measured one), the linear arm's a_lin = √(3δ/(2M)) (EI = 1). The
//!   linear model's load at δ is M/a_lin against the elastica's M/x(a).
//!
//! Both depend on δ/a alone. The ASTM D5528 correction F = 1 − (3/10)(δ/a)² (hinges on the
//! arm, t = 0) of G = 3Pδ/(2Ba) is the same effect seen from the reduction; [`astm_d5528_f`].
//! Shear and root rotation (Williams' Δ) are left out: they are small-deflection effects that
//! both models share, and the bias concerns the rotation alone (a choice: the arm of the
//! elastica is a + Δ in reality; Δ/a ≈ 0.1 changes the bias at a given δ/a by about 20 %
//! of itself).
//!
//! # References
//! ASTM D5528 (large-displacement correction F); Williams (1987), large displacement in
//! DCB tests; the elastica of a cantilever under a tip load (e.g. Timoshenko & Gere).
use serde::Serialize;

use crate::solver::Curve;

/// Tolerance on the load error of the linear arm beyond which fit and simulate warn.
pub const LARGE_OPENING_TOLERANCE: f64 = 0.01;

/// Points of the midpoint rule over u ∈ [0, √θ_L] (the integrands are smooth in u; the
/// error is far below 1e-8 for θ_L ≤ 1.4).
const POINTS: usize = 2000;

/// The elastica of unit length (EI = 1) whose tip has rotated by `theta_tip` (< π/2): the
/// tip load P, the horizontal projection x and the deflection y of the tip. From the first
/// integral ½θ′² = P (sin θ_L − sin θ) (θ′ = 0 at the free tip), with θ = θ_L − u²:
///
/// ```text
/// √P = ∫₀^θL dθ/√(2(sin θ_L − sin θ)),   x = √(2 sin θ_L / P),
/// y = (1/√P) ∫₀^θL sin θ dθ/√(2(sin θ_L − sin θ))
/// ```
pub(super) fn elastica(theta_tip: f64) -> (f64, f64, f64) {
    let top = theta_tip.sqrt();
    let du = top / POINTS as f64;
    let (mut length, mut rise) = (0.0, 0.0);
    for i in 0..POINTS {
        let u = (i as f64 + 0.5) * du;
        let theta = theta_tip - u * u;
        let w = 2.0 * u / (2.0 * (theta_tip.sin() - theta.sin())).sqrt() * du;
        length += w;
        rise += theta.sin() * w;
    }
    let p = length * length;
    (p, (2.0 * theta_tip.sin() / p).sqrt(), rise / length)
}

/// The elastica of unit length (EI = 1) with tip deflection `w`: (P, x), by bisection on the
/// tip angle (y grows with it; w < 0.8).
fn elastica_with_deflection(w: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0, 1.5);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if elastica(mid).2 < w {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (p, x, _) = elastica(0.5 * (lo + hi));
    (p, x)
}

/// Load error of the linear arm at the opening ratio `delta_over_a` = δ/a (δ the opening of
/// both arms, a the crack), before growth: P_linear/P_elastica − 1 (negative: the linear arm
/// is too soft). Range 0 ≤ δ/a ≤ 1.2.
pub fn elastic_bias(delta_over_a: f64) -> f64 {
    let w = 0.5 * delta_over_a;
    if w <= 0.0 {
        return 0.0;
    }
    let (p, _) = elastica_with_deflection(w);
    3.0 * w / p - 1.0
}

/// Load error of the linear arm at δ/a during propagation at a fixed root moment (module
/// doc): M/a_lin against M/x(a) of the elastica, P_linear/P_elastica − 1. Range 0 ≤ δ/a ≤ 1.2.
pub fn propagation_bias(delta_over_a: f64) -> f64 {
    let w = 0.5 * delta_over_a;
    if w <= 0.0 {
        return 0.0;
    }
    // unit elastica with the tip deflection w: its root moment M = p x(1); the linear arm with
    // the same M and the same opening has a_lin² = 3 w/M (y = M a²/3)
    let (p, x) = elastica_with_deflection(w);
    let m = p * x;
    let a_lin = (3.0 * w / m).sqrt();
    (m / a_lin) / p - 1.0
}

/// ASTM D5528's large-displacement correction of G = 3Pδ/(2Ba) with the load applied on the
/// arm (t = 0): F = 1 − (3/10)(δ/a)².
pub fn astm_d5528_f(delta_over_a: f64) -> f64 {
    1.0 - 0.3 * delta_over_a * delta_over_a
}

/// The largest δ/a of a run and what the linear arm makes of it (`large_opening` of
/// `summary.json` and of `fit.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LargeOpening {
    /// Whether the run's curve was mapped onto the elastica (`[kinematics] arms =
    /// "elastica"`, [`super::ElasticaArms`]): the biases below are then the ones corrected,
    /// and no warning is given.
    pub corrected: bool,
    /// Largest δ/a over the curve's points (δ the opening, a its crack length).
    pub max_delta_over_a: f64,
    /// [`elastic_bias`] at a₀ and the opening of the peak load: the linear arm's load error
    /// there.
    pub elastic_bias_at_peak: f64,
    /// [`propagation_bias`] at the largest δ/a.
    pub propagation_bias: f64,
    /// ASTM D5528's F at the largest δ/a.
    pub astm_f: f64,
    /// Set when a bias exceeds [`LARGE_OPENING_TOLERANCE`].
    pub warning: Option<String>,
}

impl LargeOpening {
    /// The δ/a of `curve` (the points with crack length > 0; its peak at a₀ for the elastic
    /// bias); `corrected`: the curve is already mapped onto the elastica.
    pub fn of(curve: &Curve, corrected: bool) -> Self {
        let max_delta_over_a = curve
            .points
            .iter()
            .filter(|p| p.crack_length_mm > 0.0)
            .map(|p| p.opening_mm / p.crack_length_mm)
            .fold(0.0, f64::max);
        let at_peak = curve
            .peak()
            .filter(|p| p.crack_length_mm > 0.0)
            .map_or(0.0, |p| p.opening_mm / p.crack_length_mm);
        let (elastic, propagation) = (elastic_bias(at_peak), propagation_bias(max_delta_over_a));
        let worst = elastic.abs().max(propagation.abs());
        let warning = (!corrected && worst > LARGE_OPENING_TOLERANCE).then(|| {
            format!(
                "large openings: δ/a reaches {max_delta_over_a:.3} (at the peak {at_peak:.3}); the linear arm of the \
                 model errs by {:+.1} % in load during growth and {:+.1} % at the peak against the elastica (tolerance \
                 {:.0} %; ASTM D5528 F = {:.3}); [kinematics] arms = \"elastica\" corrects it, docs/composites.md",
                100.0 * propagation,
                100.0 * elastic,
                100.0 * LARGE_OPENING_TOLERANCE,
                astm_d5528_f(max_delta_over_a)
            )
        });
        Self {
            corrected,
            max_delta_over_a,
            elastic_bias_at_peak: elastic,
            propagation_bias: propagation,
            astm_f: astm_d5528_f(max_delta_over_a),
            warning,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_elastica_reduces_to_the_linear_arm_at_small_loads_and_matches_its_closed_form() {
        // small rotation: θ_L = P/2, y = P/3, x = 1 − P²/15 (the shortening ∫θ²/2 ds with
        // θ = P(s − s²/2))
        let (p, x, y) = elastica(5e-4);
        assert!((p / 1e-3 - 1.0).abs() < 1e-4, "{p}");
        assert!((y / (p / 3.0) - 1.0).abs() < 1e-4, "{y}");
        assert!(((1.0 - x) / (p * p / 15.0) - 1.0).abs() < 1e-2, "{x}");
        // P L²/EI = 1: tip deflection 0.30172 L (Bisshopp & Drucker 1945 tabulate 0.3017) and
        // horizontal projection 0.94357 L, both by an independent quadrature (θ_L by bisection
        // on L(θ_L) = 1 with 200 000 points)
        let (mut lo, mut hi) = (0.1, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if elastica(mid).0 < 1.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (_, x, y) = elastica(lo);
        assert!((y - 0.301_721).abs() < 2e-6 && (x - 0.943_567).abs() < 2e-6, "{x} {y}");
    }

    #[test]
    fn the_biases_grow_with_the_opening_and_vanish_at_small_ones() {
        assert!(elastic_bias(1e-3).abs() < 1e-5 && propagation_bias(1e-3).abs() < 1e-5);
        // the linear arm's load is low in both (its lever does not shorten), more so before growth
        let mut last = [0.0, 0.0];
        for k in 1..=12 {
            let r = 0.1 * k as f64;
            let b = [elastic_bias(r), propagation_bias(r)];
            assert!(
                b[0] < last[0] && b[1] < last[1] && b[0] < b[1],
                "δ/a {r}: {b:?} after {last:?}"
            );
            last = b;
        }
        // the values docs/composites.md quotes (an independent quadrature in Python agrees
        // to the digits given)
        for (r, elastic, propagation) in [
            (0.2, -0.0103, -0.00387),
            (0.35, -0.03163, -0.01198),
            (0.5, -0.06484, -0.0248),
        ] {
            assert!((elastic_bias(r) - elastic).abs() < 1e-4, "{r}: {}", elastic_bias(r));
            assert!(
                (propagation_bias(r) - propagation).abs() < 1e-4,
                "{r}: {}",
                propagation_bias(r)
            );
        }
        // second order in δ/a: halving δ/a quarters the bias (within the next order)
        for f in [elastic_bias, propagation_bias] {
            let ratio = f(0.2) / f(0.1);
            assert!((ratio - 4.0).abs() < 0.2, "{ratio}");
        }
    }
}
