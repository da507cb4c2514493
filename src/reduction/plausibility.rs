//! Plausibility of a record against a specimen, before a long run: which mode the record
//! is of, and its initial compliance against beam theory.
//!
//! ```text
//! mode share      s = Σ_j |F_II,j| / Σ_j (|F_I,j| + |F_II,j|)   (Eq. 3.1 of each row)
//!                 mode I: s < 0.05 (a one-load file has F₁ = F₂: s = 0);  mode II: s > 0.95
//! initial line    δ = s₀ + C_rec·P over the rows of 10–50 % of the peak before it first
//!                 passes 50 % (the toe window, `initial_line`; the record's `initial_window`
//!                 when its cleaning found one); P = F_I and δ = δ₁ + δ₂ for
//!                 a mode I specimen, P = F₁ and δ = δ₁ for a mode II one
//! beam theory     mode I (CBT):  C = 2 (a₀ + Δ)³ / (3 E′ I) = 8 (a₀ + Δ)³ / (E′ B h³)
//!                 mode II (both arms pushed the same way, R = −1; the cracked arms of length
//!                 a₀ bend apart, the bonded part 2h thick carries 2 F₁ over the free length
//!                 L from the load line to the clamp; Eq. 3.3's a + 0.42 Δ):
//!                     δ₁/F₁ = (3 (a₀ + 0.42 Δ)³ + L³) / (E′ B h³)
//!                 Δ = the given correction, else Williams' estimate for isotropic arms
//!                     Δ = h √(E/(11 G)) [3 − 2 (Γ/(1 + Γ))²],  Γ = 1.18 E/G,  G = E/(2(1 + ν))
//!                 or orthotropic ones (williams_delta_orthotropic)
//!                     Δ = h √(E₁/(11 G₁₂)) [3 − 2 (Γ/(1 + Γ))²],  Γ = 1.18 √(E₁E₂)/G₁₂
//!                     (0.91 h at ν = 0.3–0.33; the shipped a₀ = 50 mm reference fits 0.94 h)
//! ratio           ρ = C_rec / C
//! ```
//!
//! **The window of ρ.** With Δ in the formula, what is left between a correct record and
//! beam theory is the modulus and the part of Δ the isotropic estimate misses:
//! - the modulus: a laminate's nominal or tensile modulus can be off the flexural one by a
//!   factor of up to about 2 either way (the `hartlen_dcb` records imply 41 GPa against a
//!   nominal 19.3 GPa, 2.1×), ρ ∝ E/E_true;
//! - Δ of orthotropic arms (E₁₁/G₁₃ of 20–40, χ = Δ/h up to about 3 against 0.91) and of a
//!   soft bond line (the elastic foundation adds about 1/λ, λ⁴ = K₀B/(4E′I)): with
//!   a₀ ≥ 4h, ((a₀ + 3h)/(a₀ + 0.91h))³ ≤ 2.9; the estimate cannot be too large by more
//!   than (a₀/(a₀ + 0.91 h))³ ≥ 0.8 (Δ ≥ 0).
//!
//! Together ρ ∈ [0.8/2, 2·2.9] = [0.4, 5.8]: the error window is **[0.4, 6]**, which a
//! record in the wrong units leaves by far (opening in m read as mm: ρ = 10⁻³, in cm: 0.1,
//! in inches: 0.039, in µm: 10³; load in kN read as N: 10³), and so does the record of
//! another specimen or a config of another one (the a₀ = 50 mm record against the
//! a₀ = 80 mm config: ρ = 0.33). A load in lbf read as N (ρ = 4.45) is inside: not every
//! unit error can be told from the physics. Inside the window, ρ outside **[0.8, 1.25]** is
//! a warning: a 25 % compliance error is what a 25 % modulus error makes, which the fit
//! would absorb into K₀ and τ_cr. The shipped synthetic records give ρ = 1.04–1.08
//! (mode I, a₀ = 50 mm; mode II, a₀ = 80 mm), the measured `hartlen_dcb` records with the
//! nominal modulus 0.6 (a warning).
use serde::Serialize;

use super::{initial_line, Beam, TestRecords};

