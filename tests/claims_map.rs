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
