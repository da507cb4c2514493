//! Files in: test records (CSV, one reader for every command), configs (TOML) and the
//! summaries of earlier runs (JSON); it reads and parses, and draws nothing.
//!
//! ```text
//! experiments/*.csv ─► read_experiment[_with] (RecordFormat: separator, column map, units)
//!                   ─► SpecimenRecord { TestRecords, extras, time } ─► reduction, fits
//! configs/*.toml    ─► ReduceConfig::from_file ─► Beam, ReductionOptions
//! DIR/summary.json  ─► gic_from_summary, giic_from_summary (G_Ic, G_IIc for the fits)
//! experiments/*.csv ─► record_label (a record's name in figures: first comment, else file name)
//! ```
mod delimited;
mod record;
mod record_columns;
mod record_format;
mod record_header;
mod reduce_config;
mod summary;
mod units;

pub use delimited::Delimiter;
pub use record::{
    read_curve_records, read_curve_records_with, read_experiment, read_experiment_with, read_load_curve,
    read_load_curve_with, ExtraColumn, SpecimenRecord,
};
pub use record_format::{ColumnMap, ColumnSpec, RecordDefaults, RecordFormat, RecordFormatError};
pub use reduce_config::ReduceConfig;
pub use summary::{
    build_summary, gic_from_summary, giic_from_summary, LocusSummary, ModulusSummary, PooledSummaries, PooledSummary,
    SpecimenSummary, Summary, PLATEAU_RULE,
};
pub use units::{Dimension, Unit};

/// Errors of reading and writing files; each names the file, and the line and column
/// where a value is at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IoError {
    /// The file cannot be opened or read.
    #[error("{file}: cannot read: {message}")]
    Open {
        /// File.
        file: String,
        /// Reason.
        message: String,
    },
    /// The file has a header but no records.
    #[error("{file}: no records")]
    Empty {
        /// File.
        file: String,
    },
    /// A required column is missing.
    #[error("{file}: missing column '{column}' (columns found: {found}){map_from}; other names are mapped with a column map, e.g. --columns {example} or a [record] table")]
    MissingColumn {
        /// File.
        file: String,
        /// Missing column.
        column: String,
        /// Columns present.
        found: String,
        /// A column map of the record's kind (mode I, or mixed mode and mode II).
        example: &'static str,
        /// Where the column map came from, as "; …" (empty: the reader's caller knows).
        map_from: String,
    },
    /// A column of a known quantity in another unit.
    #[error("{file}: column '{column}' is not in an accepted unit; use '{expected}'")]
    UnknownUnit {
        /// File.
        file: String,
        /// Offending column.
        column: String,
        /// The accepted name.
        expected: String,
    },
    /// A cell that is missing or not a finite number.
    #[error("{file}, line {line}, column {column}: '{text}': {why}")]
    BadValue {
        /// File.
        file: String,
        /// Line in the file (1-based).
        line: usize,
        /// Column.
        column: String,
        /// Cell text.
        text: String,
        /// Reason.
        why: String,
    },
    /// A line that cannot be split into cells (an open quote, more cells than the header
    /// has columns, a column that appears twice).
    #[error("{file}, line {line}: {why}")]
    BadLine {
        /// File.
        file: String,
        /// Line in the file (1-based).
        line: usize,
        /// Reason.
        why: String,
    },
    /// A record format (column map, separator) that cannot read the file.
    #[error("{file}: {source}")]
    Format {
        /// File.
        file: String,
        /// The format's error.
        source: RecordFormatError,
    },
    /// A config or summary that does not parse or validate.
    #[error("{file}: {message}")]
    Invalid {
        /// File.
        file: String,
        /// Reason.
        message: String,
    },
    /// The reduction refused the records.
    #[error(transparent)]
    Reduction(#[from] crate::reduction::ReductionError),
    /// Writing an output failed.
    #[error("{file}: cannot write: {message}")]
    Write {
        /// File.
        file: String,
        /// Reason.
        message: String,
    },
}

/// Reads and validates a DCB case (`configs/*.toml`).
///
/// # Errors
/// [`IoError::Open`] or [`IoError::Invalid`] naming the file and the field.
pub fn read_dcb_config(path: &std::path::Path) -> Result<crate::specimen::DcbConfig, IoError> {
    read_toml_with(
        path,
        crate::specimen::parse_dcb_config,
        crate::specimen::DcbConfig::validate,
    )
}

