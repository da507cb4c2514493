//! Corrected beam theory (CBT) for the DCB specimen: load partition, energy release rates
//! and mode mixity at one record.
//!
//! ```text
//! partition (Eq. 3.1):  F_I  = (F₁ + F₂)/2,   F_II = (F₁ − F₂)/2
//! mode I   (Eq. 3.2):  G_I  = F_I² (a + Δ)² / (B E I),      I = B h³/12
//! mode II  (Eq. 3.3):  G_II = 9 F_II² (a + 0.42 Δ)² / (E B² h³)
//! mixity   (Eq. 3.4):  Ψ    = atan √(G_II / G_I)
//!
//! compliance of the opening (beam theory, each arm a cantilever of length a + Δ):
//!   δ = δ₁ + δ₂ = 2 F_I (a + Δ)³ / (3 E I)   ⇒   C = δ/F_I = 2 (a + Δ)³ / (3 E I)
//!   C^{1/3} = k (a + Δ),   k = (2 / (3 E I))^{1/3}
//!   G_I = F_I²/(2B) · dC/da = F_I² (a + Δ)² / (B E I)           (= Eq. 3.2)
//! compliance form of the same CBT (ISO 25217; uses the measured δ instead of E):
//!   G_I = 3 F_I δ / (2 B (a + Δ))
//! ```
//!
//! F₁ is the top-arm load (positive upward), F₂ the bottom-arm load (positive downward),
//! δ₁ and δ₂ the matching load-line displacements (DESIGN.md). The mode II loads move both
//! arms the same way, so they do not change δ₁ + δ₂: the opening is the mode I
//! displacement, and C = (δ₁ + δ₂)/F_I in mixed mode too.
use serde::{Deserialize, Serialize};

use super::ReductionError;

/// How G_I is computed from a record.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum GiMethod {
    /// Eq. 3.2 with the given modulus: G_I = F_I² (a + Δ)² / (B E I), the paper's literal
    /// formula. It trusts E: where the measured C^{1/3} slope departs from beam theory (a long
    /// process zone near the clamp, as in the Pirondi specimen) it is off by the slope's
    /// error squared and more (+9 % on the Pirondi reference).
    Modulus,
    /// Compliance form of CBT (ISO 25217, ref. \[21\]): G_I = 3 F_I δ / (2 B (a + Δ)), with the
    /// measured opening; needs no modulus. Equal to Eq. 3.2 when C = 2(a + Δ)³/(3EI) holds
    /// exactly, and within 3 % of the true G_c on both independent references. Default.
    #[default]
    Compliance,
}

/// Beam data of a DCB specimen for the reduction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Beam {
    /// Specimen width B \[mm\]. Requirement: B > 0.
    pub width: f64,
    /// Thickness of one arm h \[mm\]. Requirement: h > 0.
    pub arm_thickness: f64,
    /// Modulus used in Eqs. 3.2–3.3 \[MPa\]: E, or E′ = E/(1−ν²) for plane strain.
    /// Requirement: E > 0.
    pub modulus: f64,
}

impl Beam {
    /// A validated beam.
    ///
    /// # Errors
    /// [`ReductionError::Requirement`] when a value is not finite and positive.
    pub fn new(width: f64, arm_thickness: f64, modulus: f64) -> Result<Self, ReductionError> {
        let beam = Self {
            width,
            arm_thickness,
            modulus,
        };
        beam.validate()?;
        Ok(beam)
    }

    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`ReductionError::Requirement`] naming the first violated requirement.
    pub fn validate(&self) -> Result<(), ReductionError> {
        let req = ReductionError::require;
        req(self.width.is_finite() && self.width > 0.0, "width_mm > 0")?;
        req(
            self.arm_thickness.is_finite() && self.arm_thickness > 0.0,
            "arm_thickness_mm > 0",
        )?;
        req(self.modulus.is_finite() && self.modulus > 0.0, "modulus_mpa > 0")
    }

    /// Second moment of area of one arm, I = B h³/12 \[mm⁴\].
    pub fn inertia(&self) -> f64 {
        self.width * self.arm_thickness.powi(3) / 12.0
    }

    /// Beam-theory opening compliance C = 2 (a + Δ)³ / (3 E I) \[mm/N\].
    pub fn compliance(&self, a: f64, delta: f64) -> f64 {
        2.0 * (a + delta).powi(3) / (3.0 * self.modulus * self.inertia())
    }

    /// Slope k = (2/(3 E I))^{1/3} of C^{1/3} against a predicted by beam theory [N^{-1/3}].
    pub fn cube_root_slope(&self) -> f64 {
        (2.0 / (3.0 * self.modulus * self.inertia())).cbrt()
    }

    /// Modulus that makes beam theory match a measured slope k of C^{1/3} against a:
    /// E_app = 2 / (3 k³ I) \[MPa\]. A diagnostic: far from the given modulus, the records
    /// are not beam-like.
    pub fn apparent_modulus(&self, slope: f64) -> f64 {
        2.0 / (3.0 * slope.powi(3) * self.inertia())
    }

    /// Mode I energy release rate \[N/mm\].
    ///
    /// * `f_i` — mode I load F_I \[N\]; `opening` — δ₁ + δ₂ \[mm\] (used by
    ///   [`GiMethod::Compliance`] only); `a` — crack length from the load line \[mm\];
    ///   `delta` — crack-length correction Δ \[mm\]; a + Δ > 0.
    ///
    /// # References
    /// Eq. 3.2 (Tsai et al. 2014, after Blackman et al. \[21\]).
    pub fn g_i(&self, method: GiMethod, f_i: f64, opening: f64, a: f64, delta: f64) -> f64 {
        match method {
            GiMethod::Modulus => f_i * f_i * (a + delta).powi(2) / (self.width * self.modulus * self.inertia()),
            GiMethod::Compliance => 3.0 * f_i * opening / (2.0 * self.width * (a + delta)),
        }
    }

    /// Mode II energy release rate G_II = 9 F_II² (a + 0.42 Δ)² / (E B² h³) \[N/mm\].
    ///
    /// # References
    /// Eq. 3.3 (Tsai et al. 2014, after \[22\]).
    pub fn g_ii(&self, f_ii: f64, a: f64, delta: f64) -> f64 {
        9.0 * f_ii * f_ii * (a + 0.42 * delta).powi(2)
            / (self.modulus * self.width * self.width * self.arm_thickness.powi(3))
    }
}

