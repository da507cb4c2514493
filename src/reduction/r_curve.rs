//! Reduction of one specimen: Δ, the resistance curve G(a) and the propagation plateau.
//!
//! ```text
//! a₀            = first measured crack length (the initial crack)
//! propagation   = records with a > a₀  (the crack has grown)
//! Δ             = from the C^{1/3}-against-a line over the propagation records (Fig. 2),
//!                 unless given (e.g. from a mode I test, as the paper does for mode II)
//! G_I, G_II, Ψ  = Eqs. 3.2–3.4 at every record with a crack length
//! plateau rule  : q = G_I (mode I), G_II (mode II), G_I + G_II (mixed);
//!                 m = median of q over the propagation records;
//!                 plateau = longest contiguous run of propagation records with
//!                 |q − m| ≤ band·m (band = 0.10, the paper's ±10 %; first run on ties),
//!                 at least 3 records
//! G_c           = mean of q over the plateau;  spread = max |q − mean| / mean
//! initiation    = q at the first propagation record (VIS), and the ASTM D5528 5 %/Max
//!                 point of mode I records (`initiation.rs`)
//! ```
use super::cbt::{mixity_deg, partition, Beam, GiMethod};
use super::compliance::{fit_crack_correction, CrackCorrection};
use super::initiation::{offset_initiation, Initiation, InitiationPoint};
use super::plateau::{plateau_run, Stats};
use super::records::TestRecords;
use super::ReductionError;

/// The loading mode of a specimen, from its propagation records.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// F_II = 0 (to 1e-9 of F_I) at every propagation record.
    ModeI,
    /// F_I = 0 (to 1e-9 of F_II) at every propagation record.
    ModeII,
    /// Anything else.
    Mixed,
}

/// Options of the reduction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReductionOptions {
    /// Formula for G_I.
    pub method: GiMethod,
    /// A given Δ \[mm\] instead of the fit (needed for mode II records).
    pub given_delta: Option<f64>,
    /// Half-width of the plateau band relative to the median. Requirement: 0 < band < 1.
    pub plateau_band: f64,
}

impl Default for ReductionOptions {
    fn default() -> Self {
        Self {
            method: GiMethod::Compliance,
            given_delta: None,
            plateau_band: 0.10,
        }
    }
}

/// One reduced record (a record with a crack length).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReducedPoint {
    /// Index of the record in [`TestRecords`].
    pub record: usize,
    /// Line in the source file.
    pub line: usize,
    /// Crack length a \[mm\].
    pub a: f64,
    /// Opening δ₁ + δ₂ \[mm\].
    pub opening: f64,
    /// F_I \[N\] (Eq. 3.1).
    pub f_i: f64,
    /// F_II \[N\] (Eq. 3.1).
    pub f_ii: f64,
    /// G_I \[N/mm\] (Eq. 3.2).
    pub g_i: f64,
    /// G_II \[N/mm\] (Eq. 3.3).
    pub g_ii: f64,
    /// Ψ \[degrees\] (Eq. 3.4).
    pub psi_deg: f64,
    /// a > a₀.
    pub propagating: bool,
    /// In the plateau.
    pub in_plateau: bool,
}

impl ReducedPoint {
    /// G_I + G_II \[N/mm\].
    pub fn g_total(&self) -> f64 {
        self.g_i + self.g_ii
    }
}

/// The reduction of one specimen.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecimenReduction {
    /// Specimen name.
    pub specimen: String,
    /// Source file.
    pub source: String,
    /// Loading mode.
    pub mode: Mode,
    /// Δ used \[mm\].
    pub delta: f64,
    /// The fit that gave Δ (`None` when Δ was given).
    pub fit: Option<CrackCorrection>,
    /// Crack lengths and compliances C = δ/F_I of the fit (for Fig. 2).
    pub fit_points: Vec<(f64, f64)>,
    /// Every record with a crack length.
    pub points: Vec<ReducedPoint>,
    /// Stats over the plateau of G_I, G_II, G_total and Ψ.
    pub plateau_g_i: Stats,
    /// See `plateau_g_i`.
    pub plateau_g_ii: Stats,
    /// See `plateau_g_i`.
    pub plateau_g_total: Stats,
    /// See `plateau_g_i`.
    pub plateau_psi_deg: Stats,
    /// Ψ over all propagation records.
    pub propagation_psi_deg: Stats,
    /// Number of plateau records.
    pub plateau_len: usize,
    /// The initiation values (first growth, 5 %/Max) beside the plateau.
    pub initiation: Initiation,
}

