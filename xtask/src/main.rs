//! Project tasks, run as `cargo xtask <task>` (the alias in `.cargo/config.toml` builds this crate
//! in release mode).
//!
//! # `cargo xtask reproduce [FIGURE ...] [--list] [--quick] [--force] [--out DIR]`
//!
//! Recomputes the data behind the paper's figures (Xi et al., PNAS 121(45), 2024) and writes, per
//! figure, a folder `OUT/<id>/` with the data as CSV (one header row), plots as SVG and a
//! `meta.json` (parameters, solver settings, git commit and dirty flag, run time, the quick flag,
//! and a `comparison` of our numbers with the paper's). Without a FIGURE it runs them all.
//!
//! | option | meaning |
//! |---|---|
//! | `--list` | print each figure's id and one-line description, and exit |
//! | `--quick` | small grids (tests, CI): the whole quick run takes a few seconds |
//! | `--force` | recompute a figure even if its inputs are unchanged |
//! | `--out DIR` | output root (default `<workspace root>/out`, which is gitignored) |
//!
//! A figure whose inputs did not change since it was last made (the same figure, quick flag
//! and code: `inputs` in its meta.json, a fingerprint of every source file, manifest, lock file
//! and world file of the workspace) and whose files are all there is skipped, and says so;
//! `--force` recomputes it. A figure is written into a temporary folder `OUT/.<id>.partial-PID`
//! that replaces `OUT/<id>` only once the figure is complete, so an interrupted or failed run
//! leaves the previous figure whole (new CSVs never sit beside an old meta.json).
//!
//! Exit status: 0 on success, 1 if a figure failed (the others still run), 2 for a usage error
//! such as an unknown figure id. Progress goes to stderr.

mod figures;
mod output;
mod paper;
mod plot;
mod progress;

use figures::{Ctx, Figure, FIGURES};
use output::{FigureDir, GitInfo, Result};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

const USAGE: &str = "usage: cargo xtask reproduce [FIGURE ...] [--list] [--quick] [--force] [--out DIR]";

/// The parsed `reproduce` command line.
#[derive(Debug, Clone)]
struct Reproduce {
    figures: Vec<&'static Figure>,
    list: bool,
    quick: bool,
    force: bool,
    out: PathBuf,
}

/// Parses the arguments after `reproduce`; `Err` carries the one-line message for stderr.
fn parse_reproduce(args: &[String]) -> std::result::Result<Reproduce, String> {
    let mut figures: Vec<&'static Figure> = Vec::new();
    let mut list = false;
    let mut quick = false;
    let mut force = false;
    let mut out = None;
    let mut iter = args.iter();
    while let Some(arg) = iter.next() {
        match arg.as_str() {
            "--list" => list = true,
            "--quick" => quick = true,
            "--force" => force = true,
            "--out" => match iter.next() {
                Some(dir) => out = Some(PathBuf::from(dir)),
                None => return Err("--out needs a directory".to_string()),
            },
            _ if arg.starts_with("--out=") => out = Some(PathBuf::from(&arg["--out=".len()..])),
            _ if arg.starts_with('-') => return Err(format!("unknown option {arg:?}")),
            id => match figures::find(id) {
                Some(figure) => {
                    if !figures.iter().any(|f| f.id == figure.id) {
                        figures.push(figure);
                    }
                }
                None => {
                    let known: Vec<&str> = FIGURES.iter().map(|f| f.id).collect();
                    return Err(format!("unknown figure {id:?} (known: {})", known.join(", ")));
                }
            },
        }
    }
    if figures.is_empty() {
        figures = FIGURES.iter().collect();
    }
    let out = out.unwrap_or_else(|| output::workspace_root().join("out"));
    Ok(Reproduce { figures, list, quick, force, out })
}

/// The fingerprint of one figure's inputs: its id, the quick flag and the workspace's code.
fn figure_inputs(figure: &Figure, cmd: &Reproduce, code: &str) -> String {
    output::fnv_hex(format!("{}|quick={}|{code}", figure.id, cmd.quick).as_bytes())
}

/// Whether `dir` holds a complete figure made from `inputs`: its meta.json says so and every file
/// it lists is there.
fn unchanged(dir: &std::path::Path, inputs: &str) -> bool {
    let Ok(text) = std::fs::read_to_string(dir.join("meta.json")) else { return false };
    let Ok(meta) = serde_json::from_str::<serde_json::Value>(&text) else { return false };
    meta["inputs"].as_str() == Some(inputs)
        && meta["files"].as_array().is_some_and(|files| {
            files.iter().all(|f| f.as_str().is_some_and(|name| dir.join(name).is_file()))
        })
}

