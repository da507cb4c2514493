//! Cleaning of raw test records with a receipt: the loading envelope, a crack length
//! that does not heal, the ends of the test trimmed, and toe compensation.
//!
//! ```text
//! load measure  P_j = (|F₁,j| + |F₂,j|)/2   (= F for mode I records);  P_max = max_j P_j
//!               (over the rows that rule 0 leaves)
//! rules, in this order, on the rows that remain:
//! 0 spikes      single-sample outliers of a load column, or upward ones of the opening,
//!               by the Hampel-type test of `spikes.rs`: |d_j| > 5·max(s, u_j) and
//!               |d_j| > 5 % of the column's median magnitude, d_j the departure from the
//!               neighbours' mean, s the record's robust scatter, u_j the changes among
//!               the four neighbours (a persisting load drop is never a spike); each
//!               spike's row is removed and listed (line, column, value, expected value)
//! 1 leading     the rows from the start with P_j ≤ f_lead·P_max (the load has not started):
//!               all but the last of them are removed (the last is the loading origin)
//! 2 break       the first row after the peak with P_j < f_break·P_max (the final break)
//!               and every row after it are removed; else the last rows whose P is each
//!               less than half the row before's (a break, or a line cut while written)
//!               a mode I record whose load is < 0 in most rows is refused (a machine's
//!               sign convention: the column map negates a column, `load=-Force`)
//! 3 envelope    travel t_j = δ_j for a mode I record (F₁ = F₂ on every row), else δ₁,j
//!               (the top arm: in pure mode II δ₁ + δ₂ = 0); row j is kept iff t_j > t_i
//!               for every kept row i < j: backward steps at load drops, duplicates and
//!               unloading–reloading loops leave the strictly increasing loading envelope;
//!               the removed rows after the last new maximum (unloading, the machine
//!               stopping) are reported apart; when most rows step back and fewer than a
//!               tenth of the file's rows would remain, the rows are not in the order they
//!               were measured in, and the record is refused
//! 4 crack       A_j = max_{i ≤ j} a_i over the measured crack lengths (running maximum);
//!               A_j − a_j ≤ tol: a_j := A_j (tracking jitter);  A_j − a_j > tol: error
//!               naming the line, a_j and A_j with its line
//!               tol = given, or 20·s clamped to [0.05 mm, 1 mm] (a coarse-stepped record
//!               must not let a real decrease of millimetres pass as jitter),
//!               s = median |a_k − a_{k−1}| over consecutive measured lengths that differ
//!               (the tracking's resolution or its typical step; 20·s covers the largest
//!               jitter of the measured records in data/real: 16 s in DCB-06, 3.7 s in DCB-01)
//! 5 toe         window W: the rows before the first one with P > w_hi·P_max that have
//!               P ≥ w_lo·P_max;  least squares δ = s + C·P over W (≥ 3 rows, C > 0), R²;
//!               auto: the fitted s;  shift VALUE: s = VALUE;  off: s = 0;
//!               δ ← δ − s,  δ₁ ← δ₁ − s/2 (the toe shared by the two arms);
//!               the leading rows with δ ≤ 0 after the shift, or with P = 0 (the old origin),
//!               are removed; a fitted |s| ≤ 1e-9·max δ is round-off and not applied
//!               steepest: W is the window [l, l + 0.20]·P_max, l = 0.05, 0.10, …,
//!               l + 0.20 ≤ 0.90, whose line (≥ 5 rows, R² ≥ 0.99) has the smallest C
//!               (the lowest window within 1 % of the smallest C: a record linear from
//!               the start keeps its rows);
//!               s as for auto, and the toe — every row before W's first — is removed too;
//!               W (as fractions of P_max) is the cleaned record's `initial_window`, the
//!               window of every later initial line (the plausibility check, `calibrate`,
//!               the fit's initial-compliance check, `reduce`'s 5 % offset)
//! removed rows  a crack length measured on a removed row is carried to the next kept row
//!               when that row has none (a crack does not heal; the measurement is kept)
//! defaults      f_lead = 0.01, f_break = 0.05, tol from the scatter, toe off,
//!               (w_lo, w_hi) = (0.10, 0.50)
//! ```
//!
//! `steepest` is ASTM D638's toe compensation as its appendix X1 states it: the linear
//! region of greatest slope, extended to zero load. It is for a record whose loading curve
//! stiffens over a good part of the way to the peak, where the fixed 10–50 % window of
//! `auto` straddles the toe and the linear part: the measured laminate DCB-01 of
//! `data/real/hartlen_dcb` stiffens from 25.5 N/mm (5–15 % of the peak) to 34.0 N/mm
//! (50–70 %, s = 0.39 mm), while `auto`'s line over 10–50 % (27.0 N/mm, s = 0.04 mm) is
//! mostly the toe's.
//! The rows of the toe lie left of the extended line; kept, they would be compared with a
//! model that follows the line, so they are removed, and the checks that fit an initial line
//! take W, where the record is linear, instead of windows in the removed part.
//!
//! The toe is off by default: on a record without a toe the 10–50 % window already holds
//! some of the nonlinearity of the cohesive zone, so the fitted line does not pass through
//! the origin (the synthetic records of `experiments/` give fitted shifts of −0.004 to
//! −0.033 mm, which would change every result on them). A measured record with a soft
//! start asks for `auto` (`--toe auto`).
//!
//! Toe compensation: ASTM D5528 (mode I DCB of composites) and ISO 25217 (mode I of
//! adhesive joints) take the initial compliance C₀ and the deviation-from-linearity and
//! 5 %-offset points from the linear part of the loading curve; a soft start (slack in the
//! hinges or grips, seating) is an artefact of the test, not of the specimen, and is
//! removed as the toe compensation of ASTM D638/D790 does it: the linear part extrapolated
//! to zero load is the origin of the opening. The window 10–50 % of the peak keeps the toe
//! out at its lower end and the nonlinearity before initiation out at its upper end.
//!
//! Nothing is removed silently: [`CleaningReceipt`] counts every rule's rows, with their
//! lines and opening ranges, the spikes with their values, the crack lengths raised and
//! the toe shift with its fit.
mod receipt;
mod rules;
mod spikes;

