//! Shadow volumes of the shared real meshes (`../shared/models/`, skipped when absent).

use glam::Vec3;
use gnomon::geometry::silhouette::*;
use gnomon::geometry::{Mesh, ObjOptions, load_obj};
use gnomon::shadowmath::rng::SplitMix64;
use std::collections::HashMap;

mod support;

/// A shared model, or a counted skip where it is absent (a failure under `CI=true`).
fn load(file: &str) -> Option<Mesh> {
    let path = support::model(file)?;
    Some(load_obj(&path, ObjOptions::default()).unwrap().mesh)
}

/// Random point lights around the mesh, 0.6 to 2.0 bounding diagonals from its centre (so
/// outside its bounding sphere, half a diagonal, and close enough for wide silhouettes), and
/// one directional light in four.
fn lights(mesh: &Mesh, seed: u64, n: usize) -> Vec<VolumeLight> {
    let b = mesh.bounds().unwrap();
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|i| {
            let d = loop {
                let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
                if let Some(u) = v.try_normalize() {
                    break u;
                }
            };
            if i % 4 == 3 {
                VolumeLight::Directional { toward_light: d }
            } else {
                let k = 0.6 + 1.4 * rng.next_f32();
                VolumeLight::Point(b.center() + d * b.diagonal_length() * k)
            }
        })
        .collect()
}

/// Checks that every directed edge of the volume is matched by its reverse, and that the
/// silhouette forms closed loops. Returns the volume's triangle count.
fn check_closed(
    caster: &Caster,
    light: VolumeLight,
    s: &mut Silhouette,
    v: &mut ShadowVolume,
) -> usize {
    caster.silhouette(light, s).unwrap();
    let mut degree: HashMap<u32, i64> = HashMap::new();
    for e in s.edges() {
        *degree.entry(e.from.0).or_default() += 1;
        *degree.entry(e.to.0).or_default() -= 1;
    }
    assert!(
        degree.values().all(|&d| d == 0),
        "open silhouette for {light:?}"
    );
    caster.extrude(s, Extrusion::Infinite, v).unwrap();
    let mut balance: HashMap<(u32, u32), i64> = HashMap::new();
    for t in v.indices.chunks_exact(3) {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            *balance.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
        }
    }
    assert!(
        balance.values().all(|&b| b == 0),
        "open volume for {light:?}"
    );
    v.triangle_count()
}

#[test]
fn closed_models_give_closed_volumes_for_100_lights() {
    for file in ["spot.obj", "fandisk.obj", "rocker-arm.obj"] {
        let Some(mesh) = load(file) else { return };
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let naive = NaiveSilhouette::new(&caster);
        let tree = SilhouetteHierarchy::new(&caster);
        let mut inc = IncrementalSilhouette::new(&tree);
        let mut h = HierarchicalSilhouette::new();
        let (mut s, mut v) = (Silhouette::new(), ShadowVolume::new());
        let mut triangles = 0;
        for (i, light) in lights(&mesh, 7, 100).into_iter().enumerate() {
            triangles += check_closed(&caster, light, &mut s, &mut v);
            tree.silhouette(&caster, light, &mut h).unwrap();
            assert_eq!(
                h.sorted_edges(),
                s.sorted_edges(),
                "{file} hierarchical {light:?}"
            );
            inc.update(&tree, &caster, light).unwrap();
            assert_eq!(
                inc.sorted_edges(),
                s.sorted_edges(),
                "{file} incremental {light:?}"
            );
            if i % 10 == 0 {
                let mut n = naive.extract(&caster, light).unwrap();
                n.sort_unstable();
                assert_eq!(n, s.sorted_edges(), "{file} light {light:?}");
            }
        }
        println!(
            "{file}: 100 lights, closed volumes, {} triangles on average",
            triangles / 100
        );
    }
}

#[test]
fn bunny_holes_are_capped_then_volumes_close() {
    let Some(mesh) = load("stanford-bunny.obj") else {
        return;
    };
    assert!(Caster::new(&mesh, OpenMeshPolicy::Reject).is_err());
    let caster = Caster::new(&mesh, OpenMeshPolicy::CapHoles).unwrap();
    let r = caster.report();
    println!("stanford-bunny, CapHoles:\n{r}");
    assert_eq!(r.capped_loops, 5, "{r}");
    assert!(r.uncapped_loops.is_empty());
    assert_eq!(caster.formulation(), CapFormulation::LightFacing);
    let (mut s, mut v) = (Silhouette::new(), ShadowVolume::new());
    for light in lights(&mesh, 11, 100) {
        check_closed(&caster, light, &mut s, &mut v);
    }
}

#[test]
fn teapot_and_suzanne_outcomes() {
    // Under Reject, each is refused with its measured defects (teapot: 1036 boundary
    // edges; suzanne: 42, one edge with three faces and one inconsistently wound edge, the
    // "2 directed edges used twice" of the shared models' README).
    for (file, defects) in [("teapot.obj", (1036, 0, 0)), ("suzanne.obj", (42, 1, 1))] {
        let Some(mesh) = load(file) else { return };
        for policy in [OpenMeshPolicy::DoomBoundary, OpenMeshPolicy::CapHoles] {
            let caster = Caster::new(&mesh, policy).unwrap();
            println!("{file}, {policy:?}:\n{}", caster.report());
            let (mut s, mut v) = (Silhouette::new(), ShadowVolume::new());
            let tree = SilhouetteHierarchy::new(&caster);
            let mut h = HierarchicalSilhouette::new();
            for light in lights(&mesh, 5, 20) {
                check_closed(&caster, light, &mut s, &mut v);
                tree.silhouette(&caster, light, &mut h).unwrap();
                assert_eq!(
                    h.sorted_edges(),
                    s.sorted_edges(),
                    "{file} {policy:?} {light:?}"
                );
            }
        }
        match Caster::new(&mesh, OpenMeshPolicy::Reject) {
            Err(CasterError::Rejected(r)) => {
                println!("{file}, Reject: refused ({r})");
                assert_eq!(
                    (
                        r.boundary_edges.count,
                        r.non_manifold_edges.count,
                        r.inconsistently_wound_edges.count
                    ),
                    defects,
                    "{file}"
                );
            }
            other => panic!("{file} under Reject: {:?}", other.map(|_| "accepted")),
        }
    }
}
