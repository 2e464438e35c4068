//! `bucklebot release`: JSON fields, agreement with the elastica steady state, physical beams,
//! one-line errors.

use crate::common::{assert_usage_error, bucklebot, field, json, stdout};
use bucklebot_elastica::{solve_steady, BeamSpec, SteadyConfig, SteadyProblem};
use bucklebot_microbot::MicrobotSpec;

#[test]
fn release_reaches_the_elastica_steady_state() {
    let v = json(&["release", "--force", "40", "--lambda", "0.3", "--json"]);
    for key in [
        "force",
        "lambda",
        "tilt",
        "duration",
        "dt",
        "psi",
        "v_over_vf",
        "psi_steady",
        "v_over_vf_steady",
        "settled",
        "time_to_steady",
        "time_to_steady_s",
        "steps",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {v}");
    }
    let steady = match solve_steady(&SteadyProblem::new(40.0, 0.3), &SteadyConfig::default()) {
        Ok(s) => s,
        Err(e) => panic!("solve_steady: {e}"),
    };
    assert!((field(&v, "psi") - steady.psi).abs() < 1e-4, "{v} vs ψ = {}", steady.psi);
    assert!((field(&v, "psi_steady") - steady.psi).abs() < 1e-12, "{v}");
    assert!((field(&v, "v_over_vf") - steady.v_over_vf).abs() < 1e-4, "{v}");
    let t = field(&v, "time_to_steady");
    assert!(t > 0.0 && t < 1.5, "time to steady {t} T_o within the run of 60/40 T_o");
    assert!((field(&v, "time_to_steady_l_over_vf") - 40.0 * t).abs() < 1e-9);
    assert!(v["time_to_steady_s"].is_null() && v["physical"].is_null(), "{v}");
    assert_eq!(v["settled"].as_bool(), Some(true));
    assert!(field(&v, "steps") >= 100.0);
}

#[test]
fn release_with_a_physical_beam_reports_seconds_and_checks_the_force() {
    let (t_mm, l_mm) = (0.102, 100.0);
    let beam = match BeamSpec::polyester(t_mm * 1e-3, l_mm * 1e-3) {
        Ok(b) => b,
        Err(e) => panic!("{e}"),
    };
    let groups = match MicrobotSpec::paper().groups(beam.length_m, beam.bending_stiffness()) {
        Ok(g) => g,
        Err(e) => panic!("{e}"),
    };
    let args = ["release", "--beam-thickness-mm", "0.102", "--beam-length-mm", "100", "--json"];
    let v = json(&args);
    assert!((field(&v, "force") - groups.force).abs() < 1e-9 * groups.force, "{v}");
    assert!((field(&v, "lambda") - groups.lambda).abs() < 1e-12, "{v}");
    let t_o = field(&v, "t_overdamped_s");
    assert!((t_o - groups.t_overdamped_s).abs() < 1e-9 * t_o);
    let (t, s) = (field(&v, "time_to_steady"), field(&v, "time_to_steady_s"));
    assert!((s - t * t_o).abs() < 1e-9 * s, "{v}");
    // The paper: steady state after about 1 s (Fig. 2a).
    assert!(s > 0.2 && s < 3.0, "time to steady {s} s");
    assert!((field(&v, "psi") - field(&v, "psi_steady")).abs() < 1e-4, "{v}");
    assert!(v["physical"]["groups"]["zeta"].as_f64().is_some_and(|z| z > 10.0), "{v}");
    // A --force within 1 % of the beam's is accepted; a far one is an error.
    let close = format!("{}", groups.force * 1.005);
    let mut with_force = args.to_vec();
    with_force.extend(["--force", &close]);
    let w = json(&with_force);
    assert!((field(&w, "force") - groups.force).abs() < 1e-9 * groups.force);
    let out =
        bucklebot(&["release", "--beam-thickness-mm", "0.102", "--beam-length-mm", "100", "--force", "40"]);
    assert_usage_error(&out, "--force 40 with the beam", "disagrees with the physical beam");
    let out =
        bucklebot(&["release", "--beam-thickness-mm", "0.102", "--beam-length-mm", "100", "--lambda", "0.3"]);
    assert_usage_error(&out, "--lambda 0.3 with the beam", "lambda");
}

