//! Central composite designs in coded variables and their map to natural (τ_cr, K₀).
use serde::{Deserialize, Serialize};

use crate::error::InputError;

/// Variant of the central composite design.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum CcdKind {
    /// Circumscribed, rotatable: factorial points at ±1 (the range ends), axial at ±√2.
    #[default]
    Rotatable,
    /// Face-centred: axial points at ±1 (not rotatable).
    FaceCentred,
    /// Inscribed, rotatable: axial points at ±1 (the range ends), factorial at ±1/√2.
    Inscribed,
}

impl CcdKind {
    /// The axial distance α in coded units where the factorial points sit at ±1.
    pub fn alpha(self) -> f64 {
        match self {
            CcdKind::Rotatable | CcdKind::Inscribed => std::f64::consts::SQRT_2,
            CcdKind::FaceCentred => 1.0,
        }
    }
}

/// The coded points: 4 factorial, 4 axial, `centre` replicates of the centre. The inscribed
/// variant is the rotatable design scaled by 1/α, so all its points lie within ±1.
pub fn ccd_points(kind: CcdKind, centre: usize) -> Vec<[f64; 2]> {
    let a = kind.alpha();
    let mut pts = vec![
        [-1.0, -1.0],
        [1.0, -1.0],
        [-1.0, 1.0],
        [1.0, 1.0],
        [-a, 0.0],
        [a, 0.0],
        [0.0, -a],
        [0.0, a],
    ];
    pts.extend(std::iter::repeat_n([0.0, 0.0], centre.max(1)));
    if kind == CcdKind::Inscribed {
        for p in &mut pts {
            *p = [p[0] / a, p[1] / a];
        }
    }
    pts
}

/// The design region: natural ranges of τ_cr [MPa] and K₀ [N/mm³] mapped to coded ±1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// τ_cr range [MPa].
    pub tau: [f64; 2],
    /// K₀ range [N/mm³].
    pub k0: [f64; 2],
}

impl Region {
    /// Whether the natural point `p` = (τ_cr, K₀) lies in the ranges (ends included).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        (self.tau[0]..=self.tau[1]).contains(&p[0]) && (self.k0[0]..=self.k0[1]).contains(&p[1])
    }

    /// A validated region: 0 < lo < hi for both.
    pub fn new(tau: [f64; 2], k0: [f64; 2]) -> Result<Self, InputError> {
        for (name, r) in [("tau range", tau), ("k0 range", k0)] {
            InputError::require(
                r[0].is_finite() && r[1].is_finite() && r[0] > 0.0 && r[1] > r[0],
                name,
                "0 < low < high",
                format!("{r:?}"),
            )?;
        }
        Ok(Self { tau, k0 })
    }

    /// Natural (τ_cr, K₀) of a coded point.
    pub fn natural(&self, x: [f64; 2]) -> [f64; 2] {
        let map = |r: [f64; 2], c: f64| 0.5 * (r[0] + r[1]) + 0.5 * (r[1] - r[0]) * c;
        [map(self.tau, x[0]), map(self.k0, x[1])]
    }

    /// Coded point of natural (τ_cr, K₀).
    pub fn coded(&self, p: [f64; 2]) -> [f64; 2] {
        let inv = |r: [f64; 2], v: f64| (v - 0.5 * (r[0] + r[1])) / (0.5 * (r[1] - r[0]));
        [inv(self.tau, p[0]), inv(self.k0, p[1])]
    }

    /// The region recentred on coded `x` and scaled by `factor`.
    pub fn recentred(&self, x: [f64; 2], factor: f64) -> Self {
        let c = self.natural(x);
        let half = [
            0.5 * (self.tau[1] - self.tau[0]) * factor,
            0.5 * (self.k0[1] - self.k0[0]) * factor,
        ];
        Self {
            tau: [c[0] - half[0], c[0] + half[0]],
            k0: [c[1] - half[1], c[1] + half[1]],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_empty_and_negative_ranges() {
        assert!(Region::new([5.0, 5.0], [1.0, 2.0]).is_err());
        assert!(Region::new([-1.0, 5.0], [1.0, 2.0]).is_err());
        assert!(Region::new([1.0, 5.0], [f64::NAN, 2.0]).is_err());
    }

    #[test]
    fn rotatable_design_has_equal_variance_radius() {
        // Rotatable: axial distance α = (n_factorial)^(1/4) = √2 for two factors, so the
        // factorial and axial points lie on one circle.
        let pts = ccd_points(CcdKind::Rotatable, 3);
        assert_eq!(pts.len(), 11);
        for p in &pts[..8] {
            assert!(((p[0] * p[0] + p[1] * p[1]).sqrt() - std::f64::consts::SQRT_2).abs() < 1e-15);
        }
        let face = ccd_points(CcdKind::FaceCentred, 1);
        assert!(face.iter().all(|p| p[0].abs() <= 1.0 && p[1].abs() <= 1.0));
        let ins = ccd_points(CcdKind::Inscribed, 1);
        assert!(ins.iter().all(|p| (p[0] * p[0] + p[1] * p[1]).sqrt() <= 1.0 + 1e-15));
    }

    #[test]
    fn coded_natural_round_trip() {
        let r = Region::new([8.0, 16.0], [1000.0, 5000.0]).unwrap();
        assert_eq!(r.natural([0.0, 0.0]), [12.0, 3000.0]);
        assert_eq!(r.natural([1.0, -1.0]), [16.0, 1000.0]);
        let p = r.coded([10.0, 4000.0]);
        assert!((p[0] + 0.5).abs() < 1e-15 && (p[1] - 0.5).abs() < 1e-15);
    }
}
