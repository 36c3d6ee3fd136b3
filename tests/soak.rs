//! A short soak (issue 36): 400 frames of the built-in animation through the shadow map and
//! through stencil volumes, each prepared once. No frame raises a GPU error, the device holds
//! the same GPU objects at frame 400 as at frame 100, and the process's memory stays flat.
//! The long soak (10 000 frames, `gnomon soak`) is in BENCHMARKS.md.
//!
//! One test in the binary, so that the heap this binary counts is the soak's alone.

mod support;

use gnomon::gpu::{ShadowMapSettings, StencilVolumeSettings};
use gnomon::measure::Method;
use gnomon::measure::soak::soak;
use gnomon::memory::CountingAllocator;
use gnomon::scene::builtin::{MainLight, animation, scene};

#[global_allocator]
static HEAP: CountingAllocator = CountingAllocator::new();

#[test]
fn four_hundred_frames_make_no_gpu_objects_and_no_memory_after_the_hundredth() {
    let gpu = gpu!();
    let rest = scene(MainLight::Sun);
    let animation = animation(MainLight::Sun);
    let heap = || HEAP.live();
    for (name, method) in [
        (
            "shadow map",
            Method::ShadowMap(ShadowMapSettings::default()),
        ),
        (
            "stencil volumes",
            Method::Stencil(StencilVolumeSettings::default()),
        ),
    ] {
        // 400 frames, 40 to a loop of the 8 s animation: every pose ten times over.
        let s = soak(
            &gpu,
            &rest,
            &animation,
            None,
            (96, 72),
            &method,
            400,
            40,
            50,
            Some(&heap),
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        let (resident, heap_growth) = (s.resident_growth(100), s.heap_growth(100));
        eprintln!(
            "{name}: {} frames in {:.1} s; from frame 100: resident {resident:?}, heap \
             {heap_growth:?}; {}",
            s.frames,
            s.seconds,
            s.samples.last().unwrap().objects
        );
        assert!(s.samples.last().unwrap().objects.buffers > 0, "{name}");
        // The GPU objects exactly (0 made after frame 100); the resident set within the
        // issue's 5%; the heap within 1% (measured: +0.02% over 500 frames of the shadow
        // map; a leak of 100 bytes a frame would be 1.1% here).
        s.check(100, 0.05).unwrap_or_else(|e| panic!("{name}: {e}"));
        let heap_growth = heap_growth.expect("the heap is counted");
        assert!(
            heap_growth.abs() < 0.01,
            "{name}: the heap grew {heap_growth}"
        );
    }
}
