//! The `gnomon` command, run as a process.

use std::path::PathBuf;
use std::process::Command;

mod support;

fn gnomon(args: &[&str]) -> (i32, String, String) {
    gnomon_with(args, &[])
}

/// Runs the command with `env` set, and without XDG_RUNTIME_DIR (as on a headless machine).
fn gnomon_with(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gnomon"))
        .args(args)
        .env_remove("XDG_RUNTIME_DIR")
        .envs(env.iter().copied())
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
fn without_an_adapter_the_default_run_does_its_cpu_part_and_says_what_to_install() {
    // No adapter exists for Metal on this platform: what a machine without GPU drivers sees.
    let no_gpu = [("WGPU_BACKEND", "metal")];
    // The default run is `showcase` with its defaults; a directory of its own keeps it
    // apart from the default-run test running beside it.
    let dir = std::env::temp_dir().join(format!("gnomon-cli-no-gpu-{}", std::process::id()));
    let (code, out, err) = gnomon_with(&["showcase", "--out", dir.to_str().unwrap()], &no_gpu);
    assert_eq!(code, 0, "the CPU part worked: {out}\n{err}");
    let page = std::fs::read_to_string(dir.join("index.html")).expect("a page without GPU rows");
    assert!(
        page.contains("no GPU rows: no GPU adapter"),
        "the page says why"
    );
    assert!(out.contains("reference images"), "{out}");
    assert!(
        out.contains("skipped, no GPU rows: no GPU adapter"),
        "{out}"
    );
    assert!(out.contains("mesa-vulkan-drivers"), "{out}");
    // A command that needs the GPU fails, naming the same fix.
    let (code, _, err) = gnomon_with(&["render", "--size", "32x24"], &no_gpu);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("no GPU adapter") && err.contains("mesa-vulkan-drivers"),
        "{err}"
    );
}

#[test]
fn check_prints_the_bunny_boundary_loops() {
    let Some(bunny) = support::model("stanford-bunny.obj") else {
        return;
    };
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

const TETRAHEDRON: &[u8] =
    b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";

#[test]
fn volume_writes_a_closed_obj_and_prints_statistics() {
    let input = temp_file("tet.obj", TETRAHEDRON);
    let output = input.with_file_name("tet-volume.obj");
    let (code, out, err) = gnomon(&[
        "volume",
        input.to_str().unwrap(),
        "--light",
        "0.2,0.2,5",
        "-o",
        output.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("silhouette: 3 edges in 1 loops"), "{out}");
    assert!(out.contains("(6 sides, 1 near cap, 3 far cap)"), "{out}");
    let volume = gnomon::geometry::load_obj(&output, Default::default()).unwrap();
    let r = gnomon::geometry::MeshReport::new(&volume.mesh, Default::default());
    assert!(r.is_closed() && r.is_oriented(), "{r}");
    assert!(volume.mesh.signed_volume() > 0.0);
}

#[test]
fn volume_rejects_bad_lights_and_reports_lights_inside() {
    let input = temp_file("tet2.obj", TETRAHEDRON);
    let out = input.with_file_name("unused.obj");
    let run = |light: &str| {
        gnomon(&[
            "volume",
            input.to_str().unwrap(),
            "--light",
            light,
            "-o",
            out.to_str().unwrap(),
        ])
    };
    let (code, _, err) = run("1,2");
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = run("0,0,0,0");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("zero direction"), "{err}");
    let (code, _, err) = run("0.1,0.1,0.1");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("inside"), "{err}");
    let (code, _, err) = run("0,0,0");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("lies on face"), "{err}");
    let (code, _, err) = run("-1,-2,-3,0");
    assert_eq!(code, 0, "{err}");
}

