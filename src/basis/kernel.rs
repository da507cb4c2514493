//! The weight function W(ξ, x) of the SSPH moment system (Eq. A.3): a truncated Gaussian,
//! as in the paper (§4.1), on a rectangular (tensor-product) support.
//!
//! ```text
//! w(s) = (exp(−s²/c²) − exp(−1/c²)) / (1 − exp(−1/c²))   for 0 ≤ s < 1,   0 otherwise
//! W_J(x) = w(|x₁ − x_J1| / R_J1) · w(|x₂ − x_J2| / R_J2)
//! ```
//! c (the shape parameter) is relative to the support radius; the shift makes W vanish
//! continuously at the edge of the support.
use serde::{Deserialize, Serialize};

use crate::error::InputError;

/// Truncated Gaussian weight with relative width `shape`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Kernel {
    /// Gaussian width c relative to the support radius. Requirement: 0.1 ≤ c ≤ 2.
    pub shape: f64,
}

impl Kernel {
    /// A validated kernel.
    pub fn new(shape: f64) -> Result<Self, InputError> {
        InputError::require((0.1..=2.0).contains(&shape), "kernel shape", "0.1 ≤ c ≤ 2", shape)?;
        Ok(Self { shape })
    }

    /// w(s) for s = |distance| / radius ≥ 0.
    #[inline]
    pub fn weight_1d(&self, s: f64) -> f64 {
        if s >= 1.0 {
            return 0.0;
        }
        let c2 = self.shape * self.shape;
        let floor = (-1.0 / c2).exp();
        ((-s * s / c2).exp() - floor) / (1.0 - floor)
    }

    /// Tensor-product weight of a particle at offset `d` with support half-widths `r`.
    #[inline]
    pub fn weight(&self, d: [f64; 2], r: [f64; 2]) -> f64 {
        let wx = self.weight_1d(d[0].abs() / r[0]);
        if wx == 0.0 {
            return 0.0;
        }
        wx * self.weight_1d(d[1].abs() / r[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_shape() {
        assert!(Kernel::new(0.0).is_err());
        assert!(Kernel::new(3.0).is_err());
    }

    #[test]
    fn is_one_at_centre_zero_at_edge_and_decreasing() {
        let k = Kernel::new(0.5).unwrap();
        assert!((k.weight_1d(0.0) - 1.0).abs() < 1e-15);
        assert_eq!(k.weight_1d(1.0), 0.0);
        assert!(k.weight_1d(1.0 - 1e-9) < 1e-8);
        let mut prev = 1.0;
        for i in 1..100 {
            let w = k.weight_1d(i as f64 / 100.0);
            assert!(w < prev && w > 0.0);
            prev = w;
        }
        assert_eq!(k.weight([0.5, 2.0], [1.0, 1.0]), 0.0);
    }
}
