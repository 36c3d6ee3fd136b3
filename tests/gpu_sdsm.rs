//! SDSM's depth reduction on the GPU (issue 19, step 3): exactly the CPU's min and max of
//! the depths it read, and the visible range the ray tracer sees.

mod support;

use gnomon::gpu::render_depth_range;
use gnomon::shadowmath::{Projection, SplitScheme, sdsm};

const SIZE: (u32, u32) = (160, 120);

#[test]
fn the_gpu_depth_range_is_the_cpu_min_and_max_of_the_same_depths() {
    let gpu = gpu!();
    let scene = gnomon::builtin::scene(gnomon::builtin::MainLight::Sun);
    for view in &scene.views {
        let mut camera = view.camera;
        if let Projection::Perspective { aspect, .. } = &mut camera.projection {
            *aspect = SIZE.0 as f32 / SIZE.1 as f32;
        }
        let (range, copy) = render_depth_range(&gpu, &scene, &camera, SIZE, true).unwrap();
        let depths = copy.unwrap();
        assert_eq!(depths.len(), (SIZE.0 * SIZE.1) as usize);
        let hits: Vec<f32> = depths.iter().copied().filter(|&z| z < 1.0).collect();
        let min = hits.iter().copied().fold(f32::INFINITY, f32::min);
        let max = hits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        // Exactly: the same floats.
        assert_eq!(range.pixels as usize, hits.len(), "{}", view.name);
        assert_eq!(range.min.to_bits(), min.to_bits(), "{}", view.name);
        assert_eq!(range.max.to_bits(), max.to_bits(), "{}", view.name);

        // As view depths, the range the ray tracer sees (its depth image is view depth
        // along the camera's forward direction), within 0.1% (measured: at most 0.031%).
        let reference = gnomon::technique::hard_reference(&scene, &camera, SIZE).unwrap();
        let (near, far) = range.view_depths(&camera);
        let along: Vec<f32> = reference
            .depth
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .collect();
        let ray_near = along.iter().copied().fold(f32::INFINITY, f32::min);
        let ray_far = along.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        eprintln!(
            "{}: GPU {near:.4}..{far:.4}, rays {ray_near:.4}..{ray_far:.4}, {} pixels",
            view.name, range.pixels
        );
        assert!(
            (near - ray_near).abs() <= 0.001 * ray_near,
            "{}: {near} vs {ray_near}",
            view.name
        );
        assert!(
            (far - ray_far).abs() <= 0.001 * ray_far,
            "{}: {far} vs {ray_far}",
            view.name
        );
        // And splits from it.
        let splits = sdsm::splits_from_depth_range(
            0.1,
            (near, far),
            4,
            &SplitScheme::Practical { lambda: 0.75 },
        )
        .unwrap();
        assert_eq!(splits.len(), 5);
    }
}
