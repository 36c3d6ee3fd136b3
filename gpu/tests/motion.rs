//! Every technique prepared once and driven over 30 frames in which the camera orbits, the
//! main light turns and moves, and one caster slides, against the same technique freshly
//! prepared for each frame's inputs: the pictures must be equal to the bit, and after the
//! first frame the moving technique must hold no more GPU objects than it did then.
//!
//! The scene is built here, from gnomon-geometry's procedural meshes, so that
//! `cargo test -p gnomon-gpu` needs nothing outside the crate.

mod common;

use common::{FRAMES, LightPath, SIZE, area, directional, frame, point};
use glam::Vec4;
use gnomon_geometry::scene::Scene;
use gnomon_gpu::{
    AccumulationSettings, BakedAoSettings, CascadeSettings, FrameInputs, GpuContext, GtaoSettings,
    Partition, PenumbraWedgeSettings, SampleTechnique, ShadowMapSettings, SmoothieSettings,
    SsaoSettings, StencilVolumeSettings, Technique, VisibilityRenderer, VsmSettings,
};
use gnomon_shadowmath::Camera;

/// The GPU objects the device holds now.
fn objects(gpu: &GpuContext) -> gnomon_gpu::GpuObjects {
    gpu.objects().unwrap()
}

/// Drives `technique` over the frames; returns what differs from a fresh technique, per
/// frame, and the objects after frame 1 and after the last.
fn drive(
    gpu: &GpuContext,
    name: &str,
    technique: &Technique,
    light: LightPath,
    moves_instances: bool,
) -> Vec<String> {
    let mut problems = Vec::new();
    let frames: Vec<(Scene, Camera)> = (0..FRAMES)
        .map(|k| {
            let (mut s, c) = frame(k, light);
            if !moves_instances {
                s.instances[3].transform = frame(0, light).0.instances[3].transform;
            }
            (s, c)
        })
        .collect();
    let mut moving = VisibilityRenderer::new(gpu, &frames[0].0, SIZE, technique)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut pictures = Vec::new();
    let mut after_first = None;
    for (k, (s, c)) in frames.iter().enumerate() {
        let inputs = FrameInputs::new(s, c, k as f32 / 30.0).unwrap();
        pictures.push(
            moving
                .render(gpu, &inputs)
                .unwrap_or_else(|e| panic!("{name}, frame {k}: {e}")),
        );
        if k == 0 {
            after_first = Some(objects(gpu));
        }
    }
    let last = objects(gpu);
    assert!(
        after_first.is_some_and(|o| o.buffers > 0 && o.texture_views > 0),
        "the device counts no buffers or views: wgpu's `counters` feature is off"
    );
    // The counts exactly. The memory exactly too, but for the techniques whose vertex
    // buffers grow with the silhouette (penumbra wedges' hulls and smoothies' quads, sized
    // to the next power of two when a frame needs more, as a host's dynamic buffers are):
    // theirs may grow, never past twice the first frame's.
    let counts = |o: gnomon_gpu::GpuObjects| gnomon_gpu::GpuObjects {
        memory_bytes: 0,
        ..o
    };
    let first = after_first.expect("measured after frame 1");
    let grows = matches!(name, "penumbra wedges" | "smoothies");
    let memory_ok = if grows {
        last.memory_bytes >= first.memory_bytes && last.memory_bytes <= 2 * first.memory_bytes
    } else {
        last.memory_bytes == first.memory_bytes
    };
    if counts(first) != counts(last) || !memory_ok {
        problems.push(format!(
            "{name}: GPU objects after frame 1 {first}, after frame {FRAMES} {last}"
        ));
    }
    drop(moving);
    for (k, ((s, c), moved)) in frames.iter().zip(&pictures).enumerate() {
        let inputs = FrameInputs::new(s, c, k as f32 / 30.0).unwrap();
        let fresh = VisibilityRenderer::new(gpu, s, SIZE, technique)
            .and_then(|mut r| r.render(gpu, &inputs))
            .unwrap_or_else(|e| panic!("{name}, fresh frame {k}: {e}"));
        let differing = fresh
            .value
            .iter()
            .zip(&moved.value)
            .filter(|(a, b)| a.to_bits() != b.to_bits())
            .count();
        if differing > 0 {
            problems.push(format!(
                "{name}, frame {k}: {differing} of {} pixels differ from a fresh technique",
                fresh.value.len()
            ));
        }
        // What the technique reports of the frame is the fresh one's too, but for a
        // progressive sum's count (none here: every sample every frame).
        if fresh.diagnostics != moved.diagnostics {
            problems.push(format!(
                "{name}, frame {k}: diagnostics {:?} against a fresh technique's {:?}",
                moved.diagnostics, fresh.diagnostics
            ));
        }
    }
    // The frames must move something: the first and last pictures differ (but for no
    // shadows, all lit).
    if name != "none" && pictures.first().map(|p| &p.value) == pictures.last().map(|p| &p.value) {
        problems.push(format!(
            "{name}: the first and last frames are the same picture"
        ));
    }
    problems
}

