//! The verification jobs (`czm-fit verify …`, `czm-fit bench mms`): the manufactured
//! solution of §4.1 and its parameter sensitivity, the quadratic and bimaterial patch tests,
//! the cohesive patch test of §4.2 and the Pirondi/Alfano DCB of §4.3.
use std::path::PathBuf;

use super::{Progress, WorkflowError};
use crate::basis::JumpShape;
use crate::error::InputError;
use crate::io::{read_dcb_config, read_load_curve};
use crate::par::Par;
use crate::specimen::manufactured_spec;
use crate::verify::{
    default_grids, relative_l2_errors, run_cohesive_patch, run_distributions, run_mms_study, run_sensitivity,
    sensitivity_variations, DistributionRun, FieldErrors, MmsProfiles, MmsStudy, PatchCurve, SensitivityRow,
    ERROR_CELLS, PIRONDI_DISTRIBUTIONS,
};
use crate::weak_form::{ElasticModel, MlpgParams};

/// Grids of the sensitivity study without `grids`: three steps of the halving chain.
const SENSITIVITY_GRIDS: [[usize; 2]; 3] = [[21, 11], [41, 21], [81, 41]];

/// Load steps of the cohesive patch test.
const COHESIVE_PATCH_STEPS: usize = 240;

/// The arguments of the manufactured-solution studies (those of `verify mms`,
/// `verify sensitivity`, `bench mms`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MmsJob {
    /// Grids nx × ny (≥ 3 each); empty: the study's default grids.
    pub grids: Vec<[usize; 2]>,
    /// Jitter of every interior particle, as a fraction of the spacing. Requirement: 0 ≤ j < 0.5.
    pub jitter: f64,
    /// Support half-width / spacing instead of the default. Requirement: 1.5 ≤ κ ≤ 6.
    pub support_factor: Option<f64>,
    /// Subdomain half-width / spacing instead of the default. Requirement: 0.25 ≤ β ≤ 1.5.
    pub subdomain_factor: Option<f64>,
    /// Gauss points per direction instead of the default. Requirement: 2 ≤ n ≤ 20.
    pub quadrature_points: Option<usize>,
    /// Serial or parallel over particles.
    pub par: Par,
}

impl MmsJob {
    /// The MLPG parameters: the defaults with the job's factors.
    ///
    /// # Errors
    /// [`InputError`] for a factor outside its range.
    pub fn params(&self) -> Result<MlpgParams, InputError> {
        let mut p = MlpgParams::default();
        if let Some(v) = self.support_factor {
            p.approx.support_factor = v;
        }
        if let Some(v) = self.subdomain_factor {
            p.subdomain_factor = v;
        }
        if let Some(v) = self.quadrature_points {
            p.quadrature_points = v;
        }
        p.validate()?;
        Ok(p)
    }

    fn grids_or(&self, default: Vec<[usize; 2]>) -> Vec<[usize; 2]> {
        if self.grids.is_empty() {
            default
        } else {
            self.grids.clone()
        }
    }
}

/// The manufactured solution of §4.1 on every grid (default: the paper's three, then the
/// halving chain), with the convergence rates and the Fig. 3 profiles; one progress stage.
///
/// # Errors
/// Parameters outside their ranges, a grid or jitter the builder refuses, a basis or
/// solver failure naming the particle.
///
/// # References
/// §4.1, Eq. 4.1, Fig. 3.
pub fn verify_mms(job: &MmsJob, progress: &dyn Progress) -> Result<(MmsStudy, Vec<MmsProfiles>), WorkflowError> {
    let (params, grids) = (job.params()?, job.grids_or(default_grids()));
    progress.stage("MMS grids", grids.len());
    Ok(run_mms_study(&grids, job.jitter, params, job.par, &|| progress.tick())?)
}

/// The one-at-a-time sensitivity of the MMS errors to the numerical parameters on every
/// grid (default: 21×11, 41×21, 81×41); one progress stage.
///
/// # Errors
/// As [`verify_mms`].
pub fn verify_sensitivity(job: &MmsJob, progress: &dyn Progress) -> Result<Vec<SensitivityRow>, WorkflowError> {
    let (params, grids) = (job.params()?, job.grids_or(SENSITIVITY_GRIDS.to_vec()));
    progress.stage("sensitivity runs", sensitivity_variations(params).len() * grids.len());
    Ok(run_sensitivity(params, &grids, job.jitter, job.par, &|| {
        progress.tick()
    })?)
}

