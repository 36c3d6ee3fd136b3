//! Property tests of the mesh core: invariance of the report, detection and repair of
//! winding defects, and no panics on adversarial input.

use glam::{Quat, Vec3};
use gnomon::geometry::{FaceId, Mesh, MeshReport, ReportOptions, orient, procedural};
use proptest::prelude::*;

/// The parts of a report that must not depend on how the mesh is indexed or placed.
#[derive(Debug, PartialEq)]
struct Summary {
    counts: [usize; 9],
    flags: [bool; 4],
    euler: i64,
    genus: Option<u64>,
}

fn summary(m: &Mesh) -> Summary {
    let r = MeshReport::new(m, ReportOptions::default());
    Summary {
        counts: [
            r.face_count,
            r.edge_count,
            r.referenced_vertex_count,
            r.boundary_edges.count,
            r.non_manifold_edges.count,
            r.inconsistently_wound_edges.count,
            r.bowtie_vertices.count,
            r.degenerate_faces.count,
            r.components,
        ],
        flags: [
            r.is_closed(),
            r.is_edge_manifold(),
            r.is_vertex_manifold(),
            r.is_oriented(),
        ],
        euler: r.euler_characteristic,
        genus: r.genus(),
    }
}

fn closed_mesh() -> impl Strategy<Value = (Mesh, u64)> {
    prop_oneof![
        (0u32..3, 0.1f32..10.0).prop_map(|(l, r)| (procedural::icosphere(l, r).unwrap(), 0)),
        (3u32..20, 3u32..10).prop_map(|(s, t)| (procedural::torus(2.0, 0.5, s, t).unwrap(), 1)),
        (1u32..4, 1u32..4, 3u32..8).prop_map(|(p, q, t)| {
            (
                procedural::torus_knot(p, q, 1.0, 0.1, 16 * (p + q) + 8, t).unwrap(),
                1,
            )
        }),
        (1u32..5).prop_map(|n| (procedural::cuboid(Vec3::new(1.0, 2.0, 0.5), n).unwrap(), 0)),
        (3u32..16, 2u32..10).prop_map(|(s, r)| (procedural::uv_sphere(s, r, 1.0).unwrap(), 0)),
    ]
}

