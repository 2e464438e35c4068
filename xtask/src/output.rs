//! The shared output writer: one folder per figure, files written atomically (a temporary name in
//! the same folder, then a rename), CSV with a header row, JSON, SVG; and the git state of the tree.

use serde::Serialize;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

/// Boxed error of the xtask (an application: errors are reported, not matched on).
pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// Result with the xtask's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// The workspace root: the parent of this crate's manifest directory.
pub fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().map(Path::to_path_buf).unwrap_or_else(|| manifest.to_path_buf())
}

/// Writes `bytes` to `path` atomically: into a temporary file beside it, flushed to disk, then
/// renamed over `path`. An interrupted run leaves either the old file or the new one, never half
/// of one (at worst a stray `.*.tmp-PID` file).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut file = fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        // Best effort: do not leave the temporary behind.
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// The output folder of one figure; remembers the files written, for `meta.json`.
#[derive(Debug)]
pub struct FigureDir {
    path: PathBuf,
    files: Mutex<Vec<String>>,
}

impl FigureDir {
    /// Creates (if needed) the folder `path`.
    pub fn create(path: PathBuf) -> Result<Self> {
        fs::create_dir_all(&path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
        Ok(Self { path, files: Mutex::new(Vec::new()) })
    }

    /// The folder (for data written by other code, e.g. a scenario's run folder inside it).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The file names written so far, in order.
    pub fn files(&self) -> Vec<String> {
        match self.files.lock() {
            Ok(files) => files.clone(),
            Err(poisoned) => poisoned.into_inner().clone(),
        }
    }

    /// Writes `bytes` to the file `name` of this folder, atomically.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<()> {
        write_atomic(&self.path.join(name), bytes)
            .map_err(|e| format!("cannot write {}: {e}", self.path.join(name).display()))?;
        let mut files = match self.files.lock() {
            Ok(files) => files,
            Err(poisoned) => poisoned.into_inner(),
        };
        if !files.iter().any(|f| f == name) {
            files.push(name.to_string());
        }
        Ok(())
    }

    /// Writes `rows` as CSV to `name`; the header row is the field names of `R`.
    pub fn write_csv<R: Serialize>(&self, name: &str, rows: &[R]) -> Result<()> {
        let mut writer = csv::Writer::from_writer(Vec::new());
        for row in rows {
            writer.serialize(row)?;
        }
        let bytes = writer.into_inner().map_err(|e| format!("CSV {name}: {e}"))?;
        self.write(name, &bytes)
    }

    /// Writes `value` as pretty-printed JSON to `name`.
    pub fn write_json<T: Serialize>(&self, name: &str, value: &T) -> Result<()> {
        let mut bytes = serde_json::to_vec_pretty(value)?;
        bytes.push(b'\n');
        self.write(name, &bytes)
    }

    /// Writes an SVG document to `name`.
    pub fn write_svg(&self, name: &str, svg: &str) -> Result<()> {
        self.write(name, svg.as_bytes())
    }
}

/// The git state of the tree the figures were computed from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct GitInfo {
    /// `git rev-parse HEAD`, or `"unknown"` when git (or the repository) is absent.
    pub commit: String,
    /// Whether `git status --porcelain` reports changes (`None` when unknown).
    pub dirty: Option<bool>,
}

impl GitInfo {
    /// Asks git about the repository at `root`.
    pub fn probe(root: &Path) -> Self {
        let run = |args: &[&str]| -> Option<String> {
            let output = Command::new("git").arg("-C").arg(root).args(args).output().ok()?;
            output.status.success().then(|| String::from_utf8_lossy(&output.stdout).trim().to_string())
        };
        match run(&["rev-parse", "HEAD"]) {
            Some(commit) if !commit.is_empty() => {
                let dirty = run(&["status", "--porcelain"]).map(|s| !s.is_empty());
                Self { commit, dirty }
            }
            _ => Self { commit: "unknown".to_string(), dirty: None },
        }
    }
}

/// FNV-1a of `bytes`, as 16 hex digits.
pub fn fnv_hex(bytes: &[u8]) -> String {
    let hash = bytes
        .iter()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3));
    format!("{hash:016x}")
}

