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
//!
//! # Shards: `reproduce --shard I/N` and `cargo xtask merge DIR... [--out OUT]`
//!
//! `--shard I/N` computes the I-th of N disjoint parts (I = 0…N−1) of every selected figure's
//! runs: a figure with runs (`sharded` in its registry entry) goes through its runs' stage
//! ([`figures::Ctx::runs`]) for the runs `j` with `j % N == I` only, and keeps their records in
//! `OUT/<id>/runs.postcard` beside a `shard.json`; a figure without runs (the analytic ones and
//! the movies) is computed whole by shard 0 alone. `OUT/shard.json` names the shard, the
//! selection, the quick flag and the code. Seeds are fixed by run index, never by shard.
//!
//! `merge` reads the N shard folders (any order), checks that they are the N parts of one
//! selection made by this same code, and writes into OUT (default `<workspace root>/out`) what a
//! whole run writes: every CSV, SVG and movie file byte for byte that of `reproduce` without
//! `--shard` (only meta.json differs: its times, and a `shards` entry with each shard's time).
//! docs/CLUSTER.md has the Slurm job-array script.

mod figures;
mod output;
mod paper;
mod plot;
mod progress;

use figures::{Ctx, Figure, Mode, ShardDone, FIGURES};
use output::{FigureDir, GitInfo, Result};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

const USAGE: &str = "usage: cargo xtask reproduce [FIGURE ...] [--list] [--quick] [--force] [--out DIR] [--shard I/N]\n       cargo xtask merge SHARD_DIR ... [--out DIR]";

/// The parsed `reproduce` command line.
#[derive(Debug, Clone)]
struct Reproduce {
    figures: Vec<&'static Figure>,
    list: bool,
    quick: bool,
    force: bool,
    out: PathBuf,
    /// `--shard I/N`: this shard and the number of shards.
    shard: Option<(usize, usize)>,
}

/// Parses `--shard`'s `I/N` (`bucklebot_scenario::Shard`, as `bucklebot simulate --shard`).
fn parse_shard(text: &str) -> std::result::Result<(usize, usize), String> {
    bucklebot_scenario::Shard::parse(text).map(|s| (s.index, s.count)).map_err(|e| format!("--shard: {e}"))
}

/// Parses the arguments after `reproduce`; `Err` carries the one-line message for stderr.
fn parse_reproduce(args: &[String]) -> std::result::Result<Reproduce, String> {
    let mut figures: Vec<&'static Figure> = Vec::new();
    let mut list = false;
    let mut quick = false;
    let mut force = false;
    let mut out = None;
    let mut shard = None;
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
            "--shard" => match iter.next() {
                Some(text) => shard = Some(parse_shard(text)?),
                None => return Err("--shard needs I/N (e.g. 0/4)".to_string()),
            },
            _ if arg.starts_with("--shard=") => shard = Some(parse_shard(&arg["--shard=".len()..])?),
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
    Ok(Reproduce { figures, list, quick, force, out, shard })
}

/// The fingerprint of one figure's inputs: its id, the quick flag and the workspace's code.
fn figure_inputs(figure: &Figure, quick: bool, code: &str) -> String {
    output::fnv_hex(format!("{}|quick={quick}|{code}", figure.id).as_bytes())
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

/// Whether `dir` holds shard `shard` of a figure made from `inputs`, complete.
fn shard_unchanged(dir: &std::path::Path, inputs: &str, shard: (usize, usize)) -> bool {
    let Ok(text) = std::fs::read_to_string(dir.join("shard.json")) else { return false };
    let Ok(meta) = serde_json::from_str::<serde_json::Value>(&text) else { return false };
    meta["inputs"].as_str() == Some(inputs)
        && meta["shard"] == serde_json::json!([shard.0, shard.1])
        && dir.join(figures::RUNS_FILE).is_file()
}

/// How one figure's run ended.
#[derive(Debug)]
enum Finished {
    /// The whole figure (or its merge): run time, folder, runs that failed
    /// (`solver.step_report.failed_runs`, 0 for figures without runs).
    Figure { run_time_s: f64, dir: PathBuf, failed_runs: u64 },
    /// One shard's records: run time, folder, records written, tasks of the whole stage.
    Shard { run_time_s: f64, dir: PathBuf, records: usize, tasks: usize },
}

impl Finished {
    /// The `done` line of the figure `id`.
    fn report(&self, id: &str) -> String {
        match self {
            Finished::Figure { run_time_s, dir, failed_runs } => {
                // A figure whose runs failed says so here, not only in its meta.json.
                let failures = match failed_runs {
                    0 => String::new(),
                    n => format!(", {n} run(s) FAILED (meta.json solver.step_report; a failed run is a bug)"),
                };
                format!("[{id}] done in {run_time_s:.2} s{failures} -> {}", dir.display())
            }
            Finished::Shard { run_time_s, dir, records, tasks } => {
                format!(
                    "[{id}] shard done in {run_time_s:.2} s: {records} of {tasks} runs -> {}",
                    dir.display()
                )
            }
        }
    }
}

/// What one figure's run needs besides the figure.
struct Job<'a> {
    quick: bool,
    /// The output root: the figure goes to `OUT/<id>`.
    out: &'a std::path::Path,
    git: &'a GitInfo,
    inputs: &'a str,
}

