//! CBT reduction of a simulated curve: G_I, G_II and Ψ at every step (Eqs. 3.1–3.4) from
//! the simulated arm loads and crack length, exactly as a test record would be reduced.
//!
//! ```text
//! F_I, F_II  = Eq. 3.1 of the step's F₁, F₂
//! a          = simulated crack length (furthest failed point, from the load line)
//! Δ          = given (config `specimen.crack_correction_mm`), else fitted from the curve's
//!              own C^{1/3} = ((δ₁+δ₂)/F_I)^{1/3} against a over the propagation steps
//!              (Fig. 2; with symmetric arms the mode II loads do not open the crack, so this
//!              is the mode I compliance in mixed mode too). Pure mode II has no mode I
//!              compliance: Δ must be given (the paper takes it from the mode I test).
//! G_I        = compliance form 3 F_I δ / (2B(a+Δ)) (the reduction's default, `GiMethod`)
//! G_II       = Eq. 3.3 with the beam modulus of the simulation (E′ = E/(1−ν²) in plane strain)
//! Ψ          = Eq. 3.4
//! ```
use serde::Serialize;

use crate::reduction::{fit_crack_correction, mixity_deg, partition, Beam, CrackCorrection, GiMethod, ReductionError};
use crate::solver::Curve;

/// Where the Δ of a simulated curve came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DeltaSource {
    /// Given in the config.
    Given,
    /// Fitted from the curve's own C^{1/3} against a.
    Fitted,
}

/// G_I, G_II and Ψ of one step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepMixity {
    /// G_I \[N/mm\] (compliance form of Eq. 3.2).
    pub g_i: f64,
    /// G_II \[N/mm\] (Eq. 3.3).
    pub g_ii: f64,
    /// Ψ \[degrees\] (Eq. 3.4).
    pub psi_deg: f64,
}

/// The CBT mode mixity along a simulated curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurveMixity {
    /// Δ used \[mm\].
    pub delta_mm: f64,
    /// Where Δ came from.
    pub delta_source: DeltaSource,
    /// R² of the C^{1/3} line (fitted Δ only).
    pub fit_r2: Option<f64>,
    /// One entry per curve point (zeros at the unloaded state).
    pub steps: Vec<StepMixity>,
}

/// Reduces a simulated curve with CBT (module doc).
///
/// # Errors
/// [`ReductionError::Requirement`] for a curve without mode I load and no Δ;
/// [`ReductionError::TooFewPoints`] / [`ReductionError::DegenerateFit`] when the crack grew
/// over fewer than three steps or C^{1/3} does not rise; [`ReductionError::Requirement`]
/// for a non-finite Δ or a + Δ ≤ 0.
pub fn curve_mixity(curve: &Curve, beam: &Beam, given_delta: Option<f64>) -> Result<CurveMixity, ReductionError> {
    const SOURCE: &str = "simulated curve";
    beam.validate()?;
    let Some(a0) = curve.points.first().map(|p| p.crack_length_mm) else {
        return Err(ReductionError::TooFewPoints {
            file: SOURCE.into(),
            found: 0,
        });
    };
    let (delta_mm, delta_source, fit_r2) = match given_delta {
        Some(d) => {
            ReductionError::require(d.is_finite(), "specimen.crack_correction_mm finite")?;
            (d, DeltaSource::Given, None)
        }
        None => {
            let fit = fit_own_correction(curve, a0, SOURCE)?;
            (fit.delta, DeltaSource::Fitted, Some(fit.line.r2))
        }
    };
    let steps = curve
        .points
        .iter()
        .map(|p| {
            let a = p.crack_length_mm;
            ReductionError::require(a + delta_mm > 0.0, "a + Δ > 0 at every step")?;
            let (f_i, f_ii) = partition(p.load_n, p.load2_n);
            let g_i = beam.g_i(GiMethod::Compliance, f_i, p.opening_mm, a, delta_mm);
            let g_ii = beam.g_ii(f_ii, a, delta_mm);
            Ok(StepMixity {
                g_i,
                g_ii,
                psi_deg: mixity_deg(g_i, g_ii),
            })
        })
        .collect::<Result<Vec<_>, ReductionError>>()?;
    Ok(CurveMixity {
        delta_mm,
        delta_source,
        fit_r2,
        steps,
    })
}

