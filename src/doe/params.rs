//! A point in law-parameter space: the fitted parameters by name, with their values.
//!
//! ```text
//! ParamVector { names: [tau_i, k0_i, g_ic], values: [11.6, 2940, 0.4663] }
//! serialized as {"tau_i": 11.6, "k0_i": 2940, "g_ic": 0.4663} (in order)
//! ```
//! The names are those of [`crate::cohesive::CohesiveLaw::parameter_names`]: the forward
//! model applies them to its law by name, so that any law family plugs in.
use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};

/// Named parameter values (the fitted subset of a law's parameters).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ParamVector {
    /// Parameter names, in order.
    pub names: Vec<String>,
    /// Their values, in the same order.
    pub values: Vec<f64>,
}

impl ParamVector {
    /// The vector of `names` (as many as `values`; extra ones of either are dropped).
    pub fn new(names: &[String], values: &[f64]) -> Self {
        let n = names.len().min(values.len());
        Self {
            names: names[..n].to_vec(),
            values: values[..n].to_vec(),
        }
    }

    /// The paper's pair: τ_cr (`tau_i` \[MPa\]) and K₀ (`k0_i` \[N/mm³\]) of the bilinear law.
    pub fn tau_k0(tau_cr: f64, k0: f64) -> Self {
        Self {
            names: vec![super::TAU_I.to_string(), super::K0_I.to_string()],
            values: vec![tau_cr, k0],
        }
    }

    /// The value of `name`, if it is one of the parameters.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.names.iter().position(|n| n == name).map(|i| self.values[i])
    }

    /// (name, value) pairs, in order.
    pub fn pairs(&self) -> impl Iterator<Item = (&str, f64)> {
        self.names.iter().map(String::as_str).zip(self.values.iter().copied())
    }

    /// `name value, name value` with 4 significant decimals, for notes and logs.
    pub fn describe(&self) -> String {
        self.pairs()
            .map(|(n, v)| format!("{n} {v:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// `x` with four significant figures (no decimals from 1000 on), for verdicts and legends;
/// zero and non-finite values as they are (they have no leading digit).
pub fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 20) as usize;
    format!("{x:.digits$}")
}

/// The symbol and unit of a law parameter by name, for verdicts and tables (the name itself
/// and no unit for a name this table does not know).
pub fn symbol_and_unit(name: &str) -> (&str, &'static str) {
    match name {
        "tau_i" => ("τ_cr", "MPa"),
        "k0_i" | "k0" => ("K₀", "N/mm³"),
        "g_ic" => ("G_Ic", "N/mm"),
        "tau_ii" => ("τ_II", "MPa"),
        "k0_ii" => ("K₀,II", "N/mm³"),
        "g_iic" => ("G_IIc", "N/mm"),
        "tau_tip" => ("τ₁", "MPa"),
        "g_tip" => ("G₁", "N/mm"),
        "tau_bridge" => ("τ₂", "MPa"),
        "g_bridge" => ("G₂", "N/mm"),
        "bridge_exponent" => ("n", ""),
        other => (other, ""),
    }
}

impl Serialize for ParamVector {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.names.len()))?;
        for (n, v) in self.pairs() {
            m.serialize_entry(n, &v)?;
        }
        m.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four significant figures, none lost to decimals from 1000 on; zero, ∞ and NaN as
    /// they are (no leading digit to count from), tiny values without a runaway precision.
    #[test]
    fn significant_keeps_four_figures() {
        assert_eq!(significant(0.35641), "0.3564");
        assert_eq!(significant(35.0), "35.00");
        assert_eq!(significant(10000.0), "10000");
        assert_eq!(significant(-2.5), "-2.500");
        assert_eq!(significant(0.0), "0");
        assert_eq!(significant(f64::INFINITY), "inf");
        assert_eq!(significant(1e-30).len(), "0.".len() + 20);
    }

    #[test]
    fn named_values_serialize_in_order() {
        let p = ParamVector::new(&["tau_i".into(), "k0_i".into()], &[11.5, 2500.0]);
        assert_eq!(p.get("k0_i"), Some(2500.0));
        assert_eq!(p.get("g_ic"), None);
        assert_eq!(serde_json::to_string(&p).unwrap(), r#"{"tau_i":11.5,"k0_i":2500.0}"#);
        assert_eq!(p.describe(), "tau_i 11.5000, k0_i 2500.0000");
    }
}