/// Largest F_II share of a mode I record, smallest of a mode II one.
const MODE_SHARE: f64 = 0.05;
/// The error window of ρ (module doc).
pub const RATIO_ERROR: [f64; 2] = [0.4, 6.0];
/// The warning margin of ρ (module doc).
pub const RATIO_WARNING: [f64; 2] = [0.8, 1.25];
/// The load window of the initial line, fractions of the peak (the toe window's default).
const WINDOW: [f64; 2] = [0.10, 0.50];

/// The loading mode of a record or a specimen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadingMode {
    /// Pure mode I (F₁ = F₂; R = 1).
    ModeI,
    /// Pure mode II (F₂ = −F₁; R = −1).
    ModeII,
    /// Mixed mode.
    Mixed,
}

impl LoadingMode {
    /// The mode of a specimen driven at displacement ratio R = Δδ₁/Δδ₂.
    pub fn of_ratio(r: f64) -> Self {
        if r == 1.0 {
            LoadingMode::ModeI
        } else if r == -1.0 {
            LoadingMode::ModeII
        } else {
            LoadingMode::Mixed
        }
    }

    /// The mode of a record by its F_II share s (module doc), and s.
    pub fn of_records(rec: &TestRecords) -> (Self, f64) {
        let (mut i, mut ii) = (0.0, 0.0);
        for (f1, f2) in rec.load1.iter().zip(&rec.load2) {
            i += (0.5 * (f1 + f2)).abs();
            ii += (0.5 * (f1 - f2)).abs();
        }
        let s = if i + ii > 0.0 { ii / (i + ii) } else { 0.0 };
        let mode = if s < MODE_SHARE {
            LoadingMode::ModeI
        } else if s > 1.0 - MODE_SHARE {
            LoadingMode::ModeII
        } else {
            LoadingMode::Mixed
        };
        (mode, s)
    }

    /// "mode I", "mode II", "mixed-mode".
    pub fn name(&self) -> &'static str {
        match self {
            LoadingMode::ModeI => "mode I",
            LoadingMode::ModeII => "mode II",
            LoadingMode::Mixed => "mixed-mode",
        }
    }
}

/// Williams' crack-length correction of isotropic arms, Δ = χ h (module doc) \[mm\].
///
/// * `h` — arm thickness \[mm\] (> 0); `nu` — Poisson's ratio (0 ≤ ν < 0.5).
///
/// # References
/// Williams (1989), as in ISO 25217 / ASTM D5528 for the corrected beam theory.
pub fn williams_delta(h: f64, nu: f64) -> f64 {
    let e_over_g = 2.0 * (1.0 + nu);
    let gamma = 1.18 * e_over_g;
    h * (e_over_g / 11.0).sqrt() * (3.0 - 2.0 * (gamma / (1.0 + gamma)).powi(2))
}

/// Williams' crack-length correction of orthotropic arms \[mm\]:
///
/// ```text
/// Δ = χ h,  χ = √( E₁₁/(11 G₁₃) · (3 − 2 (Γ/(1+Γ))²) ),  Γ = 1.18 √(E₁₁ E₂₂) / G₁₃
/// ```
/// with E₁₁ along the arm, E₂₂ transverse and G₁₃ the through-thickness shear modulus (in
/// czm-fit's axes E₁, E₂, G₁₂). The square root covers the product: isotropic constants
/// (E/G = 2.6) then give χ = 0.66, Kanninen's beam-on-foundation 0.64 plus shear, the
/// isotropic value of the standards; the SSPH model of a stiff-interface laminate DCB agrees
/// within 0.5 % in compliance (tests/integration.rs), the form without the outer root (χ
/// = 1.37 for this laminate) is 7 % off. [`williams_delta`] keeps that other form (0.91 h) for
/// the isotropic plausibility check, whose window absorbs it (docs/composites.md).
///
/// * `h` — arm thickness \[mm\]; `e11`, `e22`, `g13` \[MPa\], all > 0.
///
/// # References
/// Williams (1989), the χ of ISO 15024 and Hashemi, Kinloch & Williams (1990) for
/// unidirectional laminates.
pub fn williams_delta_orthotropic(h: f64, e11: f64, e22: f64, g13: f64) -> f64 {
    let gamma = 1.18 * (e11 * e22).sqrt() / g13;
    h * (e11 / (11.0 * g13) * (3.0 - 2.0 * (gamma / (1.0 + gamma)).powi(2))).sqrt()
}