/// Δ from the C^{1/3}-against-a line over the steps where the crack has grown.
fn fit_own_correction(curve: &Curve, a0: f64, source: &str) -> Result<CrackCorrection, ReductionError> {
    let (mut grew, mut a, mut c) = (false, Vec::new(), Vec::new());
    for p in curve.points.iter().filter(|p| p.crack_length_mm > a0) {
        grew = true;
        let (f_i, f_ii) = partition(p.load_n, p.load2_n);
        if f_i > 1e-9 * f_ii.abs() {
            a.push(p.crack_length_mm);
            c.push(p.opening_mm / f_i);
        }
    }
    if grew && a.is_empty() {
        return Err(ReductionError::Requirement(
            "specimen.crack_correction_mm given for a pure mode II curve (F_I = 0: no compliance C = δ/F_I to fit Δ from; the paper takes Δ from the mode I test)",
        ));
    }
    fit_crack_correction(source, &a, &c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::CurvePoint;

    /// Beam-theory mixed-mode steps: F_I from G_I at (a, Δ), F_II from the mode mix.
    fn beam_curve(beam: &Beam, delta: f64, g_i: f64, ratio_ii_i: f64) -> Curve {
        let mut points = vec![CurvePoint::unloaded(50.0)];
        for k in 1..=20 {
            let a = 50.0 + 2.0 * k as f64;
            let f_i = (g_i * beam.width * beam.modulus * beam.inertia()).sqrt() / (a + delta);
            // G_II = ratio · G_I ⇒ F_II from Eq. 3.3
            let g_ii = ratio_ii_i * g_i;
            let f_ii = (g_ii * beam.modulus * beam.width.powi(2) * beam.arm_thickness.powi(3) / 9.0).sqrt()
                / (a + 0.42 * delta);
            let mut p = CurvePoint::unloaded(a);
            p.opening_mm = beam.compliance(a, delta) * f_i;
            p.load_n = f_i + f_ii;
            p.load2_n = f_i - f_ii;
            points.push(p);
        }
        Curve {
            points,
            ..Default::default()
        }
    }

    #[test]
    fn recovers_delta_g_and_mixity_of_beam_theory_records() {
        let beam = Beam::new(25.4, 12.7, 78_000.0).unwrap();
        let curve = beam_curve(&beam, 11.0, 0.6, 1.0 / 3.0);
        let m = curve_mixity(&curve, &beam, None).unwrap();
        assert_eq!(m.delta_source, DeltaSource::Fitted);
        assert!((m.delta_mm - 11.0).abs() < 1e-9, "{}", m.delta_mm);
        for s in &m.steps[1..] {
            assert!((s.g_i - 0.6).abs() < 1e-9 && (s.g_ii - 0.2).abs() < 1e-9, "{s:?}");
            // tan²Ψ = G_II/G_I = 1/3 ⇒ Ψ = 30°
            assert!((s.psi_deg - 30.0).abs() < 1e-8, "{s:?}");
        }
        assert_eq!(m.steps[0].psi_deg, 0.0);
    }

    #[test]
    fn pure_mode_ii_needs_a_given_delta() {
        let beam = Beam::new(25.4, 12.7, 78_000.0).unwrap();
        let mut curve = beam_curve(&beam, 11.0, 0.6, 1.0);
        for p in &mut curve.points {
            let f_ii = 0.5 * (p.load_n - p.load2_n);
            (p.load_n, p.load2_n) = (f_ii, -f_ii);
        }
        let e = curve_mixity(&curve, &beam, None).unwrap_err();
        assert!(e.to_string().contains("specimen.crack_correction_mm"), "{e}");
        let m = curve_mixity(&curve, &beam, Some(11.0)).unwrap();
        assert!(m.steps[1..]
            .iter()
            .all(|s| s.psi_deg == 90.0 && (s.g_ii - 0.6).abs() < 1e-9));
    }

    #[test]
    fn a_curve_without_crack_growth_cannot_be_fitted() {
        let beam = Beam::new(25.4, 12.7, 78_000.0).unwrap();
        let mut curve = beam_curve(&beam, 11.0, 0.6, 0.0);
        curve.points.truncate(1);
        let e = curve_mixity(&curve, &beam, None).unwrap_err();
        assert!(matches!(e, ReductionError::TooFewPoints { found: 0, .. }), "{e}");
    }
}
