//! A parameter range `low,high` as given to a job (the `--tau-range`, `--k0-range` of the
//! command line): exactly two numbers.
use std::str::FromStr;

use super::WorkflowError;

/// A search range of one parameter: exactly two numbers. Their order and sign are checked
/// by the job that uses them (a design region needs 0 < low < high, see
/// [`crate::doe::Region::new`]), so that every message names the parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamRange {
    /// Lower end.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

impl ParamRange {
    /// The range from its two ends.
    pub fn new(low: f64, high: f64) -> Self {
        Self { low, high }
    }

    /// `[low, high]`.
    pub fn bounds(self) -> [f64; 2] {
        [self.low, self.high]
    }
}

impl FromStr for ParamRange {
    type Err = WorkflowError;

    /// Parses `low,high`: two finite numbers separated by a comma (spaces allowed).
    ///
    /// # Errors
    /// [`WorkflowError::Range`] for one value or more than two, [`WorkflowError::RangeValue`]
    /// for a part that is not a finite number.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let [low, high] = parts[..] else {
            return Err(WorkflowError::Range {
                text: text.to_string(),
                count: parts.len(),
            });
        };
        let number = |value: &str| {
            value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| WorkflowError::RangeValue {
                    text: text.to_string(),
                    value: value.to_string(),
                })
        };
        Ok(Self::new(number(low)?, number(high)?))
    }
}

impl std::fmt::Display for ParamRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{}", self.low, self.high)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_value_three_values_and_text_are_refused() {
        let e = "10".parse::<ParamRange>().unwrap_err().to_string();
        assert!(e.contains("two numbers") && e.contains("got 1 value)"), "{e}");
        let e = "8,16,20".parse::<ParamRange>().unwrap_err().to_string();
        assert!(e.contains("got 3 values"), "{e}");
        let e = "8,x".parse::<ParamRange>().unwrap_err().to_string();
        assert!(e.contains("'x' is not a number"), "{e}");
        assert!("8,inf".parse::<ParamRange>().is_err());
        assert!("".parse::<ParamRange>().is_err());
    }

    #[test]
    fn two_numbers_parse_in_order_and_print_back() {
        let r: ParamRange = " -5, 16.5".parse().unwrap();
        assert_eq!(r.bounds(), [-5.0, 16.5]);
        assert_eq!(r.to_string(), "-5,16.5");
        assert_eq!("8,16".parse::<ParamRange>().unwrap(), ParamRange::new(8.0, 16.0));
    }
}