/// A fingerprint of the code the figures are made from: every `.rs` and `Cargo.toml` under
/// `crates/` and `xtask/`, the workspace's `Cargo.toml` and `Cargo.lock`, and `worlds/`, by
/// path and contents (sorted, so the order of the file system does not matter).
pub fn code_fingerprint(root: &Path) -> String {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = fs::read_dir(dir) else { return };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs" || e == "toml") {
                out.push(path);
            }
        }
    }
    let mut files = vec![root.join("Cargo.toml"), root.join("Cargo.lock")];
    for dir in ["crates", "xtask", "worlds"] {
        walk(&root.join(dir), &mut files);
    }
    files.sort();
    let mut all = Vec::new();
    for file in files {
        all.extend_from_slice(file.strip_prefix(root).unwrap_or(&file).to_string_lossy().as_bytes());
        all.push(0);
        all.extend_from_slice(&fs::read(&file).unwrap_or_default());
        all.push(0);
    }
    fnv_hex(&all)
}

/// Puts the folder `new` in place of `target` (the old one, if any, removed): `target` is the
/// old folder or the new one, never a mix.
pub fn replace_dir(new: &Path, target: &Path) -> Result<()> {
    let old = target.with_file_name(format!(
        ".{}.old-{}",
        target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
        std::process::id()
    ));
    if target.exists() {
        fs::rename(target, &old).map_err(|e| format!("cannot move {} aside: {e}", target.display()))?;
    }
    fs::rename(new, target)
        .map_err(|e| format!("cannot put {} in place of {}: {e}", new.display(), target.display()))?;
    let _ = fs::remove_dir_all(&old);
    Ok(())
}

/// Copies the folder `from` (files and sub-folders) to a new folder `to`.
pub fn copy_dir(from: &Path, to: &Path) -> Result<()> {
    fs::create_dir_all(to).map_err(|e| format!("cannot create {}: {e}", to.display()))?;
    for entry in fs::read_dir(from).map_err(|e| format!("cannot read {}: {e}", from.display()))? {
        let entry = entry.map_err(|e| format!("cannot read {}: {e}", from.display()))?;
        let (source, target) = (entry.path(), to.join(entry.file_name()));
        if source.is_dir() {
            copy_dir(&source, &target)?;
        } else {
            fs::copy(&source, &target)
                .map_err(|e| format!("cannot copy {} to {}: {e}", source.display(), target.display()))?;
        }
    }
    Ok(())
}

/// `n` values log-spaced from `lo` to `hi` (both included; `n = 1` gives `[lo]`).
pub use bucklebot_elastica::continuation::log_space as logspace;

/// `n ≥ 2` values evenly spaced from `lo` to `hi` (both included; `n = 1` gives `[lo]`).
pub fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![lo],
        _ => {
            (0..n).map(|i| if i == n - 1 { hi } else { lo + (hi - lo) * i as f64 / (n - 1) as f64 }).collect()
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on failure
mod tests {
    use super::*;

    #[test]
    fn spacing_hits_both_ends() {
        let v = logspace(1.0, 1000.0, 4);
        assert_eq!(v.len(), 4);
        assert_eq!((v[0], v[3]), (1.0, 1000.0));
        assert!((v[1] - 10.0).abs() < 1e-12 && (v[2] - 100.0).abs() < 1e-10);
        assert_eq!(linspace(0.0, 2.0, 5), vec![0.0, 0.5, 1.0, 1.5, 2.0]);
        assert_eq!(linspace(3.0, 4.0, 1), vec![3.0]);
    }

    #[test]
    fn atomic_write_replaces_and_cleans_up() {
        let dir = tempfile::tempdir().unwrap();
        let out = FigureDir::create(dir.path().join("x")).unwrap();
        out.write("a.txt", b"one").unwrap();
        out.write("a.txt", b"two").unwrap();
        assert_eq!(fs::read(out.path.join("a.txt")).unwrap(), b"two");
        assert_eq!(out.files(), vec!["a.txt".to_string()]);
        let names: Vec<_> = fs::read_dir(&out.path).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }

    #[test]
    fn git_outside_a_repository_is_unknown() {
        let dir = tempfile::tempdir().unwrap();
        let info = GitInfo::probe(dir.path());
        assert_eq!(info.commit, "unknown");
        assert_eq!(info.dirty, None);
    }
}
