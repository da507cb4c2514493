//! Linear elastic materials in 2-D (Eqs. A.24–A.25): isotropic ([`Elastic`]) and orthotropic
//! with axes along x₁, x₂ ([`Orthotropic`], `orthotropic.rs`), either one a [`Material`].
//!
//! Isotropic:
//! ```text
//! σ = D ε,   ε = [ε₁₁, ε₂₂, 2ε₁₂]ᵀ,   σ = [σ₁₁, σ₂₂, σ₁₂]ᵀ
//! D = E′/(1 − ν′²) · | 1   ν′  0        |
//!                    | ν′  1   0        |
//!                    | 0   0   (1−ν′)/2 |
//! plane strain: E′ = E/(1 − ν²), ν′ = ν/(1 − ν);   plane stress: E′ = E, ν′ = ν
//! ```
mod orthotropic;

use serde::{Deserialize, Serialize};

pub use orthotropic::Orthotropic;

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
    /// Young's modulus E \[MPa\]. Requirement: E > 0.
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

/// The material of a layer: isotropic (the default of every config) or orthotropic.
///
/// In a config (`[adherend]`): `e`, `nu` (isotropic, `kind` absent or `"isotropic"`), or
/// `kind = "orthotropic"` with `e1_mpa`, `e2_mpa`, `g12_mpa`, `nu12` (and `nu23` in plane
/// strain).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "MaterialToml", into = "MaterialToml")]
pub enum Material {
    /// Isotropic (A.25).
    Isotropic(Elastic),
    /// Orthotropic with axes x₁, x₂ (`orthotropic.rs`).
    Orthotropic(Orthotropic),
}

impl From<Elastic> for Material {
    fn from(e: Elastic) -> Self {
        Self::Isotropic(e)
    }
}

impl From<Orthotropic> for Material {
    fn from(o: Orthotropic) -> Self {
        Self::Orthotropic(o)
    }
}

impl Material {
    /// Checks the constants ([`Elastic::validate`], [`Orthotropic::validate`]).
    pub fn validate(&self) -> Result<(), InputError> {
        match self {
            Self::Isotropic(m) => m.validate(),
            Self::Orthotropic(m) => m.validate(),
        }
    }

    /// Checks what the plane idealization needs (ν₂₃ of an orthotropic material in plane strain).
    pub fn validate_plane(&self, plane: Plane) -> Result<(), InputError> {
        match self {
            Self::Isotropic(_) => Ok(()),
            Self::Orthotropic(m) => m.validate_plane(plane),
        }
    }

    /// The 3×3 matrix D (A.25, or its orthotropic form).
    pub fn d_matrix(&self, plane: Plane) -> [[f64; 3]; 3] {
        match self {
            Self::Isotropic(m) => m.d_matrix(plane),
            Self::Orthotropic(m) => m.d_matrix(plane),
        }
    }

    /// Largest Young's modulus \[MPa\] (E, or max(E₁, E₂)): the scale of the penalty.
    pub fn max_modulus(&self) -> f64 {
        match self {
            Self::Isotropic(m) => m.e,
            Self::Orthotropic(m) => m.e1.max(m.e2),
        }
    }

    /// Young's modulus along x₁ \[MPa\] (E, or E₁): what `calibrate --calibrate modulus` changes.
    pub fn axial_modulus(&self) -> f64 {
        match self {
            Self::Isotropic(m) => m.e,
            Self::Orthotropic(m) => m.e1,
        }
    }

    /// The config field of [`Self::axial_modulus`]: `adherend.e` or `adherend.e1`.
    pub fn axial_modulus_field(&self) -> &'static str {
        match self {
            Self::Isotropic(_) => "adherend.e",
            Self::Orthotropic(_) => "adherend.e1",
        }
    }

    /// The same material with the modulus along x₁ set to `value`: E, or E₁ with E₂ and G₁₂
    /// scaled by the same factor (ν's kept). A choice: the calibration of a laminate finds
    /// how far its flexural stiffness is off the nominal constants, and keeps the nominal
    /// anisotropy E₁/E₂, E₁/G₁₂ (better known than the absolute values; it sets Williams'
    /// correction). Not validated.
    pub fn with_axial_modulus(mut self, value: f64) -> Self {
        match &mut self {
            Self::Isotropic(m) => m.e = value,
            Self::Orthotropic(m) => {
                let factor = value / m.e1;
                m.e1 = value;
                m.e2 *= factor;
                m.g12 *= factor;
            }
        }
        self
    }
}

/// Which material an `[adherend]` table describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum MaterialKind {
    Isotropic,
    Orthotropic,
}

/// The TOML form of [`Material`]: one flat table whose `kind` says which fields belong.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialToml {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    kind: Option<MaterialKind>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    e: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    nu: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    e1_mpa: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    e2_mpa: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    g12_mpa: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    nu12: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    nu23: Option<f64>,
}

impl TryFrom<MaterialToml> for Material {
    type Error = String;