/// A deterministic permutation of 0..n from a seed (Fisher-Yates with SplitMix64).
fn permutation(n: usize, seed: u64) -> Vec<usize> {
    let mut rng = gnomon::shadowmath::rng::SplitMix64::new(seed);
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        p.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    p
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn procedural_meshes_satisfy_euler((mesh, genus) in closed_mesh()) {
        let r = MeshReport::new(&mesh, ReportOptions::default());
        prop_assert!(r.is_closed() && r.is_vertex_manifold() && r.is_oriented());
        prop_assert_eq!(r.euler_characteristic, 2 - 2 * genus as i64);
        prop_assert_eq!(r.genus(), Some(genus));
    }

    #[test]
    fn the_report_ignores_indexing_and_placement(
        (mesh, _) in closed_mesh(),
        seed in any::<u64>(),
        rotate_by in 0usize..3,
        axis in (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
        angle in 0.0f32..6.3,
        shift in (-100.0f32..100.0, -100.0f32..100.0, -100.0f32..100.0),
    ) {
        let base = summary(&mesh);
        let (positions, tris) = mesh.clone().into_parts();

        // Triangle permutation.
        let order = permutation(tris.len(), seed);
        let permuted: Vec<[u32; 3]> = order.iter().map(|&i| tris[i]).collect();
        prop_assert_eq!(&summary(&Mesh::new(positions.clone(), permuted).unwrap()), &base);

        // Index rotation abc -> bca (or cab).
        let rotated: Vec<[u32; 3]> = tris.iter().map(|t| {
            let mut t = *t;
            t.rotate_left(rotate_by);
            t
        }).collect();
        prop_assert_eq!(&summary(&Mesh::new(positions.clone(), rotated).unwrap()), &base);

        // Vertex re-indexing.
        let new_of_old = permutation(positions.len(), seed ^ 0xABCD);
        let mut moved = vec![Vec3::ZERO; positions.len()];
        for (old, &new) in new_of_old.iter().enumerate() {
            moved[new] = positions[old];
        }
        let reindexed: Vec<[u32; 3]> = tris.iter().map(|t| t.map(|v| new_of_old[v as usize] as u32)).collect();
        prop_assert_eq!(&summary(&Mesh::new(moved, reindexed).unwrap()), &base);

        // Rigid motion.
        let axis = Vec3::from(axis).try_normalize().unwrap_or(Vec3::Y);
        let q = Quat::from_axis_angle(axis, angle);
        let t = Vec3::from(shift);
        let placed = mesh.map_positions(|p| q * p + t).unwrap();
        prop_assert_eq!(&summary(&placed), &base);
        prop_assert!(placed.signed_volume() > 0.0);
    }

    #[test]
    fn one_flipped_face_is_detected_and_repaired((mesh, _) in closed_mesh(), pick in any::<prop::sample::Index>()) {
        let mut broken = mesh.clone();
        let f = FaceId(pick.index(mesh.triangle_count()) as u32);
        broken.flip_face(f);
        let r = MeshReport::new(&broken, ReportOptions::default());
        prop_assert!(!r.is_oriented());
        prop_assert_eq!(r.inconsistently_wound_edges.count, 3);
        let repair = orient(&mut broken);
        prop_assert_eq!(repair.flipped_faces, 1);
        prop_assert!(repair.non_orientable.is_empty());
        prop_assert_eq!(broken, mesh);
    }

    #[test]
    fn an_inside_out_mesh_is_turned_outward((mesh, _) in closed_mesh()) {
        let mut inverted = mesh.clone();
        for f in 0..mesh.triangle_count() as u32 {
            inverted.flip_face(FaceId(f));
        }
        prop_assert!(inverted.signed_volume() < 0.0);
        let repair = orient(&mut inverted);
        prop_assert_eq!(repair.turned_outward, 1);
        prop_assert_eq!(inverted, mesh);
    }

    /// Arbitrary floats (NaN, inf, subnormal, huge) and indices: an error or a report,
    /// never a panic.
    #[test]
    fn adversarial_meshes_never_panic(
        coords in prop::collection::vec(prop::num::f32::ANY, 0..60),
        tris in prop::collection::vec((0u32..24, 0u32..24, 0u32..24), 0..40),
    ) {
        let positions: Vec<Vec3> = coords.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
        let tris: Vec<[u32; 3]> = tris.into_iter().map(|(a, b, c)| [a, b, c]).collect();
        if let Ok(mut mesh) = Mesh::new(positions, tris) {
            let r = MeshReport::new(&mesh, ReportOptions::default());
            let _ = r.to_string();
            let _ = orient(&mut mesh);
            let _ = gnomon::geometry::weld(&mesh, gnomon::geometry::WeldOptions::within(0.5));
        }
    }
}

#[test]
fn a_moebius_strip_is_reported_non_orientable_and_left_alone() {
    let n = 12u32;
    let mut p = Vec::new();
    for i in 0..n {
        let t = i as f32 / n as f32 * std::f32::consts::TAU;
        let (c, s) = ((t / 2.0).cos(), (t / 2.0).sin());
        let centre = Vec3::new(t.cos(), 0.0, t.sin()) * 2.0;
        let across = Vec3::new(c * t.cos(), s, c * t.sin()) * 0.3;
        p.push(centre - across);
        p.push(centre + across);
    }
    let mut tris = Vec::new();
    for i in 0..n {
        let (a, b) = (2 * i, 2 * i + 1);
        // The last strip joins the first with a half twist.
        let (c, d) = if i + 1 == n {
            (1, 0)
        } else {
            (2 * i + 2, 2 * i + 3)
        };
        tris.push([a, c, b]);
        tris.push([b, c, d]);
    }
    let mut mesh = Mesh::new(p, tris).unwrap();
    let before = mesh.clone();
    let r = MeshReport::new(&mesh, ReportOptions::default());
    // One boundary curve of 2n edges; its directions flip at the twist, so it is traced as
    // open chains.
    assert_eq!(r.boundary_edges.count, 2 * n as usize, "{r}");
    assert!(r.is_vertex_manifold(), "{r}");
    let repair = orient(&mut mesh);
    assert_eq!(repair.non_orientable, vec![FaceId(0)]);
    assert_eq!(mesh, before);
}

#[test]
fn an_obj_with_a_million_vertices_imports_with_file_indexing() {
    let n = 1_000_000usize;
    let mut text = String::with_capacity(n * 20);
    for i in 0..n {
        text += &format!("v {} {} 0\n", i % 1000, i / 1000);
    }
    text += "f 1 2 1001\nf -1 -2 -1001\n";
    let import =
        gnomon::geometry::parse_obj(text.as_bytes(), gnomon::geometry::ObjOptions::default())
            .unwrap();
    assert_eq!(import.mesh.vertex_count(), n);
    assert_eq!(
        import.mesh.triangles(),
        &[[0, 1, 1000], [999_999, 999_998, 998_999]]
    );
    let r = MeshReport::new(&import.mesh, ReportOptions::default());
    assert_eq!(r.referenced_vertex_count, 6);
}
