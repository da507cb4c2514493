//! Specimen configuration of `czm-fit reduce` (TOML), or the specimen of a DCB config
//! ([`ReduceConfig::of_dcb`]).
//!
//! ```text
//! E_used = E / (1 − ν²)   when plane_strain = true   (plane-strain data, e.g. 2-D FE)
//! E_used = E              otherwise                  (the paper's Eqs. 3.2–3.3)
//! ```
//!
//! An optional `[record]` table says how the record files are laid out and cleaned
//! (separator, column map with units, toe compensation; see [`RecordDefaults`]), e.g.
//!
//! ```toml
//! [record]
//! columns = { opening = "Disp", load = "Force", crack = "CrackExt" }
//! toe = "steepest"
//! ```
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{IoError, RecordDefaults};
use crate::reduction::{Beam, GiMethod, Locus, ReductionError, ReductionOptions};
use crate::specimen::DcbConfig;

/// The specimen and reduction settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReduceConfig {
    /// Specimen width B \[mm\]. Requirement: > 0.
    pub width_mm: f64,
    /// Thickness of one arm h \[mm\]. Requirement: > 0.
    pub arm_thickness_mm: f64,
    /// Young's modulus of the adherends E \[MPa\]. Requirement: > 0.
    pub modulus_mpa: f64,
    /// Poisson's ratio ν of the adherends. Requirement: 0 ≤ ν < 0.5; needed when
    /// `plane_strain`.
    #[serde(default)]
    pub poisson_ratio: Option<f64>,
    /// Reduce with E′ = E/(1−ν²) (plane-strain records). Default false.
    #[serde(default)]
    pub plane_strain: bool,
    /// G_I formula: "compliance" (3 F_I δ / (2 B (a+Δ)), ISO 25217 CBT, default) or
    /// "modulus" (Eq. 3.2 with the given E).
    #[serde(default)]
    pub g_i_method: GiMethod,
    /// A given Δ \[mm\] instead of the C^{1/3} fit (required for pure mode II records).
    /// Requirement: finite.
    #[serde(default)]
    pub delta_mm: Option<f64>,
    /// Plateau band, relative to the median. Requirement: 0 < band < 1. Default 0.10.
    #[serde(default = "ReduceConfig::default_band")]
    pub plateau_band: f64,
    /// G_Ic \[N/mm\] for the Eq. 6.1 curve; default: the pooled mode I result.
    #[serde(default)]
    pub locus_g_ic_n_per_mm: Option<f64>,
    /// G_IIc \[N/mm\] for the Eq. 6.1 curve; default: the pooled mode II result.
    #[serde(default)]
    pub locus_g_iic_n_per_mm: Option<f64>,
    /// How the record files are laid out and cleaned (`[record]`: delimiter, columns, toe);
    /// default: the separator detected, the fixed column names, no toe compensation. Checked
    /// by the reader (the error names the record file). Not written back to summaries.
    #[serde(default, skip_serializing)]
    pub record: RecordDefaults,
}

impl ReduceConfig {
    fn default_band() -> f64 {
        0.10
    }

    /// A config with the given beam data and defaults elsewhere.
    pub fn new(width_mm: f64, arm_thickness_mm: f64, modulus_mpa: f64) -> Self {
        Self {
            width_mm,
            arm_thickness_mm,
            modulus_mpa,
            poisson_ratio: None,
            plane_strain: false,
            g_i_method: GiMethod::Compliance,
            delta_mm: None,
            plateau_band: Self::default_band(),
            locus_g_ic_n_per_mm: None,
            locus_g_iic_n_per_mm: None,
            record: RecordDefaults::default(),
        }
    }

    /// Reads and validates a TOML file: a specimen config of `reduce`, or the DCB config of
    /// the other commands (a file with a `[specimen]` table), whose specimen it reduces
    /// ([`Self::of_dcb`]): one config per specimen serves every command.
    ///
    /// # Errors
    /// [`IoError::Open`] or [`IoError::Invalid`] naming the file and field.
    pub fn from_file(path: &Path) -> Result<Self, IoError> {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        let is_dcb = toml::from_str::<toml::Table>(&text).is_ok_and(|t| t.contains_key("specimen"));
        if is_dcb {
            let cfg = super::read_dcb_config(path)?;
            return Self::of_dcb(&cfg).map_err(|e| IoError::Invalid {
                file: path.display().to_string(),
                message: e.to_string(),
            });
        }
        super::read_toml(path, Self::validate)
    }

