use super::*;
use crate::mesh::Mesh;
use crate::procedural;
use crate::silhouette::OpenMeshPolicy;

/// Leaves whose faces, by an f64 facing test, face both ways.
fn exactly_mixed(tree: &SilhouetteHierarchy, light: VolumeLight) -> usize {
    let l = light.homogeneous().as_dvec4();
    (0..tree.leaf_count())
        .filter(|&k| {
            let (mut f, mut b) = (false, false);
            for s in k * LEAF..k * LEAF + usize::from(tree.leaf_len[k]) {
                let [p, q, r] =
                    tree.slot_triangles[s].map(|i| tree.positions[i as usize].as_dvec3());
                let n = (q - p).cross(r - p);
                let d = n.dot(l.truncate()) - l.w * n.dot(p);
                if d > 0.0 { f = true } else { b = true }
            }
            f && b
        })
        .count()
}

/// Point lights 1.5, 3 and 10 from the origin in three directions, and directional
/// lights in four.
fn lights() -> Vec<VolumeLight> {
    let dirs = [
        Vec3::new(0.3, 1.0, 0.2),
        Vec3::new(-0.7, 0.1, 0.4),
        Vec3::new(0.2, -0.5, -0.9),
    ];
    let mut out = Vec::new();
    for d in dirs {
        for r in [1.5, 3.0, 10.0] {
            out.push(VolumeLight::Point(d.normalize() * r));
        }
        out.push(VolumeLight::Directional { toward_light: d });
    }
    out.push(VolumeLight::Directional {
        toward_light: Vec3::Z,
    });
    out
}

/// The emission's look-ups are exactly those [`HierarchicalSilhouette::twins_checked`]
/// promises, counted here from the caster's own facing: three per light-facing face of a
/// leaf classified face by face, and one per half-edge from a light-facing leaf into such
/// a leaf. (Checking the edges between two uniform leaves one by one gives the same edges
/// more slowly.)
#[test]
fn twins_are_looked_up_only_next_to_leaves_classified_face_by_face() {
    let torus = procedural::torus(1.0, 0.4, 128, 64).unwrap();
    let caster = Caster::new(&torus, OpenMeshPolicy::Reject).unwrap();
    let tree = SilhouetteHierarchy::new(&caster);
    let mut h = HierarchicalSilhouette::new();
    let mut facing = crate::silhouette::Facing::new();
    let [mut front_front, mut front_back] = [0, 0];
    for light in lights() {
        tree.silhouette(&caster, light, &mut h).unwrap();
        caster.classify(light, &mut facing).unwrap();
        let leaf_of = |f: u32| tree.slot_of_face[f as usize] as usize / LEAF;
        let mut expected = 0;
        for f in 0..caster.face_count() as u32 {
            if !facing.faces_light(FaceId(f)) {
                continue;
            }
            let k = leaf_of(f);
            for i in 0..3 {
                let twin = caster.twins[3 * f as usize + i];
                let other = h.states[leaf_of(twin)];
                match (h.states[k], other) {
                    (MIXED, _) | (FRONT, MIXED) => expected += 1,
                    (FRONT, FRONT) if leaf_of(twin) != k => front_front += 1,
                    (FRONT, BACK) => front_back += 1,
                    _ => {}
                }
            }
        }
        assert_eq!(h.twins_checked(), expected, "{light:?}");
    }
    // Both shortcuts were taken, so both are held by the count.
    assert!(
        front_front > 0 && front_back > 0,
        "{front_front} {front_back}"
    );
}

/// A unit square at height `z`, facing +z, centred on `(x, 0)`.
fn square(x: f32, z: f32, first: u32) -> ([Vec3; 4], [[u32; 3]; 2]) {
    let p =
        [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)].map(|(a, b)| Vec3::new(x + a, b, z));
    (
        p,
        [[first, first + 1, first + 2], [first, first + 2, first + 3]],
    )
}

/// The hierarchy's answer (edges or error) is the linear extractor's.
fn agrees(caster: &Caster, tree: &SilhouetteHierarchy, light: VolumeLight) -> bool {
    let mut h = HierarchicalSilhouette::new();
    let mut linear = crate::silhouette::Silhouette::new();
    let a = tree
        .silhouette(caster, light, &mut h)
        .map(|()| h.sorted_edges());
    let b = caster
        .silhouette(light, &mut linear)
        .map(|()| linear.sorted_edges());
    a == b
}

