//! Closed-form displacement fields with their first and second derivatives.
use crate::geometry::Body;
use crate::material::Plane;

/// A displacement field known in closed form, with derivatives.
pub trait ExactField: Send + Sync {
    /// u(x) \[mm\].
    fn displacement(&self, x: [f64; 2]) -> [f64; 2];
    /// ∂u_i/∂x_j.
    fn gradient(&self, x: [f64; 2]) -> [[f64; 2]; 2];
    /// ∂²u_i/∂x_j∂x_k.
    fn hessian(&self, x: [f64; 2]) -> [[[f64; 2]; 2]; 2];

    /// Strain (ε₁₁, ε₂₂, γ₁₂).
    fn strain(&self, x: [f64; 2]) -> [f64; 3] {
        let g = self.gradient(x);
        [g[0][0], g[1][1], g[0][1] + g[1][0]]
    }

    /// Stress σ = D ε with the material of the layer of `body` at x.
    fn stress(&self, body: &Body, plane: Plane, x: [f64; 2]) -> [f64; 3] {
        let d = body.layers()[body.layer_at(x[1])].material.d_matrix(plane);
        crate::material::stress(&d, self.strain(x))
    }

    /// Body force b = −div σ (A.18) for the layer at x (the field must be smooth there).
    fn body_force(&self, body: &Body, plane: Plane, x: [f64; 2]) -> [f64; 2] {
        let d = body.layers()[body.layer_at(x[1])].material.d_matrix(plane);
        let h = self.hessian(x);
        // ∂ε/∂x_k in Voigt form, for k = 1, 2.
        let deps = |k: usize| [h[0][0][k], h[1][1][k], h[0][1][k] + h[1][0][k]];
        let (e1, e2) = (deps(0), deps(1));
        let ds1 = crate::material::stress(&d, e1);
        let ds2 = crate::material::stress(&d, e2);
        // div σ: (σ₁₁,₁ + σ₁₂,₂, σ₁₂,₁ + σ₂₂,₂)
        [-(ds1[0] + ds2[2]), -(ds1[2] + ds2[1])]
    }
}

/// The manufactured field of §4.1, Eq. 4.1, on the beam of length L and depth H.
///
/// ```text
/// u₁ = −0.01 (x₂ − H/2) [3x₁(2L − x₁) + x₂(x₂ − H)] e^{x₁/10L}
/// u₂ = 0.005 [x₁²(3L − x₁) + (L − x₁)(x₂ − H/2)² + H² x₁] e^{x₁/10L}
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MmsBeamField {
    /// Length L \[mm\].
    pub l: f64,
    /// Depth H \[mm\].
    pub h: f64,
}

impl ExactField for MmsBeamField {
    fn displacement(&self, x: [f64; 2]) -> [f64; 2] {
        let (l, h) = (self.l, self.h);
        let (x1, x2) = (x[0], x[1]);
        let e = (x1 / (10.0 * l)).exp();
        let y = x2 - 0.5 * h;
        let g = 3.0 * x1 * (2.0 * l - x1) + x2 * (x2 - h);
        let f = x1 * x1 * (3.0 * l - x1) + (l - x1) * y * y + h * h * x1;
        [-0.01 * y * g * e, 0.005 * f * e]
    }

    fn gradient(&self, x: [f64; 2]) -> [[f64; 2]; 2] {
        let (l, h) = (self.l, self.h);
        let (x1, x2) = (x[0], x[1]);
        let e = (x1 / (10.0 * l)).exp();
        let e1 = e / (10.0 * l);
        let y = x2 - 0.5 * h;
        let g = 3.0 * x1 * (2.0 * l - x1) + x2 * (x2 - h);
        let (g_1, g_2) = (6.0 * l - 6.0 * x1, 2.0 * y);
        let f = x1 * x1 * (3.0 * l - x1) + (l - x1) * y * y + h * h * x1;
        let (f_1, f_2) = (6.0 * l * x1 - 3.0 * x1 * x1 - y * y + h * h, 2.0 * (l - x1) * y);
        [
            [-0.01 * y * (g_1 * e + g * e1), -0.01 * e * (g + y * g_2)],
            [0.005 * (f_1 * e + f * e1), 0.005 * f_2 * e],
        ]
    }

    fn hessian(&self, x: [f64; 2]) -> [[[f64; 2]; 2]; 2] {
        let (l, h) = (self.l, self.h);
        let (x1, x2) = (x[0], x[1]);
        let e = (x1 / (10.0 * l)).exp();
        let e1 = e / (10.0 * l);
        let e2 = e1 / (10.0 * l);
        let y = x2 - 0.5 * h;
        let g = 3.0 * x1 * (2.0 * l - x1) + x2 * (x2 - h);
        let (g_1, g_2, g_11, g_22) = (6.0 * l - 6.0 * x1, 2.0 * y, -6.0, 2.0);
        let f = x1 * x1 * (3.0 * l - x1) + (l - x1) * y * y + h * h * x1;
        let (f_1, f_2) = (6.0 * l * x1 - 3.0 * x1 * x1 - y * y + h * h, 2.0 * (l - x1) * y);
        let (f_11, f_22, f_12) = (6.0 * l - 6.0 * x1, 2.0 * (l - x1), -2.0 * y);
        let u1_11 = -0.01 * y * (g_11 * e + 2.0 * g_1 * e1 + g * e2);
        let u1_12 = -0.01 * (g_1 * e + (g + y * g_2) * e1);
        let u1_22 = -0.01 * e * (2.0 * g_2 + y * g_22);
        let u2_11 = 0.005 * (f_11 * e + 2.0 * f_1 * e1 + f * e2);
        let u2_12 = 0.005 * (f_12 * e + f_2 * e1);
        let u2_22 = 0.005 * f_22 * e;
        [[[u1_11, u1_12], [u1_12, u1_22]], [[u2_11, u2_12], [u2_12, u2_22]]]
    }
}

