//! Properties of silhouettes and shadow volumes over generated closed meshes.

use glam::{DVec3, Quat, Vec3, Vec4};
use gnomon_geometry::silhouette::*;
use gnomon_geometry::{Mesh, MeshReport, ReportOptions, VertexId, procedural};
use proptest::prelude::*;
use std::collections::HashMap;

fn rigid(mesh: &Mesh, axis: Vec3, angle: f32, offset: Vec3) -> Mesh {
    let q = Quat::from_axis_angle(axis.try_normalize().unwrap_or(Vec3::Y), angle);
    mesh.map_positions(|p| q * p + offset).unwrap()
}

fn closed_mesh() -> impl Strategy<Value = Mesh> {
    let base = prop_oneof![
        (1u32..4).prop_map(|l| procedural::icosphere(l, 1.0).unwrap()),
        (8u32..24, 4u32..10).prop_map(|(s, t)| procedural::torus(1.0, 0.35, s, t).unwrap()),
        (1u32..4, 2u32..5, 48u32..96).prop_map(|(p, q, s)| {
            let q = if q % p == 0 { q + 1 } else { q };
            procedural::torus_knot(p, q, 1.0, 0.2, s, 6).unwrap()
        }),
    ];
    (
        base,
        prop::array::uniform3(-1.0f32..1.0),
        0.0f32..6.3,
        prop::array::uniform3(-3.0f32..3.0),
    )
        .prop_map(|(m, axis, angle, offset)| rigid(&m, Vec3::from(axis), angle, Vec3::from(offset)))
}

fn light_near(mesh: &Mesh) -> impl Strategy<Value = VolumeLight> + use<> {
    let b = mesh.bounds().unwrap();
    let (c, r) = (b.center(), b.diagonal_length());
    prop_oneof![
        (prop::array::uniform3(-1.0f32..1.0), 0.7f32..3.0).prop_map(move |(d, k)| {
            let d = Vec3::from(d).try_normalize().unwrap_or(Vec3::Y);
            VolumeLight::Point(c + d * r * k)
        }),
        prop::array::uniform3(-1.0f32..1.0).prop_map(|d| VolumeLight::Directional {
            toward_light: Vec3::from(d).try_normalize().unwrap_or(Vec3::Z)
        }),
    ]
}

fn mesh_and_light() -> impl Strategy<Value = (Mesh, VolumeLight)> {
    closed_mesh().prop_flat_map(|m| {
        let l = light_near(&m);
        (Just(m), l)
    })
}

/// In-degree equals out-degree at every vertex: the edges form closed directed loops.
/// Returns the largest total degree.
fn check_loops(edges: &[DirectedEdge]) -> usize {
    let mut degree: HashMap<VertexId, (i64, usize)> = HashMap::new();
    for e in edges {
        let a = degree.entry(e.from).or_default();
        a.0 += 1;
        a.1 += 1;
        let b = degree.entry(e.to).or_default();
        b.0 -= 1;
        b.1 += 1;
    }
    for (v, (balance, total)) in &degree {
        assert_eq!(*balance, 0, "vertex {v:?} is not on a closed loop");
        assert_eq!(total % 2, 0, "vertex {v:?} has odd degree");
    }
    degree.values().map(|d| d.1).max().unwrap_or(0)
}

/// The volume as a mesh whose far copies are distinct vertices, and whether every directed
/// edge is matched by its reverse.
fn volume_mesh(volume: &ShadowVolume) -> (Mesh, bool) {
    let positions: Vec<Vec3> = volume.vertices.iter().map(|v| v.truncate()).collect();
    let tris: Vec<[u32; 3]> = volume
        .indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    let mut balance: HashMap<(u32, u32), i64> = HashMap::new();
    for t in &tris {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            *balance.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
        }
    }
    let balanced = balance.values().all(|&b| b == 0);
    (Mesh::new(positions, tris).unwrap(), balanced)
}

/// Möller–Trumbore in f64: `Some(true)` for a hit with t in (0, t_max), `Some(false)` for a
/// clear miss, `None` when the ray passes within `eps` (barycentric) of the triangle's
/// border or its ends are on the triangle's plane.
fn ray_hits(o: DVec3, d: DVec3, t_max: f64, a: DVec3, b: DVec3, c: DVec3) -> Option<bool> {
    let eps = 1e-6;
    let (e1, e2) = (b - a, c - a);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-14 * e1.length() * e2.length() * d.length() {
        return Some(false);
    }
    let s = o - a;
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = d.dot(q) / det;
    let t = e2.dot(q) / det;
    let inside = u > eps && v > eps && u + v < 1.0 - eps;
    let outside = u < -eps || v < -eps || u + v > 1.0 + eps;
    let in_range = t > eps && t < t_max - eps;
    let out_range = t < -eps || t > t_max + eps;
    if (inside && in_range) || outside || out_range {
        Some(inside && in_range)
    } else {
        None
    }
}

/// Whether the shadow ray from `p` to the light hits one of `faces`; `None` when unsure.
fn shadow_ray(mesh: &Mesh, faces: &[usize], light: VolumeLight, p: Vec3) -> Option<bool> {
    let o = p.as_dvec3();
    let (d, t_max) = match light {
        VolumeLight::Point(l) => (l.as_dvec3() - o, 1.0),
        VolumeLight::Directional { toward_light } => (toward_light.as_dvec3(), 1e9),
    };
    let mut hit = false;
    for &f in faces {
        let [a, b, c] = mesh.triangles()[f].map(|i| mesh.positions()[i as usize].as_dvec3());
        hit |= ray_hits(o, d, t_max, a, b, c)?;
    }
    Some(hit)
}

fn all_faces(mesh: &Mesh) -> Vec<usize> {
    (0..mesh.triangle_count()).collect()
}

fn sample_points(mesh: &Mesh, seed: u64, n: usize) -> Vec<Vec3> {
    let b = mesh.bounds().unwrap();
    let (c, r) = (b.center(), b.diagonal_length());
    let mut rng = gnomon_shadowmath::rng::SplitMix64::new(seed);
    (0..n)
        .map(|_| {
            let u = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
            c + u * r * 1.5
        })
        .collect()
}

/// `mesh` with its faces in an order drawn from `seed` (a closed mesh stays closed).
fn shuffled(mesh: &Mesh, seed: u64) -> Mesh {
    let mut tris = mesh.triangles().to_vec();
    let mut rng = gnomon_shadowmath::rng::SplitMix64::new(seed);
    for i in (1..tris.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        tris.swap(i, j);
    }
    Mesh::new(mesh.positions().to_vec(), tris).unwrap()
}

