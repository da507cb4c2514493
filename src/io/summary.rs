//! The `summary.json` of a reduce run: per specimen and pooled results.
use serde::{Deserialize, Serialize};

use std::path::Path;

use super::{IoError, ReduceConfig};
use crate::reduction::{
    CleaningReceipt, GiMethod, Initiation, Locus, Mode, Pooled, ReducedPoint, SpecimenReduction, Stats, INITIATION_RULE,
};

/// The plateau rule, as written into the summary.
pub const PLATEAU_RULE: &str = "propagation records: crack length > first crack length; q = G_I (mode I), \
G_II (mode II) or G_I+G_II (mixed); plateau = longest contiguous run of propagation records with \
|q - median(q)| <= band * median(q); G_c = mean of q over the plateau; spread_rel = max|q - mean|/mean";

/// Modulus information: what was given and what was used.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModulusSummary {
    /// Young's modulus given \[MPa\].
    pub given_mpa: f64,
    /// Poisson's ratio given.
    pub poisson_ratio: Option<f64>,
    /// Whether E′ = E/(1−ν²) was used.
    pub plane_strain: bool,
    /// Modulus used in Eqs. 3.2–3.3 \[MPa\].
    pub used_mpa: f64,
}

/// One specimen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpecimenSummary {
    /// Specimen name.
    pub specimen: String,
    /// Source file.
    pub file: String,
    /// "mode_i", "mode_ii" or "mixed".
    pub mode: String,
    /// Δ \[mm\].
    pub delta_mm: f64,
    /// "fit" (C^{1/3} against a) or "given".
    pub delta_source: String,
    /// R² of the Δ fit.
    pub delta_r2: Option<f64>,
    /// Records in the Δ fit.
    pub delta_fit_points: usize,
    /// Modulus that makes beam theory match the fitted slope, 2/(3 k³ I) \[MPa\].
    pub apparent_modulus_mpa: Option<f64>,
    /// G_Ic: plateau mean of G_I (mode I specimens) \[N/mm\].
    pub g_ic_n_per_mm: Option<f64>,
    /// G_IIc: plateau mean of G_II (mode II specimens) \[N/mm\].
    pub g_iic_n_per_mm: Option<f64>,
    /// Plateau mean of the plateau quantity (G_I, G_II or G_total) \[N/mm\].
    pub g_plateau_n_per_mm: f64,
    /// Its sample standard deviation \[N/mm\].
    pub g_std_n_per_mm: f64,
    /// Its spread max|q − mean|/mean.
    pub g_spread_rel: f64,
    /// Plateau means of G_I, G_II and G_total \[N/mm\].
    pub g_i_mean_n_per_mm: f64,
    /// See `g_i_mean_n_per_mm`.
    pub g_ii_mean_n_per_mm: f64,
    /// See `g_i_mean_n_per_mm`.
    pub g_total_mean_n_per_mm: f64,
    /// Number of plateau records.
    pub plateau_points: usize,
    /// Crack-length range of the plateau \[mm\].
    pub plateau_a_mm: [f64; 2],
    /// Ψ range over the propagation records \[deg\].
    pub psi_deg_range: [f64; 2],
    /// G_I range over the propagation records \[N/mm\].
    pub g_i_range_n_per_mm: [f64; 2],
    /// G_II range over the propagation records \[N/mm\].
    pub g_ii_range_n_per_mm: [f64; 2],
    /// Records with a crack length.
    pub records_with_crack_length: usize,
    /// The initiation values beside the plateau: the first crack growth (VIS) and the
    /// ASTM D5528 5 %/Max point (`initiation_rule` of the summary).
    #[serde(default)]
    pub initiation: Option<Initiation>,
    /// What the cleaning of the specimen's records removed and changed (written, not read
    /// back).
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none")]
    pub record_cleaning: Option<CleaningReceipt>,
}

/// Pooled results of one mode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PooledSummary {
    /// Specimens pooled.
    pub specimens: usize,
    /// Plateau records pooled.
    pub points: usize,
    /// Δ of one line over all fit records \[mm\] (when every Δ was fitted).
    pub delta_mm: Option<f64>,
    /// Its R².
    pub delta_r2: Option<f64>,
    /// Mode I: pooled G_Ic \[N/mm\].
    pub g_ic_n_per_mm: Option<f64>,
    /// Mode II: pooled G_IIc \[N/mm\].
    pub g_iic_n_per_mm: Option<f64>,
    /// Mean of the plateau quantity \[N/mm\].
    pub g_plateau_n_per_mm: f64,
    /// Its standard deviation \[N/mm\].
    pub g_std_n_per_mm: f64,
    /// Its spread max|q − mean|/mean.
    pub g_spread_rel: f64,
    /// Ψ range \[deg\].
    pub psi_deg_range: [f64; 2],
}