/// Reads a JSON file; errors name the file.
pub(crate) fn read_json(path: &std::path::Path) -> Result<serde_json::Value, IoError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| IoError::Open {
        file: file.clone(),
        message: e.to_string(),
    })?;
    serde_json::from_str(&text).map_err(|e| IoError::Invalid {
        file,
        message: e.to_string(),
    })
}

/// A fit's parameter names and the covariance of their ln θ, in their order.
pub type FitCovariance = (Vec<String>, Vec<Vec<f64>>);

/// The covariance of ln θ of a fit's parameters (`result.uncertainty_basis` of `fit.json`:
/// `parameters`, `covariance_log`), for the prediction band of `simulate --band`; None for a
/// fit without an uncertainty (`--refine nelder-mead`, or a `fit_mode2.json`).
///
/// # Errors
/// [`IoError::Open`] or [`IoError::Invalid`] when the file cannot be read, or the covariance
/// is not a square matrix of finite numbers, one row per parameter name.
pub fn read_fit_covariance(path: &std::path::Path) -> Result<Option<FitCovariance>, IoError> {
    let v = read_json(path)?;
    let Some(basis) = v.pointer("/result/uncertainty_basis").filter(|b| !b.is_null()) else {
        return Ok(None);
    };
    let invalid = |message: String| IoError::Invalid {
        file: path.display().to_string(),
        message,
    };
    let names: Vec<String> = (basis.get("parameters").and_then(serde_json::Value::as_array))
        .map(|a| a.iter().filter_map(|n| n.as_str().map(str::to_string)).collect())
        .ok_or_else(|| invalid("result.uncertainty_basis.parameters is not a list of names".into()))?;
    let rows: Vec<Vec<f64>> = (basis.get("covariance_log").and_then(serde_json::Value::as_array))
        .map(|rows| {
            rows.iter()
                .map(|r| {
                    r.as_array()
                        .map(|r| r.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
                        .unwrap_or_default()
                })
                .collect()
        })
        .ok_or_else(|| invalid("result.uncertainty_basis.covariance_log is not a matrix".into()))?;
    let k = names.len();
    if k == 0 || rows.len() != k || rows.iter().any(|r| r.len() != k || r.iter().any(|x| !x.is_finite())) {
        return Err(invalid(format!(
            "result.uncertainty_basis.covariance_log: a {k} × {k} matrix of numbers expected, one row per \
             parameter ({})",
            names.join(", ")
        )));
    }
    Ok(Some((names, rows)))
}

/// The arm modulus E₁ \[MPa\] a fit of one specimen ran with (`inputs.adherend_modulus_mpa`
/// of `fit.json`: the config's, or the record's calibration), for a replicate of
/// `simulate --band --replicates`.
///
/// # Errors
/// [`IoError::Open`] or [`IoError::Invalid`] when the file cannot be read, has no positive
/// modulus, or is a joint fit (`inputs.joint_records`: its law is several specimens', not one's).
pub fn read_fit_specimen_modulus(path: &std::path::Path) -> Result<f64, IoError> {
    let v = read_json(path)?;
    let invalid = |message: String| IoError::Invalid {
        file: path.display().to_string(),
        message,
    };
    if let Some(joint) = v.pointer("/inputs/joint_records").and_then(serde_json::Value::as_array) {
        return Err(invalid(format!(
            "a fit of one specimen expected, this one is a joint fit of {} records (inputs.joint_records)",
            joint.len()
        )));
    }
    match v
        .pointer("/inputs/adherend_modulus_mpa")
        .and_then(serde_json::Value::as_f64)
    {
        Some(e) if e.is_finite() && e > 0.0 => Ok(e),
        _ => Err(invalid(
            "inputs.adherend_modulus_mpa is not a positive number (a fit.json of `czm-fit --exp` expected)".into(),
        )),
    }
}

/// The arm moduli E₁ \[MPa\] the records of a fit ran with: `inputs.adherend_modulus_mpa`,
/// then each of `inputs.joint_records` for a joint fit; those that are not positive numbers
/// are left out (an empty list: the file says none).
///
/// # Errors
/// [`IoError`] for a file that cannot be read as JSON.
pub fn read_fit_moduli(path: &std::path::Path) -> Result<Vec<f64>, IoError> {
    let v = read_json(path)?;
    let positive = |m: Option<&serde_json::Value>| {
        m.and_then(serde_json::Value::as_f64)
            .filter(|e| e.is_finite() && *e > 0.0)
    };
    let joint = v.pointer("/inputs/joint_records").and_then(serde_json::Value::as_array);
    Ok(std::iter::once(positive(v.pointer("/inputs/adherend_modulus_mpa")))
        .chain(
            joint
                .into_iter()
                .flatten()
                .map(|r| positive(r.get("adherend_modulus_mpa"))),
        )
        .flatten()
        .collect())
}

/// Whether the fit file at `path` is a mode II fit (`fit_mode2.json`: `result.tau_ii_mpa`),
/// not a mode I `fit.json`.
///
/// # Errors
/// [`IoError`] for a file that cannot be read as JSON.
pub fn is_mode2_fit(path: &std::path::Path) -> Result<bool, IoError> {
    Ok(read_json(path)?.pointer("/result/tau_ii_mpa").is_some())
}

/// Cohesive parameters from a fit's JSON, applied to a config (`simulate --params`):
/// `fit.json` of `czm-fit --exp` (mode I: `fitted_law`, the whole law at the optimum — the
/// fitted parameters and the fit config's others — replaces the config's law; in a file
/// without it, a fit of any law family states it,
/// `result.refined.law` (`"bilinear"` or `"trilinear"`) with `result.refined.parameters`, an
/// object keyed by the law's parameter names ([`crate::cohesive::CohesiveLaw::parameter_names`]:
/// bilinear `k0_i`, `tau_i`, `g_ic`; trilinear `k0`, `tau_tip`, `g_tip`, `tau_bridge`,
/// `g_bridge`, and `bridge_exponent` for a power-law bridging part), which replaces the config's law; without `law`, the fitted bilinear
/// parameters by name in `result.refined.parameters`, e.g. `tau_i`, `k0_i`, `g_ic`, the others
/// from `inputs.g_ic_n_per_mm` and the config; a file of before the names,
/// `result.refined.tau_cr_mpa`, `k0_n_per_mm3`) or `fit_mode2.json` of `fit-mode2` (mode II:
/// `result.tau_ii_mpa`, `inputs.k0_ii_n_per_mm3`, `inputs.g_iic_n_per_mm`). Returns what was
/// applied, for the log.
///
/// # Errors
/// [`IoError::Open`] or [`IoError::Invalid`] when the file is neither, or a value is not a
/// positive number.
pub fn apply_fitted_params(
    path: &std::path::Path,
    cohesive: &mut crate::specimen::DcbCohesive,
) -> Result<String, IoError> {
    let v = read_json(path)?;
    let get = |pointer: &str| -> Result<f64, IoError> {
        let field = pointer.trim_start_matches('/').replace('/', ".");
        let invalid = |message: String| IoError::Invalid {
            file: path.display().to_string(),
            message,
        };
        match v.pointer(pointer) {
            None => Err(invalid(format!("{field} is missing"))),
            Some(x) => match x.as_f64() {
                Some(x) if x.is_finite() && x > 0.0 => Ok(x),
                _ => Err(invalid(format!("{field} = {x} is not a positive number"))),
            },
        }
    };
    // the whole law of a fit (`fitted_law`), else the law a file states with its parameters
    let law_at = ["/fitted_law", "/result/refined"]
        .into_iter()
        .find(|p| v.pointer(&format!("{p}/law")).is_some());
    if let Some(prefix) = law_at {
        let family = v.pointer(&format!("{prefix}/law")).unwrap_or(&serde_json::Value::Null);
        let (names, family): (&[&str], _) = match family.as_str() {
            Some("bilinear") => (&["k0_i", "tau_i", "g_ic"], crate::specimen::LawFamily::Bilinear),
            Some("trilinear") => (
                &["k0", "tau_tip", "g_tip", "tau_bridge", "g_bridge"],
                crate::specimen::LawFamily::Trilinear,
            ),
            _ => {
                return Err(IoError::Invalid {
                    file: path.display().to_string(),
                    message: format!(
                        "{}.law = {family}: \"bilinear\" or \"trilinear\" expected",
                        prefix[1..].replace('/', ".")
                    ),
                })
            }
        };
        let values = names
            .iter()
            .map(|n| get(&format!("{prefix}/parameters/{n}")))
            .collect::<Result<Vec<_>, _>>()?;
        (
            cohesive.law,
            cohesive.k0_n_per_mm3,
            cohesive.tau_mpa,
            cohesive.g_ic_n_per_mm,
        ) = (family, values[0], values[1], values[2]);
        // a power-law bridging part states its exponent beside the five
        let exponent_at = format!("{prefix}/parameters/bridge_exponent");
        let exponent = match family {
            crate::specimen::LawFamily::Trilinear if v.pointer(&exponent_at).is_some() => Some(get(&exponent_at)?),
            _ => None,
        };
        (
            cohesive.tau_bridge_mpa,
            cohesive.g_bridge_n_per_mm,
            cohesive.bridge_exponent,
        ) = match family {
            crate::specimen::LawFamily::Trilinear => (Some(values[3]), Some(values[4]), exponent),
            crate::specimen::LawFamily::Bilinear => (None, None, None),
        };
        let mut shown: Vec<String> = names.iter().zip(&values).map(|(n, x)| format!("{n} {x:.5}")).collect();
        shown.extend(exponent.map(|n| format!("bridge_exponent {n:.5}")));
        Ok(format!(
            "{} law from {}: {}",
            family_name(family),
            path.display(),
            shown.join(", ")
        ))
    } else if let Some(fitted) = v
        .pointer("/result/refined/parameters")
        .and_then(serde_json::Value::as_object)
    {
        // the fitted parameters by the law's names; G_Ic from the inputs unless fitted;
        // everything validated before anything changes
        let known =
            |n: &str| crate::cohesive::BILINEAR_NAMES.contains(&n) || crate::cohesive::POWER_BRIDGE_NAMES.contains(&n);
        let g_ic = get("/inputs/g_ic_n_per_mm")?;
        let values = (fitted.keys())
            .map(|name| match known(name) {
                true => Ok((name.as_str(), get(&format!("/result/refined/parameters/{name}"))?)),
                false => Err(IoError::Invalid {
                    file: path.display().to_string(),
                    message: format!(
                        "result.refined.parameters.{name} is not a parameter of the bilinear law ({}) or the trilinear law ({})",
                        crate::cohesive::BILINEAR_NAMES.join(", "),
                        crate::cohesive::POWER_BRIDGE_NAMES.join(", ")
                    ),
                }),
            })
            .collect::<Result<Vec<_>, _>>()?;
        cohesive.g_ic_n_per_mm = g_ic;
        for (name, x) in values {
            cohesive.set(name, x);
        }
        Ok(mode1_applied(path, cohesive))
    } else if v.pointer("/result/refined").is_some() {
        // a fit.json written before the fitted parameters were named
        let (t, k, g) = (
            get("/result/refined/tau_cr_mpa")?,
            get("/result/refined/k0_n_per_mm3")?,
            get("/inputs/g_ic_n_per_mm")?,
        );
        (cohesive.tau_mpa, cohesive.k0_n_per_mm3, cohesive.g_ic_n_per_mm) = (t, k, g);
        Ok(mode1_applied(path, cohesive))
    } else if v.pointer("/result/tau_ii_mpa").is_some() {
        let (t, k, g) = (
            get("/result/tau_ii_mpa")?,
            get("/inputs/k0_ii_n_per_mm3")?,
            get("/inputs/g_iic_n_per_mm")?,
        );
        (cohesive.tau_ii_mpa, cohesive.k0_ii_n_per_mm3, cohesive.g_iic_n_per_mm) = (Some(t), Some(k), Some(g));
        Ok(format!(
            "mode II from {}: τ_II {t:.4} MPa, K₀_II {k:.1} N/mm³, G_IIc {g:.4} N/mm",
            path.display()
        ))
    } else {
        Err(IoError::Invalid {
            file: path.display().to_string(),
            message: "neither a mode I fit.json (result.refined) nor a fit_mode2.json (result.tau_ii_mpa)".into(),
        })
    }
}

/// "bilinear" or "trilinear".
fn family_name(f: crate::specimen::LawFamily) -> &'static str {
    match f {
        crate::specimen::LawFamily::Bilinear => "bilinear",
        crate::specimen::LawFamily::Trilinear => "trilinear",
    }
}