#[test]
fn release_text_output_is_readable() {
    let text = stdout(&bucklebot(&["release", "--force", "40", "--lambda", "0.3", "--duration", "20"]));
    assert!(text.contains("ψ =") && text.contains("V/V_f") && text.contains("time to steady"), "{text}");
    let text = stdout(&bucklebot(&["release", "--beam-thickness-mm", "0.191", "--beam-length-mm", "150"]));
    assert!(text.contains("T_o") && text.contains(" s\n"), "{text}");
}

#[test]
fn release_bad_input_is_one_line_with_status_2() {
    let cases: &[(&[&str], &str)] = &[
        (&["release", "--lambda", "0.3"], "--force is required"),
        (&["release", "--force", "40"], "--lambda is required"),
        (&["release", "--force", "0", "--lambda", "0.3"], "force must be finite and > 0"),
        (&["release", "--force", "nan", "--lambda", "0.3"], "force must be finite"),
        (&["release", "--force", "40", "--lambda", "-1"], "lambda must be >= 0"),
        (&["release", "--force", "40", "--lambda", "0.3", "--duration", "-1"], "duration must be"),
        (&["release", "--force", "40", "--lambda", "0.3", "--dt", "0"], "dt must be"),
        (&["release", "--force", "40", "--lambda", "0.3", "--tilt", "0.7"], "tilt"),
        (&["release", "--force", "40", "--lambda", "0.3", "--beam-thickness-mm", "0.1"], "--beam-length-mm"),
        (&["release", "--beam-thickness-mm", "-0.1", "--beam-length-mm", "100"], "beam-thickness-mm must be"),
        (&["release", "--force", "40", "--lambda", "0.3", "--bogus"], "--bogus"),
    ];
    for (args, expect) in cases {
        assert_usage_error(&bucklebot(args), &format!("{args:?}"), expect);
    }
}

/// `dt` is a maximum, not a promise: from 0.005 to 100 ℓ/V_f the release ends on the arch
/// (ψ = 1.3749 at 𝓕 = 40, λ = 0.3), where a fixed step above σ₊Δt ≈ 2 used to damp the buckling
/// away and end on the straight beam with exit 0.
#[test]
fn release_ends_on_the_arch_at_any_dt() {
    for dt in ["0.005", "0.3", "3", "100"] {
        let v = json(&["release", "--force", "40", "--lambda", "0.3", "--dt", dt, "--json"]);
        assert!((field(&v, "psi") - 1.3749).abs() < 1e-3, "dt {dt}: {v}");
        assert!((field(&v, "psi") - field(&v, "psi_steady")).abs() < 1e-6, "dt {dt}: {v}");
    }
}

