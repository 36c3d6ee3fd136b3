//! The main job's report, run as the command: every technique row is on the page, in
//! report.json and in report.md, with the same numbers as the terminal summary; and the page
//! opens in a real browser without a console error.

use gnomon::report::text::{band, percent, ratio, soft};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

mod support;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gnomon-report-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `gnomon showcase --quick --out DIR ARGS`; returns stdout.
fn showcase(dir: &Path, args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_gnomon"))
        .args(["showcase", "--quick", "--out", dir.to_str().unwrap()])
        .args(args)
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .expect("gnomon runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

fn json(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("report.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn text(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file)).unwrap()
}

/// The HTML of one row's article.
fn article<'a>(page: &'a str, id: &str) -> &'a str {
    let start = page
        .find(&format!("id=\"{id}\""))
        .unwrap_or_else(|| panic!("no element {id} on the page"));
    let end = start + page[start..].find("</article>").expect("closed article");
    &page[start..end]
}

#[test]
fn every_technique_row_is_on_the_page_in_the_json_and_the_markdown_with_the_summary_numbers() {
    let gpu = gpu!();
    let dir = temp_dir("rows");
    let stdout = showcase(&dir, &[]);
    let report = json(&dir);
    let page = text(&dir, "index.html");
    let markdown = text(&dir, "report.md");
    let rows = report["rows"].as_array().expect("rows");

    // What the main job prints first: the built-in meshes' topology and the adapter, with
    // its backend. (`gnomon` with no command is this command with its defaults at full
    // size, which .ci/run runs and checks on GL; here it runs quick, on the tests' adapter.)
    assert!(
        stdout.contains("torus knot") && stdout.contains("closed true"),
        "{stdout}"
    );
    assert!(!stdout.contains("XDG_RUNTIME_DIR"), "window-system noise");
    let adapter = stdout
        .lines()
        .find_map(|l| l.trim().strip_prefix("adapter: "))
        .unwrap_or_else(|| panic!("no adapter line: {stdout}"));
    assert!(adapter.contains(", "), "adapter and backend: {adapter}");
    if let Ok(backend) = std::env::var("WGPU_BACKEND") {
        assert!(adapter.ends_with(&backend.to_lowercase()), "{adapter}");
    }
    assert!(!stdout.contains("skipped"), "rows skipped: {stdout}");
    // The volumes' overdraw heat maps, without and with CC culling, with their counts.
    let panels = report["panels"].as_array().expect("panels");
    for file in ["overdraw-auto.png", "overdraw-cc.png"] {
        let panel = panels
            .iter()
            .find(|p| p["image"] == file)
            .unwrap_or_else(|| panic!("no {file} panel"));
        assert_eq!(panel["group"], "volumes", "{panel}");
        assert!(
            panel["text"].as_str().unwrap().contains("volume fragments"),
            "{panel}"
        );
        assert!(
            page.contains(&format!("src=\"{file}\"")),
            "{file} on the page"
        );
    }

    // The In motion group (quick: 12 frames at 128×96, the orbit sets at 30 frames a
    // second): every motion row measured, its APNG beside the page and on it, each set's
    // table and plot, the terminal's and the Markdown's lines.
    let motion = report["motion"].as_array().expect("motion rows");
    let motion_specs = gnomon::report::motion::motion_specs();
    assert_eq!(motion.len(), motion_specs.len());
    for (row, spec) in motion.iter().zip(&motion_specs) {
        assert_eq!(row["name"], spec.name);
        assert!(row["reason"].is_null() && row["failed"] == false, "{row}");
        assert_eq!(
            row["motion"]["frames"].as_array().unwrap().len(),
            12,
            "{row}"
        );
        let file = row["animation"].as_str().unwrap();
        assert!(dir.join(file).is_file(), "{file}");
        assert!(
            page.contains(&format!("src=\"{file}\"")),
            "{file} on the page"
        );
    }
    for (title, short, ..) in gnomon::report::motion::SETS {
        let panel = panels
            .iter()
            .find(|p| p["title"] == *title)
            .unwrap_or_else(|| panic!("no panel {title}"));
        assert_eq!(panel["group"], "in-motion");
        let plot = panel["image"].as_str().unwrap();
        assert!(
            std::fs::read_to_string(dir.join(plot))
                .unwrap()
                .contains("<polyline")
        );
        assert!(
            page.contains(&format!("src=\"{plot}\"")),
            "{plot} on the page"
        );
        assert!(stdout.contains(&format!("{short}: ")), "{short}: {stdout}");
    }
    assert!(
        stdout.contains("In motion (12 frames at 128x96"),
        "{stdout}"
    );
    assert!(markdown.contains("## In motion") && page.contains("id=\"group-inmotion\""));
    // Stable focusing flickers less than tight under the orbit, here too. Measured
    // (lavapipe): tight 3.17%, stable 0.70%.
    let flicker = |name: &str| {
        let row = motion.iter().find(|r| r["name"] == name).unwrap();
        let frames = row["motion"]["frames"].as_array().unwrap();
        let f: Vec<f64> = frames
            .iter()
            .filter_map(|f| f["flicker"].as_f64())
            .collect();
        f.iter().sum::<f64>() / f.len() as f64
    };
    let (tight, stable) = (flicker("512², tight"), flicker("512², stable"));
    assert!(
        stable < 0.5 * tight,
        "stable {stable}% against tight {tight}%"
    );

    // At a glance: every measured row is a marker of each chart of its quantity, linked to
    // its row, at report.json's cost and error, and a row of the summary table.
    let glance = article(&page, "at-a-glance");
    for row in rows.iter().filter(|r| r["status"] == "measured") {
        let name = row["name"].as_str().unwrap();
        let cost = row["cost"]["ratio_to_none"].as_f64().unwrap();
        let figures: Vec<f64> = if row["metrics"].is_object() {
            vec![
                row["metrics"]["away_percent"].as_f64().unwrap(),
                row["metrics"]["band_percent"].as_f64().unwrap(),
            ]
        } else if row["group"] == "soft-shadows" {
            vec![
                row["soft"]["mae"].as_f64().unwrap(),
                row["soft"]["p99"].as_f64().unwrap(),
            ]
        } else {
            vec![row["soft"]["mae"].as_f64().unwrap()]
        };
        // The markers of this row: (cost, error) as the page writes them (serde_json reads
        // floats back to within an ulp or so, hence the tolerance).
        let key = format!(
            "data-row=\"{}\" data-cost=\"",
            gnomon::report::page::escape(name)
        );
        let markers: Vec<(f64, f64)> = glance
            .match_indices(&key)
            .map(|(at, _)| {
                let rest = &glance[at + key.len()..];
                let cost: f64 = rest[..rest.find('"').unwrap()].parse().unwrap();
                let e = &rest[rest.find("data-error=\"").unwrap() + "data-error=\"".len()..];
                (cost, e[..e.find('"').unwrap()].parse().unwrap())
            })
            .collect();
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-300);
        for error in figures {
            assert!(
                markers
                    .iter()
                    .any(|&(c, e)| near(c, cost) && near(e, error)),
                "{name}: no marker at cost {cost}, error {error}: {markers:?}"
            );
        }
        assert!(
            glance.contains(&format!(
                "<tr data-row=\"{}\">",
                gnomon::report::page::escape(name)
            )),
            "{name} is not in the summary table"
        );
    }
    for q in gnomon::report::charts::Quantity::ALL {
        assert!(dir.join(q.file()).is_file(), "{}", q.file());
    }

    // The row table of the code, in order, is the report's.
    let scene = gnomon::scene::builtin::scene(gnomon::scene::builtin::MainLight::Sun);
    let mut camera = scene.views[0].camera;
    if let gnomon::shadowmath::Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = 256.0 / 192.0;
    }
    let specs = gnomon::report::rows(&gpu, &scene, &camera);
    let names: Vec<&str> = rows.iter().map(|r| r["name"].as_str().unwrap()).collect();
    let spec_names: Vec<&str> = specs.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, spec_names);
    // Every technique family of the command has a row.
    for family in <gnomon::args::TechniqueName as clap::ValueEnum>::value_variants() {
        let name = clap::ValueEnum::to_possible_value(family).unwrap();
        assert!(
            rows.iter().any(|r| r["technique"] == name.get_name()),
            "no row for --technique {}",
            name.get_name()
        );
    }
    for row in rows {
        let name = row["name"].as_str().unwrap();
        assert_eq!(row["status"], "measured", "{name}: {row}");
        assert!(!row["caption"].as_str().unwrap().is_empty(), "{name}");
        let c = &row["cost"];
        let times = ratio(c["ratio_to_none"].as_f64().unwrap());
        assert!(c["frame_ms"].as_f64().unwrap() > 0.0, "{name}");
        // Hard rows carry hard metrics, soft rows soft ones: the two numbers each output
        // must show, and the start of the row's Markdown line.
        let (first, second) = if row["soft"].is_null() {
            let m = &row["metrics"];
            (
                percent(m["mismatch_percent"].as_f64().unwrap()),
                percent(m["away_percent"].as_f64().unwrap()),
            )
        } else {
            assert!(row["metrics"].is_null(), "{name}");
            let m = &row["soft"];
            assert!(m["mae"].as_f64().unwrap() < 0.1, "{name}: {m}");
            (
                soft(m["mae"].as_f64().unwrap()),
                band(m["false_lit_percent"].as_f64().unwrap()),
            )
        };
        let (mismatch, away) = (&first, &second);

        // The terminal summary line.
        let line = stdout
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{name}:")))
            .unwrap_or_else(|| panic!("no summary line for {name}:\n{stdout}"));
        for want in [mismatch, away, &times] {
            assert!(line.contains(want.as_str()), "{want} in {line}");
        }
        // The page's article for the row, with every picture on disk.
        let id = format!("row-{}", gnomon::image_io::file_stem(name));
        let html = article(&page, &id);
        for want in [mismatch, away, &times] {
            assert!(html.contains(want.as_str()), "{name}: {want} on the page");
        }
        for (what, file) in row["images"].as_object().expect("images") {
            let file = file.as_str().unwrap();
            assert!(html.contains(&format!("src=\"{file}\"")), "{name}: {what}");
            let bytes = std::fs::metadata(dir.join(file)).map_or(0, |m| m.len());
            assert!(bytes > 100, "{name}: {file} is {bytes} bytes");
        }
        // The Markdown row.
        assert!(
            markdown.contains(&format!("| {name} | {mismatch} |")),
            "{name} in report.md"
        );
        assert!(
            markdown
                .lines()
                .any(|l| l.starts_with(&format!("| {name} |")) && l.contains(&times)),
            "{name}'s frame cost in report.md"
        );
    }
    // Each group has its section, and the groups without GPU rows say what is missing.
    for group in gnomon::report::Group::ALL {
        assert!(
            page.contains(&format!("id=\"{}\"", gnomon::report::page::group_id(group))),
            "{group:?}"
        );
        for missing in group.not_yet() {
            assert!(
                page.contains(&gnomon::report::page::escape(missing)),
                "{missing}"
            );
            assert!(markdown.contains(missing), "{missing}");
        }
    }
    // Every picture the page names exists.
    for src in page.split("src=\"").skip(1) {
        let file = &src[..src.find('"').unwrap()];
        assert!(dir.join(file).is_file(), "the page shows a missing {file}");
    }
    assert!(
        stdout.contains(&format!("wrote {}", dir.join("index.html").display())),
        "{stdout}"
    );
    let backend = adapter.rsplit(", ").next().expect("a backend");
    // The figures are Mesa's software adapters' (lavapipe and llvmpipe GL, the ones CI
    // has): another adapter rasterises and rounds otherwise, and is held by the goal
    // bounds above only, visibly.
    if adapter.starts_with("llvmpipe") && (backend == "vulkan" || backend == "gl") {
        rows_hold_their_figures(rows, backend);
    } else {
        support::skipped(
            &support::test_name(),
            &format!("the report's figures are llvmpipe's and lavapipe's, not {adapter}'s"),
        );
    }
}

