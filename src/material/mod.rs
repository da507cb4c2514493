//! Linear elastic, isotropic materials in 2-D (Eqs. A.24–A.25).
//!
//! ```text
//! σ = D ε,   ε = [ε₁₁, ε₂₂, 2ε₁₂]ᵀ,   σ = [σ₁₁, σ₂₂, σ₁₂]ᵀ
//! D = E′/(1 − ν′²) · | 1   ν′  0        |
//!                    | ν′  1   0        |
//!                    | 0   0   (1−ν′)/2 |
//! plane strain: E′ = E/(1 − ν²), ν′ = ν/(1 − ν);   plane stress: E′ = E, ν′ = ν
//! ```
use serde::{Deserialize, Serialize};

use crate::error::InputError;

/// 2-D idealization of the third direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Plane {
    /// ε₃₃ = 0 (the default of DESIGN.md).
    #[default]
    Strain,
    /// σ₃₃ = 0.
    Stress,
}

/// Isotropic linear elastic material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Elastic {
    /// Young's modulus E [MPa]. Requirement: E > 0.
    pub e: f64,
    /// Poisson's ratio ν [-]. Requirement: 0 ≤ ν < 0.5.
    pub nu: f64,
}

/// Largest Poisson's ratio accepted ([`Elastic::validate`]).
pub const MAX_POISSON: f64 = 0.49;

impl Elastic {
    /// A validated material.
    pub fn new(e: f64, nu: f64) -> Result<Self, InputError> {
        let m = Self { e, nu };
        m.validate()?;
        Ok(m)
    }

    /// Checks E > 0 and 0 ≤ ν ≤ 0.49: a nearly incompressible material (ν → 0.5) makes the
    /// displacement-based plane-strain form lock (λ = Eν/((1+ν)(1−2ν)) → ∞), and the run would
    /// fail later with a misleading energy-balance or Newton error.
    pub fn validate(&self) -> Result<(), InputError> {
        InputError::require(self.e.is_finite() && self.e > 0.0, "E", "E > 0 [MPa]", self.e)?;
        InputError::require(
            self.nu.is_finite() && (0.0..0.5).contains(&self.nu),
            "nu",
            "0 ≤ ν < 0.5",
            self.nu,
        )?;
        InputError::require(
            self.nu <= MAX_POISSON,
            "nu",
            "ν ≤ 0.49 (nearly incompressible: the displacement-based form locks)",
            self.nu,
        )
    }

    /// The 3×3 matrix D of Eq. A.25 for the given plane idealization.
    pub fn d_matrix(&self, plane: Plane) -> [[f64; 3]; 3] {
        let (e, nu) = match plane {
            Plane::Strain => (self.e / (1.0 - self.nu * self.nu), self.nu / (1.0 - self.nu)),
            Plane::Stress => (self.e, self.nu),
        };
        let c = e / (1.0 - nu * nu);
        [[c, c * nu, 0.0], [c * nu, c, 0.0], [0.0, 0.0, c * (1.0 - nu) / 2.0]]
    }
}

/// σ = D ε for Voigt vectors (ε with engineering shear strain).
pub fn stress(d: &[[f64; 3]; 3], eps: [f64; 3]) -> [f64; 3] {
    let mut s = [0.0; 3];
    for (si, di) in s.iter_mut().zip(d) {
        *si = di[0] * eps[0] + di[1] * eps[1] + di[2] * eps[2];
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_constants() {
        assert!(Elastic::new(0.0, 0.3).is_err());
        assert!(Elastic::new(1.0, 0.5).is_err());
        assert!(Elastic::new(1.0, -0.1).is_err());
        assert!(Elastic::new(f64::NAN, 0.3).is_err());
    }

    #[test]
    fn plane_strain_matches_lame_form() {
        // Plane strain: σ₁₁ = (λ+2μ) ε₁₁ + λ ε₂₂, σ₁₂ = μ γ₁₂.
        let m = Elastic::new(70_000.0, 0.33).unwrap();
        let (lambda, mu) = (
            m.e * m.nu / ((1.0 + m.nu) * (1.0 - 2.0 * m.nu)),
            m.e / (2.0 * (1.0 + m.nu)),
        );
        let d = m.d_matrix(Plane::Strain);
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(rel(d[0][0], lambda + 2.0 * mu) < 1e-14);
        assert!(rel(d[0][1], lambda) < 1e-14);
        assert!(rel(d[2][2], mu) < 1e-14);
    }

    #[test]
    fn plane_stress_matches_textbook() {
        let m = Elastic::new(3000.0, 0.3).unwrap();
        let d = m.d_matrix(Plane::Stress);
        let c = 3000.0 / (1.0 - 0.09);
        assert!((d[0][0] - c).abs() < 1e-10 && (d[0][1] - 0.3 * c).abs() < 1e-10);
        assert!((d[2][2] - 3000.0 / 2.6).abs() < 1e-10);
    }
}
