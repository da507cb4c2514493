//! The six rules of the cleaning (module doc of `cleaning`), on the rows that remain.
use super::receipt::{CleaningReceipt, CrackReceipt, RowSpan, Spike, ToeReceipt};
use super::spikes::{spikes, Departure};
use super::{CleaningOptions, ToeMode};
use crate::reduction::{fit_line, initial_line, median, LineFit, ReductionError, TestRecords};

/// Smallest default crack tolerance \[mm\].
const MIN_CRACK_TOLERANCE: f64 = 0.05;
/// Default crack tolerance in units of the scatter step s.
const CRACK_TOLERANCE_STEPS: f64 = 20.0;
/// Largest default crack tolerance \[mm\]: a record whose crack advances in coarse steps
/// (s ≈ 0.13 mm in DCB-01) must not make a real 2 mm decrease pass as jitter.
const MAX_CRACK_TOLERANCE: f64 = 1.0;
/// A fitted toe shift at most this fraction of the largest opening is round-off.
const ROUND_OFF: f64 = 1e-9;
/// The steepest toe line's windows (module doc, rule 5): width, step of the lower ends and
/// highest upper end, fractions of P_max.
const STEEPEST_WIDTH: f64 = 0.20;
const STEEPEST_STEP: f64 = 0.05;
const STEEPEST_TOP: f64 = 0.90;
/// A window of the steepest toe line has at least this many rows and this R².
const STEEPEST_MIN_ROWS: usize = 5;
const STEEPEST_MIN_R2: f64 = 0.99;
/// Windows whose compliance is within this fraction of the smallest are as steep: the lowest
/// of them is the line (the forward models' accuracy, 1 %).
const STEEPEST_TIE: f64 = 0.01;

/// The rows still kept and the crack lengths as changed so far.
struct Work<'a> {
    rec: &'a TestRecords,
    /// Input rows still kept, in order.
    rows: Vec<usize>,
    /// Crack length of each input row (carried and raised values).
    crack: Vec<Option<f64>>,
    /// Crack lengths carried from removed rows.
    carried: usize,
}

impl Work<'_> {
    /// P of input row `i`.
    fn load(&self, i: usize) -> f64 {
        0.5 * (self.rec.load1[i].abs() + self.rec.load2[i].abs())
    }

    /// Position (in `rows`) of the first largest P.
    fn peak_position(&self) -> usize {
        (0..self.rows.len()).fold(0, |best, k| {
            if self.load(self.rows[k]) > self.load(self.rows[best]) {
                k
            } else {
                best
            }
        })
    }

    /// Removes the kept rows at the positions where `remove[k]`, carrying crack lengths to
    /// the next kept row that has none; returns the runs removed, in order.
    fn remove(&mut self, remove: &[bool]) -> Vec<RowSpan> {
        let (mut spans, mut kept) = (Vec::new(), Vec::with_capacity(self.rows.len()));
        let (mut run, mut pending): (Option<RowSpan>, Option<f64>) = (None, None);
        for (k, &i) in self.rows.iter().enumerate() {
            let (line, d) = (self.rec.lines[i], self.rec.opening[i]);
            if remove[k] {
                pending = self.crack[i].or(pending);
                let s = run.get_or_insert(RowSpan {
                    rows: 0,
                    first_line: line,
                    last_line: line,
                    opening_min_mm: d,
                    opening_max_mm: d,
                });
                s.rows += 1;
                s.last_line = line;
                s.opening_min_mm = s.opening_min_mm.min(d);
                s.opening_max_mm = s.opening_max_mm.max(d);
                continue;
            }
            spans.extend(run.take());
            if let (None, Some(a)) = (self.crack[i], pending.take()) {
                self.crack[i] = Some(a);
                self.carried += 1;
            }
            kept.push(i);
        }
        spans.extend(run);
        self.rows = kept;
        spans
    }

    /// Removes the first `n` positions.
    fn remove_first(&mut self, n: usize) -> Option<RowSpan> {
        let remove: Vec<bool> = (0..self.rows.len()).map(|k| k < n).collect();
        self.remove(&remove).pop()
    }

    /// Removes the positions from `start` on.
    fn remove_from(&mut self, start: usize) -> Option<RowSpan> {
        let remove: Vec<bool> = (0..self.rows.len()).map(|k| k >= start).collect();
        self.remove(&remove).pop()
    }
}