/// Small generated meshes, and a 20 k-face sphere whose blocks of 64 faces are often all
/// light-facing (so the pair loop's block skip runs), in their own face order or shuffled
/// (so that the twins leave their blocks and the caster chooses the masked loop).
fn ordered_or_shuffled_mesh() -> impl Strategy<Value = Mesh> {
    (
        prop_oneof![
            3 => closed_mesh(),
            1 => Just(procedural::icosphere(5, 1.0).unwrap()),
            1 => (4u32..12).prop_map(|s| procedural::torus_knot(2, 3, 1.0, 0.25, 100 * s, 10).unwrap()),
        ],
        any::<u64>(),
        any::<bool>(),
    )
        .prop_map(|(m, seed, shuffle)| if shuffle { shuffled(&m, seed) } else { m })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Both pair loops give the same edges in the same order, and they are the naive
    /// loop's; the parallel path agrees with both.
    #[test]
    fn both_pair_loops_give_the_naive_edges(
        (mesh, light) in ordered_or_shuffled_mesh().prop_flat_map(|m| {
            let l = light_near(&m);
            (Just(m), l)
        })
    ) {
        let mut caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let mut naive = NaiveSilhouette::new(&caster).extract(&caster, light).unwrap();
        naive.sort_unstable();
        let mut by_loop = Vec::new();
        for pair_loop in [PairLoop::Branching, PairLoop::Masked] {
            caster.set_pair_loop(pair_loop);
            prop_assert_eq!(caster.pair_loop(), pair_loop);
            let mut s = Silhouette::new();
            caster.silhouette(light, &mut s).unwrap();
            prop_assert_eq!(&s.sorted_edges(), &naive, "{:?}", pair_loop);
            #[cfg(feature = "parallel")]
            {
                let mut p = Silhouette::new();
                caster.silhouette_split(light, &mut p).unwrap();
                prop_assert_eq!(p.edges(), s.edges(), "{:?}", pair_loop);
                prop_assert_eq!(p.words_visited(), s.words_visited());
            }
            by_loop.push((s.edges().to_vec(), s.words_visited()));
        }
        prop_assert_eq!(&by_loop[0], &by_loop[1]);
    }
}

/// A point light on the surface gives the same error, naming the same lowest face, from
/// the split classification (faces in both runs hold the light) as from the linear one.
#[cfg(feature = "parallel")]
#[test]
fn the_split_names_the_lowest_face_holding_the_light() {
    let sphere = procedural::icosphere(5, 1.0).unwrap();
    let caster = Caster::new(&sphere, OpenMeshPolicy::Reject).unwrap();
    // Vertices whose faces lie in both halves of the face order (both runs on two threads).
    let half = sphere.triangle_count() / 2;
    let mut first_half = vec![false; sphere.vertex_count()];
    let mut second_half = vec![false; sphere.vertex_count()];
    for (f, t) in sphere.triangles().iter().enumerate() {
        for &v in t {
            if f < half {
                first_half[v as usize] = true;
            } else {
                second_half[v as usize] = true;
            }
        }
    }
    let straddling: Vec<usize> = (0..sphere.vertex_count())
        .filter(|&v| first_half[v] && second_half[v])
        .take(8)
        .collect();
    assert!(
        !straddling.is_empty(),
        "no vertex with faces in both halves"
    );
    for light in straddling
        .iter()
        .map(|&v| VolumeLight::Point(sphere.positions()[v]))
    {
        let (mut a, mut b) = (Facing::new(), Facing::new());
        let linear = caster.classify(light, &mut a).unwrap_err();
        let split = caster.classify_split(light, &mut b).unwrap_err();
        assert!(
            matches!(linear, VolumeError::LightOnSurface { .. }),
            "{linear:?}"
        );
        assert_eq!(linear, split);
        let mut s = Silhouette::new();
        assert_eq!(caster.silhouette_split(light, &mut s).unwrap_err(), linear);
        assert!(s.edges().is_empty());
    }
}

/// The word skip on spheres of 20 k and 82 k faces, whose words are often all light-facing:
/// along 96 lights (directions, and points from just off the surface to far away) the
/// edges are those of every light-facing face whose twin faces away, and the skip leaves
/// most words unvisited.
///
/// The per-light oracle is a twin map built here once, read with the run's own facing bits:
/// it checks the pair loop and its skip, not the facing filter. Every eighth light is also
/// checked against [`NaiveSilhouette`], whose exact predicate is independent of the filter;
/// the naive loop on all 96 lights took 9 of this test's 11.5 s in a debug build.
#[test]
fn the_word_skip_keeps_every_edge_and_skips_most_words() {
    for level in [5, 6] {
        let sphere = procedural::icosphere(level, 1.0).unwrap();
        let caster = Caster::new(&sphere, OpenMeshPolicy::Reject).unwrap();
        let naive = NaiveSilhouette::new(&caster);
        let twin: HashMap<(u32, u32), u32> = caster
            .triangles()
            .iter()
            .enumerate()
            .flat_map(|(f, t)| (0..3).map(move |i| ((t[i], t[(i + 1) % 3]), f as u32)))
            .collect();
        let words = caster.face_count().div_ceil(64);
        let mut rng = gnomon_shadowmath::rng::SplitMix64::new(level.into());
        let mut s = Silhouette::new();
        let (mut visited, mut lights) = (0, 0);
        for k in 0..96 {
            let d = loop {
                let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
                if let Some(u) = v.try_normalize() {
                    break u;
                }
            };
            let light = match k % 3 {
                0 => VolumeLight::Directional { toward_light: d },
                1 => VolumeLight::Point(d * 1.05),
                _ => VolumeLight::Point(d * 4.0),
            };
            caster.silhouette(light, &mut s).unwrap();
            let lit = |f: u32| s.facing().faces_light(gnomon_geometry::FaceId(f));
            let mut expected: Vec<DirectedEdge> = (0..caster.face_count() as u32)
                .filter(|&f| lit(f))
                .flat_map(|f| {
                    let t = caster.triangles()[f as usize];
                    (0..3).map(move |i| (t[i], t[(i + 1) % 3]))
                })
                .filter(|&(a, b)| !lit(twin[&(b, a)]))
                .map(|(a, b)| DirectedEdge {
                    from: VertexId(a),
                    to: VertexId(b),
                })
                .collect();
            expected.sort_unstable();
            assert_eq!(s.sorted_edges(), expected, "level {level}, light {light:?}");
            if k % 8 == 0 {
                let mut naive_edges = naive.extract(&caster, light).unwrap();
                naive_edges.sort_unstable();
                assert_eq!(
                    naive_edges, expected,
                    "naive, level {level}, light {light:?}"
                );
            }
            visited += s.words_visited();
            lights += 1;
        }
        // Measured: 14.4% of the words at level 5 and 7.4% at level 6 (over the lights);
        // with the skip disabled (every block marked never-skip) the upper bound fails, and
        // with a count that never counts, the lower one.
        let share = visited as f64 / (words * lights) as f64;
        assert!(
            (0.03..0.2).contains(&share),
            "level {level}: {share:.3} of the words visited"
        );
    }
}