/// Pooled results per mode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PooledSummaries {
    /// Mode I specimens.
    pub mode_i: Option<PooledSummary>,
    /// Mode II specimens.
    pub mode_ii: Option<PooledSummary>,
    /// Mixed-mode specimens.
    pub mixed: Option<PooledSummary>,
}

/// The Eq. 6.1 locus and the deviation of the mixed-mode records from it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LocusSummary {
    /// G_Ic used \[N/mm\].
    pub g_ic_n_per_mm: f64,
    /// G_IIc used \[N/mm\].
    pub g_iic_n_per_mm: f64,
    /// Mean relative deviation of G_total from Eq. 6.1 over the non-mode-I propagation records.
    pub deviation_mean_rel: Option<f64>,
    /// Largest |deviation|.
    pub deviation_max_abs_rel: Option<f64>,
}

/// Everything `summary.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Width B \[mm\].
    pub width_mm: f64,
    /// Arm thickness h \[mm\].
    pub arm_thickness_mm: f64,
    /// Modulus given and used.
    pub modulus: ModulusSummary,
    /// G_I formula.
    pub g_i_method: GiMethod,
    /// Plateau band.
    pub plateau_band: f64,
    /// The plateau rule in words.
    pub plateau_rule: String,
    /// The initiation rules in words.
    #[serde(default)]
    pub initiation_rule: String,
    /// Per specimen.
    pub specimens: Vec<SpecimenSummary>,
    /// Pooled per mode.
    pub pooled: PooledSummaries,
    /// Eq. 6.1, when G_Ic and G_IIc are known.
    pub locus: Option<LocusSummary>,
}

fn mode_name(m: Mode) -> String {
    match m {
        Mode::ModeI => "mode_i",
        Mode::ModeII => "mode_ii",
        Mode::Mixed => "mixed",
    }
    .into()
}

fn plateau_stats(r: &SpecimenReduction) -> Stats {
    match r.mode {
        Mode::ModeI => r.plateau_g_i,
        Mode::ModeII => r.plateau_g_ii,
        Mode::Mixed => r.plateau_g_total,
    }
}

/// [min, max] of `f` over the propagation records.
fn range(r: &SpecimenReduction, f: fn(&ReducedPoint) -> f64) -> [f64; 2] {
    let v: Vec<f64> = r.points.iter().filter(|p| p.propagating).map(f).collect();
    Stats::of(&v).map_or([f64::NAN; 2], |s| [s.min, s.max])
}

fn specimen_summary(r: &SpecimenReduction, cfg: &ReduceConfig) -> SpecimenSummary {
    let q = plateau_stats(r);
    let plateau_a: Vec<f64> = r.points.iter().filter(|p| p.in_plateau).map(|p| p.a).collect();
    let beam = cfg.beam().ok();
    SpecimenSummary {
        specimen: r.specimen.clone(),
        file: r.source.clone(),
        mode: mode_name(r.mode),
        delta_mm: r.delta,
        delta_source: if r.fit.is_some() { "fit" } else { "given" }.into(),
        delta_r2: r.fit.map(|f| f.line.r2),
        delta_fit_points: r.fit.map_or(0, |f| f.line.n),
        apparent_modulus_mpa: r.fit.zip(beam).map(|(f, b)| b.apparent_modulus(f.line.slope)),
        g_ic_n_per_mm: (r.mode == Mode::ModeI).then_some(q.mean),
        g_iic_n_per_mm: (r.mode == Mode::ModeII).then_some(q.mean),
        g_plateau_n_per_mm: q.mean,
        g_std_n_per_mm: q.std,
        g_spread_rel: q.spread_rel,
        g_i_mean_n_per_mm: r.plateau_g_i.mean,
        g_ii_mean_n_per_mm: r.plateau_g_ii.mean,
        g_total_mean_n_per_mm: r.plateau_g_total.mean,
        plateau_points: r.plateau_len,
        plateau_a_mm: [
            plateau_a.first().copied().unwrap_or(f64::NAN),
            plateau_a.last().copied().unwrap_or(f64::NAN),
        ],
        psi_deg_range: [r.propagation_psi_deg.min, r.propagation_psi_deg.max],
        g_i_range_n_per_mm: range(r, |p| p.g_i),
        g_ii_range_n_per_mm: range(r, |p| p.g_ii),
        records_with_crack_length: r.points.len(),
        initiation: Some(r.initiation),
        record_cleaning: None,
    }
}

