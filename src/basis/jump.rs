//! Jump functions at material interfaces (Eqs. A.16–A.17, A.30–A.31).
//!
//! ```text
//! u(x) = Σ_J K1_J(x) û_J + γ(r) q(x₁),   r = x₂ − y_i (signed distance to the interface)
//! q(x₁) = (1 − s/l) q_C + (s/l) q_D        (A.16: linear between interface particles C, D)
//! traction continuity at each interface particle C (A.31), n = (0, 1):
//!   N D⁺ (ε_s + G(γ′(0⁺) n) q_C) = N D⁻ (ε_s + G(γ′(0⁻) n) q_C)
//!   ⇒ q_C = −A⁻¹ N (D⁺ − D⁻) Σ_J B_J û_J,   A = N (D⁺ G(γ′(0⁺) n) − D⁻ G(γ′(0⁻) n))
//!   G(g) = [[g₁, 0], [0, g₂], [g₂, g₁]] (strain of q ⊗ g),  N = [[n₁, 0, n₂], [0, n₂, n₁]]
//! ```
//! (the paper's A has ½(D¹ + D²) and ∂r/∂x: the same matrix up to the factor γ′(0⁺)).
//! As in the paper's V_J (A.32, with s = 0 in A.30) the strain of the enrichment is
//! q(x₁) ∇γ: q is taken as locally constant along the interface, its interpolation only
//! carries the value from one interface particle to the next.
//!
//! Two shapes of γ are offered:
//! - [`JumpShape::Cubic`], the paper's A.17: γ = (1 − |r|/d_m)³ / 6 for |r| < d_m. Its slope
//!   γ′ = −sign(r)(1 − |r|/d_m)²/(2d_m) holds a sign(r)·r² part that no quadratic basis
//!   can cancel, so even a piecewise-linear bimaterial field is not reproduced exactly.
//! - [`JumpShape::Ramp`], a ramp on the side of the thinner of the two layers only,
//!   γ = max(±r, 0): |r| (the d_m → ∞ limit of A.17 after removing its constant and scaling
//!   by −2d_m) minus a linear function, so it spans the same kinked fields. Its slope is a
//!   pure step, so the exact piecewise-linear field lies in the approximation space and the
//!   patch tests pass to round-off; confined to the thin layer (an adhesive, not the 12.7 mm
//!   arm) it leaves the bending of the thick layer to the smooth basis. A two-sided |r| over
//!   the whole arm made the layered DCB's initial slope 17 % low (with q taken as locally
//!   constant) or 43 % high (with the derivative of its linear interpolation). This is the
//!   default. With several interfaces in one body, each q is found from the smooth part only
//!   (exact for one interface per body, as in every DCB of DESIGN.md).
use serde::{Deserialize, Serialize};

use crate::error::InputError;

/// Shape of the jump function γ(r).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case", tag = "shape", deny_unknown_fields)]
pub enum JumpShape {
    /// Ramp on the thinner layer's side, γ = max(±r, 0) (exact for piecewise-linear fields; default).
    #[default]
    Ramp,
    /// Paper's A.17 with d_m = `dm_factor` × the particle spacing normal to the interface.
    Cubic {
        /// d_m / spacing. Requirement: 1 ≤ dm_factor ≤ 20 (paper: 4).
        dm_factor: f64,
    },
}

impl JumpShape {
    /// Checks the admissible range of d_m.
    pub fn validate(&self) -> Result<(), InputError> {
        match *self {
            JumpShape::Ramp => Ok(()),
            JumpShape::Cubic { dm_factor } => InputError::require(
                (1.0..=20.0).contains(&dm_factor),
                "dm_factor",
                "1 ≤ d_m/spacing ≤ 20",
                dm_factor,
            ),
        }
    }
}

/// γ and dγ/dr of a shape with length scale `d` (unused by the ramp). r = 0 counts as
/// the upper (r > 0) side, like [`crate::geometry::Body::layer_at`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JumpFunction {
    shape: JumpShape,
    d: f64,
    /// Ramp only: 0 for |r| (both sides), +1 or −1 for the ramp on that side of the
    /// interface alone, max(side·r, 0).
    side: f64,
}

impl JumpFunction {
    /// The function for `shape` with d_m = `dm_factor` × `spacing` (Cubic).
    pub fn new(shape: JumpShape, spacing: f64) -> Self {
        let d = match shape {
            JumpShape::Ramp => f64::INFINITY,
            JumpShape::Cubic { dm_factor } => dm_factor * spacing,
        };
        Self { shape, d, side: 0.0 }
    }

    /// The ramp confined to one side of the interface (`side` = +1 above, −1 below):
    /// γ = max(side·r, 0). It spans the same kinked fields as |r| (|r| = side·r + 2γ), so the
    /// patch tests stay exact, but leaves the other layer unenriched.
    pub fn one_sided(self, side: f64) -> Self {
        Self {
            side: side.signum(),
            ..self
        }
    }

    /// Length scale d_m \[mm\] (infinite for the ramp).
    pub fn dm(&self) -> f64 {
        self.d
    }

    /// (γ(r), dγ/dr(r)).
    #[inline]
    pub fn eval(&self, r: f64) -> (f64, f64) {
        let sign = if r >= 0.0 { 1.0 } else { -1.0 };
        match self.shape {
            JumpShape::Ramp if self.side == 0.0 => (r.abs(), sign),
            JumpShape::Ramp => {
                let on = if self.side > 0.0 { r >= 0.0 } else { r < 0.0 };
                if on {
                    (self.side * r, self.side)
                } else {
                    (0.0, 0.0)
                }
            }
            JumpShape::Cubic { .. } => {
                let t = r.abs() / self.d;
                if t >= 1.0 {
                    (0.0, 0.0)
                } else {
                    let m = 1.0 - t;
                    (m * m * m / 6.0, -sign * m * m / (2.0 * self.d))
                }
            }
        }
    }

    /// dγ/dr on the two sides of the interface: (r → 0⁺, r → 0⁻).
    pub fn slopes_at_interface(&self) -> (f64, f64) {
        (self.eval(0.0).1, self.eval(-f64::MIN_POSITIVE).1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_dm() {
        assert!(JumpShape::Cubic { dm_factor: 0.5 }.validate().is_err());
        assert!(JumpShape::Cubic { dm_factor: 4.0 }.validate().is_ok());
    }

    #[test]
    fn cubic_matches_a17_and_its_derivative() {
        let f = JumpFunction::new(JumpShape::Cubic { dm_factor: 4.0 }, 0.25);
        assert_eq!(f.dm(), 1.0);
        for &r in &[-0.9f64, -0.3, 0.2, 0.7] {
            let t: f64 = r.abs();
            let a17 = -t.powi(3) / 6.0 + 0.5 * t * t - 0.5 * t + 1.0 / 6.0;
            let (g, dg) = f.eval(r);
            assert!((g - a17).abs() < 1e-15);
            let h = 1e-6;
            let fd = (f.eval(r + h).0 - f.eval(r - h).0) / (2.0 * h);
            assert!((dg - fd).abs() < 1e-8, "r={r}: {dg} vs {fd}");
        }
        assert_eq!(f.eval(1.5), (0.0, 0.0));
        let (up, down) = f.slopes_at_interface();
        assert!((up + 0.5).abs() < 1e-15 && (down - 0.5).abs() < 1e-15);
    }

    #[test]
    fn ramp_has_unit_slopes() {
        let f = JumpFunction::new(JumpShape::Ramp, 0.1);
        assert_eq!(f.eval(-0.3), (0.3, -1.0));
        assert_eq!(f.slopes_at_interface(), (1.0, -1.0));
    }
}