/// Two parallel squares in one leaf, the light a hair above or below either one's plane,
/// so that one square faces it and the other does not. The node's offsets `e` span the
/// squares' distance, and a node near or far from the origin weighs the two distance
/// margins (the pad of the offsets, by the node's scale, and the test's, by the light's
/// distance and the scale) differently. The leaf must never be called all front or all
/// back while one square faces the other way, as it is when either margin takes the
/// wrong sign and outweighs the other.
#[test]
fn a_light_a_hair_from_a_face_plane_is_decided_exactly() {
    let mut decided = 0;
    let mut mixed = 0;
    for x in [0.0f32, 100.0, -1000.0] {
        for low in [-0.5f32, -99.0] {
            let (p0, t0) = square(x, 1.0, 0);
            let (p1, t1) = square(x, low, 4);
            let mesh = Mesh::new([p0, p1].concat(), [t0, t1].concat()).unwrap();
            let caster = Caster::new(&mesh, OpenMeshPolicy::DoomBoundary).unwrap();
            let tree = SilhouetteHierarchy::new(&caster);
            assert_eq!(tree.node_count(), 1);
            for plane in [1.0f32, low] {
                for k in 0..40 {
                    let hair = 1e-7 * 1.5f32.powi(k);
                    for z in [plane - hair, plane + hair] {
                        let light = VolumeLight::Point(Vec3::new(x + 0.1, 0.2, z));
                        assert!(agrees(&caster, &tree, light), "{x} {low} {z}");
                        match tree.nodes[0].classify(light) {
                            MIXED => mixed += 1,
                            _ => decided += 1,
                        }
                    }
                }
            }
        }
    }
    assert!(decided > 0 && mixed > 0, "{decided} {mixed}");
}

/// Two faces 0.5 rad apart in one leaf, and directional lights that graze the tilted
/// one from behind or in front by 1e-8 to 6e-4 rad: the cone (half angle 0.25 rad,
/// widened by its margin) must never call the leaf all front while the tilted face
/// looks away by less than the margin.
#[test]
fn a_light_grazing_a_leaf_s_most_tilted_face_is_decided_exactly() {
    let phi = 0.5f64;
    let flat = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let (c, s) = (phi.cos() as f32, phi.sin() as f32);
    let tilted = [
        Vec3::new(0.0, -0.5, 0.0),
        Vec3::new(0.0, -0.5 - c, s),
        Vec3::new(1.0, -0.5, 0.0),
    ];
    let mesh = Mesh::new([flat, tilted].concat(), vec![[0, 1, 2], [3, 4, 5]]).unwrap();
    let caster = Caster::new(&mesh, OpenMeshPolicy::DoomBoundary).unwrap();
    let tree = SilhouetteHierarchy::new(&caster);
    let [q0, q1, q2] = tilted.map(Vec3::as_dvec3);
    let n = (q1 - q0).cross(q2 - q0).normalize();
    assert!(n.z > 0.8 && (n.z - phi.cos()).abs() < 1e-6, "{n}");
    // In the plane of the two normals, perpendicular to the tilted one, on the flat
    // face's front side.
    let mut t = n.cross(DVec3::X).normalize();
    if t.z < 0.0 {
        t = -t;
    }
    let mut decided = 0;
    for k in 0..50 {
        let delta = 1e-8 * 1.25f64.powi(k);
        for sign in [-1.0, 1.0] {
            let d = t * delta.cos() + n * (sign * delta.sin());
            let light = VolumeLight::Directional {
                toward_light: d.as_vec3(),
            };
            assert!(agrees(&caster, &tree, light), "{delta} {sign}");
            decided += usize::from(tree.nodes[0].classify(light) != MIXED);
        }
    }
    // Lights grazing the tilted face from in front, by more than the margin, are
    // decided.
    assert!(decided > 0, "never decided");
}

/// A sliver whose normal is too ill-conditioned for a cone (its cross product cancels
/// to 1e-6 of its products), wound against its leaf's other face: the leaf cannot be
/// decided by its cone, which leaves the sliver out, and the sliver's exact facing is
/// the linear extractor's.
#[test]
fn an_ill_conditioned_face_keeps_its_leaf_undecided() {
    let e = f32::EPSILON * 8.0;
    let mesh = Mesh::new(
        vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(4.0, 1.0 + e, 0.0),
            Vec3::new(4.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2], [3, 4, 5]],
    )
    .unwrap();
    let caster = Caster::new(&mesh, OpenMeshPolicy::DoomBoundary).unwrap();
    let tree = SilhouetteHierarchy::new(&caster);
    assert!(!tree.nodes[0].decidable);
    let mut facing = crate::silhouette::Facing::new();
    for light in [
        VolumeLight::Directional {
            toward_light: Vec3::Z,
        },
        VolumeLight::Point(Vec3::new(1.0, 0.5, 10.0)),
        VolumeLight::Point(Vec3::new(1.0, 0.5, -10.0)),
    ] {
        caster.classify(light, &mut facing).unwrap();
        // The sliver faces the other way.
        assert_ne!(facing.faces_light(FaceId(0)), facing.faces_light(FaceId(1)));
        assert!(agrees(&caster, &tree, light), "{light:?}");
    }
}