fn pooled_summary(p: &Pooled) -> PooledSummary {
    PooledSummary {
        specimens: p.specimens,
        points: p.n_points,
        delta_mm: p.fit.map(|f| f.delta),
        delta_r2: p.fit.map(|f| f.line.r2),
        g_ic_n_per_mm: (p.mode == Mode::ModeI).then_some(p.g.mean),
        g_iic_n_per_mm: (p.mode == Mode::ModeII).then_some(p.g.mean),
        g_plateau_n_per_mm: p.g.mean,
        g_std_n_per_mm: p.g.std,
        g_spread_rel: p.g.spread_rel,
        psi_deg_range: [p.psi_deg.min, p.psi_deg.max],
    }
}

/// Builds the summary of a run.
pub fn build_summary(
    cfg: &ReduceConfig,
    reds: &[SpecimenReduction],
    pooled: &[Option<Pooled>; 3],
    locus: Option<&Locus>,
) -> Summary {
    let locus = locus.map(|l| {
        let dev: Vec<f64> = reds
            .iter()
            .filter(|r| r.mode != Mode::ModeI)
            .flat_map(|r| r.points.iter().filter(|p| p.propagating))
            .map(|p| l.deviation(p.psi_deg, p.g_total()))
            .collect();
        let s = Stats::of(&dev);
        LocusSummary {
            g_ic_n_per_mm: l.g_ic,
            g_iic_n_per_mm: l.g_iic,
            deviation_mean_rel: s.map(|s| s.mean),
            deviation_max_abs_rel: s.map(|s| s.max.abs().max(s.min.abs())),
        }
    });
    Summary {
        width_mm: cfg.width_mm,
        arm_thickness_mm: cfg.arm_thickness_mm,
        modulus: ModulusSummary {
            given_mpa: cfg.modulus_mpa,
            poisson_ratio: cfg.poisson_ratio,
            plane_strain: cfg.plane_strain,
            used_mpa: cfg.modulus_used(),
        },
        g_i_method: cfg.g_i_method,
        plateau_band: cfg.plateau_band,
        plateau_rule: PLATEAU_RULE.into(),
        initiation_rule: INITIATION_RULE.into(),
        specimens: reds.iter().map(|r| specimen_summary(r, cfg)).collect(),
        pooled: PooledSummaries {
            mode_i: pooled[0].as_ref().map(pooled_summary),
            mode_ii: pooled[1].as_ref().map(pooled_summary),
            mixed: pooled[2].as_ref().map(pooled_summary),
        },
        locus,
    }
}

/// G_Ic \[N/mm\] from a reduce `summary.json`: the pooled mode I plateau mean
/// (`pooled.mode_i.g_ic_n_per_mm`). For `czm-fit fit --gic-from DIR/summary.json`.
///
/// # Errors
/// [`IoError::Open`] or [`IoError::Invalid`] when the file has no positive pooled mode I G_Ic.
pub fn gic_from_summary(path: &Path) -> Result<f64, IoError> {
    pooled_from_summary(path, "/pooled/mode_i/g_ic_n_per_mm", "mode I")
}

/// G_IIc \[N/mm\] from a reduce `summary.json`: the pooled mode II plateau mean
/// (`pooled.mode_ii.g_iic_n_per_mm`). For `czm-fit fit-mode2 --giic-from DIR/summary.json`.
///
/// # Errors
/// [`IoError::Open`] or [`IoError::Invalid`] when the file has no positive pooled mode II G_IIc.
pub fn giic_from_summary(path: &Path) -> Result<f64, IoError> {
    pooled_from_summary(path, "/pooled/mode_ii/g_iic_n_per_mm", "mode II")
}

fn pooled_from_summary(path: &Path, pointer: &str, mode: &str) -> Result<f64, IoError> {
    let v = super::read_json(path)?;
    match v.pointer(pointer).and_then(serde_json::Value::as_f64) {
        Some(g) if g.is_finite() && g > 0.0 => Ok(g),
        _ => Err(IoError::Invalid {
            file: path.display().to_string(),
            message: format!(
                "no positive {} (was a {mode} specimen reduced?)",
                pointer.trim_start_matches('/').replace('/', ".")
            ),
        }),
    }
}