/// Beam-theory compliance δ₁/F₁ of a DCB in pure mode II (module doc) \[mm/N\].
///
/// * `beam` — B, h and E′; `a` — crack length from the load line \[mm\]; `delta` — Δ \[mm\];
///   `free_length` — L, load line to the clamp \[mm\] (L > a).
pub fn mode_ii_compliance(beam: &Beam, a: f64, delta: f64, free_length: f64) -> f64 {
    let a_eff = a + 0.42 * delta;
    (3.0 * a_eff.powi(3) + free_length.powi(3)) / (beam.modulus * beam.width * beam.arm_thickness.powi(3))
}

/// The initial line of a record as a specimen of `mode` loads it (module doc): returns the
/// fitted compliance C_rec \[mm/N\], its R² and the rows used, or `None` without a line.
pub fn record_initial_compliance(rec: &TestRecords, mode: LoadingMode) -> Option<(f64, f64, usize)> {
    let (load, travel): (Vec<f64>, &[f64]) = match mode {
        LoadingMode::ModeII => (rec.load1.clone(), &rec.delta1),
        _ => (
            rec.load1.iter().zip(&rec.load2).map(|(a, b)| 0.5 * (a + b)).collect(),
            &rec.opening,
        ),
    };
    let peak = load.iter().copied().fold(0.0, f64::max);
    let (fit, rows) = initial_line(&load, travel, initial_window(rec).map(|f| f * peak));
    fit.map(|f| (f.slope, f.r2, rows))
}

/// The load window, as fractions of the peak, of the initial line of
/// [`record_initial_compliance`]: the cleaned record's (`--toe steepest` sets it), 10–50 %
/// otherwise.
pub fn initial_window(rec: &TestRecords) -> [f64; 2] {
    rec.initial_window.unwrap_or(WINDOW)
}

/// What ρ says (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RatioVerdict {
    /// Within the warning margin.
    Plausible,
    /// Inside the error window, outside the margin.
    Warning,
    /// Outside the error window.
    Implausible,
}

impl RatioVerdict {
    /// The verdict on ρ.
    pub fn of(ratio: f64) -> Self {
        let inside = |[lo, hi]: [f64; 2]| ratio >= lo && ratio <= hi;
        if !inside(RATIO_ERROR) {
            RatioVerdict::Implausible
        } else if !inside(RATIO_WARNING) {
            RatioVerdict::Warning
        } else {
            RatioVerdict::Plausible
        }
    }
}

