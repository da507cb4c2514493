//! Units of record columns and their factors to mm, N and s.
//!
//! ```text
//! length  mm (1), cm (10), m (1000), in (25.4), µm | um (0.001)      → mm
//! force   N (1), kN (1000), lbf (4.4482216152605)                     → N
//! time    s (1), min (60), ms (0.001)                                 → s
//! value in mm, N or s = value in the file × factor of its unit
//! ```
//!
//! Unit names are read without regard to case (`KN`, `kn` and `kN` are the same).
use std::str::FromStr;

use super::record_format::RecordFormatError;

/// The dimension of a quantity, and so the units it accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dimension {
    /// mm, cm, m, in, µm.
    Length,
    /// N, kN, lbf.
    Force,
    /// s, min, ms.
    Time,
}

/// A unit of a record column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    /// Millimetre.
    Mm,
    /// Centimetre.
    Cm,
    /// Metre.
    M,
    /// Inch.
    In,
    /// Micrometre.
    Um,
    /// Newton.
    N,
    /// Kilonewton.
    KN,
    /// Pound-force.
    Lbf,
    /// Second.
    S,
    /// Minute.
    Min,
    /// Millisecond.
    Ms,
}

/// Every unit: (unit, names accepted, dimension, factor to mm, N or s).
const UNITS: [(Unit, &[&str], Dimension, f64); 11] = [
    (Unit::Mm, &["mm"], Dimension::Length, 1.0),
    (Unit::Cm, &["cm"], Dimension::Length, 10.0),
    (Unit::M, &["m"], Dimension::Length, 1000.0),
    (Unit::In, &["in"], Dimension::Length, 25.4),
    (Unit::Um, &["µm", "μm", "um"], Dimension::Length, 1e-3),
    (Unit::N, &["N"], Dimension::Force, 1.0),
    (Unit::KN, &["kN"], Dimension::Force, 1000.0),
    (Unit::Lbf, &["lbf"], Dimension::Force, 4.448_221_615_260_5),
    (Unit::S, &["s"], Dimension::Time, 1.0),
    (Unit::Min, &["min"], Dimension::Time, 60.0),
    (Unit::Ms, &["ms"], Dimension::Time, 1e-3),
];

impl Unit {
    /// The unit's row of [`UNITS`] (in the order of the variants).
    fn entry(self) -> &'static (Unit, &'static [&'static str], Dimension, f64) {
        &UNITS[self as usize]
    }

    /// The factor that turns a value in this unit into mm, N or s.
    pub fn factor(self) -> f64 {
        self.entry().3
    }

    /// The dimension of the unit.
    pub fn dimension(self) -> Dimension {
        self.entry().2
    }

    /// The unit's name as written in a map (`mm`, `kN`, `µm`, …).
    pub fn name(self) -> &'static str {
        self.entry().1[0]
    }

    /// The units of one dimension (or of all), as a list for messages.
    pub(crate) fn allowed(dimension: Option<Dimension>) -> String {
        let names: Vec<&str> = UNITS
            .iter()
            .filter(|u| dimension.is_none_or(|d| u.2 == d))
            .flat_map(|u| u.1.iter().copied())
            .collect();
        names.join(", ")
    }
}

impl FromStr for Unit {
    type Err = RecordFormatError;

    /// Parses a unit name, without regard to case.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        UNITS
            .iter()
            .find(|u| u.1.iter().any(|n| n.to_lowercase() == t.to_lowercase()))
            .map(|u| u.0)
            .ok_or_else(|| RecordFormatError::Unit {
                quantity: None,
                unit: t.to_string(),
                allowed: Unit::allowed(None),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_units_are_refused_with_the_list() {
        let e = "kip".parse::<Unit>().unwrap_err().to_string();
        assert!(
            e.contains("'kip'") && e.contains("mm, cm, m, in, µm, μm, um, N, kN, lbf, s, min, ms"),
            "{e}"
        );
    }

    #[test]
    fn units_parse_without_case_and_have_their_factors() {
        assert!(UNITS
            .iter()
            .enumerate()
            .all(|(k, u)| u.0 as usize == k && u.0.name() == u.1[0]));
        for (s, u, f) in [
            ("KN", Unit::KN, 1000.0),
            ("um", Unit::Um, 1e-3),
            ("µm", Unit::Um, 1e-3),
            ("IN", Unit::In, 25.4),
        ] {
            assert_eq!(s.parse::<Unit>().unwrap(), u);
            assert_eq!(u.factor(), f);
        }
        assert_eq!(Unit::Lbf.factor(), 4.448_221_615_260_5);
        assert_eq!(Unit::M.dimension(), Dimension::Length);
        assert_eq!(Unit::Min.dimension(), Dimension::Time);
        assert_eq!(Unit::allowed(Some(Dimension::Force)), "N, kN, lbf");
    }
}
