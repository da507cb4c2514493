//! What the subcommands share: the record options, the progress bar, the output folders,
//! and the formatting of table cells.
use std::path::{Path, PathBuf};

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use czm_fit::doe::{RunStoreChoice, DEFAULT_MAX_BYTES};
use czm_fit::io::{ColumnMap, Delimiter, RecordFormat};
use czm_fit::reduction::{CleaningOptions, CleaningReceipt, ToeMode};
use czm_fit::report::{OutputError, OutputFolder};
use czm_fit::workflow::{DiscretizationCheck, Progress};

/// How a command reads and cleans its record: the options of every command that reads one
/// (fit, sweep, reduce, simulate --reference, fit-mode2).
#[derive(Args, Debug, Clone, Default)]
pub struct RecordArgs {
    /// Column map quantity=column[:unit],… e.g. opening=Disp,load=Force:kN,crack=CrackExt
    /// (units converted to mm and N; default: the fixed column names).
    #[arg(long, value_name = "MAP")]
    pub columns: Option<ColumnMap>,
    /// Column separator: ",", ";" or tab (default: detected from the header).
    #[arg(long, value_name = "SEP")]
    pub delimiter: Option<Delimiter>,
    /// Toe compensation: off (default), auto (the line over 10–50 % of the peak extrapolated
    /// to zero load is the origin), steepest (the steepest line before the peak is, and the
    /// toe before it is removed) or a shift VALUE \[mm\].
    #[arg(long, value_name = "off|auto|steepest|VALUE", allow_hyphen_values = true)]
    pub toe: Option<ToeMode>,
    /// Largest decrease of the crack length taken as tracking jitter \[mm\] (default: from
    /// the record's scatter).
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub crack_tolerance: Option<f64>,
}

impl RecordArgs {
    /// The record format of these options.
    pub fn format(&self) -> RecordFormat {
        RecordFormat {
            delimiter: self.delimiter,
            columns: self.columns.clone(),
        }
    }

    /// The cleaning of these options (the library's defaults for what is not given).
    pub fn cleaning(&self) -> CleaningOptions {
        let defaults = CleaningOptions::default();
        CleaningOptions {
            toe: self.toe,
            crack_tolerance: self.crack_tolerance,
            ..defaults
        }
    }
}

/// The option of every command that fits or compares a record with a specimen (fit, sweep,
/// simulate --reference, fit-mode2).
#[derive(Args, Debug, Clone, Default)]
pub struct PlausibilityArgs {
    /// Run even when the record does not fit the specimen (a record of another mode, an
    /// initial compliance outside 0.4–6 times beam theory's): the check's errors become
    /// warnings (docs/records.md).
    #[arg(long)]
    pub skip_plausibility: bool,
}

/// Where a command caches its forward runs (docs/campaign.md, "The run cache").
#[derive(Args, Debug, Clone, Default)]
pub struct CacheArgs {
    /// Persistent run cache folder (default: $CZM_FIT_CACHE, else
    /// $XDG_CACHE_HOME/czm-fit/runs, else ~/.cache/czm-fit/runs).
    #[arg(long, value_name = "DIR")]
    pub cache: Option<PathBuf>,
    /// Cache forward runs in memory only.
    #[arg(long, conflicts_with = "cache")]
    pub no_cache: bool,
    /// Budget of the persistent cache \[MiB\]; least recently used entries go first.
    #[arg(long, value_name = "MIB", default_value_t = DEFAULT_MAX_BYTES >> 20)]
    pub cache_max_mib: u64,
}

impl CacheArgs {
    /// The choice of these arguments.
    pub fn choice(&self) -> RunStoreChoice {
        RunStoreChoice::from_cli(self.cache.clone(), self.no_cache, self.cache_max_mib << 20)
    }
}

/// Prints each warning as a line `warning: …`.
pub(crate) fn print_warnings(warnings: &[String]) {
    for w in warnings {
        println!("warning: {w}");
    }
}

/// Prints the a-posteriori discretization estimate of a run (`discretization: …`), if any
/// (its warning goes with the run's other warnings).
pub(crate) fn print_discretization_estimate(check: &DiscretizationCheck) {
    if let Some(e) = &check.estimate {
        println!(
            "discretization: estimated error {:+.3} % in the peak, E_f {:.4} (the same run on spacings × {})",
            100.0 * e.peak_rel_error,
            e.e_f,
            e.coarse_ratio
        );
    }
}

/// Prints the one line of a cleaning receipt (`record: …`), unless it is empty.
pub(crate) fn print_receipt(receipt: &CleaningReceipt) {
    if !receipt.is_empty() {
        println!("record: {}", receipt.summary());
    }
}

/// A progress bar on stderr (hidden with `--quiet`), one stage at a time.
struct Bar(ProgressBar);

impl Progress for Bar {
    fn stage(&self, what: &str, len: usize) {
        self.0.reset();
        self.0.set_length(len as u64);
        self.0.set_message(what.to_string());
        self.0.enable_steady_tick(std::time::Duration::from_millis(200));
    }

    fn tick(&self) {
        self.0.inc(1);
    }
}

/// Runs `job` with a progress bar (none if `quiet`), cleared before anything is printed.
pub(crate) fn with_progress<T>(quiet: bool, job: impl FnOnce(&dyn Progress) -> T) -> T {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(0);
        if let Ok(style) = ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} {elapsed_precise}") {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    };
    let bar = Bar(bar);
    let out = job(&bar);
    bar.0.finish_and_clear();
    out
}

/// Opens the output folder `out` of `command` before its work ([`OutputFolder::begin`]:
/// refused when it holds one of `inputs` or another run writes it) and prints what opening
/// it cleaned up.
pub(crate) fn open_out(out: &Path, command: &str, inputs: &[&Path]) -> Result<OutputFolder, OutputError> {
    let folder = OutputFolder::begin(out, command, inputs)?;
    for note in folder.notes() {
        eprintln!("note: {note}");
    }
    Ok(folder)
}

/// The file stem of a record (`experiments/mode1.csv` → `mode1`), naming default output
/// folders; `exp` when the path has none.
pub(crate) fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "exp".into())
}

/// A table cell: `v` with `digits` decimals, a dash for NaN.
pub(crate) fn number_or_dash(v: f64, digits: usize) -> String {
    if v.is_nan() {
        "—".to_string()
    } else {
        format!("{v:.digits$}")
    }
}

/// A table cell: `v` as a signed percentage, a dash for NaN.
pub(crate) fn percent_or_dash(v: f64) -> String {
    if v.is_nan() {
        "—".to_string()
    } else {
        format!("{:+.3}%", 100.0 * v)
    }
}
