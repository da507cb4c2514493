//! `campaign.toml`: the specimens of a campaign and the jobs run on each.
//!
//! ```toml
//! [campaign]
//! name = "example"                # [A-Za-z0-9._-]
//! output = "../results/campaign"  # the plan folder, relative to this file (`plan --out` overrides)
//! model = "beam"                  # ssph (default) | beam: the mode I forward model
//! threads = 2                     # rayon threads of one task (= Slurm --cpus-per-task)
//! max_parallel = 16               # array elements running at once (Slurm %M)
//! tau_range = [8.0, 16.0]         # optional: the bilinear law's mode I ranges (the fit's defaults)
//! k0_range = [1500.0, 4500.0]     # optional
//! jobs = [{ kind = "sweep", lambdas = [0.0, 0.5, 1.0] }]   # for specimens without their own
//!
//! [[specimen]]
//! name = "a50-1"                   # unique, [A-Za-z0-9._-]
//! record = "mode1.csv"             # relative to this file
//! config = "../configs/paper_mode1_a50.toml"   # optional: the fit's embedded specimen
//! mode = "I"                       # I | II
//! material = "epoxy"               # pooling group of `collect`
//! jobs = [{ kind = "fit", lambdas = [0.5] }]   # optional
//! tau_range = [2.0, 6.0]           # optional: the campaign's ranges otherwise
//! ```
//!
//! Job kinds: `fit` (one task per λ), `sweep` (one task, all λ with one run cache),
//! `fit-mode2` (§5.2; mode II specimens). Joint fits and uncertainty studies are new
//! [`Job`] variants when their workflows exist.
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::CampaignError;
use crate::specimen::{exactly_two, exactly_two_if_given};

/// The whole manifest.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Campaign-wide settings.
    pub campaign: CampaignSettings,
    /// The specimens, in order (task order follows it).
    #[serde(rename = "specimen", default)]
    pub specimens: Vec<Specimen>,
}

/// The `[campaign]` table.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignSettings {
    /// Name (job name of the Slurm array). Requirement: 1–64 of `[A-Za-z0-9._-]`.
    pub name: String,
    /// Plan folder, relative to the manifest.
    #[serde(default)]
    pub output: Option<PathBuf>,
    /// Mode I forward model.
    #[serde(default)]
    pub model: ModelName,
    /// Rayon threads of one task. Requirement: 1–256.
    #[serde(default = "default_threads")]
    pub threads: usize,
    /// Array elements at once. Requirement: ≥ 1.
    #[serde(default = "default_max_parallel")]
    pub max_parallel: usize,
    /// τ_cr range \[MPa\] of the mode I fits of the bilinear law (None: the fit's default,
    /// 8–16 MPa; a trilinear law fits its own default factors and refuses it).
    #[serde(default, deserialize_with = "exactly_two_if_given")]
    pub tau_range: Option<[f64; 2]>,
    /// K₀ range \[N/mm³\] of the mode I fits, as `tau_range` (the fit's default 1500–4500).
    #[serde(default, deserialize_with = "exactly_two_if_given")]
    pub k0_range: Option<[f64; 2]>,
    /// τ_II search range \[MPa\] of the mode II fits.
    #[serde(default = "default_tau_ii_range", deserialize_with = "exactly_two")]
    pub tau_ii_range: [f64; 2],
    /// Displacements n of Eq. 5.2.
    #[serde(default = "default_n_points")]
    pub n_points: usize,
    /// Jobs of the specimens that list none.
    #[serde(default)]
    pub jobs: Vec<Job>,
}

fn default_threads() -> usize {
    2
}
fn default_max_parallel() -> usize {
    16
}
pub(super) fn default_tau_ii_range() -> [f64; 2] {
    [10.0, 80.0]
}
fn default_n_points() -> usize {
    100
}

/// The mode I forward model of a campaign.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelName {
    /// The condensed SSPH/MLPG DCB.
    #[default]
    Ssph,
    /// The Timoshenko beam on the cohesive foundation.
    Beam,
}

/// Fracture mode of a specimen's record.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    /// Mode I (DCB, R = 1).
    I,
    /// Pure mode II (R = −1).
    II,
}

/// One specimen.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Specimen {
    /// Unique name. Requirement: 1–64 of `[A-Za-z0-9._-]`.
    pub name: String,
    /// The test record.
    pub record: PathBuf,
    /// The DCB case (absent: the fit's embedded specimen of its mode).
    #[serde(default)]
    pub config: Option<PathBuf>,
    /// Fracture mode of the record.
    pub mode: Mode,
    /// Pooling group of `collect` (default: the campaign's name).
    #[serde(default)]
    pub material: Option<String>,
    /// Jobs (default: the campaign's).
    #[serde(default)]
    pub jobs: Option<Vec<Job>>,
    /// τ_cr range (mode I) or τ_II range (mode II) \[MPa\] (default: the campaign's).
    #[serde(default, deserialize_with = "exactly_two_if_given")]
    pub tau_range: Option<[f64; 2]>,
    /// K₀ range \[N/mm³\] (default: the campaign's).
    #[serde(default, deserialize_with = "exactly_two_if_given")]
    pub k0_range: Option<[f64; 2]>,
}