#[test]
fn every_technique_moves_without_being_prepared_again() {
    let gpu = GpuContext::new_headless().expect("a GPU adapter (see the README)");
    let map = ShadowMapSettings::default();
    let spot_map = ShadowMapSettings {
        filter: gnomon_gpu::Filter::Box { size: 3 },
        ..ShadowMapSettings::default()
    };
    let hard: Vec<(&str, Technique, LightPath)> = vec![
        ("none", Technique::None, directional),
        (
            "planar",
            Technique::Planar {
                receiver: 0,
                plane: Vec4::new(0.0, 1.0, 0.0, 0.0),
            },
            directional,
        ),
        (
            "projected texture",
            Technique::ProjectedTexture {
                receivers: vec![0],
                resolution: 256,
            },
            directional,
        ),
        ("shadow map", Technique::ShadowMap(map.clone()), directional),
        (
            "cascades",
            Technique::ShadowMap(ShadowMapSettings {
                cascades: Some(CascadeSettings {
                    count: 3,
                    scheme: gnomon_shadowmath::SplitScheme::Practical { lambda: 0.75 },
                    blend_band: 0.1,
                    warps: Vec::new(),
                }),
                ..map.clone()
            }),
            directional,
        ),
        (
            "face partition",
            Technique::ShadowMap(ShadowMapSettings {
                partition: Partition::Faces,
                ..map.clone()
            }),
            directional,
        ),
        (
            "point light cube map",
            Technique::ShadowMap(map.clone()),
            point,
        ),
        (
            "stencil volumes",
            Technique::StencilVolume(StencilVolumeSettings::default()),
            directional,
        ),
        (
            "stencil volumes in two passes",
            Technique::StencilTwoPass(StencilVolumeSettings::default()),
            point,
        ),
        (
            "stencil volumes, point light",
            Technique::StencilVolume(StencilVolumeSettings::default()),
            point,
        ),
        ("vsm", Technique::Vsm(VsmSettings::default()), directional),
        ("pcf, area light", Technique::ShadowMap(spot_map), area),
        (
            "accumulation",
            Technique::Accumulation(AccumulationSettings {
                samples: 4,
                ..AccumulationSettings::default()
            }),
            area,
        ),
        (
            "accumulation, a pattern per frame",
            Technique::Accumulation(AccumulationSettings {
                samples: 4,
                pattern: gnomon_gpu::SamplePattern::PerFrame,
                ..AccumulationSettings::default()
            }),
            area,
        ),
        (
            "accumulation of volumes",
            Technique::Accumulation(AccumulationSettings {
                samples: 4,
                sample: SampleTechnique::StencilVolume(StencilVolumeSettings::default()),
                ..AccumulationSettings::default()
            }),
            area,
        ),
        (
            "penumbra wedges",
            Technique::PenumbraWedges(PenumbraWedgeSettings::default()),
            area,
        ),
        (
            "smoothies",
            Technique::Smoothies(SmoothieSettings::default()),
            area,
        ),
        (
            "ssao",
            Technique::Ssao(SsaoSettings::default()),
            directional,
        ),
        (
            "gtao",
            Technique::Gtao(GtaoSettings::default()),
            directional,
        ),
        // SSDO reads the main light's visibility that a frame's shadow technique wrote,
        // which a visibility render alone has not: it is not driven here.
    ];
    let mut problems = Vec::new();
    for (name, technique, light) in &hard {
        problems.extend(drive(&gpu, name, technique, *light, true));
    }
    // A baked technique keeps its bake, which a fresh technique would redo where an
    // instance moved: the camera and the light move, the instances stay (a moved one is
    // held below).
    let baked = Technique::BakedVertexAo(BakedAoSettings {
        rays: 16,
        ..BakedAoSettings::default()
    });
    problems.extend(drive(&gpu, "baked vertex ao", &baked, directional, false));
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// A baked technique keeps its bake when an instance moves: per vertex, the instance is
/// drawn where it now stands with the occlusion baked at rest (so the frame differs from
/// the rest frame and from a fresh bake of the moved scene), and moving it back gives the
/// rest frame exactly; per texel, the frame is refused.
#[test]
fn a_baked_technique_keeps_its_bake_when_an_instance_moves() {
    let gpu = GpuContext::new_headless().expect("a GPU adapter (see the README)");
    let baked = Technique::BakedVertexAo(BakedAoSettings {
        rays: 4,
        ..BakedAoSettings::default()
    });
    let (first, camera) = frame(0, directional);
    let (moved, _) = frame(FRAMES - 1, directional);
    let mut r = VisibilityRenderer::new(&gpu, &first, SIZE, &baked).unwrap();
    let inputs = |scene| FrameInputs::new(scene, &camera, 0.0).unwrap();
    let rest = r.render(&gpu, &inputs(&first)).unwrap().value;
    let stale = r.render(&gpu, &inputs(&moved)).unwrap().value;
    let back = r.render(&gpu, &inputs(&first)).unwrap().value;
    assert_eq!(
        rest, back,
        "moving the instance back restores the rest frame"
    );
    let differ = |a: &[f32], b: &[f32]| a.iter().zip(b).filter(|(x, y)| x != y).count();
    assert!(
        differ(&rest, &stale) > 0,
        "the moved instance is drawn where it stands"
    );
    let fresh = VisibilityRenderer::new(&gpu, &moved, SIZE, &baked)
        .and_then(|mut f| f.render(&gpu, &inputs(&moved)))
        .unwrap()
        .value;
    assert!(differ(&fresh, &stale) > 0, "the bake is kept, not redone");
    let texel = Technique::BakedTextureAo(gnomon_gpu::BakedTextureAoSettings {
        rays: 4,
        resolution: 16,
        vertex: BakedAoSettings {
            rays: 4,
            ..BakedAoSettings::default()
        },
    });
    let mut r = VisibilityRenderer::new(&gpu, &first, SIZE, &texel).unwrap();
    r.render(&gpu, &inputs(&first)).unwrap();
    let e = r.render(&gpu, &inputs(&moved)).unwrap_err().to_string();
    assert!(e.contains("instance 3 moved"), "{e}");
}

#[test]
fn a_frame_laid_out_otherwise_is_refused() {
    let gpu = GpuContext::new_headless().expect("a GPU adapter (see the README)");
    let (first, camera) = frame(0, directional);
    let mut fewer = first.clone();
    fewer.instances.pop();
    let mut r = VisibilityRenderer::new(
        &gpu,
        &first,
        SIZE,
        &Technique::ShadowMap(ShadowMapSettings::default()),
    )
    .unwrap();
    let e = r
        .render(&gpu, &FrameInputs::new(&fewer, &camera, 0.0).unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("3 instances laid out otherwise than the 4 uploaded"),
        "{e}"
    );
}