/// A complete quadratic displacement field (all 12 coefficients nonzero): the patch test.
///
/// ```text
/// u_i = a_i0 + a_i1 x₁ + a_i2 x₂ + a_i3 x₁² + a_i4 x₂² + a_i5 x₁x₂
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadraticField {
    /// Coefficients per component.
    pub a: [[f64; 6]; 2],
}

impl Default for QuadraticField {
    fn default() -> Self {
        Self {
            a: [
                [0.01, 0.02, -0.03, 0.004, -0.05, 0.006],
                [-0.02, 0.015, 0.01, -0.003, 0.02, 0.008],
            ],
        }
    }
}

impl ExactField for QuadraticField {
    fn displacement(&self, x: [f64; 2]) -> [f64; 2] {
        let p = [1.0, x[0], x[1], x[0] * x[0], x[1] * x[1], x[0] * x[1]];
        let dot = |a: &[f64; 6]| a.iter().zip(&p).map(|(a, p)| a * p).sum();
        [dot(&self.a[0]), dot(&self.a[1])]
    }

    fn gradient(&self, x: [f64; 2]) -> [[f64; 2]; 2] {
        let g = |a: &[f64; 6]| {
            [
                a[1] + 2.0 * a[3] * x[0] + a[5] * x[1],
                a[2] + 2.0 * a[4] * x[1] + a[5] * x[0],
            ]
        };
        [g(&self.a[0]), g(&self.a[1])]
    }

    fn hessian(&self, _x: [f64; 2]) -> [[[f64; 2]; 2]; 2] {
        let h = |a: &[f64; 6]| [[2.0 * a[3], a[5]], [a[5], 2.0 * a[4]]];
        [h(&self.a[0]), h(&self.a[1])]
    }
}

/// The exact piecewise-linear field of two bonded layers under a uniform normal stress
/// `s22` and shear stress `s12` across the interface x₂ = `y_interface`, with the common
/// in-plane strain ε₁₁ = `e11` (compatibility along the interface).
///
/// ```text
/// layer k:  ε₂₂ᵏ = (σ₂₂ − D₂₁ᵏ ε₁₁)/D₂₂ᵏ,   γ₁₂ᵏ = σ₁₂/D₃₃ᵏ
/// u₁ = ε₁₁ x₁ + γ₁₂ᵏ (x₂ − y_i),   u₂ = ε₂₂ᵏ (x₂ − y_i)        (continuous at x₂ = y_i)
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct BimaterialField {
    body: Body,
    plane: Plane,
    y_interface: f64,
    e11: f64,
    s22: f64,
    s12: f64,
}

impl BimaterialField {
    /// The field for a two-layer `body`.
    pub fn new(body: Body, plane: Plane, e11: f64, s22: f64, s12: f64) -> Self {
        let y_interface = body.interfaces().next().unwrap_or(body.y_range()[0]);
        Self {
            body,
            plane,
            y_interface,
            e11,
            s22,
            s12,
        }
    }

    fn layer_strains(&self, y: f64) -> (f64, f64) {
        let d = self.body.layers()[self.body.layer_at(y)].material.d_matrix(self.plane);
        ((self.s22 - d[1][0] * self.e11) / d[1][1], self.s12 / d[2][2])
    }
}

impl ExactField for BimaterialField {
    fn displacement(&self, x: [f64; 2]) -> [f64; 2] {
        let (e22, g12) = self.layer_strains(x[1]);
        let r = x[1] - self.y_interface;
        [self.e11 * x[0] + g12 * r, e22 * r]
    }

    fn gradient(&self, x: [f64; 2]) -> [[f64; 2]; 2] {
        let (e22, g12) = self.layer_strains(x[1]);
        [[self.e11, g12], [0.0, e22]]
    }

    fn hessian(&self, _x: [f64; 2]) -> [[[f64; 2]; 2]; 2] {
        [[[0.0; 2]; 2]; 2]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_derivatives(f: &dyn ExactField, points: &[[f64; 2]]) {
        let h = 1e-5;
        for &x in points {
            let g = f.gradient(x);
            let hs = f.hessian(x);
            for j in 0..2 {
                let (mut xp, mut xm) = (x, x);
                xp[j] += h;
                xm[j] -= h;
                let (up, um) = (f.displacement(xp), f.displacement(xm));
                let (gp, gm) = (f.gradient(xp), f.gradient(xm));
                for i in 0..2 {
                    let fd = (up[i] - um[i]) / (2.0 * h);
                    assert!(
                        (g[i][j] - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                        "∂u{i}/∂x{j} at {x:?}: {} vs {fd}",
                        g[i][j]
                    );
                    for k in 0..2 {
                        let fd2 = (gp[i][k] - gm[i][k]) / (2.0 * h);
                        assert!(
                            (hs[i][k][j] - fd2).abs() < 1e-6 * (1.0 + fd2.abs()),
                            "hessian {i}{k}{j} at {x:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn mms_field_derivatives_match_finite_differences() {
        let f = MmsBeamField { l: 10.0, h: 1.0 };
        check_derivatives(&f, &[[0.3, 0.2], [5.0, 0.5], [9.7, 0.9], [2.2, 0.05]]);
        // Eq. 4.1 vanishes only at (0, H/2).
        assert_eq!(f.displacement([0.0, 0.5]), [0.0, 0.0]);
    }

    #[test]
    fn quadratic_field_derivatives_match_finite_differences() {
        check_derivatives(&QuadraticField::default(), &[[0.3, 0.2], [5.0, 0.5]]);
    }
}
