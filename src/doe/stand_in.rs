//! A stand-in forward model for the tests of the fit's machinery: a closed-form load over
//! 0…1.5 mm in place of a specimen model, so that a design, a refinement or a profile runs in
//! microseconds with its answer known.
use super::{ForwardModel, ParamVector};
use crate::solver::{Curve, CurvePoint, RunError};

/// P(δ) = `load`(the parameters in the order of `names`, δ) at δ = 0, 0.01, …, 1.5 mm (an
/// absent parameter is 1); the law exists only up to `upper` = (parameter, largest value),
/// if given (a bridging exponent's range).
pub(super) struct StandIn {
    pub names: &'static [&'static str],
    pub load: fn(&[f64], f64) -> f64,
    pub upper: Option<(&'static str, f64)>,
}

impl StandIn {
    /// The openings of every curve.
    pub fn openings() -> impl Iterator<Item = f64> {
        (0..=150).map(|i| 0.01 * i as f64)
    }
}

impl ForwardModel for StandIn {
    fn parameter_names(&self) -> Vec<String> {
        self.names.iter().map(|n| n.to_string()).collect()
    }
    fn simulate(&self, p: &ParamVector) -> Result<Curve, RunError> {
        let values: Vec<f64> = self.names.iter().map(|n| p.get(n).unwrap_or(1.0)).collect();
        Ok(Curve {
            points: Self::openings()
                .map(|d| CurvePoint {
                    opening_mm: d,
                    load_n: (self.load)(&values, d),
                    ..CurvePoint::unloaded(0.0)
                })
                .collect(),
            ..Curve::default()
        })
    }
    fn admissible(&self, p: &ParamVector) -> Result<(), RunError> {
        match self.upper {
            Some((name, max)) if p.get(name).is_some_and(|v| v > max) => {
                Err(RunError::Input(crate::error::InputError::Requirement {
                    field: name,
                    requirement: "at most the stand-in's upper limit",
                    value: p.get(name).map_or(String::new(), |v| v.to_string()),
                }))
            }
            _ => Ok(()),
        }
    }
    fn describe(&self) -> String {
        format!("stand-in ({})", self.names.join(", "))
    }
    fn identity(&self) -> u64 {
        self.load as usize as u64
    }
}