/// The corner where both distance margins can vanish together: a node centred exactly
/// on the origin, and point lights 1e-30 from it. The faces are a fan around a vertex
/// at the origin, so every face plane passes through the centre and the node's offsets
/// `e` are exactly 0; in `f64` they, and whatever the margins' sum leaves after
/// rounding, are of order 1e-17 to 1e-23 instead, far above the light's distance. Each
/// distance margin covers that alone: the pad of the offsets (1e-7 of the node's scale,
/// 3e-7 here) and the test's margin (1e-7 of the light's distance plus the scale). With
/// one removed and the other shrunk to 1e-7 of the light's distance (1e-37), the node
/// is called all front or all back for lights that face its faces both ways.
#[test]
fn a_light_at_the_centre_of_a_node_at_the_origin_is_decided_exactly() {
    let mut rng = gnomon_shadowmath::rng::SplitMix64::new(3);
    let mut r = |lo: f32, hi: f32| lo + (hi - lo) * rng.next_f32();
    let mut facing = crate::silhouette::Facing::new();
    let mut seen = [0usize; 4];
    for i in 0..1000 {
        // Three rim vertices that hold the bounding box's extremes: x and y ±1, z ±0.5,
        // so that the box is centred exactly on the origin.
        let rim = [
            Vec3::new(1.0, r(-0.5, 0.5), 0.5),
            Vec3::new(r(-0.5, 0.5), 1.0, -0.5),
            Vec3::new(-1.0, -1.0, r(-0.4, 0.4)),
        ];
        let mut p = vec![Vec3::ZERO];
        p.extend(rim);
        // Each face starts at one of its two rim vertices (bit k of i says which), so
        // the offsets are computed from different vertices.
        let t: Vec<[u32; 3]> = (0..3u32)
            .map(|k| {
                let (a, b) = (1 + k, 1 + (k + 1) % 3);
                if (i >> k) & 1 == 0 {
                    [a, b, 0]
                } else {
                    [b, 0, a]
                }
            })
            .collect();
        let mesh = Mesh::new(p, t).unwrap();
        let caster = Caster::new(&mesh, OpenMeshPolicy::DoomBoundary).unwrap();
        let tree = SilhouetteHierarchy::new(&caster);
        let node = &tree.nodes[0];
        assert_eq!((tree.node_count(), node.centre), (1, DVec3::ZERO));
        assert!(node.decidable);
        for k in 0..24 {
            let d = Vec3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0));
            let light = VolumeLight::Point(d * 1e-30 + Vec3::new(0.0, 0.0, 1e-31) * k as f32);
            assert!(agrees(&caster, &tree, light), "{rim:?}: {light:?}");
            assert_eq!(node.classify(light), MIXED, "{rim:?}: {light:?}");
            caster.classify(light, &mut facing).unwrap();
            seen[facing.count_facing()] += 1;
        }
    }
    // Lights that face all three faces, none, and some: a node wrongly decided either
    // way disagrees with the linear extractor for some of them.
    assert!(seen.iter().all(|&n| n > 500), "{seen:?}");
}

/// The hierarchy's cost, which BENCHMARKS.md's hierarchical speed-up measures: the
/// leaves classified face by face and the nodes tested, summed over [`lights`], are held
/// to the values the shipped tree gives (measured 2026-12-21) plus 1 % for `acos`, `sin`
/// and `cos` rounding on other platforms. A looser cone, a worse node centre or a node
/// that a directional light can never decide fails here although its edges stay exact.
/// Below, no tree can classify fewer leaves face by face than those that face both ways,
/// and this one classifies fewer than three times as many.
#[test]
fn the_tree_tests_no_more_leaves_and_nodes_than_measured() {
    // (mesh, [point: mixed leaves, nodes], [directional: mixed leaves, nodes])
    let cases = [
        (
            "icosphere",
            procedural::icosphere(6, 1.0).unwrap(),
            [751, 3585],
            [399, 1800],
        ),
        (
            "torus",
            procedural::torus(1.0, 0.4, 256, 128).unwrap(),
            [1082, 5303],
            [613, 2748],
        ),
    ];
    for (name, mesh, point, directional) in cases {
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let tree = SilhouetteHierarchy::new(&caster);
        let mut h = HierarchicalSilhouette::new();
        // [point, directional] × [mixed leaves, nodes, leaves facing both ways]
        let mut sums = [[0usize; 3]; 2];
        for light in lights() {
            tree.silhouette(&caster, light, &mut h).unwrap();
            let sum = &mut sums[usize::from(light.is_directional())];
            sum[0] += h.leaf_counts()[2];
            sum[1] += h.nodes_visited();
            sum[2] += exactly_mixed(&tree, light);
        }
        for (kind, [mixed, nodes, both], measured) in [
            ("point", sums[0], point),
            ("directional", sums[1], directional),
        ] {
            let ceiling = measured.map(|m: usize| m + m.div_ceil(100));
            assert!(
                mixed <= ceiling[0] && nodes <= ceiling[1],
                "{name}, {kind} lights: {mixed} leaves classified face by face and \
                 {nodes} nodes tested; measured {measured:?}"
            );
            assert!(
                both <= mixed && both * 3 > measured[0],
                "{name}, {kind} lights: {both} leaves face both ways, {mixed} classified"
            );
        }
    }
}
