//! The receipt of a cleaning: what was removed and changed, row by row range.
use serde::Serialize;

use super::ToeMode;

/// A run of consecutive rows that were removed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RowSpan {
    /// Number of rows.
    pub rows: usize,
    /// Line of the first row in the file.
    pub first_line: usize,
    /// Line of the last row in the file.
    pub last_line: usize,
    /// Smallest opening of the rows \[mm\] (as measured, before any toe shift).
    pub opening_min_mm: f64,
    /// Largest opening of the rows \[mm\].
    pub opening_max_mm: f64,
}

/// A single-sample spike removed by rule 0 (the row is removed).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Spike {
    /// Line of the row in the file.
    pub line: usize,
    /// Column of the spike.
    pub column: String,
    /// Its value [mm or N].
    pub value: f64,
    /// The value its neighbours expect, (y_{j−1} + y_{j+1})/2.
    pub expected: f64,
}

/// What the crack-length rule did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CrackReceipt {
    /// Largest decrease below the running maximum taken as jitter \[mm\].
    pub tolerance_mm: f64,
    /// `"given"`, or `"scatter"` (max(0.05 mm, 20 s)).
    pub tolerance_from: &'static str,
    /// s: median change between consecutive measured crack lengths \[mm\] (`None` when no
    /// two differ).
    pub scatter_step_mm: Option<f64>,
    /// Crack lengths raised to the running maximum.
    pub raised: usize,
    /// Largest decrease raised \[mm\] (0 when none).
    pub largest_decrease_mm: f64,
    /// Line of the largest decrease.
    pub largest_decrease_line: Option<usize>,
    /// Crack lengths of removed rows carried to the next kept row that had none.
    pub carried: usize,
}

/// What the toe compensation did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ToeReceipt {
    /// The mode asked for.
    pub mode: ToeMode,
    /// Shift s subtracted from every opening \[mm\] (0 when not applied).
    pub shift_mm: f64,
    /// Opening at zero load of the fitted line \[mm\], when it was fitted.
    pub fitted_shift_mm: Option<f64>,
    /// Slope C of the fitted line δ = s + C·P \[mm/N\].
    pub compliance_mm_per_n: Option<f64>,
    /// R² of the fitted line.
    pub r2: Option<f64>,
    /// Load window of the fit \[N\]: [w_lo·P_max, w_hi·P_max].
    pub window_load_n: [f64; 2],
    /// Rows in the window.
    pub window_rows: usize,
    /// The steepest line's window, fractions of P_max: the record's initial linear part,
    /// which the checks that fit an initial line then use (`None` for the other modes).
    pub initial_window: Option<[f64; 2]>,
    /// Why the shift is not the fitted one (fit not possible, round-off), when it is not.
    pub note: Option<String>,
    /// Rows at or before the new origin, removed.
    pub rows_removed: Option<RowSpan>,
}

/// Everything a cleaning removed or changed (module doc of `cleaning`); serializes as the
/// `record_cleaning` object of a command's JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CleaningReceipt {
    /// Specimen name.
    pub specimen: String,
    /// Source file.
    pub source: String,
    /// Rows before cleaning.
    pub rows_in: usize,
    /// Rows after cleaning.
    pub rows_out: usize,
    /// Peak load P_max \[N\] (after the spikes are removed).
    pub peak_load_n: f64,
    /// Single-sample spikes, in file order (rule 0; each removes its row).
    pub spikes: Vec<Spike>,
    /// Leading rows before the load starts.
    pub leading: Option<RowSpan>,
    /// Rows from the final break on.
    pub after_break: Option<RowSpan>,
    /// Runs of rows whose opening did not exceed every opening kept before them.
    pub backward_steps: Vec<RowSpan>,
    /// Rows after the last new opening maximum (unloading, or the machine stopping).
    pub after_last_opening_maximum: Option<RowSpan>,
    /// The crack-length rule.
    pub crack: CrackReceipt,
    /// The toe compensation.
    pub toe: ToeReceipt,
}

/// Spikes named one by one in the printed line (all are in the JSON).
const SPIKES_LISTED: usize = 5;