/// The likely cause of ρ outside the error window, in words: a unit factor when ρ is near
/// one (within 30 %); else the factors that would bring ρ into the error window (a config
/// whose modulus is off besides, as a nominal one can be by 2×), nearest first, beside
/// another specimen or config.
pub fn likely_cause(ratio: f64) -> String {
    const UNITS: [(f64, &str); 5] = [
        (1e-3, "the opening in m read as mm (map it as opening=COLUMN:m)"),
        (0.1, "the opening in cm read as mm (opening=COLUMN:cm)"),
        (1.0 / 25.4, "the opening in inches read as mm (opening=COLUMN:in)"),
        (
            1e3,
            "the load in kN read as N (load=COLUMN:kN), or the opening in µm read as mm (opening=COLUMN:µm)",
        ),
        (1e6, "the opening in µm and the load in kN, both read as mm and N"),
    ];
    let distance = |f: f64| (ratio / f).ln().abs();
    if let Some((f, what)) = UNITS.iter().find(|(f, _)| distance(*f) < 1.3f64.ln()) {
        return format!("ρ ≈ {f:.3e}: likely {what}; check the --columns units");
    }
    let mut possible: Vec<&(f64, &str)> = (UNITS.iter())
        .filter(|(f, _)| ratio / f >= RATIO_ERROR[0] && ratio / f <= RATIO_ERROR[1])
        .collect();
    possible.sort_by(|a, b| distance(a.0).total_cmp(&distance(b.0)));
    let units: Vec<String> = (possible.iter())
        .map(|(f, what)| format!("{what}, which would leave ρ = {:.3}", ratio / f))
        .collect();
    let specimen = "the record of another specimen, or a config of another specimen (a₀, h, B, E)";
    if units.is_empty() {
        format!("no unit factor explains it: likely {specimen}")
    } else {
        format!(
            "possibly {} (a config's modulus off as well), or {specimen}",
            units.join("; or ")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduction::records::tests::records;

    #[test]
    fn williams_delta_of_isotropic_arms_is_0_91_h() {
        assert!((williams_delta(12.7, 0.33) / 12.7 - 0.9096).abs() < 1e-3);
        assert!((williams_delta(10.0, 0.3) / 10.0 - 0.9055).abs() < 1e-3);
        // the orthotropic form with isotropic constants (ν = 0.3): Γ = 3.068,
        // χ = √(2.6/11 · 1.8624) = 0.6635, Kanninen's 0.64 plus shear
        let e = 70_000.0;
        let ortho = williams_delta_orthotropic(10.0, e, e, e / 2.6);
        assert!((ortho / 10.0 - 0.6635).abs() < 1e-4, "{ortho}");
        // the laminate of ../shared/data/real/hartlen_dcb, nominal constants: Γ = 5.6005,
        // χ = √(19300/(11 · 2288) · 1.56024) = 1.0938, Δ = 2.953 mm
        let d = williams_delta_orthotropic(2.7, 19_300.0, 6110.0, 2288.0);
        assert!((d - 2.9533).abs() < 1e-3, "{d}");
    }

    #[test]
    fn a_beam_theory_record_has_ratio_one_and_unit_errors_leave_the_window() {
        let beam = Beam::new(25.4, 12.7, 78_554.6).unwrap();
        let c = beam.compliance(50.0, 11.55);
        let p: Vec<f64> = (0..=40).map(|j| 2.5 * j as f64).collect();
        let d: Vec<f64> = p.iter().map(|x| c * x).collect();
        let rec = records(&d, &p, &vec![None; p.len()]);
        assert_eq!(LoadingMode::of_records(&rec), (LoadingMode::ModeI, 0.0));
        let (got, r2, rows) = record_initial_compliance(&rec, LoadingMode::ModeI).unwrap();
        assert!(
            (got / c - 1.0).abs() < 1e-12 && r2 > 0.999_999 && rows == 17,
            "{got} {rows}"
        );
        assert_eq!(RatioVerdict::of(got / c), RatioVerdict::Plausible);
        for (factor, says) in [(1e-3, ":m"), (1e3, ":kN"), (1.0 / 25.4, ":in"), (0.1, ":cm")] {
            assert_eq!(RatioVerdict::of(factor), RatioVerdict::Implausible, "{factor}");
            assert!(
                likely_cause(factor).contains(says),
                "{factor}: {}",
                likely_cause(factor)
            );
        }
        // the a₀ = 50 mm specimen's compliance against an a₀ = 80 mm config
        let other = c / beam.compliance(80.0, 11.55);
        assert_eq!(RatioVerdict::of(other), RatioVerdict::Implausible, "{other}");
        assert!(likely_cause(other).contains("another specimen"));
        // kN read as N on a config whose modulus is 2.19× off (ρ = 457): named as possible
        let e = likely_cause(457.0);
        assert!(
            e.contains("possibly the load in kN") && e.contains("ρ = 0.457") && e.contains("another specimen"),
            "{e}"
        );
        assert_eq!(RatioVerdict::of(0.6), RatioVerdict::Warning);
        assert_eq!(RatioVerdict::of(1.2), RatioVerdict::Plausible);
    }

    #[test]
    fn mode_shares_tell_the_modes_apart() {
        let p = [0.0, 1.0, 2.0];
        let mut rec = records(&[0.0, 0.1, 0.2], &p, &[None; 3]);
        rec.load2 = p.iter().map(|x| -x).collect();
        assert_eq!(LoadingMode::of_records(&rec), (LoadingMode::ModeII, 1.0));
        rec.load2 = p.iter().map(|x| -0.5 * x).collect();
        assert_eq!(LoadingMode::of_records(&rec).0, LoadingMode::Mixed);
        assert_eq!(LoadingMode::of_ratio(-1.0), LoadingMode::ModeII);
        assert_eq!(LoadingMode::of_ratio(-2.0), LoadingMode::Mixed);
    }
}
