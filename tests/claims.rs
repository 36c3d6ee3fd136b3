//! The lecture's claims about soft shadows, each on a scene of `tests/scenes/claims/`, shown
//! in numbers: the shadow of the sum is not the sum of the shadows; PCSS misses an occluder
//! hidden from the light's centre; PCSS is approximate for a non-flat occluder.

mod support;

use glam::Vec3;
use gnomon::geometry::bvh::SceneBvh;
use gnomon::geometry::reference::ReferenceImage;
use gnomon::geometry::scene::{Scene, SceneLight};
use gnomon::measure::soft::{measure_soft, soft_reference};
use gnomon::shadowmath::{Camera, Projection};
use gnomon::soft::{Sampler, SoftKind, technique};

fn scene(file: &str) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/scenes/claims")
        .join(file);
    gnomon::scene::file::load_scene(&path).unwrap()
}

fn camera(scene: &Scene, size: (u32, u32)) -> Camera {
    let mut c = scene.views[0].camera;
    if let Projection::Perspective { aspect, .. } = &mut c.projection {
        *aspect = size.0 as f32 / size.1 as f32;
    }
    c
}

/// The fraction of the area light that `p` (normal +y) sees, from a 64 × 64 grid over it:
/// the reference's own test, at one point.
fn seen_fraction(scene: &Scene, p: Vec3) -> f32 {
    let SceneLight::Area(light) = scene.lights[0] else {
        panic!("an area light")
    };
    let bvh = SceneBvh::new(scene).unwrap();
    let n = 64;
    let mut seen = 0;
    for i in 0..n {
        for j in 0..n {
            let s = glam::Vec2::new(
                (i as f32 + 0.5) / n as f32 * 2.0 - 1.0,
                (j as f32 + 0.5) / n as f32 * 2.0 - 1.0,
            );
            let q = light.point(s);
            let o = p + Vec3::Y * 1e-3;
            seen += u32::from(!bvh.occluded(o, q - o, 0.0, 1.0 - 1e-4));
        }
    }
    seen as f32 / (n * n) as f32
}

/// `scene` without instance `k`.
fn without(scene: &Scene, k: usize) -> Scene {
    let mut s = scene.clone();
    s.instances.remove(k);
    s
}

/// The pixel of world point `p`.
fn pixel(camera: &Camera, size: (u32, u32), p: Vec3) -> usize {
    let c = camera.clip_from_world() * p.extend(1.0);
    let x = ((c.x / c.w * 0.5 + 0.5) * size.0 as f32) as usize;
    let y = ((0.5 - c.y / c.w * 0.5) * size.1 as f32) as usize;
    y * size.0 as usize + x
}

fn soft(
    gpu: &gnomon::gpu::GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    kind: &SoftKind,
    reference: &ReferenceImage,
) -> gnomon::measure::soft::SoftMeasured {
    let t = technique(kind, scene, camera, &Default::default()).unwrap();
    measure_soft(gpu, scene, camera, size, &t, reference).unwrap()
}

/// Accumulation of 64 exact (stencil-volume) light samples: the GPU's closest match to the
/// reference, which every claim is set against.
fn accumulated_64(
    gpu: &gnomon::gpu::GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    reference: &ReferenceImage,
) -> gnomon::measure::soft::SoftMeasured {
    let kind = SoftKind::Accumulation {
        samples: 64,
        sample: Sampler::StencilVolume,
        pattern: gnomon::gpu::SamplePattern::Fixed,
    };
    soft(gpu, scene, camera, size, &kind, reference)
}

