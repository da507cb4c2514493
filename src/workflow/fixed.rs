//! Law parameters fixed (`--fix NAME=VALUE`) or given a Gaussian prior
//! (`--prior NAME=MEDIAN,S`) on the command line.
//!
//! A fixed parameter is set on the config's law and taken out of the fitted ones (a fixed
//! K₀ may come from the adhesive's moduli over its thickness, G_a/t or E_a/t: 3846 N/mm³
//! for E 3000 MPa, ν 0.3, t 0.3 mm, §5.2); a prior keeps the parameter fitted and adds
//! ½((ln θ − ln MEDIAN)/S)² to the likelihood (module doc of `doe::refine`). Names are the
//! law's (`tau_i`, `k0_i`, `g_ic`, … of the bilinear law; `k0`, `tau_tip`, … of the
//! trilinear) or the aliases `tau`, `tau_cr`, `k0`, `gc` of the bilinear law's mode I.
use std::str::FromStr;

use crate::doe::Prior;
use crate::error::InputError;
use crate::specimen::DcbConfig;

/// One `--fix NAME=VALUE`.
#[derive(Clone, Debug, PartialEq)]
pub struct FixedParameter {
    /// The law parameter's name (or an alias, resolved against the law).
    pub name: String,
    /// Its value, in the parameter's unit. Requirement: finite and > 0.
    pub value: f64,
}

impl FromStr for FixedParameter {
    type Err = InputError;

    /// `NAME=VALUE`, VALUE finite and > 0 (the name is checked against the law later).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (name, value) = split(s, "fix", "NAME=VALUE, e.g. k0_i=3846")?;
        let value: f64 = value.trim().parse().map_err(|_| InputError::Requirement {
            field: "fix",
            requirement: "a number after NAME=",
            value: s.to_string(),
        })?;
        InputError::require(value.is_finite() && value > 0.0, "fix", "a finite value > 0", s)?;
        Ok(Self { name, value })
    }
}

/// `NAME=REST` with NAME trimmed and lower-cased, or the error naming `field` and `form`.
fn split<'a>(s: &'a str, field: &'static str, form: &'static str) -> Result<(String, &'a str), InputError> {
    let (name, rest) = s.split_once('=').ok_or_else(|| InputError::Requirement {
        field,
        requirement: form,
        value: s.to_string(),
    })?;
    let name = name.trim().to_ascii_lowercase();
    InputError::require(!name.is_empty(), field, form, s)?;
    Ok((name, rest))
}

/// One `--prior NAME=MEDIAN,S`: a Gaussian prior on ln θ with median MEDIAN and standard
/// deviation S (0.2: about ±20 %).
#[derive(Clone, Debug, PartialEq)]
pub struct PriorSpec(pub Prior);

impl FromStr for PriorSpec {
    type Err = InputError;

    /// `NAME=MEDIAN,S`, both finite, MEDIAN > 0, 1e-6 ≤ S ≤ 10.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let form = "NAME=MEDIAN,S (S the standard deviation of ln θ), e.g. k0_i=3846,0.3";
        let (name, rest) = split(s, "prior", form)?;
        let bad = || InputError::Requirement {
            field: "prior",
            requirement: form,
            value: s.to_string(),
        };
        let (median, sd) = rest.split_once(',').ok_or_else(bad)?;
        let (median, sd_log): (f64, f64) = (
            median.trim().parse().map_err(|_| bad())?,
            sd.trim().parse().map_err(|_| bad())?,
        );
        let prior = Prior { name, median, sd_log };
        prior.validate()?;
        Ok(Self(prior))
    }
}

/// Sets the fixed parameters on `cfg`'s law, their names resolved by `resolve` (the law's
/// names and aliases); returns the resolved names.
///
/// # Errors
/// [`InputError::Requirement`] naming `fix` for a name the law does not have or a
/// parameter given twice.
pub(super) fn apply_fixed(
    cfg: &mut DcbConfig,
    fixed: &[FixedParameter],
    resolve: impl Fn(&str) -> Result<String, InputError>,
) -> Result<Vec<String>, InputError> {
    let mut names: Vec<String> = Vec::new();
    for f in fixed {
        let name = resolve(&f.name)?;
        InputError::require(!names.contains(&name), "fix", "each parameter at most once", &name)?;
        InputError::require(
            cfg.cohesive.set(&name, f.value),
            "fix",
            "a parameter of the config's law",
            &name,
        )?;
        names.push(name);
    }
    Ok(names)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixes_and_priors_parse_or_say_what_is_allowed() {
        for bad in ["k0", "k0=x", "k0=-3", "k0=0", "k0=inf", "=3"] {
            let e = bad.parse::<FixedParameter>().unwrap_err().to_string();
            assert!(e.contains("fix"), "{bad}: {e}");
        }
        let f: FixedParameter = " K0_I = 3846 ".parse().unwrap();
        assert_eq!((f.name.as_str(), f.value), ("k0_i", 3846.0));
        for bad in ["k0_i=3846", "k0_i=3846,0", "k0_i=-1,0.2", "k0_i=3846,x", "k0_i=3846,11"] {
            let e = bad.parse::<PriorSpec>().unwrap_err().to_string();
            assert!(e.contains("prior"), "{bad}: {e}");
        }
        let p: PriorSpec = "k0_i=3846,0.3".parse().unwrap();
        assert_eq!((p.0.name.as_str(), p.0.median, p.0.sd_log), ("k0_i", 3846.0, 0.3));
    }

    #[test]
    fn fixed_parameters_set_the_law_once_each() {
        let mut cfg: DcbConfig = toml::from_str(include_str!("../../configs/paper_mode1_a50.toml")).unwrap();
        let same = |n: &str| Ok(n.to_string());
        let f: FixedParameter = "k0_i=3846".parse().unwrap();
        let e = apply_fixed(&mut cfg, &[f.clone(), f.clone()], same)
            .unwrap_err()
            .to_string();
        assert!(e.contains("at most once"), "{e}");
        let g: FixedParameter = "g_ic=0.5".parse().unwrap();
        assert_eq!(apply_fixed(&mut cfg, &[f, g], same).unwrap(), ["k0_i", "g_ic"]);
        assert_eq!((cfg.cohesive.k0_n_per_mm3, cfg.cohesive.g_ic_n_per_mm), (3846.0, 0.5));
        let unknown: FixedParameter = "tau_x=3".parse().unwrap();
        assert!(apply_fixed(&mut cfg, &[unknown], same).is_err());
    }
}
