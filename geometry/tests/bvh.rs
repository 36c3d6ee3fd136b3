//! The BVH's closest hit and occlusion against brute force.

use glam::Vec3;
use gnomon_geometry::bvh::SceneBvh;
use gnomon_geometry::{Mesh, procedural};
use gnomon_shadowmath::rng::SplitMix64;

fn triangles(mesh: &Mesh, offset: Vec3) -> Vec<[Vec3; 3]> {
    mesh.triangles()
        .iter()
        .map(|t| t.map(|i| mesh.positions()[i as usize] + offset))
        .collect()
}

/// Checks `rays` random rays (origins in a box around the mesh, random directions; half of
/// them aimed at random surface points) against brute force.
pub fn check(tris: &[[Vec3; 3]], rays: usize, seed: u64) {
    let bvh = SceneBvh::from_triangles(tris).unwrap();
    let mut rng = SplitMix64::new(seed);
    let (lo, hi) = tris.iter().flatten().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let size = (hi - lo).max_element();
    let mut r3 = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
    let (mut hits, mut agree_t) = (0, 0);
    for i in 0..rays {
        let o = lo - Vec3::splat(size * 0.5) + r3() * (size * 2.0);
        let d = if i % 2 == 0 {
            let t = tris[(r3().x * tris.len() as f32) as usize % tris.len()];
            let w = r3();
            let w = w / w.element_sum().max(1e-6);
            (t[0] * w.x + t[1] * w.y + t[2] * w.z) - o
        } else {
            r3() * 2.0 - 1.0
        };
        let a = bvh.closest_hit(o, d, 1e-4, f32::INFINITY);
        let b = bvh.closest_hit_brute_force(o, d, 1e-4, f32::INFINITY);
        match (a, b) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                hits += 1;
                // Ties at shared edges may pick either triangle; the distance is the same.
                assert_eq!(a.t, b.t, "ray {i}: t differs");
                agree_t += 1;
            }
            _ => panic!("ray {i} from {o} along {d}: bvh {a:?} vs brute force {b:?}"),
        }
        let t_max = b.map_or(f32::INFINITY, |h| h.t * 1.5);
        assert_eq!(
            bvh.occluded(o, d, 1e-4, t_max),
            b.is_some_and(|h| h.t < t_max),
            "ray {i}: occlusion"
        );
    }
    assert!(hits > rays / 3, "only {hits} hits of {rays}");
    assert_eq!(agree_t, hits);
}

#[test]
fn closest_hit_and_occlusion_match_brute_force() {
    let mut tris = triangles(&procedural::icosphere(3, 1.0).unwrap(), Vec3::ZERO);
    tris.extend(triangles(
        &procedural::torus_knot(2, 3, 1.0, 0.2, 64, 8).unwrap(),
        Vec3::new(2.5, 0.0, 0.0),
    ));
    tris.extend(triangles(
        &procedural::slab(5.0, 4, 0.2).unwrap(),
        Vec3::new(0.0, -1.5, 0.0),
    ));
    check(&tris, 30_000, 1);
}

#[test]
fn bad_coordinates_are_refused_and_empty_scenes_miss() {
    let bad = vec![[Vec3::ZERO, Vec3::X, Vec3::new(0.0, f32::INFINITY, 0.0)]];
    assert_eq!(SceneBvh::from_triangles(&bad).unwrap_err(), (0, 2));
    let huge = vec![[Vec3::ZERO, Vec3::X, Vec3::splat(2e18)]];
    assert!(SceneBvh::from_triangles(&huge).is_err());
    let empty = SceneBvh::from_triangles(&[]).unwrap();
    assert!(empty.closest_hit(Vec3::ZERO, Vec3::X, 0.0, 1.0).is_none());
    assert!(!empty.occluded(Vec3::ZERO, Vec3::X, 0.0, 1.0));
}

#[test]
fn shared_models_match_brute_force() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/models");
    if !dir.is_dir() {
        // CI always has the models: a missing folder there is a broken checkout.
        assert!(
            std::env::var("CI").map_or(true, |v| v != "true"),
            "{} is absent under CI=true",
            dir.display()
        );
        // Straight to the terminal, past the harness's capture.
        let _ = std::io::Write::write_all(
            &mut std::io::stderr(),
            format!(
                "SKIPPED: shared_models_match_brute_force: {} is absent\n",
                dir.display()
            )
            .as_bytes(),
        );
        return;
    }
    for (k, name) in ["spot", "fandisk", "rocker-arm", "stanford-bunny"]
        .iter()
        .enumerate()
    {
        let mesh = gnomon_geometry::load_obj(dir.join(format!("{name}.obj")), Default::default())
            .unwrap()
            .mesh;
        check(&triangles(&mesh, Vec3::ZERO), 17_500, 10 + k as u64);
    }
}
