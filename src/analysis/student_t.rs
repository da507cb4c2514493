//! Student's t distribution: the two-sided 95 % coverage factor t₀.₉₇₅(ν) for any real ν ≥ 1,
//! for prediction intervals from a few replicate specimens (`band.rs`), whose degrees of
//! freedom are Welch–Satterthwaite's and so not integers.
//!
//! ```text
//! P(T > t) = ½ I_x(ν/2, ½),  x = ν/(ν + t²)         (I the regularized incomplete beta)
//! I_x(a, b)  from its continued fraction (Lentz), on the side of x where it converges fast
//! t₀.₉₇₅(ν)  the root of P(T > t) = 0.025, by bisection (the tail falls monotonically in t)
//! ν > 10⁴    the Cornish–Fisher series in 1/ν about z = 1.95996… (terms to ν⁻³: error ~ z⁹/ν⁴)
//! ```
use super::band::Z_95;

/// ln Γ(x) for x > 0 (Lanczos, g = 7, nine terms: relative error below 1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // reflection: Γ(x) Γ(1 − x) = π / sin(πx)
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + G + 0.5;
    let series = C[1..]
        .iter()
        .enumerate()
        .fold(C[0], |s, (i, c)| s + c / (x + (i + 1) as f64));
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + series.ln()
}

/// The continued fraction of I_x(a, b) (modified Lentz), valid for x < (a + 1)/(a + b + 2).
fn beta_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    d = 1.0 / if d.abs() < TINY { TINY } else { d };
    let mut h = d;
    for m in 1..10_000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        for numerator in [
            m * (b - m) * x / ((qam + m2) * (a + m2)),
            -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)),
        ] {
            d = 1.0 + numerator * d;
            d = 1.0 / if d.abs() < TINY { TINY } else { d };
            c = 1.0 + numerator / c;
            if c.abs() < TINY {
                c = TINY;
            }
            h *= d * c;
            if numerator == 0.0 {
                return h;
            }
        }
        if (d * c - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// The regularized incomplete beta function I_x(a, b), 0 ≤ x ≤ 1.
fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front = (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_fraction(b, a, 1.0 - x) / b
    }
}

/// P(T > t) for t ≥ 0 and ν degrees of freedom.
fn upper_tail(t: f64, nu: f64) -> f64 {
    0.5 * incomplete_beta(0.5 * nu, 0.5, nu / (nu + t * t))
}

/// The two-sided 95 % coverage factor of Student's t with ν ≥ 1 degrees of freedom (real):
/// t₀.₉₇₅(ν), 12.706 at ν = 1, 4.303 at ν = 2, → 1.960 as ν → ∞ (module doc). ν = ∞ gives
/// [`Z_95`]; ν below 1 is taken as 1 (the fewest a sample of two replicates has).
pub fn t_95(nu: f64) -> f64 {
    if nu.is_nan() {
        return f64::NAN;
    }
    let nu = nu.max(1.0);
    if nu > 1e4 {
        let z = Z_95;
        let (z3, z5, z7) = (z.powi(3), z.powi(5), z.powi(7));
        return z
            + (z3 + z) / (4.0 * nu)
            + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * nu * nu)
            + (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * nu.powi(3));
    }
    let (mut lo, mut hi) = (Z_95, 16.0);
    while upper_tail(hi, nu) > 0.025 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if upper_tail(mid, nu) > 0.025 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-14 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ν = 1 (Cauchy: t = tan(0.475 π)) and ν = 2 (t = (2p − 1) √(2 / (1 − (2p − 1)²))) are
    /// exact in closed form; ν = 5, 10, 30 against the tables' six digits.
    #[test]
    fn the_coverage_factor_matches_the_closed_forms_and_the_tables() {
        let cauchy = (0.475 * std::f64::consts::PI).tan();
        assert!(
            (t_95(1.0) - cauchy).abs() < 1e-10 * cauchy,
            "{} against {cauchy}",
            t_95(1.0)
        );
        let two = 0.95 * (2.0 / (1.0 - 0.95f64 * 0.95)).sqrt();
        assert!((t_95(2.0) - two).abs() < 1e-11 * two, "{} against {two}", t_95(2.0));
        for (nu, table) in [(5.0, 2.570_582), (10.0, 2.228_139), (30.0, 2.042_272)] {
            assert!((t_95(nu) - table).abs() < 1e-6, "ν {nu}: {} against {table}", t_95(nu));
        }
    }

    /// The series for large ν joins the inversion of the tail where it takes over (measured
    /// 1.0e-12 apart: the series' next term is ~1e-15, the continued fraction at a = ν/2 = 5000
    /// sums thousands of terms, ~1e-13 of round-off in the tail, 1e-12 in t), the factor falls
    /// with ν, and it tends to the normal quantile.
    #[test]
    fn the_coverage_factor_falls_to_the_normal_quantile() {
        let (below, above) = (t_95(1e4), t_95(1e4 * (1.0 + 1e-12)));
        assert!((below - above).abs() < 1e-11, "{below} against {above}");
        // ν = 1000 against the tables' 1.962339
        assert!((t_95(1e3) - 1.962_339).abs() < 1e-6, "{}", t_95(1e3));
        let nus = [1.0, 1.5, 2.0, 3.7, 10.0, 100.0, 1e3, 1e4, 1e6];
        assert!(nus.windows(2).all(|w| t_95(w[0]) > t_95(w[1])));
        assert!((t_95(f64::INFINITY) - Z_95).abs() < 1e-15);
        assert!((t_95(1e8) - Z_95).abs() < 1e-7);
        // ν below 1 is held at 1
        assert_eq!(t_95(0.5), t_95(1.0));
    }
}
