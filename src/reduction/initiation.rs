//! The initiation value of a resistance curve, beside its plateau (propagation) value.
//!
//! ```text
//! VIS (first growth):  the first record with a > a₀ (the first crack growth the crack-length
//!                      record shows); G_init = q there (q = G_I, G_II or G_I + G_II as the plateau)
//! 5 %/Max (ASTM D5528): initial line δ = s + C₀ F_I over the rows before F_I first exceeds
//!                      0.50 F_max with F_I ≥ 0.10 F_max (the toe left out; the record's
//!                      `initial_window` instead when its cleaning found one); the 5 %-offset line
//!                      δ = s + 1.05 C₀ F_I; the point is the first row after the window with
//!                      δ − s ≥ 1.05 C₀ F_I, or the maximum-load row if that comes first;
//!                      G_I there (Eq. 3.2) with the crack length of the last record with one
//!                      at or before the row (a₀ before the first). Mode I records only.
//! ```
//! For a trilinear (bridging) law G₁ ≈ G_init (the tip part is spent when the crack starts to
//! grow) and G₁ + G₂ ≈ the plateau (the bridging zone is fully developed).
use serde::{Deserialize, Serialize};

use super::cbt::{partition, Beam, GiMethod};
use super::compliance::initial_line;
use super::records::TestRecords;

/// Fractions of the maximum F_I bounding the initial line of the 5 % offset rule (the
/// plausibility check's window: the lower end keeps a soft toe out).
pub const INITIAL_WINDOW: [f64; 2] = [0.10, 0.50];

/// Compliance increase of the offset line of ASTM D5528.
pub const OFFSET: f64 = 0.05;

/// The rule the summary states.
pub const INITIATION_RULE: &str = "first_growth (VIS): q at the first record with crack length > a0; \
offset_5pct (ASTM D5528 5 %/Max, mode I): initial line d = s + C0 F over 0.10-0.50 F_max before F first \
exceeds 0.50 F_max, first row after it with d - s >= 1.05 C0 F or the max-load row if earlier, G_I there \
with the last measured crack length";

/// One initiation point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InitiationPoint {
    /// Line in the source file.
    pub line: usize,
    /// Crack length used \[mm\].
    pub crack_length_mm: f64,
    /// Opening δ₁ + δ₂ \[mm\].
    pub opening_mm: f64,
    /// F_I \[N\].
    pub load_n: f64,
    /// G at the point \[N/mm\].
    pub g_n_per_mm: f64,
}

/// Which of the two 5 %/Max points was taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OffsetPoint {
    /// The 5 % offset line's intersection.
    Offset,
    /// The maximum load (reached before the intersection).
    MaxLoad,
}

/// The ASTM D5528 5 %/Max initiation point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OffsetInitiation {
    /// The point.
    pub point: InitiationPoint,
    /// Offset or maximum load.
    pub which: OffsetPoint,
    /// Initial compliance C₀ \[mm/N\].
    pub initial_compliance_mm_per_n: f64,
}

/// The initiation values of a specimen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Initiation {
    /// VIS: the first record with crack growth.
    pub first_growth: InitiationPoint,
    /// 5 %/Max (mode I records with an initial line; None otherwise).
    pub offset_5pct: Option<OffsetInitiation>,
}

/// The 5 %/Max point of mode I records `rec` (module doc) with Δ `delta` and the G_I formula
/// `method`, or None when no initial line of positive slope can be fitted over the window.
pub fn offset_initiation(rec: &TestRecords, beam: &Beam, method: GiMethod, delta: f64) -> Option<OffsetInitiation> {
    let load: Vec<f64> = (0..rec.len())
        .map(|j| partition(rec.load1[j], rec.load2[j]).0)
        .collect();
    let peak = (0..load.len()).reduce(|a, b| if load[b] > load[a] { b } else { a })?;
    let f_max = load[peak];
    let window = rec.initial_window.unwrap_or(INITIAL_WINDOW).map(|f| f * f_max);
    let (line, _) = initial_line(&load[..=peak], &rec.opening[..=peak], window);
    let line = line?;
    let (s, c0) = (line.intercept, line.slope);
    let after = load.iter().position(|&p| p > window[1]).unwrap_or(peak);
    let offset = (after..=peak).find(|&j| rec.opening[j] - s >= (1.0 + OFFSET) * c0 * load[j]);
    let (j, which) = match offset {
        Some(j) if j < peak => (j, OffsetPoint::Offset),
        _ => (peak, OffsetPoint::MaxLoad),
    };
    let a = (0..=j)
        .rev()
        .find_map(|i| rec.crack_length[i])
        .or_else(|| rec.crack_length.iter().find_map(|a| *a))?;
    Some(OffsetInitiation {
        point: InitiationPoint {
            line: rec.lines[j],
            crack_length_mm: a,
            opening_mm: rec.opening[j],
            load_n: load[j],
            g_n_per_mm: beam.g_i(method, load[j], rec.opening[j], a, delta),
        },
        which,
        initial_compliance_mm_per_n: c0,
    })
}

