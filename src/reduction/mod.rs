//! Test-data reduction of DCB records with corrected beam theory (§3.2 of Tsai et al. 2014).
//!
//! ```text
//! Eq. 3.1   F_I = (F₁ + F₂)/2,  F_II = (F₁ − F₂)/2
//! Fig. 2    C = δ/F_I,  C^{1/3} = k (a + Δ)   (least squares; Δ = intercept/slope)
//! Eq. 3.2   G_I  = F_I² (a + Δ)² / (B E I),   I = B h³/12
//! Eq. 3.3   G_II = 9 F_II² (a + 0.42 Δ)² / (E B² h³)
//! Eq. 3.4   Ψ = atan √(G_II/G_I)
//! Eq. 6.1   G_total = [(1 − α)/G_Ic + α/G_IIc]^{-1},  α = tan²Ψ/(1 + tan²Ψ)
//! ```
//!
//! δ is the load-line opening δ₁ + δ₂ and E the modulus as given (E′ = E/(1−ν²) for
//! plane-strain data). The module is numerical only: it works on [`TestRecords`] (plain
//! vectors); reading files is `crate::io`'s job.
//!
//! Main entry points: [`clean_records`] (raw records to the loading envelope, with a
//! receipt), [`reduce_specimen`] (one specimen), [`pool`] (several of one mode),
//! [`Locus`] (Eq. 6.1).
//!
//! ```
//! use czm_fit::reduction::{reduce_specimen, Beam, ColumnNames, ReductionOptions, TestRecords};
//! // Beam-theory records of the paper's specimen at G = 0.4663 N/mm and Δ = 12 mm.
//! let beam = Beam::new(25.4, 12.7, 78_554.6).unwrap();
//! let a: Vec<f64> = (0..20).map(|i| 50.0 + 3.0 * i as f64).collect();
//! let f: Vec<f64> = a.iter().map(|x| (0.4663 * 25.4 * beam.modulus * beam.inertia()).sqrt() / (x + 12.0)).collect();
//! let rec = TestRecords {
//!     specimen: "cbt".into(),
//!     source: "generated".into(),
//!     lines: (2..22).collect(),
//!     opening: a.iter().zip(&f).map(|(x, p)| beam.compliance(*x, 12.0) * p).collect(),
//!     delta1: a.iter().zip(&f).map(|(x, p)| 0.5 * beam.compliance(*x, 12.0) * p).collect(),
//!     load1: f.clone(),
//!     load2: f,
//!     crack_length: a.iter().map(|x| Some(*x)).collect(),
//!     columns: ColumnNames::mode_i(),
//!     initial_window: None,
//! };
//! let red = reduce_specimen(&rec, &beam, &ReductionOptions::default()).unwrap();
//! assert!((red.delta - 12.0).abs() < 1e-9);
//! assert!((red.plateau_g_i.mean - 0.4663).abs() < 1e-12);
//! ```
mod cbt;
mod cleaning;
mod compliance;
mod initiation;
mod locus;
mod plateau;
mod plausibility;
mod r_curve;
pub(crate) mod records;

pub use cbt::{mixity_deg, partition, Beam, GiMethod};
pub use cleaning::{
    clean_records, CleaningOptions, CleaningReceipt, CrackReceipt, RowSpan, Spike, ToeMode, ToeReceipt,
};
pub use compliance::{fit_crack_correction, fit_line, initial_line, CrackCorrection, LineFit};
pub use initiation::{
    offset_initiation, Initiation, InitiationPoint, OffsetInitiation, OffsetPoint, INITIAL_WINDOW, INITIATION_RULE,
    OFFSET,
};
pub use locus::Locus;
pub use plateau::{median, plateau_run, Stats};
pub use plausibility::{
    initial_window, likely_cause, mode_ii_compliance, record_initial_compliance, williams_delta,
    williams_delta_orthotropic, LoadingMode, RatioVerdict, RATIO_ERROR, RATIO_WARNING,
};
pub use r_curve::{reduce_specimen, Mode, ReducedPoint, ReductionOptions, SpecimenReduction};
pub use records::{ColumnNames, TestRecords};