/// Edges that are not a plain pair of opposite half-edges, against [`NaiveSilhouette`], which
/// groups each edge's faces by direction on its own: three pages on one spine, a cube with
/// one face wound backwards (its edges have two faces running the same way), and two
/// tetrahedra sharing an edge (four faces, two each way: closed, so light-facing caps). The
/// first two are open and take Doom's rule. A caster that mixed up which of an edge's faces
/// run forward, or paired two faces running the same way, reverses or loses edges here.
#[test]
fn non_manifold_edges_give_the_naive_edges() {
    let book = book();
    let flipped = cube_with_a_flipped_face();
    let tetra = |apex: Vec3| {
        let (a, b, c) = (Vec3::new(-0.5, 0.0, 0.0), Vec3::new(0.5, 0.0, 0.0), apex);
        let d = apex.with_y(-apex.y).with_z(-apex.z * 0.5);
        [a, b, c, d]
    };
    let mut p: Vec<Vec3> = tetra(Vec3::new(0.1, 0.8, 0.5)).to_vec();
    p.extend(&tetra(Vec3::new(-0.2, -0.3, -0.9))[2..]);
    let faces = |c: u32, d: u32| {
        let mut f = [[0, 1, c], [0, c, d], [1, d, c], [0, d, 1]];
        let [pa, pb, pc, pd] = [0, 1, c, d].map(|i| p[i as usize]);
        if (pb - pa).cross(pc - pa).dot(pd - pa) > 0.0 {
            f.iter_mut().for_each(|t| t.swap(1, 2));
        }
        f
    };
    let mut t = faces(2, 3).to_vec();
    t.extend(faces(4, 5));
    let twins = Mesh::new(p, t).unwrap();
    let mut rng = gnomon_shadowmath::rng::SplitMix64::new(7);
    for (name, mesh, formulation) in [
        ("book", &book, CapFormulation::DarkFaces),
        ("flipped", &flipped, CapFormulation::DarkFaces),
        ("twin tetrahedra", &twins, CapFormulation::LightFacing),
    ] {
        let caster = Caster::new(mesh, OpenMeshPolicy::DoomBoundary).unwrap();
        assert_eq!(caster.formulation(), formulation, "{name}");
        assert!(caster.report().multiplicity_edges > 0, "{name}");
        let naive = NaiveSilhouette::new(&caster);
        let mut s = Silhouette::new();
        let mut reversed = 0;
        for k in 0..64 {
            let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
            let Some(d) = v.try_normalize() else { continue };
            let light = if k % 2 == 0 {
                VolumeLight::Directional { toward_light: d }
            } else {
                VolumeLight::Point(d * 3.0)
            };
            caster.silhouette(light, &mut s).unwrap();
            let mut expected = naive.extract(&caster, light).unwrap();
            expected.sort_unstable();
            assert_eq!(s.sorted_edges(), expected, "{name}, light {light:?}");
            check_loops(s.edges());
            let mut back: Vec<DirectedEdge> = expected
                .iter()
                .map(|e| DirectedEdge {
                    from: e.to,
                    to: e.from,
                })
                .collect();
            back.sort_unstable();
            reversed += usize::from(back != expected);
        }
        assert!(
            reversed > 32,
            "{name}: the edges' directions were checked on {reversed} lights"
        );
    }
}

/// Double-sided triangles (two faces on the same vertices, opposite windings) are closed,
/// and every one of their edges is a silhouette edge: each light-facing face reports all
/// three. The pair loops' room for the candidate edges they write past the last one kept,
/// and each parallel run's room, are tested at the most edges a caster can give: one
/// such triangle, and 200 of them side by side (several words, so several runs).
#[test]
fn every_edge_a_silhouette_edge_fits_both_pair_loops() {
    for count in [1u32, 200] {
        let mut p = Vec::new();
        let mut t = Vec::new();
        for k in 0..count {
            let o = Vec3::new(k as f32 * 2.0, 0.0, 0.0);
            let v = 3 * k;
            p.extend([o, o + Vec3::X, o + Vec3::Y]);
            t.extend([[v, v + 1, v + 2], [v, v + 2, v + 1]]);
        }
        let mesh = Mesh::new(p, t).unwrap();
        let mut caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        assert_eq!(caster.max_silhouette_edges(), 3 * count as usize);
        for pair_loop in [PairLoop::Branching, PairLoop::Masked] {
            caster.set_pair_loop(pair_loop);
            for light in [
                VolumeLight::Point(Vec3::new(0.2, 0.2, 1.0)),
                VolumeLight::Point(Vec3::new(0.2, 0.2, -1.0)),
            ] {
                let mut s = Silhouette::new();
                caster.silhouette(light, &mut s).unwrap();
                assert_eq!(s.edges().len(), 3 * count as usize, "{pair_loop:?}");
                check_loops(s.edges());
                #[cfg(feature = "parallel")]
                {
                    let mut split = Silhouette::new();
                    caster.silhouette_split(light, &mut split).unwrap();
                    assert_eq!(split.edges(), s.edges(), "{pair_loop:?}");
                }
            }
        }
    }
}

/// The fewest pair edges a caster can have: two triangles sharing one edge (open, so
/// Doom's rule). Lit so that the shared edge is a silhouette edge, both pair loops and the
/// parallel split find it with the four boundary edges, in the room the one pair gives.
#[test]
fn a_caster_with_one_pair_edge_fits_every_loop() {
    let mesh = Mesh::new(
        vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(0.5, 1.0, 0.0),
            Vec3::new(0.5, -1.0, 0.5),
        ],
        vec![[0, 1, 2], [1, 0, 3]],
    )
    .unwrap();
    let mut caster = Caster::new(&mesh, OpenMeshPolicy::DoomBoundary).unwrap();
    let naive = NaiveSilhouette::new(&caster);
    let light = VolumeLight::Point(Vec3::new(0.5, -3.0, 0.5));
    let mut expected = naive.extract(&caster, light).unwrap();
    expected.sort_unstable();
    assert!(
        expected.contains(&DirectedEdge {
            from: VertexId(0),
            to: VertexId(1)
        }) || expected.contains(&DirectedEdge {
            from: VertexId(1),
            to: VertexId(0)
        }),
        "{expected:?}"
    );
    for pair_loop in [PairLoop::Branching, PairLoop::Masked] {
        caster.set_pair_loop(pair_loop);
        let mut s = Silhouette::new();
        caster.silhouette(light, &mut s).unwrap();
        assert_eq!(s.sorted_edges(), expected, "{pair_loop:?}");
        #[cfg(feature = "parallel")]
        {
            let mut split = Silhouette::new();
            caster.silhouette_split(light, &mut split).unwrap();
            assert_eq!(split.sorted_edges(), expected, "{pair_loop:?}, split");
        }
    }
}

