//! End-to-end tests of the `bucklebot` binary: output formats, agreement with the closed forms,
//! and one-line errors with exit status 2 on bad input.

use crate::common::{bucklebot, json, stdout};
use bucklebot_analytic::pinned;

fn field(v: &serde_json::Value, key: &str) -> f64 {
    match v.get(key).and_then(serde_json::Value::as_f64) {
        Some(x) => x,
        None => panic!("field {key} missing or not a number in {v}"),
    }
}

#[test]
fn steady_json_matches_the_pinned_elastica() {
    for force in [12.0, 20.0, 100.0, 1000.0] {
        let f = force.to_string();
        let v = json(&["steady", "--force", &f, "--lambda", "0", "--json"]);
        for key in [
            "force",
            "lambda",
            "mode",
            "psi",
            "v_over_vf",
            "width",
            "iterations",
            "buckled",
            "end_moment",
            "residual",
            "round_off_stops",
        ] {
            assert!(v.get(key).is_some(), "missing {key} in {v}");
        }
        let exact = match pinned::steady(force, 1) {
            Ok(e) => e,
            Err(e) => panic!("pinned::steady({force}): {e}"),
        };
        assert!((field(&v, "psi") - exact.psi).abs() < 1e-9, "𝓕 = {force}: {v} vs {exact:?}");
        assert!((field(&v, "v_over_vf") - exact.v_over_vf).abs() < 1e-9);
        assert!((field(&v, "width") - exact.width).abs() < 1e-9);
        assert_eq!(v.get("buckled").and_then(serde_json::Value::as_bool), Some(true));
        assert_eq!(v.get("mode").and_then(serde_json::Value::as_u64), Some(1));
        assert!(field(&v, "iterations") >= 1.0);
    }
}

#[test]
fn steady_below_onset_is_straight() {
    let v = json(&["steady", "--force", "5", "--lambda", "0", "--json"]);
    assert!(field(&v, "psi").abs() <= 0.0 && (field(&v, "width") - 1.0).abs() <= 0.0);
    assert_eq!(v.get("buckled").and_then(serde_json::Value::as_bool), Some(false));
}

#[test]
fn steady_text_output_is_readable() {
    let text = stdout(&bucklebot(&["steady", "--force", "100", "--lambda", "0.3"]));
    assert!(text.contains("ψ =") && text.contains("V/V_f") && text.contains("w/ℓ"), "{text}");
    assert!(text.lines().count() >= 4 && text.lines().count() <= 10, "{text}");
}

#[test]
fn critical_at_zero_lambda_is_euler() {
    let v = json(&["critical", "--lambda", "0", "--json"]);
    let pi2 = std::f64::consts::PI.powi(2);
    assert!((field(&v, "critical_force") - pi2).abs() < 1e-10, "{v}");
    assert!((field(&v, "critical_force_discrete") - pi2).abs() < 1e-8, "{v}");
    assert!(field(&v, "lambda").abs() <= 0.0);
    let v = json(&["critical", "--lambda", "0.3", "--json"]);
    assert!((field(&v, "critical_force") - 5.9531).abs() < 5e-5, "{v}");
    assert!((field(&v, "critical_force_discrete") - field(&v, "critical_force")).abs() < 1e-8, "{v}");
}

#[test]
fn sweep_prints_csv_with_monotone_psi() {
    let text =
        stdout(&bucklebot(&["sweep", "--lambda", "0.3", "--from", "1", "--to", "1000", "--points", "200"]));
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("force,psi,v_over_vf,width"));
    let rows: Vec<Vec<f64>> =
        lines.map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap_or(f64::NAN)).collect()).collect();
    assert_eq!(rows.len(), 200);
    assert!(rows.iter().all(|r| r.len() == 4 && r.iter().all(|x| x.is_finite())), "{text}");
    assert!((rows[0][0] - 1.0).abs() < 1e-12 && (rows[199][0] - 1000.0).abs() < 1e-9);
    for w in rows.windows(2) {
        assert!(w[1][0] > w[0][0], "forces not increasing");
        assert!(w[1][1] >= w[0][1], "ψ not monotone: {:?} then {:?}", w[0], w[1]);
    }
    assert!(rows[0][1].abs() <= 0.0, "straight below onset");
    assert!(rows[199][1] > 1.3, "high force arch");
}

#[test]
fn sweep_at_zero_lambda_matches_the_pinned_elastica() {
    let text =
        stdout(&bucklebot(&["sweep", "--lambda", "0", "--from", "10", "--to", "1000", "--points", "50"]));
    for line in text.lines().skip(1) {
        let r: Vec<f64> = line.split(',').map(|x| x.parse::<f64>().unwrap_or(f64::NAN)).collect();
        let exact = match pinned::steady(r[0], 1) {
            Ok(e) => e,
            Err(e) => panic!("pinned::steady({}): {e}", r[0]),
        };
        assert!((r[1] - exact.psi).abs() < 1e-9, "{line} vs {exact:?}");
    }
}

/// Bad input: status 2, exactly one line on stderr, nothing on stdout, no panic.
fn assert_usage_error(args: &[&str], expect: &str) {
    crate::common::assert_usage_error(&bucklebot(args), &format!("{args:?}"), expect);
}

#[test]
fn bad_input_is_one_line_with_status_2() {
    let cases: &[(&[&str], &str)] = &[
        (&["steady", "--force", "-1", "--lambda", "0"], "force must be >= 0"),
        (&["steady", "--force", "-1e3", "--lambda", "0", "--json"], "force must be >= 0"),
        (&["steady", "--force", "nan", "--lambda", "0"], "force must be finite"),
        (&["steady", "--force", "inf", "--lambda", "0"], "force must be finite"),
        (&["steady", "--force", "10", "--lambda", "-0.5"], "lambda must be >= 0"),
        (&["steady", "--force", "10", "--lambda", "0", "--mode", "0"], "mode must be"),
        (&["steady", "--force", "10", "--lambda", "0", "--mode", "-2"], "mode must be"),
        (&["steady", "--force", "abc", "--lambda", "0"], "abc"),
        (&["steady", "--force", "10"], "--lambda"),
        (&["steady", "--force", "--lambda", "0"], "--force"),
        (&["steady", "--force", "10", "--lambda", "0", "--bogus"], "--bogus"),
        (&["steady", "--force"], "--force"),
        (&["critical", "--lambda", "-1"], "lambda must be >= 0"),
        (&["critical", "--lambda", "nan", "--json"], "lambda must be finite"),
        (&["critical"], "--lambda"),
        (
            &["sweep", "--lambda", "0", "--from", "0", "--to", "10", "--points", "5"],
            "from must be finite and > 0",
        ),
        (
            &["sweep", "--lambda", "0", "--from", "1", "--to", "-10", "--points", "5"],
            "to must be finite and > 0",
        ),
        (&["sweep", "--lambda", "0", "--from", "1", "--to", "10", "--points", "1"], "points must be"),
        (&["sweep", "--lambda", "0", "--from", "1", "--to", "10", "--points", "-4"], "points must be"),
        (&["sweep", "--lambda", "0", "--from", "1", "--to", "10"], "--points"),
        (&["sweep", "--lambda", "-1", "--from", "1", "--to", "10", "--points", "3"], "lambda must be >= 0"),
        (&["frobnicate"], "frobnicate"),
        (&[], "subcommand"),
    ];
    for (args, expect) in cases {
        assert_usage_error(args, expect);
    }
}

#[test]
fn help_goes_to_stdout_with_status_0() {
    let out = bucklebot(&["--help"]);
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stdout).contains("steady"));
}