/// Runs one figure into a temporary folder, writes its `meta.json` (or, for a shard, its
/// `shard.json`), then puts the folder in place of `OUT/<id>`. `merged_from` is added to the
/// meta.json of a merge (the shards' times).
fn run_figure(
    figure: &Figure,
    job: &Job,
    mode: Mode,
    merged_from: Option<serde_json::Value>,
) -> Result<Finished> {
    let start = Instant::now();
    let target = job.out.join(figure.id);
    let partial = job.out.join(format!(".{}.partial-{}", figure.id, std::process::id()));
    let _ = std::fs::remove_dir_all(&partial);
    let shard = match mode {
        Mode::Shard { index, count } => Some((index, count)),
        _ => None,
    };
    let ctx = Ctx::new(job.quick, FigureDir::create(partial.clone())?, mode);
    let outcome = (figure.run)(&ctx);
    let result = match (outcome, shard) {
        (Ok(_), Some(_)) => {
            Err(format!("{} is registered as sharded but has no sharded stage", figure.id).into())
        }
        (Err(e), Some((index, count))) => match e.downcast::<ShardDone>() {
            Ok(done) => {
                let run_time_s = start.elapsed().as_secs_f64();
                let mut files = ctx.out.files();
                files.push("shard.json".to_string());
                let meta = serde_json::json!({
                    "figure": figure.id,
                    "quick": job.quick,
                    "shard": [index, count],
                    "tasks": done.tasks,
                    "records": done.records,
                    "git": job.git,
                    "inputs": job.inputs,
                    "run_time_s": run_time_s,
                    "files": files,
                    "generated_unix_s": SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0),
                });
                ctx.out.write_json("shard.json", &meta).map(|()| Finished::Shard {
                    run_time_s,
                    dir: target.clone(),
                    records: done.records,
                    tasks: done.tasks,
                })
            }
            Err(e) => Err(e),
        },
        (Err(e), None) => Err(e),
        (Ok(report), None) => {
            if ctx.stages() != usize::from(figure.sharded) {
                Err(format!(
                    "{} is registered with sharded = {} but went through {} sharded stage(s)",
                    figure.id,
                    figure.sharded,
                    ctx.stages()
                )
                .into())
            } else {
                let run_time_s = start.elapsed().as_secs_f64();
                let mut files = ctx.out.files();
                files.push("meta.json".to_string());
                let mut meta = serde_json::json!({
                    "figure": figure.id,
                    "description": figure.description,
                    "quick": job.quick,
                    "parameters": report.parameters,
                    "solver": report.solver,
                    "results": report.results,
                    "comparison": report.comparison,
                    "paper_constants": paper::constants_json(),
                    "git": job.git,
                    "inputs": job.inputs,
                    "run_time_s": run_time_s,
                    "files": files,
                    "generated_unix_s": SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0),
                    "xtask_version": env!("CARGO_PKG_VERSION"),
                });
                if let Some(shards) = merged_from {
                    meta["shards"] = shards;
                    meta["timing"] = serde_json::json!("merged from shards: the times in `results` are this merge's (the sharded runs' records were read, not computed); each shard's own run time is in `shards`");
                }
                let failed_runs = meta["solver"]["step_report"]["failed_runs"].as_u64().unwrap_or(0);
                ctx.out.write_json("meta.json", &meta).map(|()| Finished::Figure {
                    run_time_s,
                    dir: target.clone(),
                    failed_runs,
                })
            }
        }
    };
    match result {
        Ok(finished) => {
            output::replace_dir(&partial, &target)?;
            Ok(finished)
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&partial);
            Err(e)
        }
    }
}