/// Runs one figure into a temporary folder, writes its `meta.json`, then puts the folder in
/// place of `OUT/<id>`; returns the run time in seconds, the folder and the number of its runs
/// that failed (`solver.step_report.failed_runs`, 0 for figures without runs).
fn run_figure(figure: &Figure, cmd: &Reproduce, git: &GitInfo, inputs: &str) -> Result<(f64, PathBuf, u64)> {
    let start = Instant::now();
    let target = cmd.out.join(figure.id);
    let partial = cmd.out.join(format!(".{}.partial-{}", figure.id, std::process::id()));
    let _ = std::fs::remove_dir_all(&partial);
    let ctx = Ctx { quick: cmd.quick, out: FigureDir::create(partial.clone())? };
    let result = (figure.run)(&ctx).and_then(|report| {
        let run_time_s = start.elapsed().as_secs_f64();
        let mut files = ctx.out.files();
        files.push("meta.json".to_string());
        let meta = serde_json::json!({
            "figure": figure.id,
            "description": figure.description,
            "quick": cmd.quick,
            "parameters": report.parameters,
            "solver": report.solver,
            "results": report.results,
            "comparison": report.comparison,
            "paper_constants": paper::constants_json(),
            "git": git,
            "inputs": inputs,
            "run_time_s": run_time_s,
            "files": files,
            "generated_unix_s": SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0),
            "xtask_version": env!("CARGO_PKG_VERSION"),
        });
        ctx.out.write_json("meta.json", &meta)?;
        Ok((run_time_s, meta["solver"]["step_report"]["failed_runs"].as_u64().unwrap_or(0)))
    });
    let (run_time_s, failed_runs) = match result {
        Ok(t) => t,
        Err(e) => {
            let _ = std::fs::remove_dir_all(&partial);
            return Err(e);
        }
    };
    output::replace_dir(&partial, &target)?;
    Ok((run_time_s, target, failed_runs))
}

fn reproduce(cmd: &Reproduce) -> ExitCode {
    if cmd.list {
        for figure in FIGURES {
            println!("{:<10} {}", figure.id, figure.description);
        }
        return ExitCode::SUCCESS;
    }
    let git = GitInfo::probe(&output::workspace_root());
    let code = output::code_fingerprint(&output::workspace_root());
    let start = Instant::now();
    let mut failed = Vec::new();
    for figure in &cmd.figures {
        let inputs = figure_inputs(figure, cmd, &code);
        if !cmd.force && unchanged(&cmd.out.join(figure.id), &inputs) {
            eprintln!(
                "[{}] unchanged (inputs {inputs}): skipped; --force recomputes it -> {}",
                figure.id,
                cmd.out.join(figure.id).display()
            );
            continue;
        }
        eprintln!("[{}] start{}: {}", figure.id, if cmd.quick { " (quick)" } else { "" }, figure.description);
        let figure_start = Instant::now();
        match run_figure(figure, cmd, &git, &inputs) {
            Ok((seconds, dir, failed_runs)) => {
                // A figure whose runs failed says so here, not only in its meta.json.
                let failures = match failed_runs {
                    0 => String::new(),
                    n => format!(", {n} run(s) FAILED (meta.json solver.step_report; a failed run is a bug)"),
                };
                eprintln!("[{}] done in {seconds:.2} s{failures} -> {}", figure.id, dir.display())
            }
            Err(err) => {
                eprintln!(
                    "[{}] FAILED after {:.2} s: {err}",
                    figure.id,
                    figure_start.elapsed().as_secs_f64()
                );
                failed.push(figure.id);
            }
        }
    }
    let total = start.elapsed().as_secs_f64();
    if failed.is_empty() {
        eprintln!("reproduced {} figure(s) in {total:.2} s", cmd.figures.len());
        ExitCode::SUCCESS
    } else {
        eprintln!("{} of {} figure(s) failed: {}", failed.len(), cmd.figures.len(), failed.join(", "));
        ExitCode::FAILURE
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("reproduce") => match parse_reproduce(&args[1..]) {
            Ok(cmd) => reproduce(&cmd),
            Err(message) => {
                eprintln!("error: {message}");
                ExitCode::from(2)
            }
        },
        Some("-h" | "--help" | "help") => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        Some(other) => {
            eprintln!("error: unknown task {other:?}; {USAGE}");
            ExitCode::from(2)
        }
        None => {
            eprintln!("{USAGE}");
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on failure
mod tests {
    use super::*;

    fn args(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn parses_figures_and_options() {
        let cmd = parse_reproduce(&args(&["figS", "--quick", "--out", "/tmp/x", "figS"])).unwrap();
        assert_eq!(cmd.figures.len(), 1);
        assert_eq!(cmd.figures[0].id, "figS");
        assert!(cmd.quick && !cmd.list);
        assert_eq!(cmd.out, PathBuf::from("/tmp/x"));
        let all = parse_reproduce(&args(&["--out=o"])).unwrap();
        assert_eq!(all.figures.len(), FIGURES.len());
        assert_eq!(all.out, PathBuf::from("o"));
        assert!(parse_reproduce(&[]).unwrap().out.ends_with("out"));
    }

    #[test]
    fn rejects_unknown_ids_and_options() {
        assert!(parse_reproduce(&args(&["fig9z"])).unwrap_err().contains("fig9z"));
        assert!(parse_reproduce(&args(&["--fast"])).is_err());
        assert!(parse_reproduce(&args(&["--out"])).is_err());
    }
}
