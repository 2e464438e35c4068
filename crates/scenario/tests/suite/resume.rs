//! Resumable runs: a job stopped at any point and resumed writes byte for byte the files of an
//! uninterrupted job (the wall time in summary.json excepted), in free space (noisy, several
//! runs) and in a world with movable discs (where the factorization carried between steps is
//! part of the checkpoint); a checkpoint of another scenario is refused.

use bucklebot_scenario::{Overrides, RunControl, Scenario, ScenarioError, Status};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

const NOISY: &str =
    "[system]\nkind = \"bucklebot\"\n[dimensionless]\nforce = 40\nlambda = 0.3\nrot_diffusion = 2\n\
[run]\nduration = 0.3\ndt = 5e-4\nnoise = true\nruns = 3\nseed = 11\n\
[output]\nsample_interval = 5e-3\nframe_interval = 0.05\ncheckpoint_interval = 0.04\n";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bucklebot-scenario-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Every file of `dir` (name, contents), summary.json without its wall time.
fn files(dir: &Path) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| {
                    let name = e.file_name().to_string_lossy().into_owned();
                    let text = std::fs::read_to_string(e.path()).unwrap_or_default();
                    let text = if name == "summary.json" {
                        text.lines().filter(|l| !l.contains("wall_time_s")).collect::<Vec<_>>().join("\n")
                    } else {
                        text
                    };
                    (name, text)
                })
                .collect()
        })
        .unwrap_or_default();
    out.sort();
    out
}

/// Runs `scenario` into `dir`, stopping it after `stops[0]` progress reports (over all runs),
/// resumes it stopping again after each further entry of `stops`, then resumes it to its end.
fn stopped_and_resumed(scenario: &Scenario, dir: &Path, stops: &[usize]) -> Status {
    stopped_and(scenario, dir, stops, true)
}

/// [`stopped_and_resumed`] for a job already started in `dir`: every stop is a resume.
fn stopped_and_resumed_from(scenario: &Scenario, dir: &Path, stops: &[usize]) -> Status {
    stopped_and(scenario, dir, stops, false)
}

fn stopped_and(scenario: &Scenario, dir: &Path, stops: &[usize], start: bool) -> Status {
    let mut status = Status::Running;
    for (k, &after) in stops.iter().enumerate() {
        let stop = AtomicBool::new(false);
        let calls = AtomicUsize::new(0);
        let progress = |_run: usize, _fraction: f64| {
            if calls.fetch_add(1, Ordering::SeqCst) + 1 >= after {
                stop.store(true, Ordering::SeqCst);
            }
        };
        let control = RunControl { stop: Some(&stop), progress: Some(&progress), ..RunControl::default() };
        let summary =
            if k == 0 && start { scenario.run(dir, &control) } else { scenario.resume(dir, &control) };
        status = match summary {
            Ok(s) => s.status,
            Err(ScenarioError::Output { reason, .. }) if reason.contains("already finished") => {
                return status
            }
            Err(e) => panic!("{e}"),
        };
    }
    let summary = scenario.resume(dir, &RunControl::default());
    match summary {
        Ok(s) => s.status,
        // Finished already at the last stop: nothing to resume.
        Err(ScenarioError::Output { reason, .. }) if reason.contains("already finished") => status,
        Err(e) => panic!("{e}"),
    }
}

fn reference(scenario: &Scenario, name: &str) -> Vec<(String, String)> {
    let dir = scratch(name);
    let summary = scenario.run(&dir, &RunControl::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.status, Status::Finished);
    let files = files(&dir);
    assert!(!files.iter().any(|(n, _)| n.starts_with("checkpoint")), "checkpoints removed at the end");
    let _ = std::fs::remove_dir_all(&dir);
    files
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    #[test]
    fn a_noisy_job_stopped_anywhere_and_resumed_equals_an_uninterrupted_one(
        first in 1usize..60, second in prop::option::of(1usize..40),
    ) {
        let scenario = Scenario::from_toml_str(NOISY).unwrap_or_else(|e| panic!("{e}"));
        let expected = reference(&scenario, &format!("ref-{first}"));
        let dir = scratch(&format!("stopped-{first}-{second:?}"));
        let stops: Vec<usize> = std::iter::once(first).chain(second).collect();
        let status = stopped_and_resumed(&scenario, &dir, &stops);
        prop_assert_eq!(status, Status::Finished);
        let got = files(&dir);
        let _ = std::fs::remove_dir_all(&dir);
        prop_assert_eq!(got.len(), expected.len());
        for ((name, a), (_, b)) in got.iter().zip(&expected) {
            prop_assert!(a == b, "{} differs after stops at {:?}", name, stops);
        }
    }
}