/// One held figure of `tests/figures/report-quick.toml`: the value on each backend, the
/// upper bound and, for shares and ratios, the lower one.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Figure {
    vulkan: Option<f64>,
    gl: Option<f64>,
    bound: Option<f64>,
    lower: Option<f64>,
}

#[derive(Debug, serde::Deserialize)]
struct RowFigures {
    name: String,
    kind: String,
    #[serde(flatten)]
    figures: std::collections::BTreeMap<String, Figure>,
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FiguresFile {
    row: Vec<RowFigures>,
}

/// The figures each kind of row must have, so that an entry cannot drop one unseen.
fn required(kind: &str) -> &'static [&'static str] {
    match kind {
        "hard" => &[
            "mismatch_percent",
            "band_percent",
            "away_percent",
            "acne_px",
            "leaks_px",
        ],
        "visibility" | "occlusion" => &["mae", "p99", "shadow_share", "nothing_over_mae"],
        "light" => &["mae", "p99"],
        other => panic!("no row kind {other}"),
    }
}

/// A row's measured value of `key` in report.json.
fn measured(row: &Value, kind: &str, key: &str) -> f64 {
    let m = &row["metrics"];
    let s = &row["soft"];
    let get = |v: &Value| v.as_f64().unwrap_or_else(|| panic!("{key} in {row}"));
    match key {
        "mismatch_percent" | "band_percent" | "away_percent" | "acne_px" | "leaks_px" => {
            get(&m[key])
        }
        "plane_mismatch_percent" => get(&m["plane"]["mismatch_percent"]),
        "mae" | "p99" => get(&s[key]),
        "shadow_share" if kind == "visibility" => 1.0 - get(&s["mean"]),
        "shadow_share" => get(&s["mean"]),
        "nothing_over_mae" if kind == "visibility" => {
            (1.0 - get(&s["reference_mean"])) / get(&s["mae"])
        }
        "nothing_over_mae" => get(&s["reference_mean"]) / get(&s["mae"]),
        other => panic!("no figure {other}"),
    }
}

