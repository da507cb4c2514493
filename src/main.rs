//! `czm-fit` command line: parse, run the subcommand (see `cli/`), report errors.
use std::process::ExitCode;

mod cli;

/// Output piped into a reader that closes early (`czm-fit … | head`) ends the process quietly,
/// as Unix tools do, instead of panicking in `println!`.
fn quiet_on_broken_pipe() {
    #[cfg(unix)]
    // SAFETY: restores the default disposition of SIGPIPE before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// The error and those of its causes whose text it does not already hold: most errors quote
/// their cause (`cannot write F: <the system's reason>`), which anyhow's default report would
/// print a second time under "Caused by".
fn error_report(error: &anyhow::Error) -> String {
    let mut report = format!("Error: {error}");
    for cause in error.chain().skip(1).map(ToString::to_string) {
        if !report.contains(&cause) {
            report.push_str("\n  caused by: ");
            report.push_str(&cause);
        }
    }
    report
}

fn main() -> ExitCode {
    quiet_on_broken_pipe();
    // Ctrl-C removes the staging folder and lock of the run's output folder at once.
    let outcome = czm_fit::report::clean_up_on_interrupt()
        .map_err(anyhow::Error::from)
        .and_then(|()| {
            let cli = cli::Cli::parse_args(std::env::args_os()).unwrap_or_else(|e| e.exit());
            cli::run(&cli)
        });
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("{}", error_report(&error));
            ExitCode::FAILURE
        }
    }
}
