//! `bucklebot simulate`: every shipped scenario runs and writes consistent files; bad scenario
//! files are one-line errors with status 2; runs are reproducible (same seed, any number of
//! threads); an interrupted run leaves readable files.

use crate::common::{
    assert_usage_error, bucklebot, column, count, exe, field, parse_json, read, read_csv, scenarios_dir,
    scratch,
};
use bucklebot_elastica::{solve_steady, SteadyConfig, SteadyProblem};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const SHIPPED: [&str; 6] = [
    "bucklebot-release.toml",
    "bucklebot-noisy.toml",
    "tail.toml",
    "single-microbot.toml",
    "chain3.toml",
    "bucklebot-discs.toml",
];

fn scenario(name: &str) -> String {
    scenarios_dir().join(name).display().to_string()
}

/// Runs `simulate` with `extra` arguments into `out`, expecting success; returns summary.json.
fn simulate(file: &str, out: &Path, extra: &[&str]) -> Value {
    let out_arg = out.display().to_string();
    let mut args = vec!["simulate", file, "--out", &out_arg, "--quiet"];
    args.extend_from_slice(extra);
    let output = bucklebot(&args);
    assert!(
        output.status.success(),
        "{args:?}: status {:?}, stderr {}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(output.stderr.is_empty(), "--quiet: {}", String::from_utf8_lossy(&output.stderr));
    parse_json(&read(&out.join("summary.json")))
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .map(|a| a.iter().filter_map(|x| x.as_str().map(str::to_string)).collect())
        .unwrap_or_default()
}

/// Checks the files of one finished scenario against its summary; returns each run's
/// trajectory (header, rows).
fn check_outputs(out: &Path, summary: &Value) -> Vec<(Vec<String>, Vec<Vec<f64>>)> {
    assert_eq!(summary["status"].as_str(), Some("finished"), "{summary}");
    assert_eq!(summary["interrupted"].as_bool(), Some(false));
    let physical = summary["units"].as_str() == Some("physical");
    let (tu, lu) = if physical { ("s", "mm") } else { ("To", "ell") };
    if physical {
        assert!(field(summary, "t_overdamped_s") > 0.0 && summary["groups"]["force"].as_f64().is_some());
    }
    let (duration, every) = (field(summary, "duration"), field(summary, "sample_interval"));
    let bodies = count(summary, "bodies");
    let beams = count(summary, "beams");
    let reports = summary["run_reports"].as_array().cloned().unwrap_or_default();
    assert_eq!(reports.len(), count(summary, "runs"));
    let mut trajectories = Vec::new();
    for r in &reports {
        assert_eq!(r["status"].as_str(), Some("finished"));
        assert!(field(r, "steps") >= 1.0);
        let path = out.join(r["trajectory"].as_str().unwrap_or("?"));
        let (header, rows) = read_csv(&path, false);
        assert_eq!(header[0], format!("time_{tu}"));
        for i in 0..bodies {
            for name in [format!("x{i}_{lu}"), format!("y{i}_{lu}"), format!("angle{i}_rad")] {
                assert!(header.contains(&name), "{name} in {header:?}");
            }
        }
        assert!(
            header.contains(&format!("com_x_{lu}")) && header.last().map(String::as_str) == Some("v_over_vf")
        );
        assert_eq!(rows.len(), count(r, "rows"));
        assert_eq!(rows.len(), (duration / every).round() as usize + 1, "{}", path.display());
        let time = column(&header, &rows, &header[0]);
        assert!(time[0].abs() <= 0.0 && (time[time.len() - 1] - duration).abs() <= 1e-12 * duration);
        for w in time.windows(2) {
            assert!((w[1] - w[0] - every).abs() < 1e-9 * every, "{}: {w:?}", path.display());
        }
        // Center of mass is the mean of the bodies.
        let com: Vec<f64> = column(&header, &rows, &format!("com_x_{lu}"));
        for (k, c) in com.iter().enumerate() {
            let mean =
                (0..bodies).map(|i| column(&header, &rows[k..=k], &format!("x{i}_{lu}"))[0]).sum::<f64>()
                    / bodies as f64;
            assert!((c - mean).abs() <= 1e-9 * (1.0 + mean.abs()));
        }
        let frame_times: Vec<f64> = summary["frame_times"]
            .as_array()
            .map(|a| a.iter().filter_map(Value::as_f64).collect())
            .unwrap_or_default();
        match r["frames_file"].as_str() {
            Some(name) => {
                let (fh, frows) = read_csv(&out.join(name), false);
                let expect: Vec<String> = ["frame", &format!("time_{tu}"), "beam", &format!("s_{lu}")]
                    .iter()
                    .map(|s| s.to_string())
                    .chain([format!("x_{lu}"), format!("y_{lu}"), "theta_rad".into()])
                    .collect();
                assert_eq!(fh, expect);
                assert_eq!(frows.len(), frame_times.len() * beams * 41);
                assert_eq!(count(r, "frames"), frame_times.len());
                for row in &frows {
                    assert!((row[1] - frame_times[row[0] as usize]).abs() <= 1e-12 * (1.0 + row[1]));
                }
                // Beam points are a unit (ℓ) apart in arc length end to end.
                let ell = if physical { field(&summary["groups"], "beam_length_m") * 1e3 } else { 1.0 };
                assert!((frows[40][3] - ell).abs() < 1e-9 * ell);
            }
            None => assert!(frame_times.is_empty() || beams == 0),
        }
        trajectories.push((header, rows));
    }
    trajectories
}

#[test]
fn every_shipped_scenario_runs_and_writes_consistent_files() {
    let docs = read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/SCENARIOS.md"));
    for name in SHIPPED {
        assert!(docs.contains(name), "docs/SCENARIOS.md documents {name}");
        let out = scratch(&format!("shipped-{name}"));
        let summary = simulate(&scenario(name), &out, &[]);
        let runs = check_outputs(&out, &summary);
        let (header, rows) = &runs[0];
        let last = &rows[rows.len() - 1];
        let col = |n: &str| column(header, rows, n);
        match name {
            "bucklebot-release.toml" => {
                let g = &summary["groups"];
                let steady = solve_steady(
                    &SteadyProblem::new(field(g, "force"), field(g, "lambda")),
                    &SteadyConfig::default(),
                );
                let steady = match steady {
                    Ok(s) => s,
                    Err(e) => panic!("{e}"),
                };
                let psi = col("psi_rad");
                assert!(
                    (psi[psi.len() - 1] - steady.psi).abs() < 1e-4,
                    "{} vs {}",
                    psi[psi.len() - 1],
                    steady.psi
                );
                let v = col("v_over_vf");
                assert!((v[v.len() - 1] - steady.v_over_vf).abs() < 1e-4);
                // Travelled ≈ V t along +y in mm (V_f = 154 mm/s).
                assert!(last[col_index(header, "com_y_mm")] > 300.0);
            }
            "bucklebot-noisy.toml" => {
                assert_eq!(runs.len(), 4);
                for k in 1..4 {
                    assert_ne!(runs[0].1, runs[k].1, "runs 0 and {k} draw from different streams");
                }
            }
            "single-microbot.toml" => {
                // A free overdamped microbot always moves at exactly V_f.
                assert!(col("v_over_vf")[1..].iter().all(|v| (v - 1.0).abs() < 1e-9));
                assert!(!header.iter().any(|h| h.starts_with("psi")));
            }
            "tail.toml" => {
                assert!((col("angle0_rad")[0] - std::f64::consts::FRAC_PI_3).abs() < 1e-15);
                assert!(col("angle0_rad").iter().any(|a| *a > std::f64::consts::PI), "the tip swings past π");
            }
            "bucklebot-discs.toml" => {
                // Disc centres at every frame, all inside the 600 mm room, and the bucklebot too.
                let text = read(&out.join("discs.csv"));
                let rows: Vec<Vec<f64>> = text
                    .lines()
                    .skip(1)
                    .map(|l| l.split(',').map(|v| v.parse().unwrap_or(f64::NAN)).collect())
                    .collect();
                assert_eq!(rows.len(), 50 * 6, "50 discs at 6 frames");
                for r in &rows {
                    assert!(
                        r[3] > 12.5 - 1.0 && r[3] < 600.0 - 12.5 + 1.0 && r[4] > 11.5 && r[4] < 588.5,
                        "{r:?}"
                    );
                }
                for name in ["x0_mm", "y0_mm", "x1_mm", "y1_mm"] {
                    assert!(col(name).iter().all(|v| *v > 0.0 && *v < 600.0), "{name} inside the room");
                }
                assert!(summary["run_reports"][0]["contact_rejections"].is_u64());
            }
            "chain3.toml" => {
                let (a, b) = (col("psi0_rad"), col("psi1_rad"));
                assert!((a[a.len() - 1] - b[b.len() - 1]).abs() < 1e-6, "symmetric chain");
                assert!(col("v_over_vf")[rows.len() - 1] > 0.9, "the chain translates");
            }
            _ => {}
        }
        let _ = std::fs::remove_dir_all(&out);
    }
}

fn col_index(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap_or(usize::MAX)
}

fn write_scenario(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    if let Err(e) = std::fs::write(&path, text) {
        panic!("{e}");
    }
    path.display().to_string()
}

/// The shipped worlds, from this crate's folder.
const WORLDS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../worlds");

const GOOD: &str =
    "[system]\nkind = \"bucklebot\"\n\n[dimensionless]\nforce = 40\nlambda = 0.3\n\n[run]\nduration = 0.05\n";

#[test]
fn bad_scenario_files_are_one_line_with_status_2_and_write_nothing() {
    let dir = scratch("bad");
    let out = dir.join("out");
    let out_arg = out.display().to_string();
    let cases: &[(&str, &str)] = &[
        (&GOOD.replace("lambda = 0.3", "lambda = 0.3\nlamda = 1"), "unknown field `lamda`"),
        (&GOOD.replace("lambda = 0.3", "lambda = 0.3\nlamda = 1"), "line 7, in [dimensionless]"),
        (&format!("{GOOD}[outpt]\nfoo = 1\n"), "unknown field `outpt`"),
        (&format!("{GOOD}[output]\nframe_time = [0.0]\n"), "frame_time"),
        (&GOOD.replace("force = 40\n", ""), "missing field `force`"),
        (&GOOD.replace("[run]\nduration = 0.05\n", ""), "missing table [run]"),
        (&GOOD.replace("duration = 0.05", "dt = 0.001"), "missing field `duration`"),
        (&GOOD.replace("[dimensionless]", "[physical]"), "unknown field `force`"),
        (&format!("{GOOD}[physical]\nbeam_thickness_mm = 0.1\nbeam_length_mm = 100\n"), "not both"),
        (&GOOD.replace("\"bucklebot\"", "\"triangle\""), "unknown variant `triangle`"),
        (&GOOD.replace("\"bucklebot\"", "\"chain\""), "n (number of microbots) is required"),
        (&GOOD.replace("duration = 0.05", "duration = 0"), "duration must be finite and > 0"),
        (&GOOD.replace("duration = 0.05", "duration = 0.05\nruns = 2"), "needs noise = true"),
        (&GOOD.replace("force = 40", "force = \"forty\""), "invalid type"),
        (&format!("{GOOD}[initial]\nalpha = 1.0\n"), "alpha does not apply"),
        (&format!("{GOOD}[output]\nframe_times = [1.0]\n"), "after the end of the run"),
        (&format!("{GOOD}[output]\ntrajectory = \"../x.csv\"\n"), "plain file name"),
        ("[system\nkind = 1", "line 1"),
        (&format!("{GOOD}[world]\nfile = \"missing-world.toml\"\n"), "[world] file"),
        (
            &format!("{GOOD}[world]\nfile = \"{}\"\n", WORLDS.to_owned() + "/room.toml"),
            "needs a world with unit = \"beam_length\"",
        ),
        (&format!("{GOOD}[world]\nfile = \"w.toml\"\ncentre = [0.0, 0.0]\n"), "unknown field `centre`"),
        (
            &format!("{GOOD}[world]\nfile = \"wall.toml\"\ncenter = [0.0, 0.0]\n"),
            "microbot 0 overlaps wall 0",
        ),
        // Only the beam inside an obstacle: a short wall across its middle, a disc on it.
        (&format!("{GOOD}[world]\nfile = \"across.toml\"\ncenter = [0.0, 0.0]\n"), "overlaps wall 0"),
        (&format!("{GOOD}[world]\nfile = \"across.toml\"\ncenter = [0.0, 0.0]\n"), "beam 0 at s = 0.5"),
        (&format!("{GOOD}[world]\nfile = \"on_disc.toml\"\ncenter = [0.0, 0.0]\n"), "overlaps disc 0"),
        (&format!("{GOOD}[world]\nfile = \"on_disc.toml\"\ncenter = [0.0, 0.0]\n"), "beam 0 at s ="),
    ];
    write_scenario(
        &dir,
        "wall.toml",
        "unit = \"beam_length\"\n[[segment]]\na = [-5.0, 0.0]\nb = [5.0, 0.0]\n",
    );
    write_scenario(
        &dir,
        "across.toml",
        "unit = \"beam_length\"\n[[segment]]\na = [0.0, -0.04]\nb = [0.0, 0.04]\n",
    );
    write_scenario(
        &dir,
        "on_disc.toml",
        "unit = \"beam_length\"\n[[disc]]\ncenter = [0.0, 0.0]\nradius = 0.02\n",
    );
    for (k, (text, expect)) in cases.iter().enumerate() {
        let file = write_scenario(&dir, &format!("bad{k}.toml"), text);
        let output = bucklebot(&["simulate", &file, "--out", &out_arg]);
        assert_usage_error(&output, &format!("case {k}"), expect);
        assert!(!out.exists(), "case {k}: no output directory for a bad file");
    }
    let output = bucklebot(&["simulate", &dir.join("missing.toml").display().to_string()]);
    assert_usage_error(&output, "missing file", "cannot read");
    let file = write_scenario(&dir, "good.toml", GOOD);
    let output = bucklebot(&["simulate", &file, "--out", &out_arg, "--duration", "-1"]);
    assert_usage_error(&output, "--duration -1", "--duration must be");
    let _ = std::fs::remove_dir_all(&dir);
}

fn files_of(out: &Path, summary: &Value) -> Vec<(String, Vec<u8>)> {
    let mut names: Vec<String> = Vec::new();
    for r in summary["run_reports"].as_array().cloned().unwrap_or_default() {
        names.extend(strings(&Value::Array(vec![r["trajectory"].clone(), r["frames_file"].clone()])));
    }
    names
        .into_iter()
        .map(|n| {
            let bytes = std::fs::read(out.join(&n)).unwrap_or_default();
            assert!(!bytes.is_empty(), "{n}");
            (n, bytes)
        })
        .collect()
}

fn run_with_threads(file: &str, out: &Path, threads: &str, extra: &[&str]) -> Value {
    let out_arg = out.display().to_string();
    let mut args = vec!["simulate", file, "--out", &out_arg, "--quiet"];
    args.extend_from_slice(extra);
    let output = Command::new(exe()).args(&args).env("RAYON_NUM_THREADS", threads).output();
    match output {
        Ok(o) if o.status.success() => parse_json(&read(&out.join("summary.json"))),
        Ok(o) => panic!("{args:?}: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn noisy_runs_are_reproducible_whatever_the_threads() {
    let file = scenario("bucklebot-noisy.toml");
    let (a, b, c) = (scratch("threads-1"), scratch("threads-2"), scratch("seed-5"));
    // Seed 3 meets folds of the beam early: some noisy steps fail and are redone as half steps,
    // which must be just as reproducible.
    let sa = run_with_threads(&file, &a, "1", &["--duration", "1", "--seed", "3"]);
    let sb = run_with_threads(&file, &b, "2", &["--duration", "1", "--seed", "3"]);
    let retried: usize =
        sa["run_reports"].as_array().map(|r| r.iter().map(|r| count(r, "retried_steps")).sum()).unwrap_or(0);
    assert!(retried > 0, "the test covers retried steps");
    assert_eq!(count(&sa, "threads"), 1);
    assert_eq!(count(&sb, "threads"), 2);
    let (fa, fb) = (files_of(&a, &sa), files_of(&b, &sb));
    assert_eq!(fa.len(), 8, "4 trajectories and 4 frame files");
    for ((na, ba), (nb, bb)) in fa.iter().zip(&fb) {
        assert_eq!(na, nb);
        assert!(ba == bb, "{na} differs between 1 and 2 threads");
    }
    // Another seed, other trajectories.
    let sc = run_with_threads(&file, &c, "2", &["--duration", "1", "--seed", "5"]);
    assert_eq!(count(&sc, "seed"), 5);
    let fc = files_of(&c, &sc);
    assert!(fa[0].1 != fc[0].1, "seed 5 differs from seed 3");
    for d in [a, b, c] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// `settled = true` starts on the steady arch (ψ and the speed of the elastica's steady state at
/// t = 0, travelling along +y from the origin) instead of a release from a straight beam.
#[test]
fn a_settled_start_is_the_steady_arch_travelling_along_y() {
    let dir = scratch("settled");
    let file = write_scenario(&dir, "settled.toml", &format!("{GOOD}\n[initial]\nsettled = true\n"));
    let out = dir.join("out");
    let summary = simulate(&file, &out, &[]);
    let (header, rows) = &check_outputs(&out, &summary)[0];
    let col = |n: &str| column(header, rows, n)[0];
    let steady = match solve_steady(&SteadyProblem::new(40.0, 0.3), &SteadyConfig::default()) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    assert!((col("psi_rad") - steady.psi).abs() < 1e-3, "ψ(0) = {} vs steady {}", col("psi_rad"), steady.psi);
    assert!(
        (col("v_over_vf") - steady.v_over_vf).abs() < 1e-3,
        "v(0) = {} vs {}",
        col("v_over_vf"),
        steady.v_over_vf
    );
    let (x0, x1) = (col("x0_ell"), col("x1_ell"));
    assert!(col("com_x_ell").abs() < 1e-9 && col("com_y_ell").abs() < 1e-9, "centred at the origin");
    assert!(
        (x1 - x0).abs() < 1.0 && (col("y1_ell") - col("y0_ell")).abs() < 1e-9,
        "arch across x, moving along y"
    );
    // A tilt and settled together are refused.
    let both = write_scenario(&dir, "both.toml", &format!("{GOOD}\n[initial]\nsettled = true\ntilt = 0.1\n"));
    let both_out = dir.join("both").display().to_string();
    assert_usage_error(
        &bucklebot(&["simulate", &both, "--out", &both_out]),
        "tilt and settled",
        "either tilt",
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn same_seed_gives_the_same_trajectory_file() {
    let file = scenario("single-microbot.toml");
    let (a, b) = (scratch("same-seed-a"), scratch("same-seed-b"));
    simulate(&file, &a, &["--duration", "5"]);
    simulate(&file, &b, &["--duration", "5"]);
    let (ta, tb) = (read(&a.join("trajectory.csv")), read(&b.join("trajectory.csv")));
    assert!(ta.lines().count() == 102 && ta == tb, "identical files for seed 7");
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A long noisy run (fixed steps, ~10⁶ of them) to interrupt.
const LONG: &str =
    "[system]\nkind = \"bucklebot\"\n[dimensionless]\nforce = 40\nlambda = 0.3\nrot_diffusion = 1\n\
[run]\nduration = 1000\ndt = 5e-4\nnoise = true\n[output]\nsample_interval = 5e-3\nframe_interval = 1\n";

/// Starts the long run, waits until its trajectory has data rows and ~0.5 s more, then sends
/// `signal` (via kill(1)); returns the exit status and stderr.
fn interrupt(dir: &Path, signals: &[&str], extra: &[&str]) -> (Option<i32>, String, PathBuf) {
    interrupt_text(dir, LONG, "trajectory.csv", signals, extra)
}

/// [`interrupt`] for the scenario `text`, watching the file `watch`; the signals are sent one
/// after the other, as `timeout` sends two SIGTERMs.
fn interrupt_text(
    dir: &Path,
    text: &str,
    watch: &str,
    signals: &[&str],
    extra: &[&str],
) -> (Option<i32>, String, PathBuf) {
    let file = write_scenario(dir, "long.toml", text);
    let out = dir.join("out");
    let mut child = match Command::new(exe())
        .args(["simulate", &file, "--out", &out.display().to_string()])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
    {
        Ok(c) => c,
        Err(e) => panic!("{e}"),
    };
    let started = Instant::now();
    let traj = out.join(watch);
    while std::fs::read_to_string(&traj).map(|t| t.lines().count()).unwrap_or(0) < 3 {
        assert!(started.elapsed() < Duration::from_secs(30), "no rows after 30 s");
        if let Ok(Some(status)) = child.try_wait() {
            let mut stderr = String::new();
            if let Some(mut e) = child.stderr.take() {
                let _ = std::io::Read::read_to_string(&mut e, &mut stderr);
            }
            panic!("the long run ended early ({status}): {stderr}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(700));
    let pid = child.id().to_string();
    for signal in signals {
        let killed = Command::new("kill").args([*signal, pid.as_str()]).status();
        assert!(killed.is_ok_and(|s| s.success()), "kill {signal} {pid}");
    }
    let output = match child.wait_with_output() {
        Ok(o) => o,
        Err(e) => panic!("{e}"),
    };
    assert!(started.elapsed() < Duration::from_secs(60), "the run stopped");
    (output.status.code(), String::from_utf8_lossy(&output.stderr).into_owned(), out)
}

#[test]
fn an_interrupted_run_keeps_valid_files_and_says_so() {
    let dir = scratch("sigint");
    let (code, stderr, out) = interrupt(&dir, &["-INT"], &["--progress-interval", "0.2"]);
    assert_eq!(code, Some(130), "stderr {stderr}");
    let last = stderr.lines().last().unwrap_or("");
    assert!(last.starts_with("bucklebot: interrupted at t = "), "{stderr}");
    assert!(stderr.lines().any(|l| l.contains("% done") && l.contains("ETA")), "progress lines: {stderr}");
    let summary = parse_json(&read(&out.join("summary.json")));
    assert_eq!(summary["interrupted"].as_bool(), Some(true), "{summary}");
    assert_eq!(summary["status"].as_str(), Some("interrupted"));
    let report = &summary["run_reports"][0];
    assert_eq!(report["status"].as_str(), Some("interrupted"));
    // Every line complete, every row valid, and as many as the summary says.
    let (header, rows) = read_csv(&out.join("trajectory.csv"), false);
    assert!(rows.len() >= 2 && rows.len() == count(report, "rows"), "{} rows", rows.len());
    let time = column(&header, &rows, "time_To");
    assert!((time[time.len() - 1] - field(report, "time_reached")).abs() < 1e-9);
    assert!(time[time.len() - 1] < 1000.0);
    let (_, frames) = read_csv(&out.join("frames.csv"), false);
    assert_eq!(frames.len() % 41, 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_killed_run_leaves_a_csv_whose_complete_lines_are_valid_rows() {
    let dir = scratch("sigkill");
    let (code, _, out) = interrupt(&dir, &["-KILL"], &["--quiet"]);
    assert_eq!(code, None, "killed by a signal");
    let (_, rows) = read_csv(&out.join("trajectory.csv"), true);
    assert!(rows.len() >= 2);
    let summary = parse_json(&read(&out.join("summary.json")));
    assert_eq!(
        summary["status"].as_str(),
        Some("running"),
        "the summary of a killed run says it never finished"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn progress_lines_go_to_stderr_unless_quiet() {
    let dir = scratch("progress");
    let file = write_scenario(&dir, "p.toml", &LONG.replace("duration = 1000", "duration = 5"));
    let out = dir.join("out").display().to_string();
    let loud = bucklebot(&["simulate", &file, "--out", &out, "--progress-interval", "0.05"]);
    let text = crate::common::stdout(&loud);
    assert!(text.contains("summary") && text.contains("steps"), "{text}");
    let stderr = String::from_utf8_lossy(&loud.stderr);
    assert!(
        stderr.lines().all(|l| l.starts_with("bucklebot: simulate: ") && l.contains("% done")),
        "{stderr}"
    );
    let quiet = bucklebot(&[
        "simulate",
        &file,
        "--out",
        &out,
        "--progress-interval",
        "0.05",
        "--quiet",
        "--overwrite",
    ]);
    assert!(quiet.status.success() && quiet.stderr.is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Two SIGTERMs in a row (what `timeout` sends) still leave a complete summary that says
/// "interrupted", with the time each run reached; with more runs than threads, the message
/// lists every run's time instead of the smallest one.
#[test]
fn any_number_of_signals_leaves_an_interrupted_summary_with_every_runs_time() {
    let dir = scratch("two-signals");
    let text = LONG.replace("noise = true", "noise = true\nruns = 4");
    let (code, stderr, out) =
        interrupt_text(&dir, &text, "trajectory_run0.csv", &["-TERM", "-TERM", "-INT"], &["--quiet"]);
    assert_eq!(code, Some(130), "stderr {stderr}");
    let summary = parse_json(&read(&out.join("summary.json")));
    assert_eq!(summary["status"].as_str(), Some("interrupted"), "{summary}");
    let reports = summary["run_reports"].as_array().map_or(0, Vec::len);
    assert_eq!(reports, 4);
    let reached: Vec<String> =
        (0..4).map(|k| format!("{}", field(&summary["run_reports"][k], "time_reached"))).collect();
    assert!(reached.iter().any(|t| t != "0"), "a run got somewhere: {reached:?}");
    let line = stderr.lines().last().unwrap_or("");
    assert!(line.contains(&format!("at t = {}", reached.join(", "))), "{line} vs {reached:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The names of the files in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| r.filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned())).collect())
        .unwrap_or_default();
    v.sort();
    v
}

/// A noisy single microbot (𝓕 = 1, λ = 0.3, D_r = 1) for `duration` T_o in `runs` runs.
fn single_noisy(duration: f64, runs: usize) -> String {
    format!(
        "[system]\nkind = \"single\"\n[dimensionless]\nforce = 1\nlambda = 0.3\nrot_diffusion = 1\n\
         [run]\nduration = {duration}\nnoise = true\nruns = {runs}\n"
    )
}

/// Output names are checked after the run numbers are added: a trajectory `a.csv` with
/// 2 runs writes `a_run0.csv`, so a summary of that name would replace it; a trajectory named
/// as the summary's temporary file would be renamed away.
#[test]
fn output_names_that_collide_after_the_run_suffix_are_refused() {
    let dir = scratch("collide");
    let base = single_noisy(0.1, 2);
    let out = dir.join("out").display().to_string();
    let cases = [
        ("[output]\ntrajectory = \"a.csv\"\nsummary = \"a_run0.csv\"\n", "\"a_run0.csv\""),
        ("[output]\ntrajectory = \"summary.json.tmp\"\nsummary = \"summary.json\"\n", "temporary"),
        ("[output]\nframes = \"s.json.tmp\"\nsummary = \"s.json\"\n", "\"s.json.tmp\""),
    ];
    for (k, (output, expect)) in cases.iter().enumerate() {
        let text = if k >= 1 {
            format!("{}{output}", base.replace("runs = 2\n", ""))
        } else {
            format!("{base}{output}")
        };
        let file = write_scenario(&dir, &format!("c{k}.toml"), &text);
        assert_usage_error(&bucklebot(&["simulate", &file, "--out", &out, "--quiet"]), output, expect);
        assert!(!dir.join("out").exists(), "nothing written for {output}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A folder that holds files is refused (status 2, nothing touched); with --overwrite the old
/// job's files go (a reused folder with fewer runs keeps no stale trajectory_run2/3) and other
/// files stay. An --out that cannot be a folder is bad input too (status 2).
#[test]
fn a_reused_output_folder_is_refused_unless_overwritten() {
    let dir = scratch("reuse");
    let text = single_noisy(0.05, 4);
    let file = write_scenario(&dir, "r.toml", &text);
    let out = dir.join("out");
    simulate(&file, &out, &[]);
    assert!(out.join("trajectory_run3.csv").exists());
    std::fs::write(out.join("notes.txt"), "mine").expect("a file of the user's");
    let again = bucklebot(&["simulate", &file, "--out", &out.display().to_string(), "--quiet"]);
    assert_usage_error(&again, "reused folder", "not empty");
    let fewer = write_scenario(&dir, "r2.toml", &text.replace("runs = 4", "runs = 2"));
    let summary = simulate(&fewer, &out, &["--overwrite"]);
    assert_eq!(summary["runs"].as_u64(), Some(2));
    assert_eq!(names(&out), ["notes.txt", "summary.json", "trajectory_run0.csv", "trajectory_run1.csv"]);
    // --out naming a file, or a folder under a file.
    let under = out.join("notes.txt").join("sub").display().to_string();
    assert_usage_error(
        &bucklebot(&["simulate", &file, "--out", &under, "--quiet"]),
        "--out under a file",
        "cannot create",
    );
    let onto = out.join("notes.txt").display().to_string();
    assert_usage_error(
        &bucklebot(&["simulate", &file, "--out", &onto, "--quiet"]),
        "--out a file",
        "not a folder",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Absurd sizes are refused at once with the key named: a disc field of 10¹² discs (once an
/// allocation failure), more discs than fit the region, and an output far over the budget.
#[test]
fn absurd_sizes_are_clear_errors_before_any_work() {
    let dir = scratch("sizes");
    let out = dir.join("out").display().to_string();
    let world = |count: &str| {
        format!(
            "unit = \"beam_length\"\n[[disc_field]]\ncount = {count}\nradius = 0.1\nregion = {{ min = [-5.0, -5.0], max = [5.0, 5.0] }}\nseed = 1\n"
        )
    };
    let scenario =
        "[system]\nkind = \"bucklebot\"\n[dimensionless]\nforce = 40\nlambda = 0.3\n[run]\nduration = 1\n\
                    [initial]\ntilt = 0.02\n[world]\nfile = \"w.toml\"\ncenter = [20.0, 20.0]\n";
    let file = write_scenario(&dir, "s.toml", scenario);
    for (count, expect) in [("1000000000000", "MAX_DISCS"), ("5000", "cover more of the region")] {
        std::fs::write(dir.join("w.toml"), world(count)).expect("world");
        let started = Instant::now();
        let output = bucklebot(&["simulate", &file, "--out", &out, "--quiet"]);
        assert_usage_error(&output, count, expect);
        assert_usage_error(&output, count, "disc_field[0]");
        assert!(started.elapsed() < Duration::from_secs(10), "refused at once");
    }
    let big =
        "[system]\nkind = \"bucklebot\"\n[dimensionless]\nforce = 40\nlambda = 0.3\n[run]\nduration = 1000\n\
               dt = 1e-4\n[output]\nsample_interval = 1e-4\nframe_interval = 1\nframe_points = 10000\n";
    let file = write_scenario(&dir, "big.toml", big);
    assert_usage_error(
        &bucklebot(&["simulate", &file, "--out", &out, "--quiet"]),
        "big output",
        "max_output_gb",
    );
    let file = write_scenario(
        &dir,
        "ok.toml",
        &format!("{big}max_output_gb = 1e6\n").replace("duration = 1000", "duration = 1000"),
    );
    let output = bucklebot(&["simulate", &file, "--out", &out, "--quiet", "--duration", "1e-4"]);
    assert!(output.status.success(), "raised budget: {}", String::from_utf8_lossy(&output.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A world file that is not valid TOML: the one line on stderr keeps the reason, not only
/// "TOML parse error at line 2, column 3".
#[test]
fn a_world_file_error_keeps_its_reason() {
    let dir = scratch("world-reason");
    std::fs::write(dir.join("w.toml"), "unit = \"beam_length\"\n[[segmnet]]\na = [0.0, 0.0]\n")
        .expect("world");
    let file = write_scenario(
        &dir,
        "s.toml",
        "[system]\nkind = \"bucklebot\"\n[dimensionless]\nforce = 40\nlambda = 0.3\n[run]\nduration = 1\n[world]\nfile = \"w.toml\"\n",
    );
    let output = bucklebot(&["simulate", &file, "--out", &dir.join("out").display().to_string(), "--quiet"]);
    assert_usage_error(&output, "misspelt world key", "segmnet");
    assert_usage_error(&output, "misspelt world key", "line 2");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `[stepper] max_iter = 1` cannot converge: the error names that cause (Newton did not
/// converge after 1 iteration at the full step), not only what the smallest split met
/// (a singular Jacobian at Δt·2⁻²⁰); status 1, the files kept.
#[test]
fn a_failed_step_names_its_first_cause() {
    let dir = scratch("max-iter");
    let file = write_scenario(
        &dir,
        "s.toml",
        "[system]\nkind = \"bucklebot\"\n[dimensionless]\nforce = 40\nlambda = 0.3\n[run]\nduration = 1\n[stepper]\nmax_iter = 1\n",
    );
    let output = bucklebot(&["simulate", &file, "--out", &dir.join("out").display().to_string(), "--quiet"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("failed first: Newton did not converge after 1 iterations"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--resume`: a noisy job of 4 runs interrupted by SIGINT part way (some runs not yet
/// started) goes on from its checkpoints, and the finished files are byte for byte those of an
/// uninterrupted job (summary.json but for its wall time); a second `--resume` is refused, and
/// the checkpoints are gone once the job finished.
#[test]
fn an_interrupted_job_resumes_to_the_files_of_an_uninterrupted_one() {
    let dir = scratch("resume");
    let text = read(&scenarios_dir().join("bucklebot-noisy.toml"));
    let extra = ["--duration", "100", "--quiet"];
    let (code, stderr, out) = interrupt_text(&dir, &text, "trajectory_run0.csv", &["-INT"], &extra);
    assert_eq!(code, Some(130), "{stderr}");
    assert!(stderr.contains("go on with: bucklebot simulate") && stderr.contains("--resume"), "{stderr}");
    assert!(stderr.contains("--duration 100"), "the override is repeated: {stderr}");
    assert!(out.join("checkpoint_run0.json").exists(), "a checkpoint per run");
    let file = dir.join("long.toml").display().to_string();
    let out_arg = out.display().to_string();
    let resume = || bucklebot(&["simulate", &file, "--resume", &out_arg, "--duration", "100", "--quiet"]);
    let resumed = resume();
    assert!(resumed.status.success(), "{}", String::from_utf8_lossy(&resumed.stderr));
    let whole = dir.join("whole");
    simulate(&file, &whole, &["--duration", "100"]);
    assert_eq!(names(&out), names(&whole));
    for name in names(&whole) {
        let (a, b) = (read(&out.join(&name)), read(&whole.join(&name)));
        if name == "summary.json" {
            let strip =
                |t: &str| t.lines().filter(|l| !l.contains("wall_time_s")).collect::<Vec<_>>().join("\n");
            assert!(strip(&a) == strip(&b), "summary.json differs");
        } else {
            assert!(a == b, "{name} differs");
        }
    }
    let again = resume();
    assert_usage_error(&again, "resume a finished job", "already finished");
    let other = bucklebot(&["simulate", &file, "--resume", &out.display().to_string(), "--quiet"]);
    assert_usage_error(&other, "resume with another duration", "already finished");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `[run] stop_outside`: a noise-free microbot heading along +x from the origin ends its run at
/// the first sample with its centre past x = 1 ℓ; that row is the last, the run finished.
#[test]
fn a_run_ends_when_its_centre_leaves_the_stop_box() {
    let dir = scratch("stop-outside");
    let text = "[system]\nkind = \"single\"\n[dimensionless]\nforce = 1\nlambda = 0.3\n\
                [run]\nduration = 10\ndt = 0.01\nstop_outside = { min = [-1.0, -1.0], max = [1.0, 1.0] }\n\
                [output]\nsample_interval = 0.1\n";
    let file = write_scenario(&dir, "s.toml", text);
    let out = dir.join("out");
    let summary = simulate(&file, &out, &[]);
    let report = &summary["run_reports"][0];
    assert_eq!(report["status"].as_str(), Some("finished"));
    let (header, rows) = read_csv(&out.join("trajectory.csv"), false);
    let x = column(&header, &rows, "com_x_ell");
    assert!(x[x.len() - 1] > 1.0 && x[..x.len() - 1].iter().all(|&v| v <= 1.0), "{:?}", &x[x.len() - 3..]);
    let stopped = field(report, "stopped_outside");
    assert!((stopped - rows[rows.len() - 1][0]).abs() < 1e-12 && stopped < 10.0, "{stopped}");
    // Free speed V_f = 𝓕 = 1 ℓ/T_o: the centre passes x = 1 between t = 1.0 and 1.1.
    assert!((stopped - 1.1).abs() < 1e-9, "{stopped}");
    let bad = write_scenario(&dir, "b.toml", &text.replace("max = [1.0, 1.0]", "max = [-2.0, 1.0]"));
    assert_usage_error(
        &bucklebot(&["simulate", &bad, "--out", &dir.join("o2").display().to_string(), "--quiet"]),
        "box",
        "stop_outside",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `simulate --shard I/N` then `bucklebot merge`: scenarios/bucklebot-noisy.toml (4 runs) in 3
/// shards merges into the files of the whole job, byte for byte (summary.json's wall time
/// aside); bad shards and bad merges are one-line errors with status 2.
#[test]
fn shards_merge_into_the_whole_job() {
    let file = scenario("bucklebot-noisy.toml");
    let root = scratch("shards");
    let whole = root.join("whole");
    simulate(&file, &whole, &["--duration", "0.3"]);
    let shards: Vec<PathBuf> = (0..3).map(|i| root.join(format!("shard{i}"))).collect();
    for i in [1, 2, 0] {
        let summary = simulate(&file, &shards[i], &["--duration", "0.3", "--shard", &format!("{i}/3")]);
        let runs: Vec<u64> =
            summary["run_reports"].as_array().unwrap().iter().map(|r| r["run"].as_u64().unwrap()).collect();
        assert_eq!(runs, (0..4u64).filter(|k| k % 3 == i as u64).collect::<Vec<_>>());
        assert_eq!(summary["shard"], serde_json::json!([i, 3]));
    }
    let merged = root.join("merged");
    // The merge given the scenario by another spelling of its path still writes the shards' name.
    let other_spelling = scenarios_dir().join("../scenarios/bucklebot-noisy.toml").display().to_string();
    let args: Vec<String> = ["merge", &other_spelling]
        .into_iter()
        .map(String::from)
        .chain(shards.iter().map(|s| s.display().to_string()))
        .chain(["--out".into(), merged.display().to_string(), "--duration".into(), "0.3".into()])
        .collect();
    let output = bucklebot(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    assert!(String::from_utf8_lossy(&output.stdout).starts_with("merged 3 shards"));
    let mut names: Vec<String> =
        std::fs::read_dir(&whole).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    let mut merged_names: Vec<String> =
        std::fs::read_dir(&merged).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    merged_names.sort();
    assert_eq!(names, merged_names);
    for name in &names {
        let (a, b) = (read(&whole.join(name)), read(&merged.join(name)));
        if name == "summary.json" {
            let drop =
                |t: &str| t.lines().filter(|l| !l.contains("wall_time_s")).collect::<Vec<_>>().join("\n");
            assert_eq!(drop(&a), drop(&b));
        } else {
            assert!(a == b, "{name} differs");
        }
    }
    // A merge without the scenario's --duration is of another job; one shard missing; a bad shard.
    let output = bucklebot(&[
        "merge",
        &file,
        &shards[0].display().to_string(),
        "--out",
        &root.join("m2").display().to_string(),
    ]);
    assert_usage_error(&output, "merge of another job", "another scenario");
    let output = bucklebot(&[
        "merge",
        &file,
        &shards[0].display().to_string(),
        "--duration",
        "0.3",
        "--out",
        &root.join("m3").display().to_string(),
    ]);
    assert_usage_error(&output, "merge of one shard of three", "exactly once");
    let output =
        bucklebot(&["simulate", &file, "--shard", "3/3", "--out", &root.join("s").display().to_string()]);
    assert_usage_error(&output, "--shard 3/3", "0 <= I < N");
    let _ = std::fs::remove_dir_all(&root);
}
