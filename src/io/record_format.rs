//! How a record file is laid out: the column separator and the column map with units
//! (`--columns opening=Disp,load=Force:kN,crack=CrackExt`, or a config `[record]` table).
//!
//! ```text
//! map      = entry ("," entry)*            entry = quantity "=" ["-"] column [":" unit]
//! quantity   dimension   units (factor to mm, N or s)
//! opening    length      mm (1), cm (10), m (1000), in (25.4), µm | um (0.001)
//! crack      length      ″
//! delta1/2   length      ″
//! load       force       N (1), kN (1000), lbf (4.4482216152605)
//! load1/2    force       ″
//! time       time        s (1), min (60), ms (0.001)
//! specimen   —           no unit
//! complete   opening + load (mode I)  or  delta1 + delta2 + load1 + load2 (mixed mode)
//! ```
//!
//! A value in the file times the factor of its unit is the value in mm, N or s. Without a
//! unit the column is in mm, N or s. The unit is what follows the last `:`, so a column
//! whose own name holds a `:` is mapped with its unit written out (`opening=A:B:mm`).
//! Units are read without regard to case. A `-` before the column negates its values, for a
//! machine that records the opening or the load negative as the arms separate
//! (`load=-Force:kN`); a column whose own name starts with `-` cannot be mapped.
//!
//! ```toml
//! [record]
//! delimiter = ";"                 # optional: ",", ";" or "\t" (also comma, semicolon, tab)
//! columns = { opening = "Disp", load = "Force:kN", crack = "CrackExt" }
//! ```
use std::str::FromStr;

use serde::{Deserialize, Serialize, Serializer};

use super::delimited::Delimiter;
use super::units::{Dimension, Unit};
use crate::reduction::{CleaningOptions, ToeMode};

/// Errors of a record format: a column map or separator that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RecordFormatError {
    /// An entry that is not `quantity=column[:unit]`.
    #[error("column map entry '{entry}': expected quantity=column[:unit], e.g. opening=Disp,load=Force:kN")]
    Entry {
        /// The entry as written.
        entry: String,
    },
    /// A quantity that the map does not know.
    #[error("column map: unknown quantity '{quantity}'; allowed: {}", QUANTITY_NAMES.join(", "))]
    Quantity {
        /// The quantity as written.
        quantity: String,
    },
    /// A quantity given twice.
    #[error("column map: {quantity} is given twice")]
    Repeated {
        /// The quantity.
        quantity: &'static str,
    },
    /// A unit that is not known, or not of the quantity's dimension.
    #[error(
        "column map: unit '{unit}'{} is not allowed; allowed: {allowed} \
         (a column whose name holds ':' is written with its unit, e.g. A:B:mm)",
        quantity.map(|q| format!(" of {q}")).unwrap_or_default()
    )]
    Unit {
        /// The quantity, once known.
        quantity: Option<&'static str>,
        /// The unit as written.
        unit: String,
        /// The units allowed.
        allowed: String,
    },
    /// One column mapped to two quantities.
    #[error("column map: column '{column}' is mapped to both {first} and {second}")]
    SameColumn {
        /// The column.
        column: String,
        /// First quantity.
        first: &'static str,
        /// Second quantity.
        second: &'static str,
    },
    /// A map that does not give a complete set of quantities.
    #[error("column map: {0}")]
    Incomplete(String),
    /// A separator that is not allowed.
    #[error("delimiter '{0}' is not allowed; allowed: ',', ';', tab (or comma, semicolon, tab)")]
    Delimiter(String),
}

/// One mapped column: the file's column name and the unit of its values.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
#[serde(try_from = "String")]
pub struct ColumnSpec {
    /// Column name in the file's header (compared after trimming whitespace).
    pub column: String,
    /// Unit of the values; `None` for mm, N or s (and for the specimen column).
    pub unit: Option<Unit>,
    /// The values are negated (written `-column`): a machine's sign convention.
    pub negated: bool,
}

impl ColumnSpec {
    /// The factor that takes a value of the file to mm, N or s: the unit's, negated.
    pub fn factor(&self) -> f64 {
        let f = self.unit.map_or(1.0, |u| u.factor());
        if self.negated {
            -f
        } else {
            f
        }
    }
}

impl FromStr for ColumnSpec {
    type Err = RecordFormatError;

    /// Parses `column[:unit]` (the unit is what follows the last `:`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (column, unit) = match s.rsplit_once(':') {
            Some((c, u)) => (c.trim(), Some(u.parse::<Unit>()?)),
            None => (s.trim(), None),
        };
        let (column, negated) = match column.strip_prefix('-') {
            Some(c) => (c.trim(), true),
            None => (column, false),
        };
        if column.is_empty() {
            return Err(RecordFormatError::Entry { entry: s.to_string() });
        }
        Ok(Self {
            column: column.to_string(),
            unit,
            negated,
        })
    }
}

