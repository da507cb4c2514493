//! Mixed-mode failure locus (Fig. 16): the linear energy criterion written against Ψ.
//!
//! ```text
//! A.14:        G_I/G_Ic + G_II/G_IIc = 1
//! Eq. 6.1:     G_total = G_I + G_II = [(1 − α)/G_Ic + α/G_IIc]^{-1},
//!              α = tan²Ψ / (1 + tan²Ψ) = sin²Ψ = G_II/G_total
//! deviation:   (G_total,measured − G_total,6.1(Ψ)) / G_total,6.1(Ψ)
//! ```
use super::ReductionError;

/// The critical energies of the locus.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Locus {
    /// G_Ic \[N/mm\]. Requirement: > 0.
    pub g_ic: f64,
    /// G_IIc \[N/mm\]. Requirement: > 0.
    pub g_iic: f64,
}

impl Locus {
    /// A validated locus.
    ///
    /// # Errors
    /// [`ReductionError::Requirement`] when a value is not finite and positive.
    pub fn new(g_ic: f64, g_iic: f64) -> Result<Self, ReductionError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !ok(g_ic) {
            return Err(ReductionError::Requirement("locus G_Ic > 0"));
        }
        if !ok(g_iic) {
            return Err(ReductionError::Requirement("locus G_IIc > 0"));
        }
        Ok(Self { g_ic, g_iic })
    }

    /// G_total at mixity Ψ \[degrees\] \[N/mm\].
    ///
    /// # References
    /// Eq. 6.1 (Tsai et al. 2014), from A.14.
    pub fn g_total(&self, psi_deg: f64) -> f64 {
        // α = tan²Ψ/(1 + tan²Ψ) = sin²Ψ, written so that Ψ = 90° is exact.
        let alpha = psi_deg.to_radians().sin().powi(2);
        1.0 / ((1.0 - alpha) / self.g_ic + alpha / self.g_iic)
    }

    /// Relative deviation of a measured G_total at Ψ from Eq. 6.1.
    pub fn deviation(&self, psi_deg: f64, g_total: f64) -> f64 {
        let g = self.g_total(psi_deg);
        (g_total - g) / g
    }

    /// Writes `n` points (Ψ, G_total) of Eq. 6.1 for Ψ from 0° to 90° into `out`
    /// (overwritten). Requirement: n ≥ 2 (fewer gives the end points only).
    pub fn curve_into(&self, out: &mut Vec<(f64, f64)>, n: usize) {
        out.clear();
        let n = n.max(2);
        for k in 0..n {
            let psi = 90.0 * k as f64 / (n - 1) as f64;
            out.push((psi, self.g_total(psi)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduction::cbt::mixity_deg;

    #[test]
    fn nonpositive_energies_are_refused() {
        assert!(matches!(
            Locus::new(0.0, 1.0),
            Err(ReductionError::Requirement("locus G_Ic > 0"))
        ));
        assert!(matches!(
            Locus::new(1.0, f64::NAN),
            Err(ReductionError::Requirement("locus G_IIc > 0"))
        ));
    }

    #[test]
    fn end_points_are_the_pure_modes() {
        let l = Locus::new(0.4663, 1.897).unwrap();
        assert!((l.g_total(0.0) - 0.4663).abs() < 1e-15);
        assert!((l.g_total(90.0) - 1.897).abs() < 1e-12);
    }

    #[test]
    fn eq_6_1_is_the_linear_criterion_a14() {
        // Points on A.14: G_I = G_Ic (1 − t), G_II = G_IIc t; their Ψ (Eq. 3.4) and sum
        // must lie on Eq. 6.1 with the tan² form of α.
        let l = Locus::new(0.4663, 1.897).unwrap();
        for k in 1..10 {
            let t = k as f64 / 10.0;
            let (gi, gii) = (l.g_ic * (1.0 - t), l.g_iic * t);
            let psi = mixity_deg(gi, gii);
            let tan2 = psi.to_radians().tan().powi(2);
            let alpha = tan2 / (1.0 + tan2);
            let eq61 = 1.0 / ((1.0 - alpha) / l.g_ic + alpha / l.g_iic);
            assert!((eq61 / (gi + gii) - 1.0).abs() < 1e-12);
            assert!(l.deviation(psi, gi + gii).abs() < 1e-12);
        }
        assert!((l.deviation(0.0, 0.5) - (0.5 / 0.4663 - 1.0)).abs() < 1e-14);
        let mut c = vec![(9.0, 9.0)];
        l.curve_into(&mut c, 91);
        assert_eq!(c.len(), 91);
        assert_eq!(c[45].0, 45.0);
    }
}
