//! `gnomon bench silhouettes` (issue 18): on a user's OBJ it checks the exact extractors
//! against each other, writes parseable JSON with every method's time and the plots, and
//! names a bad file.

mod support;

#[test]
fn bench_silhouettes_writes_json_and_plots_for_a_users_mesh() {
    let Some(model) = support::model("suzanne.obj") else {
        return;
    };
    let out = std::env::temp_dir().join(format!("gnomon-bench-{}", std::process::id()));
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_gnomon"))
        .args(["bench", "silhouettes"])
        .arg(&model)
        .args(["--json", "--budget-ms", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let rows: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let rows = rows.as_array().unwrap();
    // Two light kinds times three paths.
    assert_eq!(rows.len(), 6);
    for row in rows {
        assert_eq!(row["mesh"], "suzanne");
        let methods: Vec<&str> = row["ns_per_triangle"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m[0].as_str().unwrap())
            .collect();
        for m in [
            "naive",
            "engine",
            "linear",
            "parallel",
            "hierarchical",
            "incremental",
            "extrude",
            "probe",
            "compute",
        ] {
            assert!(methods.contains(&m), "{m} missing from {methods:?}");
        }
        for m in row["ns_per_triangle"].as_array().unwrap() {
            let ns = m[1].as_f64().unwrap();
            assert!(ns.is_finite() && ns > 0.0, "{m}");
        }
        assert!(row["edges"].as_f64().unwrap() > 0.0);
        assert!(row["loops"].as_f64().unwrap() >= 1.0);
    }
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("silhouettes.json")).unwrap())
            .unwrap();
    assert_eq!(saved.as_array().unwrap().len(), 6);
    for plot in [
        "silhouettes-point.svg",
        "silhouettes-point-vs-probe.svg",
        "silhouettes-directional.svg",
        "silhouettes-directional-vs-probe.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(plot)).unwrap();
        // One mesh: a point per method (a line needs two sizes).
        assert!(svg.starts_with("<svg") && svg.contains("<circle"), "{plot}");
    }
    let _ = std::fs::remove_dir_all(&out);

    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_gnomon"))
        .args(["bench", "silhouettes", "/nonexistent/mesh.obj"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("/nonexistent/mesh.obj"));
}
