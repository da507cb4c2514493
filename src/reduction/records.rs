//! Test records of one DCB specimen as plain vectors, and their admissibility checks.
//!
//! ```text
//! record j:  opening δ_j = δ₁ + δ₂ [mm], F₁,j and F₂,j [N], crack length a_j [mm] or none
//! rules:     every value finite;  a_j ≥ 0;  a_j ≥ a_i for i < j (a crack does not heal);
//!            F₁ = F₂ = 0 only where δ = 0 (the unloaded origin)
//! ```
//!
//! A mode I file (`displacement_mm, load_N`) becomes δ = displacement, F₁ = F₂ = load.
use super::ReductionError;

/// Names of the file columns behind each field, for error messages.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColumnNames {
    /// Column(s) of the opening δ₁ + δ₂ (`displacement_mm` or `delta1_mm+delta2_mm`).
    pub opening: String,
    /// Column of F₁ (`load_N` or `load1_N`).
    pub load1: String,
    /// Column of F₂ (`load_N` or `load2_N`).
    pub load2: String,
    /// Column of the crack length (`crack_length_mm`).
    pub crack_length: String,
}

impl ColumnNames {
    /// The names of a mode I file.
    pub fn mode_i() -> Self {
        Self {
            opening: "displacement_mm".into(),
            load1: "load_N".into(),
            load2: "load_N".into(),
            crack_length: "crack_length_mm".into(),
        }
    }

    /// The names of a mixed-mode file.
    pub fn mixed() -> Self {
        Self {
            opening: "delta1_mm+delta2_mm".into(),
            load1: "load1_N".into(),
            load2: "load2_N".into(),
            crack_length: "crack_length_mm".into(),
        }
    }
}

/// The records of one specimen, in test order, in mm and N.
#[derive(Clone, Debug, PartialEq)]
pub struct TestRecords {
    /// Specimen name used in outputs.
    pub specimen: String,
    /// Source file, for error messages.
    pub source: String,
    /// Line of each record in its file (1-based, counting the header and comments).
    pub lines: Vec<usize>,
    /// Load-line opening δ₁ + δ₂ \[mm\].
    pub opening: Vec<f64>,
    /// Load-line displacement of the top arm δ₁ \[mm\] (δ/2 for mode I records).
    pub delta1: Vec<f64>,
    /// Top-arm load F₁ \[N\].
    pub load1: Vec<f64>,
    /// Bottom-arm load F₂ \[N\].
    pub load2: Vec<f64>,
    /// Crack length from the load line \[mm\]; `None` where it was not measured.
    pub crack_length: Vec<Option<f64>>,
    /// Column names behind the fields.
    pub columns: ColumnNames,
    /// The load window of the initial linear part, fractions [lo, hi] of the peak load, when
    /// the cleaning identified it (the steepest toe line, `ToeMode::Steepest`); `None`: each
    /// check that fits an initial line takes its own default window.
    pub initial_window: Option<[f64; 2]>,
}

impl TestRecords {
    /// Number of records.
    pub fn len(&self) -> usize {
        self.opening.len()
    }

    /// True when there are no records.
    pub fn is_empty(&self) -> bool {
        self.opening.is_empty()
    }

    /// A bad-record error at record `j`.
    pub(crate) fn bad(&self, j: usize, column: &str, value: f64, requirement: String) -> ReductionError {
        ReductionError::BadRecord {
            file: self.source.clone(),
            line: self.lines.get(j).copied().unwrap_or(j + 1),
            column: column.to_string(),
            value,
            requirement,
        }
    }

    /// Checks the rules of the module doc, in record order.
    ///
    /// # Errors
    /// [`ReductionError::BadRecord`] naming file, line, column, value and the rule;
    /// [`ReductionError::Requirement`] when the vectors have different lengths.
    pub fn validate(&self) -> Result<(), ReductionError> {
        self.check(true)
    }

    /// The checks of [`TestRecords::validate`] that hold for raw records too (equal lengths,
    /// finite values, a ≥ 0), without the two rules that cleaning restores (a crack that
    /// does not decrease, no zero load away from the origin).
    ///
    /// # Errors
    /// As [`TestRecords::validate`].
    pub(crate) fn validate_values(&self) -> Result<(), ReductionError> {
        self.check(false)
    }

