//! Specimen calibration from a record's initial linear part: the adherend modulus, or an
//! effective initial crack length, that makes the forward model's undamaged compliance
//! equal to the record's.
//!
//! ```text
//! record:  δ ≈ δ₀ + C_rec F      least squares over F in [lo, hi]·F_max before F first exceeds hi·F_max
//! model:   C(p) = δ/F of an elastic run (SpecimenModel::elastic_compliance) with parameter p
//! solve:   C(p) = C_rec by the secant method in a variable where C is nearly linear:
//!            modulus        x = 1/E,  y = C        (bending and shear compliance ∝ 1/E)
//!            crack length   x = a₀,   y = C^{1/3}  (beam theory: C^{1/3} ∝ a + Δ)
//! ```
//!
//! Both maps are exact for beam theory without a foundation, so the secant converges in a
//! few steps; the foundation's share of C (which does not scale with 1/E) and a
//! discretization that moves with a₀ only make it take one or two more.
use serde::Serialize;

use crate::reduction::{fit_line, LineFit};

/// Load window of the initial line, as fractions of the record's peak load: above a soft
/// toe (10 %), below where a cohesive process zone softens the curve. Measured on forward
/// runs: the stiff law of §5.1 starts to damage at 29 % of the peak and a laminate DCB with
/// τ_cr = 20 MPa at 20 %; the line over 10–30 % then differs from the undamaged compliance
/// by 0.26 % and 0.00 %, over the 10–50 % of the toe rule by 4.6 % and 1.3 %.
pub const CALIBRATION_WINDOW: [f64; 2] = [0.10, 0.30];

/// Relative compliance mismatch at which the calibration stops.
pub const CALIBRATION_TOLERANCE: f64 = 1e-4;

/// Most model evaluations of one calibration.
const MAX_EVALUATIONS: usize = 12;

/// What a calibration changes in the specimen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CalibrationTarget {
    /// The adherend's Young's modulus E \[MPa\].
    Modulus,
    /// The initial crack length a₀ from the load line \[mm\] (an effective value that
    /// absorbs root rotation and the loading blocks).
    CrackLength,
}

impl CalibrationTarget {
    /// The name in outputs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Modulus => "modulus",
            Self::CrackLength => "crack-length",
        }
    }

    /// The config field it sets on an isotropic arm (an orthotropic arm's modulus is
    /// `adherend.e1`: [`Calibration::field`] names the one set).
    pub fn field(self) -> &'static str {
        match self {
            Self::Modulus => "adherend.e",
            Self::CrackLength => "specimen.crack_length_mm",
        }
    }

    /// The unit of the value.
    pub fn unit(self) -> &'static str {
        match self {
            Self::Modulus => "MPa",
            Self::CrackLength => "mm",
        }
    }

    /// Secant variables (x, y) of value `p` and compliance `c` (module doc).
    fn secant_variables(self, p: f64, c: f64) -> (f64, f64) {
        match self {
            Self::Modulus => (1.0 / p, c),
            Self::CrackLength => (p, c.cbrt()),
        }
    }

    /// The value of secant variable `x`, if admissible (E > 0, a₀ > 0).
    fn value_of_secant(self, x: f64) -> Option<f64> {
        let p = match self {
            Self::Modulus => 1.0 / x,
            Self::CrackLength => x,
        };
        (p.is_finite() && p > 0.0).then_some(p)
    }
}

impl std::str::FromStr for CalibrationTarget {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "modulus" => Ok(Self::Modulus),
            "crack-length" => Ok(Self::CrackLength),
            _ => Err(format!("unknown calibration `{s}`: modulus or crack-length")),
        }
    }
}