/// Prints the summary line; the exit status for `failed` figures out of `total`.
fn summary(failed: &[&str], total: usize, seconds: f64, what: &str) -> ExitCode {
    if failed.is_empty() {
        eprintln!("{what} {total} figure(s) in {seconds:.2} s");
        ExitCode::SUCCESS
    } else {
        eprintln!("{} of {total} figure(s) failed: {}", failed.len(), failed.join(", "));
        ExitCode::FAILURE
    }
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
    if let Some((index, count)) = cmd.shard {
        let ids: Vec<&str> = cmd.figures.iter().map(|f| f.id).collect();
        let top = serde_json::json!({
            "shard": [index, count], "quick": cmd.quick, "figures": ids, "code": code, "git": git,
        });
        let written = std::fs::create_dir_all(&cmd.out).map_err(|e| e.to_string()).and_then(|()| {
            let bytes = serde_json::to_vec_pretty(&top).map_err(|e| e.to_string())?;
            output::write_atomic(&cmd.out.join("shard.json"), &bytes).map_err(|e| e.to_string())
        });
        if let Err(e) = written {
            eprintln!("error: cannot write {}: {e}", cmd.out.join("shard.json").display());
            return ExitCode::FAILURE;
        }
    }
    let mut failed = Vec::new();
    for figure in &cmd.figures {
        let inputs = figure_inputs(figure, cmd.quick, &code);
        let dir = cmd.out.join(figure.id);
        let mode = match cmd.shard {
            Some((index, count)) if figure.sharded => {
                if !cmd.force && shard_unchanged(&dir, &inputs, (index, count)) {
                    eprintln!(
                        "[{}] shard {index}/{count} unchanged (inputs {inputs}): skipped; --force recomputes it -> {}",
                        figure.id,
                        dir.display()
                    );
                    continue;
                }
                Mode::Shard { index, count }
            }
            Some((index, _)) if index != 0 => {
                eprintln!("[{}] has no runs to share: computed whole by shard 0", figure.id);
                continue;
            }
            _ => {
                if !cmd.force && unchanged(&dir, &inputs) {
                    eprintln!(
                        "[{}] unchanged (inputs {inputs}): skipped; --force recomputes it -> {}",
                        figure.id,
                        dir.display()
                    );
                    continue;
                }
                Mode::Whole
            }
        };
        eprintln!("[{}] start{}: {}", figure.id, if cmd.quick { " (quick)" } else { "" }, figure.description);
        let figure_start = Instant::now();
        let job = Job { quick: cmd.quick, out: &cmd.out, git: &git, inputs: &inputs };
        match run_figure(figure, &job, mode, None) {
            Ok(finished) => eprintln!("{}", finished.report(figure.id)),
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
    let what = if cmd.shard.is_some() { "made this shard of" } else { "reproduced" };
    summary(&failed, cmd.figures.len(), start.elapsed().as_secs_f64(), what)
}

/// The parsed `merge` command line.
#[derive(Debug, Clone)]
struct Merge {
    shards: Vec<PathBuf>,
    out: PathBuf,
}

/// Parses the arguments after `merge`.
fn parse_merge(args: &[String]) -> std::result::Result<Merge, String> {
    let mut shards = Vec::new();
    let mut out = None;
    let mut iter = args.iter();
    while let Some(arg) = iter.next() {
        match arg.as_str() {
            "--out" => match iter.next() {
                Some(dir) => out = Some(PathBuf::from(dir)),
                None => return Err("--out needs a directory".to_string()),
            },
            _ if arg.starts_with("--out=") => out = Some(PathBuf::from(&arg["--out=".len()..])),
            _ if arg.starts_with('-') => return Err(format!("unknown option {arg:?}")),
            dir => shards.push(PathBuf::from(dir)),
        }
    }
    if shards.is_empty() {
        return Err("merge needs the shards' output folders".to_string());
    }
    let out = out.unwrap_or_else(|| output::workspace_root().join("out"));
    Ok(Merge { shards, out })
}

/// A shard folder's `shard.json` (the top-level one written by `reproduce --shard`).
#[derive(Debug, serde::Deserialize)]
struct ShardTop {
    shard: (usize, usize),
    quick: bool,
    figures: Vec<String>,
    code: String,
}

/// Reads and checks the shard folders: the N parts of one selection, made by this code. Returns
/// the folders ordered by shard index, the quick flag and the figures.
fn read_shards(cmd: &Merge, code: &str) -> Result<(Vec<PathBuf>, bool, Vec<&'static Figure>)> {
    let mut tops = Vec::new();
    for dir in &cmd.shards {
        let path = dir.join("shard.json");
        let text = std::fs::read_to_string(&path).map_err(|e| {
            format!("{}: {e} (is {} the output of `reproduce --shard I/N`?)", path.display(), dir.display())
        })?;
        let top: ShardTop = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        tops.push((top, dir.clone()));
    }
    tops.sort_by_key(|(top, _)| top.shard.0);
    let first = &tops[0].0;
    let count = first.shard.1;
    for (top, dir) in &tops {
        if top.shard.1 != count || top.quick != first.quick || top.figures != first.figures {
            return Err(format!(
                "{} is shard {}/{} of {:?} (quick {}), {} shard {}/{} of {:?} (quick {}): not one sharded run",
                dir.display(),
                top.shard.0,
                top.shard.1,
                top.figures,
                top.quick,
                tops[0].1.display(),
                first.shard.0,
                first.shard.1,
                first.figures,
                first.quick
            )
            .into());
        }
        if top.code != code {
            return Err(format!(
                "{} was made by other code (fingerprint {}, this checkout {code}): merge with the code that made the shards",
                dir.display(),
                top.code
            )
            .into());
        }
    }
    let indices: Vec<usize> = tops.iter().map(|(t, _)| t.shard.0).collect();
    if indices != (0..count).collect::<Vec<_>>() {
        return Err(format!("shards {indices:?} given: a merge needs each of 0..{count} exactly once").into());
    }
    let figures = first
        .figures
        .iter()
        .map(|id| figures::find(id).ok_or_else(|| format!("the shards name an unknown figure {id:?}").into()))
        .collect::<Result<Vec<_>>>()?;
    let quick = first.quick;
    Ok((tops.into_iter().map(|(_, d)| d).collect(), quick, figures))
}

/// Merges one figure from the shard folders `dirs` (ordered by index) into `job.out`.
fn merge_figure(figure: &Figure, dirs: &[PathBuf], job: &Job) -> Result<Finished> {
    if !figure.sharded {
        // Computed whole by shard 0: copied.
        let source = dirs[0].join(figure.id);
        if !unchanged(&source, job.inputs) {
            return Err(
                format!("{} holds no complete {} made by this code", dirs[0].display(), figure.id).into()
            );
        }
        let start = Instant::now();
        let partial = job.out.join(format!(".{}.partial-{}", figure.id, std::process::id()));
        let _ = std::fs::remove_dir_all(&partial);
        let target = job.out.join(figure.id);
        output::copy_dir(&source, &partial)
            .and_then(|()| output::replace_dir(&partial, &target))
            .inspect_err(|_| {
                let _ = std::fs::remove_dir_all(&partial);
            })?;
        return Ok(Finished::Figure {
            run_time_s: start.elapsed().as_secs_f64(),
            dir: target,
            failed_runs: 0,
        });
    }
    let mut records = Vec::new();
    let mut shards = Vec::new();
    for (index, dir) in dirs.iter().enumerate() {
        let dir = dir.join(figure.id);
        if !shard_unchanged(&dir, job.inputs, (index, dirs.len())) {
            return Err(format!(
                "{} is not shard {index}/{} of {} made by this code",
                dir.display(),
                dirs.len(),
                figure.id
            )
            .into());
        }
        let path = dir.join(figures::RUNS_FILE);
        records.push(std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?);
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("shard.json"))?)?;
        shards.push(serde_json::json!({
            "shard": meta["shard"], "run_time_s": meta["run_time_s"], "records": meta["records"], "git": meta["git"],
        }));
    }
    run_figure(figure, job, Mode::Merge(records), Some(serde_json::Value::Array(shards)))
}

fn merge(cmd: &Merge) -> ExitCode {
    let root = output::workspace_root();
    let code = output::code_fingerprint(&root);
    let (dirs, quick, figures) = match read_shards(cmd, &code) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    if let Err(e) = std::fs::create_dir_all(&cmd.out) {
        eprintln!("error: cannot create {}: {e}", cmd.out.display());
        return ExitCode::FAILURE;
    }
    let git = GitInfo::probe(&root);
    let start = Instant::now();
    let mut failed = Vec::new();
    for figure in &figures {
        let inputs = figure_inputs(figure, quick, &code);
        let job = Job { quick, out: &cmd.out, git: &git, inputs: &inputs };
        match merge_figure(figure, &dirs, &job) {
            Ok(finished) => eprintln!("{}", finished.report(figure.id)),
            Err(err) => {
                eprintln!("[{}] merge FAILED: {err}", figure.id);
                failed.push(figure.id);
            }
        }
    }
    summary(
        &failed,
        figures.len(),
        start.elapsed().as_secs_f64(),
        &format!("merged {} shards of", dirs.len()),
    )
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
        Some("merge") => match parse_merge(&args[1..]) {
            Ok(cmd) => merge(&cmd),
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