use std::str::FromStr;

use serde::{de, Deserialize, Deserializer, Serialize};

pub use receipt::{CleaningReceipt, CrackReceipt, RowSpan, Spike, ToeReceipt};

use super::{ReductionError, TestRecords};

/// The toe compensation asked for. Serializes as `"off"`, `"auto"`, `"steepest"` or
/// `{"shift": v}`; reads those, the names of [`FromStr`] and a bare number (a shift in mm).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ToeMode {
    /// No shift.
    Off,
    /// The shift of the line fitted over the toe window (module doc, rule 5).
    Auto,
    /// The shift of the steepest line before the peak, the toe before it removed (module
    /// doc, rule 5).
    Steepest,
    /// A given shift of the opening \[mm\].
    Shift(f64),
}

impl FromStr for ToeMode {
    type Err = ReductionError;

    /// Parses `off`, `auto`, `steepest` or a shift in mm (`--toe off|auto|steepest|VALUE`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "off" => Ok(ToeMode::Off),
            "auto" => Ok(ToeMode::Auto),
            "steepest" => Ok(ToeMode::Steepest),
            t => match t.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(ToeMode::Shift(v)),
                _ => Err(ReductionError::Requirement(
                    "toe: off, auto, steepest or a finite shift in mm",
                )),
            },
        }
    }
}

impl<'de> Deserialize<'de> for ToeMode {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Written {
            Name(String),
            Millimetres(f64),
            Shift { shift: f64 },
        }
        match Written::deserialize(d)? {
            Written::Name(s) => s.parse().map_err(de::Error::custom),
            Written::Millimetres(v) | Written::Shift { shift: v } if v.is_finite() => Ok(ToeMode::Shift(v)),
            _ => Err(de::Error::custom("toe: off, auto, steepest or a finite shift in mm")),
        }
    }
}

/// Options of [`clean_records`] (module doc for the rules).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CleaningOptions {
    /// f_lead: leading rows with P ≤ f_lead·P_max are before the load starts.
    /// Requirement: 0 ≤ f_lead < 1. Default 0.01.
    pub lead_fraction: f64,
    /// f_break: after the peak, a row with P < f_break·P_max is the final break.
    /// Requirement: 0 ≤ f_break < 1. Default 0.05.
    pub break_fraction: f64,
    /// Largest decrease of the crack length taken as jitter \[mm\]; `None`: from the record's
    /// scatter. Requirement: > 0 and finite when given.
    pub crack_tolerance: Option<f64>,
    /// Toe compensation; `None`: not asked for, which is off (module doc) unless the
    /// specimen config a command reads the record against says otherwise (its `[record]
    /// toe`). Requirement: a finite shift.
    pub toe: Option<ToeMode>,
    /// (w_lo, w_hi): load window of the toe line, fractions of P_max.
    /// Requirement: 0 < w_lo < w_hi ≤ 1. Default (0.10, 0.50).
    pub toe_window: [f64; 2],
}

impl Default for CleaningOptions {
    fn default() -> Self {
        Self {
            lead_fraction: 0.01,
            break_fraction: 0.05,
            crack_tolerance: None,
            toe: None,
            toe_window: [0.10, 0.50],
        }
    }
}

impl CleaningOptions {
    /// Checks the requirements of the fields.
    ///
    /// # Errors
    /// [`ReductionError::Requirement`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), ReductionError> {
        let req = ReductionError::require;
        req(
            (0.0..1.0).contains(&self.lead_fraction),
            "cleaning: 0 ≤ lead_fraction < 1",
        )?;
        req(
            (0.0..1.0).contains(&self.break_fraction),
            "cleaning: 0 ≤ break_fraction < 1",
        )?;
        req(
            self.crack_tolerance.is_none_or(|t| t > 0.0 && t.is_finite()),
            "cleaning: crack_tolerance (--crack-tolerance) > 0 and finite [mm]",
        )?;
        req(
            !matches!(self.toe, Some(ToeMode::Shift(v)) if !v.is_finite()),
            "cleaning: a finite toe shift [mm]",
        )?;
        let [lo, hi] = self.toe_window;
        req(
            lo > 0.0 && lo < hi && hi <= 1.0,
            "cleaning: 0 < toe_window[0] < toe_window[1] ≤ 1",
        )
    }
}

/// Cleans the records of one specimen by the rules of the module doc. Pure: the input is
/// not changed; the cleaned records satisfy [`TestRecords::validate`] (strictly increasing
/// opening, crack lengths that do not decrease).
///
/// # Errors
/// [`ReductionError::Requirement`] for options out of range; [`ReductionError::BadRecord`]
/// for a non-finite value or a crack length that decreases by more than the tolerance
/// (naming the line and both values); [`ReductionError::Cleaning`] when there is no positive
/// load, the toe shift would pass the peak, or fewer than 2 rows remain.
///
/// # References
/// ASTM D5528 and ISO 25217 (initial linear part of the loading curve); ASTM D638/D790
/// (toe compensation).
pub fn clean_records(
    records: &TestRecords,
    options: &CleaningOptions,
) -> Result<(TestRecords, CleaningReceipt), ReductionError> {
    options.validate()?;
    records.validate_values()?;
    rules::clean(records, options)
}
