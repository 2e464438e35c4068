//! End-to-end tests of `xtask reproduce`: runs the built binary.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic on failure

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// Every figure of the default run.
const ALL: [&str; 12] = [
    "fig2a",
    "fig2bc",
    "fig2d",
    "fig3b-model",
    "figS",
    "figS-stability",
    "fig3ab",
    "fig3d",
    "fig1",
    "fig4a",
    "fig4b",
    "fig4cd",
];

fn xtask(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask")).args(args).output().expect("run xtask")
}

/// One quick run of every figure, shared by the tests of this file.
fn quick_run() -> &'static (PathBuf, Output) {
    static RUN: OnceLock<(PathBuf, Output)> = OnceLock::new();
    RUN.get_or_init(|| {
        let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("xtask-reproduce-quick");
        let _ = std::fs::remove_dir_all(&out);
        let output = xtask(&["reproduce", "--quick", "--force", "--out", out.to_str().unwrap()]);
        assert!(
            output.status.success(),
            "quick run failed: {}\n{}",
            output.status,
            String::from_utf8_lossy(&output.stderr)
        );
        (out, output)
    })
}

/// Reads a CSV file: its header and rows.
fn read_csv(path: &Path) -> (Vec<String>, Vec<csv::StringRecord>) {
    let mut reader = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = reader.headers().unwrap().iter().map(str::to_string).collect();
    let rows = reader.records().collect::<Result<Vec<_>, _>>().unwrap();
    (header, rows)
}

