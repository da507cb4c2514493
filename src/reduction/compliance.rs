//! Crack-length correction Δ from the compliance records (Fig. 2).
//!
//! ```text
//! C_j = δ_j / F_I,j                        (opening δ = δ₁ + δ₂, §3.2)
//! least squares over the records used:     C_j^{1/3} ≈ k a_j + b
//! Δ = b / k                                (the line meets C^{1/3} = 0 at a = −Δ)
//! R² = 1 − Σ (y_j − k a_j − b)² / Σ (y_j − ȳ)²
//! ```
//!
//! The paper takes Δ as "the negative intercept of the plot of C^{1/3} versus the crack
//! length": the line crosses the a axis at a = −Δ.
use super::ReductionError;

/// A least-squares straight line y ≈ slope·x + intercept with its coefficient of
/// determination.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineFit {
    /// Slope k.
    pub slope: f64,
    /// Intercept b (value at x = 0).
    pub intercept: f64,
    /// Coefficient of determination R² ∈ [0, 1] (1 when the points are exactly on a line).
    pub r2: f64,
    /// Number of points used.
    pub n: usize,
}

/// Ordinary least-squares line through (x_j, y_j), centred for round-off.
///
/// Returns `None` when fewer than two points are given or all x are equal (no line).
/// Does not allocate.
pub fn fit_line(x: &[f64], y: &[f64]) -> Option<LineFit> {
    let n = x.len().min(y.len());
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mx = x[..n].iter().sum::<f64>() / nf;
    let my = y[..n].iter().sum::<f64>() / nf;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (xi, yi) in x[..n].iter().zip(&y[..n]) {
        let (dx, dy) = (xi - mx, yi - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    if sxx <= 0.0 || !sxx.is_finite() {
        return None;
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let sse: f64 = x[..n]
        .iter()
        .zip(&y[..n])
        .map(|(xi, yi)| (yi - slope * xi - intercept).powi(2))
        .sum();
    let r2 = if syy > 0.0 {
        (1.0 - sse / syy).clamp(0.0, 1.0)
    } else {
        1.0
    };
    Some(LineFit {
        slope,
        intercept,
        r2,
        n,
    })
}

/// The initial linear part of a loading curve and its line δ = s + C·P: the rows before
/// the first one with P > `window[1]` that have P ≥ `window[0]` (ASTM D5528, ISO 25217:
/// the lower end keeps a soft toe out, the upper end the nonlinearity before initiation).
/// Returns the line when at least 3 rows give one of positive slope C, and the rows in
/// the window. The one window of the toe compensation (cleaning rule 5) and of the initial
/// compliance a record is checked with against beam theory.
///
/// * `load` — P \[N\] and `opening` — δ \[mm\] of each row, in test order (equal lengths);
///   `window` — [P_lo, P_hi] \[N\].
pub fn initial_line(load: &[f64], opening: &[f64], window: [f64; 2]) -> (Option<LineFit>, usize) {
    let [lo, hi] = window;
    let end = load.iter().position(|&p| p > hi).unwrap_or(load.len());
    let (p, d): (Vec<f64>, Vec<f64>) = (load[..end].iter().zip(opening))
        .filter(|(p, _)| **p >= lo)
        .map(|(p, d)| (*p, *d))
        .unzip();
    let fit = fit_line(&p, &d).filter(|f| f.n >= 3 && f.slope > 0.0);
    (fit, p.len())
}

/// The crack-length correction from a C^{1/3}-against-a line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrackCorrection {
    /// Δ \[mm\].
    pub delta: f64,
    /// The fitted line of C^{1/3} [N^{-1/3} mm^{1/3}] against a \[mm\].
    pub line: LineFit,
}

/// Fits Δ from crack lengths `a` \[mm\] and compliances `c` = δ/F_I \[mm/N\].
///
/// `context` names the data set (file or "pooled") in errors. Requirement: at least three
/// points, every C > 0 and finite, not all a equal, slope > 0.
///
/// # Errors
/// [`ReductionError::TooFewPoints`] with fewer than three points;
/// [`ReductionError::DegenerateFit`] when the line cannot be fitted or does not rise.
///
/// # References
/// §3.2 and Fig. 2 (Tsai et al. 2014).
pub fn fit_crack_correction(context: &str, a: &[f64], c: &[f64]) -> Result<CrackCorrection, ReductionError> {
    if a.len() < 3 {
        return Err(ReductionError::TooFewPoints {
            file: context.to_string(),
            found: a.len(),
        });
    }
    let y: Vec<f64> = c.iter().map(|v| v.cbrt()).collect();
    let degenerate = |why: &str| ReductionError::DegenerateFit {
        file: context.to_string(),
        why: why.to_string(),
    };
    if y.iter().any(|v| !v.is_finite() || *v <= 0.0) {
        return Err(degenerate("a compliance is not finite and positive"));
    }
    let line = fit_line(a, &y).ok_or_else(|| degenerate("all crack lengths are equal"))?;
    if line.slope.is_nan() || line.slope <= 0.0 {
        return Err(degenerate("C^(1/3) does not increase with the crack length"));
    }
    Ok(CrackCorrection {
        delta: line.intercept / line.slope,
        line,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn too_few_points_is_an_error() {
        let e = fit_crack_correction("f.csv", &[1.0, 2.0], &[1.0, 2.0]).unwrap_err();
        assert!(matches!(e, ReductionError::TooFewPoints { found: 2, .. }), "{e}");
        assert!(e.to_string().contains("f.csv"));
    }

    #[test]
    fn equal_crack_lengths_or_falling_compliance_are_errors() {
        let e = fit_crack_correction("f", &[5.0; 3], &[1.0, 2.0, 3.0]).unwrap_err();
        assert!(matches!(e, ReductionError::DegenerateFit { .. }));
        let e = fit_crack_correction("f", &[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]).unwrap_err();
        assert!(matches!(e, ReductionError::DegenerateFit { .. }));
        let e = fit_crack_correction("f", &[1.0, 2.0, 3.0], &[1.0, f64::NAN, 1.0]).unwrap_err();
        assert!(matches!(e, ReductionError::DegenerateFit { .. }));
    }

    #[test]
    fn fit_line_handles_degenerate_input() {
        assert!(fit_line(&[1.0], &[1.0]).is_none());
        assert!(fit_line(&[2.0, 2.0], &[1.0, 3.0]).is_none());
        let flat = fit_line(&[1.0, 2.0, 3.0], &[4.0, 4.0, 4.0]).unwrap();
        assert_eq!((flat.slope, flat.intercept, flat.r2), (0.0, 4.0, 1.0));
    }

    #[test]
    fn exact_line_gives_delta_and_unit_r2() {
        let (k, delta) = (0.00125, 11.857);
        let a: Vec<f64> = (0..20).map(|i| 50.0 + 4.0 * i as f64).collect();
        let c: Vec<f64> = a.iter().map(|ai| (k * (ai + delta)).powi(3)).collect();
        let fit = fit_crack_correction("exact", &a, &c).unwrap();
        assert!((fit.delta / delta - 1.0).abs() < 1e-10, "{}", fit.delta);
        assert!((fit.line.slope / k - 1.0).abs() < 1e-12);
        assert!(fit.line.r2 > 1.0 - 1e-12);
        assert_eq!(fit.line.n, 20);
    }

    #[test]
    fn r2_of_noisy_points_is_below_one() {
        let fit = fit_line(&[0.0, 1.0, 2.0, 3.0], &[0.0, 1.2, 1.8, 3.1]).unwrap();
        assert!(fit.r2 < 1.0 && fit.r2 > 0.9);
    }
}