/// Mode partition of the arm loads: returns (F_I, F_II) = ((F₁+F₂)/2, (F₁−F₂)/2) \[N\].
///
/// # References
/// Eq. 3.1.
pub fn partition(f1: f64, f2: f64) -> (f64, f64) {
    (0.5 * (f1 + f2), 0.5 * (f1 - f2))
}

/// Mode mixity Ψ = atan √(G_II/G_I) \[degrees\], in [0°, 90°]; 0 when both are zero.
///
/// Written as atan2(√G_II, √G_I) so that pure mode II (G_I = 0) gives 90° exactly.
///
/// # References
/// Eq. 3.4.
pub fn mixity_deg(g_i: f64, g_ii: f64) -> f64 {
    g_ii.max(0.0).sqrt().atan2(g_i.max(0.0).sqrt()).to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beam_rejects_nonpositive_or_nan() {
        assert!(matches!(
            Beam::new(0.0, 1.0, 1.0),
            Err(ReductionError::Requirement("width_mm > 0"))
        ));
        assert!(matches!(
            Beam::new(1.0, -1.0, 1.0),
            Err(ReductionError::Requirement("arm_thickness_mm > 0"))
        ));
        assert!(matches!(
            Beam::new(1.0, 1.0, f64::NAN),
            Err(ReductionError::Requirement("modulus_mpa > 0"))
        ));
    }

    #[test]
    fn partition_is_exact() {
        assert_eq!(partition(900.0, -100.0), (400.0, 500.0));
        assert_eq!(partition(3.0, 3.0), (3.0, 0.0));
        assert_eq!(partition(2.5, -2.5), (0.0, 2.5));
    }

    #[test]
    fn mixity_limits_and_45_degrees() {
        assert_eq!(mixity_deg(1.0, 0.0), 0.0);
        assert_eq!(mixity_deg(0.0, 1.0), 90.0);
        assert_eq!(mixity_deg(0.0, 0.0), 0.0);
        assert!((mixity_deg(0.3, 0.3) - 45.0).abs() < 1e-12);
        assert!((mixity_deg(1.0, 3.0) - 60.0).abs() < 1e-12);
    }

    #[test]
    fn eq_3_2_is_the_energy_release_rate_of_the_cbt_compliance() {
        // G = F²/(2B) dC/da, with dC/da from central differences of C = 2(a+Δ)³/(3EI).
        let beam = Beam::new(25.4, 12.7, 76_000.0).unwrap();
        let (a, d, f) = (80.0, 12.0, 700.0);
        let h = 1e-4;
        let dcda = (beam.compliance(a + h, d) - beam.compliance(a - h, d)) / (2.0 * h);
        let g_fd = f * f / (2.0 * beam.width) * dcda;
        let g = beam.g_i(GiMethod::Modulus, f, 0.0, a, d);
        assert!((g - g_fd).abs() <= 1e-9 * g, "{g} {g_fd}");
        // The compliance form agrees when δ = C F.
        let g_c = beam.g_i(GiMethod::Compliance, f, beam.compliance(a, d) * f, a, d);
        assert!((g - g_c).abs() <= 1e-12 * g);
        assert!((beam.compliance(a, d).cbrt() - beam.cube_root_slope() * (a + d)).abs() < 1e-15);
        let k = beam.cube_root_slope();
        assert!((beam.apparent_modulus(k) / beam.modulus - 1.0).abs() < 1e-12);
    }

    #[test]
    fn eq_3_3_matches_beam_theory_without_correction() {
        // Two arms carry F_II each (I each), the bonded part 2 F_II on 8 I:
        // G_II = (M²/(EI) − (2M)²/(2·8EI)) / B = 3 M²/(4 B E I), M = F_II a.
        let beam = Beam::new(20.0, 5.0, 1000.0).unwrap();
        let (f, a) = (10.0, 50.0);
        let m = f * a;
        let expected = 3.0 * m * m / (4.0 * beam.width * beam.modulus * beam.inertia());
        assert!((beam.g_ii(f, a, 0.0) - expected).abs() <= 1e-13 * expected);
    }
}