    fn check(&self, order: bool) -> Result<(), ReductionError> {
        let n = self.len();
        if [
            self.lines.len(),
            self.delta1.len(),
            self.load1.len(),
            self.load2.len(),
            self.crack_length.len(),
        ]
        .iter()
        .any(|&m| m != n)
        {
            return Err(ReductionError::Requirement("all record vectors have the same length"));
        }
        let c = &self.columns;
        let mut last: Option<(f64, usize)> = None;
        for j in 0..n {
            let fields = [
                (&c.opening, self.opening[j]),
                (&c.load1, self.load1[j]),
                (&c.load2, self.load2[j]),
            ];
            for (name, v) in fields {
                if !v.is_finite() {
                    return Err(self.bad(j, name, v, "a finite number".into()));
                }
            }
            if order && self.load1[j] == 0.0 && self.load2[j] == 0.0 && self.opening[j] != 0.0 {
                return Err(self.bad(j, &c.load1, 0.0, "a non-zero load where the opening is non-zero".into()));
            }
            if let Some(a) = self.crack_length[j] {
                if !a.is_finite() {
                    return Err(self.bad(j, &c.crack_length, a, "a finite number".into()));
                }
                if a < 0.0 {
                    return Err(self.bad(j, &c.crack_length, a, "crack length ≥ 0".into()));
                }
                if let Some((prev, line)) = last.filter(|_| order) {
                    if a < prev {
                        let why = format!("crack length must not decrease (it was {prev} at line {line})");
                        return Err(self.bad(j, &c.crack_length, a, why));
                    }
                }
                last = Some((a, self.lines[j]));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Records with the given openings, loads and crack lengths, mode I columns.
    pub(crate) fn records(opening: &[f64], load: &[f64], a: &[Option<f64>]) -> TestRecords {
        TestRecords {
            specimen: "s".into(),
            source: "s.csv".into(),
            lines: (0..opening.len()).map(|j| j + 2).collect(),
            opening: opening.to_vec(),
            delta1: opening.iter().map(|d| 0.5 * d).collect(),
            load1: load.to_vec(),
            load2: load.to_vec(),
            crack_length: a.to_vec(),
            columns: ColumnNames::mode_i(),
            initial_window: None,
        }
    }

    fn err_text(r: &TestRecords) -> String {
        r.validate().unwrap_err().to_string()
    }

    #[test]
    fn negative_crack_length_names_file_line_column() {
        let r = records(&[0.1, 0.2], &[1.0, 2.0], &[Some(1.0), Some(-1.0)]);
        let e = err_text(&r);
        assert!(
            e.contains("s.csv") && e.contains("line 3") && e.contains("crack_length_mm") && e.contains("≥ 0"),
            "{e}"
        );
    }

    #[test]
    fn decreasing_crack_length_is_refused() {
        let r = records(&[0.1, 0.2, 0.3], &[1.0, 2.0, 2.0], &[Some(5.0), None, Some(4.0)]);
        let e = err_text(&r);
        assert!(
            e.contains("line 4") && e.contains("must not decrease") && e.contains("line 2"),
            "{e}"
        );
    }

    #[test]
    fn zero_load_with_opening_is_refused_but_origin_is_allowed() {
        let r = records(&[0.0, 0.2], &[0.0, 0.0], &[Some(5.0), Some(5.0)]);
        let e = err_text(&r);
        assert!(
            e.contains("line 3") && e.contains("load_N") && e.contains("non-zero load"),
            "{e}"
        );
        assert!(records(&[0.0, 0.2], &[0.0, 1.0], &[Some(5.0), Some(5.0)])
            .validate()
            .is_ok());
    }

    #[test]
    fn nan_is_refused_in_every_column() {
        let e = err_text(&records(&[f64::NAN], &[1.0], &[None]));
        assert!(e.contains("displacement_mm") && e.contains("finite"), "{e}");
        let e = err_text(&records(&[0.1], &[f64::INFINITY], &[None]));
        assert!(e.contains("load_N"), "{e}");
        let e = err_text(&records(&[0.1], &[1.0], &[Some(f64::NAN)]));
        assert!(e.contains("crack_length_mm"), "{e}");
    }

    #[test]
    fn unequal_lengths_are_refused() {
        let mut r = records(&[0.1, 0.2], &[1.0, 2.0], &[None, None]);
        r.load2.pop();
        assert!(matches!(r.validate(), Err(ReductionError::Requirement(_))));
        assert_eq!(r.len(), 2);
        assert!(!r.is_empty());
    }
}
