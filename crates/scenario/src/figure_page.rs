//! A figure's folder as one self-contained HTML page (`bucklebot view` on a folder written by
//! `cargo xtask reproduce`).
//!
//! A figure's folder keeps no trajectories (its runs are summarized in its CSV files), so its
//! page is not a player: it shows the figure's title and description, every SVG of the folder
//! inlined, the figure's comparison with the paper (`meta.json` → `comparison`: quantity, ours,
//! the paper's value, the note), each CSV file with its columns, row count and first rows, and the
//! whole `meta.json`. A movie's folder (`movie-s1` … `movie-s4`) links its own player,
//! `movie.html`, beside it. Like the run viewer the page loads nothing: no script, no style sheet
//! and no image from anywhere else.

use crate::error::{Result, ScenarioError};
use serde_json::Value;
use std::fmt::Write as _;
use std::path::Path;

/// First rows of each CSV file shown on the page.
const PREVIEW_ROWS: usize = 5;

fn input(path: &Path, reason: impl Into<String>) -> ScenarioError {
    ScenarioError::Output { path: path.to_path_buf(), reason: reason.into() }
}

/// `text` with the characters HTML gives a meaning escaped.
fn esc(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A value of the comparison table as text: numbers to 4 significant digits, `null` as "—".
fn shown(value: &Value) -> String {
    match value {
        Value::Null => "—".to_string(),
        Value::Number(n) if n.is_i64() || n.is_u64() => n.to_string(),
        Value::Number(n) => match n.as_f64() {
            Some(0.0) => "0".to_string(),
            Some(x) if (x.abs() >= 1e5 || x.abs() < 1e-3) => format!("{x:.3e}"),
            Some(x) => {
                let digits = (4 - 1 - x.abs().log10().floor().max(-3.0) as i32).clamp(0, 6) as usize;
                format!("{x:.digits$}")
            }
            None => n.to_string(),
        },
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// What in an SVG's (lower-cased) text would run a script or load something: `None` if nothing.
///
/// Refused: `<script>`, `<foreignObject>`, `javascript:`, `@import`, an event attribute (`on…=`
/// after white space), and any `href`, `src` or `url(…)` whose target is not inside the page (a
/// `#fragment` or a `data:` URI). This is a check of our own plots, not a sanitizer for hostile
/// files: `bucklebot view` inlines SVGs that `cargo xtask reproduce` wrote.
fn unsafe_in_svg(lower: &str) -> Option<String> {
    for bad in ["<script", "<foreignobject", "javascript:", "@import"] {
        if lower.contains(bad) {
            return Some(bad.to_string());
        }
    }
    let bytes = lower.as_bytes();
    // Event attributes: white space, "on", letters, optional spaces, "=".
    for (i, w) in lower.match_indices("on") {
        let before = i.checked_sub(1).map(|k| bytes[k]);
        if !before.is_some_and(|b| b.is_ascii_whitespace()) {
            continue;
        }
        let rest = &lower[i + w.len()..];
        let name_len = rest.bytes().take_while(u8::is_ascii_alphabetic).count();
        if name_len > 0 && rest[name_len..].trim_start().starts_with('=') {
            return Some(format!("on{}=", &rest[..name_len]));
        }
    }
    // The target of every href=, src= and url(.
    let inside = |target: &str| {
        let t = target.trim_start_matches(['"', '\'', ' ']);
        t.starts_with('#') || t.starts_with("data:")
    };
    for key in ["href", "src"] {
        for (i, _) in lower.match_indices(key) {
            let rest = lower[i + key.len()..].trim_start();
            if let Some(value) = rest.strip_prefix('=') {
                if !inside(value.trim_start()) {
                    return Some(format!(
                        "{key}={}",
                        value.trim_start().chars().take(24).collect::<String>()
                    ));
                }
            }
        }
    }
    for (i, _) in lower.match_indices("url(") {
        let target = &lower[i + 4..];
        if !inside(target) {
            return Some(format!("url({}", target.chars().take(24).collect::<String>()));
        }
    }
    None
}

/// The SVG text of `path`, without an XML prolog, refused if it carries a script or a link to
/// another resource (the page must stay self-contained; see [`unsafe_in_svg`]).
fn svg_of(path: &Path) -> Result<String> {
    let text = std::fs::read_to_string(path).map_err(|e| input(path, format!("cannot read: {e}")))?;
    let start = text.find("<svg").ok_or_else(|| input(path, "holds no <svg> element"))?;
    let svg = &text[start..];
    if let Some(bad) = unsafe_in_svg(&svg.to_ascii_lowercase()) {
        return Err(input(path, format!("holds {bad}…, which a self-contained page cannot inline")));
    }
    Ok(svg.to_string())
}

/// The header, the row count and the first rows of a CSV file.
fn csv_preview(path: &Path) -> Result<(Vec<String>, usize, Vec<Vec<String>>)> {
    let (mut reader, header) = crate::view::csv_with_header(path, true)?;
    let (mut rows, mut first) = (0usize, Vec::new());
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| input(path, format!("row {}: {e}", line + 2)))?;
        if first.len() < PREVIEW_ROWS {
            first.push(record.iter().map(str::to_string).collect());
        }
        rows += 1;
    }
    Ok((header, rows, first))
}

/// The files of the folder, by name, in name order.
fn files(dir: &Path) -> Result<Vec<String>> {
    let entries = std::fs::read_dir(dir).map_err(|e| input(dir, format!("cannot list: {e}")))?;
    let mut names = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| input(dir, format!("cannot list: {e}")))?;
        if entry.file_type().is_ok_and(|t| t.is_file()) {
            names.push(entry.file_name().to_string_lossy().into_owned());
        }
    }
    names.sort();
    Ok(names)
}

