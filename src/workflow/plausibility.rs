//! The plausibility check of a job's record against its specimen, before any forward run
//! (the rules and their window: `czm_fit::reduction::plausibility`; docs/records.md).
//!
//! ```text
//! record (cleaned) + DcbConfig ─► mode of the record (F_II share) = mode of the specimen (R)?
//!                              ─► ρ = C_rec / C_beam(a₀, Δ, B, h, E′)   (R = ±1)
//!                              ─► error outside [0.4, 6], warning outside [0.8, 1.25]
//!                              ─► mode I: last load ≥ 95 % of the peak? warning (little growth)
//!                              ─► first crack length ≠ a₀ (> 0.5 mm)? warning (a copied config)
//! ```
//! Every command that fits or compares a record with a specimen makes it (fit, sweep,
//! `simulate --reference`, `fit-mode2`). With `skip` (`--skip-plausibility`) the check
//! still runs and is reported, but what would be an error is a warning.
use std::path::Path;

use serde::Serialize;

use super::WorkflowError;
use crate::reduction::{
    initial_window, likely_cause, mode_ii_compliance, record_initial_compliance, LoadingMode, RatioVerdict,
    TestRecords, RATIO_ERROR, RATIO_WARNING,
};
use crate::specimen::DcbConfig;

/// A mode I record whose last load is at least this fraction of its peak ends before its
/// crack has grown much: a DCB's load falls as the crack grows (P ∝ 1/(a + Δ) at constant
/// G), so 95 % is at most about 5 % of a + Δ (2 mm on a 40 mm crack). The check warns.
pub const ENDS_NEAR_PEAK: f64 = 0.95;

/// The initial compliance of a record against beam theory.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComplianceCheck {
    /// C_rec: slope of the initial line \[mm/N\] (opening per F_I; δ₁ per F₁ in mode II).
    pub record_mm_per_n: f64,
    /// R² of the initial line.
    pub r2: f64,
    /// Rows of the initial line.
    pub rows: usize,
    /// Its load window, fractions of the peak (the toe's line with `--toe steepest`).
    pub window: [f64; 2],
    /// C of beam theory for the specimen \[mm/N\].
    pub beam_mm_per_n: f64,
    /// Δ used \[mm\].
    pub delta_mm: f64,
    /// `config` (specimen.crack_correction_mm) or `williams` (the isotropic estimate).
    pub delta_from: &'static str,
    /// ρ = C_rec / C.
    pub ratio: f64,
    /// What ρ says.
    pub verdict: RatioVerdict,
}

/// The record against the specimen: `plausibility` in a command's JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecordCheck {
    /// The record's mode by its F_II share.
    pub record_mode: LoadingMode,
    /// s = Σ|F_II| / Σ(|F_I| + |F_II|).
    pub mode_ii_share: f64,
    /// The specimen's mode by its R.
    pub specimen_mode: LoadingMode,
    /// The compliance check (none for a mixed-mode specimen, or without an initial line).
    pub compliance: Option<ComplianceCheck>,
    /// Asked to turn errors into warnings (`--skip-plausibility`).
    pub skipped: bool,
    /// What the check warns about, in words.
    pub warnings: Vec<String>,
    /// Which of `warnings` says that the config's modulus is likely off.
    #[serde(skip)]
    modulus_warning: Option<usize>,
}

impl RecordCheck {
    /// The check of a job that calibrates the specimen to this record (`--calibrate`): the
    /// warning that the config's modulus is likely off is what the calibration answers, so
    /// it says so instead of pointing to `czm-fit calibrate`.
    pub(crate) fn answered_by_calibration(&mut self) {
        if let (Some(i), Some(c)) = (self.modulus_warning, &self.compliance) {
            self.warnings[i] = format!(
                "the record's initial compliance is ρ = {:.3} times the beam theory's with the config's modulus: \
                 the fit calibrates the specimen to the record (--calibrate)",
                c.ratio
            );
        }
    }
}