#[cfg(test)]
mod tests {
    use super::super::records::tests::records;
    use super::super::{reduce_specimen, ReductionOptions};
    use super::*;

    fn beam() -> Beam {
        Beam::new(25.0, 2.7, 30_000.0).unwrap()
    }

    /// A beam-theory R-curve record: linear loading at a₀ = 40 mm (40 rows) to the load of
    /// G(a₀) = g0, then growth in 0.5 mm steps with G(a) = g_plateau − (g_plateau − g0)
    /// exp(−(a − a₀)/ℓ), F = √(G B E I)/(a + Δ), δ = C(a) F.
    fn r_curve_record(g0: f64, g_plateau: f64, ell: f64, delta: f64) -> (TestRecords, impl Fn(f64) -> f64) {
        let b = beam();
        let a0 = 40.0;
        let g = move |a: f64| g_plateau - (g_plateau - g0) * (-(a - a0) / ell).exp();
        let force = |a: f64| (g(a) * b.width * b.modulus * b.inertia()).sqrt() / (a + delta);
        let (mut d, mut f, mut crack) = (Vec::new(), Vec::new(), Vec::new());
        for i in 1..=40 {
            let p = force(a0) * i as f64 / 40.0;
            d.push(b.compliance(a0, delta) * p);
            f.push(p);
            crack.push(Some(a0));
        }
        for i in 1..=60 {
            let a = a0 + 0.5 * i as f64;
            d.push(b.compliance(a, delta) * force(a));
            f.push(force(a));
            crack.push(Some(a));
        }
        (records(&d, &f, &crack), g)
    }

    /// First growth: G at a₀ + 0.5 exactly (Δ recovered from exact records); 5 % offset: the
    /// first record with C(a)/C(a₀) = ((a+Δ)/(a₀+Δ))³ ≥ 1.05, G(a) there; the plateau near
    /// the R-curve's asymptote.
    #[test]
    fn a_rising_r_curve_gives_its_initiation_and_its_plateau() {
        let (g0, gp, ell, delta) = (0.35, 1.0, 4.0, 3.0);
        let (rec, g) = r_curve_record(g0, gp, ell, delta);
        let red = reduce_specimen(&rec, &beam(), &ReductionOptions::default()).unwrap();
        assert!((red.delta / delta - 1.0).abs() < 1e-9, "Δ {}", red.delta);
        let vis = red.initiation.first_growth;
        assert_eq!(vis.crack_length_mm, 40.5);
        assert!((vis.g_n_per_mm / g(40.5) - 1.0).abs() < 1e-9, "{vis:?}");
        let off = red.initiation.offset_5pct.unwrap();
        let a5 = (1..=60)
            .map(|i| 40.0 + 0.5 * i as f64)
            .find(|a| ((a + delta) / (40.0 + delta)).powi(3) >= 1.05 - 1e-12)
            .unwrap();
        assert_eq!(off.which, OffsetPoint::Offset, "{off:?}");
        assert_eq!(off.point.crack_length_mm, a5);
        assert!((off.point.g_n_per_mm / g(a5) - 1.0).abs() < 1e-9, "{off:?}");
        assert!((off.initial_compliance_mm_per_n / beam().compliance(40.0, delta) - 1.0).abs() < 1e-9);
        assert!(
            red.plateau_g_i.mean > 0.9 * gp && red.plateau_g_i.mean < gp,
            "{:?}",
            red.plateau_g_i
        );
        assert!(vis.g_n_per_mm < 0.5 * red.plateau_g_i.mean);
    }

    /// A flat R-curve: the load falls as soon as the crack grows, so the maximum load (the
    /// last linear row, G = G_c at a₀) comes before the 5 % offset.
    #[test]
    fn a_flat_r_curve_takes_the_maximum_load() {
        let (rec, _) = r_curve_record(0.5, 0.5, 4.0, 3.0);
        let red = reduce_specimen(&rec, &beam(), &ReductionOptions::default()).unwrap();
        let off = red.initiation.offset_5pct.unwrap();
        assert_eq!((off.which, off.point.crack_length_mm), (OffsetPoint::MaxLoad, 40.0));
        assert!((off.point.g_n_per_mm / 0.5 - 1.0).abs() < 1e-9, "{off:?}");
        assert!((red.initiation.first_growth.g_n_per_mm / 0.5 - 1.0).abs() < 1e-9);
    }
}