/// The rules, in order (the caller has validated options and records).
pub(super) fn clean(
    rec: &TestRecords,
    options: &CleaningOptions,
) -> Result<(TestRecords, CleaningReceipt), ReductionError> {
    let cleaning_error = |why: String| ReductionError::Cleaning {
        file: rec.source.clone(),
        why,
    };
    let mut w = Work {
        rec,
        rows: (0..rec.len()).collect(),
        crack: rec.crack_length.clone(),
        carried: 0,
    };
    // 0 single-sample spikes.
    let spikes = spike_rule(&mut w);
    let peak = w.rows.iter().map(|&i| w.load(i)).fold(0.0, f64::max);
    if peak <= 0.0 {
        return Err(cleaning_error(format!("no positive load in {} rows", rec.len())));
    }
    // P is |F|: a mode I record's sign is checked here, before the rules read magnitudes
    if rec.load1 == rec.load2 {
        let negative: Vec<usize> = w.rows.iter().copied().filter(|&i| rec.load1[i] < 0.0).collect();
        if 2 * negative.len() > w.rows.len() {
            let lowest = negative
                .iter()
                .copied()
                .min_by(|&a, &b| rec.load1[a].total_cmp(&rec.load1[b]));
            let lowest = lowest.map_or(String::new(), |i| {
                format!(", down to {} N at line {}", rec.load1[i], rec.lines[i])
            });
            return Err(cleaning_error(format!(
                "the load is < 0 in {} of {} rows{lowest}: {SIGN_CONVENTION}, e.g. load=-{})",
                negative.len(),
                w.rows.len(),
                rec.columns.load1
            )));
        }
    }
    // 1 leading rows before the load starts.
    let lead = (w.rows.iter())
        .take_while(|&&i| w.load(i) <= options.lead_fraction * peak)
        .count();
    let leading = w.remove_first(lead.saturating_sub(1));
    // 2 the final break.
    let top = w.peak_position();
    let last = w.rows.len() - 1;
    let brk = (top + 1..w.rows.len())
        .find(|&k| w.load(w.rows[k]) < options.break_fraction * peak)
        .or_else(|| {
            // the last rows each keeping less than LAST_ROW_KEEP of the load of the one before
            let falls = |k: usize| k > top && w.load(w.rows[k]) < LAST_ROW_KEEP * w.load(w.rows[k - 1]);
            let mut first = last + 1;
            while first > 0 && falls(first - 1) {
                first -= 1;
            }
            (first <= last).then_some(first)
        });
    let after_break = brk.and_then(|k| w.remove_from(k));
    // 3 the loading envelope of the travel: δ (mode I), else δ₁.
    let travel = if rec.load1 == rec.load2 {
        &rec.opening
    } else {
        &rec.delta1
    };
    let mut max = f64::NEG_INFINITY;
    let remove: Vec<bool> = (w.rows.iter())
        .map(|&i| {
            let d = travel[i];
            let back = d <= max;
            max = max.max(d);
            back
        })
        .collect();
    let at_end = remove.last().copied().unwrap_or(false);
    let stepped_back = remove.iter().filter(|&&r| r).count();
    let non_positive = w.rows.iter().filter(|&&i| travel[i] <= 0.0).count();
    if 2 * non_positive > w.rows.len() {
        return Err(cleaning_error(format!(
            "the opening is ≤ 0 in {non_positive} of {} rows: {SIGN_CONVENTION}, e.g. {})",
            w.rows.len(),
            negated_openings(&rec.columns.opening)
        )));
    }
    if 2 * stepped_back > remove.len() && 10 * (remove.len() - stepped_back) < rec.len() {
        return Err(cleaning_error(format!(
            "{stepped_back} of {} rows step back in the opening (it does not pass its earlier maximum), and {} of the \
             file's {} rows would remain: are the rows in the order they were measured? (sort the file by its time \
             column; a time column in the column map, time=COLUMN, is checked)",
            remove.len(),
            remove.len() - stepped_back,
            rec.len()
        )));
    }
    let mut backward_steps = w.remove(&remove);
    let after_last_opening_maximum = if at_end { backward_steps.pop() } else { None };
    // 4 crack lengths that do not heal.
    let crack = crack_rule(&mut w, options.crack_tolerance)?;
    // 5 toe compensation.
    let toe = toe_rule(&mut w, options, peak).map_err(cleaning_error)?;
    if w.rows.len() < 2 {
        let count = |spans: &mut dyn Iterator<Item = &RowSpan>| spans.map(|r| r.rows).sum::<usize>();
        return Err(cleaning_error(format!(
            "{} of {} rows remain after cleaning; at least 2 needed (removed: {} before the load starts, {} after \
             the final break, {} where the opening does not pass its earlier maximum)",
            w.rows.len(),
            rec.len(),
            count(&mut leading.iter()),
            count(&mut after_break.iter()),
            count(&mut backward_steps.iter().chain(&after_last_opening_maximum)),
        )));
    }
    let s = toe.shift_mm;
    let pick = |v: &[f64]| w.rows.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    let out = TestRecords {
        specimen: rec.specimen.clone(),
        source: rec.source.clone(),
        lines: w.rows.iter().map(|&i| rec.lines[i]).collect(),
        opening: w.rows.iter().map(|&i| rec.opening[i] - s).collect(),
        delta1: w.rows.iter().map(|&i| rec.delta1[i] - 0.5 * s).collect(),
        load1: pick(&rec.load1),
        load2: pick(&rec.load2),
        crack_length: w.rows.iter().map(|&i| w.crack[i]).collect(),
        columns: rec.columns.clone(),
        initial_window: toe.initial_window.or(rec.initial_window),
    };
    out.validate()?;
    let receipt = CleaningReceipt {
        specimen: rec.specimen.clone(),
        source: rec.source.clone(),
        rows_in: rec.len(),
        rows_out: out.len(),
        peak_load_n: peak,
        spikes,
        leading,
        after_break,
        backward_steps,
        after_last_opening_maximum,
        crack: CrackReceipt {
            carried: w.carried,
            ..crack
        },
        toe,
    };
    Ok((out, receipt))
}