/// The initial compliance of `rec` against the beam theory of `cfg`, for a mode I or a
/// mode II specimen.
fn compliance(rec: &TestRecords, cfg: &DcbConfig, mode: LoadingMode) -> Result<Option<ComplianceCheck>, WorkflowError> {
    if mode == LoadingMode::Mixed {
        return Ok(None);
    }
    let Some((record_mm_per_n, r2, rows)) = record_initial_compliance(rec, mode) else {
        return Ok(None);
    };
    let g = &cfg.specimen;
    let beam = cfg.cbt_beam()?;
    let (delta_mm, delta_from) = match g.crack_correction_mm {
        Some(d) => (d, "config"),
        None => (cfg.williams_delta(), "williams"),
    };
    let beam_mm_per_n = match mode {
        LoadingMode::ModeII => {
            let free = cfg.modelled_length() - g.clamp_length_mm.unwrap_or(0.0);
            mode_ii_compliance(&beam, g.crack_length_mm, delta_mm, free)
        }
        _ => beam.compliance(g.crack_length_mm, delta_mm),
    };
    let ratio = record_mm_per_n / beam_mm_per_n;
    Ok(Some(ComplianceCheck {
        record_mm_per_n,
        r2,
        rows,
        window: initial_window(rec),
        beam_mm_per_n,
        delta_mm,
        delta_from,
        ratio,
        verdict: RatioVerdict::of(ratio),
    }))
}

/// The warning for a mode I record that ends at [`ENDS_NEAR_PEAK`] of its peak load or above
/// (a truncated file, or a test stopped at initiation), with the growth its crack column
/// measured, or without one the growth it can hold at most at constant G.
fn ends_near_peak(rec: &TestRecords, cfg: &DcbConfig) -> Option<String> {
    let load = |i: usize| 0.5 * (rec.load1[i] + rec.load2[i]);
    let last = load(rec.load1.len().checked_sub(1)?);
    let peak = (0..rec.load1.len()).map(load).fold(0.0, f64::max);
    if !(peak > 0.0 && last >= ENDS_NEAR_PEAK * peak) {
        return None;
    }
    let measured = rec.crack_length.iter().flatten();
    let growth = measured.clone().last().zip(measured.clone().next()).map(|(l, f)| l - f);
    if let Some(g) = growth.filter(|&g| g > 0.0) {
        // a rising R-curve keeps the load up while the crack grows: the crack column says how far
        return Some(format!(
            "the record ends at {:.0} % of its peak load ({last:.4} of {peak:.4} N), after {g:.2} mm of crack growth \
             (its crack column): it says nothing of the law past its peak (see the fit's intervals); a truncated \
             file?",
            100.0 * last / peak
        ));
    }
    let a = cfg.specimen.crack_length_mm + cfg.specimen.crack_correction_mm.unwrap_or_else(|| cfg.williams_delta());
    Some(format!(
        "the record ends at {:.0} % of its peak load ({last:.4} of {peak:.4} N): a DCB's load falls as its crack \
         grows (P ∝ 1/(a + Δ) at constant G), so it holds at most about {:.2} mm of crack growth and says little \
         of the law's toughness (see the fit's intervals); a truncated file, or a test stopped at initiation?",
        100.0 * last / peak,
        a * (peak / last - 1.0)
    ))
}

/// Checks the cleaned record `rec` of `file` against the specimen `cfg` that `command`
/// fits or compares it with (module doc).
///
/// # Errors
/// [`WorkflowError::Implausible`] (unless `skip`) for a record of another mode than the
/// specimen, or an initial compliance outside the error window, each naming what it found,
/// what is allowed and the likely cause; [`WorkflowError::Reduction`] for a config whose
/// beam is invalid.
pub(crate) fn check_record(
    file: &Path,
    rec: &TestRecords,
    cfg: &DcbConfig,
    command: &str,
    skip: bool,
) -> Result<RecordCheck, WorkflowError> {
    let mut check = check_mode_and_compliance(file, rec, cfg, command, skip)?;
    check.warnings.extend(initial_crack_mismatch(rec, cfg));
    if check.record_mode == LoadingMode::ModeI && check.specimen_mode == LoadingMode::ModeI {
        check.warnings.extend(ends_near_peak(rec, cfg));
    }
    Ok(check)
}

