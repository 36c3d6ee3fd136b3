//! Per-frame CPU cost of fitting directional shadow maps: focusing, warps and 4 cascades,
//! against the cheapest baseline in the same run, the unfocused scene-box fit.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::Vec3;
use gnomon::aliasing::{camera, scene};
use gnomon::shadowmath::{Fit, FocusOptions, SplitScheme, Warp, fit_cascades, fit_directional};
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("focus");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    let cam = camera((1280, 720));
    let scene = scene();
    let light = Vec3::new(0.2, -0.5, -0.8).normalize();
    let cases: [(&str, Fit, Warp); 6] = [
        ("scene-box", Fit::Scene, Warp::None),
        ("tight", Fit::Tight, Warp::None),
        ("stable", Fit::Stable, Warp::None),
        ("psm", Fit::Tight, Warp::Psm),
        (
            "lispsm",
            Fit::Tight,
            Warp::Lispsm {
                near_override: None,
            },
        ),
        ("tsm", Fit::Tight, Warp::Tsm { focus: 0.5 }),
    ];
    for (name, fit, warp) in cases {
        let o = FocusOptions {
            fit,
            warp,
            resolution: 2048,
        };
        group.bench_function(BenchmarkId::new("single", name), |b| {
            b.iter(|| fit_directional(black_box(&cam), (0.1, 200.0), light, &scene, o).unwrap());
        });
    }
    for (name, warp) in [
        ("4-cascades", Warp::None),
        (
            "4-cascades-lispsm",
            Warp::Lispsm {
                near_override: None,
            },
        ),
    ] {
        let o = FocusOptions {
            fit: Fit::Tight,
            warp,
            resolution: 2048,
        };
        let scheme = SplitScheme::Practical { lambda: 0.75 };
        group.bench_function(BenchmarkId::new("cascades", name), |b| {
            b.iter(|| {
                fit_cascades(black_box(&cam), (0.1, 200.0), 4, &scheme, light, &scene, o).unwrap()
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
