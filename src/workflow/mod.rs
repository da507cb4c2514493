//! The jobs behind the subcommands: each composes the layers below (records, reduction,
//! forward models, identification, benchmarks, verification) into one library call that
//! the CLI and the integration tests make alike. A job takes its arguments as a struct,
//! reports progress through [`Progress`], and returns what it computed; writing the files
//! is left to [`crate::report`], so that a failed job writes nothing.
//!
//! | job | command | function |
//! |---|---|---|
//! | forward run | `simulate` | [`simulate`] |
//! | specimen calibration | `calibrate` | [`calibrate`] |
//! | mode I fit, λ sweep, Table 4 | `--exp`, `sweep` | [`fit`], [`sweep`], [`fit_distributions`] |
//! | mode II fit | `fit-mode2` | [`fit_mode2`] |
//! | data reduction | `reduce` | [`reduce`] ([`reduce_files`]) |
//! | verification | `verify …`, `bench mms` | [`verify_mms`], [`verify_sensitivity`], [`verify_patch`], [`verify_cohesive`], [`verify_pirondi`] |
//! | benchmarks | `bench …` | [`bench_forward`], [`bench_table5`], [`bench_stress`], [`bench_identification`] |
//!
//! Every job that reads a record reads it with the job's [`crate::io::RecordFormat`]
//! (separator, column map with units) and cleans it with the job's
//! [`crate::reduction::CleaningOptions`] before using it; the job returns the
//! [`crate::reduction::CleaningReceipt`], which the reports write as `record_cleaning`.
//! A job that fits or compares the record with a specimen then checks it against the
//! specimen before any forward run ([`RecordCheck`], `plausibility` in its JSON).
//!
//! Every identification job follows one thread policy, [`with_identification_threads`].
mod bench;
mod calibrate;
mod coverage;
mod discretization;
mod error;
mod fit;
mod fixed;
mod mode2;
mod plausibility;
mod range;
mod record;
mod reduce;
mod simulate;
mod verify;

pub use bench::{
    bench_forward, bench_identification, bench_stress, bench_table5, ForwardBench, ForwardBenchJob,
    IdentificationBenchJob, Ladders, Scaling,
};
pub use calibrate::{calibrate, CalibrateJob, CalibrationRun, CbtCheck, CBT_MODULUS_MARGIN};
pub use coverage::{bench_coverage, CoverageFit, CoverageJob, CoverageRow, CoverageRun, FINER_RATIO};
pub use discretization::DiscretizationCheck;
pub use error::WorkflowError;
pub use fit::{
    fit, fit_distributions, fit_region, sweep, with_identification_threads, Distribution, DistributionFit,
    DistributionsRun, FitJob, FitRun, FittedLaw, ForwardKind, JointRecord, PartialFit, RecordRun, SweepRun, TABLE2,
};
pub use fixed::{FixedParameter, PriorSpec};
pub use mode2::{fit_mode2, GiicSource, K0iiSource, Mode2Job, Mode2Run};
pub use plausibility::{ComplianceCheck, RecordCheck};
pub use range::{FactorSpec, ParamRange};
pub use reduce::{reduce, reduce_files, ReduceJob, ReduceRun};
pub use simulate::{
    simulate, RCurveComparison, RCurveFigures, ReferenceComparison, SimulateJob, SimulationRun, SimulationSummary,
};
pub use verify::{
    verify_cohesive, verify_mms, verify_patch, verify_pirondi, verify_sensitivity, MmsJob, PatchErrors, PirondiJob,
    PirondiRun,
};

/// What a job reports while it runs: a progress bar, or nothing ([`Silent`]).
pub trait Progress: Sync {
    /// A new stage of `len` steps named `what`; the count starts again from 0.
    fn stage(&self, what: &str, len: usize);
    /// One step of the current stage is done (called from any thread).
    fn tick(&self);
}

/// Reports nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Progress for Silent {
    fn stage(&self, _what: &str, _len: usize) {}
    fn tick(&self) {}
}

/// The first of `paths` that names the same file as an earlier one (compared by canonical
/// path, as given when it does not resolve): (the earlier's index, the repeat's). A record or
/// fit given twice would count one specimen as two.
pub(crate) fn repeated_file<P: AsRef<std::path::Path>>(paths: &[P]) -> Option<(usize, usize)> {
    let canonical: Vec<std::path::PathBuf> = (paths.iter().map(AsRef::as_ref))
        .map(|p| p.canonicalize().unwrap_or_else(|_| p.to_path_buf()))
        .collect();
    (1..canonical.len()).find_map(|k| {
        canonical[..k]
            .iter()
            .position(|c| *c == canonical[k])
            .map(|first| (first, k))
    })
}
