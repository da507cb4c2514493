//! What the subcommands share: the progress bar, the output-folder names, and the
//! formatting of table cells.
use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};

use czm_fit::workflow::Progress;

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