#[test]
fn a_job_in_a_world_with_discs_resumes_exactly() {
    let worlds = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let overrides = Overrides { duration: Some(0.6), seed: None, vtk: false };
    let scenario = Scenario::from_path_with(worlds.join("bucklebot-discs.toml"), overrides)
        .unwrap_or_else(|e| panic!("{e}"));
    let expected = reference(&scenario, "discs-ref");
    // 0.6 s at the scenario's 2 ms step: 300 steps, 19 chunks of 16 steps; stopped at the 6th
    // and, resumed, at the 5th chunk after that.
    let dir = scratch("discs-stopped");
    let stop = AtomicBool::new(false);
    let calls = AtomicUsize::new(0);
    let progress = |_: usize, _: f64| {
        if calls.fetch_add(1, Ordering::SeqCst) + 1 >= 6 {
            stop.store(true, Ordering::SeqCst);
        }
    };
    let control = RunControl { stop: Some(&stop), progress: Some(&progress), ..RunControl::default() };
    let summary = scenario.run(&dir, &control).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.status, Status::Interrupted);
    // In a world the next step starts from the last step's factorization: the checkpoint keeps it.
    let checkpoint = std::fs::read_to_string(dir.join("checkpoint.json")).unwrap_or_default();
    assert!(
        checkpoint.contains("\"factorization\":[") && checkpoint.contains("\"perm\":["),
        "factorization kept"
    );
    assert_eq!(stopped_and_resumed_from(&scenario, &dir, &[5]), Status::Finished);
    let got = files(&dir);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(got.len(), expected.len());
    for ((name, a), (_, b)) in got.iter().zip(&expected) {
        assert!(a == b, "{name} differs");
    }
}

#[test]
fn a_checkpoint_of_another_scenario_or_a_finished_job_is_refused() {
    let scenario = Scenario::from_toml_str(NOISY).unwrap_or_else(|e| panic!("{e}"));
    let dir = scratch("refused");
    let stop = AtomicBool::new(true);
    let control = RunControl { stop: Some(&stop), ..RunControl::default() };
    let summary = scenario.run(&dir, &control).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.status, Status::Interrupted);
    let other =
        Scenario::from_toml_str(&NOISY.replace("seed = 11", "seed = 12")).unwrap_or_else(|e| panic!("{e}"));
    let e = other.resume(&dir, &RunControl::default()).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("another scenario"), "{e}");
    let summary = scenario.resume(&dir, &RunControl::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.status, Status::Finished);
    let e = scenario.resume(&dir, &RunControl::default()).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("already finished"), "{e}");
    let e = scenario.resume(&scratch("empty"), &RunControl::default()).err();
    assert!(e.is_some_and(|e| e.is_input() && e.to_string().contains("nothing to resume")));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A resume that cannot go on is refused before anything is written, and the checkpoints stay
/// usable: a trajectory cut shorter than its checkpoint says, a folder whose summary is another
/// scenario's (killed before its first checkpoint), a checkpoint interval below a step.
#[test]
fn a_resume_that_cannot_go_on_is_refused_and_keeps_the_checkpoints() {
    let scenario = Scenario::from_toml_str(NOISY).unwrap_or_else(|e| panic!("{e}"));
    let dir = scratch("cut");
    let stop = AtomicBool::new(false);
    let calls = AtomicUsize::new(0);
    let progress = |_: usize, _: f64| {
        if calls.fetch_add(1, Ordering::SeqCst) >= 20 {
            stop.store(true, Ordering::SeqCst);
        }
    };
    let control = RunControl { stop: Some(&stop), progress: Some(&progress), ..RunControl::default() };
    assert_eq!(scenario.run(&dir, &control).map(|s| s.status).ok(), Some(Status::Interrupted));
    let checkpoint = dir.join("checkpoint_run0.json");
    let before = std::fs::read_to_string(&checkpoint).unwrap_or_default();
    let trajectory = dir.join("trajectory_run0.csv");
    let whole = std::fs::read(&trajectory).unwrap_or_default();
    std::fs::write(&trajectory, &whole[..10]).expect("cut");
    let e = scenario.resume(&dir, &RunControl::default()).err();
    assert!(e.as_ref().is_some_and(|e| e.is_input() && e.to_string().contains("fewer than")), "{e:?}");
    assert_eq!(std::fs::read_to_string(&checkpoint).unwrap_or_default(), before, "checkpoint kept");
    // Put the file back: the resume goes on.
    std::fs::write(&trajectory, &whole).expect("restore");
    assert_eq!(scenario.resume(&dir, &RunControl::default()).map(|s| s.status).ok(), Some(Status::Finished));
    // Another scenario in a folder without checkpoints: the summary's fingerprint refuses it.
    let other =
        Scenario::from_toml_str(&NOISY.replace("runs = 3", "runs = 2")).unwrap_or_else(|e| panic!("{e}"));
    let stop = AtomicBool::new(true);
    let dir2 = scratch("other");
    let control = RunControl { stop: Some(&stop), ..RunControl::default() };
    assert_eq!(scenario.run(&dir2, &control).map(|s| s.status).ok(), Some(Status::Interrupted));
    for k in 0..3 {
        let _ = std::fs::remove_file(dir2.join(format!("checkpoint_run{k}.json")));
    }
    let e = other.resume(&dir2, &RunControl::default()).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("another scenario"), "{e}");
    let tiny =
        Scenario::from_toml_str(&NOISY.replace("checkpoint_interval = 0.04", "checkpoint_interval = 1e-300"));
    assert!(tiny.err().is_some_and(|e| e.to_string().contains("shorter than a step")));
    for d in [dir, dir2] {
        let _ = std::fs::remove_dir_all(d);
    }
}