/// The caster chooses the masked loop for a scattered face order and the branching loop
/// for a mesh's own coherent order.
#[test]
fn the_pair_loop_follows_the_face_order() {
    let sphere = procedural::icosphere(4, 1.0).unwrap();
    let own = Caster::new(&sphere, OpenMeshPolicy::Reject).unwrap();
    assert!(
        own.twins_in_own_block() > 0.8,
        "{}",
        own.twins_in_own_block()
    );
    assert_eq!(own.pair_loop(), PairLoop::Branching);
    let scattered = Caster::new(&shuffled(&sphere, 3), OpenMeshPolicy::Reject).unwrap();
    assert!(
        scattered.twins_in_own_block() < 0.1,
        "{}",
        scattered.twins_in_own_block()
    );
    assert_eq!(scattered.pair_loop(), PairLoop::Masked);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn silhouettes_close_and_implementations_agree((mesh, light) in mesh_and_light()) {
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let mut s = Silhouette::new();
        caster.silhouette(light, &mut s).unwrap();
        prop_assert!(!s.edges().is_empty());
        check_loops(s.edges());
        let mut naive = NaiveSilhouette::new(&caster).extract(&caster, light).unwrap();
        naive.sort_unstable();
        prop_assert_eq!(&naive, &s.sorted_edges());
        // The facing bits are the exact predicate.
        for (f, t) in mesh.triangles().iter().enumerate() {
            let [a, b, c] = t.map(|i| mesh.positions()[i as usize]);
            prop_assert_eq!(
                s.facing().faces_light(gnomon_geometry::FaceId(f as u32)),
                faces_light(a, b, c, light)
            );
        }
    }

    #[test]
    fn hierarchical_matches_linear((mesh, light) in mesh_and_light()) {
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let tree = SilhouetteHierarchy::new(&caster);
        let mut s = Silhouette::new();
        caster.silhouette(light, &mut s).unwrap();
        let mut h = HierarchicalSilhouette::new();
        tree.silhouette(&caster, light, &mut h).unwrap();
        prop_assert_eq!(h.sorted_edges(), s.sorted_edges());
    }

    #[test]
    fn incremental_matches_linear_along_a_walk(
        mesh in closed_mesh(),
        seed in any::<u64>(),
        step in prop_oneof![Just(1e-4f32), Just(1e-2f32), Just(0.3f32)],
    ) {
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let tree = SilhouetteHierarchy::new(&caster);
        let mut inc = IncrementalSilhouette::new(&tree);
        let mut s = Silhouette::new();
        let b = mesh.bounds().unwrap();
        let r = b.diagonal_length();
        let mut rng = gnomon_shadowmath::rng::SplitMix64::new(seed);
        let mut jitter = |scale: f32| Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 * scale - scale;
        let mut p = b.center() + Vec3::new(0.3, 1.0, 0.2).normalize() * r * 1.2;
        let mut d = Vec3::new(0.2, 1.0, -0.4);
        for i in 0..40 {
            let light = if (i / 10) % 2 == 1 {
                d += jitter(step);
                VolumeLight::Directional { toward_light: d }
            } else {
                p += jitter(step * r);
                VolumeLight::Point(p)
            };
            let expected = caster.silhouette(light, &mut s).map(|()| s.sorted_edges());
            let got = inc.update(&tree, &caster, light).map(|()| inc.sorted_edges());
            prop_assert_eq!(got.is_ok(), expected.is_ok(), "step {} light {:?}", i, light);
            if let (Ok(a), Ok(b)) = (got, expected) {
                prop_assert_eq!(a, b, "step {} light {:?}", i, light);
            }
        }
    }

    #[test]
    fn volumes_are_closed_and_oriented((mesh, light) in mesh_and_light(), finite in any::<bool>()) {
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let mut s = Silhouette::new();
        caster.silhouette(light, &mut s).unwrap();
        let max_degree = check_loops(s.edges());
        let mut v = ShadowVolume::new();
        let extrusion = if finite { Extrusion::Finite { distance: 50.0 } } else { Extrusion::Infinite };
        caster.extrude(&s, extrusion, &mut v).unwrap();
        let (vm, balanced) = volume_mesh(&v);
        prop_assert!(balanced, "some volume edge is not matched by its reverse");
        let r = MeshReport::new(&vm, ReportOptions::default());
        // A silhouette vertex of degree 4 or more puts 4 or more side triangles on the edge
        // to its far copy: balanced, but not an edge-manifold surface.
        if max_degree == 2 {
            prop_assert!(r.is_closed() && r.is_edge_manifold() && r.is_oriented(), "{r}");
        }
    }

    #[test]
    fn winding_number_is_the_shadow_ray((mesh, light) in mesh_and_light(), seed in any::<u64>()) {
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let mut s = Silhouette::new();
        caster.silhouette(light, &mut s).unwrap();
        let mut v = ShadowVolume::new();
        caster.extrude(&s, Extrusion::Infinite, &mut v).unwrap();
        let faces = all_faces(&mesh);
        let mut checked = 0;
        for p in sample_points(&mesh, seed, 40) {
            let Some(occluded) = shadow_ray(&mesh, &faces, light, p) else { continue };
            let w = volume_winding_number(&v.vertices, &v.indices, p);
            prop_assert!(w >= 0, "negative count {w} at {p}");
            prop_assert_eq!(w > 0, occluded, "point {} light {:?} count {}", p, light, w);
            checked += 1;
        }
        prop_assert!(checked > 20);
    }
}

/// Lights on the planes of faces (and at vertices): the hardest cases for the filter and
/// the cluster cones. Every implementation must agree, errors included.
fn plane_lights(mesh: &Mesh, seed: u64) -> Vec<VolumeLight> {
    let mut rng = gnomon_shadowmath::rng::SplitMix64::new(seed);
    let (p, t) = (mesh.positions(), mesh.triangles());
    (0..24)
        .map(|i| {
            let f = t[(rng.next_u64() % t.len() as u64) as usize].map(|k| p[k as usize]);
            let (u, v) = (rng.next_f32() * 6.0 - 3.0, rng.next_f32() * 6.0 - 3.0);
            match i % 4 {
                0 => VolumeLight::Point(f[0]),
                1 => VolumeLight::Directional {
                    toward_light: f[1] - f[0],
                },
                _ => VolumeLight::Point(f[0] + (f[1] - f[0]) * u + (f[2] - f[0]) * v),
            }
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
    #[test]
    fn implementations_agree_for_lights_on_face_planes(mesh in closed_mesh(), seed in any::<u64>()) {
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let tree = SilhouetteHierarchy::new(&caster);
        let naive = NaiveSilhouette::new(&caster);
        let mut s = Silhouette::new();
        let mut h = HierarchicalSilhouette::new();
        // Which face is reported for a light on the surface may differ; it must hold the
        // light.
        let on_face = |r: Result<Vec<DirectedEdge>, VolumeError>, light: VolumeLight| match r {
            Err(VolumeError::LightOnSurface { face }) => {
                let VolumeLight::Point(l) = light else { panic!("directional on surface") };
                let [a, b, c] = mesh.triangles()[face.0 as usize].map(|i| mesh.positions()[i as usize]);
                assert_eq!(plane_side(a, b, c, light), 0.0);
                let bary = |p: Vec3| (b - a).cross(p - a).dot((b - a).cross(c - a)) >= 0.0
                    && (c - b).cross(p - b).dot((b - a).cross(c - a)) >= 0.0
                    && (a - c).cross(p - c).dot((b - a).cross(c - a)) >= 0.0;
                assert!(bary(l), "face {face:?} does not hold {l}");
                Err(VolumeError::LightOnSurface { face: gnomon_geometry::FaceId(0) })
            }
            other => other,
        };
        for light in plane_lights(&mesh, seed) {
            let linear = on_face(caster.silhouette(light, &mut s).map(|()| s.sorted_edges()), light);
            let hier = on_face(tree.silhouette(&caster, light, &mut h).map(|()| h.sorted_edges()), light);
            let textbook = on_face(naive.extract(&caster, light).map(|mut e| { e.sort_unstable(); e }), light);
            prop_assert_eq!(&linear, &hier, "light {:?}", light);
            prop_assert_eq!(&linear, &textbook, "light {:?}", light);
            if let Ok(edges) = &linear {
                check_loops(edges);
            }
        }
    }
}

#[cfg(feature = "parallel")]
proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]
    #[test]
    fn parallel_matches_linear((mesh, light) in mesh_and_light()) {
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let (mut a, mut b) = (Silhouette::new(), Silhouette::new());
        caster.silhouette(light, &mut a).unwrap();
        // These meshes are below PARALLEL_MIN_FACES, so test the split itself too.
        caster.silhouette_parallel(light, &mut b).unwrap();
        prop_assert_eq!(a.edges(), b.edges());
        prop_assert_eq!(a.facing(), b.facing());
        caster.silhouette_split(light, &mut b).unwrap();
        prop_assert_eq!(a.edges(), b.edges());
        prop_assert_eq!(a.facing(), b.facing());
        let mut facing = Facing::new();
        caster.classify_split(light, &mut facing).unwrap();
        prop_assert_eq!(a.facing(), &facing);
        let mut facing = Facing::new();
        caster.classify_parallel(light, &mut facing).unwrap();
        prop_assert_eq!(a.facing(), &facing);
    }
}

fn closed_volume(caster: &Caster, light: VolumeLight) -> ShadowVolume {
    let mut s = Silhouette::new();
    caster.silhouette(light, &mut s).unwrap();
    check_loops(s.edges());
    let mut v = ShadowVolume::new();
    caster.extrude(&s, Extrusion::Infinite, &mut v).unwrap();
    let (_, balanced) = volume_mesh(&v);
    assert!(balanced, "volume not closed for {light:?}");
    v
}

