//! Sharded jobs (`simulate --shard I/N`, [`Scenario::merge`]): the shards of a job, made in any
//! order, one of them interrupted and resumed, one of them empty, merge into byte for byte the
//! files of the whole job (summary.json's wall time aside); a merge refuses shards that are not
//! the N parts of one job of this scenario, or that have not ended.

use bucklebot_scenario::{Existing, Overrides, RunControl, Scenario, ScenarioError, Shard, Status};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

const NOISY: &str =
    "[system]\nkind = \"bucklebot\"\n[dimensionless]\nforce = 40\nlambda = 0.3\nrot_diffusion = 2\n\
[run]\nduration = 0.2\ndt = 5e-4\nnoise = true\nruns = 3\nseed = 11\n\
[output]\nsample_interval = 5e-3\nframe_interval = 0.05\ncheckpoint_interval = 0.04\n";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bucklebot-shards-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn noisy(seed: Option<u64>) -> Scenario {
    let overrides = Overrides { duration: None, seed, vtk: true };
    Scenario::from_toml_str_with("noisy", NOISY, Path::new("."), overrides).unwrap_or_else(|e| panic!("{e}"))
}

/// Every file under `dir` (relative name, contents), summary.json without its wall time.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())).flatten() {
            let path = entry.path();
            if path.is_dir() {
                walk(root, &path, out);
                continue;
            }
            let name = path.strip_prefix(root).unwrap_or(&path).display().to_string();
            let mut bytes = std::fs::read(&path).unwrap_or_default();
            if name == "summary.json" {
                let text = String::from_utf8_lossy(&bytes).into_owned();
                bytes = text
                    .lines()
                    .filter(|l| !l.contains("wall_time_s"))
                    .collect::<Vec<_>>()
                    .join("\n")
                    .into_bytes();
            }
            out.push((name, bytes));
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

fn shard(index: usize, count: usize) -> Option<Shard> {
    Some(Shard::new(index, count).unwrap_or_else(|| panic!("{index}/{count}")))
}

