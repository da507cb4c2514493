//! Forward-mode dual numbers for the laws' derivatives: a law written once over [`Scalar`]
//! gives its value with f64, and exact first derivatives along N directions with
//! [`Dual<N>`] (the consistent tangent ∂t/∂δ with N = 2, the rate of the response along a
//! parameter direction with N = 1 for the sensitivities of the forward curve).
//!
//! ```text
//! x = (a, ȧ)     x ± y = (a ± b, ȧ ± ḃ)     x y = (a b, ȧ b + a ḃ)     x / y = (a/b, (ȧ − (a/b) ḃ)/b)
//! √x = (√a, ȧ/(2√a))      xᵉ = (aᵉ, e aᵉ⁻¹ ȧ)      ln x = (ln a, ȧ/a)      eˣ = (eᵃ, eᵃ ȧ)
//! ```
//! Branches (max, min, the loading test) compare values only: the derivative is that of the
//! branch taken, one-sided at a kink.
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The arithmetic a law is written in.
pub(crate) trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    /// A constant (no derivative).
    fn constant(x: f64) -> Self;
    /// The value.
    fn value(self) -> f64;
    /// √x.
    fn sqrt(self) -> Self;
    /// ln x.
    fn ln(self) -> Self;
    /// eˣ.
    fn exp(self) -> Self;
}

impl Scalar for f64 {
    fn constant(x: f64) -> Self {
        x
    }
    fn value(self) -> f64 {
        self
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn ln(self) -> Self {
        f64::ln(self)
    }
    fn exp(self) -> Self {
        f64::exp(self)
    }
}

/// A value with its derivatives along N directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Dual<const N: usize> {
    pub(crate) v: f64,
    pub(crate) d: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// The value `v` with the derivatives `d`.
    pub(crate) fn new(v: f64, d: [f64; N]) -> Self {
        Self { v, d }
    }

    fn map(self, v: f64, slope: f64) -> Self {
        Self {
            v,
            d: self.d.map(|x| slope * x),
        }
    }
}

impl Dual<1> {
    /// `values` as duals along the direction of the one in position `seed` (none when
    /// `seed` is past them): the parameters of a law along one parameter.
    pub(crate) fn seeded<const M: usize>(values: [f64; M], seed: usize) -> [Self; M] {
        std::array::from_fn(|j| Self::new(values[j], [f64::from(u8::from(j == seed))]))
    }

    /// `x` moving at the rates `rate`: a separation (δn, δs) or a history along the direction.
    pub(crate) fn moving(x: [f64; 2], rate: [f64; 2]) -> [Self; 2] {
        [Self::new(x[0], [rate[0]]), Self::new(x[1], [rate[1]])]
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            d: std::array::from_fn(|i| self.d[i] + o.d[i]),
        }
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self {
            v: self.v - o.v,
            d: std::array::from_fn(|i| self.d[i] - o.d[i]),
        }
    }
}

// the product and quotient rules combine sums and products of the parts
#[allow(clippy::suspicious_arithmetic_impl)]
impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self {
            v: self.v * o.v,
            d: std::array::from_fn(|i| self.d[i] * o.v + self.v * o.d[i]),
        }
    }
}

#[allow(clippy::suspicious_arithmetic_impl)]
impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let q = self.v / o.v;
        Self {
            v: q,
            d: std::array::from_fn(|i| (self.d[i] - q * o.d[i]) / o.v),
        }
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    fn neg(self) -> Self {
        self.map(-self.v, -1.0)
    }
}

impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    fn add(self, c: f64) -> Self {
        Self { v: self.v + c, ..self }
    }
}

impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    fn mul(self, c: f64) -> Self {
        self.map(self.v * c, c)
    }
}

impl<const N: usize> Scalar for Dual<N> {
    fn constant(x: f64) -> Self {
        Self { v: x, d: [0.0; N] }
    }
    fn value(self) -> f64 {
        self.v
    }
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        self.map(r, 0.5 / r)
    }
    fn ln(self) -> Self {
        self.map(self.v.ln(), 1.0 / self.v)
    }
    fn exp(self) -> Self {
        let e = self.v.exp();
        self.map(e, e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(x, y) = √(x y) / (x − y)^1.5 + 3x + (1 − y) y: every operation of [`Scalar`].
    fn f<S: Scalar>(x: S, y: S) -> S {
        (x * y).sqrt() / ((x - y) * (x - y).sqrt()) + x * 3.0 + (-y + 1.0) * y
    }

    #[test]
    fn dual_derivatives_are_those_of_the_function() {
        // against the closed form of ∂f/∂x, ∂f/∂y at (4, 1): round-off only
        let (x, y) = (4.0f64, 1.0f64);
        let d = f(Dual::new(x, [1.0, 0.0]), Dual::new(y, [0.0, 1.0]));
        let (g, h) = ((x * y).sqrt(), (x - y).powf(1.5));
        let dx = (0.5 * y / g * h - g * 1.5 * (x - y).sqrt()) / (h * h) + 3.0;
        let dy = (0.5 * x / g * h + g * 1.5 * (x - y).sqrt()) / (h * h) + 1.0 - 2.0 * y;
        assert!((d.v - f(x, y)).abs() < 1e-15);
        assert!(
            (d.d[0] - dx).abs() < 1e-14 && (d.d[1] - dy).abs() < 1e-14,
            "{d:?} against {dx} {dy}"
        );
    }

    #[test]
    fn a_power_by_ln_and_exp_has_the_power_rule_in_both_arguments() {
        // xʸ = exp(y ln x): ∂/∂x = y xʸ⁻¹, ∂/∂y = xʸ ln x, at (2.5, 1.7), round-off only
        let (x, y) = (2.5f64, 1.7f64);
        let d = (Dual::new(x, [0.0, 1.0]).ln() * Dual::new(y, [1.0, 0.0])).exp();
        let (dx, dy) = (y * x.powf(y - 1.0), x.powf(y) * x.ln());
        assert!((d.v - x.powf(y)).abs() < 1e-14);
        assert!(
            (d.d[1] - dx).abs() < 1e-14 && (d.d[0] - dy).abs() < 1e-14,
            "{d:?} against {dx} {dy}"
        );
    }
}
