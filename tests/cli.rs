//! The `gnomon` command, run as a process.

use std::path::PathBuf;
use std::process::Command;

fn gnomon(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gnomon"))
        .args(args)
        .output()
        .expect("gnomon runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn temp_file(name: &str, contents: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gnomon-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    p
}

#[test]
fn the_default_run_reports_the_builtin_meshes() {
    let (code, out, _) = gnomon(&[]);
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("torus knot") && out.contains("closed true"),
        "{out}"
    );
}

#[test]
fn check_prints_the_bunny_boundary_loops() {
    let bunny =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/models/stanford-bunny.obj");
    if !bunny.exists() {
        return;
    }
    let (code, out, err) = gnomon(&["check", bunny.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("closed: no"), "{out}");
    assert!(out.contains("boundary loops: 5"), "{out}");
    assert!(out.contains("loop 0:"), "{out}");
}

#[test]
fn check_json_is_machine_readable() {
    let p = temp_file(
        "tet.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    );
    let (code, out, err) = gnomon(&["check", p.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("valid JSON");
    assert_eq!(v["closed"], true);
    assert_eq!(v["genus"], 0);
    assert_eq!(v["euler_characteristic"], 2);
}

#[test]
fn check_welds_on_request() {
    // Two triangles whose shared edge uses separate vertex copies.
    let p = temp_file(
        "split.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 4 6 5\n",
    );
    let (_, raw, _) = gnomon(&["check", p.to_str().unwrap(), "--json"]);
    let (_, welded, _) = gnomon(&["check", p.to_str().unwrap(), "--json", "--weld", "0"]);
    let raw: serde_json::Value = serde_json::from_str(&raw).unwrap();
    let welded: serde_json::Value = serde_json::from_str(&welded).unwrap();
    assert_eq!(raw["components"], 2);
    assert_eq!(welded["components"], 1);
    assert_eq!(welded["import"]["welded_vertices"], 2);
}

#[test]
fn bad_input_exits_non_zero_with_the_line() {
    let p = temp_file("bad.obj", b"v 0 0 0\nv 1 0 0\nf 1 2 3\n");
    let (code, _, err) = gnomon(&["check", p.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("line 3"), "{err}");
    let (code, _, err) = gnomon(&["check", "/nonexistent/x.obj"]);
    assert_eq!(code, 1);
    assert!(err.contains("cannot read"), "{err}");
    let (code, _, _) = gnomon(&["check", p.to_str().unwrap(), "--weld", "-1"]);
    assert_eq!(code, 2);
}