/// Relative L2 errors of the patch tests.
#[derive(Clone, Debug, PartialEq)]
pub struct PatchErrors {
    /// The quadratic patch on an 11 × 9 cloud jittered by 30 %.
    pub quadratic: FieldErrors,
    /// The bimaterial patch (Al/epoxy, tension and shear) per jump function: ramp, cubic
    /// with d_m = 4h, none.
    pub bimaterial: Vec<(&'static str, FieldErrors)>,
}

/// The quadratic patch test and the bimaterial patch test with each jump function.
///
/// # Errors
/// A basis or solver failure.
///
/// # References
/// Appendix A (jump function); the patch test of the MLPG literature.
pub fn verify_patch() -> Result<PatchErrors, WorkflowError> {
    let (model, field) = crate::samples::quadratic_patch(11, 9, 0.3)?;
    let quadratic = relative_l2_errors(&model.solve()?, &field, ERROR_CELLS, Par::default())?;
    let bimaterial = [
        ("ramp", Some(JumpShape::Ramp)),
        ("cubic d_m=4h", Some(JumpShape::Cubic { dm_factor: 4.0 })),
        ("none", None),
    ]
    .into_iter()
    .map(|(name, jump)| {
        let case = crate::samples::bimaterial_case(21, 6, 1.0, 10.0, 5.0)?;
        let mut params = MlpgParams::default();
        params.approx.jump = jump;
        let model = ElasticModel::build(manufactured_spec(&case, params), Par::default())?;
        let e = relative_l2_errors(&model.solve()?, case.field.as_ref(), ERROR_CELLS, Par::default())?;
        Ok((name, e))
    })
    .collect::<Result<_, WorkflowError>>()?;
    Ok(PatchErrors { quadratic, bimaterial })
}

/// The cohesive patch test of §4.2 in mode I and in mode II (240 load steps each).
///
/// # Errors
/// A run failure.
///
/// # References
/// §4.2, Fig. 5.
pub fn verify_cohesive() -> Result<[PatchCurve; 2], WorkflowError> {
    let run = |mode| run_cohesive_patch(mode, COHESIVE_PATCH_STEPS, Par::default());
    Ok([run(1)?, run(2)?])
}

/// The arguments of the Pirondi/Alfano DCB (those of `verify pirondi`).
#[derive(Clone, Debug, PartialEq)]
pub struct PirondiJob {
    /// The case (`configs/pirondi.toml`).
    pub config: PathBuf,
    /// The independent reference curve.
    pub reference: PathBuf,
    /// Spacings (dx, dy, dxc) \[mm\], each > 0; empty: the first two of
    /// [`PIRONDI_DISTRIBUTIONS`].
    pub distributions: Vec<[f64; 3]>,
}

/// The Pirondi/Alfano runs and their reference.
#[derive(Clone, Debug)]
pub struct PirondiRun {
    /// One run per distribution.
    pub runs: Vec<DistributionRun>,
    /// The reference curve (opening, load).
    pub reference: Vec<(f64, f64)>,
    /// Its peak \[N\].
    pub reference_peak_n: f64,
    /// Specimen width B \[mm\].
    pub width_mm: f64,
}

/// The Pirondi/Alfano DCB of §4.3 at each distribution against the reference; one progress
/// stage.
///
/// # Errors
/// An unreadable config or reference, a build or run failure.
///
/// # References
/// §4.3, Fig. 6.
pub fn verify_pirondi(job: &PirondiJob, progress: &dyn Progress) -> Result<PirondiRun, WorkflowError> {
    let cfg = read_dcb_config(&job.config)?;
    let reference = read_load_curve(&job.reference)?;
    let reference_peak_n = reference.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let spacings = if job.distributions.is_empty() {
        PIRONDI_DISTRIBUTIONS[..2].to_vec()
    } else {
        job.distributions.clone()
    };
    progress.stage("distributions", spacings.len());
    let runs = run_distributions(&cfg, &spacings, &reference, Par::default(), &|| progress.tick())?;
    Ok(PirondiRun {
        runs,
        reference,
        reference_peak_n,
        width_mm: cfg.specimen.width_mm,
    })
}
