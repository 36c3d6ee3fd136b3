//! The same rows on both of Mesa's software adapters in one process: llvmpipe through GL and
//! lavapipe (Vulkan) must give the same hard-shadow error, row for row, within a stated
//! tolerance. Needs both backends: where one is missing the test is a printed, counted skip,
//! and `GNOMON_REQUIRE_BOTH_BACKENDS=1` (set by `.ci/run` once lavapipe is installed) turns
//! that skip into a failure.

mod support;

use gnomon::scene::builtin::{MainLight, scene};
use gnomon_gpu::{GpuContext, wgpu};

const SIZE: (u32, u32) = (256, 192);

/// Per row, two backends may differ by at most this many mismatched pixels, plus 0.1% of
/// the row's count. Away from acne the rows are identical (measured: 0 px on all but one);
/// the unbiased row's acne is depth rounding noise, and GL's depth path rounds differently
/// (measured: 11705 vs 11700 acne pixels, 0.04%).
const SLACK_PIXELS: usize = 8;

fn context(backends: wgpu::Backends) -> Option<GpuContext> {
    GpuContext::new_headless_on(backends).ok()
}

#[test]
fn gl_and_vulkan_give_the_same_error_on_every_row() {
    if support::skip_requested() {
        support::skipped(&support::test_name(), "GNOMON_SKIP_GPU=1");
        return;
    }
    let (Some(vk), Some(gl)) = (context(wgpu::Backends::VULKAN), context(wgpu::Backends::GL))
    else {
        let why = "needs both a Vulkan and a GL adapter";
        let required = std::env::var("GNOMON_REQUIRE_BOTH_BACKENDS").is_ok_and(|v| v == "1");
        assert!(
            !required,
            "GNOMON_REQUIRE_BOTH_BACKENDS=1, but the test {why}"
        );
        support::skipped(&support::test_name(), why);
        return;
    };
    assert_eq!(vk.adapter_info().backend, wgpu::Backend::Vulkan);
    assert_eq!(gl.adapter_info().backend, wgpu::Backend::Gl);
    let sun = scene(MainLight::Sun);
    let camera = sun.views[0].camera;
    let reference = gnomon::measure::hard::hard_reference(&sun, &camera, SIZE).expect("reference");
    let mut compared = 0;
    for (name, settings) in gnomon::report::default_rows(&vk, &sun, &camera) {
        let on = |gpu: &GpuContext| {
            gnomon::measure::hard::measure_shadow_map(
                gpu, &sun, &camera, SIZE, &settings, &reference,
            )
            .unwrap_or_else(|e| panic!("{name} on {}: {e}", gpu.describe()))
            .metrics
        };
        let (a, b) = (on(&vk), on(&gl));
        let slack = SLACK_PIXELS + a.mismatched / 1000;
        eprintln!(
            "{name:>28}: vulkan {} / {} away, gl {} / {} away",
            a.mismatched, a.away_mismatched, b.mismatched, b.away_mismatched
        );
        assert!(
            a.mismatched.abs_diff(b.mismatched) <= slack
                && a.away_mismatched.abs_diff(b.away_mismatched) <= slack,
            "{name}: vulkan {a:?}\ngl {b:?}"
        );
        compared += 1;
    }
    for (name, light) in [("point", MainLight::Point), ("spot", MainLight::Spot)] {
        let lit = scene(light);
        let view = lit.view(Some("overview")).expect("overview").camera;
        let reference =
            gnomon::measure::hard::hard_reference(&lit, &view, SIZE).expect("reference");
        let settings = gnomon_gpu::ShadowMapSettings::default();
        let [a, b] = [&vk, &gl].map(|g| {
            gnomon::measure::hard::measure_shadow_map(g, &lit, &view, SIZE, &settings, &reference)
                .unwrap_or_else(|e| panic!("{name} light: {e}"))
                .metrics
        });
        eprintln!("{name:>28}: vulkan {}, gl {}", a.mismatched, b.mismatched);
        assert!(
            a.mismatched.abs_diff(b.mismatched) <= SLACK_PIXELS,
            "{name}: {a:?} {b:?}"
        );
        compared += 1;
    }
    for (name, m) in [
        (
            "planar",
            [&vk, &gl].map(|g| {
                gnomon::measure::hard::measure_planar(g, &sun, &camera, SIZE, &reference)
                    .expect("planar")
                    .plane_mismatched
            }),
        ),
        (
            "projected texture",
            [&vk, &gl].map(|g| {
                gnomon::measure::hard::measure_projected(g, &sun, &camera, SIZE, &reference)
                    .expect("projected")
                    .plane_mismatched
            }),
        ),
    ] {
        eprintln!("{name:>28}: vulkan {}, gl {}", m[0], m[1]);
        assert!(m[0].abs_diff(m[1]) <= SLACK_PIXELS, "{name}: {m:?}");
        compared += 1;
    }
    for (name, settings) in gnomon::report::volume_rows() {
        let [a, b] = [&vk, &gl].map(|g| {
            gnomon::measure::hard::measure_stencil(
                g,
                &sun,
                &camera,
                SIZE,
                (&settings, false),
                &reference,
            )
            .unwrap_or_else(|e| panic!("{name} on {}: {e}", g.describe()))
        });
        eprintln!(
            "{name:>28}: vulkan {}, gl {}",
            a.0.metrics.mismatched, b.0.metrics.mismatched
        );
        assert_eq!(a.1, b.1, "{name}: the same volumes on both backends");
        assert!(
            a.0.metrics.mismatched.abs_diff(b.0.metrics.mismatched) <= SLACK_PIXELS,
            "{name}: {:?} {:?}",
            a.0.metrics,
            b.0.metrics
        );
        compared += 1;
    }
    assert!(compared >= 21, "only {compared} rows compared");
}