const STYLE: &str = "body{font:14px/1.45 system-ui,-apple-system,'Segoe UI',sans-serif;color:#1d2430;\
margin:0 auto;max-width:1400px;padding:16px 24px}h1{font-size:20px;margin:0 0 4px}h2{font-size:16px;\
margin:24px 0 8px}.muted{color:#667085;font-size:12px}figure{margin:12px 0}figure svg{max-width:100%;\
height:auto}figcaption{color:#667085;font-size:12px}table{border-collapse:collapse;margin:6px 0}\
td,th{border:1px solid #d9dce1;padding:3px 8px;vertical-align:top;text-align:left}th{background:#f5f6f8}\
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}pre{background:#f5f6f8;\
padding:8px;overflow-x:auto;font-size:12px}";

/// The page of the figure folder `dir` (see the module).
pub fn figure_html(dir: &Path) -> Result<String> {
    let meta_path = dir.join("meta.json");
    let text =
        std::fs::read_to_string(&meta_path).map_err(|e| input(&meta_path, format!("cannot read: {e}")))?;
    let meta: Value = serde_json::from_str(&text)
        .map_err(|e| input(&meta_path, format!("not a figure's meta.json: {e}")))?;
    if !meta.is_object() {
        return Err(input(&meta_path, "not a figure's meta.json: not a JSON object"));
    }
    let folder = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let name = meta["figure"].as_str().map_or(folder, str::to_string);
    let names = files(dir)?;
    let mut page = String::new();
    let w = &mut page;
    // Writing into a String cannot fail.
    let _ = write!(
        w,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"generator\" \
         content=\"bucklebot view\">\n<title>{} — bucklebot</title>\n<style>{STYLE}</style>\n</head>\n<body \
         data-viewer=\"figure\">\n<h1>{}</h1>\n",
        esc(&name),
        esc(&name)
    );
    if let Some(description) = meta["description"].as_str() {
        let _ = writeln!(w, "<p>{}</p>", esc(description));
    }
    let mut made = format!("made by cargo xtask reproduce {name}");
    if meta["quick"].as_bool() == Some(true) {
        made.push_str(" --quick");
    }
    if let Some(s) = meta["run_time_s"].as_f64() {
        let _ = write!(made, " in {s:.1} s");
    }
    if let Some(git) = meta["git"].as_str().or_else(|| meta["git"]["commit"].as_str()) {
        let _ = write!(made, " at {git}");
    }
    let _ = writeln!(w, "<p class=\"muted\">{}; folder {}</p>", esc(&made), esc(&dir.display().to_string()));
    if names.iter().any(|n| n == "movie.html") {
        let _ = writeln!(
            w,
            "<p>This folder's movie: <a href=\"movie.html\">movie.html</a> plays its runs{}.</p>",
            if names.iter().any(|n| n == "movie.gif") { " (and movie.gif is the same as a GIF)" } else { "" }
        );
    }
    for svg_name in names.iter().filter(|n| n.ends_with(".svg")) {
        let svg = svg_of(&dir.join(svg_name))?;
        let _ = writeln!(w, "<figure>{svg}\n<figcaption>{}</figcaption></figure>", esc(svg_name));
    }
    if let Some(rows) = meta["comparison"].as_array().filter(|r| !r.is_empty()) {
        let _ = writeln!(
            w,
            "<h2>Against the paper</h2>\n<table>\n<tr><th>quantity</th><th>ours</th><th>paper</th><th>paper's \
             value</th><th>note</th></tr>"
        );
        for row in rows {
            let cell = |key: &str| esc(&shown(&row[key]));
            let _ = writeln!(
                w,
                "<tr><td>{}</td><td class=\"num\">{}</td><td>{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
                cell("quantity"),
                cell("ours"),
                cell("paper"),
                cell("paper_value"),
                cell("note")
            );
        }
        let _ = writeln!(w, "</table>");
    }
    let csvs: Vec<&String> = names.iter().filter(|n| n.ends_with(".csv")).collect();
    if !csvs.is_empty() {
        let _ = writeln!(w, "<h2>Data files</h2>");
    }
    for csv_name in csvs {
        let (header, rows, first) = csv_preview(&dir.join(csv_name))?;
        let _ = writeln!(
            w,
            "<h3>{}</h3>\n<p class=\"muted\">{rows} rows; the first {} below</p>\n<table>\n<tr>{}</tr>",
            esc(csv_name),
            first.len(),
            header.iter().map(|h| format!("<th>{}</th>", esc(h))).collect::<String>()
        );
        for record in &first {
            let cells: String = record.iter().map(|c| format!("<td class=\"num\">{}</td>", esc(c))).collect();
            let _ = writeln!(w, "<tr>{cells}</tr>");
        }
        let _ = writeln!(w, "</table>");
    }
    let pretty = serde_json::to_string_pretty(&meta)?;
    let _ = writeln!(
        w,
        "<h2>meta.json</h2>\n<details><summary>every input, parameter and result of the run</summary>\
         <pre>{}</pre></details>\n</body>\n</html>",
        esc(&pretty)
    );
    Ok(page)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn folder(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("bucklebot-figure-page-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// The page holds the folder's SVGs, its comparison rows (escaped), its CSV files' columns and
    /// row counts and its meta.json, and loads nothing from elsewhere.
    #[test]
    fn a_figure_folder_gives_a_self_contained_page_of_its_plots_tables_and_comparison() {
        let dir = folder("page");
        let meta = serde_json::json!({
            "figure": "figX",
            "description": "a test figure",
            "quick": true,
            "run_time_s": 1.25,
            "comparison": [
                {"quantity": "exit time, s", "ours": 30.515000000002647, "paper": "within 25 s",
                 "paper_value": 25.0, "note": "7 of 8 < cap & more"},
                {"quantity": "ratio", "ours": null, "paper": "—", "paper_value": null, "note": ""}
            ],
        });
        std::fs::write(dir.join("meta.json"), serde_json::to_string(&meta).unwrap()).unwrap();
        std::fs::write(
            dir.join("plot.svg"),
            "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"><rect width=\"5\" height=\"5\"/></svg>",
        )
        .unwrap();
        std::fs::write(dir.join("runs.csv"), "run,exit_s\n0,1.5\n1,2.5\n2,\n").unwrap();
        let html = figure_html(&dir).unwrap();
        assert!(html.contains("<h1>figX</h1>") && html.contains("a test figure"), "{html}");
        assert!(html.contains("cargo xtask reproduce figX --quick in 1.2 s"), "{html}");
        assert!(html.contains("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\""));
        assert!(!html.contains("<?xml"), "the prolog is not inlined");
        assert!(html.contains("<td class=\"num\">30.52</td>"), "{html}");
        assert!(html.contains("7 of 8 &lt; cap &amp; more"), "the note is escaped: {html}");
        assert!(html.contains("<th>exit_s</th>") && html.contains("3 rows"), "{html}");
        assert!(html.contains("&quot;figure&quot;: &quot;figX&quot;"), "meta.json is shown: {html}");
        for link in ["src=\"http", "href=\"http", "src='http", "href='http", "url(http", "<script"] {
            assert!(!html.contains(link), "the page holds {link}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    /// An SVG that would load or run something is refused by name, as is a meta.json that is no
    /// JSON object; a movie's folder links its player.
    #[test]
    fn scripts_and_bad_metadata_are_refused_and_a_movie_is_linked() {
        let dir = folder("refused");
        std::fs::write(dir.join("meta.json"), "{\"figure\": \"movie-s9\"}").unwrap();
        std::fs::write(dir.join("movie.html"), "<html></html>").unwrap();
        let html = figure_html(&dir).unwrap();
        assert!(html.contains("<a href=\"movie.html\">movie.html</a>"), "{html}");
        std::fs::write(dir.join("bad.svg"), "<svg><script>alert(1)</script></svg>").unwrap();
        let err = figure_html(&dir).unwrap_err().to_string();
        assert!(err.contains("bad.svg") && err.contains("<script"), "{err}");
        std::fs::remove_file(dir.join("bad.svg")).unwrap();
        std::fs::remove_file(dir.join("movie.html")).unwrap();
        std::fs::write(dir.join("meta.json"), "{\"figure\": \"figY\"}").unwrap();
        std::fs::write(dir.join("meta.json"), "[1, 2]").unwrap();
        let err = figure_html(&dir).unwrap_err().to_string();
        assert!(err.contains("meta.json") && err.contains("not a JSON object"), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Each way an SVG could run a script or load a resource is found; our plots' own markup
    /// (a namespace, fragment links, data URIs, words such as "none" or "font") is not.
    #[test]
    fn every_unsafe_svg_construct_is_found_and_plain_plots_pass() {
        let unsafe_ones = [
            "<svg><script>x</script></svg>",
            "<svg><foreignObject><div/></foreignObject></svg>",
            "<svg><rect onload=\"x()\"/></svg>",
            "<svg><rect\tonclick = 'x()'/></svg>",
            "<svg><a href=\"javascript:x()\"/></svg>",
            "<svg><image href=\"http://host/a.png\"/></svg>",
            "<svg><image xlink:href = 'file:///etc/passwd'/></svg>",
            "<svg><image src=\"//host/a.png\"/></svg>",
            "<svg><use href=\"other.svg#a\"/></svg>",
            "<svg><rect style=\"fill: url('http://host/p')\"/></svg>",
            "<svg><style>@import 'x.css';</style></svg>",
        ];
        for svg in unsafe_ones {
            assert!(unsafe_in_svg(&svg.to_ascii_lowercase()).is_some(), "not found: {svg}");
        }
        let plain =
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\"><defs><clipPath id=\"c\"/></defs>\
            <rect fill=\"none\" font-family=\"sans-serif\" clip-path=\"url(#c)\"/><use href=\"#c\"/>\
            <image href=\"data:image/png;base64,AAAA\"/><text>Long-time exponent on a log axis</text></svg>";
        assert_eq!(unsafe_in_svg(&plain.to_ascii_lowercase()), None);
    }

    #[test]
    fn numbers_are_shown_to_four_significant_digits() {
        let cases = [
            (30.5151, "30.52"),
            (0.0625, "0.06250"),
            (1663.44, "1663"),
            (2.5e6, "2.500e6"),
            (0.0, "0"),
            (-0.875, "-0.8750"),
        ];
        for (x, want) in cases {
            assert_eq!(shown(&serde_json::json!(x)), want, "{x}");
        }
        assert_eq!(shown(&serde_json::json!(16)), "16", "an integer as it is");
    }
}
