//! `bucklebot view`: the page is self-contained, carries every run, and a real browser renders it
//! without a script error to a picture that is not blank.
//!
//! The browser part needs Chromium (`BUCKLEBOT_CHROMIUM`, else `chromium` or
//! `chromium-browser` on PATH). Without one it is skipped with a message, unless
//! `BUCKLEBOT_REQUIRE_BROWSER=1` (set by `.ci/run`, which installs Chromium): then it fails.

#![allow(clippy::unwrap_used)] // tests may panic on failure

use crate::common::{bucklebot, stdout};
use std::path::{Path, PathBuf};
use std::process::Command;

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bucklebot-view-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn scenario(name: &str) -> String {
    format!("{}/../../scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// `simulate` of scenarios/`name` for `duration` seconds into `out`, quietly.
fn simulate_quiet(name: &str, out: &Path, duration: &str) {
    stdout(&bucklebot(&[
        "simulate",
        &scenario(name),
        "--out",
        out.to_str().unwrap(),
        "--duration",
        duration,
        "--quiet",
    ]));
}

/// `simulate` of the disc room for 1 s, then `view --out`.
fn disc_room_page(name: &str) -> (PathBuf, PathBuf) {
    let dir = temp(name);
    let out = dir.join("D");
    let page = dir.join("v.html");
    simulate_quiet("bucklebot-discs.toml", &out, "1");
    let printed = stdout(&bucklebot(&["view", out.to_str().unwrap(), "--out", page.to_str().unwrap()]));
    assert_eq!(printed.trim(), page.to_str().unwrap());
    (dir, page)
}

#[test]
fn the_page_is_self_contained_and_holds_the_scene() {
    let (dir, page) = disc_room_page("self-contained");
    let html = std::fs::read_to_string(&page).unwrap();
    for link in ["src=\"http", "href=\"http", "src='http", "href='http", "url(http", "@import"] {
        assert!(!html.contains(link), "the page loads {link}…");
    }
    // The room's four walls and 50 discs, two microbots, and the disc positions per frame.
    let start = html.find("const DATA = ").unwrap() + "const DATA = ".len();
    let end = start + html[start..].find(";\n").unwrap();
    let data: serde_json::Value = serde_json::from_str(&html[start..end].replace("<\\/", "</")).unwrap();
    let run = &data["runs"][0];
    assert_eq!(run["scene"]["discs"].as_array().unwrap().len(), 50);
    assert!(run["scene"]["walls"].as_array().unwrap().len() >= 4);
    assert_eq!(run["scene"]["microbots"].as_array().unwrap().len(), 2);
    assert_eq!(run["t"].as_array().unwrap().len(), 51, "0, 0.02, …, 1 s");
    assert_eq!(run["discs"][0].as_array().unwrap().len(), 100);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn view_without_out_writes_view_html_into_the_folder_and_bad_folders_are_usage_errors() {
    let dir = temp("default-out");
    let out = dir.join("D");
    simulate_quiet("single-microbot.toml", &out, "0.5");
    let printed = stdout(&bucklebot(&["view", out.to_str().unwrap()]));
    assert_eq!(Path::new(printed.trim()), out.join("view.html"));
    assert!(out.join("view.html").exists());
    let missing = bucklebot(&["view", dir.join("nothing").to_str().unwrap()]);
    assert_eq!(missing.status.code(), Some(2));
    let err = String::from_utf8_lossy(&missing.stderr);
    assert!(err.contains("summary.json") && err.contains("meta.json") && err.lines().count() == 1, "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A figure's folder (meta.json, an SVG, a CSV; what `cargo xtask reproduce` writes) gives the
/// figure's page in DIR/view.html, self-contained.
#[test]
fn view_of_a_figure_folder_writes_the_figure_page() {
    let dir = temp("figure");
    std::fs::create_dir_all(&dir).unwrap();
    let meta = r#"{"figure": "fig9", "description": "a figure", "comparison": [{"quantity": "q", "ours": 1.5, "paper": "2", "paper_value": 2.0, "note": "n"}]}"#;
    std::fs::write(dir.join("meta.json"), meta).unwrap();
    std::fs::write(
        dir.join("plot.svg"),
        "<svg xmlns=\"http://www.w3.org/2000/svg\"><rect width=\"3\" height=\"3\"/></svg>",
    )
    .unwrap();
    std::fs::write(dir.join("data.csv"), "a,b\n1,2\n").unwrap();
    let printed = stdout(&bucklebot(&["view", dir.to_str().unwrap()]));
    assert_eq!(Path::new(printed.trim()), dir.join("view.html"));
    let html = std::fs::read_to_string(dir.join("view.html")).unwrap();
    assert!(
        html.contains("<h1>fig9</h1>") && html.contains("<rect width=\"3\"") && html.contains("<th>a</th>")
    );
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"));
    std::fs::remove_dir_all(&dir).ok();
}

/// The Chromium to use, if any.
fn chromium() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("BUCKLEBOT_CHROMIUM") {
        return Some(PathBuf::from(path));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|d| ["chromium", "chromium-browser"].map(|n| d.join(n)))
        .find(|p| p.is_file())
}

fn headless(browser: &Path, args: &[&str]) -> std::process::Output {
    // A profile of its own per call: the browser tests run on parallel threads of one process.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let profile = temp(&format!("chromium-profile-{call}"));
    let out = Command::new(browser)
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--window-size=1200,800"])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", browser.display()));
    let _ = std::fs::remove_dir_all(&profile);
    out
}

/// The Chromium of the browser tests, or `None` (the test is then skipped, unless
/// `BUCKLEBOT_REQUIRE_BROWSER=1`, when it fails).
fn browser_or_skip() -> Option<PathBuf> {
    let browser = chromium();
    if browser.is_none() {
        if std::env::var_os("BUCKLEBOT_REQUIRE_BROWSER").is_some_and(|v| v == "1") {
            panic!("BUCKLEBOT_REQUIRE_BROWSER=1 but no Chromium found (install Debian's chromium, or set BUCKLEBOT_CHROMIUM)");
        }
        eprintln!("skipped: no Chromium on PATH (set BUCKLEBOT_CHROMIUM, or install Debian's chromium)");
    }
    browser
}

/// The DOM of `url` after its script ran; the script marks `<body data-viewer="ready">` once it
/// has drawn, `"error"` on any error.
fn ready_dom(browser: &Path, url: &str) -> String {
    let dom = headless(browser, &["--dump-dom", url]);
    let dom = String::from_utf8_lossy(&dom.stdout).into_owned();
    assert!(
        dom.contains("data-viewer=\"ready\""),
        "the viewer's script did not finish: {}",
        &dom[..dom.len().min(600)]
    );
    dom
}

/// A folder of four noisy runs opened side by side (`#side-by-side`): the script finishes in that
/// mode and draws.
#[test]
fn a_headless_browser_renders_runs_side_by_side() {
    let Some(browser) = browser_or_skip() else { return };
    let dir = temp("side-by-side");
    let out = dir.join("D");
    simulate_quiet("bucklebot-noisy.toml", &out, "0.5");
    stdout(&bucklebot(&["view", out.to_str().unwrap()]));
    let url = format!("file://{}#side-by-side", out.join("view.html").display());
    let dom = ready_dom(&browser, &url);
    assert!(dom.contains("data-grid=\"on\""), "not side by side: {}", &dom[..dom.len().min(600)]);
    // The 900 × 800 canvas beside the 300 px side panel holds 2 × 2 panels of 450 × 400: each
    // panel's inside (away from its outline) shows its run, and the selected one (run 0, top
    // left) is outlined in the accent colour.
    let shot = dir.join("grid.png");
    headless(&browser, &[&format!("--screenshot={}", shot.display()), &url]);
    let (pixels, width, channels) = read_png(&shot);
    let at = |x: usize, y: usize| &pixels[(y * width + x) * channels..(y * width + x) * channels + 3];
    for (px0, py0) in [(0, 0), (450, 0), (0, 400), (450, 400)] {
        let inked = (py0 + 24..py0 + 370)
            .flat_map(|y| (px0 + 8..px0 + 442).map(move |x| (x, y)))
            .filter(|&(x, y)| at(x, y).iter().any(|&c| c < 200))
            .count();
        assert!(inked > 300, "the panel at ({px0}, {py0}) is empty: {inked} pixels drawn");
    }
    let edge = at(225, 1);
    assert!(edge[0] > 150 && edge[1] < 110 && edge[2] < 60, "the selected panel is not outlined: {edge:?}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The pixels of a PNG file (row-major), its width and its channels per pixel.
fn read_png(path: &Path) -> (Vec<u8>, usize, usize) {
    let decoder =
        png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).expect("a screenshot")));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (buf, info.width as usize, info.color_type.samples())
}

#[test]
fn a_headless_browser_renders_the_page_without_a_script_error() {
    let Some(browser) = browser_or_skip() else { return };
    let (dir, page) = disc_room_page("browser");
    let url = format!("file://{}", page.display());
    ready_dom(&browser, &url);
    let shot = dir.join("shot.png");
    headless(&browser, &[&format!("--screenshot={}", shot.display()), &url]);
    let (pixels, _, channels) = read_png(&shot);
    // Not blank: many pixels differ from white, in several colours (walls, discs, microbots, beam).
    let mut colours = std::collections::HashSet::new();
    let mut inked = 0usize;
    for p in pixels.chunks(channels) {
        let rgb = (p[0] >> 4, p[1] >> 4, p[2] >> 4);
        colours.insert(rgb);
        if p[0] < 230 || p[1] < 230 || p[2] < 230 {
            inked += 1;
        }
    }
    let total = pixels.len() / channels;
    assert!(inked * 50 > total, "only {inked} of {total} pixels are drawn");
    assert!(colours.len() >= 8, "only {} colours: the scene is not drawn", colours.len());
    std::fs::remove_dir_all(&dir).ok();
}