impl Serialize for ColumnSpec {
    /// As `[-]column[:unit]`, the form [`FromStr`] reads back.
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let sign = if self.negated { "-" } else { "" };
        match self.unit {
            Some(u) => s.serialize_str(&format!("{sign}{}:{}", self.column, u.name())),
            None => s.serialize_str(&format!("{sign}{}", self.column)),
        }
    }
}

impl TryFrom<String> for ColumnSpec {
    type Error = RecordFormatError;
    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse()
    }
}

/// The quantity names, in the order of [`ColumnMap::entries`].
const QUANTITY_NAMES: [&str; 9] = [
    "opening", "load", "crack", "delta1", "delta2", "load1", "load2", "specimen", "time",
];

/// Which file column holds each quantity. Columns not in the map are kept as text and
/// never parsed.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColumnMap {
    /// Load-line opening δ₁ + δ₂ (mode I), a length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub opening: Option<ColumnSpec>,
    /// Load F₁ = F₂ (mode I), a force.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<ColumnSpec>,
    /// Crack length from the load line, a length (`NaN` or empty: not measured).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crack: Option<ColumnSpec>,
    /// Top-arm displacement δ₁ (mixed mode), a length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta1: Option<ColumnSpec>,
    /// Bottom-arm displacement δ₂ (mixed mode), a length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta2: Option<ColumnSpec>,
    /// Top-arm load F₁ (mixed mode), a force.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load1: Option<ColumnSpec>,
    /// Bottom-arm load F₂ (mixed mode), a force.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load2: Option<ColumnSpec>,
    /// Specimen name (several specimens in one file), no unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub specimen: Option<ColumnSpec>,
    /// Test time, kept in s (not needed by any command).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<ColumnSpec>,
}

impl ColumnMap {
    /// (quantity, its dimension (`None`: no unit), the entry), in a fixed order.
    pub(crate) fn entries(&self) -> [(&'static str, Option<Dimension>, &Option<ColumnSpec>); 9] {
        use Dimension::{Force, Length, Time};
        [
            ("opening", Some(Length), &self.opening),
            ("load", Some(Force), &self.load),
            ("crack", Some(Length), &self.crack),
            ("delta1", Some(Length), &self.delta1),
            ("delta2", Some(Length), &self.delta2),
            ("load1", Some(Force), &self.load1),
            ("load2", Some(Force), &self.load2),
            ("specimen", None, &self.specimen),
            ("time", Some(Time), &self.time),
        ]
    }

    /// The entry of a quantity by its name, for the parser.
    fn slot(&mut self, quantity: &str) -> Option<(&'static str, &mut Option<ColumnSpec>)> {
        Some(match quantity {
            "opening" => ("opening", &mut self.opening),
            "load" => ("load", &mut self.load),
            "crack" => ("crack", &mut self.crack),
            "delta1" => ("delta1", &mut self.delta1),
            "delta2" => ("delta2", &mut self.delta2),
            "load1" => ("load1", &mut self.load1),
            "load2" => ("load2", &mut self.load2),
            "specimen" => ("specimen", &mut self.specimen),
            "time" => ("time", &mut self.time),
            _ => return None,
        })
    }

    /// True for a mixed-mode map (δ₁, δ₂, F₁, F₂).
    pub fn is_mixed(&self) -> bool {
        self.delta1.is_some() || self.delta2.is_some() || self.load1.is_some() || self.load2.is_some()
    }

    /// Checks units against dimensions, distinct columns, and a complete set (module doc).
    ///
    /// # Errors
    /// [`RecordFormatError::Unit`], [`RecordFormatError::SameColumn`] or
    /// [`RecordFormatError::Incomplete`].
    pub fn validate(&self) -> Result<(), RecordFormatError> {
        let entries = self.entries();
        for (k, (quantity, dimension, spec)) in entries.iter().enumerate() {
            let Some(spec) = spec else { continue };
            if spec.negated && dimension.is_none() {
                return Err(RecordFormatError::Incomplete(format!(
                    "{quantity}=-{}: a {quantity} column has no sign to negate",
                    spec.column
                )));
            }
            if let Some(unit) = spec.unit {
                if Some(unit.dimension()) != *dimension {
                    return Err(RecordFormatError::Unit {
                        quantity: Some(quantity),
                        unit: unit.name().to_string(),
                        allowed: dimension.map_or("none".into(), |d| Unit::allowed(Some(d))),
                    });
                }
            }
            let earlier = entries[..k]
                .iter()
                .find(|(_, _, s)| s.as_ref().is_some_and(|s| s.column == spec.column));
            if let Some((first, _, _)) = earlier {
                return Err(RecordFormatError::SameColumn {
                    column: spec.column.clone(),
                    first,
                    second: quantity,
                });
            }
        }
        let given: Vec<&str> = entries.iter().filter(|e| e.2.is_some()).map(|e| e.0).collect();
        let mode_i = self.opening.is_some() && self.load.is_some();
        let mixed = [&self.delta1, &self.delta2, &self.load1, &self.load2]
            .iter()
            .all(|s| s.is_some());
        let both = (self.opening.is_some() || self.load.is_some()) && self.is_mixed();
        if both || !(mode_i || mixed) {
            return Err(RecordFormatError::Incomplete(format!(
                "give opening and load (mode I) or delta1, delta2, load1 and load2 (mixed mode); got {}",
                if given.is_empty() {
                    "nothing".to_string()
                } else {
                    given.join(", ")
                }
            )));
        }
        Ok(())
    }
}

impl FromStr for ColumnMap {
    type Err = RecordFormatError;