/// The same for the scenario file of Fig. 2a's release at any `[run] dt`.
#[test]
fn the_release_scenario_ends_on_the_arch_at_any_dt() {
    let source = std::fs::read_to_string(crate::common::scenarios_dir().join("bucklebot-release.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut finals = Vec::new();
    for dt in ["0.0005", "0.05", "3"] {
        let dir = crate::common::scratch(&format!("release-dt-{dt}"));
        let file = dir.join("release.toml");
        let text: String = source
            .lines()
            .map(|l| if l.trim_start().starts_with("dt ") { format!("dt = {dt}") } else { l.to_string() })
            .collect::<Vec<_>>()
            .join("\n");
        std::fs::write(&file, text).unwrap_or_else(|e| panic!("{e}"));
        let out_dir = dir.join("out");
        let out =
            bucklebot(&["simulate", &file.to_string_lossy(), "--out", &out_dir.to_string_lossy(), "--quiet"]);
        assert_eq!(out.status.code(), Some(0), "dt {dt}: {}", String::from_utf8_lossy(&out.stderr));
        let csv = std::fs::read_to_string(out_dir.join("trajectory.csv")).unwrap_or_else(|e| panic!("{e}"));
        let header: Vec<&str> = csv.lines().next().unwrap_or("").split(',').collect();
        let col = header.iter().position(|h| h.starts_with("psi")).unwrap_or_else(|| panic!("{header:?}"));
        let last: Vec<f64> =
            csv.lines().last().unwrap_or("").split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect();
        finals.push(last[col]);
    }
    // 𝓕 = 113, λ = 0.45: the elastica's steady ψ; every dt agrees with it to 1e-3.
    let steady = solve_steady(&SteadyProblem::new(113.07868, 0.45), &SteadyConfig::default())
        .unwrap_or_else(|e| panic!("{e}"));
    for (dt, psi) in ["0.0005", "0.05", "3"].iter().zip(&finals) {
        assert!((psi - steady.psi).abs() < 1e-3, "dt {dt}: ψ = {psi} vs {}", steady.psi);
    }
}

/// A noisy run cannot be error-controlled (its kicks are drawn per fixed step): with a step long
/// enough to damp the buckling away it is refused with status 2 and a message naming the largest
/// safe step, instead of reporting the straight beam as finished. The run starts straight with
/// a weak noise (D_r = 10⁻⁶/s), so that its kicks cannot throw it onto the arch in the first
/// step: with the paper's noise (kicks of 0.55 rad per 0.2 s step) the implicit step lands on
/// the arch's root for most draws (every one of seeds 1–8 and 2024 with `rand_distr`'s normals),
/// and the run, stable there, is not refused: the check guards against a damped instability,
/// not against the step's inaccuracy.
#[test]
fn a_noisy_run_with_a_step_too_long_is_refused() {
    let source = std::fs::read_to_string(crate::common::scenarios_dir().join("bucklebot-noisy.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let dir = crate::common::scratch("noisy-long-dt");
    let file = dir.join("noisy.toml");
    let text: String = source
        .lines()
        .map(|l| {
            let t = l.trim_start();
            if t.starts_with("dt ") {
                "dt = 0.2".to_string()
            } else if t.starts_with("runs ") {
                "runs = 1".to_string()
            } else if t.starts_with("sample_interval ") {
                "sample_interval = 0.2".to_string()
            } else if t.starts_with("tilt ") {
                "tilt = 0.0".to_string()
            } else if t.starts_with("rot_diffusion_per_s ") {
                "rot_diffusion_per_s = 1e-6".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&file, text).unwrap_or_else(|e| panic!("{e}"));
    let out = bucklebot(&[
        "simulate",
        &file.to_string_lossy(),
        "--out",
        &dir.join("out").to_string_lossy(),
        "--quiet",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("[run] dt = 0.2 s is too long") && stderr.contains("use dt <="), "{stderr}");
}

/// Microbots with inertia keep the plain adaptive step (the step control linearises the
/// overdamped equations): a noise-free inertial release runs to its end.
#[test]
fn an_inertial_release_runs_without_step_control() {
    let dir = crate::common::scratch("inertial-release");
    let file = dir.join("inertial.toml");
    let text = "[system]\nkind = \"bucklebot\"\n[dimensionless]\nforce = 40\nlambda = 0.3\ninertia = 0.001\n\
                [run]\nduration = 0.2\n";
    std::fs::write(&file, text).unwrap_or_else(|e| panic!("{e}"));
    let out_dir = dir.join("out");
    let out =
        bucklebot(&["simulate", &file.to_string_lossy(), "--out", &out_dir.to_string_lossy(), "--quiet"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let summary = std::fs::read_to_string(out_dir.join("summary.json")).unwrap_or_else(|e| panic!("{e}"));
    let v: serde_json::Value = serde_json::from_str(&summary).unwrap_or_else(|e| panic!("{e}"));
    assert!(v["run_reports"][0]["control"].is_null(), "{v}");
}