#[test]
fn the_shadow_of_the_sum_is_not_the_sum_of_the_shadows() {
    let s = scene("sum-of-shadows.toml");
    // Instances: 0 ground, 1 plate A (5 m up), 2 plate B (2.5 m up).
    let p = Vec3::new(0.0, 0.0, 0.0);
    let (a, b, both) = (
        seen_fraction(&without(&s, 2), p),
        seen_fraction(&without(&s, 1), p),
        seen_fraction(&s, p),
    );
    let sum_of_shadows = 1.0 - (1.0 - a) - (1.0 - b);
    let product = a * b;
    eprintln!(
        "light seen from P: A alone {a:.3}, B alone {b:.3}, both {both:.3}; the sum of the \
         shadows predicts {sum_of_shadows:.3}, the product {product:.3}"
    );
    // BENCHMARKS.md: A alone 0.500, B alone 0.500, both 0.500; the sum of the shadows
    // predicts 0.000, the product 0.250: each as printed (within half its last digit).
    let printed = |what: &str, x: f32, figure: f32| {
        assert!(
            (x - figure).abs() <= 0.0005,
            "{what}: {x}, published {figure:.3}"
        );
    };
    printed("A alone", a, 0.5);
    printed("B alone", b, 0.5);
    printed("together they hide the same half", both, 0.5);
    printed("the sum of the shadows", sum_of_shadows, 0.0);
    printed("the product", product, 0.25);
    assert!((both - sum_of_shadows).abs() > 0.4 && (both - product).abs() > 0.2);

    // What the GPU techniques make of it, at P's pixel: accumulation samples the light as
    // the reference does.
    let gpu = gpu!();
    let size = (128, 128);
    let camera = camera(&s, size);
    let reference = soft_reference(&s, &camera, size, 256).unwrap();
    let at = pixel(&camera, size, p + Vec3::new(-0.05, 0.0, 0.0));
    let accumulated = accumulated_64(&gpu, &s, &camera, size, &reference);
    let pcss = soft(&gpu, &s, &camera, size, &SoftKind::Pcss(None), &reference);
    eprintln!(
        "at P's pixel: reference {:.3}, accumulation {:.3}, PCSS {:.3}",
        reference.value[at], accumulated.value[at], pcss.value[at]
    );
    // BENCHMARKS.md ("The lecture's claims, in numbers"): reference 0.441, accumulation
    // 0.438, PCSS 0.344 at P's pixel. Accumulation is within 2× of its published 0.003
    // of the reference; PCSS's error there, 0.097, is held within 0.5×–2×.
    let (acc_error, pcss_error) = (
        (accumulated.value[at] - reference.value[at]).abs(),
        (pcss.value[at] - reference.value[at]).abs(),
    );
    in_claim_range("reference at P (0.441)", reference.value[at], 0.441);
    assert!(
        acc_error <= 2.0 * 0.003,
        "accumulation {} vs reference {}: published 0.003 apart",
        accumulated.value[at],
        reference.value[at]
    );
    in_claim_range("PCSS's error at P (0.097)", pcss_error, 0.097);
    in_claim_range("accumulation at P (0.438)", accumulated.value[at], 0.438);
    in_claim_range("PCSS at P (0.344)", pcss.value[at], 0.344);
    // Most of the ground is in plate A's 3 m penumbra, which PCSS cuts short: published,
    // 42% of its pixels at least 0.1 too light.
    in_claim_range("PCSS false lit (42%)", pcss.false_lit_percent as f32, 42.0);
}

/// `value` within 0.5× to 2× of the published `figure` (BENCHMARKS.md, "The lecture's
/// claims, in numbers").
fn in_claim_range(what: &str, value: f32, figure: f32) {
    assert!(
        (0.5 * figure..=2.0 * figure).contains(&value),
        "{what}: {value}, outside 0.5× to 2× of the published {figure}"
    );
}

#[test]
fn pcss_misses_an_occluder_hidden_from_the_lights_centre() {
    let gpu = gpu!();
    let size = (128, 128);
    let s = scene("hidden-occluder.toml");
    // Instances: 0 ground, 1 the top plate T, 2 the hidden plate H.
    let false_lit = |scene: &Scene| {
        let camera = camera(scene, size);
        let reference = soft_reference(scene, &camera, size, 256).unwrap();
        let pcss = soft(
            &gpu,
            scene,
            &camera,
            size,
            &SoftKind::Pcss(None),
            &reference,
        );
        let accumulated = accumulated_64(&gpu, scene, &camera, size, &reference);
        (pcss.false_lit_percent, accumulated.false_lit_percent)
    };
    let (hidden_pcss, hidden_acc) = false_lit(&s);
    let (alone_pcss, alone_acc) = false_lit(&without(&s, 1));
    eprintln!(
        "false lit: with H hidden behind T, PCSS {hidden_pcss:.2}%, accumulation \
         {hidden_acc:.2}%; H alone, PCSS {alone_pcss:.2}%, accumulation {alone_acc:.2}%"
    );
    // Hidden from the centre, H's shadow is missing from PCSS (published: 32.9% false lit,
    // accumulation 0.0%)...
    in_claim_range("PCSS false lit, H hidden (32.9%)", hidden_pcss as f32, 32.9);
    assert!(
        hidden_acc == 0.0,
        "accumulation: {hidden_acc}% false lit, published 0.0%"
    );
    // ...but in plain view it is not (published: 5.7%).
    in_claim_range("PCSS false lit, H alone (5.7%)", alone_pcss as f32, 5.7);
    assert!(
        hidden_pcss > 3.0 * alone_pcss.max(0.1),
        "{hidden_pcss} vs {alone_pcss}"
    );
}

