//! The aliasing table's shape, as measured: warps and cascades beat the uniform map.

use gnomon::aliasing::{Setup, lights, rows};

fn p50(rows: &[gnomon::aliasing::Row], name: &str) -> f32 {
    rows.iter()
        .find(|r| r.name == name)
        .and_then(|r| r.stats)
        .unwrap_or_else(|| panic!("{name} measured nothing"))
        .p50
}

fn row<'a>(rows: &'a [gnomon::aliasing::Row], name: &str) -> &'a gnomon::aliasing::Row {
    rows.iter()
        .find(|r| r.name == name)
        .unwrap_or_else(|| panic!("no row {name}"))
}

/// `value` within 3% of `expected` (the table is computed on the CPU and deterministic; the
/// margin covers floating-point differences between machines and the table's own
/// 512×384, step-2 sampling against this test's 256×192, step 4).
fn near(what: &str, value: f32, expected: f32) {
    assert!(
        (value / expected - 1.0).abs() <= 0.03,
        "{what}: {value:.3}, BENCHMARKS.md says {expected}"
    );
}

/// The claims of BENCHMARKS.md's aliasing section ("Shadow-map aliasing: focusing, warps,
/// cascades"), as ratios of median aliasing factors. Measured here: behind the camera
/// focused 0.998× uniform, stable 2.57× focused (its sphere rounded up a quarter octave), PSM 2.32×, TSM 2.87×, LiSPSM 7.24×,
/// 4 cascades 9.86×, cascades + LiSPSM 18.8× below focused; duelling frusta: PSM falls back
/// (equal to focused, with the note), LiSPSM 5.37×, TSM 2.60×, cascades + LiSPSM 1.007×
/// plain cascades.
#[test]
fn warps_and_cascades_reduce_aliasing() {
    let setup = Setup {
        resolution: 2048,
        size: (256, 192),
        step: 4,
    };
    let [(behind_label, behind), (duel_label, duel)] = lights();
    assert!(behind_label.contains("behind") && duel_label.contains("duelling"));
    let r = rows(setup, behind);
    let uniform = p50(&r, "uniform, unfocused");
    let focused = p50(&r, "focused");
    assert!(
        focused <= uniform * 1.001,
        "focused {focused} > uniform {uniform}"
    );
    near(
        "stable over tight",
        p50(&r, "focused, stable") / focused,
        2.57,
    );
    near("PSM's cut", focused / p50(&r, "PSM"), 2.3);
    near("TSM's cut", focused / p50(&r, "TSM"), 2.9);
    near("LiSPSM's cut", focused / p50(&r, "LiSPSM"), 7.2);
    near(
        "4 cascades' cut",
        focused / p50(&r, "4 cascades (λ = 0.75)"),
        10.0,
    );
    near(
        "4 cascades + LiSPSM's cut",
        focused / p50(&r, "4 cascades + LiSPSM"),
        19.0,
    );
    assert!(row(&r, "PSM").note.is_empty(), "{}", row(&r, "PSM").note);
    // Every row measured the whole ground.
    for row in &r {
        let s = row.stats.expect("measured");
        assert!(s.samples > 1000, "{}: {} samples", row.name, s.samples);
    }

    let d = rows(setup, duel);
    let focused = p50(&d, "focused");
    // PSM falls back to the focused uniform map, and the diagnostics say why.
    assert_eq!(p50(&d, "PSM"), focused);
    let psm = row(&d, "PSM");
    assert!(
        psm.note.contains("inside the post-perspective body"),
        "{}",
        psm.note
    );
    near("LiSPSM's cut, duelling", focused / p50(&d, "LiSPSM"), 5.4);
    near("TSM's cut, duelling", focused / p50(&d, "TSM"), 2.6);
    near(
        "cascades + LiSPSM against cascades, duelling",
        p50(&d, "4 cascades + LiSPSM") / p50(&d, "4 cascades (λ = 0.75)"),
        1.0,
    );
    for row in &d {
        let s = row.stats.expect("measured");
        assert!(s.samples > 1000, "{}: {} samples", row.name, s.samples);
    }
}

#[test]
fn the_command_prints_both_tables() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gnomon"))
        .args([
            "aliasing",
            "--size",
            "128x96",
            "--step",
            "4",
            "--resolution",
            "1024",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("duelling frusta") && text.contains("| LiSPSM |"),
        "{text}"
    );
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_gnomon"))
        .args(["aliasing", "--size", "12"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

fn stats(
    rows: &[gnomon::aliasing::Row],
    name: &str,
) -> gnomon::shadowmath::aliasing::AliasingStats {
    row(rows, name)
        .stats
        .unwrap_or_else(|| panic!("{name} measured nothing"))
}

/// Issue 19's acceptance, as BENCHMARKS.md's partitioning rows state it: with the light
/// facing the camera, face partitioning + LiSPSM has a lower median and p95 than LiSPSM
/// (2.6× lower median), and at the same total texels lower than 4 cascades + LiSPSM; SDSM
/// cascades beat the fixed practical splits in both, for both lights.
#[test]
fn partitions_beat_their_baselines() {
    let setup = Setup {
        resolution: 2048,
        size: (256, 192),
        step: 4,
    };
    let [(_, behind), (_, duel)] = lights();
    let d = rows(setup, duel);
    let faces = stats(&d, "face partition + LiSPSM");
    let lispsm = stats(&d, "LiSPSM");
    assert!(
        faces.p50 < lispsm.p50 && faces.p95 < lispsm.p95,
        "{faces:?} against {lispsm:?}"
    );
    near(
        "face partition's cut of LiSPSM, duelling",
        lispsm.p50 / faces.p50,
        2.6,
    );
    let equal = stats(&d, "face partition + LiSPSM, 4 maps' texels");
    let cascades = stats(&d, "4 cascades + LiSPSM");
    assert!(
        equal.p50 < cascades.p50 && equal.p95 < cascades.p95,
        "{equal:?} against {cascades:?}"
    );
    assert!(
        row(&d, "face partition + LiSPSM").note.contains("3 parts"),
        "{}",
        row(&d, "face partition + LiSPSM").note
    );
    for r in [rows(setup, behind), d] {
        let sdsm = stats(&r, "SDSM, 4 cascades");
        let fixed = stats(&r, "4 cascades (λ = 0.75)");
        assert!(
            sdsm.p50 < fixed.p50 && sdsm.p95 < fixed.p95,
            "{sdsm:?} against {fixed:?}"
        );
        // Every ground pixel lies in its cascade's map (the bounds come from them).
        assert_eq!(sdsm.not_covered, 0);
    }
}
