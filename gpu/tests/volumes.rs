//! The lecture's two-pass stencil count (one face culled per pass, saturating operations)
//! against the one-pass two-sided count with wrapping operations: the same crossings are
//! counted, so the pictures must be equal to the bit wherever no pixel's count goes
//! negative, in z-pass, z-fail and the automatic choice, for a directional and a point
//! light, over frames in which everything moves.
//! They part only where a count goes negative: a pixel behind a back face whose front face
//! was not counted (a forced z-pass volume clipped by the near plane, or a crack between
//! two volume triangles that one rasterises and the other misses) counts -1, which wraps to
//! 255 (shadowed) one way and stays 0 (lit) the other. Over these 60 frames that happens
//! at 2 pixels of 414 720 in each mode, on lavapipe and on llvmpipe GL alike.

mod common;

use common::{FRAMES, directional, frame, point};
use gnomon_gpu::{
    FrameInputs, GpuContext, StencilVolumeSettings, Technique, VisibilityRenderer, VolumeMode,
};

#[test]
fn the_two_pass_count_is_the_two_sided_count() {
    let gpu = GpuContext::new_headless().expect("a GPU adapter (see the README)");
    let (mut shadowed, mut negative) = (0, [0; 3]);
    for mode in [VolumeMode::ZPass, VolumeMode::ZFail, VolumeMode::Auto] {
        for light in [directional, point] {
            let settings = StencilVolumeSettings {
                mode,
                ..StencilVolumeSettings::default()
            };
            let (first, _) = frame(0, light);
            let mut renderers = [
                Technique::StencilVolume(settings),
                Technique::StencilTwoPass(settings),
            ]
            .map(|t| VisibilityRenderer::new(&gpu, &first, common::SIZE, &t).unwrap());
            for k in 0..FRAMES {
                let (scene, camera) = frame(k, light);
                let inputs = FrameInputs::new(&scene, &camera, 0.0).unwrap();
                let [one, two] = &mut renderers;
                let (one, two) = (
                    one.render(&gpu, &inputs).unwrap(),
                    two.render(&gpu, &inputs).unwrap(),
                );
                let differing: Vec<(f32, f32)> = one
                    .value
                    .iter()
                    .zip(&two.value)
                    .filter(|(a, b)| a.to_bits() != b.to_bits())
                    .map(|(&a, &b)| (a, b))
                    .collect();
                // Only negative counts: shadowed by the wrap, lit by the clamp.
                assert!(
                    differing.iter().all(|&d| d == (0.0, 1.0)),
                    "{mode:?}, frame {k}: {differing:?}"
                );
                negative[mode as usize] += differing.len();
                assert_eq!(one.diagnostics, two.diagnostics, "{mode:?}, frame {k}");
                shadowed += one.value.iter().filter(|&&v| v == 0.0).count();
            }
        }
    }
    // Both counts shadow something: the equality is not of two empty pictures (334 410
    // shadowed pixels on lavapipe, 334 419 on llvmpipe GL).
    assert!(shadowed > 220_000, "only {shadowed} shadowed pixels");
    // The negative counts: 2 per mode on both backends, held at 1.5x.
    assert!(
        negative.iter().all(|&n| n <= 3),
        "negative counts {negative:?}"
    );
    println!("{shadowed} shadowed pixels; negative counts (auto, z-pass, z-fail) {negative:?}");
}
