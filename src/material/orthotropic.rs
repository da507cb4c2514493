//! Orthotropic linear elastic adherends in 2-D, principal axes along x₁ and x₂ (A.25
//! generalized).
//!
//! ```text
//! 1 = x₁ (along the arm, the fibres), 2 = x₂ (through the thickness), 3 = the width
//! 3-D compliance (normal block):  S₁₁ = 1/E₁, S₂₂ = 1/E₂, S₃₃ = 1/E₃,
//!                                 S₁₂ = −ν₁₂/E₁, S₁₃ = −ν₁₃/E₁, S₂₃ = −ν₂₃/E₂;   S₆₆ = 1/G₁₂
//! plane stress (σ₃₃ = 0):  R = [[S₁₁, S₁₂], [S₁₂, S₂₂]]
//! plane strain (ε₃₃ = 0):  R_ij = S_ij − S_i3 S_j3 / S₃₃   (i, j ∈ {1, 2})
//! D = | R⁻¹  0   |     (σ = D ε, ε = [ε₁₁, ε₂₂, γ₁₂])
//!     | 0    G₁₂ |
//! plane strain takes transverse isotropy about x₁ (a unidirectional laminate): E₃ = E₂,
//! ν₁₃ = ν₁₂, and ν₂₃ from the material.
//! ```
//! With E₁ = E₂ = E, ν₁₂ = ν₂₃ = ν and G₁₂ = E/(2(1+ν)) this is the isotropic D of A.25
//! (tested). Positive definiteness: E₁, E₂, G₁₂ > 0 and, in plane stress,
//! 1 − ν₁₂² E₂/E₁ > 0; in plane strain also the 3-D normal block (leading minors of S).
use serde::{Deserialize, Serialize};

use super::Plane;
use crate::error::InputError;

/// Orthotropic linear elastic material with principal axes x₁ (along the arm) and x₂
/// (through the thickness).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Orthotropic {
    /// E₁, along the arm \[MPa\]. Requirement: > 0.
    pub e1: f64,
    /// E₂, through the thickness \[MPa\]. Requirement: > 0.
    pub e2: f64,
    /// G₁₂, the through-thickness shear modulus \[MPa\]. Requirement: > 0.
    pub g12: f64,
    /// ν₁₂ (strain in x₂ per strain in x₁ under σ₁₁). Requirement: 1 − ν₁₂² E₂/E₁ > 0.
    pub nu12: f64,
    /// ν₂₃, needed in plane strain only (E₃ = E₂, ν₁₃ = ν₁₂ assumed); absent: the plane-strain
    /// D takes ν₂₃ = ν₁₂ — a config in plane strain must give it
    /// ([`Orthotropic::validate_plane`]).
    pub nu23: Option<f64>,
}

impl Orthotropic {
    /// A validated material (plane stress constants; see [`Self::validate_plane`]).
    pub fn new(e1: f64, e2: f64, g12: f64, nu12: f64) -> Result<Self, InputError> {
        let m = Self {
            e1,
            e2,
            g12,
            nu12,
            nu23: None,
        };
        m.validate()?;
        Ok(m)
    }