#[test]
fn light_on_an_edge_line_and_on_face_planes() {
    let cube = procedural::cuboid(Vec3::ONE, 2).unwrap();
    let caster = Caster::new(&cube, OpenMeshPolicy::Reject).unwrap();
    // On the line of a cube edge, outside the cube: on two face planes at once.
    closed_volume(&caster, VolumeLight::Point(Vec3::new(1.0, 1.0, 4.0)));
    // On the plane of the top faces, outside the cube.
    closed_volume(&caster, VolumeLight::Point(Vec3::new(3.0, 1.0, 0.25)));
    // Directional, parallel to three face planes... grazing the top.
    closed_volume(
        &caster,
        VolumeLight::Directional {
            toward_light: Vec3::X,
        },
    );
    closed_volume(
        &caster,
        VolumeLight::Directional {
            toward_light: Vec3::new(1.0, 1.0, 0.0),
        },
    );
}

#[test]
fn light_at_a_vertex_or_on_a_face_is_reported() {
    let cube = procedural::cuboid(Vec3::ONE, 1).unwrap();
    let caster = Caster::new(&cube, OpenMeshPolicy::Reject).unwrap();
    let mut s = Silhouette::new();
    for p in [
        Vec3::ONE,
        Vec3::new(1.0, 0.2, 0.3),
        Vec3::new(1.0, 0.0, 1.0),
    ] {
        let e = caster
            .silhouette(VolumeLight::Point(p), &mut s)
            .unwrap_err();
        assert!(matches!(e, VolumeError::LightOnSurface { .. }), "{p}: {e}");
        assert!(s.edges().is_empty());
        let mut v = ShadowVolume::new();
        assert_eq!(
            caster.extrude(&s, Extrusion::Infinite, &mut v),
            Err(VolumeError::SilhouetteMismatch)
        );
    }
}

#[test]
fn light_inside_a_closed_caster_is_reported() {
    let sphere = procedural::icosphere(2, 1.0).unwrap();
    let caster = Caster::new(&sphere, OpenMeshPolicy::Reject).unwrap();
    let mut s = Silhouette::new();
    let e = caster
        .silhouette(VolumeLight::Point(Vec3::new(0.1, 0.2, 0.0)), &mut s)
        .unwrap_err();
    assert_eq!(e, VolumeError::LightInsideCaster { winding: 1 });
    assert!(e.to_string().contains("inside"));
    // Inside the bounding box but outside the sphere: fine.
    caster
        .silhouette(VolumeLight::Point(Vec3::new(0.95, 0.95, 0.0)), &mut s)
        .unwrap();
    let e = NaiveSilhouette::new(&caster)
        .extract(&caster, VolumeLight::Point(Vec3::ZERO))
        .unwrap_err();
    assert_eq!(e, VolumeError::LightInsideCaster { winding: 1 });
}

#[test]
fn bad_lights_and_extrusions_are_errors() {
    let sphere = procedural::icosphere(1, 1.0).unwrap();
    let caster = Caster::new(&sphere, OpenMeshPolicy::Reject).unwrap();
    let mut s = Silhouette::new();
    assert!(matches!(
        caster.silhouette(VolumeLight::Point(Vec3::new(f32::NAN, 0.0, 0.0)), &mut s),
        Err(VolumeError::Light(_))
    ));
    assert!(matches!(
        caster.silhouette(
            VolumeLight::Directional {
                toward_light: Vec3::ZERO
            },
            &mut s
        ),
        Err(VolumeError::Light(_))
    ));
    caster
        .silhouette(VolumeLight::Point(Vec3::splat(5.0)), &mut s)
        .unwrap();
    let mut v = ShadowVolume::new();
    for d in [0.0, -1.0, f32::INFINITY, f32::NAN] {
        assert!(matches!(
            caster.extrude(&s, Extrusion::Finite { distance: d }, &mut v),
            Err(VolumeError::BadExtrusion { .. })
        ));
    }
    // A silhouette from another caster.
    let other = Caster::new(
        &procedural::icosphere(2, 1.0).unwrap(),
        OpenMeshPolicy::Reject,
    )
    .unwrap();
    assert_eq!(
        other.extrude(&s, Extrusion::Infinite, &mut v),
        Err(VolumeError::SilhouetteMismatch)
    );
}

#[test]
fn directional_volumes_have_one_apex_and_no_far_cap() {
    let knot = procedural::torus_knot(2, 3, 1.0, 0.25, 96, 8).unwrap();
    let caster = Caster::new(&knot, OpenMeshPolicy::Reject).unwrap();
    let v = closed_volume(
        &caster,
        VolumeLight::Directional {
            toward_light: Vec3::new(0.3, 1.0, 0.2),
        },
    );
    assert_eq!(v.vertices.len(), knot.vertex_count() + 1);
    assert!(v.far_cap.is_empty());
    assert_eq!(
        *v.vertices.last().unwrap(),
        Vec4::new(-0.3, -1.0, -0.2, 0.0)
    );
    // Below the knot: in shadow. Take the face that most faces the light and a point 10
    // units down the light's direction from its centroid: the shadow ray from that point
    // meets the face's interior, so the z-fail count there is positive.
    let toward = Vec3::new(0.3, 1.0, 0.2).normalize();
    let p = knot.positions();
    let (centroid, facing) = knot
        .triangles()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| p[i as usize]);
            (
                (a + b + c) / 3.0,
                (b - a).cross(c - a).normalize().dot(toward),
            )
        })
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .unwrap();
    assert!(facing > 0.99, "a face looks at the light: {facing}");
    let below = centroid - 10.0 * toward;
    let w = volume_winding_number(&v.vertices, &v.indices, below);
    assert!(w >= 1, "in shadow: winding {w} at {below}");
    // Above it: lit. Every point of the knot is below this one along the light.
    let top = p.iter().map(|q| q.dot(toward)).fold(f32::MIN, f32::max);
    let above = centroid + (top - centroid.dot(toward) + 1.0) * toward;
    assert_eq!(
        volume_winding_number(&v.vertices, &v.indices, above),
        0,
        "lit at {above}"
    );
}

#[test]
fn an_edges_side_triangles_depend_only_on_its_vertex_ids() {
    // The diagonal of an edge's side quad joins the lower id's near copy to the higher
    // id's far copy, whichever way the edge runs.
    let cube = procedural::cuboid(Vec3::ONE, 1).unwrap();
    let caster = Caster::new(&cube, OpenMeshPolicy::Reject).unwrap();
    let mut s = Silhouette::new();
    caster
        .silhouette(VolumeLight::Point(Vec3::new(0.3, 5.0, 0.2)), &mut s)
        .unwrap();
    let mut v = ShadowVolume::new();
    caster.extrude(&s, Extrusion::Infinite, &mut v).unwrap();
    let n = cube.vertex_count() as u32;
    assert_eq!(s.edges().len(), 4, "the top square's rim");
    for (e, quad) in s.edges().iter().zip(v.z_pass_indices().chunks_exact(6)) {
        let (a, b) = (e.from.0, e.to.0);
        let (lo, hi) = (a.min(b), a.max(b));
        assert!(quad.contains(&lo) && quad.contains(&(hi + n)));
        let diagonal_uses = quad.iter().filter(|&&i| i == lo || i == hi + n).count();
        assert_eq!(diagonal_uses, 4);
    }
}