/// The record's first crack length and the config's a₀ may differ by this much \[mm\]
/// before the check warns: P ∝ 1/(a₀ + Δ) before growth, so 0.5 mm moves the peak load by
/// about 1 % on the 40–50 mm cracks of DCB tests.
pub const INITIAL_CRACK_TOLERANCE_MM: f64 = 0.5;

/// The warning for a crack column whose first measured value is below one arm thickness: a
/// DCB's initial crack is many arm thicknesses long (ASTM D5528: about 50 mm on 1.5–2.5 mm
/// arms), so the column likely holds the extension a − a₀, and every CBT quantity that uses
/// a (Δ, G) is off by a₀. `reduce` and the checks of a record against a config make it.
pub(crate) fn crack_extension(rec: &TestRecords, arm_thickness: f64) -> Option<String> {
    let (k, a) = (rec.crack_length.iter().enumerate()).find_map(|(k, a)| a.map(|a| (k, a)))?;
    (a < arm_thickness).then(|| {
        format!(
            "the crack column starts at {a} mm (line {}), less than one arm thickness ({arm_thickness} mm): the \
             extension a − a₀ rather than the crack length a? Corrected beam theory and the models need a (add a₀ to the column)",
            rec.lines[k]
        )
    })
}

/// The warning for a record whose first measured crack length is not the config's a₀ (a copy
/// of another specimen's config whose a₀ was not changed): a₀ sets the peak load.
fn initial_crack_mismatch(rec: &TestRecords, cfg: &DcbConfig) -> Option<String> {
    let (row, a) = (rec.crack_length.iter().enumerate()).find_map(|(i, a)| a.map(|a| (i, a)))?;
    let a0 = cfg.specimen.crack_length_mm;
    if let Some(w) = crack_extension(rec, cfg.specimen.arm_thickness_mm) {
        return Some(w);
    }
    ((a - a0).abs() > INITIAL_CRACK_TOLERANCE_MM).then(|| {
        format!(
            "the record's first crack length is {a:.2} mm (line {}), the config's a₀ (specimen.crack_length_mm) {a0:.2} \
             mm: the peak load moves with a₀ (P ∝ 1/(a₀ + Δ)), so a model of the one does not predict the other; a config \
             copied from another specimen wants this one's a₀",
            rec.lines.get(row).copied().unwrap_or(0)
        )
    })
}