    /// Checks that the in-plane constants are positive definite: E₁, E₂, G₁₂ > 0 and
    /// 1 − ν₁₂² E₂/E₁ > 0 (then the plane-stress D is positive definite); ν₂₃, if given,
    /// must make the 3-D normal compliance positive definite.
    pub fn validate(&self) -> Result<(), InputError> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        InputError::require(pos(self.e1), "adherend.e1_mpa", "E₁ > 0 [MPa]", self.e1)?;
        InputError::require(pos(self.e2), "adherend.e2_mpa", "E₂ > 0 [MPa]", self.e2)?;
        InputError::require(pos(self.g12), "adherend.g12_mpa", "G₁₂ > 0 [MPa]", self.g12)?;
        InputError::require(
            self.nu12.is_finite() && 1.0 - self.nu12 * self.nu12 * self.e2 / self.e1 > 0.0,
            "adherend.nu12",
            "1 − ν₁₂² E₂/E₁ > 0 (positive definite constants)",
            self.nu12,
        )?;
        if let Some(nu23) = self.nu23 {
            let s = self.normal_compliance(nu23);
            let minor2 = s[0][0] * s[1][1] - s[0][1] * s[0][1];
            let det = s[0][0] * (s[1][1] * s[2][2] - s[1][2] * s[1][2])
                - s[0][1] * (s[0][1] * s[2][2] - s[1][2] * s[0][2])
                + s[0][2] * (s[0][1] * s[1][2] - s[1][1] * s[0][2]);
            InputError::require(
                nu23.is_finite() && minor2 > 0.0 && det > 0.0,
                "adherend.nu23",
                "a positive definite 3-D compliance (with E₃ = E₂, ν₁₃ = ν₁₂: 1 − ν₂₃² − 2ν₁₂²(1 + ν₂₃)E₂/E₁ > 0)",
                nu23,
            )?;
        }
        Ok(())
    }

    /// Checks what the plane idealization needs: plane strain needs ν₂₃.
    pub fn validate_plane(&self, plane: Plane) -> Result<(), InputError> {
        InputError::require(
            plane == Plane::Stress || self.nu23.is_some(),
            "adherend.nu23",
            "given for an orthotropic adherend in plane strain (ε₃₃ = 0 involves ν₂₃)",
            "absent",
        )
    }

    /// The 3×3 normal block of the 3-D compliance (module doc) with E₃ = E₂, ν₁₃ = ν₁₂.
    fn normal_compliance(&self, nu23: f64) -> [[f64; 3]; 3] {
        let (s11, s22) = (1.0 / self.e1, 1.0 / self.e2);
        let (s12, s23) = (-self.nu12 / self.e1, -nu23 / self.e2);
        [[s11, s12, s12], [s12, s22, s23], [s12, s23, s22]]
    }

    /// The in-plane reduced compliance R (module doc).
    fn reduced_compliance(&self, plane: Plane) -> [[f64; 2]; 2] {
        let s = self.normal_compliance(self.nu23.unwrap_or(self.nu12));
        match plane {
            Plane::Stress => [[s[0][0], s[0][1]], [s[0][1], s[1][1]]],
            Plane::Strain => {
                let r = |i: usize, j: usize| s[i][j] - s[i][2] * s[j][2] / s[2][2];
                [[r(0, 0), r(0, 1)], [r(0, 1), r(1, 1)]]
            }
        }
    }

    /// The 3×3 matrix D (module doc) for the given plane idealization.
    pub fn d_matrix(&self, plane: Plane) -> [[f64; 3]; 3] {
        let r = self.reduced_compliance(plane);
        let det = r[0][0] * r[1][1] - r[0][1] * r[0][1];
        [
            [r[1][1] / det, -r[0][1] / det, 0.0],
            [-r[0][1] / det, r[0][0] / det, 0.0],
            [0.0, 0.0, self.g12],
        ]
    }

    /// The modulus of beam theory along x₁, E′ = 1/R₁₁ (E₁ in plane stress).
    pub fn beam_modulus(&self, plane: Plane) -> f64 {
        match plane {
            Plane::Stress => self.e1,
            Plane::Strain => 1.0 / self.reduced_compliance(plane)[0][0],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Elastic;

    fn laminate() -> Orthotropic {
        // the laminate constants of ../shared/data/real/hartlen_dcb/README.md, ν₁₂ typical of glass/epoxy
        Orthotropic::new(19_300.0, 6110.0, 2288.0, 0.3).unwrap()
    }

    #[test]
    fn rejects_constants_that_are_not_positive_definite() {
        let cases = [
            (Orthotropic::new(0.0, 1.0, 1.0, 0.3), "adherend.e1_mpa"),
            (Orthotropic::new(1.0, -1.0, 1.0, 0.3), "adherend.e2_mpa"),
            (Orthotropic::new(1.0, 1.0, 0.0, 0.3), "adherend.g12_mpa"),
            (Orthotropic::new(1.0, 1.0, f64::NAN, 0.3), "adherend.g12_mpa"),
            // 1 − ν₁₂² E₂/E₁ = 1 − 4 · 0.5 < 0
            (Orthotropic::new(1.0, 0.5, 1.0, 2.0), "1 − ν₁₂² E₂/E₁ > 0"),
        ];
        for (r, says) in cases {
            let e = r.unwrap_err().to_string();
            assert!(e.contains(says), "{e}");
        }
        let mut m = laminate();
        m.nu23 = Some(1.0);
        assert!(m.validate().unwrap_err().to_string().contains("adherend.nu23"));
        m.nu23 = Some(0.45);
        m.validate().unwrap();
        let e = laminate().validate_plane(Plane::Strain).unwrap_err().to_string();
        assert!(e.contains("nu23") && e.contains("plane strain"), "{e}");
        laminate().validate_plane(Plane::Stress).unwrap();
    }

    #[test]
    fn isotropic_constants_give_the_isotropic_d_of_a25() {
        let iso = Elastic::new(70_000.0, 0.33).unwrap();
        let m = Orthotropic {
            e1: iso.e,
            e2: iso.e,
            g12: iso.e / (2.0 * (1.0 + iso.nu)),
            nu12: iso.nu,
            nu23: Some(iso.nu),
        };
        m.validate().unwrap();
        for plane in [Plane::Strain, Plane::Stress] {
            let (a, b) = (m.d_matrix(plane), iso.d_matrix(plane));
            for i in 0..3 {
                for j in 0..3 {
                    assert!(
                        (a[i][j] - b[i][j]).abs() <= 1e-12 * b[0][0],
                        "{plane:?} D{i}{j}: {} vs {}",
                        a[i][j],
                        b[i][j]
                    );
                }
            }
            let e_beam = match plane {
                Plane::Strain => iso.e / (1.0 - iso.nu * iso.nu),
                Plane::Stress => iso.e,
            };
            assert!((m.beam_modulus(plane) / e_beam - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn plane_stress_d_inverts_the_engineering_compliance() {
        // uniaxial σ₁₁: ε₁₁ = σ/E₁, ε₂₂ = −ν₁₂σ/E₁; uniaxial σ₂₂: ε₂₂ = σ/E₂, ε₁₁ = −ν₂₁σ/E₂ (ν₂₁/E₂ = ν₁₂/E₁)
        let m = laminate();
        let d = m.d_matrix(Plane::Stress);
        let s = crate::material::stress(&d, [1.0 / m.e1, -m.nu12 / m.e1, 1.0 / m.g12]);
        assert!(
            (s[0] - 1.0).abs() < 1e-14 && s[1].abs() < 1e-14 && (s[2] - 1.0).abs() < 1e-14,
            "{s:?}"
        );
        let s = crate::material::stress(&d, [-m.nu12 / m.e1, 1.0 / m.e2, 0.0]);
        assert!(s[0].abs() < 1e-14 && (s[1] - 1.0).abs() < 1e-14, "{s:?}");
        assert_eq!(d[0][2], 0.0);
        assert_eq!(d[1][2], 0.0);
    }

    #[test]
    fn plane_strain_d_has_no_through_width_strain() {
        // ε₃₃ = S₁₃σ₁₁ + S₂₃σ₂₂ + S₃₃σ₃₃ = 0 with σ₃₃ chosen so; the in-plane strains follow R
        let mut m = laminate();
        m.nu23 = Some(0.45);
        let d = m.d_matrix(Plane::Strain);
        let eps = [1e-3, -4e-4, 0.0];
        let s = crate::material::stress(&d, eps);
        let c = m.normal_compliance(0.45);
        let s33 = -(c[0][2] * s[0] + c[1][2] * s[1]) / c[2][2];
        for i in 0..2 {
            let e = c[i][0] * s[0] + c[i][1] * s[1] + c[i][2] * s33;
            assert!((e - eps[i]).abs() < 1e-15, "ε{i}: {e} vs {}", eps[i]);
        }
    }
}