#[test]
fn coincident_edges_of_two_cubes_give_the_same_side_quad_facing_opposite_ways() {
    // Two unit cubes that touch along one edge (x = y = 1, z in [-1, 1]): under a light
    // above and to the left, that edge is on both silhouettes, once each way. The two side
    // quads must have the same four homogeneous corners, bit for bit, and face opposite
    // ways, so that where the volumes meet their counts cancel instead of leaving a crack.
    let a = procedural::cuboid(Vec3::ONE, 1).unwrap();
    let b = a.map_positions(|p| p + Vec3::new(2.0, 2.0, 0.0)).unwrap();
    let light = Vec3::new(-6.0, 8.0, 0.4);
    let quad_on_shared_edge = |mesh: &Mesh| {
        let caster = Caster::new(mesh, OpenMeshPolicy::Reject).unwrap();
        let mut s = Silhouette::new();
        caster
            .silhouette(VolumeLight::Point(light), &mut s)
            .unwrap();
        let mut v = ShadowVolume::new();
        caster.extrude(&s, Extrusion::Infinite, &mut v).unwrap();
        let p = caster.positions();
        let on_edge = |q: Vec3| q.x == 1.0 && q.y == 1.0;
        let k = s
            .edges()
            .iter()
            .position(|e| on_edge(p[e.from.0 as usize]) && on_edge(p[e.to.0 as usize]))
            .expect("the shared edge is on the silhouette");
        let quad: Vec<Vec4> = v.z_pass_indices()[6 * k..6 * k + 6]
            .iter()
            .map(|&i| v.vertices[i as usize])
            .collect();
        quad
    };
    let (qa, qb) = (quad_on_shared_edge(&a), quad_on_shared_edge(&b));
    let corners = |q: &[Vec4]| {
        let mut c: Vec<[u32; 4]> = q.iter().map(|v| v.to_array().map(f32::to_bits)).collect();
        c.sort_unstable();
        c.dedup();
        c
    };
    assert_eq!(corners(&qa), corners(&qb));
    assert_eq!(corners(&qa).len(), 4);
    // Facing: a far corner (w = 0) stands for its direction; put it 10 units out.
    let facing = |q: &[Vec4]| {
        let near = q.iter().find(|v| v.w == 1.0).unwrap().truncate();
        let at = |v: Vec4| {
            if v.w == 0.0 {
                near + 10.0 * v.truncate()
            } else {
                v.truncate()
            }
        };
        q.chunks_exact(3)
            .map(|t| (at(t[1]) - at(t[0])).cross(at(t[2]) - at(t[0])))
            .sum::<Vec3>()
    };
    let (fa, fb) = (facing(&qa), facing(&qb));
    assert!(
        fa.normalize().dot(fb.normalize()) < -0.999,
        "{fa} and {fb} face the same way"
    );
}

#[test]
fn hierarchy_and_incremental_touch_few_leaves_on_a_smooth_mesh() {
    let sphere = procedural::icosphere(6, 1.0).unwrap();
    let caster = Caster::new(&sphere, OpenMeshPolicy::Reject).unwrap();
    let tree = SilhouetteHierarchy::new(&caster);
    let leaves = tree.leaf_count();
    assert_eq!(leaves, sphere.triangle_count() / 64);
    let light = Vec3::new(0.3, 1.0, 0.2).normalize() * 3.0;
    let mut h = HierarchicalSilhouette::new();
    tree.silhouette(&caster, VolumeLight::Point(light), &mut h)
        .unwrap();
    let [front, back, mixed] = h.leaf_counts();
    assert!(
        mixed * 10 < leaves,
        "{mixed} of {leaves} leaves classified face by face"
    );
    assert_eq!(front + back + mixed, leaves, "every leaf is counted once");
    assert!(front > 0 && back > 0 && mixed > 1, "{front} {back} {mixed}");
    assert!(
        h.nodes_visited() * 4 < tree.node_count(),
        "{} nodes",
        h.nodes_visited()
    );
    // The root and every leaf classified face by face were visited.
    assert!(h.nodes_visited() > mixed, "{} nodes", h.nodes_visited());
    let mut unsorted = h.edges().to_vec();
    unsorted.sort_unstable();
    let mut linear = Silhouette::new();
    caster
        .silhouette(VolumeLight::Point(light), &mut linear)
        .unwrap();
    assert_eq!(unsorted, linear.sorted_edges());
    assert_eq!(h.sorted_edges(), linear.sorted_edges());

    let mut inc = IncrementalSilhouette::new(&tree);
    inc.update(&tree, &caster, VolumeLight::Point(light))
        .unwrap();
    assert_eq!(inc.leaves_reclassified(), leaves);
    let mut s = Silhouette::new();
    for i in 1..20 {
        let l = VolumeLight::Point(light + Vec3::X * 1e-4 * i as f32);
        inc.update(&tree, &caster, l).unwrap();
        assert!(
            inc.leaves_reclassified() * 20 < leaves,
            "{}",
            inc.leaves_reclassified()
        );
        caster.silhouette(l, &mut s).unwrap();
        assert_eq!(inc.sorted_edges(), s.sorted_edges());
    }
    // Switching to a directional light starts afresh.
    inc.update(
        &tree,
        &caster,
        VolumeLight::Directional {
            toward_light: Vec3::Y,
        },
    )
    .unwrap();
    assert_eq!(inc.leaves_reclassified(), leaves);
}

/// Three triangles on one edge: a book of three pages, open.
fn book() -> Mesh {
    Mesh::new(
        vec![
            Vec3::ZERO,
            Vec3::Y,
            Vec3::X,
            Vec3::new(-0.5, 0.5, 0.8),
            Vec3::new(-0.5, 0.4, -0.9),
        ],
        vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    )
    .unwrap()
}

/// A cube with its top face wound backwards: the top's edges have two faces running the
/// same way.
fn cube_with_a_flipped_face() -> Mesh {
    let (p, mut t) = procedural::cuboid(Vec3::ONE, 1).unwrap().into_parts();
    let top = t
        .iter()
        .position(|f| f.iter().all(|&i| p[i as usize].y > 0.5))
        .unwrap();
    t[top].swap(1, 2);
    Mesh::new(p, t).unwrap()
}

/// An open box: a subdivided cube without its top (+y) faces.
fn open_box() -> Mesh {
    let cube = procedural::cuboid(Vec3::ONE, 2).unwrap();
    let (p, t) = cube.into_parts();
    let keep: Vec<[u32; 3]> = t
        .into_iter()
        .filter(|f| f.iter().any(|&i| p[i as usize].y < 0.999))
        .collect();
    Mesh::new(p, keep).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Doom's rule gives the shadow of the faces turned away from the light; capping gives
    /// the shadow of the closed box.
    #[test]
    fn open_box_policies_match_their_documented_shadows(light in light_near(&open_box()), seed in any::<u64>()) {
        let mesh = open_box();
        let doom = Caster::new(&mesh, OpenMeshPolicy::DoomBoundary).unwrap();
        prop_assert_eq!(doom.formulation(), CapFormulation::DarkFaces);
        let capped = Caster::new(&mesh, OpenMeshPolicy::CapHoles).unwrap();
        prop_assert_eq!(capped.formulation(), CapFormulation::LightFacing);
        let closed = Mesh::new(capped.positions().to_vec(), capped.triangles().to_vec()).unwrap();
        let mut s = Silhouette::new();
        doom.silhouette(light, &mut s).unwrap();
        check_loops(s.edges());
        let dark: Vec<usize> = (0..mesh.triangle_count())
            .filter(|&f| !s.facing().faces_light(gnomon_geometry::FaceId(f as u32)))
            .collect();
        let mut dv = ShadowVolume::new();
        doom.extrude(&s, Extrusion::Infinite, &mut dv).unwrap();
        prop_assert!(volume_mesh(&dv).1, "Doom volume not closed");
        let mut cs = Silhouette::new();
        capped.silhouette(light, &mut cs).unwrap();
        let mut cv = ShadowVolume::new();
        capped.extrude(&cs, Extrusion::Infinite, &mut cv).unwrap();
        let all = all_faces(&closed);
        for p in sample_points(&mesh, seed, 40) {
            if let Some(hit) = shadow_ray(&mesh, &dark, light, p) {
                let w = volume_winding_number(&dv.vertices, &dv.indices, p);
                prop_assert_eq!(w > 0, hit, "Doom: point {} count {}", p, w);
            }
            if let Some(hit) = shadow_ray(&closed, &all, light, p) {
                let w = volume_winding_number(&cv.vertices, &cv.indices, p);
                prop_assert_eq!(w > 0, hit, "capped: point {} count {}", p, w);
            }
        }
    }
}