/// Rule 0: the spikes of each load column and the upward ones of the travel columns (the
/// opening, and δ₁ of a record with two arm loads), in file order; their rows are removed.
fn spike_rule(w: &mut Work) -> Vec<Spike> {
    let rec = w.rec;
    let c = &rec.columns;
    let mut series: Vec<(&[f64], &str, Departure)> = vec![(&rec.load1, &c.load1, Departure::Both)];
    if rec.load2 != rec.load1 {
        series.push((&rec.load2, &c.load2, Departure::Both));
    }
    series.push((&rec.opening, &c.opening, Departure::Upward));
    if rec.load2 != rec.load1 {
        series.push((&rec.delta1, "δ₁", Departure::Upward));
    }
    let mut flagged = vec![false; rec.len()];
    let mut found: Vec<(usize, Spike)> = Vec::new();
    for (y, column, departure) in series {
        for (j, expected) in spikes(y, departure) {
            if !std::mem::replace(&mut flagged[j], true) {
                let spike = Spike {
                    line: rec.lines[j],
                    column: column.to_string(),
                    value: y[j],
                    expected,
                };
                found.push((j, spike));
            }
        }
    }
    found.sort_by_key(|s| s.0);
    let remove: Vec<bool> = w.rows.iter().map(|&i| flagged[i]).collect();
    w.remove(&remove);
    found.into_iter().map(|s| s.1).collect()
}