/// `x` rounded to 3 significant digits, up or down, as `.ci/figures` rounds the upper and
/// lower bounds it writes.
fn round3(x: f64, up: bool) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let scale = 10f64.powi(2 - x.log10().floor() as i32);
    if up {
        (x * scale - 1e-9).ceil() / scale
    } else {
        (x * scale + 1e-9).floor() / scale
    }
}

/// `tests/figures/report-quick.toml`, checked against its rules: every entry has the
/// figures of its kind, and every bound is 1.5× the larger figure (rounded up to 3 digits,
/// or to the next pixel), exactly 0 for a figure of 0 on both backends, and a lower bound is
/// no further than 1/1.5 below the smaller figure.
///
/// # Panics
/// Where a bound is looser than the rules allow or tighter than its own figures.
fn figures_file() -> (std::path::PathBuf, FiguresFile) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/figures/report-quick.toml");
    let file: FiguresFile = toml::from_str(&std::fs::read_to_string(&path).unwrap())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    for entry in &file.row {
        for key in required(&entry.kind) {
            assert!(
                entry.figures.contains_key(*key),
                "{}: no {key} in {}",
                entry.name,
                path.display()
            );
        }
        for (key, f) in &entry.figures {
            let figs: Vec<f64> = [f.vulkan, f.gl].into_iter().flatten().collect();
            assert!(!figs.is_empty(), "{} {key}: no figure", entry.name);
            let hi = figs.iter().copied().fold(f64::MIN, f64::max);
            let lo = figs.iter().copied().fold(f64::MAX, f64::min);
            if let Some(bound) = f.bound {
                let most = if key.ends_with("_px") {
                    (1.5 * hi).ceil()
                } else {
                    round3(1.5 * hi, true)
                };
                assert!(
                    bound >= hi && bound <= most,
                    "{} {key}: bound {bound} for figures {figs:?} (the rule allows {hi} to {most})",
                    entry.name
                );
            }
            if let Some(lower) = f.lower {
                assert!(
                    lower <= lo && lower >= round3(lo / 1.5, false) * (1.0 - 1e-9),
                    "{} {key}: lower bound {lower} for figures {figs:?}",
                    entry.name
                );
            }
            assert!(
                f.bound.is_some() || f.lower.is_some(),
                "{} {key}: no bound",
                entry.name
            );
        }
    }
    (path, file)
}