    fn try_from(t: MaterialToml) -> Result<Self, String> {
        let ortho = [
            ("e1_mpa", t.e1_mpa),
            ("e2_mpa", t.e2_mpa),
            ("g12_mpa", t.g12_mpa),
            ("nu12", t.nu12),
            ("nu23", t.nu23),
        ];
        let iso = [("e", t.e), ("nu", t.nu)];
        let given = |fields: &[(&str, Option<f64>)]| -> Vec<String> {
            fields
                .iter()
                .filter(|f| f.1.is_some())
                .map(|f| f.0.to_string())
                .collect()
        };
        let missing = |fields: &[(&str, Option<f64>)]| -> Vec<String> {
            fields
                .iter()
                .filter(|f| f.1.is_none())
                .map(|f| f.0.to_string())
                .collect()
        };
        match t.kind.unwrap_or(MaterialKind::Isotropic) {
            MaterialKind::Isotropic => {
                let (wrong, absent) = (given(&ortho), missing(&iso));
                if !wrong.is_empty() {
                    return Err(format!(
                        "{} belong to kind = \"orthotropic\" (an isotropic material takes e, nu)",
                        wrong.join(", ")
                    ));
                }
                match (t.e, t.nu) {
                    (Some(e), Some(nu)) => Ok(Self::Isotropic(Elastic { e, nu })),
                    _ => Err(format!("missing {} (isotropic: e [MPa], nu)", absent.join(", "))),
                }
            }
            MaterialKind::Orthotropic => {
                let (wrong, absent) = (given(&iso), missing(&ortho[..4]));
                if !wrong.is_empty() {
                    return Err(format!(
                        "{} belong to an isotropic material (kind = \"orthotropic\" takes e1_mpa, e2_mpa, g12_mpa, nu12 and, in plane strain, nu23)",
                        wrong.join(", ")
                    ));
                }
                match (t.e1_mpa, t.e2_mpa, t.g12_mpa, t.nu12) {
                    (Some(e1), Some(e2), Some(g12), Some(nu12)) => Ok(Self::Orthotropic(Orthotropic {
                        e1,
                        e2,
                        g12,
                        nu12,
                        nu23: t.nu23,
                    })),
                    _ => Err(format!(
                        "missing {} (kind = \"orthotropic\": e1_mpa along the arm, e2_mpa through the thickness, g12_mpa, nu12)",
                        absent.join(", ")
                    )),
                }
            }
        }
    }
}

impl From<Material> for MaterialToml {
    fn from(m: Material) -> Self {
        match m {
            // no `kind`: an isotropic table reads as before
            Material::Isotropic(Elastic { e, nu }) => Self {
                e: Some(e),
                nu: Some(nu),
                ..Self::default()
            },
            Material::Orthotropic(o) => Self {
                kind: Some(MaterialKind::Orthotropic),
                e1_mpa: Some(o.e1),
                e2_mpa: Some(o.e2),
                g12_mpa: Some(o.g12),
                nu12: Some(o.nu12),
                nu23: o.nu23,
                ..Self::default()
            },
        }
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
    fn an_adherend_table_reads_either_kind_and_names_what_does_not_belong() {
        let read = |t: &str| toml::from_str::<Material>(t).map_err(|e| e.to_string());
        assert_eq!(
            read("e = 3000.0\nnu = 0.3").unwrap(),
            Material::Isotropic(Elastic { e: 3000.0, nu: 0.3 })
        );
        assert_eq!(
            read("kind = \"isotropic\"\ne = 3000.0\nnu = 0.3").unwrap(),
            Material::Isotropic(Elastic { e: 3000.0, nu: 0.3 })
        );
        let o =
            read("kind = \"orthotropic\"\ne1_mpa = 19300.0\ne2_mpa = 6110.0\ng12_mpa = 2288.0\nnu12 = 0.3").unwrap();
        assert_eq!(
            o,
            Material::Orthotropic(Orthotropic::new(19300.0, 6110.0, 2288.0, 0.3).unwrap())
        );
        for (text, says) in [
            (
                "kind = \"orthotropic\"\ne1_mpa = 1.0\ne2_mpa = 1.0\nnu12 = 0.3",
                "missing g12_mpa",
            ),
            (
                "kind = \"orthotropic\"\ne = 1.0\ne1_mpa = 1.0\ne2_mpa = 1.0\ng12_mpa = 1.0\nnu12 = 0.3",
                "e belong to an isotropic",
            ),
            ("e = 1.0\nnu = 0.3\ng12_mpa = 1.0", "g12_mpa belong to kind"),
            ("e = 1.0", "missing nu"),
            ("kind = \"anisotropic\"\ne = 1.0\nnu = 0.3", "unknown variant"),
            ("e = 1.0\nnu = 0.3\nE = 2.0", "unknown field"),
        ] {
            let e = read(text).unwrap_err();
            assert!(e.contains(says), "{text}: {e}");
        }
        // the TOML written back reads as the same material, an isotropic one without `kind`
        for m in [Material::Isotropic(Elastic { e: 3000.0, nu: 0.3 }), o] {
            let text = toml::to_string(&m).unwrap();
            assert_eq!(read(&text).unwrap(), m, "{text}");
        }
        assert!(!toml::to_string(&Material::Isotropic(Elastic { e: 1.0, nu: 0.3 }))
            .unwrap()
            .contains("kind"));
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