/// Rule 4: the running maximum within the tolerance (`carried` is filled by the caller).
fn crack_rule(w: &mut Work, given: Option<f64>) -> Result<CrackReceipt, ReductionError> {
    let measured: Vec<usize> = w.rows.iter().copied().filter(|&i| w.crack[i].is_some()).collect();
    let values: Vec<f64> = measured.iter().map(|&i| w.crack[i].unwrap_or(f64::NAN)).collect();
    let steps: Vec<f64> = (values.windows(2))
        .map(|p| (p[1] - p[0]).abs())
        .filter(|d| *d > 0.0)
        .collect();
    let scatter_step_mm = (!steps.is_empty()).then(|| median(&steps));
    let (tolerance_mm, tolerance_from) = match given {
        Some(t) => (t, "given"),
        None => (
            (CRACK_TOLERANCE_STEPS * scatter_step_mm.unwrap_or(0.0)).clamp(MIN_CRACK_TOLERANCE, MAX_CRACK_TOLERANCE),
            "scatter",
        ),
    };
    let mut receipt = CrackReceipt {
        tolerance_mm,
        tolerance_from,
        scatter_step_mm,
        raised: 0,
        largest_decrease_mm: 0.0,
        largest_decrease_line: None,
        carried: 0,
    };
    let mut top: Option<(f64, usize)> = None;
    for (&i, &a) in measured.iter().zip(&values) {
        match top {
            Some((m, line)) if a < m => {
                let d = m - a;
                if d > tolerance_mm {
                    let why = format!(
                        "a crack length at most {tolerance_mm:.4} mm (the crack tolerance, from the {tolerance_from}) below \
                         the running maximum {m} of line {line}; a decrease of {d:.4} mm is not tracking jitter: \
                         check the column, or give a larger crack tolerance"
                    );
                    return Err(w.rec.bad(i, &w.rec.columns.crack_length, a, why));
                }
                w.crack[i] = Some(m);
                receipt.raised += 1;
                if d > receipt.largest_decrease_mm {
                    receipt.largest_decrease_mm = d;
                    receipt.largest_decrease_line = Some(w.rec.lines[i]);
                }
            }
            _ => top = Some((a, w.rec.lines[i])),
        }
    }
    Ok(receipt)
}

/// The steepest line through the loading curve before the peak (module doc, rule 5):
/// over the windows [l, l + w]·P_max (l = 0.05, 0.10, …, l + w ≤ 0.90, w = 0.20), each the
/// rows before the first with P > (l + w)·P_max that have P ≥ l·P_max, with at least 5 rows
/// and R² ≥ 0.99, the lowest whose compliance C is within 1 % of the smallest (a record
/// linear from the start keeps its rows). Returns it with its window (fractions of `peak`)
/// and the position of its first row in `p`.
fn steepest_line(p: &[f64], d: &[f64], peak: f64) -> Option<(LineFit, [f64; 2], usize)> {
    let lows = (1..).map(|k| k as f64 * STEEPEST_STEP);
    let windows = lows
        .map(|l| [l, l + STEEPEST_WIDTH])
        .take_while(|w| w[1] <= STEEPEST_TOP + 1e-12);
    let lines: Vec<_> = windows
        .filter_map(|window| {
            let [lo, hi] = window.map(|f| f * peak);
            let end = p.iter().position(|&q| q > hi).unwrap_or(p.len());
            let first = p[..end].iter().position(|&q| q >= lo)?;
            let (x, y): (Vec<f64>, Vec<f64>) = (first..end).filter(|&k| p[k] >= lo).map(|k| (p[k], d[k])).unzip();
            let fit = fit_line(&x, &y)?;
            (fit.n >= STEEPEST_MIN_ROWS && fit.slope > 0.0 && fit.r2 >= STEEPEST_MIN_R2).then_some((fit, window, first))
        })
        .collect();
    let steepest = lines.iter().map(|l| l.0.slope).fold(f64::INFINITY, f64::min);
    lines.into_iter().find(|l| l.0.slope <= (1.0 + STEEPEST_TIE) * steepest)
}

/// The largest negative toe shift, a fraction of the opening at the peak load: a negative
/// shift adds opening (the origin moved back, before the record's first row), which a
/// machine zeroed under a small preload can ask for, but not half the opening to the peak.
const NEGATIVE_SHIFT_LIMIT: f64 = 0.5;

/// Rule 2 beside f_break: a last row that keeps less than this fraction of the load of the
/// row before is the final break (or a line cut while the file was written: `46` for
/// `467.6`); a stable test does not lose half its load in one sample.
const LAST_ROW_KEEP: f64 = 0.5;

/// What the errors of a record with the wrong sign say (the message closes its parenthesis).
const SIGN_CONVENTION: &str = "czm-fit takes openings and loads positive as the arms separate (a machine \
     that records them negative: negate its columns with a '-' in the column map, --columns or the \
     config's [record] table";

/// The map entries that negate the opening column(s) `opening` (a mixed record's
/// `delta1_col+delta2_col`).
fn negated_openings(opening: &str) -> String {
    match opening.split_once('+') {
        Some((d1, d2)) => format!("delta1=-{d1},delta2=-{d2}"),
        None => format!("opening=-{opening}"),
    }
}