    /// The specimen of a DCB config: its width, arm thickness and the modulus of beam theory
    /// in its plane state ([`DcbConfig::cbt_beam`]: E, E/(1 − ν²) in plane strain, an
    /// orthotropic arm's E′ along x₁; given as `modulus_mpa` with `plane_strain` false, so it
    /// is used as it is), and its `[record]` table; the reduction's own settings at their
    /// defaults.
    ///
    /// # Errors
    /// [`ReductionError`] for a beam that does not exist.
    pub fn of_dcb(cfg: &DcbConfig) -> Result<Self, ReductionError> {
        let beam = cfg.cbt_beam()?;
        let reduce = Self {
            record: cfg.record.clone(),
            ..Self::new(beam.width, beam.arm_thickness, beam.modulus)
        };
        reduce.validate()?;
        Ok(reduce)
    }

    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`ReductionError::Requirement`] naming the first violated requirement.
    pub fn validate(&self) -> Result<(), ReductionError> {
        let req = ReductionError::require;
        self.beam_unchecked().validate()?;
        if let Some(nu) = self.poisson_ratio {
            req((0.0..0.5).contains(&nu), "0 ≤ poisson_ratio < 0.5")?;
        }
        req(
            !self.plane_strain || self.poisson_ratio.is_some(),
            "poisson_ratio given when plane_strain = true",
        )?;
        req(self.delta_mm.is_none_or(f64::is_finite), "delta_mm finite")?;
        req(
            self.plateau_band > 0.0 && self.plateau_band < 1.0,
            "0 < plateau_band < 1",
        )?;
        let pos = |v: Option<f64>| v.is_none_or(|g| g.is_finite() && g > 0.0);
        req(pos(self.locus_g_ic_n_per_mm), "locus_g_ic_n_per_mm > 0")?;
        req(pos(self.locus_g_iic_n_per_mm), "locus_g_iic_n_per_mm > 0")
    }

    /// The modulus used in Eqs. 3.2–3.3: E′ = E/(1−ν²) when `plane_strain`, else E \[MPa\].
    pub fn modulus_used(&self) -> f64 {
        match (self.plane_strain, self.poisson_ratio) {
            (true, Some(nu)) => self.modulus_mpa / (1.0 - nu * nu),
            _ => self.modulus_mpa,
        }
    }

    fn beam_unchecked(&self) -> Beam {
        Beam {
            width: self.width_mm,
            arm_thickness: self.arm_thickness_mm,
            modulus: self.modulus_used(),
        }
    }

    /// The validated beam.
    ///
    /// # Errors
    /// As [`ReduceConfig::validate`].
    pub fn beam(&self) -> Result<Beam, ReductionError> {
        self.validate()?;
        Ok(self.beam_unchecked())
    }

    /// The reduction options.
    pub fn options(&self) -> ReductionOptions {
        ReductionOptions {
            method: self.g_i_method,
            given_delta: self.delta_mm,
            plateau_band: self.plateau_band,
        }
    }

    /// The locus from the config values, falling back to the measured ones.
    pub fn locus(&self, measured_g_ic: Option<f64>, measured_g_iic: Option<f64>) -> Option<Locus> {
        let g_ic = self.locus_g_ic_n_per_mm.or(measured_g_ic)?;
        let g_iic = self.locus_g_iic_n_per_mm.or(measured_g_iic)?;
        Locus::new(g_ic, g_iic).ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<ReduceConfig, String> {
        let cfg: ReduceConfig = toml::from_str(text).map_err(|e| e.to_string())?;
        cfg.validate().map_err(|e| e.to_string())?;
        Ok(cfg)
    }

    #[test]
    fn unknown_field_and_bad_ranges_are_refused() {
        let base = "width_mm = 25.4\narm_thickness_mm = 12.7\nmodulus_mpa = 70000\n";
        assert!(parse(&format!("{base}colour = 1\n")).unwrap_err().contains("colour"));
        assert!(parse("width_mm = 0\narm_thickness_mm = 1\nmodulus_mpa = 1\n")
            .unwrap_err()
            .contains("width_mm > 0"));
        assert!(parse(&format!("{base}plane_strain = true\n"))
            .unwrap_err()
            .contains("poisson_ratio given"));
        assert!(parse(&format!("{base}poisson_ratio = 0.5\n"))
            .unwrap_err()
            .contains("poisson_ratio < 0.5"));
        assert!(parse(&format!("{base}plateau_band = 1.0\n"))
            .unwrap_err()
            .contains("plateau_band"));
        assert!(parse(&format!("{base}locus_g_iic_n_per_mm = -1\n"))
            .unwrap_err()
            .contains("locus_g_iic"));
        assert!(parse(&format!("{base}delta_mm = nan\n"))
            .unwrap_err()
            .contains("delta_mm"));
        assert!(parse(&format!("{base}g_i_method = \"other\"\n")).is_err());
    }

    #[test]
    fn plane_strain_modulus_and_defaults() {
        let cfg = parse(
            "width_mm = 25.4\narm_thickness_mm = 12.7\nmodulus_mpa = 70000\npoisson_ratio = 0.33\n\
             plane_strain = true\ng_i_method = \"compliance\"\n",
        )
        .unwrap();
        assert!((cfg.modulus_used() - 70000.0 / (1.0 - 0.33 * 0.33)).abs() < 1e-9);
        assert_eq!(cfg.options().method, GiMethod::Compliance);
        assert_eq!(cfg.plateau_band, 0.10);
        assert_eq!(cfg.beam().unwrap().modulus, cfg.modulus_used());
        assert!(cfg.locus(Some(0.4), None).is_none());
        assert_eq!(cfg.locus(Some(0.4), Some(1.9)).map(|l| l.g_iic), Some(1.9));
        assert_eq!(ReduceConfig::new(1.0, 2.0, 3.0).modulus_used(), 3.0);
    }

    /// A DCB config is read as its specimen: B, h, the plane's beam modulus (E/(1 − ν²) of
    /// an isotropic arm in plane strain, E₁ of an orthotropic one in plane stress) and the
    /// `[record]` table; a broken DCB config is refused by the DCB reader, naming its field.
    #[test]
    fn a_dcb_config_is_read_as_its_specimen() {
        let dir = std::env::temp_dir().join(format!("czm-fit-reduce-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
        let laminate = ReduceConfig::from_file(&repo.join("configs/hartlen_dcb06.toml")).unwrap();
        assert_eq!((laminate.width_mm, laminate.arm_thickness_mm), (25.0, 2.7));
        assert_eq!((laminate.modulus_mpa, laminate.plane_strain), (41740.6, false));
        assert!(laminate.record.columns.is_some() && laminate.record.toe.is_some());
        let paper = repo.join("configs/paper_mode1_a50.toml");
        let text = std::fs::read_to_string(&paper).unwrap();
        let dcb = crate::io::read_dcb_config(&paper).unwrap();
        let strain = dir.join("strain.toml");
        std::fs::write(&strain, format!("{text}\n[numerics]\nplane = \"strain\"\n")).unwrap();
        let (e, nu) = match dcb.adherend {
            crate::material::Material::Isotropic(m) => (m.e, m.nu),
            crate::material::Material::Orthotropic(_) => unreachable!("the paper's arms are isotropic"),
        };
        let expected = e / (1.0 - nu * nu);
        assert!(
            dcb.numerics.is_none(),
            "the paper's config has no [numerics] to replace"
        );
        let reduce = ReduceConfig::from_file(&strain).unwrap();
        assert!((reduce.modulus_used() / expected - 1.0).abs() < 1e-15);
        let broken = dir.join("broken.toml");
        std::fs::write(&broken, text.replace("width_mm", "width")).unwrap();
        let e = ReduceConfig::from_file(&broken).unwrap_err().to_string();
        assert!(e.contains("broken.toml") && e.contains("width"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