/// Why a calibration has no answer.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrationError {
    /// The record has no initial linear part to fit.
    #[error(
        "{rows} record row(s) with {lo:.4} N ≤ F ≤ {hi:.4} N before the load first exceeds {hi:.4} N do not give \
         the initial compliance: it needs at least 3 rows on a line of positive slope through them (--window, \
         default 0.1,0.3 of the peak, should hold the initial linear part of the record only)"
    )]
    NoInitialLine {
        /// Rows in the window.
        rows: usize,
        /// Lower load bound \[N\].
        lo: f64,
        /// Upper load bound \[N\].
        hi: f64,
    },
    /// The model cannot reach the record's compliance with an admissible value.
    #[error(
        "no {target} makes the model's compliance {model:.4e} mm/N (at {value} {unit}) reach the record's \
         {record:.4e} mm/N: {why}"
    )]
    Unreachable {
        /// The calibrated quantity.
        target: &'static str,
        /// Its unit.
        unit: &'static str,
        /// The last value tried.
        value: f64,
        /// The model's compliance there \[mm/N\].
        model: f64,
        /// The record's compliance \[mm/N\].
        record: f64,
        /// What went wrong.
        why: String,
    },
    /// A model evaluation failed.
    #[error("the elastic run at {target} = {value} {unit} failed: {message}")]
    Model {
        /// The calibrated quantity.
        target: &'static str,
        /// Its unit.
        unit: &'static str,
        /// The value.
        value: f64,
        /// The run's error.
        message: String,
    },
}

/// The record's initial linear part: δ ≈ δ₀ + C F over a load window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct InitialLine {
    /// Compliance C = dδ/dF \[mm/N\].
    pub compliance_mm_per_n: f64,
    /// Opening at zero load δ₀ \[mm\] (the toe; 0 for a record with its origin compensated).
    pub intercept_mm: f64,
    /// R² of the line.
    pub r2: f64,
    /// Rows fitted.
    pub rows: usize,
    /// The load window \[N\].
    pub load_window_n: [f64; 2],
    /// The openings of the rows fitted, first and last \[mm\].
    pub opening_window_mm: [f64; 2],
}

/// The initial linear part of the (opening \[mm\], load \[N\]) `points`: the least-squares line
/// of δ against F over the rows with `window[0]`·F_max ≤ F ≤ `window[1]`·F_max before the
/// load first exceeds `window[1]`·F_max ([`CALIBRATION_WINDOW`] by default).
///
/// # Errors
/// [`CalibrationError::NoInitialLine`] with fewer than 3 rows or a slope that is not positive.
pub fn initial_line(points: &[(f64, f64)], window: [f64; 2]) -> Result<InitialLine, CalibrationError> {
    let peak = points.iter().map(|p| p.1).fold(0.0, f64::max);
    let [lo, hi] = window.map(|f| f * peak);
    let end = points.iter().position(|p| p.1 > hi).unwrap_or(points.len());
    let rows: Vec<(f64, f64)> = points[..end].iter().copied().filter(|p| p.1 >= lo).collect();
    let no_line = CalibrationError::NoInitialLine {
        rows: rows.len(),
        lo,
        hi,
    };
    let (d, f): (Vec<f64>, Vec<f64>) = rows.iter().copied().unzip();
    let line: LineFit = fit_line(&f, &d).filter(|l| l.n >= 3 && l.slope > 0.0).ok_or(no_line)?;
    Ok(InitialLine {
        compliance_mm_per_n: line.slope,
        intercept_mm: line.intercept,
        r2: line.r2,
        rows: line.n,
        load_window_n: [lo, hi],
        opening_window_mm: [d[0], d[d.len() - 1]],
    })
}

/// One model evaluation of a calibration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CalibrationStep {
    /// The value tried (E \[MPa\] or a₀ \[mm\]).
    pub value: f64,
    /// The model's compliance there \[mm/N\].
    pub compliance_mm_per_n: f64,
}

/// A calibrated specimen parameter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Calibration {
    /// What was calibrated.
    pub target: CalibrationTarget,
    /// The config field set: `adherend.e`, `adherend.e1` (an orthotropic arm's, with E₂ and
    /// G₁₂ scaled by the same factor) or `specimen.crack_length_mm`.
    pub field: &'static str,
    /// The config's value.
    pub nominal: f64,
    /// The value that matches the record.
    pub calibrated: f64,
    /// The record's initial compliance \[mm/N\].
    pub record_compliance_mm_per_n: f64,
    /// The model's compliance at the nominal value \[mm/N\].
    pub nominal_compliance_mm_per_n: f64,
    /// The model's compliance at the calibrated value \[mm/N\].
    pub calibrated_compliance_mm_per_n: f64,
    /// |C(calibrated)/C_rec − 1|.
    pub relative_mismatch: f64,
    /// Every model evaluation, in order (the first is the nominal value).
    pub steps: Vec<CalibrationStep>,
}

