//! Malformed records and arguments, generated here (nothing stored): every case ends with
//! exit code 1 or 2 and a message naming what is wrong (file, line, column or flag), or, for
//! the cases the cleaning repairs, with exit code 0 and a receipt line that says what it
//! changed. Never a panic (101), an abort (134), a hang (each run has a deadline) or a
//! silent result. Issue 12, items 1, 2, 5 and 7.
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{repo, scratch};

/// How a case must end.
enum Expect {
    /// Exit code 1 or 2 with every fragment in stderr.
    Refused(&'static [&'static str]),
    /// Exit code 0 with every fragment in stdout (a receipt or a warning).
    Repaired(&'static [&'static str]),
}

struct Case {
    name: &'static str,
    args: Vec<String>,
    expect: Expect,
}

/// Longest a case may run: the refused ones stop before any forward run; the repaired ones
/// run one forward simulation of the paper specimen (under a second) or a beam fit.
const DEADLINE: Duration = Duration::from_secs(120);

/// Runs the binary with `args` in the project folder; kills it at the deadline.
fn run(args: &[String]) -> (Option<i32>, String, String, Duration) {
    let t0 = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_czm-fit"))
        // never the user's run cache, and a cold one per test process
        .env(
            "CZM_FIT_CACHE",
            std::env::temp_dir().join(format!("czm-fit-test-runs-{}", std::process::id())),
        )
        .args(args)
        .current_dir(repo(""))
        .env("RUST_BACKTRACE", "0")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (mut out, mut err) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
    let readers = [
        std::thread::spawn(move || {
            let mut s = String::new();
            let _ = out.read_to_string(&mut s);
            s
        }),
        std::thread::spawn(move || {
            let mut s = String::new();
            let _ = err.read_to_string(&mut s);
            s
        }),
    ];
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break Some(status);
        }
        if t0.elapsed() > DEADLINE {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let [o, e] = readers.map(|r| r.join().unwrap());
    (status.and_then(|s| s.code()), o, e, t0.elapsed())
}

/// `experiments/mode1.csv` as rows of (opening, load).
fn mode1() -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(repo("experiments/mode1.csv")).unwrap();
    (text.lines().skip(1))
        .map(|l| {
            let mut c = l.split(',').map(|v| v.trim().parse::<f64>().unwrap());
            (c.next().unwrap(), c.next().unwrap())
        })
        .collect()
}