#[test]
fn cap_failures_say_why() {
    assert!(
        CapFailure::Open.to_string().contains("does not close"),
        "{}",
        CapFailure::Open
    );
    let s = CapFailure::NotPlanar {
        deviation_relative: 0.25,
    }
    .to_string();
    assert!(s.contains("0.250") && s.contains("plane"), "{s}");
}

/// The caster's report, printed, says what preparing it did: the open box's one planar hole
/// capped, and a sphere cut by a saddle left open (its loop is not planar), with Doom's
/// rule for what stays open.
#[test]
fn caster_reports_say_what_was_done() {
    let capped = Caster::new(&open_box(), OpenMeshPolicy::CapHoles).unwrap();
    let text = capped.report().to_string();
    let triangles = capped.report().cap_triangles;
    assert!(triangles > 0, "{text}");
    for line in [
        "policy: CapHoles\n".to_string(),
        "caps: LightFacing\n".to_string(),
        format!("capped loops: 1 ({triangles} triangles)\n"),
        "boundary edges left: 0\n".to_string(),
        "edges counted by multiplicity: 0\n".to_string(),
    ] {
        assert!(text.contains(&line), "{line:?} not in {text:?}");
    }
    let (p, t) = procedural::icosphere(3, 1.0).unwrap().into_parts();
    let keep: Vec<[u32; 3]> = t
        .into_iter()
        .filter(|f| {
            let c = f.iter().map(|&i| p[i as usize]).sum::<Vec3>() / 3.0;
            c.y < 0.2 + 0.8 * (c.x * c.x - c.z * c.z)
        })
        .collect();
    let open = Caster::new(&Mesh::new(p, keep).unwrap(), OpenMeshPolicy::CapHoles).unwrap();
    let report = open.report();
    let text = report.to_string();
    assert_eq!(report.uncapped_loops.len(), 1, "{text}");
    let l = &report.uncapped_loops[0];
    let line = format!(
        "uncapped loop of {} vertices from vertex {}: {}\n",
        l.vertices.len(),
        l.vertices[0].0,
        l.reason
    );
    assert!(text.contains(&line), "{line:?} not in {text:?}");
    assert!(text.contains("caps: DarkFaces\n"), "{text}");
    assert!(
        text.contains(&format!("boundary edges left: {}\n", l.vertices.len())),
        "{text}"
    );
}

/// The planarity test of a hole, on a box without its top whose rim is bent into a saddle:
/// two opposite top corners raised by `h`, the other two lowered by `h`. By symmetry the
/// rim's normal is +y and its centre on y = 1, so its deviation is `h`, and over the rim's
/// diagonal, sqrt(8 + 4h²), that is the reported relative deviation. Caps are refused above
/// 0.25 (h > 0.816): h = 0.5 is capped, h = 1.2 is refused with 0.3235.
#[test]
fn a_bent_rim_is_capped_only_while_nearly_planar() {
    let (p, t) = procedural::cuboid(Vec3::ONE, 1).unwrap().into_parts();
    let keep: Vec<[u32; 3]> = t
        .into_iter()
        .filter(|f| f.iter().any(|&i| p[i as usize].y < 0.999))
        .collect();
    for (h, capped) in [(0.5f32, true), (1.2, false)] {
        let bent: Vec<Vec3> = p
            .iter()
            .map(|&v| {
                if v.y > 0.999 {
                    v + Vec3::Y * h * (v.x * v.z).signum()
                } else {
                    v
                }
            })
            .collect();
        let caster = Caster::new(
            &Mesh::new(bent, keep.clone()).unwrap(),
            OpenMeshPolicy::CapHoles,
        )
        .unwrap();
        let report = caster.report();
        assert_eq!(report.capped_loops, usize::from(capped), "h {h}: {report}");
        if !capped {
            let expected = f64::from(h) / (8.0 + 4.0 * f64::from(h).powi(2)).sqrt();
            assert_eq!(report.uncapped_loops.len(), 1, "{report}");
            let CapFailure::NotPlanar { deviation_relative } = report.uncapped_loops[0].reason
            else {
                panic!("h {h}: {report}");
            };
            assert!(
                (deviation_relative - expected).abs() < 1e-6,
                "h {h}: {deviation_relative} against {expected}"
            );
        }
    }
}

/// A closed mesh with inexact coordinates (scaled and moved by values f32 cannot hold), so
/// that the facing filter's plane coefficients carry rounding error of their own.
fn inexact_sphere(offset: Vec3) -> Mesh {
    procedural::icosphere(2, 1.37)
        .unwrap()
        .map_positions(|p| p * 1.013 + offset)
        .unwrap()
}

/// Lights a few ulps off a face's plane, far out along it: the float filter must see that
/// it cannot decide and leave those faces to the exact predicate.
fn lights_on_face_planes(mesh: &Mesh, faces: usize) -> Vec<(usize, VolumeLight)> {
    let mut out = Vec::new();
    for (f, t) in mesh.triangles().iter().enumerate().take(faces) {
        let [a, b, c] = t.map(|i| mesh.positions()[i as usize].as_dvec3());
        let n = (b - a).cross(c - a).normalize();
        let along = (b - a).normalize();
        let centroid = (a + b + c) / 3.0;
        for k in [-3.0, -1.0, 0.0, 1.0, 3.0] {
            let p = centroid + along * 12.0 + n * k * 2e-6;
            out.push((f, VolumeLight::Point(p.as_vec3())));
        }
    }
    out
}

#[test]
fn lights_a_few_ulps_off_a_face_plane_classify_exactly() {
    for offset in [Vec3::new(0.1, 0.3, 0.7), Vec3::new(300.3, -70.1, 41.9)] {
        let mesh = inexact_sphere(offset);
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let mut s = Silhouette::new();
        let (mut checked, mut unsure_sides) = (0, 0);
        for (f, light) in lights_on_face_planes(&mesh, 80) {
            if caster.silhouette(light, &mut s).is_err() {
                continue;
            }
            checked += 1;
            let [a, b, c] = mesh.triangles()[f].map(|i| mesh.positions()[i as usize]);
            unsure_sides += usize::from(plane_side(a, b, c, light).abs() < 1e-3);
            for (g, t) in mesh.triangles().iter().enumerate() {
                let [a, b, c] = t.map(|i| mesh.positions()[i as usize]);
                assert_eq!(
                    s.facing().faces_light(gnomon_geometry::FaceId(g as u32)),
                    faces_light(a, b, c, light),
                    "offset {offset}, face {g}, light {light:?}"
                );
            }
        }
        assert!(checked >= 350, "{checked} lights checked");
        assert!(unsure_sides > 0, "no light came near a plane");
    }
}