fn span_text(s: &RowSpan) -> String {
    if s.rows == 1 {
        return format!("1 row (line {}, {:.4} mm)", s.first_line, s.opening_min_mm);
    }
    format!(
        "{} rows (lines {}–{}, {:.4}–{:.4} mm)",
        s.rows, s.first_line, s.last_line, s.opening_min_mm, s.opening_max_mm
    )
}

impl CleaningReceipt {
    /// Rows removed by every rule.
    pub fn rows_removed(&self) -> usize {
        self.rows_in - self.rows_out
    }

    /// True when the records came out unchanged: nothing removed, raised, carried or shifted.
    pub fn is_empty(&self) -> bool {
        self.rows_removed() == 0 && self.crack.raised == 0 && self.crack.carried == 0 && self.toe.shift_mm == 0.0
    }

    /// One line for the log: what was removed and changed.
    pub fn summary(&self) -> String {
        let mut parts = Vec::new();
        if !self.spikes.is_empty() {
            let listed: Vec<String> = (self.spikes.iter().take(SPIKES_LISTED))
                .map(|s| format!("line {} {} {} (expected {:.4})", s.line, s.column, s.value, s.expected))
                .collect();
            let more = self.spikes.len().saturating_sub(SPIKES_LISTED);
            parts.push(format!(
                "{} single-sample spike{} removed: {}{}",
                self.spikes.len(),
                if self.spikes.len() == 1 { "" } else { "s" },
                listed.join(", "),
                if more > 0 {
                    format!(" and {more} more")
                } else {
                    String::new()
                }
            ));
        }
        if let Some(s) = &self.leading {
            parts.push(format!("{} before the load starts", span_text(s)));
        }
        if !self.backward_steps.is_empty() {
            let rows: usize = self.backward_steps.iter().map(|s| s.rows).sum();
            let lo = self
                .backward_steps
                .iter()
                .map(|s| s.opening_min_mm)
                .fold(f64::INFINITY, f64::min);
            let hi = self
                .backward_steps
                .iter()
                .map(|s| s.opening_max_mm)
                .fold(f64::NEG_INFINITY, f64::max);
            parts.push(format!(
                "{rows} backward-step row{} in {} run{} ({lo:.4}–{hi:.4} mm)",
                if rows == 1 { "" } else { "s" },
                self.backward_steps.len(),
                if self.backward_steps.len() == 1 { "" } else { "s" },
            ));
        }
        if let Some(s) = &self.after_last_opening_maximum {
            parts.push(format!("{} after the last opening maximum", span_text(s)));
        }
        if let Some(s) = &self.after_break {
            parts.push(format!("{} from the final break", span_text(s)));
        }
        let c = &self.crack;
        if c.raised > 0 {
            parts.push(format!(
                "{} crack length{} raised to the running maximum (largest decrease {:.3} mm at line {}, tolerance {:.3} mm from {})",
                c.raised,
                if c.raised == 1 { "" } else { "s" },
                c.largest_decrease_mm,
                c.largest_decrease_line.unwrap_or(0),
                c.tolerance_mm,
                c.tolerance_from
            ));
        }
        if c.carried > 0 {
            parts.push(format!("{} crack length(s) of removed rows carried forward", c.carried));
        }
        let t = &self.toe;
        if t.shift_mm != 0.0 {
            let fit = match (t.compliance_mm_per_n, t.r2) {
                (Some(c), Some(r2)) => format!(" (line C {c:.5} mm/N, R² {r2:.4}, {} rows)", t.window_rows),
                _ => String::new(),
            };
            let removed = t
                .rows_removed
                .as_ref()
                .map_or(String::new(), |s| format!(", {} removed", span_text(s)));
            parts.push(format!("toe shift {:.4} mm{fit}{removed}", t.shift_mm));
        } else if let (None, Some(note)) = (t.fitted_shift_mm, &t.note) {
            parts.push(format!("toe not compensated: {note}"));
        }
        let head = format!("{}: {} → {} rows", self.specimen, self.rows_in, self.rows_out);
        if parts.is_empty() {
            format!("{head}, nothing removed or changed")
        } else {
            format!("{head}; {}", parts.join("; "))
        }
    }
}