#[test]
fn reference_and_compare_round_trip() {
    let dir = std::env::temp_dir().join(format!("gnomon-ref-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let (code, out, err) = gnomon(&[
        "reference",
        "--quantity",
        "hard",
        "--size",
        "64x48",
        "-o",
        d,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("hard: 64x48"), "{out}");
    let (code, _, err) = gnomon(&[
        "reference",
        "--quantity",
        "ao",
        "--size",
        "64x48",
        "--spp",
        "16",
        "-o",
        d,
    ]);
    assert_eq!(code, 0, "{err}");
    let hard = dir.join("hard.raw");
    let ao = dir.join("ao.raw");
    let heat = dir.join("heat.png");
    let (code, out, err) = gnomon(&[
        "compare",
        hard.to_str().unwrap(),
        hard.to_str().unwrap(),
        "--heat-map",
        heat.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("mismatched 0 (0.000%)"), "{out}");
    assert!(heat.exists());
    // Seven receiver pixels flipped: compare must count exactly those seven.
    let mut flipped = gnomon::image_io::read_raw(&hard).expect("raw");
    let receivers: Vec<usize> = (0..flipped.value.len())
        .filter(|&i| flipped.mask[i])
        .step_by(97)
        .take(7)
        .collect();
    assert_eq!(receivers.len(), 7);
    for &i in &receivers {
        flipped.value[i] = 1.0 - flipped.value[i];
    }
    let other = dir.join("flipped.raw");
    gnomon::image_io::write_raw(&other, &flipped).expect("write");
    let (code, out, err) = gnomon(&["compare", hard.to_str().unwrap(), other.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("hard: mismatched 7 ("), "{out}");
    let (code, out, _) = gnomon(&["compare", hard.to_str().unwrap(), ao.to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(out.contains("MAE"), "{out}");
    // Bad input: unknown quantity or view, a file that is not a raw image.
    let (code, _, _) = gnomon(&["reference", "--quantity", "fuzzy", "-o", d]);
    assert_eq!(code, 2);
    let (code, _, err) = gnomon(&["reference", "--view", "nowhere", "--size", "8x8", "-o", d]);
    assert_eq!(code, 1);
    assert!(err.contains("grazing"), "{err}");
    let not_raw = temp_file("not.raw", b"hello");
    let (code, _, err) = gnomon(&["compare", not_raw.to_str().unwrap(), hard.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("bad magic"), "{err}");
}

#[test]
fn bake_ao_writes_ply_and_obj() {
    let input = temp_file("tet-bake.obj", TETRAHEDRON);
    for ext in ["ply", "obj"] {
        let out = input.with_file_name(format!("tet-ao.{ext}"));
        let (code, stdout, err) = gnomon(&[
            "bake-ao",
            input.to_str().unwrap(),
            "--rays",
            "16",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        // A convex mesh occludes nothing at its own vertices.
        assert!(stdout.contains("mean AO 0.0000"), "{stdout}");
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.starts_with(if ext == "ply" { "ply" } else { "# gnomon" }));
    }
    let (code, _, _) = gnomon(&[
        "bake-ao",
        input.to_str().unwrap(),
        "--rays",
        "0",
        "-o",
        "x.ply",
    ]);
    assert_eq!(code, 2);
}

#[test]
fn render_writes_the_shadow_map_picture_and_its_error() {
    if support::skip_requested() {
        support::skipped(
            "render_writes_the_shadow_map_picture_and_its_error",
            "GNOMON_SKIP_GPU=1",
        );
        return;
    }
    let dir = std::env::temp_dir().join(format!("gnomon-render-{}", std::process::id()));
    let png = dir.join("sm.png");
    let raw = dir.join("sm.raw");
    let (code, out, err) = gnomon(&[
        "render",
        "--size",
        "96x72",
        "--resolution",
        "1024",
        "-o",
        png.to_str().unwrap(),
        "--visibility",
        raw.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("shadow map:") && out.contains("away from edges"),
        "{out}"
    );
    assert!(png.exists() && raw.exists());
    let planar = dir.join("planar.png");
    let (code, out, err) = gnomon(&[
        "render",
        "--technique",
        "planar",
        "--size",
        "96x72",
        "-o",
        planar.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("mismatched on the receiver plane"), "{out}");
    assert!(planar.exists());
    for (technique, says) in [
        ("projected-texture", "mismatched on the receiver plane"),
        ("none", "everything is lit"),
    ] {
        let file = dir.join(format!("{technique}.png"));
        let (code, out, err) = gnomon(&[
            "render",
            "--technique",
            technique,
            "--size",
            "96x72",
            "-o",
            file.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains(says), "{technique}: {out}");
        assert!(file.exists());
    }
    let debug = dir.join("cascades.png");
    let (code, out, err) = gnomon(&[
        "render",
        "--cascades",
        "4",
        "--debug",
        "cascade",
        "--size",
        "96x72",
        "-o",
        debug.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("pixels per cascade"), "{out}");
    // The stencil overdraw heat map, with its counts; other techniques have none.
    let overdraw = dir.join("overdraw.png");
    let (code, out, err) = gnomon(&[
        "render",
        "--technique",
        "stencil-volume",
        "--debug",
        "overdraw",
        "--size",
        "96x72",
        "-o",
        overdraw.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("stencil overdraw: ") && out.contains("volume fragments") && overdraw.exists(),
        "{out}"
    );
    let (code, _, err) = gnomon(&["render", "--debug", "overdraw", "--size", "96x72"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("stencil-volume"), "{err}");
    // A G-buffer channel, and SSDO beside its baseline.
    let normals = dir.join("normals.png");
    let (code, out, err) = gnomon(&[
        "render",
        "--debug",
        "gbuffer-normal",
        "--size",
        "96x72",
        "-o",
        normals.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("G-buffer Normal channel") && normals.exists(),
        "{out}"
    );
    let bp = dir.join("bp.png");
    let (code, out, err) = gnomon(&[
        "render",
        "--light",
        "area",
        "--technique",
        "backprojection",
        "--size",
        "96x72",
        "-o",
        bp.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("soft: MAE"), "{out}");
    let (code, _, err) = gnomon(&[
        "render",
        "--light",
        "area",
        "--technique",
        "backprojection",
        "--grid",
        "0",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("backprojection grid 0"), "{err}");
    let ssdo = dir.join("ssdo.png");
    let (code, out, err) = gnomon(&[
        "render",
        "--technique",
        "ssdo",
        "--size",
        "96x72",
        "-o",
        ssdo.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("SSDO 16×4: MAE") && out.contains("baseline SSAO-16 × sky: MAE"),
        "{out}"
    );
    let (code, out, err) = gnomon(&[
        "render",
        "--light",
        "point",
        "--size",
        "96x72",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("shadow map:"), "{out}");
    let (code, _, err) = gnomon(&["render", "--technique", "volumes"]);
    assert_eq!(code, 2);
    assert!(err.contains("invalid value 'volumes'"), "{err}");
    assert!(
        err.contains("stencil-volume"),
        "clap lists the techniques: {err}"
    );
    // Stencil volumes, z-fail with the eye outside: measured and drawn.
    let (code, out, err) = gnomon(&[
        "render",
        "--technique",
        "stencil-volume",
        "--volume-mode",
        "zfail",
        "--cc",
        "--size",
        "96x72",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("stencil volumes:") && out.contains("z-fail)"),
        "{out}"
    );
    let (code, _, err) = gnomon(&[
        "render",
        "--technique",
        "stencil-volume",
        "--extrusion",
        "finite",
        "--extrude-distance=-3",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--extrude-distance"), "{err}");
    for bad in [
        &["render", "--bias", "constant=-1"][..],
        &["render", "--cascades", "9"],
        &["render", "--light", "moon"],
        &["render", "--debug", "x"],
    ] {
        let (code, _, err) = gnomon(bad);
        assert_eq!(code, 2, "{bad:?}: {err}");
    }
    // Cascades of a point light: a clear error, not a picture.
    let (code, _, err) = gnomon(&["render", "--light", "point", "--cascades", "2"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("directional lights only"), "{err}");
}

#[test]
fn scale_runs_the_pipeline_and_refuses_silly_sizes() {
    let (code, out, err) = gnomon(&["scale", "--triangles", "20000"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("| shadow volume (z-fail, infinite) |"),
        "{out}"
    );
    assert!(out.contains("peak heap"), "{out}");
    let (code, _, err) = gnomon(&["scale", "--triangles", "5"]);
    assert_eq!(code, 2);
    assert!(err.contains("--triangles"), "{err}");
}

/// `gnomon bench silhouettes` (issue 18): on a user's OBJ it checks the exact extractors
/// against each other, writes parseable JSON with every method's time and the plots, and
/// names a bad file.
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

/// `--size` says what is wrong with it: too large, empty, not WxH, not numbers.
#[test]
fn a_bad_size_names_its_problem() {
    for (size, says) in [
        ("16385x16385", "larger than 16384 pixels a side"),
        ("0x5", "has an empty side"),
        ("512", "is not WxH"),
        ("5x1.5", "is not a whole number of pixels"),
    ] {
        let (code, _, err) = gnomon(&["render", "--size", size]);
        assert_eq!(code, 2, "{size}: {err}");
        assert!(err.contains(says), "{size}: {err}");
    }
}

/// `gnomon animate` (issue 36): plays the built-in animation through one technique, prints
/// its error, flicker and per-frame times in `render`'s words, and writes every frame's
/// figures; bad counts and a scene without an animation are named.
#[test]
fn animate_plays_the_builtin_animation_and_writes_its_frames() {
    let out = std::env::temp_dir().join(format!("gnomon-animate-{}", std::process::id()));
    let (code, stdout, err) = gnomon(&[
        "animate",
        "--frames",
        "4",
        "--size",
        "64x48",
        "--resolution",
        "512",
        "--fit",
        "stable",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("% mismatched on average") && stdout.contains("flicker"),
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("animation.json")).unwrap()).unwrap();
    let frames = json["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 4);
    assert!(frames[0]["flicker"].is_null() && frames[1]["flicker"].is_number());
    assert!(
        frames
            .iter()
            .all(|f| f["hard"]["mismatch_percent"].is_number())
    );
    assert_eq!(json["against"], "hard");
    let (code, _, err) = gnomon(&["animate", "--frames", "1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--frames"), "{err}");
    let still = temp_file(
        "still.toml",
        concat!(
            "[[mesh]]\nname = \"ball\"\n",
            "procedural = { kind = \"icosphere\", level = 1, radius = 1.0 }\n",
            "[[instance]]\nmesh = \"ball\"\n",
            "[[view]]\nname = \"v\"\neye = [0.0, 2.0, 6.0]\ntarget = [0.0, 0.0, 0.0]\n",
            "[[light]]\ntype = \"directional\"\ndirection = [0.0, -1.0, 0.0]\n",
        )
        .as_bytes(),
    );
    let (code, _, err) = gnomon(&["animate", "--scene", still.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("no animation"), "{err}");
    let (code, _, err) = gnomon(&["animate", "--motion", "wind"]);
    assert_eq!(code, 2, "{err}");
    // The animated picture: 4 frames of technique | reference | error; and the plot.
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(out.join("shadow-map.png")).unwrap(),
    ));
    let reader = decoder.read_info().unwrap();
    assert_eq!(reader.info().animation_control.unwrap().num_frames, 4);
    assert_eq!((reader.info().width, reader.info().height), (3 * 64, 48));
    let svg = std::fs::read_to_string(out.join("shadow-map.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.matches("<polyline").count() == 2,
        "{svg}"
    );
}

/// `gnomon soak` (issue 36): a short soak passes, printing its samples and the growth from
/// --from to the end; bad counts are usage errors.
#[test]
fn soak_runs_frames_and_reports_memory_and_gpu_objects() {
    let (code, stdout, err) = gnomon(&[
        "soak",
        "--frames",
        "120",
        "--loop-frames",
        "30",
        "--every",
        "40",
        "--from",
        "40",
        "--size",
        "48x36",
        "--resolution",
        "256",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("frame    120: resident"), "{stdout}");
    assert!(
        stdout.contains("from frame 40 to 120: resident memory") && stdout.contains("GPU objects"),
        "{stdout}"
    );
    for bad in [["--frames", "0"], ["--tolerance", "-1"]] {
        let (code, _, err) = gnomon(&["soak", bad[0], bad[1]]);
        assert_eq!(code, 2, "{bad:?}: {err}");
    }
}
