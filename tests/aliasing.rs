//! The aliasing table's shape, as measured: warps and cascades beat the uniform map.

use gnomon::aliasing::{Setup, lights, rows};

fn p50(rows: &[gnomon::aliasing::Row], name: &str) -> f32 {
    rows.iter()
        .find(|r| r.name == name)
        .and_then(|r| r.stats)
        .unwrap_or_else(|| panic!("{name} measured nothing"))
        .p50
}

#[test]
fn warps_and_cascades_reduce_aliasing() {
    let setup = Setup {
        resolution: 2048,
        size: (256, 192),
        step: 4,
    };
    for (label, dir) in lights() {
        let r = rows(setup, dir);
        let uniform = p50(&r, "uniform, unfocused");
        let focused = p50(&r, "focused");
        assert!(
            focused <= uniform * 1.001,
            "{label}: focused {focused} > uniform {uniform}"
        );
        assert!(p50(&r, "LiSPSM") < focused * 0.5, "{label}");
        assert!(p50(&r, "TSM") < focused * 0.6, "{label}");
        assert!(p50(&r, "4 cascades (λ = 0.75)") < focused * 0.2, "{label}");
        assert!(
            p50(&r, "4 cascades + LiSPSM") <= p50(&r, "4 cascades (λ = 0.75)") * 1.05,
            "{label}"
        );
        // Every row measured the whole ground.
        for row in &r {
            let s = row.stats.expect("measured");
            assert!(s.samples > 1000, "{}: {} samples", row.name, s.samples);
        }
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