/// [`check_record`] but for the end of the record: its mode, and its initial compliance.
fn check_mode_and_compliance(
    file: &Path,
    rec: &TestRecords,
    cfg: &DcbConfig,
    command: &str,
    skip: bool,
) -> Result<RecordCheck, WorkflowError> {
    let (record_mode, share) = LoadingMode::of_records(rec);
    let specimen_mode = LoadingMode::of_ratio(cfg.specimen.ratio_r);
    let mut check = RecordCheck {
        record_mode,
        mode_ii_share: share,
        specimen_mode,
        compliance: None,
        skipped: skip,
        warnings: Vec::new(),
        modulus_warning: None,
    };
    let refuse = |check: &mut RecordCheck, why: String| {
        if skip {
            check.warnings.push(format!("plausibility (skipped): {why}"));
            Ok(())
        } else {
            Err(WorkflowError::Implausible {
                file: file.display().to_string(),
                why,
            })
        }
    };
    if record_mode != specimen_mode {
        let c = &rec.columns;
        let evidence = if c.load1 == c.load2 {
            format!("one load column, {}: F₁ = F₂, no mode II load", c.load1)
        } else {
            format!(
                "F_II is {:.0} % of the arm loads {}, {}",
                100.0 * share,
                c.load1,
                c.load2
            )
        };
        let why = format!(
            "the record looks like a {} record ({evidence}), but {command} fits a {} specimen \
             (specimen.ratio_r = {}); give a {} record, or the config of the record's specimen",
            record_mode.name(),
            specimen_mode.name(),
            cfg.specimen.ratio_r,
            specimen_mode.name()
        );
        refuse(&mut check, why)?;
        return Ok(check);
    }
    check.compliance = compliance(rec, cfg, specimen_mode)?;
    let Some(c) = check.compliance.clone() else {
        if specimen_mode != LoadingMode::Mixed {
            let [lo, hi] = initial_window(rec).map(|f| 100.0 * f);
            check.warnings.push(format!(
                "initial compliance not checked: fewer than 3 rows between {lo:.0} and {hi:.0} % of the peak load \
                 before it first passes {hi:.0} %"
            ));
        }
        return Ok(check);
    };
    let g = &cfg.specimen;
    let found = format!(
        "the record's initial compliance {:.4e} mm/N ({} rows between {:.0} and {:.0} % of the peak, R² {:.4}) \
         is ρ = {:.3} times the beam theory's {:.4e} mm/N of the specimen (a₀ {} mm, B {} mm, h {} mm, \
         E′ {:.0} MPa, Δ {:.2} mm from {})",
        c.record_mm_per_n,
        c.rows,
        100.0 * c.window[0],
        100.0 * c.window[1],
        c.r2,
        c.ratio,
        c.beam_mm_per_n,
        g.crack_length_mm,
        g.width_mm,
        g.arm_thickness_mm,
        cfg.cbt_beam()?.modulus,
        c.delta_mm,
        if c.delta_from == "config" {
            "the config"
        } else {
            "Williams' estimate"
        }
    );
    match c.verdict {
        RatioVerdict::Implausible => {
            let why = format!(
                "{found}; allowed {} ≤ ρ ≤ {} (what the modulus and the crack-length correction can explain, \
                 docs/records.md); {}",
                RATIO_ERROR[0],
                RATIO_ERROR[1],
                likely_cause(c.ratio)
            );
            refuse(&mut check, why)?;
        }
        RatioVerdict::Warning => {
            check.modulus_warning = Some(check.warnings.len());
            check.warnings.push(format!(
                "{found}: outside {}–{}; the config's modulus (or a₀) is likely off (ρ = 1 at E ≈ {:.0} MPa): \
                 `czm-fit calibrate` fits the modulus to the record",
                RATIO_WARNING[0],
                RATIO_WARNING[1],
                cfg.adherend.axial_modulus() / c.ratio
            ))
        }
        RatioVerdict::Plausible => {}
    }
    Ok(check)
}