#[test]
fn the_figures_file_keeps_its_rules() {
    let (path, file) = figures_file();
    assert!(file.row.len() >= 50, "{} rows", file.row.len());
    // A soft row that writes all ones (fully lit), or an occlusion row that writes all
    // zeros, shows no darkness: its shadow share (0) is below every such entry's lower
    // bound, so the report test fails for it.
    for entry in &file.row {
        if let Some(share) = entry.figures.get("shadow_share") {
            assert!(
                share.lower.is_some_and(|l| l > 0.0),
                "{}: a shadow share without a lower bound above 0 in {}",
                entry.name,
                path.display()
            );
        }
    }
}

/// Every measured row of this run is within the bounds of its figures.
///
/// # Panics
/// Where a row has no entry or no figure for this backend, and where a measured value is
/// outside its bounds.
fn rows_hold_their_figures(rows: &[Value], backend: &str) {
    let (path, file) = figures_file();
    let mut failures = Vec::new();
    for row in rows {
        let name = row["name"].as_str().unwrap();
        let entry = file
            .row
            .iter()
            .find(|e| e.name == name)
            .unwrap_or_else(|| panic!("row {name} has no figures in {}", path.display()));
        for (key, f) in &entry.figures {
            let figure = match backend {
                "vulkan" => f.vulkan,
                "gl" => f.gl,
                _ => f.vulkan.or(f.gl),
            };
            assert!(
                figure.is_some(),
                "{name} {key}: no figure for the {backend} backend in {}",
                path.display()
            );
            let value = measured(row, &entry.kind, key);
            let above = f.bound.is_some_and(|b| value > b);
            let below = f.lower.is_some_and(|l| value < l);
            if above || below {
                failures.push(format!(
                    "{name} {key}: {value} on {backend}, figure {figure:?}, bounds {:?} to {:?}",
                    f.lower, f.bound
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "outside their figures' bounds:\n{}",
        failures.join("\n")
    );
}

#[test]
fn a_technique_filter_and_a_scene_file_say_what_they_leave_out() {
    if support::skip_requested() {
        support::skipped(&support::test_name(), "GNOMON_SKIP_GPU=1");
        return;
    }
    let dir = temp_dir("filtered");
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        r#"
[[mesh]]
name = "ground"
procedural = { kind = "slab", half_size = 10.0, resolution = 4, depth = 0.5 }

[[mesh]]
name = "ball"
procedural = { kind = "icosphere", level = 2, radius = 0.75 }

[[instance]]
mesh = "ground"

[[instance]]
mesh = "ball"
translate = [0.0, 1.5, 0.0]

[[view]]
name = "main"
eye = [0.0, 3.0, 7.0]
target = [0.0, 0.5, 0.0]
fov_y_degrees = 50.0
near = 0.1

[[light]]
type = "directional"
direction = [-0.4, -1.0, -0.3]
"#,
    )
    .unwrap();
    let stdout = showcase(
        &dir,
        &[
            "--scene",
            scene.to_str().unwrap(),
            "--techniques",
            "stencil-volume,planar",
            "--size",
            "64x48",
        ],
    );
    let report = json(&dir);
    let rows = report["rows"].as_array().unwrap();
    assert!(!rows.is_empty());
    for row in rows {
        let family = row["technique"].as_str().unwrap();
        assert!(family == "stencil-volume" || family == "planar", "{row}");
        let name = row["name"].as_str().unwrap();
        match (family, row["light"].as_str().unwrap()) {
            // The file's light: measured against the file's reference.
            ("stencil-volume", "scene") => {
                assert_eq!(row["status"], "measured", "{name}");
                assert!(row["metrics"]["mismatch_percent"].as_f64().unwrap() < 1.0);
            }
            // The built-in scene's point light and ground plane: listed with the reason.
            (_, light) => {
                assert_eq!(row["status"], "skipped", "{name} ({light})");
                let reason = row["reason"].as_str().unwrap();
                assert!(reason.contains("built-in scene"), "{name}: {reason}");
                assert!(
                    stdout.contains(&format!("{name}: skipped, {reason}")),
                    "{stdout}"
                );
            }
        }
    }
    let page = text(&dir, "index.html");
    assert!(
        page.contains("Rows not run"),
        "the page lists the skipped rows"
    );
    assert!(report["scene"].as_str().unwrap().ends_with("scene.toml"));
    assert!(report["meshes"].as_array().unwrap().is_empty());
}

/// Chromium, as Debian installs it, or `GNOMON_CHROMIUM`.
fn chromium() -> PathBuf {
    if let Some(p) = std::env::var_os("GNOMON_CHROMIUM") {
        return PathBuf::from(p);
    }
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        if let Some(dir) = std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default())
            .find(|d| d.join(name).is_file())
        {
            return dir.join(name);
        }
    }
    panic!(
        "no Chromium to open the page with: install Debian's `chromium` (apt-get install \
         chromium) or set GNOMON_CHROMIUM"
    );
}

#[test]
#[ignore = "needs Chromium: .ci/run installs Debian's chromium and runs this with --ignored"]
fn the_page_opens_in_headless_chromium_without_a_console_error() {
    if support::skip_requested() {
        support::skipped(&support::test_name(), "GNOMON_SKIP_GPU=1");
        return;
    }
    let browser = chromium();
    // The page the main job wrote (.ci/run names it), or a quick one of our own.
    let dir = match std::env::var_os("GNOMON_REPORT_DIR") {
        Some(d) => PathBuf::from(d),
        None => {
            let dir = temp_dir("browser");
            showcase(&dir, &[]);
            dir
        }
    };
    assert!(
        dir.join("index.html").is_file(),
        "no page in {}",
        dir.display()
    );
    let shot = temp_dir("browser-shot").join("screenshot.png");
    let (width, height) = (1280, 1800);
    let out = Command::new(&browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=5000",
            &format!("--window-size={width},{height}"),
            &format!("--screenshot={}", shot.display()),
        ])
        .arg(format!("file://{}", dir.join("index.html").display()))
        .output()
        .expect("chromium runs");
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{log}");
    // The page logs nothing: a script error, or a picture that did not load (the page's
    // own check), is a console line.
    let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(console.is_empty(), "console output: {console:#?}");
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&shot).expect("a screenshot"),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut pixels).unwrap();
    assert_eq!((info.width, info.height), (width, height));
    // Not blank: many colours, and no one colour on most of the page.
    let channels = info.color_type.samples();
    let mut counts = std::collections::HashMap::new();
    for p in pixels[..info.buffer_size()].chunks_exact(channels) {
        *counts.entry(p[..3].to_vec()).or_insert(0usize) += 1;
    }
    let most = counts.values().max().copied().unwrap_or(0);
    let total = (width * height) as usize;
    assert!(counts.len() > 200, "{} colours", counts.len());
    assert!(
        most < total * 9 / 10,
        "one colour covers {most} of {total} pixels"
    );

    // The summary table sorts: opened at `#sort=cost`, the page's script orders its rows
    // by cost (the DOM after the script ran, as Chromium dumps it).
    let out = Command::new(&browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--virtual-time-budget=5000",
            "--dump-dom",
        ])
        .arg(format!(
            "file://{}#sort=cost",
            dir.join("index.html").display()
        ))
        .output()
        .expect("chromium runs");
    let dom = String::from_utf8_lossy(&out.stdout);
    assert!(
        dom.contains("data-sorted=\"cost up\""),
        "the table was not sorted"
    );
    let table = &dom[dom.find("id=\"summary\"").expect("the summary table")..];
    let costs: Vec<f64> = table[..table.find("</table>").unwrap()]
        .split("<tr data-row=")
        .skip(1)
        .map(|row| {
            let last = row.rfind("data-value=\"").unwrap() + "data-value=\"".len();
            row[last..row[last..].find('"').unwrap() + last]
                .parse()
                .unwrap()
        })
        .collect();
    assert!(costs.len() > 20, "{} rows in the table", costs.len());
    assert!(
        costs.windows(2).all(|w| w[0] <= w[1]),
        "not sorted by cost: {costs:?}"
    );
}