/// Writes a record `displacement_mm,load_N` of `rows` to `dir/name`.
fn record(dir: &Path, name: &str, rows: &[(f64, f64)]) -> String {
    let mut text = String::from("displacement_mm,load_N\n");
    for (d, f) in rows {
        text.push_str(&format!("{d},{f}\n"));
    }
    write(dir, name, &text)
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// The paper's specimen config with `from` replaced by `to`.
fn config(dir: &Path, name: &str, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(repo("configs/paper_mode1_a50.toml")).unwrap();
    assert!(text.contains(from), "{from}");
    write(dir, name, &text.replacen(from, to, 1))
}

fn args(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// A line of an error report that only repeats what the lines before it already say (a cause
/// that its error quotes, printed again under it).
fn repeated_cause(stderr: &str) -> Option<&str> {
    let lines: Vec<&str> = stderr.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    lines.iter().enumerate().skip(1).find_map(|(k, line)| {
        let text = line.trim_start_matches("caused by:").trim();
        lines[..k].iter().any(|before| before.contains(text)).then_some(*line)
    })
}

#[test]
fn every_malformed_input_is_refused_or_repaired_with_a_message() {
    let dir = scratch("cases");
    let d = |p: &str| dir.join(p).display().to_string();
    let good = mode1();
    let paper = repo("configs/paper_mode1_a50.toml").display().to_string();
    let exp = record(&dir, "good.csv", &good);
    let scaled = |fd: f64, ff: f64| good.iter().map(|&(x, y)| (x * fd, y * ff)).collect::<Vec<_>>();
    let with_row = |k: usize, row: (f64, f64)| {
        let mut r = good.clone();
        r[k] = row;
        r
    };
    let fit = |exp: &str, extra: &[&str]| {
        let mut a = args(&["--quiet", "--exp", exp, "--model", "beam", "--out"]);
        a.push(d("out-fit"));
        a.extend(args(extra));
        a
    };
    let simulate_ref = |exp: &str| {
        let mut a = args(&["simulate", "--quiet", "--config", &paper, "--reference", exp, "--out"]);
        a.push(d("out-sim"));
        a
    };
    let text_record = |name: &str, text: &str| write(&dir, name, text);
    let mut cases = vec![
        // --- records
        Case {
            name: "missing file",
            args: fit(&d("absent.csv"), &[]),
            expect: Expect::Refused(&["absent.csv"]),
        },
        Case {
            name: "a folder as the record",
            args: fit(&dir.display().to_string(), &[]),
            expect: Expect::Refused(&["czm-fit-malformed"]),
        },
        Case {
            name: "empty file",
            args: fit(&text_record("empty.csv", ""), &[]),
            expect: Expect::Refused(&["empty.csv"]),
        },
        Case {
            name: "header only",
            args: fit(&text_record("header.csv", "displacement_mm,load_N\n"), &[]),
            expect: Expect::Refused(&["header.csv"]),
        },
        Case {
            name: "binary garbage",
            args: fit(&text_record("garbage.csv", "\u{0}\u{1}\u{2}PK\u{3}\u{4}\u{ff}"), &[]),
            expect: Expect::Refused(&["garbage.csv"]),
        },
        Case {
            name: "missing column",
            args: fit(&text_record("onecol.csv", "displacement_mm\n0.1\n0.2\n"), &[]),
            expect: Expect::Refused(&["load_N", "--columns"]),
        },
        Case {
            name: "a word in a number cell",
            args: fit(
                &text_record(
                    "word.csv",
                    &format!("displacement_mm,load_N\n0.01,10\n0.02,abc\n{}", "0.03,30\n".repeat(20)),
                ),
                &[],
            ),
            expect: Expect::Refused(&["word.csv", "line 3", "abc"]),
        },
        Case {
            name: "a 1e300 load",
            args: fit(&record(&dir, "huge.csv", &with_row(40, (good[40].0, 1e300))), &[]),
            expect: Expect::Refused(&["huge.csv", "line 42"]),
        },
        Case {
            name: "a NaN load",
            args: fit(&record(&dir, "nan.csv", &with_row(40, (good[40].0, f64::NAN))), &[]),
            expect: Expect::Refused(&["nan.csv", "line 42"]),
        },
        Case {
            name: "three rows",
            args: fit(&record(&dir, "short.csv", &good[..3]), &[]),
            expect: Expect::Refused(&["short.csv"]),
        },
        Case {
            name: "no load at all",
            args: fit(&record(&dir, "zero.csv", &scaled(1.0, 0.0)), &[]),
            expect: Expect::Refused(&["zero.csv"]),
        },
        Case {
            name: "openings in metres",
            args: fit(&record(&dir, "metres.csv", &scaled(1e-3, 1.0)), &[]),
            expect: Expect::Refused(&["metres.csv", ":m"]),
        },
        Case {
            name: "loads in kN",
            args: fit(&record(&dir, "kn.csv", &scaled(1.0, 1e-3)), &[]),
            expect: Expect::Refused(&["kn.csv", "kN"]),
        },
        Case {
            name: "the wrong separator",
            args: fit(&exp, &["--delimiter", ";"]),
            expect: Expect::Refused(&["good.csv", "separator", "--delimiter"]),
        },
        Case {
            name: "a crack that runs back 5 mm",
            args: args(&[
                "reduce",
                "--exp",
                &text_record(
                    "crack.csv",
                    "displacement_mm,load_N,crack_length_mm\n0.5,100,50\n1.0,150,50\n1.5,140,56\n2.0,130,51\n2.5,120,58\n",
                ),
                "--config",
                &repo("configs/paper_specimen.toml").display().to_string(),
                "--out",
                &d("out-reduce"),
            ]),
            expect: Expect::Refused(&["crack.csv", "line 5"]),
        },
        Case {
            name: "a ×10 typo (repaired, listed)",
            args: simulate_ref(&record(&dir, "typo.csv", &with_row(60, (good[60].0, 10.0 * good[60].1)))),
            expect: Expect::Repaired(&["record:", "spike"]),
        },
        Case {
            name: "a −5 N sample (repaired, listed)",
            args: simulate_ref(&record(&dir, "minus5.csv", &with_row(30, (good[30].0, -5.0)))),
            expect: Expect::Repaired(&["record:", "spike"]),
        },
        Case {
            name: "backward steps (repaired, listed)",
            args: simulate_ref(&{
                let mut r = good.clone();
                r.insert(50, (good[49].0 - 0.01, 0.98 * good[49].1));
                record(&dir, "back.csv", &r)
            }),
            expect: Expect::Repaired(&["record:", "backward-step"]),
        },
        Case {
            name: "a mode I record given to fit-mode2",
            args: args(&["fit-mode2", "--quiet", "--exp", &exp, "--out", &d("out-m2")]),
            expect: Expect::Refused(&["mode I"]),
        },
        // --- record options
        Case {
            name: "a column map without '='",
            args: fit(&exp, &["--columns", "opening"]),
            expect: Expect::Refused(&["--columns"]),
        },
        Case {
            name: "an unknown unit",
            args: fit(&exp, &["--columns", "opening=displacement_mm,load=load_N:furlong"]),
            expect: Expect::Refused(&["furlong", "kN"]),
        },
        Case {
            name: "an unknown toe mode",
            args: fit(&exp, &["--toe", "bogus"]),
            expect: Expect::Refused(&["--toe"]),
        },
        Case {
            name: "a negative crack tolerance",
            args: fit(&exp, &["--crack-tolerance", "-1"]),
            expect: Expect::Refused(&["crack"]),
        },
        // --- arguments of the fit
        Case {
            name: "a one-value τ range",
            args: fit(&exp, &["--tau-range", "10"]),
            expect: Expect::Refused(&["--tau-range", "two numbers"]),
        },
        Case {
            name: "a one-value K₀ range",
            args: fit(&exp, &["--k0-range", "1500"]),
            expect: Expect::Refused(&["--k0-range", "two numbers"]),
        },
        Case {
            name: "a three-value τ range",
            args: fit(&exp, &["--tau-range", "8,16,20"]),
            expect: Expect::Refused(&["--tau-range", "3 values"]),
        },
        Case {
            name: "a negative τ range",
            args: fit(&exp, &["--tau-range", "-5,10"]),
            expect: Expect::Refused(&["tau range", "0 < low < high"]),
        },
        Case {
            name: "an inverted K₀ range",
            args: fit(&exp, &["--k0-range", "100,50"]),
            expect: Expect::Refused(&["k0 range", "0 < low < high"]),
        },
        Case {
            name: "λ = 2",
            args: fit(&exp, &["--lambda", "2"]),
            expect: Expect::Refused(&["0 ≤ λ ≤ 1"]),
        },
        Case {
            name: "n = 2⁶⁴ − 1",
            args: fit(&exp, &["--n-points", "18446744073709551615"]),
            expect: Expect::Refused(&["n_points", "100000"]),
        },
        Case {
            name: "an unknown calibration",
            args: fit(&exp, &["--calibrate", "bogus"]),
            expect: Expect::Refused(&["modulus or crack-length"]),
        },
        Case {
            name: "an unknown flag",
            args: fit(&exp, &["--bogus"]),
            expect: Expect::Refused(&["--bogus"]),
        },
        Case {
            name: "--out is a file",
            args: {
                let mut a = fit(&exp, &[]);
                let n = a.len();
                a[n - 1] = exp.clone();
                a
            },
            expect: Expect::Refused(&["good.csv"]),
        },
        // --- configs
        Case {
            name: "a TOML syntax error",
            args: fit(&exp, &["--config", &config(&dir, "syntax.toml", "[adherend]", "[adherend")]),
            expect: Expect::Refused(&["syntax.toml", "line"]),
        },
        Case {
            name: "an unknown config field",
            args: fit(&exp, &["--config", &config(&dir, "field.toml", "nu = 0.33", "nu = 0.33\npoisson = 0.3")]),
            expect: Expect::Refused(&["field.toml", "poisson"]),
        },
        Case {
            name: "three adherend spacings",
            args: fit(
                &exp,
                &["--config", &config(&dir, "three.toml", "adherend = [1.0, 1.0]", "adherend = [1.0, 1.0, 3.0]")],
            ),
            expect: Expect::Refused(&["three.toml", "2"]),
        },
        Case {
            name: "ν = 0.4999",
            args: fit(&exp, &["--config", &config(&dir, "nu.toml", "nu = 0.33", "nu = 0.4999")]),
            expect: Expect::Refused(&["incompressible"]),
        },
        Case {
            name: "a 1e-4 mm particle spacing",
            args: fit(
                &exp,
                &["--config", &config(&dir, "fine.toml", "adherend = [1.0, 1.0]", "adherend = [1e-4, 1e-4]")],
            ),
            expect: Expect::Refused(&["GB"]),
        },
        // --- other commands
        Case {
            name: "a 100000×100000 MMS grid",
            args: args(&["verify", "mms", "--grids", "100000x100000", "--out", &d("out-mms")]),
            expect: Expect::Refused(&["GB"]),
        },
        Case {
            name: "--distributions with --lambdas",
            args: {
                let mut a = args(&["sweep", "--exp", &exp, "--distributions", "1", "--lambdas", "0,1", "--out"]);
                a.push(d("out-sweep"));
                a
            },
            expect: Expect::Refused(&["--lambdas"]),
        },
        Case {
            name: "an unknown stress case",
            args: args(&["bench", "stress", "--only", "bogus", "--out", &d("out-stress")]),
            expect: Expect::Refused(&["bogus", "jitter, K0, tau"]),
        },
        Case {
            name: "one file reduced twice",
            args: args(&[
                "reduce",
                "--exp",
                &repo("experiments/paper_mode1_a50_reference.csv").display().to_string(),
                "--exp",
                &repo("experiments/paper_mode1_a50_reference.csv").display().to_string(),
                "--config",
                &repo("configs/paper_specimen.toml").display().to_string(),
                "--out",
                &d("out-twice"),
            ]),
            expect: Expect::Refused(&["given twice"]),
        },
        Case {
            name: "a calibration window upside down",
            args: args(&[
                "calibrate",
                "--exp",
                &exp,
                "--config",
                &paper,
                "--window",
                "0.5,0.1",
                "--out",
                &d("out-cal"),
            ]),
            expect: Expect::Refused(&["window", "0 ≤ low < high ≤ 1"]),
        },
        Case {
            name: "out folder inside a file",
            args: args(&["--quiet", "--exp", &exp, "--out", &format!("{exp}/out")]),
            expect: Expect::Refused(&["lies inside", "good.csv, which is a file"]),
        },
        // --- the system's reason is printed once, not again under its cause
        Case {
            name: "out folder unwritable",
            args: args(&["--quiet", "--exp", &exp, "--out", "/proc/czm-fit-out"]),
            expect: Expect::Refused(&["cannot write", "/proc/czm-fit-out"]),
        },
    ];
    let mut failures = Vec::new();
    for case in cases.drain(..) {
        let (code, stdout, stderr, took) = run(&case.args);
        let verdict = match (&case.expect, code) {
            (_, None) => Err(format!("no exit within {DEADLINE:?} (killed) or killed by a signal")),
            (Expect::Refused(parts), Some(1 | 2)) => match parts.iter().find(|p| !stderr.contains(*p)) {
                None => repeated_cause(&stderr).map_or(Ok(()), |line| Err(format!("`{line}` is printed twice"))),
                Some(p) => Err(format!("stderr lacks `{p}`")),
            },
            (Expect::Repaired(parts), Some(0)) => match parts.iter().find(|p| !stdout.contains(*p)) {
                None => Ok(()),
                Some(p) => Err(format!("stdout lacks `{p}`")),
            },
            (_, Some(c)) => Err(format!("exit code {c}")),
        };
        let first = |s: &str| s.lines().find(|l| !l.trim().is_empty()).unwrap_or("").to_string();
        println!(
            "{:<40} {:>6.2} s  exit {:?}: {}",
            case.name,
            took.as_secs_f64(),
            code,
            if matches!(case.expect, Expect::Refused(_)) {
                first(&stderr)
            } else {
                stdout
                    .lines()
                    .find(|l| l.starts_with("record:"))
                    .unwrap_or("")
                    .to_string()
            }
        );
        if let Err(why) = verdict {
            failures.push(format!("{}: {why}\n  stdout: {stdout}\n  stderr: {stderr}", case.name));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // a refused command never leaves an output folder behind
    for out in [
        "out-fit",
        "out-reduce",
        "out-m2",
        "out-mms",
        "out-sweep",
        "out-stress",
        "out-twice",
        "out-cal",
    ] {
        assert!(!PathBuf::from(d(out)).exists(), "{out} was written");
    }
}