/// Solves `compliance(p)` = `record` for the parameter `target`, starting at `nominal`, by the
/// secant method of the module doc, to [`CALIBRATION_TOLERANCE`].
///
/// `compliance` is the model's undamaged compliance \[mm/N\] at value `p`, or the run's
/// error message. A secant step that would leave the admissible values (E ≤ 0, a₀ ≤ 0) is
/// halved towards the last value, at most twice before the record is declared unreachable.
///
/// # Errors
/// [`CalibrationError::Model`] for a failed run; [`CalibrationError::Unreachable`] when no
/// admissible value matches (a record stiffer than the model with a rigid adherend) or the
/// iteration does not converge in 12 evaluations.
pub fn calibrate(
    target: CalibrationTarget,
    nominal: f64,
    record: f64,
    mut compliance: impl FnMut(f64) -> Result<f64, String>,
) -> Result<Calibration, CalibrationError> {
    let mut evaluate = |value: f64| {
        compliance(value).map_err(|message| CalibrationError::Model {
            target: target.name(),
            unit: target.unit(),
            value,
            message,
        })
    };
    let unreachable = |value: f64, model: f64, why: String| CalibrationError::Unreachable {
        target: target.name(),
        unit: target.unit(),
        value,
        model,
        record,
        why,
    };
    let mut steps = vec![CalibrationStep {
        value: nominal,
        compliance_mm_per_n: evaluate(nominal)?,
    }];
    // the first secant point: the exact answer of the map for beam theory (C ∝ 1/E, C^{1/3} ∝ a)
    let c0 = steps[0].compliance_mm_per_n;
    let mut next = match target {
        CalibrationTarget::Modulus => nominal * c0 / record,
        CalibrationTarget::CrackLength => nominal * (record / c0).cbrt(),
    };
    let (y_record, mismatch) = (target.secant_variables(1.0, record).1, |c: f64| {
        (c / record - 1.0).abs()
    });
    loop {
        let last = steps[steps.len() - 1];
        if mismatch(last.compliance_mm_per_n) <= CALIBRATION_TOLERANCE {
            return Ok(Calibration {
                target,
                field: target.field(),
                nominal,
                calibrated: last.value,
                record_compliance_mm_per_n: record,
                nominal_compliance_mm_per_n: c0,
                calibrated_compliance_mm_per_n: last.compliance_mm_per_n,
                relative_mismatch: mismatch(last.compliance_mm_per_n),
                steps,
            });
        }
        if steps.len() >= MAX_EVALUATIONS {
            return Err(unreachable(
                last.value,
                last.compliance_mm_per_n,
                format!("no convergence in {MAX_EVALUATIONS} elastic runs"),
            ));
        }
        if !(next.is_finite() && next > 0.0) {
            return Err(unreachable(
                last.value,
                last.compliance_mm_per_n,
                match target {
                    CalibrationTarget::Modulus => "the record is stiffer than the model with a rigid adherend \
                         (the cohesive foundation and the crack length alone are too compliant)"
                        .into(),
                    CalibrationTarget::CrackLength => "the record is stiffer than the model without a crack".into(),
                },
            ));
        }
        steps.push(CalibrationStep {
            value: next,
            compliance_mm_per_n: evaluate(next)?,
        });
        let [p, q] = [steps[steps.len() - 2], steps[steps.len() - 1]];
        let (x1, y1) = target.secant_variables(p.value, p.compliance_mm_per_n);
        let (x2, y2) = target.secant_variables(q.value, q.compliance_mm_per_n);
        let x = if y2 == y1 {
            f64::NAN
        } else {
            x2 + (y_record - y2) * (x2 - x1) / (y2 - y1)
        };
        // a step out of the admissible values is halved towards the last one, twice at most
        let mut candidate = target.value_of_secant(x);
        let mut x_try = x;
        for _ in 0..2 {
            if candidate.is_some() {
                break;
            }
            x_try = 0.5 * (x_try + x2);
            candidate = target.value_of_secant(x_try);
        }
        next = candidate.unwrap_or(f64::NAN);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beam_theory_compliance_calibrates_in_one_secant_step() {
        // C = 2(a + Δ)³/(3EI B) + c_f: exact in 1/E when c_f = 0, so the first step hits
        let c = |e: f64| 2.0 * 55.0f64.powi(3) / (3.0 * e * 4267.0 * 25.4);
        let record = c(41000.0);
        let cal = calibrate(CalibrationTarget::Modulus, 19300.0, record, |e| Ok(c(e))).unwrap();
        assert!((cal.calibrated / 41000.0 - 1.0).abs() < 1e-12, "{cal:?}");
        assert_eq!(cal.steps.len(), 2);
        // with a foundation share that does not scale with 1/E the secant needs a few more
        let cf = |e: f64| c(e) + 0.2 * c(41000.0);
        let record = cf(30000.0);
        let cal = calibrate(CalibrationTarget::Modulus, 70000.0, record, |e| Ok(cf(e))).unwrap();
        assert!(
            (cal.calibrated / 30000.0 - 1.0).abs() < 2.0 * CALIBRATION_TOLERANCE,
            "{cal:?}"
        );
        assert!(
            cal.relative_mismatch <= CALIBRATION_TOLERANCE && cal.steps.len() <= 4,
            "{cal:?}"
        );
    }

    #[test]
    fn crack_length_calibrates_through_the_cube_root() {
        let c = |a: f64| 1e-6 * (a + 3.7).powi(3);
        let record = c(46.0);
        let cal = calibrate(CalibrationTarget::CrackLength, 41.5, record, |a| Ok(c(a))).unwrap();
        assert!((cal.calibrated - 46.0).abs() < 1e-9, "{cal:?}");
        assert!(cal.steps.len() <= 3);
        assert_eq!(cal.nominal_compliance_mm_per_n, c(41.5));
    }

    #[test]
    fn a_record_stiffer_than_a_rigid_adherend_is_unreachable() {
        // the foundation alone gives 1e-3 mm/N: a record of 5e-4 mm/N cannot be matched
        let c = |e: f64| 1e-3 + 10.0 / e;
        let e = calibrate(CalibrationTarget::Modulus, 20000.0, 5e-4, |e| Ok(c(e))).unwrap_err();
        assert!(matches!(e, CalibrationError::Unreachable { .. }), "{e}");
        assert!(e.to_string().contains("rigid adherend"), "{e}");
        let e = calibrate(CalibrationTarget::Modulus, 20000.0, 5e-4, |_| Err("diverged".into())).unwrap_err();
        assert!(
            e.to_string().contains("diverged") && e.to_string().contains("20000"),
            "{e}"
        );
    }

    #[test]
    fn the_initial_line_is_fitted_over_the_load_window_before_the_peak() {
        // toe 0.3 mm, compliance 0.05 mm/N up to 100 N, then softening
        let mut pts: Vec<(f64, f64)> = (0..=100).map(|i| (0.3 + 0.05 * i as f64, i as f64)).collect();
        pts.extend((1..50).map(|i| (5.3 + 0.1 * i as f64, 100.0 - i as f64)));
        let line = initial_line(&pts, [0.1, 0.5]).unwrap();
        assert!((line.compliance_mm_per_n - 0.05).abs() < 1e-12, "{line:?}");
        assert!((line.intercept_mm - 0.3).abs() < 1e-10 && line.r2 > 1.0 - 1e-12);
        assert_eq!((line.rows, line.load_window_n), (41, [10.0, 50.0]));
        assert!(initial_line(&pts[..2], [0.1, 0.5]).is_err());
        assert!("bogus"
            .parse::<CalibrationTarget>()
            .unwrap_err()
            .contains("modulus or crack-length"));
    }
}