    /// Parses and validates `quantity=column[:unit],…` (module doc).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut map = ColumnMap::default();
        for entry in s.split(',').map(str::trim).filter(|e| !e.is_empty()) {
            let (quantity, spec) = entry
                .split_once('=')
                .ok_or_else(|| RecordFormatError::Entry { entry: entry.into() })?;
            let q = quantity.trim();
            let (name, slot) = map
                .slot(q)
                .ok_or_else(|| RecordFormatError::Quantity { quantity: q.into() })?;
            if slot.is_some() {
                return Err(RecordFormatError::Repeated { quantity: name });
            }
            *slot = Some(spec.parse()?);
        }
        map.validate()?;
        Ok(map)
    }
}

/// How to read a record file: the separator and the column map (module doc). The default
/// detects the separator and uses the fixed column names (`displacement_mm, load_N,
/// crack_length_mm` or `delta1_mm, delta2_mm, load1_N, load2_N`).
#[derive(Clone, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordFormat {
    /// Column separator; `None` detects it from the header line.
    #[serde(default)]
    pub delimiter: Option<Delimiter>,
    /// Column map; `None` uses the fixed column names and their unit rules.
    #[serde(default)]
    pub columns: Option<ColumnMap>,
}

/// How the records of a specimen are read and cleaned: a specimen config's `[record]` table
/// (`delimiter`, `columns`, `toe`), e.g. for the measured laminate records
///
/// ```toml
/// [record]
/// columns = { opening = "Disp", load = "Force", crack = "CrackExt" }
/// toe = "steepest"
/// ```
///
/// The defaults of every command that reads a record against the config; the command line's
/// `--delimiter`, `--columns` and `--toe` override each of them.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordDefaults {
    /// Column separator; `None` detects it from the header line.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delimiter: Option<Delimiter>,
    /// Column map; `None` uses the fixed column names and their unit rules.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub columns: Option<ColumnMap>,
    /// Toe compensation (`"off"`, `"auto"`, `"steepest"` or a shift in mm); `None`: off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub toe: Option<ToeMode>,
}

impl RecordDefaults {
    /// Whether the table sets nothing (left out of a written config).
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }

    /// `given` (the command line's), with this table's separator and column map where it
    /// has none.
    pub fn format(&self, given: &RecordFormat) -> RecordFormat {
        RecordFormat {
            delimiter: given.delimiter.or(self.delimiter),
            columns: given.columns.clone().or_else(|| self.columns.clone()),
        }
    }

    /// `given` (the command line's), with this table's toe compensation where it asks for
    /// none.
    pub fn cleaning(&self, given: &CleaningOptions) -> CleaningOptions {
        CleaningOptions {
            toe: given.toe.or(self.toe),
            ..*given
        }
    }
}

impl RecordFormat {
    /// A format with a column map and a detected separator.
    pub fn with_columns(columns: ColumnMap) -> Self {
        Self {
            delimiter: None,
            columns: Some(columns),
        }
    }