#[test]
fn incremental_follows_a_light_creeping_across_face_planes_far_from_the_origin() {
    // Far from the origin, a plane's d term dominates the facing sums: the slack bound must
    // count it as the filter does.
    let mesh = inexact_sphere(Vec3::new(300.3, -70.1, 41.9));
    let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
    let tree = SilhouetteHierarchy::new(&caster);
    let mut inc = IncrementalSilhouette::new(&tree);
    let mut s = Silhouette::new();
    for (f, t) in mesh.triangles().iter().enumerate().take(12) {
        let [a, b, c] = t.map(|i| mesh.positions()[i as usize].as_dvec3());
        let n = (b - a).cross(c - a).normalize();
        let start = (a + b + c) / 3.0 + (b - a).normalize() * 12.0;
        // Across the plane in steps of about a thousandth of a unit.
        for k in -20..=20 {
            let light = VolumeLight::Point((start + n * (f64::from(k) * 1e-3)).as_vec3());
            let expected = caster.silhouette(light, &mut s).map(|()| s.sorted_edges());
            let got = inc
                .update(&tree, &caster, light)
                .map(|()| inc.sorted_edges());
            assert_eq!(got, expected, "face {f}, step {k}, light {light:?}");
        }
    }
}

#[test]
fn a_light_in_a_face_plane_is_on_the_surface_only_inside_the_face() {
    let cube = procedural::cuboid(Vec3::ONE, 1).unwrap();
    let caster = Caster::new(&cube, OpenMeshPolicy::Reject).unwrap();
    let mut s = Silhouette::new();
    // In the top face's plane (y = 1), beside the cube on every side and past every corner
    // (each triangle's edge and vertex regions): not on a surface.
    let mut beside = Vec::new();
    for (x, z) in [(1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.4), (0.4, 1.0)] {
        for (sx, sz) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
            beside.push(Vec3::new(1.5 * sx * x, 1.0, 1.5 * sz * z));
            beside.push(Vec3::new(3.0 * sx * x, 1.0, 3.0 * sz * z));
        }
    }
    for p in beside {
        assert!(
            caster.silhouette(VolumeLight::Point(p), &mut s).is_ok(),
            "{p} is off the cube"
        );
    }
    // On the top face itself: an error.
    assert!(matches!(
        caster.silhouette(VolumeLight::Point(Vec3::new(0.2, 1.0, 0.3)), &mut s),
        Err(VolumeError::LightOnSurface { .. })
    ));
}

/// The hierarchy and the incremental state give the linear extractor's edges on casters
/// with boundary edges (an open box under Doom's rule) and with edges of more than two faces
/// (a book of three pages, two tetrahedra sharing an edge), which they take from the
/// caster's own rules; and the incremental state refuses a caster that is not its
/// hierarchy's, even one with as many leaves.
#[test]
fn hierarchy_and_incremental_keep_boundary_and_multiplicity_edges() {
    let book = book();
    let flipped = cube_with_a_flipped_face();
    let meshes = [
        (open_box(), OpenMeshPolicy::DoomBoundary),
        (book, OpenMeshPolicy::DoomBoundary),
        (flipped, OpenMeshPolicy::DoomBoundary),
    ];
    let (mut counted, mut linear) = (0, Silhouette::new());
    for (mesh, policy) in meshes {
        let caster = Caster::new(&mesh, policy).unwrap();
        let tree = SilhouetteHierarchy::new(&caster);
        let mut h = HierarchicalSilhouette::new();
        let mut inc = IncrementalSilhouette::new(&tree);
        for light in [
            VolumeLight::Point(Vec3::new(2.5, 3.0, 1.5)),
            VolumeLight::Point(Vec3::new(-3.0, -0.5, 2.0)),
            VolumeLight::Point(Vec3::new(0.3, -4.0, -2.5)),
            VolumeLight::Directional {
                toward_light: Vec3::new(0.2, 1.0, -0.6),
            },
        ] {
            caster.silhouette(light, &mut linear).unwrap();
            counted += caster.report().boundary_edges + caster.report().multiplicity_edges;
            tree.silhouette(&caster, light, &mut h).unwrap();
            inc.update(&tree, &caster, light).unwrap();
            let mut unsorted = inc.edges().to_vec();
            unsorted.sort_unstable();
            assert_eq!(h.sorted_edges(), linear.sorted_edges(), "{light:?}");
            assert_eq!(inc.sorted_edges(), linear.sorted_edges(), "{light:?}");
            assert_eq!(unsorted, linear.sorted_edges(), "{light:?}");
        }
    }
    assert!(counted > 0);

    let sphere = procedural::icosphere(2, 1.0).unwrap();
    let cube = procedural::cuboid(Vec3::ONE, 5).unwrap();
    let (a, b) = (
        Caster::new(&sphere, OpenMeshPolicy::Reject).unwrap(),
        Caster::new(&cube, OpenMeshPolicy::Reject).unwrap(),
    );
    let (ta, tb) = (SilhouetteHierarchy::new(&a), SilhouetteHierarchy::new(&b));
    assert_eq!(ta.leaf_count(), tb.leaf_count(), "as many leaves");
    assert_ne!(a.face_count(), b.face_count());
    let mut inc = IncrementalSilhouette::new(&ta);
    let light = VolumeLight::Point(Vec3::splat(3.0));
    assert_eq!(
        inc.update(&ta, &b, light),
        Err(VolumeError::SilhouetteMismatch)
    );
    inc.update(&ta, &a, light).unwrap();
}

/// What each depth-test method draws: z-pass the sides, z-fail the whole closed volume
/// (sides, near cap and far cap, in that order, covering every index), and the triangle
/// count is that of the whole.
#[test]
fn z_pass_draws_the_sides_and_z_fail_everything() {
    let mesh = procedural::icosphere(2, 1.0).unwrap();
    let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
    let (mut s, mut v) = (Silhouette::new(), ShadowVolume::new());
    for light in [
        VolumeLight::Point(Vec3::new(2.0, 3.0, 1.0)),
        VolumeLight::Directional {
            toward_light: Vec3::new(0.3, 1.0, -0.2),
        },
    ] {
        caster.silhouette(light, &mut s).unwrap();
        for extrusion in [Extrusion::Infinite, Extrusion::Finite { distance: 10.0 }] {
            caster.extrude(&s, extrusion, &mut v).unwrap();
            assert_eq!(v.sides.start, 0);
            assert_eq!(v.sides.end, v.near_cap.start);
            assert_eq!(v.near_cap.end, v.far_cap.start);
            assert_eq!(v.far_cap.end, v.indices.len());
            assert_eq!(v.z_pass_indices(), &v.indices[v.sides.clone()]);
            assert!(!v.z_pass_indices().is_empty() && !v.near_cap.is_empty());
            assert_eq!(v.z_fail_indices(), &v.indices[..]);
            assert_eq!(v.triangle_count() * 3, v.indices.len());
            assert!(v.triangle_count() > s.edges().len());
            // The far copies: away from the light by the distance, or at infinity.
            let n = caster.positions().len();
            for (i, &p) in caster.positions().iter().enumerate() {
                assert_eq!(v.vertices[i], p.extend(1.0));
                let away = match light {
                    VolumeLight::Point(l) => (p - l).normalize(),
                    VolumeLight::Directional { toward_light } => -toward_light.normalize(),
                };
                let far = match (light, extrusion) {
                    (VolumeLight::Directional { .. }, Extrusion::Infinite) => v.vertices[n],
                    _ => v.vertices[n + i],
                };
                match extrusion {
                    Extrusion::Infinite => {
                        assert_eq!(far.w, 0.0);
                        assert!(far.truncate().normalize().distance(away) < 1e-6, "{far}");
                    }
                    Extrusion::Finite { distance } => {
                        let expected = p + away * distance;
                        assert!(
                            far.truncate().distance(expected) < 1e-5 && far.w == 1.0,
                            "{far}"
                        );
                    }
                }
            }
        }
    }
}
