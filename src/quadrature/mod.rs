//! Gauss–Legendre quadrature on segments and rectangles.
//!
//! ```text
//! ∫₋₁¹ f(ξ) dξ ≈ Σᵢ wᵢ f(ξᵢ),  ξᵢ the roots of the Legendre polynomial P_n,
//! wᵢ = 2 / ((1 − ξᵢ²) P_n′(ξᵢ)²);  exact for polynomials of degree ≤ 2n − 1.
//! rectangle [a₁,b₁]×[a₂,b₂]: tensor product of two n-point rules (exact to degree 2n − 1 in each variable)
//! ```
//! The paper integrates Ω with 9 × 9 points and Γ with 9 (§4.1).
use crate::error::InputError;

/// An n-point Gauss–Legendre rule on [−1, 1].
#[derive(Clone, Debug, PartialEq)]
pub struct GaussRule {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

impl GaussRule {
    /// Largest supported number of points.
    pub const MAX_POINTS: usize = 32;

    /// The n-point rule, nodes found by Newton iteration on P_n from Chebyshev guesses.
    /// Requirement: 1 ≤ n ≤ 32.
    pub fn new(n: usize) -> Result<Self, InputError> {
        InputError::require(
            (1..=Self::MAX_POINTS).contains(&n),
            "quadrature points",
            "1 ≤ n ≤ 32",
            n,
        )?;
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        for i in 0..n.div_ceil(2) {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            for _ in 0..100 {
                let (p, d) = legendre(n, x);
                let dx = p / d;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let dp = legendre(n, x).1;
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            nodes[i] = -x;
            nodes[n - 1 - i] = x;
            weights[i] = w;
            weights[n - 1 - i] = w;
        }
        if n % 2 == 1 {
            nodes[n / 2] = 0.0;
        }
        Ok(Self { nodes, weights })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the rule has no points (never true for a constructed rule).
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Points and weights mapped to [a, b]: (x, w) pairs.
    pub fn on_interval(&self, a: f64, b: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        self.nodes
            .iter()
            .zip(&self.weights)
            .map(move |(x, w)| (mid + half * x, half * w))
    }

    /// Points and weights of the tensor rule on the rectangle \[x0,x1\]×\[y0,y1\].
    pub fn on_rectangle(&self, x: [f64; 2], y: [f64; 2]) -> impl Iterator<Item = ([f64; 2], f64)> + '_ {
        self.on_interval(x[0], x[1])
            .flat_map(move |(px, wx)| self.on_interval(y[0], y[1]).map(move |(py, wy)| ([px, py], wx * wy)))
    }
}

/// (P_n(x), P_n′(x)) by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
        p0 = p1;
        p1 = p2;
    }
    (p1, n as f64 * (x * p1 - p0) / (x * x - 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_out_of_range_orders() {
        assert!(GaussRule::new(0).is_err());
        assert!(GaussRule::new(33).is_err());
    }

    /// ∫ₐᵇ x^k dx exactly, for comparison.
    fn monomial_integral(k: i32, a: f64, b: f64) -> f64 {
        (b.powi(k + 1) - a.powi(k + 1)) / (k + 1) as f64
    }

    #[test]
    fn exact_up_to_degree_2n_minus_1_and_not_beyond() {
        for n in 1..=20 {
            let rule = GaussRule::new(n).unwrap();
            let (a, b) = (-0.3, 1.7);
            for k in 0..=(2 * n as i32 - 1) {
                let q: f64 = rule.on_interval(a, b).map(|(x, w)| w * x.powi(k)).sum();
                let exact = monomial_integral(k, a, b);
                assert!(
                    (q - exact).abs() <= 1e-13 * exact.abs().max(1.0) * (k as f64 + 1.0),
                    "n={n} k={k}: {q} vs {exact}"
                );
            }
            // degree 2n is not integrated exactly (the rule is sharp)
            let k = 2 * n as i32;
            let q: f64 = rule.on_interval(-1.0, 1.0).map(|(x, w)| w * x.powi(k)).sum();
            assert!((q - monomial_integral(k, -1.0, 1.0)).abs() > 1e-12, "n={n}");
        }
    }

    #[test]
    fn rectangle_rule_is_exact_for_tensor_polynomials() {
        let rule = GaussRule::new(4).unwrap();
        let q: f64 = rule
            .on_rectangle([0.0, 2.0], [1.0, 3.0])
            .map(|(p, w)| w * p[0].powi(7) * p[1].powi(6))
            .sum();
        let exact = monomial_integral(7, 0.0, 2.0) * monomial_integral(6, 1.0, 3.0);
        assert!((q - exact).abs() < 1e-12 * exact);
    }
}