fn meta(figure: &str) -> Value {
    let path = quick_run().0.join(figure).join("meta.json");
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

#[test]
fn list_names_every_figure() {
    let output = xtask(&["reproduce", "--list"]);
    assert!(output.status.success());
    let stdout = String::from_utf8(output.stdout).unwrap();
    for id in ALL {
        let line = stdout.lines().find(|l| l.split_whitespace().next() == Some(id));
        let line = line.unwrap_or_else(|| panic!("{id} missing from --list:\n{stdout}"));
        assert!(line.len() > id.len() + 10, "no description: {line:?}");
    }
}

#[test]
fn unknown_figure_exits_2_with_one_line() {
    let output = xtask(&["reproduce", "fig2bc", "fig99"]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("fig99") && stderr.contains("unknown figure"), "{stderr}");
    assert!(output.stdout.is_empty());
}

#[test]
fn quick_run_writes_csv_svg_and_meta_for_each_figure() {
    let (out, output) = quick_run();
    let stderr = String::from_utf8_lossy(&output.stderr);
    for id in ALL {
        assert!(stderr.contains(&format!("[{id}] start")) && stderr.contains(&format!("[{id}] done")));
        let dir = out.join(id);
        let names: Vec<String> =
            std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        assert!(names.iter().any(|n| n.ends_with(".csv")), "{id}: {names:?}");
        assert!(names.iter().any(|n| n == "plot.svg"), "{id}: {names:?}");
        assert!(names.iter().filter(|n| n.ends_with(".svg")).count() >= 1, "{id}: {names:?}");
        assert!(names.iter().any(|n| n == "meta.json"), "{id}: {names:?}");
        assert!(names.iter().all(|n| !n.starts_with('.')), "temporary file left: {names:?}");
        for svg in names.iter().filter(|n| n.ends_with(".svg")) {
            let text = std::fs::read_to_string(dir.join(svg)).unwrap();
            assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"), "{id}/{svg}");
            assert!(text.contains("<text"), "{id}/{svg}: no text elements");
        }
    }
}

#[test]
fn csv_files_have_the_documented_headers() {
    let out = &quick_run().0;
    let expect: [(&str, &[&str], usize); 5] = [
        (
            "fig2bc/main.csv",
            &[
                "lambda",
                "force",
                "psi",
                "v_over_vf",
                "width",
                "buckled",
                "newton_iterations",
                "psi_exact",
                "v_over_vf_exact",
                "width_exact",
            ],
            2 * 60,
        ),
        (
            "fig2bc/onset.csv",
            &["lambda", "critical_force_analytic", "critical_force_discrete", "relative_difference"],
            2,
        ),
        (
            "fig2bc/inset.csv",
            &[
                "thickness_mm",
                "length_mm",
                "bending_stiffness_n_m2",
                "force",
                "lambda",
                "psi",
                "v_over_vf",
                "speed_mm_s",
                "width",
                "buckled",
                "method",
            ],
            3 * 30,
        ),
        ("figS/state_diagram.csv", &["force", "lambda", "psi", "v_over_vf", "width"], 40 * 10),
        (
            "figS/onset.csv",
            &["lambda", "critical_force_analytic", "critical_force_discrete", "relative_difference"],
            10,
        ),
    ];
    for (file, header, count) in expect {
        let (found, rows) = read_csv(&out.join(file));
        assert_eq!(found, header, "{file}");
        assert_eq!(rows.len(), count, "{file}");
    }
    // Every state-diagram value parses and is physical.
    let (_, rows) = read_csv(&out.join("figS/state_diagram.csv"));
    for row in rows {
        let v: Vec<f64> = row.iter().map(|x| x.parse().unwrap()).collect();
        assert!(v[2] >= 0.0 && v[2] < std::f64::consts::FRAC_PI_2, "ψ = {}", v[2]);
        assert!((v[3] - v[2].sin()).abs() < 1e-14);
    }
}

#[test]
fn meta_json_has_the_shared_fields() {
    for id in ["fig2bc", "figS"] {
        assert!(meta(id)["solver"]["steady_config"]["degree"].is_u64(), "{id}");
    }
    for id in ALL {
        let meta = meta(id);
        assert_eq!(meta["figure"], id);
        assert!(meta["description"].as_str().is_some_and(|d| !d.is_empty()));
        assert_eq!(meta["quick"], true);
        assert!(meta["parameters"].is_object(), "{id}");
        assert!(meta["solver"].is_object() && meta["results"].is_object(), "{id}");
        assert!(meta["run_time_s"].as_f64().is_some_and(|t| t >= 0.0), "{id}");
        let commit = meta["git"]["commit"].as_str().unwrap();
        assert!(commit == "unknown" || commit.len() == 40, "{commit}");
        assert!(meta["git"].get("dirty").is_some());
        let comparison = meta["comparison"].as_array().unwrap();
        assert!(!comparison.is_empty(), "{id}");
        for entry in comparison {
            for key in ["quantity", "paper", "note"] {
                assert!(entry[key].as_str().is_some_and(|s| !s.is_empty()), "{id}: {entry}");
            }
            assert!(entry["ours"].is_f64() || entry["ours"].is_null(), "{id}: {entry}");
            assert!(entry.get("paper_value").is_some(), "{id}: {entry}");
        }
        let files: Vec<&str> = meta["files"].as_array().unwrap().iter().filter_map(Value::as_str).collect();
        assert!(files.contains(&"plot.svg") && files.contains(&"meta.json"), "{files:?}");
    }
}

#[test]
fn fig2bc_matches_the_exact_solution_at_lambda_zero() {
    let results = &meta("fig2bc")["results"];
    let psi = results["lambda0_max_abs_psi_error"].as_f64().unwrap();
    let width = results["lambda0_max_abs_width_error"].as_f64().unwrap();
    assert!(psi < 1e-8 && width < 1e-8, "ψ error {psi:e}, w error {width:e}");
    for sweep in results["sweeps"].as_array().unwrap() {
        assert_eq!(sweep["brackets_analytic_onset"], true, "{sweep}");
    }
    // The CSV's own λ = 0 columns agree too.
    let (header, rows) = read_csv(&quick_run().0.join("fig2bc/main.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (force, psi, exact) = (col("force"), col("psi"), col("psi_exact"));
    let mut checked = 0;
    for row in rows.iter().filter(|r| &r[col("lambda")] == "0.0") {
        let f: f64 = row[force].parse().unwrap();
        if f >= 11.0 {
            let d = row[psi].parse::<f64>().unwrap() - row[exact].parse::<f64>().unwrap();
            assert!(d.abs() < 1e-8, "𝓕 = {f}: {d:e}");
            checked += 1;
        }
    }
    assert!(checked > 20);
}

#[test]
fn fig_s_reports_its_grid_solve_time_and_onset() {
    let results = &meta("figS")["results"];
    assert!(results["grid_solve_time_s"].as_f64().is_some_and(|t| t > 0.0));
    assert_eq!(results["grid_points"], 400);
    assert_eq!(results["grid_failures"], 0);
    assert_eq!(results["grid_points_disagreeing_with_analytic_onset"], 0);
    assert!(results["max_onset_relative_difference"].as_f64().unwrap() < 1e-8);
}

#[test]
fn a_single_figure_runs_alone() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("xtask-reproduce-single");
    let _ = std::fs::remove_dir_all(&out);
    let output = xtask(&["reproduce", "figS", "--quick", &format!("--out={}", out.display())]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    assert!(out.join("figS/meta.json").is_file());
    assert!(!out.join("fig2bc").exists());
}

/// A figure made again from unchanged inputs is skipped and says so; `--force` makes it again;
/// no temporary folder is left beside the figures.
#[test]
fn an_unchanged_figure_is_skipped_unless_forced() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("xtask-reproduce-skip");
    let _ = std::fs::remove_dir_all(&out);
    let arg = format!("--out={}", out.display());
    let first = xtask(&["reproduce", "figS", "--quick", &arg]);
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    let meta = std::fs::read_to_string(out.join("figS/meta.json")).unwrap();
    let inputs = serde_json::from_str::<Value>(&meta).unwrap()["inputs"].as_str().unwrap().to_string();
    assert_eq!(inputs.len(), 16, "{inputs}");
    let second = xtask(&["reproduce", "figS", "--quick", &arg]);
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert!(
        second.status.success() && stderr.contains("[figS] unchanged") && !stderr.contains("[figS] start"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(out.join("figS/meta.json")).unwrap(), meta, "nothing rewritten");
    let forced = xtask(&["reproduce", "figS", "--quick", "--force", &arg]);
    assert!(String::from_utf8_lossy(&forced.stderr).contains("[figS] start"));
    // A figure whose files are not all there is made again.
    std::fs::remove_file(out.join("figS/plot.svg")).unwrap();
    let again = xtask(&["reproduce", "figS", "--quick", &arg]);
    assert!(String::from_utf8_lossy(&again.stderr).contains("[figS] start"));
    let names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert_eq!(names, ["figS"], "no partial or old folders left: {names:?}");
}

/// A CSV column by name, parsed as numbers (empty cells are NaN).
fn column(header: &[String], rows: &[csv::StringRecord], name: &str) -> Vec<f64> {
    let i = header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}: {header:?}"));
    rows.iter().map(|r| if r[i].is_empty() { f64::NAN } else { r[i].parse().unwrap() }).collect()
}

#[test]
fn fig2a_reports_a_finite_time_to_steady_state_and_21_frames() {
    let results = &meta("fig2a")["results"];
    let t = results["time_to_steady_s"].as_f64().unwrap();
    assert!(t.is_finite() && t > 0.1 && t < 10.0, "time to steady {t} s");
    assert!(results["time_to_steady_t_o"].as_f64().is_some_and(f64::is_finite));
    let params = &meta("fig2a")["parameters"];
    assert!((params["force"].as_f64().unwrap() - 60.0).abs() < 1.0);
    assert!(params["tilt_rad"].as_f64().unwrap() > 0.0);
    let out = &quick_run().0;
    let (header, rows) = read_csv(&out.join("fig2a/frames_microbots.csv"));
    let frames = column(&header, &rows, "frame");
    assert!((frames.iter().fold(0.0f64, |a, &b| a.max(b)) - 20.0).abs() < 1e-12);
    assert_eq!(rows.len(), 2 * 21);
    let (header, rows) = read_csv(&out.join("fig2a/frames_beam.csv"));
    assert_eq!(header, ["frame", "time_s", "s", "x_mm", "y_mm", "theta"]);
    assert_eq!(rows.len(), 21 * 41);
    let (header, rows) = read_csv(&out.join("fig2a/release.csv"));
    let psi = column(&header, &rows, "psi");
    let steady = results["psi_steady"].as_f64().unwrap();
    assert!((psi[psi.len() - 1] - steady).abs() < 1e-3, "ψ ends at {} vs {steady}", psi[psi.len() - 1]);
    let svg = std::fs::read_to_string(out.join("fig2a/timelapse.svg")).unwrap();
    assert!(svg.contains("50 mm") && svg.contains("<polygon"));
}

#[test]
fn fig2d_has_three_main_curves_and_finite_exponents() {
    let out = &quick_run().0;
    let (header, rows) = read_csv(&out.join("fig2d/msd.csv"));
    let curve = header.iter().position(|h| h == "curve").unwrap();
    let role = header.iter().position(|h| h == "role").unwrap();
    let mut main: Vec<String> =
        rows.iter().filter(|r| &r[role] == "main").map(|r| r[curve].to_string()).collect();
    main.dedup();
    assert_eq!(main.len(), 3, "{main:?}");
    assert_eq!(main[0], "single microbot");
    assert!(column(&header, &rows, "msd_mm2").iter().all(|m| m.is_finite() && *m > 0.0));
    let (header, rows) = read_csv(&out.join("fig2d/exponents.csv"));
    let exponents = column(&header, &rows, "exponent");
    assert_eq!(rows.len(), 3 + 3, "three main curves, three quick inset points");
    assert!(exponents.iter().all(|e| e.is_finite() && *e > 0.5 && *e < 2.5), "{exponents:?}");
    let forces = column(&header, &rows, "force");
    assert!(
        forces[0].is_nan()
            && (forces[1] / 40.0 - 1.0).abs() < 0.02
            && (forces[2] / 1000.0 - 1.0).abs() < 0.02
    );
    let results = &meta("fig2d")["results"];
    assert!(results["msd_ratio_40_over_1000_at_max_lag"].as_f64().is_some_and(|r| r.is_finite() && r > 0.0));
    for key in ["f40", "f1000"] {
        let rate = results["mean_abs_turn_rate_rad_s"][key].as_f64();
        assert!(rate.is_some_and(|r| r.is_finite() && r > 0.0), "{key}: {rate:?}");
    }
    assert!(column(&header, &rows, "mean_abs_turn_rate_rad_s").iter().all(|r| r.is_finite() && *r >= 0.0));
    assert!(results["simulation_time_s"].as_f64().is_some_and(|t| t > 0.0));
}

/// The stability diagram: the straight beam below onset and the arch above are stable
/// everywhere, mode 2 nowhere, and the tail's Hopf line matches its closed form.
#[test]
fn fig_s_stability_classifies_the_grid_and_matches_the_hopf_closed_form() {
    let results = &meta("figS-stability")["results"];
    let pair = |key: &str| -> (u64, u64) {
        let v = results[key].as_array().unwrap();
        (v[0].as_u64().unwrap(), v[1].as_u64().unwrap())
    };
    let (straight, arch, mode2) = (
        pair("mode1_straight_stable_unstable"),
        pair("mode1_arch_stable_unstable"),
        pair("mode2_stable_unstable"),
    );
    assert!(straight.0 > 0 && straight.1 == 0, "{results}");
    assert!(arch.0 > 0 && arch.1 == 0, "{results}");
    assert!(mode2.0 == 0 && mode2.1 > 0, "{results}");
    assert!(results["tail_hopf_max_relative_difference_to_closed_form"].as_f64().unwrap() < 1e-6);
    let out = &quick_run().0;
    let (header, rows) = read_csv(&out.join("figS-stability/stability.csv"));
    assert_eq!(header, ["force", "lambda", "mode", "exists", "stable", "leading_re", "leading_im"]);
    assert_eq!(rows.len(), 10 * 4 * 2);
    let (header, _) = read_csv(&out.join("figS-stability/tail_hopf.csv"));
    assert_eq!(header[..3], ["lambda", "critical_force", "omega"]);
    let (header, rows) = read_csv(&out.join("figS-stability/unequal.csv"));
    assert_eq!(header[..5], ["force", "lambda", "force_ratio", "omega", "radius"]);
    assert_eq!(rows.len(), 3 * 3);
}

#[test]
fn fig3b_model_fits_finite_exponents_and_finds_the_onset() {
    let results = &meta("fig3b-model")["results"];
    let onset = results["onset_force"].as_f64().unwrap();
    assert!(onset > 10.0 && onset < 25.0, "onset {onset}");
    for entry in results["exponents"].as_array().unwrap() {
        for key in ["lambda_0_3_t_o", "lambda_0_3_l_over_vf", "physical_seconds"] {
            assert!(entry[key].as_f64().is_some_and(f64::is_finite), "{key}: {entry}");
        }
        // ℓ/V_f and T_o exponents differ by exactly one (T_o = 𝓕 ℓ/V_f).
        let (a, b) =
            (entry["lambda_0_3_t_o"].as_f64().unwrap(), entry["lambda_0_3_l_over_vf"].as_f64().unwrap());
        assert!((b - a - 1.0).abs() < 1e-9, "{entry}");
    }
    let out = &quick_run().0;
    let (header, rows) = read_csv(&out.join("fig3b-model/time_to_pi.csv"));
    assert_eq!(rows.len(), 2 * 3 * 5, "two series × three α × five 𝓕");
    assert!(header.iter().any(|h| h == "time_l_over_vf"));
    let (_, stability) = read_csv(&out.join("fig3b-model/stability.csv"));
    assert!(!stability.is_empty());
}

/// The outcome labels the maze and path figures may write.
const OUTCOMES: [&str; 8] = [
    "exited",
    "escaped_elsewhere",
    "back",
    "left_early",
    "did_not_enter",
    "time_cap",
    "tangled",
    "solver_failed",
];

#[test]
fn fig1_checks_the_mazes_and_writes_one_row_per_run() {
    let results = &meta("fig1")["results"];
    let check = &results["maze_check"];
    assert_eq!(check["shipped_maze"]["fits"], false, "{check}");
    assert_eq!(check["used_maze"]["fits"], true, "{check}");
    assert_eq!(check["used_maze"]["solution_cells"], 12);
    let width = check["bucklebot_steady_width_mm"].as_f64().unwrap();
    assert!(width > 50.0 && width < 120.0, "steady width {width} mm");
    let (header, rows) = read_csv(&quick_run().0.join("fig1/exits.csv"));
    assert_eq!(
        header,
        [
            "robot",
            "run",
            "outcome",
            "exit_time_s",
            "time_s",
            "travelled_mm",
            "cells_visited",
            "steps",
            "redone_steps",
            "contact_rejections",
            "bridged_steps",
            "detail"
        ]
    );
    assert_eq!(rows.len(), 2, "one bucklebot and one single microbot in quick mode");
    for row in &rows {
        assert!(OUTCOMES.contains(&&row[2]), "{row:?}");
        // A run that did not exit has no exit time; one that did, its end time.
        assert_eq!(row[2] == *"exited", !row[3].is_empty(), "{row:?}");
    }
}

#[test]
fn fig4a_and_fig4b_summaries_are_consistent_with_their_runs() {
    let out = &quick_run().0;
    let (header, rows) = read_csv(&out.join("fig4a/runs.csv"));
    let outcome = header.iter().position(|h| h == "outcome").unwrap();
    assert!(rows.iter().all(|r| OUTCOMES.contains(&&r[outcome])), "{rows:?}");
    let (sh, summary) = read_csv(&out.join("fig4a/summary.csv"));
    assert_eq!(summary.len(), 2, "single microbot and one bucklebot in quick mode");
    let runs = column(&sh, &summary, "runs");
    assert_eq!(runs.iter().sum::<f64>() as usize, rows.len());
    let ideal = column(&sh, &summary, "ideal_ratio");
    assert!(ideal.iter().all(|r| *r > 0.8 && *r < 1.0), "{ideal:?}");
    let width = column(&sh, &summary, "steady_width_mm");
    assert!((width[0] - 15.0).abs() < 1e-9, "a single microbot is W = 15 mm wide: {}", width[0]);
    let (header, rows) = read_csv(&out.join("fig4b/runs.csv"));
    assert_eq!(rows.len(), 2);
    let paths: Vec<&str> = rows.iter().map(|r| &r[0]).collect();
    assert!(paths.contains(&"short") && paths.contains(&"long"), "{paths:?}");
    let outcome = header.iter().position(|h| h == "outcome").unwrap();
    assert!(rows.iter().all(|r| OUTCOMES.contains(&&r[outcome])));
    let (sh, summary) = read_csv(&out.join("fig4b/summary.csv"));
    let ideal = column(&sh, &summary, "ideal_return_s");
    // Round trips of 2 m and 3.6 m at about 150 mm/s.
    assert!(ideal[0] > 10.0 && ideal[0] < 15.0 && ideal[1] > 20.0 && ideal[1] < 27.0, "{ideal:?}");
    for id in ["fig4a", "fig4b", "fig1"] {
        let svg =
            std::fs::read_to_string(out.join(id).join(if id == "fig1" { "plot.svg" } else { "scene.svg" }))
                .unwrap();
        assert!(svg.contains("50 mm") && svg.contains("t (s)"), "{id}");
    }
}

#[test]
fn fig4cd_counts_clusters_of_50_discs_and_fits_both_curves() {
    let out = &quick_run().0;
    let (header, rows) = read_csv(&out.join("fig4cd/n_t.csv"));
    for name in ["curve", "run", "t_s", "n", "largest", "clustered", "max_overlap_mm", "at_wall"] {
        assert!(header.iter().any(|h| h == name), "n_t.csv lacks {name}: {header:?}");
    }
    let n = column(&header, &rows, "n");
    let t = column(&header, &rows, "t_s");
    assert!(n.iter().all(|&v| (1.0..=50.0).contains(&v)), "{n:?}");
    // Every run starts from the 50 separate discs of the world file.
    for (ti, ni) in t.iter().zip(&n) {
        if ti.abs() < 1e-12 {
            assert!((ni - 50.0).abs() < 0.5, "N(0) = {ni}");
        }
    }
    let (header, rows) = read_csv(&out.join("fig4cd/fits.csv"));
    let curves: Vec<&str> = rows.iter().map(|r| r.get(0).unwrap()).collect();
    assert!(curves.contains(&"bucklebot") && curves.contains(&"two microbots"), "{curves:?}");
    let stored = column(&header, &rows, "stored_fraction");
    assert!(stored.iter().all(|s| (0.0..=1.0).contains(s)), "{stored:?}");
    let results = &meta("fig4cd")["results"];
    for curve in ["bucklebot", "two_microbots"] {
        let r = &results[curve];
        assert!(r["max_overlap_mm"].as_f64().is_some_and(|d| (0.0..2.0).contains(&d)), "{curve}: {r}");
        assert!(r["max_disc_outside_room_mm"].as_f64().is_some_and(|d| d < 0.2), "{curve}: {r}");
        assert!(r["wall_ms_per_physical_second"].as_f64().is_some_and(|v| v > 0.0), "{curve}: {r}");
    }
    let svg = std::fs::read_to_string(out.join("fig4cd/scene.svg")).unwrap();
    assert!(svg.contains("50 mm") && svg.contains("<polygon"));
}

#[test]
fn fig3ab_launches_and_summaries_are_consistent() {
    let out = &quick_run().0;
    let (header, rows) = read_csv(&out.join("fig3ab/launches.csv"));
    let outcome = header.iter().position(|h| h == "outcome").unwrap();
    assert!(rows.len() >= 4, "{} launches", rows.len());
    for r in &rows {
        assert!(["Left", "Stuck", "Missed", "Folded", "Failed"].contains(&&r[outcome]), "{}", &r[outcome]);
    }
    // A launch that left has a residence time and a reflection angle in (0, π).
    let (tau, beta) = (column(&header, &rows, "residence_l_over_vf"), column(&header, &rows, "beta"));
    for (i, r) in rows.iter().enumerate() {
        if &r[outcome] == "Left" {
            assert!(
                tau[i] >= 0.0 && beta[i] > 0.0 && beta[i] < std::f64::consts::PI,
                "τ {} β {}",
                tau[i],
                beta[i]
            );
        }
    }
    let (header, rows) = read_csv(&out.join("fig3ab/residence.csv"));
    assert_eq!(rows.len(), 3, "one force × three α in quick mode");
    let launches = column(&header, &rows, "launches");
    let parts: Vec<f64> = ["left", "stuck", "folded", "failed", "missed"]
        .iter()
        .map(|c| column(&header, &rows, c).iter().sum::<f64>())
        .collect();
    assert_eq!(parts.iter().sum::<f64>() as u64, launches.iter().sum::<f64>() as u64);
    let (_, model) = read_csv(&out.join("fig3ab/tail_model.csv"));
    assert!(!model.is_empty());
    let results = &meta("fig3ab")["results"];
    assert_eq!(results["outcomes"]["launches"].as_u64(), Some(3));
}

#[test]
fn fig3d_cells_count_their_launches_and_the_curves_are_ordered() {
    let out = &quick_run().0;
    let (header, rows) = read_csv(&out.join("fig3d/passage.csv"));
    assert_eq!(rows.len(), 4, "2 forces × 2 gaps in quick mode");
    let launches = column(&header, &rows, "launches");
    let sum: Vec<f64> = (0..rows.len())
        .map(|i| {
            ["passed", "bounced", "stuck", "folded", "failed"]
                .iter()
                .map(|c| column(&header, &rows, c)[i])
                .sum()
        })
        .collect();
    let as_counts = |v: &[f64]| v.iter().map(|x| *x as u64).collect::<Vec<_>>();
    assert_eq!(as_counts(&sum), as_counts(&launches));
    for s in column(&header, &rows, "success") {
        assert!(s.is_nan() || (0.0..=1.0).contains(&s));
    }
    // δ_min = π/√𝓕 lies below the equilibrium width, and both shrink as 𝓕 grows.
    let (header, rows) = read_csv(&out.join("fig3d/curves.csv"));
    let (f, w, d) = (
        column(&header, &rows, "force"),
        column(&header, &rows, "width"),
        column(&header, &rows, "delta_min"),
    );
    for i in 0..rows.len() {
        assert!((d[i] - std::f64::consts::PI / f[i].sqrt()).abs() < 1e-12);
        if f[i] > 25.0 {
            assert!(d[i] < w[i], "𝓕 = {}: δ_min {} vs w {}", f[i], d[i], w[i]);
        }
    }
    assert!(w[0] > w[rows.len() - 1] && d[0] > d[rows.len() - 1]);
}

#[test]
fn the_default_run_makes_the_four_movies_as_self_contained_pages() {
    let (out, output) = quick_run();
    let stderr = String::from_utf8_lossy(&output.stderr);
    for (id, cases) in [("movie-s1", 3), ("movie-s2", 2), ("movie-s3", 2), ("movie-s4", 2)] {
        assert!(stderr.contains(&format!("[{id}] done")), "{stderr}");
        let dir = out.join(id);
        let html = std::fs::read_to_string(dir.join("movie.html")).unwrap();
        assert!(!html.contains("src=\"http") && !html.contains("href=\"http"), "{id} loads from the network");
        let gif = std::fs::read(dir.join("movie.gif")).unwrap();
        assert!(gif.starts_with(b"GIF89a"), "{id}: movie.gif is not a GIF");
        let (header, rows) = read_csv(&dir.join("cases.csv"));
        assert_eq!(header[..3], ["case", "status", "time_reached"]);
        assert_eq!(rows.len(), cases, "{id}");
        assert!(rows.iter().all(|r| &r[1] == "finished"), "{id}: {rows:?}");
        // Every case's run folder is there with its summary, and the page names every case.
        for row in &rows {
            assert!(dir.join("runs").join(&row[0]).join("summary.json").is_file(), "{id}/{}", &row[0]);
            assert!(html.contains(&format!("\"name\":\"{}\"", &row[0])), "{id}: {} not in the page", &row[0]);
        }
    }
}

/// Every file under `dir`, relative to it, sorted.
fn tree(dir: &Path) -> Vec<PathBuf> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                out.push(path.strip_prefix(root).unwrap().to_path_buf());
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// Three shards of the quick run, made in the order 2, 0, 1 (a shard does not depend on the
/// others), merged: every file is byte for byte the whole run's, apart from run times (meta.json's
/// times, a scenario summary's `wall_time_s`); meta.json's parameters, solver statistics and
/// comparison with the paper are the same.
#[test]
fn sharded_and_merged_equals_the_whole_run() {
    let whole = &quick_run().0;
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("xtask-shards");
    let _ = std::fs::remove_dir_all(&root);
    let shards: Vec<PathBuf> = (0..3).map(|i| root.join(format!("shard{i}"))).collect();
    for i in [2, 0, 1] {
        let output = xtask(&[
            "reproduce",
            "--quick",
            "--shard",
            &format!("{i}/3"),
            "--out",
            shards[i].to_str().unwrap(),
        ]);
        assert!(output.status.success(), "shard {i}: {}", String::from_utf8_lossy(&output.stderr));
    }
    // A sharded figure's runs are split, each run in exactly one shard.
    for id in ["fig1", "fig2d", "fig3ab", "fig3d", "fig4a", "fig4b", "fig4cd"] {
        let metas: Vec<Value> = shards
            .iter()
            .map(|s| {
                serde_json::from_str(&std::fs::read_to_string(s.join(id).join("shard.json")).unwrap())
                    .unwrap()
            })
            .collect();
        let tasks = metas[0]["tasks"].as_u64().unwrap();
        let records: u64 = metas.iter().map(|m| m["records"].as_u64().unwrap()).sum();
        assert_eq!(records, tasks, "{id}");
        assert!(!shards[1].join(id).join("meta.json").exists(), "{id}: a shard wrote the figure");
    }
    // A figure without runs is made by shard 0 alone.
    assert!(shards[0].join("fig2bc/meta.json").is_file() && !shards[1].join("fig2bc").exists());
    // Merged, in any order of the folders.
    let merged = root.join("merged");
    let dirs: Vec<&str> = [&shards[1], &shards[2], &shards[0]].iter().map(|p| p.to_str().unwrap()).collect();
    let output = xtask(&[&["merge"][..], &dirs, &["--out", merged.to_str().unwrap()]].concat());
    assert!(output.status.success(), "merge: {}", String::from_utf8_lossy(&output.stderr));
    let files = tree(whole);
    assert_eq!(tree(&merged), files);
    let mut compared = 0;
    for file in &files {
        let (a, b) = (std::fs::read(whole.join(file)).unwrap(), std::fs::read(merged.join(file)).unwrap());
        let name = file.file_name().unwrap();
        if name == "meta.json" {
            let (a, b): (Value, Value) =
                (serde_json::from_slice(&a).unwrap(), serde_json::from_slice(&b).unwrap());
            for key in ["figure", "quick", "parameters", "solver", "comparison", "files", "inputs"] {
                assert_eq!(a[key], b[key], "{}: {key}", file.display());
            }
        } else if name == "summary.json" {
            let drop_time = |v: &[u8]| {
                String::from_utf8_lossy(v)
                    .lines()
                    .filter(|l| !l.contains("\"wall_time_s\""))
                    .collect::<Vec<_>>()
                    .join("\n")
            };
            assert_eq!(drop_time(&a), drop_time(&b), "{}", file.display());
        } else {
            assert!(a == b, "{} differs", file.display());
            compared += 1;
        }
    }
    assert!(compared > 50, "only {compared} files compared");
}

#[test]
fn a_merge_refuses_an_incomplete_or_mixed_set_of_shards() {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("xtask-shards-bad");
    let _ = std::fs::remove_dir_all(&root);
    let dir = |name: &str| root.join(name).to_str().unwrap().to_string();
    for (shard, name) in [("0/2", "a0"), ("1/2", "a1"), ("0/3", "b0")] {
        let output = xtask(&["reproduce", "fig1", "figS", "--quick", "--shard", shard, "--out", &dir(name)]);
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    }
    // Made again unchanged: skipped (an interrupted array job resumes where it stopped).
    let again = xtask(&["reproduce", "fig1", "figS", "--quick", "--shard", "1/2", "--out", &dir("a1")]);
    assert!(String::from_utf8_lossy(&again.stderr).contains("[fig1] shard 1/2 unchanged"));
    let merge = |dirs: &[String]| {
        let out = dir("m");
        let args: Vec<&str> =
            ["merge"].into_iter().chain(dirs.iter().map(String::as_str)).chain(["--out", &out]).collect();
        let output = xtask(&args);
        (output.status.code(), String::from_utf8_lossy(&output.stderr).into_owned())
    };
    let (code, stderr) = merge(&[dir("a0")]);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("exactly once"), "{stderr}");
    let (code, stderr) = merge(&[dir("a0"), dir("b0")]);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("not one sharded run"), "{stderr}");
    let (code, stderr) = merge(&[dir("a0"), dir("a0")]);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("exactly once"), "{stderr}");
    // A shard folder that lost its records.
    std::fs::remove_file(root.join("a1/fig1/runs.postcard")).unwrap();
    let (code, stderr) = merge(&[dir("a0"), dir("a1")]);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("[fig1] merge FAILED") && stderr.contains("not shard 1/2"), "{stderr}");
    let (code, stderr) = merge(&[dir("nowhere")]);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("reproduce --shard"), "{stderr}");
    for bad in ["3/3", "1/0", "x", "-1/2"] {
        let output = xtask(&["reproduce", "--quick", "--shard", bad]);
        assert_eq!(output.status.code(), Some(2), "{bad}");
        assert!(String::from_utf8_lossy(&output.stderr).contains("--shard"), "{bad}");
    }
    assert_eq!(xtask(&["merge"]).status.code(), Some(2));
}