#[test]
fn shards_made_in_any_order_and_resumed_merge_into_the_whole_job() {
    let scenario = noisy(None);
    let whole = scratch("whole");
    let summary = scenario.run(&whole, &RunControl::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.status, Status::Finished);
    let expected = files(&whole);
    assert!(
        expected.iter().any(|(n, _)| n == "trajectory_run2.csv")
            && expected.iter().any(|(n, _)| n.starts_with("vtk/"))
    );

    // Four shards of three runs (shard 3 has none), made 3, 1, 0, 2; shard 1 stopped after its
    // fourth progress report and resumed (the resume keeps its shard).
    let dirs: Vec<PathBuf> = (0..4).map(|i| scratch(&format!("shard{i}"))).collect();
    for i in [3, 1, 0, 2] {
        let control = RunControl { shard: shard(i, 4), ..RunControl::default() };
        if i == 1 {
            let stop = AtomicBool::new(false);
            let calls = AtomicUsize::new(0);
            let progress = |_: usize, _: f64| {
                if calls.fetch_add(1, Ordering::SeqCst) + 1 >= 4 {
                    stop.store(true, Ordering::SeqCst);
                }
            };
            let stopped = RunControl { stop: Some(&stop), progress: Some(&progress), ..control };
            let summary = scenario.run(&dirs[i], &stopped).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(summary.status, Status::Interrupted);
            assert_eq!(summary.shard, Some([1, 4]));
            // Not ended: a merge refuses it.
            let err = scenario
                .merge(&[dirs[3].clone(), dirs[1].clone()], &scratch("refused"), Existing::Refuse)
                .map(|_| ())
                .unwrap_err();
            assert!(err.to_string().contains("resume it first"), "{err}");
            let summary = scenario.resume(&dirs[i], &RunControl::default()).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(summary.status, Status::Finished);
        } else {
            let summary = scenario.run(&dirs[i], &control).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(summary.status, Status::Finished);
            let runs: Vec<usize> = summary.run_reports.iter().map(|r| r.run).collect();
            assert_eq!(runs, (0..3).filter(|k| k % 4 == i).collect::<Vec<_>>());
        }
    }
    let merged = scratch("merged");
    let order = [dirs[2].clone(), dirs[0].clone(), dirs[3].clone(), dirs[1].clone()];
    let summary = scenario.merge(&order, &merged, Existing::Refuse).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.status, Status::Finished);
    assert_eq!(summary.shard, None);
    let got = files(&merged);
    assert_eq!(
        got.iter().map(|f| &f.0).collect::<Vec<_>>(),
        expected.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for ((name, a), (_, b)) in got.iter().zip(&expected) {
        assert!(a == b, "{name} differs from the whole job's");
    }
    // A folder that holds files is refused, as by a run.
    let again = scenario.merge(&order, &merged, Existing::Refuse).map(|_| ()).unwrap_err();
    assert!(again.to_string().contains("not empty"), "{again}");
    assert!(scenario.merge(&order, &merged, Existing::Overwrite).is_ok());
    assert_eq!(files(&merged), expected);
    for dir in dirs.iter().chain([&whole, &merged]) {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn a_merge_refuses_what_is_not_the_shards_of_one_job() {
    let scenario = noisy(None);
    let dirs: Vec<PathBuf> = (0..2).map(|i| scratch(&format!("bad{i}"))).collect();
    for (i, dir) in dirs.iter().enumerate() {
        let control = RunControl { shard: shard(i, 2), ..RunControl::default() };
        scenario.run(dir, &control).unwrap_or_else(|e| panic!("{e}"));
    }
    // Shard 1 again, stopped at once: interrupted.
    let stopped = scratch("bad-stopped");
    let stop = AtomicBool::new(true);
    let control = RunControl { shard: shard(1, 2), stop: Some(&stop), ..RunControl::default() };
    let summary = scenario.run(&stopped, &control).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.status, Status::Interrupted);
    let out = scratch("bad-out");
    let message = |r: Result<bucklebot_scenario::Summary, ScenarioError>| match r {
        Ok(_) => panic!("merged"),
        Err(e) => e.to_string(),
    };
    let none = message(scenario.merge(&[], &out, Existing::Refuse));
    assert!(none.contains("no shard folders"), "{none}");
    let missing = message(scenario.merge(&dirs[..1], &out, Existing::Refuse));
    assert!(missing.contains("exactly once"), "{missing}");
    let twice = message(scenario.merge(&[dirs[0].clone(), dirs[0].clone()], &out, Existing::Refuse));
    assert!(twice.contains("exactly once"), "{twice}");
    let other = message(noisy(Some(12)).merge(&dirs, &out, Existing::Refuse));
    assert!(other.contains("another scenario"), "{other}");
    let whole = scratch("bad-whole");
    scenario.run(&whole, &RunControl::default()).unwrap_or_else(|e| panic!("{e}"));
    let not_shard = message(scenario.merge(std::slice::from_ref(&whole), &out, Existing::Refuse));
    assert!(not_shard.contains("not a shard"), "{not_shard}");
    let interrupted = message(scenario.merge(&[dirs[0].clone(), stopped.clone()], &out, Existing::Refuse));
    assert!(interrupted.contains("shard 1/2 is interrupted: resume it first"), "{interrupted}");
    // A resume asked for another shard than the job's is refused.
    let control = RunControl { shard: shard(0, 2), ..RunControl::default() };
    let resumed = message(scenario.resume(&stopped, &control));
    assert!(resumed.contains("is shard 1/2, not the shard asked for"), "{resumed}");
    assert!(!out.exists(), "a refused merge wrote {}", out.display());
    assert_eq!(Shard::parse("2/3"), Ok(Shard { index: 2, count: 3 }));
    for bad in ["3/3", "0/0", "1", "a/b", "-1/2"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
    for dir in dirs.iter().chain([&whole, &stopped]) {
        let _ = std::fs::remove_dir_all(dir);
    }
}