/// The warning for a specimen loaded in mode II (ratio_r ≠ 1) whose config does not give the
/// mode II parameters ([`DcbConfig::mode_ii_defaulted`]): the mode I values stand in, and in a
/// mode I fit move with the fitted ones. None when it gives them all, or in pure mode I.
pub(crate) fn mode_ii_default_warning(cfg: &DcbConfig) -> Option<String> {
    let defaulted = cfg.mode_ii_defaulted();
    (!defaulted.is_empty()).then(|| {
        format!(
            "the specimen is loaded in mode II too (ratio_r = {}) and the config does not give {}: the mode I \
             values stand in for them (and move with them in a fit); give them, or a fit_mode2.json to simulate --params",
            cfg.specimen.ratio_r,
            defaulted.join(", ")
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::read_curve_records_with;
    use crate::reduction::{williams_delta, CleaningOptions};

    /// The DCB case of the `hartlen_dcb` laminate (README: B 25, h 2.7, L 123) at a₀ and
    /// the nominal E_L 19.3 GPa, plane strain as the forward model runs it.
    fn hartlen(a0: f64) -> DcbConfig {
        let text = format!(
            "[specimen]\narm_thickness_mm = 2.7\nwidth_mm = 25.0\nlength_mm = 123.0\nload_line_mm = 5.0\n\
             crack_length_mm = {a0}\n[adherend]\ne = 19300.0\nnu = 0.3\n[cohesive]\ntau_mpa = 5.0\n\
             k0_n_per_mm3 = 10000.0\ng_ic_n_per_mm = 1.0\n[discretization]\nadherend = [2.0, 0.9]\n\
             cohesive = 0.25\n[loading]\nmax_opening_mm = 20.0\nsteps = 200\n"
        );
        toml::from_str(&text).unwrap()
    }

    #[test]
    fn the_measured_records_pass_with_a_modulus_warning_and_have_no_spike() {
        const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/real/hartlen_dcb");
        if !Path::new(DIR).is_dir() {
            eprintln!("skipped: {DIR} is absent (the measured records are not part of a clone)");
            return;
        }
        let format = crate::io::RecordFormat::with_columns("opening=Disp,load=Force,crack=CrackExt".parse().unwrap());
        for (name, a0) in [("DCB-01", 37.64), ("DCB-06", 41.53), ("DCB-09", 41.25)] {
            let path = Path::new(DIR).join(format!("{name}_Toughness.csv"));
            let raw = read_curve_records_with(&path, &format).unwrap();
            let (clean, receipt) = raw[0].cleaned(&CleaningOptions::default()).unwrap();
            assert!(receipt.spikes.is_empty(), "{}", receipt.summary());
            let check = check_record(&path, &clean.records, &hartlen(a0), "the mode I fit", false).unwrap();
            let c = check.compliance.as_ref().unwrap();
            println!("{name}: ρ = {:.3} (C {:.4e} mm/N)", c.ratio, c.record_mm_per_n);
            // the records imply about twice the nominal modulus: ρ near 1/2, inside the window
            assert_eq!(c.verdict, RatioVerdict::Warning, "{name}: {c:?}");
            assert!(check.warnings[0].contains("czm-fit calibrate"), "{:?}", check.warnings);
        }
    }

    #[test]
    fn a_first_crack_length_below_one_arm_thickness_is_named_an_extension() {
        let cfg = hartlen(40.0);
        let crack = |a: f64| {
            let d: Vec<f64> = (1..=20).map(|j| 0.1 * j as f64).collect();
            let p: Vec<f64> = d.iter().map(|x| 10.0 * x).collect();
            crate::reduction::records::tests::records(&d, &p, &vec![Some(a); 20])
        };
        let w = initial_crack_mismatch(&crack(0.3), &cfg).unwrap();
        assert!(w.contains("the extension a − a₀"), "{w}");
        let w = initial_crack_mismatch(&crack(37.0), &cfg).unwrap();
        assert!(w.contains("the config's a₀") && !w.contains("extension"), "{w}");
        assert!(initial_crack_mismatch(&crack(40.2), &cfg).is_none());
    }

    #[test]
    fn skip_turns_the_refusal_into_a_warning() {
        let mut cfg = hartlen(40.0);
        let beam = cfg.cbt_beam().unwrap();
        let c = beam.compliance(40.0, williams_delta(2.7, 0.3));
        let p: Vec<f64> = (0..=20).map(|j| 5.0 * j as f64).collect();
        // an opening written in m and read as mm
        let d: Vec<f64> = p.iter().map(|x| 1e-3 * c * x).collect();
        let rec = TestRecords {
            specimen: "m".into(),
            source: "m.csv".into(),
            lines: (2..23).collect(),
            delta1: d.iter().map(|x| 0.5 * x).collect(),
            opening: d,
            load1: p.clone(),
            load2: p,
            crack_length: vec![None; 21],
            columns: crate::reduction::ColumnNames::mode_i(),
            initial_window: None,
        };
        let e = check_record(Path::new("m.csv"), &rec, &cfg, "the mode I fit", false)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("m.csv: ") && e.contains("ρ = 0.001") && e.contains("opening=COLUMN:m"),
            "{e}"
        );
        let check = check_record(Path::new("m.csv"), &rec, &cfg, "the mode I fit", true).unwrap();
        assert!(check.skipped && check.warnings[0].starts_with("plausibility (skipped): "));
        // the same record against a mode II config: refused for its mode
        cfg.specimen.ratio_r = -1.0;
        let e = check_record(Path::new("m.csv"), &rec, &cfg, "fit-mode2", false)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("looks like a mode I record") && e.contains("fit-mode2"),
            "{e}"
        );
    }

    #[test]
    fn a_calibrating_job_says_its_calibration_answers_the_modulus_warning() {
        // a record half as compliant as beam theory: ρ = 0.5, a modulus warning
        let cfg = hartlen(40.0);
        let c = cfg.cbt_beam().unwrap().compliance(40.0, williams_delta(2.7, 0.3));
        let p: Vec<f64> = (0..=20).map(|j| 5.0 * j as f64).collect();
        let d: Vec<f64> = p.iter().map(|x| 0.5 * c * x).collect();
        let rec = TestRecords {
            specimen: "stiff".into(),
            source: "stiff.csv".into(),
            lines: (2..23).collect(),
            delta1: d.iter().map(|x| 0.5 * x).collect(),
            opening: d,
            load1: p.clone(),
            load2: p,
            crack_length: vec![None; 21],
            columns: crate::reduction::ColumnNames::mode_i(),
            initial_window: None,
        };
        let mut check = check_record(Path::new("stiff.csv"), &rec, &cfg, "the mode I fit", false).unwrap();
        assert_eq!(check.compliance.as_ref().unwrap().verdict, RatioVerdict::Warning);
        assert!(
            check.warnings.iter().any(|w| w.contains("`czm-fit calibrate`")),
            "{:?}",
            check.warnings
        );
        check.answered_by_calibration();
        // the ramp ends at its peak: the second warning
        assert_eq!(check.warnings.len(), 2);
        assert!(check.warnings[1].contains("ends at 100 %"), "{:?}", check.warnings);
        assert!(
            check.warnings[0].contains("ρ = 0.500") && check.warnings[0].contains("--calibrate"),
            "{:?}",
            check.warnings
        );
    }

    /// A record whose load falls after its peak as an LEFM crack's (P ∝ 1/(a + Δ)) passes;
    /// cut at 97 % of the peak on the falling branch it draws the warning, with the growth
    /// (a₀ + Δ)(P_max/P_last − 1) it can hold; a record cut on its rising branch too.
    #[test]
    fn a_record_that_ends_near_its_peak_is_warned_about() {
        let cfg = hartlen(40.0);
        let a = 40.0 + cfg.williams_delta();
        let c = |x: f64| cfg.cbt_beam().unwrap().compliance(x, cfg.williams_delta());
        // rising to 80 N at a₀, then crack growth at constant G: P ∝ 1/(a + Δ), δ = C(a) P
        let mut points: Vec<(f64, f64)> = (0..=16).map(|j| (c(40.0) * 5.0 * j as f64, 5.0 * j as f64)).collect();
        for j in 1..=40 {
            let grown = 40.0 + 0.5 * j as f64;
            let p = 80.0 * a / (grown + cfg.williams_delta());
            points.push((c(grown) * p, p));
        }
        let rec = |pts: &[(f64, f64)]| {
            let (d, p): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
            TestRecords {
                specimen: "lefm".into(),
                source: "lefm.csv".into(),
                lines: (2..2 + pts.len()).collect(),
                delta1: d.iter().map(|x| 0.5 * x).collect(),
                opening: d,
                load1: p.clone(),
                load2: p,
                crack_length: vec![None; pts.len()],
                columns: crate::reduction::ColumnNames::mode_i(),
                initial_window: None,
            }
        };
        let warned = |pts: &[(f64, f64)]| {
            let check = check_record(Path::new("lefm.csv"), &rec(pts), &cfg, "the mode I fit", true).unwrap();
            check.warnings.into_iter().find(|w| w.contains("ends at"))
        };
        assert_eq!(warned(&points), None, "the whole record");
        // the falling branch's first point below 97 % of the peak, and the rows up to it
        let cut = 17 + points[17..].iter().position(|&(_, p)| p < 0.97 * 80.0).unwrap();
        let (_, last) = points[cut - 1];
        let w = warned(&points[..cut]).expect("cut near its peak");
        let growth = a * (80.0 / last - 1.0);
        assert!(w.contains(&format!("about {growth:.2} mm")), "{w}");
        let w = warned(&points[..10]).expect("cut on the rising branch");
        assert!(w.contains("ends at 100 %") && w.contains("about 0.00 mm"), "{w}");
    }
}