/// Errors of the reduction; each names the file and, for a record, its line and column.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReductionError {
    /// A parameter outside its range.
    #[error("requirement: {0}")]
    Requirement(&'static str),
    /// A record that breaks a rule.
    #[error("{file}, line {line}, column {column}: value {value} is not allowed; requirement: {requirement}")]
    BadRecord {
        /// Source file.
        file: String,
        /// Line in the file (1-based).
        line: usize,
        /// Column name.
        column: String,
        /// Offending value.
        value: f64,
        /// The rule it breaks.
        requirement: String,
    },
    /// Fewer than three propagation records (a > a₀) for the Δ fit.
    #[error(
        "{file}: {found} propagation record(s) (column crack_length_mm greater than the initial crack length); \
         the Δ fit of C^(1/3) against a needs at least 3"
    )]
    TooFewPoints {
        /// Source file.
        file: String,
        /// Records found.
        found: usize,
    },
    /// The C^{1/3}-against-a line cannot be fitted.
    #[error("{file}: cannot fit C^(1/3) against a: {why}")]
    DegenerateFit {
        /// Source file.
        file: String,
        /// Reason.
        why: String,
    },
    /// Pure mode II records carry no mode I compliance; Δ must be given.
    #[error(
        "{file}: pure mode II records (F_I = 0) give no compliance C = δ/F_I; give delta_mm (e.g. from a mode I test)"
    )]
    ModeIINeedsDelta {
        /// Source file.
        file: String,
    },
    /// Raw records that cannot be cleaned.
    #[error("{file}: cannot clean the record: {why}")]
    Cleaning {
        /// Source file.
        file: String,
        /// Reason.
        why: String,
    },
    /// No plateau of at least three records.
    #[error("{file}: no propagation plateau: the longest run within ±{band} of the median has {longest} record(s), 3 needed")]
    NoPlateau {
        /// Source file.
        file: String,
        /// Longest run found.
        longest: usize,
        /// Relative band.
        band: f64,
    },
}

impl ReductionError {
    /// `Ok(())` if `ok`, else [`ReductionError::Requirement`] with `msg`.
    pub fn require(ok: bool, msg: &'static str) -> Result<(), ReductionError> {
        if ok {
            Ok(())
        } else {
            Err(ReductionError::Requirement(msg))
        }
    }
}

/// Results pooled over the specimens of one mode.
#[derive(Clone, Debug, PartialEq)]
pub struct Pooled {
    /// Mode of the specimens pooled.
    pub mode: Mode,
    /// Number of specimens.
    pub specimens: usize,
    /// One C^{1/3}-against-a line over the fit records of all specimens whose Δ was fitted.
    pub fit: Option<CrackCorrection>,
    /// Plateau statistics of the mode's quantity (G_I, G_II or G_total) over the plateau
    /// records of all specimens, each reduced with its own Δ.
    pub g: Stats,
    /// G_I over the same records.
    pub g_i: Stats,
    /// G_II over the same records.
    pub g_ii: Stats,
    /// Ψ over all propagation records.
    pub psi_deg: Stats,
    /// Number of plateau records.
    pub n_points: usize,
}

/// Pools the specimens of `mode`; `None` when there is none.
pub fn pool(reds: &[SpecimenReduction], mode: Mode) -> Option<Pooled> {
    let of: Vec<&SpecimenReduction> = reds.iter().filter(|r| r.mode == mode).collect();
    if of.is_empty() {
        return None;
    }
    let plateau = || of.iter().flat_map(|r| r.points.iter().filter(|p| p.in_plateau));
    let q = |p: &ReducedPoint| match mode {
        Mode::ModeI => p.g_i,
        Mode::ModeII => p.g_ii,
        Mode::Mixed => p.g_total(),
    };
    let g: Vec<f64> = plateau().map(q).collect();
    let g_i: Vec<f64> = plateau().map(|p| p.g_i).collect();
    let g_ii: Vec<f64> = plateau().map(|p| p.g_ii).collect();
    let psi: Vec<f64> = of
        .iter()
        .flat_map(|r| r.points.iter().filter(|p| p.propagating).map(|p| p.psi_deg))
        .collect();
    let (a, c): (Vec<f64>, Vec<f64>) = of.iter().flat_map(|r| r.fit_points.iter().copied()).unzip();
    let fit = if of.iter().any(|r| r.fit.is_none()) {
        None
    } else {
        fit_crack_correction("pooled", &a, &c).ok()
    };
    Some(Pooled {
        mode,
        specimens: of.len(),
        fit,
        g: Stats::of(&g)?,
        g_i: Stats::of(&g_i)?,
        g_ii: Stats::of(&g_ii)?,
        psi_deg: Stats::of(&psi)?,
        n_points: g.len(),
    })
}