#[test]
fn pcss_is_approximate_for_a_non_flat_occluder() {
    let gpu = gpu!();
    let size = (128, 128);
    let s = scene("non-flat-occluder.toml");
    let camera = camera(&s, size);
    let reference = soft_reference(&s, &camera, size, 256).unwrap();
    let pcss = soft(&gpu, &s, &camera, size, &SoftKind::Pcss(None), &reference);
    let accumulated = accumulated_64(&gpu, &s, &camera, size, &reference);
    eprintln!(
        "sphere: PCSS MAE {:.4} p99 {:.3}; accumulation (64 stencil samples) MAE {:.4} p99 {:.3}",
        pcss.metrics.mae, pcss.metrics.p99, accumulated.metrics.mae, accumulated.metrics.p99
    );
    // Published: PCSS MAE 0.0068, accumulation 0.0008, 8.5× less.
    in_claim_range("PCSS MAE (0.0068)", pcss.metrics.mae as f32, 0.0068);
    assert!(
        accumulated.metrics.mae <= 2.0 * 0.0008,
        "accumulation MAE {}, published 0.0008",
        accumulated.metrics.mae
    );
    in_claim_range(
        "PCSS over accumulation (8.5×)",
        (pcss.metrics.mae / accumulated.metrics.mae) as f32,
        8.5,
    );
    // And their p99: 0.195 and 0.023.
    in_claim_range("PCSS p99 (0.195)", pcss.metrics.p99 as f32, 0.195);
    in_claim_range(
        "accumulation p99 (0.023)",
        accumulated.metrics.p99 as f32,
        0.023,
    );
}

#[test]
fn pcss_cuts_large_penumbrae_short() {
    let gpu = gpu!();
    let size = (128, 128);
    let s = scene("large-penumbra.toml");
    let camera = camera(&s, size);
    let reference = soft_reference(&s, &camera, size, 256).unwrap();
    let penumbra = |v: &[f32]| {
        v.iter()
            .zip(&reference.receiver)
            .filter(|(v, r)| **r && **v > 0.1 && **v < 0.9)
            .count()
    };
    let pcss = soft(&gpu, &s, &camera, size, &SoftKind::Pcss(None), &reference);
    let (truth, cut) = (penumbra(&reference.value), penumbra(&pcss.value));
    eprintln!(
        "penumbra pixels: reference {truth}, PCSS {cut}; PCSS MAE {:.4}, p99 {:.3}",
        pcss.metrics.mae, pcss.metrics.p99
    );
    // Published: reference 3 065 penumbra pixels, PCSS 22 (its 32-texel cap), PCSS MAE
    // 0.0487.
    in_claim_range("reference penumbra pixels (3 065)", truth as f32, 3065.0);
    in_claim_range("PCSS penumbra pixels (22)", cut as f32, 22.0);
    in_claim_range("PCSS MAE (0.0487)", pcss.metrics.mae as f32, 0.0487);
}

/// The pictures of BENCHMARKS.md's claims table (`docs/claims/`), 192×192 against the
/// 256-spp reference, as `gnomon render --scene tests/scenes/claims/NAME.toml --size
/// 192x192` measures them: the MAE of PCSS and of 64 stencil-volume samples, each within
/// 0.5× to 2× of the published figure.
#[test]
fn the_claims_pictures_have_the_published_errors() {
    let gpu = gpu!();
    let size = (192, 192);
    for (file, pcss_mae, accumulated_mae) in [
        ("sum-of-shadows.toml", 0.1235, 0.0120),
        ("hidden-occluder.toml", 0.0741, 0.0122),
        ("large-penumbra.toml", 0.0472, 0.0043),
        ("non-flat-occluder.toml", 0.0069, 0.0008),
    ] {
        let s = scene(file);
        let camera = camera(&s, size);
        let reference = soft_reference(&s, &camera, size, 256).unwrap();
        let pcss = soft(&gpu, &s, &camera, size, &SoftKind::Pcss(None), &reference);
        let accumulated = accumulated_64(&gpu, &s, &camera, size, &reference);
        eprintln!(
            "{file}: MAE PCSS {:.4}, accumulation {:.4}",
            pcss.metrics.mae, accumulated.metrics.mae
        );
        in_claim_range(
            &format!("{file}: PCSS MAE ({pcss_mae})"),
            pcss.metrics.mae as f32,
            pcss_mae,
        );
        in_claim_range(
            &format!("{file}: accumulation MAE ({accumulated_mae})"),
            accumulated.metrics.mae as f32,
            accumulated_mae,
        );
    }
}