/// The log line of mode I parameters applied from `path`.
fn mode1_applied(path: &std::path::Path, c: &crate::specimen::DcbCohesive) -> String {
    format!(
        "mode I from {}: τ_cr {:.4} MPa, K₀ {:.1} N/mm³, G_Ic {:.4} N/mm",
        path.display(),
        c.tau_mpa,
        c.k0_n_per_mm3,
        c.g_ic_n_per_mm
    )
}

/// Reads a TOML file into `T` and validates it; every error names the file.
pub(crate) fn read_toml<T: serde::de::DeserializeOwned, E: std::fmt::Display>(
    path: &std::path::Path,
    validate: impl Fn(&T) -> Result<(), E>,
) -> Result<T, IoError> {
    read_toml_with(path, |text| toml::from_str(text).map_err(|e| e.to_string()), validate)
}

/// [`read_toml`] with a parser of its own (a DCB config chooses missing spacings from its
/// tolerance: [`crate::specimen::parse_dcb_config`]).
fn read_toml_with<T, E: std::fmt::Display>(
    path: &std::path::Path,
    parse: impl Fn(&str) -> Result<T, String>,
    validate: impl Fn(&T) -> Result<(), E>,
) -> Result<T, IoError> {
    let file = path.display().to_string();
    let invalid = |message: String| IoError::Invalid {
        file: file.clone(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| IoError::Open {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let cfg = parse(&text).map_err(invalid)?;
    validate(&cfg).map_err(|e| invalid(e.to_string()))?;
    Ok(cfg)
}

/// Longest label [`record_label`] takes from a comment line, in characters.
const LABEL_CHARS: usize = 60;

/// The name of a record in figures: its first comment line (`# …`) up to the first `(` or
/// `;` (the details that follow belong in the file, not in a legend), shortened at a word
/// to at most 60 characters; the file name when there is no comment.
///
/// # Errors
/// [`IoError::Open`] when the file cannot be read.
pub fn record_label(path: &std::path::Path) -> Result<String, IoError> {
    let text = std::fs::read(path).map_err(|e| IoError::Open {
        file: path.display().to_string(),
        message: e.to_string(),
    })?;
    let name = path
        .file_name()
        .map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
    Ok(label_of(&String::from_utf8_lossy(&text), name))
}

/// The label of a record of text `text`; `name` when it has no comment line.
fn label_of(text: &str, name: String) -> String {
    let comment = text
        .lines()
        .find_map(|l| l.strip_prefix('#'))
        .map(|c| c.split(['(', ';']).next().unwrap_or("").trim())
        .filter(|c| !c.is_empty());
    let Some(comment) = comment else {
        return name;
    };
    if comment.chars().count() <= LABEL_CHARS {
        return comment.to_string();
    }
    let mut label = String::new();
    for word in comment.split_whitespace() {
        if label.chars().count() + word.chars().count() + 2 > LABEL_CHARS {
            break;
        }
        if !label.is_empty() {
            label.push(' ');
        }
        label.push_str(word);
    }
    label.push('…');
    label
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::specimen::DcbCohesive;

    fn cohesive() -> DcbCohesive {
        DcbCohesive {
            law: Default::default(),
            tau_mpa: 1.0,
            k0_n_per_mm3: 1.0,
            g_ic_n_per_mm: 1.0,
            tau_bridge_mpa: None,
            g_bridge_n_per_mm: None,
            bridge_exponent: None,
            tau_ii_mpa: None,
            k0_ii_n_per_mm3: None,
            g_iic_n_per_mm: None,
        }
    }

    fn file(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("czm-fit-params-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn record_label_is_the_first_comment_or_the_file_name() {
        let name = || "mode1.csv".to_string();
        assert_eq!(label_of("displacement_mm,load_N\n0.1,1\n", name()), "mode1.csv");
        assert_eq!(label_of("#   \ndisplacement_mm,load_N\n", name()), "mode1.csv");
        let text = "# synthetic mode II record (czm-fit's own SSPH model; seed 2014)\n# second\nx\n";
        assert_eq!(label_of(text, name()), "synthetic mode II record");
        let long = format!("# {}\n", "word ".repeat(30));
        let label = label_of(&long, name());
        assert!(label.ends_with('…') && label.chars().count() <= LABEL_CHARS, "{label}");
        let p = file("labelled.csv", "# measured, specimen 3\ndisplacement_mm,load_N\n");
        assert_eq!(record_label(&p).unwrap(), "measured, specimen 3");
        let e = record_label(std::path::Path::new("/nonexistent/x.csv")).unwrap_err();
        assert!(e.to_string().contains("x.csv"), "{e}");
    }

    #[test]
    fn fitted_params_of_both_fits_are_applied_and_bad_files_named() {
        let mut c = cohesive();
        let m1 = file(
            "fit.json",
            r#"{"inputs": {"g_ic_n_per_mm": 0.4663}, "result": {"refined": {"tau_cr_mpa": 11.5, "k0_n_per_mm3": 2510.0}}}"#,
        );
        apply_fitted_params(&m1, &mut c).unwrap();
        assert_eq!((c.tau_mpa, c.k0_n_per_mm3, c.g_ic_n_per_mm), (11.5, 2510.0, 0.4663));
        // named parameters: a fitted G_Ic replaces the inputs' one
        let named = file(
            "fit_named.json",
            r#"{"inputs": {"g_ic_n_per_mm": 0.4663}, "result": {"refined": {"parameters": {"tau_i": 9.5, "k0_i": 3000.0, "g_ic": 0.5}}}}"#,
        );
        apply_fitted_params(&named, &mut c).unwrap();
        assert_eq!((c.tau_mpa, c.k0_n_per_mm3, c.g_ic_n_per_mm), (9.5, 3000.0, 0.5));
        let unknown = file(
            "fit_unknown.json",
            r#"{"inputs": {"g_ic_n_per_mm": 0.4663}, "result": {"refined": {"parameters": {"tau9": 9.5}}}}"#,
        );
        let e = apply_fitted_params(&unknown, &mut c).unwrap_err().to_string();
        assert!(e.contains("tau9"), "{e}");
        let m2 = file(
            "fit_mode2.json",
            r#"{"inputs": {"k0_ii_n_per_mm3": 1105.0, "g_iic_n_per_mm": 1.897}, "result": {"tau_ii_mpa": 40.2}}"#,
        );
        apply_fitted_params(&m2, &mut c).unwrap();
        assert_eq!(
            (c.tau_ii_mpa, c.k0_ii_n_per_mm3, c.g_iic_n_per_mm),
            (Some(40.2), Some(1105.0), Some(1.897))
        );
        let bad = file("bad.json", r#"{"result": {"tau_ii_mpa": -3}}"#);
        let e = apply_fitted_params(&bad, &mut c).unwrap_err().to_string();
        assert!(e.contains("bad.json") && e.contains("result.tau_ii_mpa"), "{e}");
        let tri = file(
            "fit_trilinear.json",
            r#"{"result": {"refined": {"law": "trilinear", "parameters":
                {"k0": 9000.0, "tau_tip": 18.0, "g_tip": 0.33, "tau_bridge": 1.1, "g_bridge": 0.62}}}}"#,
        );
        let mut t = cohesive();
        let said = apply_fitted_params(&tri, &mut t).unwrap();
        assert!(said.starts_with("trilinear law from"), "{said}");
        assert_eq!(t.law, crate::specimen::LawFamily::Trilinear);
        assert_eq!(
            (
                t.k0_n_per_mm3,
                t.tau_mpa,
                t.g_ic_n_per_mm,
                t.tau_bridge_mpa,
                t.g_bridge_n_per_mm
            ),
            (9000.0, 18.0, 0.33, Some(1.1), Some(0.62))
        );
        let bad_family = file(
            "fit_law.json",
            r#"{"result": {"refined": {"law": "cubic", "parameters": {}}}}"#,
        );
        let e = apply_fitted_params(&bad_family, &mut t).unwrap_err().to_string();
        assert!(e.contains("\"bilinear\" or \"trilinear\""), "{e}");
        let missing = file(
            "fit_missing.json",
            r#"{"result": {"refined": {"law": "trilinear", "parameters": {"k0": 9000.0}}}}"#,
        );
        let e = apply_fitted_params(&missing, &mut t).unwrap_err().to_string();
        assert!(e.contains("result.refined.parameters.tau_tip"), "{e}");
        let other = file("other.json", r#"{"levels": []}"#);
        let e = apply_fitted_params(&other, &mut c).unwrap_err().to_string();
        assert!(e.contains("neither"), "{e}");
        assert_eq!(
            c.tau_ii_mpa,
            Some(40.2),
            "a failed file changes nothing it did not validate"
        );
    }
    /// `fitted_law` (the whole law at a fit's optimum) wins over `result.refined`, whose
    /// parameters are the fitted ones only.
    #[test]
    fn the_whole_fitted_law_is_applied() {
        let dir = std::env::temp_dir().join(format!("czm-fit-fitted-law-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("fit.json");
        std::fs::write(
            &path,
            r#"{"fitted_law": {"law": "trilinear", "parameters": {"k0": 9000.0, "tau_tip": 30.0, "g_tip": 0.4,
                "tau_bridge": 0.8, "g_bridge": 0.55}},
               "result": {"refined": {"parameters": {"tau_tip": 30.0, "tau_bridge": 0.8}}}}"#,
        )
        .unwrap();
        let mut cfg: crate::specimen::DcbConfig =
            toml::from_str(include_str!("../../configs/paper_mode1_a50.toml")).unwrap();
        apply_fitted_params(&path, &mut cfg.cohesive).unwrap();
        let c = &cfg.cohesive;
        assert_eq!(c.law, crate::specimen::LawFamily::Trilinear);
        assert_eq!(
            (c.k0_n_per_mm3, c.g_ic_n_per_mm, c.g_bridge_n_per_mm),
            (9000.0, 0.4, Some(0.55))
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A fit's covariance is read with its names; a fit without one is None; a covariance
    /// that is not k × k numbers is refused with the field.
    #[test]
    fn a_fits_covariance_is_read_or_refused_by_its_field() {
        // its own folder: the other tests of this module remove theirs
        let dir = std::env::temp_dir().join(format!("czm-fit-covariance-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = |name: &str, text: &str| {
            let p = dir.join(name);
            std::fs::write(&p, text).unwrap();
            p
        };
        let good = file(
            "cov.json",
            r#"{"result": {"uncertainty_basis": {"parameters": ["tau_i", "k0_i"], "covariance_log": [[0.01, 0.002], [0.002, 0.04]]}}}"#,
        );
        let (names, c) = read_fit_covariance(&good).unwrap().unwrap();
        assert_eq!(names, ["tau_i", "k0_i"]);
        assert_eq!(c, [[0.01, 0.002], [0.002, 0.04]]);
        let none = file("none.json", r#"{"result": {"uncertainty_basis": null}}"#);
        assert!(read_fit_covariance(&none).unwrap().is_none());
        for (name, bad) in [
            ("short.json", r#"[[0.01]]"#),
            ("text.json", r#"[[0.01, "x"], [0.0, 0.01]]"#),
        ] {
            let text = format!(
                r#"{{"result": {{"uncertainty_basis": {{"parameters": ["a", "b"], "covariance_log": {bad}}}}}}}"#
            );
            let e = read_fit_covariance(&file(name, &text)).unwrap_err().to_string();
            assert!(
                e.contains("covariance_log: a 2 × 2 matrix") && e.contains("(a, b)"),
                "{e}"
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A replicate's modulus is its fit's; a joint fit or a file without one is refused by
    /// its field.
    #[test]
    fn a_replicates_modulus_is_its_fits_and_a_joint_fit_is_refused() {
        let dir = std::env::temp_dir().join(format!("czm-fit-replicate-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = |name: &str, text: &str| {
            let p = dir.join(name);
            std::fs::write(&p, text).unwrap();
            p
        };
        let one = file("one.json", r#"{"inputs": {"adherend_modulus_mpa": 38548.5}}"#);
        assert_eq!(read_fit_specimen_modulus(&one).unwrap(), 38548.5);
        let joint = file(
            "joint.json",
            r#"{"inputs": {"adherend_modulus_mpa": 4e4, "joint_records": [{}, {}, {}]}}"#,
        );
        let e = read_fit_specimen_modulus(&joint).unwrap_err().to_string();
        assert!(e.contains("joint fit of 3 records"), "{e}");
        for (name, text) in [
            ("none.json", r#"{"inputs": {}}"#),
            ("zero.json", r#"{"inputs": {"adherend_modulus_mpa": 0}}"#),
        ] {
            let e = read_fit_specimen_modulus(&file(name, text)).unwrap_err().to_string();
            assert!(
                e.contains("inputs.adherend_modulus_mpa is not a positive number"),
                "{e}"
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