    /// Checks the column map (a deserialized or hand-built format).
    ///
    /// # Errors
    /// The first [`RecordFormatError`] of [`ColumnMap::validate`].
    pub fn validate(&self) -> Result<(), RecordFormatError> {
        self.columns.as_ref().map_or(Ok(()), ColumnMap::validate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map_err(s: &str) -> String {
        s.parse::<ColumnMap>().unwrap_err().to_string()
    }

    #[test]
    fn bad_maps_say_what_is_wrong_and_what_is_allowed() {
        let e = map_err("opening");
        assert!(e.contains("'opening'") && e.contains("quantity=column"), "{e}");
        let e = map_err("width=W,opening=D,load=F");
        assert!(e.contains("'width'") && e.contains("opening, load, crack"), "{e}");
        let e = map_err("opening=D,load=F,opening=E");
        assert!(e.contains("opening is given twice"), "{e}");
        let e = map_err("opening=D:kip,load=F");
        assert!(
            e.contains("'kip'") && e.contains("mm, cm") && e.contains("A:B:mm"),
            "{e}"
        );
        let e = map_err("opening=D:kN,load=F");
        assert!(e.contains("'kN' of opening") && e.contains("mm, cm, m, in"), "{e}");
        assert!(!e.contains("lbf"), "{e}");
        let e = map_err("opening=D,load=F,time=T:mm");
        assert!(e.contains("of time") && e.contains("s, min, ms"), "{e}");
        let e = map_err("opening=D,load=F,specimen=S:mm");
        assert!(e.contains("of specimen") && e.contains("none"), "{e}");
        let e = map_err("opening=D,load=D");
        assert!(e.contains("'D'") && e.contains("opening and load"), "{e}");
        let e = map_err("opening=D");
        assert!(e.contains("(mode I)") && e.contains("got opening"), "{e}");
        let e = map_err("opening=D,load=F,delta1=A,delta2=B,load1=C,load2=E");
        assert!(e.contains("mixed mode"), "{e}");
        let e = map_err("delta1=A,delta2=B,load1=C");
        assert!(e.contains("got delta1, delta2, load1"), "{e}");
        let e = map_err(" ");
        assert!(e.contains("got nothing"), "{e}");
        let e = map_err("opening=:mm,load=F");
        assert!(e.contains("entry ':mm'"), "{e}");
    }

    #[test]
    fn maps_parse_with_units_and_factors() {
        let m: ColumnMap = "opening=Disp:in, load=Force:kN,crack=Crack Ext:µm,time=T:min,specimen=id"
            .parse()
            .unwrap();
        assert_eq!(m.opening.as_ref().unwrap().unit, Some(Unit::In));
        assert_eq!(m.crack.as_ref().unwrap().column, "Crack Ext");
        assert_eq!(m.crack.as_ref().unwrap().unit.unwrap().factor(), 1e-3);
        assert_eq!(m.load.as_ref().unwrap().unit.unwrap().factor(), 1000.0);
        assert_eq!(m.time.as_ref().unwrap().unit.unwrap().factor(), 60.0);
        assert_eq!(m.specimen.as_ref().unwrap().unit, None);
        assert!(!m.is_mixed());
        let m: ColumnMap = "delta1=a:b:UM,delta2=c:cm,load1=f:LBF,load2=g:N".parse().unwrap();
        assert!(m.is_mixed());
        assert_eq!(m.delta1.as_ref().unwrap().column, "a:b");
        assert_eq!(m.delta1.as_ref().unwrap().unit, Some(Unit::Um));
        assert_eq!(m.load1.as_ref().unwrap().unit, Some(Unit::Lbf));
        // a leading '-' negates the column, and serializes back
        let m: ColumnMap = "opening=Disp,load=-Force:kN,crack=CrackExt".parse().unwrap();
        let load = m.load.as_ref().unwrap();
        assert!(load.negated && load.column == "Force" && load.factor() == -1000.0);
        assert!(!m.opening.as_ref().unwrap().negated);
        assert_eq!(serde_json::to_string(load).unwrap(), "\"-Force:kN\"");
        let e = "opening=Disp,load=F,specimen=-id".parse::<ColumnMap>().unwrap_err();
        assert!(e.to_string().contains("no sign to negate"), "{e}");
    }

    #[test]
    fn record_table_deserializes_and_refuses_unknown_fields() {
        let f: RecordFormat = toml::from_str(
            "delimiter = \";\"\ncolumns = { opening = \"Disp\", load = \"Force:kN\", crack = \"CrackExt\" }",
        )
        .unwrap();
        assert_eq!(f.delimiter, Some(Delimiter::Semicolon));
        f.validate().unwrap();
        assert_eq!(f.columns.unwrap().load.unwrap().unit, Some(Unit::KN));
        let e = toml::from_str::<RecordFormat>("delimter = \",\"")
            .unwrap_err()
            .to_string();
        assert!(e.contains("delimter"), "{e}");
        let e = toml::from_str::<RecordFormat>("columns = { opening = \"D\", force = \"F\" }")
            .unwrap_err()
            .to_string();
        assert!(e.contains("force"), "{e}");
        let f: RecordFormat = toml::from_str("columns = { opening = \"D\" }").unwrap();
        assert!(f.validate().unwrap_err().to_string().contains("opening and load"));
        assert_eq!(RecordFormat::default().validate(), Ok(()));
    }
}
