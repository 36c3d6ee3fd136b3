//! The claims map: README.md and BENCHMARKS.md cite the tests, functions, files and
//! commands their numbers come from, and these tests hold the citations to the code, so
//! that a renamed or deleted test cannot leave a claim standing on nothing.
//!
//! - Every test a document cites (a backticked snake_case name of five words or more) is a
//!   `#[test]` function (or a proptest) of the workspace.
//! - Every other backticked snake_case name of three words or more (`bake_vertex_ao`,
//!   `light_scissor`) is defined or used in the workspace's Rust sources.
//! - Every file a document cites exists (in the project, or the shared models beside it);
//!   `out/` is what the main job writes.
//! - Every section of BENCHMARKS.md with figures in it names how they are reproduced: a
//!   `cargo` or `gnomon` command, a cited test, or a test file.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(name: &str) -> String {
    std::fs::read_to_string(root().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Every `.rs` file of the workspace, outside build outputs.
fn rust_sources() -> Vec<(PathBuf, String)> {
    fn walk(dir: &Path, out: &mut Vec<(PathBuf, String)>) {
        for entry in std::fs::read_dir(dir).unwrap().map(Result::unwrap) {
            let path = entry.path();
            let name = entry.file_name();
            let name = name.to_string_lossy();
            if path.is_dir() {
                if !(name == "target" || name.starts_with('.')) {
                    walk(&path, out);
                }
            } else if name.ends_with(".rs") {
                out.push((path.clone(), std::fs::read_to_string(&path).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(&root(), &mut out);
    assert!(out.len() > 50, "only {} Rust files found", out.len());
    out
}

/// The backticked spans of `text`.
fn code_spans(text: &str) -> Vec<&str> {
    text.split('`').skip(1).step_by(2).collect()
}

fn is_snake(s: &str) -> bool {
    !s.is_empty()
        && s.starts_with(|c: char| c.is_ascii_lowercase())
        && s.chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
}

fn words(s: &str) -> usize {
    s.split('_').filter(|w| !w.is_empty()).count()
}

/// `name` is declared as a function in `source`, as a whole word.
fn declares_fn(source: &str, name: &str) -> bool {
    let needle = format!("fn {name}");
    source.match_indices(&needle).any(|(i, _)| {
        source[i + needle.len()..]
            .chars()
            .next()
            .is_some_and(|c| c == '(' || c == '<' || c.is_whitespace())
    })
}

/// `name` is a test in `source`: a function under `#[test]` (attributes between allowed),
/// or any function of a file with a `proptest!` block.
fn declares_test(source: &str, name: &str) -> bool {
    if !declares_fn(source, name) {
        return false;
    }
    if source.contains("proptest!") {
        return true;
    }
    let lines: Vec<&str> = source.lines().collect();
    lines.iter().enumerate().any(|(k, line)| {
        line.trim_start().starts_with(&format!("fn {name}("))
            && lines[..k]
                .iter()
                .rev()
                .map(|l| l.trim())
                .take_while(|l| l.starts_with("#[") || l.starts_with("//"))
                .any(|l| l == "#[test]")
    })
}

fn contains_word(source: &str, name: &str) -> bool {
    source.match_indices(name).any(|(i, _)| {
        let before = source[..i].chars().next_back();
        let after = source[i + name.len()..].chars().next();
        let part = |c: Option<char>| c.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_');
        !part(before) && !part(after)
    })
}

const DOCUMENTS: [&str; 2] = ["README.md", "BENCHMARKS.md"];

#[test]
fn every_cited_test_and_function_exists() {
    let sources = rust_sources();
    let mut tests = BTreeSet::new();
    let mut names = BTreeSet::new();
    for doc in DOCUMENTS {
        let text = read(doc);
        for span in code_spans(&text) {
            if !is_snake(span) {
                continue;
            }
            match words(span) {
                5.. => tests.insert(span.to_string()),
                3.. => names.insert(span.to_string()),
                _ => false,
            };
        }
    }
    assert!(tests.len() >= 20, "only {} cited tests found", tests.len());
    let missing_tests: Vec<&String> = tests
        .iter()
        .filter(|t| !sources.iter().any(|(_, s)| declares_test(s, t)))
        .collect();
    assert!(
        missing_tests.is_empty(),
        "README.md or BENCHMARKS.md cites tests that do not exist: {missing_tests:?}"
    );
    let missing_names: Vec<&String> = names
        .iter()
        .filter(|n| !sources.iter().any(|(_, s)| contains_word(s, n)))
        .collect();
    assert!(
        missing_names.is_empty(),
        "README.md or BENCHMARKS.md cites names the code does not have: {missing_names:?}"
    );
    println!(
        "{} cited tests and {} cited names, all found",
        tests.len(),
        names.len()
    );
}

#[test]
fn every_cited_file_exists() {
    let extensions = [
        ".rs", ".toml", ".png", ".obj", ".md", ".svg", ".json", ".html",
    ];
    let shared = root().join("../shared");
    let sources = rust_sources();
    let mut checked = 0;
    let mut missing = Vec::new();
    for doc in DOCUMENTS {
        let text = read(doc);
        // Code spans, and the targets of Markdown images and links.
        let mut cited: Vec<String> = code_spans(&text).iter().map(|s| s.to_string()).collect();
        for part in text.split("](").skip(1) {
            if let Some(end) = part.find(')') {
                cited.push(part[..end].to_string());
            }
        }
        for c in cited {
            let c = c.trim();
            let plain = c
                .chars()
                .all(|ch| ch.is_ascii_alphanumeric() || "./_-".contains(ch));
            if !plain || !extensions.iter().any(|e| c.ends_with(e)) || c.starts_with("http") {
                continue;
            }
            checked += 1;
            let generated = c.starts_with("out/") || c.starts_with("/tmp/");
            let found = generated
                || root().join(c).exists()
                || shared.join(c).exists()
                || shared.join("models").join(c).exists()
                // A bare file name: somewhere in the sources.
                || (!c.contains('/')
                    && sources
                        .iter()
                        .any(|(p, _)| p.file_name().is_some_and(|n| n.to_string_lossy() == c)));
            if !found {
                missing.push(format!("{doc}: {c}"));
            }
        }
    }
    assert!(checked >= 20, "only {checked} cited files found");
    assert!(
        missing.is_empty(),
        "cited files that do not exist: {missing:?}"
    );
    println!("{checked} cited files, all found");
}

#[test]
fn every_benchmarks_section_with_figures_names_its_reproduction() {
    let text = read("BENCHMARKS.md");
    let mut sections: Vec<(String, String)> = Vec::new();
    for line in text.lines() {
        if line.starts_with("## ") || line.starts_with("### ") {
            sections.push((line.to_string(), String::new()));
        } else if let Some((_, body)) = sections.last_mut() {
            body.push_str(line);
            body.push('\n');
        }
    }
    assert!(sections.len() >= 20, "{} sections", sections.len());
    let mut bare = Vec::new();
    let mut with_figures = 0;
    for (heading, body) in &sections {
        // A figure: a decimal number.
        let figures = body
            .as_bytes()
            .windows(3)
            .any(|w| w[0].is_ascii_digit() && w[1] == b'.' && w[2].is_ascii_digit());
        if !figures {
            continue;
        }
        with_figures += 1;
        let cites = code_spans(body).iter().any(|s| {
            s.starts_with("cargo ")
                || s.contains("gnomon ")
                || s.contains("cargo run")
                || s.contains("cargo bench")
                || s.contains("cargo test")
                || s.starts_with("tests/")
                || s.contains("/tests/")
                || s.starts_with("benches/")
                || s.contains("/benches/")
                || (is_snake(s) && words(s) >= 5)
        });
        if !cites {
            bare.push(heading.clone());
        }
    }
    assert!(with_figures >= 15, "{with_figures} sections with figures");
    assert!(
        bare.is_empty(),
        "BENCHMARKS.md sections with figures but no command, test or bench: {bare:?}"
    );
}

// --- The claims file: every figure of a mapped section → the test that holds it --------

/// `docs/claims.toml`.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ClaimsFile {
    section: Vec<ClaimSection>,
    #[serde(default)]
    figure: Vec<ClaimFigure>,
}

/// A heading of README.md or BENCHMARKS.md and how far its figures are mapped.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ClaimSection {
    doc: String,
    heading: String,
    /// `mapped` (every number is a figure entry or a listed setting), `timings` (its
    /// numbers are timings, or ratios of timings, with `command`), `no figures`, or
    /// `not yet mapped`.
    status: String,
    /// The numbers of a mapped section that are its configuration, not measurements
    /// (sizes, sample counts, positions), as written.
    #[serde(default)]
    settings: Vec<String>,
    /// What reproduces a timings section's numbers (a code span of the section).
    command: Option<String>,
}

/// One figure of a mapped section.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ClaimFigure {
    doc: String,
    /// Text of the one line of the section that holds the figure.
    line: String,
    /// The figure as written (without its unit).
    figure: String,
    /// The `#[test]` that measures it, or `history` for a figure of an earlier version
    /// that today's code does not reproduce (then `why` says what it was).
    test: String,
    /// Where the bound is written, when not in the test's own file.
    source: Option<String>,
    /// The bound as that file writes it (`1.5 * 0.00045`, `bound = 4.54`), so that a test
    /// loosened past the entry's bounds no longer matches its entry.
    holds: Option<String>,
    /// The bounds the test holds it to, in the figure's units.
    upper: Option<f64>,
    lower: Option<f64>,
    why: Option<String>,
}

/// Each line of a document outside fenced code blocks, raw and as prose: without its code
/// spans (which may run across lines) and link targets, what a reader reads as text.
fn prose_lines(text: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let (mut fenced, mut in_code) = (false, false);
    for line in text.lines() {
        if line.starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        let mut kept = String::new();
        for (i, part) in line.split('`').enumerate() {
            if i > 0 {
                in_code = !in_code;
            }
            if !in_code {
                kept.push_str(part);
                kept.push(' ');
            }
        }
        // Link and image targets.
        let mut prose = String::new();
        let mut rest = kept.as_str();
        while let Some(i) = rest.find("](") {
            prose.push_str(&rest[..=i]);
            rest = rest[i + 2..]
                .find(')')
                .map_or("", |j| &rest[i + 2 + j + 1..]);
        }
        prose.push_str(rest);
        out.push((line.to_string(), prose));
    }
    out
}

/// Sections of a document: (heading, its lines as (raw, prose)).
fn sections(text: &str) -> Vec<(String, Vec<(String, String)>)> {
    let mut out: Vec<(String, Vec<(String, String)>)> = Vec::new();
    for (raw, prose) in prose_lines(text) {
        if raw.starts_with('#') {
            out.push((raw.trim().to_string(), Vec::new()));
        } else if let Some((_, lines)) = out.last_mut() {
            lines.push((raw, prose));
        }
    }
    out
}

/// The numbers of a prose line as written: digits with thousands groups ("26 921"), a
/// fraction and an exponent ("5e-4"); digits glued to a letter or `_` (`R32Float`) are
/// names, not numbers.
fn numbers(line: &str) -> Vec<String> {
    let c: Vec<char> = line.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        if c[i].is_ascii_alphabetic() || c[i] == '_' {
            // A name: skip it whole, digits included.
            while i < c.len() && (c[i].is_ascii_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            continue;
        }
        if !c[i].is_ascii_digit() {
            i += 1;
            continue;
        }
        let start = i;
        while i < c.len() && c[i].is_ascii_digit() {
            i += 1;
        }
        // Thousands: a space then exactly three digits.
        while i + 3 < c.len()
            && c[i] == ' '
            && c[i + 1..i + 4].iter().all(char::is_ascii_digit)
            && !(i + 4 < c.len() && c[i + 4].is_ascii_digit())
        {
            i += 4;
        }
        if i + 1 < c.len() && c[i] == '.' && c[i + 1].is_ascii_digit() {
            i += 1;
            while i < c.len() && c[i].is_ascii_digit() {
                i += 1;
            }
        }
        if i + 1 < c.len() && c[i] == 'e' {
            let mut j = i + 1;
            if j < c.len() && c[j] == '-' {
                j += 1;
            }
            if j < c.len() && c[j].is_ascii_digit() {
                while j < c.len() && c[j].is_ascii_digit() {
                    j += 1;
                }
                i = j;
            }
        }
        let glued_after = i < c.len() && (c[i].is_ascii_alphabetic() && c[i] != 'e' && c[i] != 'x');
        if !glued_after {
            out.push(c[start..i].iter().collect());
        }
    }
    out
}

/// Half a unit of a figure's last printed digit: 0.0005 for "0.000", 0.5 for "0".
fn half_unit(figure: &str) -> f64 {
    let decimals = figure.split_once('.').map_or(0, |(_, f)| f.len());
    0.5 * 10f64.powi(-(decimals as i32))
}

fn figure_value(figure: &str) -> f64 {
    figure
        .replace(' ', "")
        .parse()
        .unwrap_or_else(|e| panic!("figure {figure}: {e}"))
}

#[test]
fn every_figure_of_a_mapped_section_is_held_by_a_test_near_it() {
    let path = root().join("docs/claims.toml");
    let file: ClaimsFile = toml::from_str(&read("docs/claims.toml"))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let sources = rust_sources();
    let mut problems = Vec::new();
    let (mut mapped, mut held, mut unmapped) = (0, 0, 0);
    for doc in DOCUMENTS {
        for (heading, lines) in sections(&read(doc)) {
            let entry = file
                .section
                .iter()
                .find(|s| s.doc == doc && s.heading == heading);
            let Some(entry) = entry else {
                problems.push(format!("{doc}: `{heading}` is not in docs/claims.toml"));
                continue;
            };
            let found: Vec<(usize, String)> = lines
                .iter()
                .enumerate()
                .flat_map(|(k, (_, p))| numbers(p).into_iter().map(move |n| (k, n)))
                .collect();
            match entry.status.as_str() {
                "not yet mapped" => unmapped += found.len(),
                "no figures" => {
                    if !found.is_empty() {
                        problems.push(format!("{doc}: `{heading}` has numbers: {found:?}"));
                    }
                }
                "timings" => {
                    let command = entry.command.as_deref().unwrap_or("");
                    if command.is_empty() || !lines.iter().any(|(l, _)| l.contains(command)) {
                        problems.push(format!(
                            "{doc}: timings of `{heading}` name no command of the section"
                        ));
                    }
                }
                "mapped" => {
                    mapped += 1;
                    for (k, n) in &found {
                        if entry.settings.contains(n) {
                            continue;
                        }
                        let line = &lines[*k].0;
                        let figure = file
                            .figure
                            .iter()
                            .find(|f| f.doc == doc && line.contains(&f.line) && &f.figure == n);
                        if figure.is_none() {
                            problems.push(format!(
                                "{doc}: `{heading}`: {n} on line `{line}` has no figure entry \
                                 and is no setting"
                            ));
                        } else {
                            held += 1;
                        }
                    }
                }
                other => problems.push(format!("{doc}: `{heading}`: no status {other}")),
            }
        }
    }
    for f in &file.figure {
        let all = prose_lines(&read(&f.doc));
        let lines: Vec<&(String, String)> =
            all.iter().filter(|(l, _)| l.contains(&f.line)).collect();
        if lines.len() != 1 {
            problems.push(format!(
                "{}: `{}` is on {} lines, not one",
                f.doc,
                f.line,
                lines.len()
            ));
            continue;
        }
        if !numbers(&lines[0].1).contains(&f.figure) {
            problems.push(format!(
                "{}: the line `{}` has no figure {} (the document says otherwise)",
                f.doc, f.line, f.figure
            ));
        }
        if f.test == "history" {
            if f.why.is_none() {
                problems.push(format!(
                    "{}: history figure {} without why",
                    f.doc, f.figure
                ));
            }
            continue;
        }
        let value = figure_value(&f.figure);
        match (f.lower, f.upper) {
            (None, None) => problems.push(format!("{}: figure {} has no bound", f.doc, f.figure)),
            // A 0 is held exactly: below half a unit of its last printed digit (a count
            // of 0 below 1, "0.000" below 0.0005).
            _ if value == 0.0 && !f.upper.is_some_and(|u| u <= half_unit(&f.figure)) => {
                problems.push(format!(
                    "{}: figure {} must be held exactly (upper at most {}), not {:?}",
                    f.doc,
                    f.figure,
                    half_unit(&f.figure),
                    f.upper
                ));
            }
            _ if value == 0.0 => {}
            (lower, upper) => {
                if upper.is_some_and(|u| u > 2.0 * value || u < value) {
                    problems.push(format!(
                        "{}: figure {} held below {upper:?}: more than 2× it, or below it",
                        f.doc, f.figure
                    ));
                }
                if lower.is_some_and(|l| l < 0.5 * value || l > value) {
                    problems.push(format!(
                        "{}: figure {} held above {lower:?}: under half of it, or above it",
                        f.doc, f.figure
                    ));
                }
            }
        }
        let Some((test_path, test_source)) =
            sources.iter().find(|(_, s)| declares_test(s, &f.test))
        else {
            problems.push(format!(
                "{}: figure {}: no test {}",
                f.doc, f.figure, f.test
            ));
            continue;
        };
        let holder = match &f.source {
            Some(s) => read(s),
            None => test_source.clone(),
        };
        let holds = f.holds.as_deref().unwrap_or_default();
        if holds.is_empty() || !holder.contains(holds) {
            problems.push(format!(
                "{}: figure {}: `{holds}` is not written in {}",
                f.doc,
                f.figure,
                f.source
                    .clone()
                    .unwrap_or_else(|| test_path.display().to_string())
            ));
        }
    }
    println!(
        "{mapped} mapped sections, {held} figures held; {unmapped} numbers in sections not yet \
         mapped"
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_number_reader_reads_figures_as_written() {
    assert_eq!(
        numbers("| 28 944 | 0.045% | 5e-4 | R32Float 2048² 256×192 | x86_64 |"),
        ["28 944", "0.045", "5e-4", "2048", "256", "192"]
    );
    let lines = prose_lines("a `cargo test 12` b ![x](docs/a1.png) 3\nx `--size\n64x48` 5");
    assert_eq!(numbers(&lines[0].1), ["3"]);
    assert_eq!(numbers(&lines[1].1), Vec::<String>::new());
    assert_eq!(numbers(&lines[2].1), ["5"]);
}