/// A job run on a specimen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Job {
    /// One fit per λ, each its own task.
    Fit {
        /// λ values. Requirement: each in [0, 1], no repeats.
        lambdas: Vec<f64>,
    },
    /// A λ sweep in one task (one run cache for all λ).
    Sweep {
        /// λ values. Requirement: each in [0, 1], no repeats.
        lambdas: Vec<f64>,
    },
    /// The mode II fit of §5.2 (K₀_II and G_IIc from the config). A struct variant without
    /// fields, so that `deny_unknown_fields` refuses what it does not take (`lambdas`: its
    /// objective is E_f alone); a unit variant of an internally tagged enum ignores them.
    FitMode2 {},
}

/// Whether `s` is a usable name: 1–64 of `[A-Za-z0-9._-]`, not starting with a dot.
fn good_name(s: &str) -> bool {
    (1..=64).contains(&s.len())
        && !s.starts_with('.')
        && s.chars().all(|c| c.is_ascii_alphanumeric() || "._-".contains(c))
}

impl Manifest {
    /// Reads `path` and checks it ([`Self::validate`]); relative paths of the result are
    /// resolved against the manifest's folder.
    ///
    /// # Errors
    /// [`CampaignError::Manifest`] naming the file and what is wrong.
    pub fn read(path: &Path) -> Result<Self, CampaignError> {
        let bad = |message: String| CampaignError::Manifest {
            file: path.to_path_buf(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read it: {e}")))?;
        let mut m: Manifest = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
        let parent = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        // absolute: a task runs from any folder (a Slurm job from its submission folder)
        let base = parent.canonicalize().map_err(|e| bad(format!("its folder: {e}")))?;
        let resolve = |p: &Path| {
            let joined = base.join(p);
            joined.canonicalize().unwrap_or(joined)
        };
        m.campaign.output = m.campaign.output.as_deref().map(resolve);
        for s in &mut m.specimens {
            s.record = resolve(&s.record);
            s.config = s.config.as_deref().map(resolve);
        }
        m.validate().map_err(bad)?;
        Ok(m)
    }

    /// Every requirement, with the files named: the message of the first one that fails.
    ///
    /// # Errors
    /// What is wrong and what is allowed.
    pub fn validate(&self) -> Result<(), String> {
        let c = &self.campaign;
        if !good_name(&c.name) {
            return Err(format!("campaign.name {:?}: 1–64 of A–Z a–z 0–9 . _ -", c.name));
        }
        if !(1..=256).contains(&c.threads) {
            return Err(format!("campaign.threads = {}: 1 ≤ threads ≤ 256", c.threads));
        }
        if c.max_parallel == 0 {
            return Err("campaign.max_parallel = 0: at least 1".into());
        }
        // the fits' own requirement (Eq. 5.2's n), checked before any task is planned
        if !(10..=crate::doe::MAX_POINTS).contains(&c.n_points) {
            return Err(format!(
                "campaign.n_points = {}: 10 ≤ n_points ≤ {}",
                c.n_points,
                crate::doe::MAX_POINTS
            ));
        }
        for (field, r) in [
            ("tau_range", c.tau_range),
            ("k0_range", c.k0_range),
            ("tau_ii_range", Some(c.tau_ii_range)),
        ] {
            r.map_or(Ok(()), |r| check_range(&format!("campaign.{field}"), r))?;
        }
        if self.specimens.is_empty() {
            return Err("no [[specimen]]: a campaign needs at least one".into());
        }
        let mut names = std::collections::HashSet::new();
        for s in &self.specimens {
            let at = format!("specimen {:?}", s.name);
            if !good_name(&s.name) {
                return Err(format!("{at}: the name must be 1–64 of A–Z a–z 0–9 . _ -"));
            }
            if !names.insert(s.name.as_str()) {
                return Err(format!("{at} appears twice: specimen names are unique"));
            }
            if let Some(m) = &s.material {
                if !good_name(m) {
                    return Err(format!("{at}: material {m:?} must be 1–64 of A–Z a–z 0–9 . _ -"));
                }
            }
            for (what, file) in [("record", Some(&s.record)), ("config", s.config.as_ref())] {
                if let Some(f) = file {
                    if f.is_dir() {
                        return Err(format!("{at}: {what} {} is a folder, not a file", f.display()));
                    }
                    if !f.is_file() {
                        return Err(format!("{at}: {what} {} does not exist", f.display()));
                    }
                }
            }
            for (field, r) in [("tau_range", s.tau_range), ("k0_range", s.k0_range)] {
                r.map_or(Ok(()), |r| check_range(&format!("{at}: {field}"), r))?;
            }
            let jobs = self.jobs_of(s);
            if jobs.is_empty() {
                return Err(format!("{at} has no jobs (and [campaign] lists none)"));
            }
            for job in jobs {
                check_job(job, s.mode).map_err(|e| format!("{at}: {e}"))?;
            }
        }
        Ok(())
    }

    /// The jobs of specimen `s`: its own, else the campaign's.
    pub fn jobs_of<'a>(&'a self, s: &'a Specimen) -> &'a [Job] {
        s.jobs.as_deref().unwrap_or(&self.campaign.jobs)
    }
}

/// 0 < low < high, both finite.
fn check_range(what: &str, r: [f64; 2]) -> Result<(), String> {
    if r[0] > 0.0 && r[1] > r[0] && r[1].is_finite() {
        Ok(())
    } else {
        Err(format!("{what} = {r:?}: 0 < low < high"))
    }
}

/// A job's requirements on a specimen of `mode`.
fn check_job(job: &Job, mode: Mode) -> Result<(), String> {
    match job {
        Job::Fit { lambdas } | Job::Sweep { lambdas } => {
            if mode != Mode::I {
                return Err("fit and sweep jobs need a mode I record (use fit-mode2)".into());
            }
            crate::doe::check_lambdas(lambdas).map_err(|e| e.to_string())
        }
        Job::FitMode2 {} => match mode {
            Mode::II => Ok(()),
            Mode::I => Err("fit-mode2 needs a mode II record".into()),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn manifest(specimens: &str) -> Result<Manifest, String> {
        let text = format!("[campaign]\nname = \"t\"\njobs = [{{ kind = \"fit\", lambdas = [0.5] }}]\n{specimens}");
        let m: Manifest = toml::from_str(&text).map_err(|e| e.to_string())?;
        m.validate().map(|()| m)
    }

    const RECORD: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/mode1.csv");

    #[test]
    fn bad_manifests_are_refused_naming_what_is_wrong() {
        let one = |extra: &str| format!("[[specimen]]\nname = \"a\"\nrecord = \"{RECORD}\"\nmode = \"I\"\n{extra}");
        let cases = [
            (
                "[[specimen]]\nname = \"a\"\nrecord = \"/no/such.csv\"\nmode = \"I\"\n".to_string(),
                "does not exist",
            ),
            (one("config = \"/no/such.toml\""), "config /no/such.toml does not exist"),
            (format!("{}{}", one(""), one("")), "appears twice"),
            (one("jobs = [{ kind = \"fit-mode2\" }]"), "needs a mode II record"),
            (one("jobs = [{ kind = \"fit\", lambdas = [0.5, 0.5] }]"), "repeat"),
            (one("jobs = [{ kind = \"fit\", lambdas = [1.5] }]"), "0 ≤ λ ≤ 1"),
            (one("jobs = [{ kind = \"joint\" }]"), "unknown variant `joint`"),
            // the mode II fit has no λ: refused, not ignored
            (
                format!("[[specimen]]\nname = \"a\"\nrecord = \"{RECORD}\"\nmode = \"II\"\njobs = [{{ kind = \"fit-mode2\", lambdas = [0.5] }}]"),
                "unknown field `lambdas`",
            ),
            (one("jobs = []"), "has no jobs"),
            (
                format!("n_points = 1\n{}", one("")),
                "campaign.n_points = 1: 10 ≤ n_points",
            ),
            (
                "[[specimen]]\nname = \"a\"\nrecord = \".\"\nmode = \"I\"\n".into(),
                "record . is a folder, not a file",
            ),
            (one("tau_range = [5.0, 2.0]"), "tau_range = [5.0, 2.0]: 0 < low < high"),
            // a third value is refused, not dropped
            (one("tau_range = [8.0, 12.0, 16.0]"), "expected 2 values, got 3"),
            (one("k0_range = [1500.0]"), "expected 2 values, got 1"),
            (
                "[[specimen]]\nname = \"a/b\"\nrecord = \"x\"\nmode = \"I\"\n".into(),
                "the name must be",
            ),
            (String::new(), "no [[specimen]]"),
        ];
        for (text, expected) in cases {
            let e = manifest(&text).unwrap_err();
            assert!(e.contains(expected), "{text}\n→ {e}");
        }
        assert!(manifest(&one("")).is_ok());
    }
}