/// Rule 5: the toe line, the shift, and the rows at or before the new origin (with the
/// steepest line, the rows before its window: the toe).
fn toe_rule(w: &mut Work, options: &CleaningOptions, peak: f64) -> Result<ToeReceipt, String> {
    let mode = options.toe.unwrap_or(ToeMode::Off);
    let mut receipt = ToeReceipt {
        mode,
        shift_mm: 0.0,
        fitted_shift_mm: None,
        compliance_mm_per_n: None,
        r2: None,
        window_load_n: options.toe_window.map(|f| f * peak),
        window_rows: 0,
        initial_window: None,
        note: None,
        rows_removed: None,
    };
    if mode == ToeMode::Off {
        return Ok(receipt);
    }
    let rec = w.rec;
    let p: Vec<f64> = w.rows.iter().map(|&i| w.load(i)).collect();
    let d: Vec<f64> = w.rows.iter().map(|&i| rec.opening[i]).collect();
    // the fitted line, and the rows before the toe's end (the steepest window's first row)
    let (fit, toe_rows) = if mode == ToeMode::Steepest {
        match steepest_line(&p, &d, peak) {
            Some((f, window, first)) => {
                receipt.window_load_n = window.map(|x| x * peak);
                receipt.window_rows = f.n;
                receipt.initial_window = Some(window);
                (Some(f), first)
            }
            None => {
                receipt.note = Some(format!(
                    "no load window {STEEPEST_WIDTH} P_max wide below {STEEPEST_TOP} P_max with \
                     {STEEPEST_MIN_ROWS} rows or more on a line of R² ≥ {STEEPEST_MIN_R2}"
                ));
                return Ok(receipt);
            }
        }
    } else {
        let (fit, window_rows) = initial_line(&p, &d, receipt.window_load_n);
        receipt.window_rows = window_rows;
        (fit, 0)
    };
    if let Some(f) = fit {
        (receipt.fitted_shift_mm, receipt.compliance_mm_per_n, receipt.r2) =
            (Some(f.intercept), Some(f.slope), Some(f.r2));
    }
    let [lo, hi] = receipt.window_load_n;
    receipt.shift_mm = match (mode, fit) {
        (ToeMode::Shift(v), _) => v,
        (_, None) => {
            receipt.note = Some(format!(
                "{} row(s) with {lo:.4} N ≤ P ≤ {hi:.4} N before the load first exceeds {hi:.4} N, \
                 a line of positive slope through at least 3 needed",
                receipt.window_rows
            ));
            0.0
        }
        (_, Some(f)) => {
            let largest = w.rows.iter().map(|&i| rec.opening[i].abs()).fold(0.0, f64::max);
            if f.intercept.abs() <= ROUND_OFF * largest {
                receipt.note = Some(format!("the fitted shift {:.3e} mm is round-off", f.intercept));
                0.0
            } else {
                f.intercept
            }
        }
    };
    let s = receipt.shift_mm;
    let at_origin = (w.rows.iter())
        .take_while(|&&i| s != 0.0 && (rec.opening[i] - s <= 0.0 || w.load(i) == 0.0))
        .count();
    let before = at_origin.max(toe_rows);
    let top = w.peak_position();
    let peak_opening = rec.opening[w.rows[top]];
    if s < 0.0 && -s > NEGATIVE_SHIFT_LIMIT * peak_opening {
        return Err(format!(
            "a toe shift of {s} mm adds {} mm to every opening, more than {NEGATIVE_SHIFT_LIMIT} of the \
             opening at the peak load ({peak_opening} mm at line {}): a negative shift puts the origin \
             before the first row (a machine zeroed under a small preload), not half the way to the peak",
            -s, rec.lines[w.rows[top]]
        ));
    }
    if before > top {
        return Err(format!(
            "a toe shift of {s} mm removes the rows up to the peak load (opening {} mm at line {})",
            rec.opening[w.rows[top]], rec.lines[w.rows[top]]
        ));
    }
    receipt.rows_removed = w.remove_first(before);
    Ok(receipt)
}

#[cfg(test)]
#[path = "rules_tests.rs"]
mod tests;
