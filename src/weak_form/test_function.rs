//! The MLPG test function W^I of one particle (see the module doc of `weak_form`).

/// W = (1 − s₁²)²(1 − s₂²)², s = (x − centre)/half, on the unclipped subdomain rectangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TestFunction {
    /// Centre x_I \[mm\].
    pub centre: [f64; 2],
    /// Half-widths of the subdomain \[mm\].
    pub half: [f64; 2],
}

impl TestFunction {
    /// (W, W,₁, W,₂) at `x`; zero outside the rectangle.
    #[inline]
    pub fn eval(&self, x: [f64; 2]) -> (f64, f64, f64) {
        let s = [
            (x[0] - self.centre[0]) / self.half[0],
            (x[1] - self.centre[1]) / self.half[1],
        ];
        if s[0].abs() >= 1.0 || s[1].abs() >= 1.0 {
            return (0.0, 0.0, 0.0);
        }
        let m = [1.0 - s[0] * s[0], 1.0 - s[1] * s[1]];
        let f = [m[0] * m[0], m[1] * m[1]];
        let df = [-4.0 * s[0] * m[0] / self.half[0], -4.0 * s[1] * m[1] / self.half[1]];
        (f[0] * f[1], df[0] * f[1], f[0] * df[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vanishes_on_the_edge_and_gradient_matches_finite_differences() {
        let t = TestFunction {
            centre: [1.0, 2.0],
            half: [0.5, 0.2],
        };
        assert_eq!(t.eval([1.5, 2.1]).0, 0.0);
        assert!(t.eval([1.2, 1.8]).0.abs() < 1e-25);
        assert!((t.eval([1.0, 2.0]).0 - 1.0).abs() < 1e-15);
        let h = 1e-7;
        for x in [[1.1, 2.05], [0.7, 1.9], [1.3, 2.15]] {
            let (_, wx, wy) = t.eval(x);
            let fx = (t.eval([x[0] + h, x[1]]).0 - t.eval([x[0] - h, x[1]]).0) / (2.0 * h);
            let fy = (t.eval([x[0], x[1] + h]).0 - t.eval([x[0], x[1] - h]).0) / (2.0 * h);
            assert!((wx - fx).abs() < 1e-6 && (wy - fy).abs() < 1e-6, "{x:?}");
        }
    }
}