/// Reduces one specimen (module doc).
///
/// # Errors
/// Any [`TestRecords::validate`] error; [`ReductionError::TooFewPoints`] with fewer than
/// three propagation records; [`ReductionError::BadRecord`] where F_I ≤ 0 in the Δ fit;
/// [`ReductionError::ModeIINeedsDelta`]; [`ReductionError::NoPlateau`].
///
/// # References
/// §3.2, Eqs. 3.1–3.4, Fig. 2 (Tsai et al. 2014).
pub fn reduce_specimen(
    rec: &TestRecords,
    beam: &Beam,
    opts: &ReductionOptions,
) -> Result<SpecimenReduction, ReductionError> {
    beam.validate()?;
    if !(opts.plateau_band > 0.0 && opts.plateau_band < 1.0) {
        return Err(ReductionError::Requirement("0 < plateau_band < 1"));
    }
    if let Some(d) = opts.given_delta {
        if !d.is_finite() {
            return Err(ReductionError::Requirement("delta_mm finite"));
        }
    }
    rec.validate()?;
    let measured: Vec<usize> = (0..rec.len()).filter(|&j| rec.crack_length[j].is_some()).collect();
    let a_of = |j: usize| rec.crack_length[j].unwrap_or(f64::NAN);
    let a0 = measured.first().map(|&j| a_of(j)).unwrap_or(f64::NAN);
    let prop: Vec<usize> = measured.iter().copied().filter(|&j| a_of(j) > a0).collect();
    if prop.len() < 3 {
        return Err(ReductionError::TooFewPoints {
            file: rec.source.clone(),
            found: prop.len(),
        });
    }
    let loads: Vec<(f64, f64)> = prop.iter().map(|&j| partition(rec.load1[j], rec.load2[j])).collect();
    let max_i = loads.iter().map(|l| l.0.abs()).fold(0.0, f64::max);
    let max_ii = loads.iter().map(|l| l.1.abs()).fold(0.0, f64::max);
    let mode = if max_ii <= 1e-9 * max_i {
        Mode::ModeI
    } else if max_i <= 1e-9 * max_ii {
        Mode::ModeII
    } else {
        Mode::Mixed
    };
    let (delta, fit, fit_points) = match opts.given_delta {
        Some(d) => (d, None, Vec::new()),
        None => {
            if mode == Mode::ModeII {
                return Err(ReductionError::ModeIINeedsDelta {
                    file: rec.source.clone(),
                });
            }
            let mut pts = Vec::with_capacity(prop.len());
            for (&j, &(f_i, _)) in prop.iter().zip(&loads) {
                if f_i.is_nan() || f_i <= 0.0 {
                    let why = "F_I = (F₁+F₂)/2 > 0 for the compliance C = δ/F_I".to_string();
                    return Err(rec.bad(j, &rec.columns.load1, f_i, why));
                }
                pts.push((a_of(j), rec.opening[j] / f_i));
            }
            let (a, c): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
            let fit = fit_crack_correction(&rec.source, &a, &c)?;
            (fit.delta, Some(fit), pts)
        }
    };
    let mut points = Vec::with_capacity(measured.len());
    for &j in &measured {
        let a = a_of(j);
        if a + delta <= 0.0 {
            let why = format!("a + Δ > 0 (Δ = {delta} mm)");
            return Err(rec.bad(j, &rec.columns.crack_length, a, why));
        }
        let (f_i, f_ii) = partition(rec.load1[j], rec.load2[j]);
        let g_i = beam.g_i(opts.method, f_i, rec.opening[j], a, delta);
        let g_ii = beam.g_ii(f_ii, a, delta);
        let psi_deg = mixity_deg(g_i, g_ii);
        let line = rec.lines[j];
        let propagating = a > a0;
        points.push(ReducedPoint {
            record: j,
            line,
            a,
            opening: rec.opening[j],
            f_i,
            f_ii,
            g_i,
            g_ii,
            psi_deg,
            propagating,
            in_plateau: false,
        });
    }
    let quantity = |p: &ReducedPoint| match mode {
        Mode::ModeI => p.g_i,
        Mode::ModeII => p.g_ii,
        Mode::Mixed => p.g_total(),
    };
    let prop_idx: Vec<usize> = (0..points.len()).filter(|&k| points[k].propagating).collect();
    let q: Vec<f64> = prop_idx.iter().map(|&k| quantity(&points[k])).collect();
    let (start, len) = plateau_run(&q, opts.plateau_band);
    if len < 3 {
        return Err(ReductionError::NoPlateau {
            file: rec.source.clone(),
            longest: len,
            band: opts.plateau_band,
        });
    }
    for &k in &prop_idx[start..start + len] {
        points[k].in_plateau = true;
    }
    let first = &points[prop_idx[0]];
    let initiation = Initiation {
        first_growth: InitiationPoint {
            line: first.line,
            crack_length_mm: first.a,
            opening_mm: first.opening,
            load_n: first.f_i,
            g_n_per_mm: quantity(first),
        },
        offset_5pct: (mode == Mode::ModeI)
            .then(|| offset_initiation(rec, beam, opts.method, delta))
            .flatten(),
    };
    let pick = |f: &dyn Fn(&ReducedPoint) -> f64, only_plateau: bool| -> Stats {
        let v: Vec<f64> = points
            .iter()
            .filter(|p| p.propagating && (p.in_plateau || !only_plateau))
            .map(f)
            .collect();
        Stats::of(&v).unwrap_or(Stats {
            mean: f64::NAN,
            std: f64::NAN,
            min: f64::NAN,
            max: f64::NAN,
            spread_rel: f64::NAN,
        })
    };
    Ok(SpecimenReduction {
        specimen: rec.specimen.clone(),
        source: rec.source.clone(),
        mode,
        delta,
        fit,
        fit_points,
        plateau_g_i: pick(&|p| p.g_i, true),
        plateau_g_ii: pick(&|p| p.g_ii, true),
        plateau_g_total: pick(&|p| p.g_total(), true),
        plateau_psi_deg: pick(&|p| p.psi_deg, true),
        propagation_psi_deg: pick(&|p| p.psi_deg, false),
        plateau_len: len,
        initiation,
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::super::records::tests::records;
    use super::*;

    fn beam() -> Beam {
        Beam::new(25.4, 12.7, 76_000.0).unwrap()
    }

    /// Beam-theory mode I records at G (N/mm) and Δ (mm): a₀ then growth from 50 to 120.
    fn cbt_records(g: f64, delta: f64) -> TestRecords {
        let b = beam();
        let a: Vec<f64> = (0..30).map(|i| 50.0 + 2.5 * i as f64).collect();
        let f: Vec<f64> = a
            .iter()
            .map(|ai| (g * b.width * b.modulus * b.inertia()).sqrt() / (ai + delta))
            .collect();
        let d: Vec<f64> = a.iter().zip(&f).map(|(ai, fi)| b.compliance(*ai, delta) * fi).collect();
        let crack: Vec<Option<f64>> = a.iter().map(|x| Some(*x)).collect();
        records(&d, &f, &crack)
    }

    #[test]
    fn too_few_propagation_records_is_an_error() {
        let r = records(&[0.1, 0.2, 0.3], &[1.0, 2.0, 2.0], &[Some(5.0), Some(6.0), Some(7.0)]);
        let e = reduce_specimen(&r, &beam(), &ReductionOptions::default()).unwrap_err();
        assert!(matches!(e, ReductionError::TooFewPoints { found: 2, .. }), "{e}");
        assert!(
            e.to_string().contains("s.csv") && e.to_string().contains("crack_length_mm"),
            "{e}"
        );
    }

    #[test]
    fn negative_mode_i_load_in_fit_names_the_record() {
        let mut r = cbt_records(0.5, 10.0);
        r.load1[5] = -r.load1[5];
        r.load2[5] = -r.load2[5];
        let e = reduce_specimen(&r, &beam(), &ReductionOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 7") && e.contains("load_N") && e.contains("F_I"), "{e}");
    }

    #[test]
    fn bad_options_and_mode_ii_without_delta_are_errors() {
        let r = cbt_records(0.5, 10.0);
        let opts = ReductionOptions {
            plateau_band: 0.0,
            ..Default::default()
        };
        assert!(matches!(
            reduce_specimen(&r, &beam(), &opts),
            Err(ReductionError::Requirement(_))
        ));
        let mut m2 = r.clone();
        m2.load2 = m2.load1.iter().map(|v| -v).collect();
        let e = reduce_specimen(&m2, &beam(), &ReductionOptions::default()).unwrap_err();
        assert!(matches!(e, ReductionError::ModeIINeedsDelta { .. }));
        let given = ReductionOptions {
            given_delta: Some(10.0),
            ..Default::default()
        };
        let red = reduce_specimen(&m2, &beam(), &given).unwrap();
        assert_eq!(red.mode, Mode::ModeII);
        assert_eq!(red.plateau_psi_deg.mean, 90.0);
    }

    #[test]
    fn rising_curve_without_plateau_is_an_error() {
        assert_eq!(plateau_run(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.1), (2, 1));
        let mut r = cbt_records(0.5, 10.0);
        for (j, f) in r.load1.iter_mut().enumerate() {
            *f *= 1.3f64.powi(j as i32); // G grows ≥ 30 % per record under either formula
        }
        r.load2 = r.load1.clone();
        let given = ReductionOptions {
            given_delta: Some(10.0),
            ..Default::default()
        };
        let e = reduce_specimen(&r, &beam(), &given).unwrap_err();
        assert!(matches!(e, ReductionError::NoPlateau { .. }), "{e}");
    }

    #[test]
    fn beam_theory_records_give_back_delta_and_g() {
        let (g, delta) = (0.4663, 11.857);
        for method in [GiMethod::Modulus, GiMethod::Compliance] {
            let opts = ReductionOptions {
                method,
                ..Default::default()
            };
            let red = reduce_specimen(&cbt_records(g, delta), &beam(), &opts).unwrap();
            assert_eq!(red.mode, Mode::ModeI);
            assert!((red.delta / delta - 1.0).abs() <= 1e-9, "{}", red.delta);
            assert!((red.plateau_g_i.mean / g - 1.0).abs() <= 1e-9, "{:?}", red.plateau_g_i);
            assert!(red
                .points
                .iter()
                .filter(|p| p.propagating)
                .all(|p| (p.g_i / g - 1.0).abs() <= 1e-9));
            assert_eq!(red.plateau_len, 29);
            assert_eq!(red.fit.map(|f| f.line.n), Some(29));
            assert_eq!(red.plateau_g_ii.mean, 0.0);
        }
    }
}
