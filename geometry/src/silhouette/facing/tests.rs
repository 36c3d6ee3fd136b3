use super::*;
use crate::procedural;
use crate::silhouette::light::faces_light;

/// A new set has classified no face; classified, it holds one bit per face of the
/// caster, and counts the light-facing ones.
#[test]
fn a_facing_set_is_empty_until_classified() {
    let mut facing = Facing::new();
    assert!(facing.is_empty());
    assert_eq!(facing.len(), 0);
    let mesh = procedural::icosphere(1, 1.0).unwrap();
    let caster =
        crate::silhouette::Caster::new(&mesh, crate::silhouette::OpenMeshPolicy::Reject).unwrap();
    let light = VolumeLight::Directional {
        toward_light: Vec3::Y,
    };
    caster.classify(light, &mut facing).unwrap();
    assert!(!facing.is_empty());
    assert_eq!(facing.len(), caster.face_count());
    let lit = (0..caster.face_count())
        .filter(|&f| facing.faces_light(crate::ids::FaceId(f as u32)))
        .count();
    assert!(lit > 0 && lit < caster.face_count());
    assert_eq!(facing.count_facing(), lit);
}

fn check_against_exact(positions: &[Vec3], tris: &[[u32; 3]], light: VolumeLight) {
    let planes = FacePlanes::new(positions, tris);
    let mut words = vec![0u64; tris.len().div_ceil(64)];
    let _ = planes.classify_words(0, &mut words, light, positions, tris);
    for (f, t) in tris.iter().enumerate() {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        assert_eq!(
            bit(&words, f),
            faces_light(a, b, c, light),
            "face {f} light {light:?}"
        );
    }
}

#[test]
fn filter_agrees_with_exact_on_planes_through_the_light() {
    let mesh = procedural::icosphere(3, 1.0).unwrap();
    let (p, t) = (mesh.positions(), mesh.triangles());
    // Lights exactly on face planes: at vertices, and on the planes of many faces.
    for v in p.iter().take(40) {
        check_against_exact(p, t, VolumeLight::Point(*v));
        check_against_exact(p, t, VolumeLight::Point(*v * 2.0));
    }
    for f in t.iter().take(40) {
        let [a, b, c] = f.map(|i| p[i as usize]);
        // A point on the face's plane (not necessarily exactly representable).
        check_against_exact(p, t, VolumeLight::Point(a + (b - a) * 3.0 + (c - a) * -1.5));
        let n = (b - a).cross(c - a);
        check_against_exact(
            p,
            t,
            VolumeLight::Directional {
                toward_light: (b - a),
            },
        );
        check_against_exact(
            p,
            t,
            VolumeLight::Directional {
                toward_light: n.any_orthonormal_vector(),
            },
        );
    }
}

/// The AVX2 filter gives the scalar filter's bits on every word: meshes at every scale,
/// lights on, near and far from face planes, and planes with NaN and infinite values.
#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_filter_equals_the_scalar_filter() {
    if !simd::avx2() {
        // Counted, and written past the harness's capture (which would hide an
        // `eprintln!` from a passing test). Not a failure: the scalar filter is then
        // the only one that can run.
        use std::sync::atomic::{AtomicUsize, Ordering};
        static SKIPPED: AtomicUsize = AtomicUsize::new(0);
        let n = SKIPPED.fetch_add(1, Ordering::SeqCst) + 1;
        let _ = std::io::Write::write_all(
            &mut std::io::stderr(),
            format!(
                "SKIPPED: avx2_filter_equals_the_scalar_filter: this CPU has no AVX2, so \
                 the scalar filter is the only one ({n} skipped in this test binary)\n"
            )
            .as_bytes(),
        );
        return;
    }
    let mut rng = gnomon_shadowmath::rng::SplitMix64::new(7);
    let mut words = 0;
    for (scale, level) in [(1.0, 3), (1e18, 2), (1e-30, 2), (3.0, 4)] {
        let mesh = procedural::icosphere(level, scale).unwrap();
        let (p, t) = (mesh.positions(), mesh.triangles());
        let mut planes = FacePlanes::new(p, t);
        // Poison a few planes: the filter must call them unsure in both paths.
        planes.nx[5] = f32::NAN;
        planes.d[70] = f32::INFINITY;
        planes.bound[130] = f32::NAN;
        let mut lights: Vec<VolumeLight> = p
            .iter()
            .take(20)
            .map(|&v| VolumeLight::Point(v * 1.0000001))
            .collect();
        for _ in 0..40 {
            let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
            lights.push(VolumeLight::Point(v * scale * 3.0));
            if let Some(d) = v.try_normalize() {
                lights.push(VolumeLight::Directional { toward_light: d });
            }
        }
        for light in lights {
            let terms = LightTerms::new(light);
            for base in (0..planes.len() - 63).step_by(64) {
                assert_eq!(
                    simd::filter_word(&planes, base, &terms),
                    planes.filter_word_scalar(base, 64, &terms),
                    "scale {scale}, word at face {base}, light {light:?}"
                );
                words += 1;
            }
        }
    }
    assert!(words > 10_000, "only {words} words compared");
}

/// A subdivided box: each side is one group of coplanar faces, and lights in the sides'
/// planes (points on the planes' extensions, directions along the sides) leave whole
/// sides unsure. The grouped fallback gives the exact bit of every face.
#[test]
fn coplanar_groups_decide_each_face_exactly() {
    let mesh = procedural::cuboid(Vec3::new(1.0, 0.75, 0.5), 12).unwrap();
    let (p, t) = (mesh.positions(), mesh.triangles());
    let planes = FacePlanes::new(p, t);
    assert!(
        planes.group.get().is_none(),
        "groups are built when first needed"
    );
    let mut groups: Vec<u32> = coplanar_groups(p, t);
    groups.sort_unstable();
    groups.dedup();
    assert_eq!(groups, (0..6).collect::<Vec<u32>>(), "one group per side");
    let b = mesh.bounds().unwrap();
    let lights = [
        VolumeLight::Point(Vec3::new(b.max.x, 3.0, 0.2)),
        VolumeLight::Point(Vec3::new(-2.0, b.min.y, 5.0)),
        VolumeLight::Point(Vec3::new(b.max.x, b.max.y, 9.0)),
        VolumeLight::Directional {
            toward_light: Vec3::X,
        },
        VolumeLight::Directional {
            toward_light: Vec3::new(0.0, 0.6, -0.8),
        },
    ];
    for light in lights {
        check_against_exact(p, t, light);
    }
    let planes = FacePlanes::new(p, t);
    let mut words = vec![0u64; t.len().div_ceil(64)];
    let generic = VolumeLight::Point(Vec3::new(3.1, 2.3, 1.7));
    let _ = planes.classify_words(0, &mut words, generic, p, t);
    assert!(
        planes.group.get().is_none(),
        "a light off every side's plane leaves no face undecided, and builds none"
    );
    let _ = planes.classify_words(0, &mut words, lights[0], p, t);
    assert!(
        planes.group.get().is_some(),
        "a light in a side's plane builds them"
    );
    // A face in no group, and a face whose twin group member is reversed, stay apart.
    let flipped: Vec<[u32; 3]> = t
        .iter()
        .enumerate()
        .map(|(f, &[a, b, c])| if f % 7 == 0 { [a, c, b] } else { [a, b, c] })
        .collect();
    let group = coplanar_groups(p, &flipped);
    for (f, tri) in flipped.iter().enumerate() {
        for (g, other) in flipped.iter().enumerate() {
            if group[f] != NO_GROUP && group[f] == group[g] {
                let n = |t: &[u32; 3]| {
                    let [a, b, c] = t.map(|i| p[i as usize]);
                    (b - a).cross(c - a)
                };
                assert!(n(tri).dot(n(other)) > 0.0, "faces {f} and {g}");
            }
        }
    }
    for light in lights {
        check_against_exact(p, &flipped, light);
    }
}

/// A directional light's length does not matter, down to subnormal lengths where the
/// filter's products underflow: there the filter's absolute term is the whole bound, and
/// a face whose plane holds the light (a dot product of exactly 0) must stay unsure and go
/// to the exact test. A box of 12 faces runs the scalar filter on one partial word; a
/// subdivided box runs full words too (the AVX2 filter where the CPU has it).
#[test]
fn a_subnormal_light_direction_is_classified_exactly() {
    let small = procedural::cuboid(Vec3::new(1.0, 0.75, 0.5), 1).unwrap();
    let large = procedural::cuboid(Vec3::new(1.0, 0.75, 0.5), 6).unwrap();
    assert!(small.triangles().len() < 64 && large.triangles().len() > 64);
    let smallest = f32::from_bits(1);
    for toward_light in [
        Vec3::X * 1e-40,
        Vec3::new(0.0, -3e-41, 0.0),
        Vec3::new(1e-40, 1e-40, 0.0),
        Vec3::new(smallest, 0.0, -smallest),
        Vec3::new(2e-39, -1e-41, 5e-42),
    ] {
        let light = VolumeLight::Directional { toward_light };
        for mesh in [&small, &large] {
            let (p, t) = (mesh.positions(), mesh.triangles());
            check_against_exact(p, t, light);
            // The same light at unit length gives the same bits.
            let planes = FacePlanes::new(p, t);
            let mut tiny = vec![0u64; t.len().div_ceil(64)];
            let mut unit = tiny.clone();
            let _ = planes.classify_words(0, &mut tiny, light, p, t);
            let unit_light = VolumeLight::Directional {
                toward_light: (toward_light.as_dvec3().normalize()).as_vec3(),
            };
            let _ = planes.classify_words(0, &mut unit, unit_light, p, t);
            assert_eq!(tiny, unit, "{toward_light:?}");
        }
    }
}

/// A point light at `v`, or a directional light toward `v`.
fn light_at(point: bool, v: glam::DVec3) -> VolumeLight {
    let v = v.as_vec3();
    if point {
        VolumeLight::Point(v)
    } else {
        VolumeLight::Directional { toward_light: v }
    }
}

/// A triangle's unit normal and centroid, in `f64`.
fn unit_normal_and_centre(a: Vec3, b: Vec3, c: Vec3) -> (glam::DVec3, glam::DVec3) {
    let [a, b, c] = [a, b, c].map(Vec3::as_dvec3);
    ((b - a).cross(c - a).normalize(), (a + b + c) / 3.0)
}

/// `slack` is a lower bound: no `f32` light closer than the slack to the light it was
/// computed for faces a face differently (the incremental silhouette skips a leaf while
/// its light stays within the leaf's smallest slack). The worst case is checked: lights
/// a few thousandths from each face's plane, on a sphere far from the origin (so the
/// plane offsets dominate the rounding), moved straight toward the plane in steps up to
/// the slack and rounded to `f32`. Point and directional lights.
#[test]
fn slack_is_a_lower_bound_for_every_f32_light() {
    let mesh = procedural::icosphere(1, 3.0).unwrap();
    let shift = Vec3::new(1000.0, -700.0, 1300.0);
    let p: Vec<Vec3> = mesh.positions().iter().map(|&v| v + shift).collect();
    let t = mesh.triangles();
    let planes = FacePlanes::new(&p, t);
    let (mut checked, mut positive) = (0, 0);
    for (f, tri) in t.iter().enumerate() {
        let [a, b, c] = tri.map(|i| p[i as usize]);
        let (n, centre) = unit_normal_and_centre(a, b, c);
        let along = (b.as_dvec3() - a.as_dvec3()).normalize();
        // Point lights near 2000 from the origin (f32 steps of 1.2e-4) and unit
        // directions (steps of 6e-8), each from just outside the filter's bound.
        let near = [2e-3, -3e-3, 5e-3, -8e-3, 1.3e-2, -2.1e-2, 4e-2];
        for (point, origin, scale) in [(true, centre + along * 0.37, 1.0), (false, along, 1e-4)] {
            for delta in near.map(|d| d * scale) {
                let at = origin + n * delta;
                let make = |v: glam::DVec3| light_at(point, v);
                let light = make(at);
                let l = light.homogeneous().as_dvec4();
                let slack = planes.slack(f, &LightTerms::new(light));
                let facing = faces_light(a, b, c, light);
                checked += 1;
                if slack <= 0.0 {
                    continue;
                }
                positive += 1;
                for k in 0..=400 {
                    let moved = make(at - n * delta.signum() * (slack * f64::from(k) / 400.0));
                    if (moved.homogeneous().as_dvec4() - l).length() < slack {
                        assert_eq!(
                            faces_light(a, b, c, moved),
                            facing,
                            "face {f}: {light:?} has slack {slack}, but {moved:?} \
                             faces it otherwise"
                        );
                    }
                }
            }
        }
    }
    assert!(positive > checked / 4, "{positive} of {checked} with slack");
}

/// Near the origin, the error of building a plane in `f64` (`sigma`) is the largest
/// term of the slack's bound: triangles `(a, b, 2a)` far from the origin have planes
/// exactly through it, but their `f64` offsets are not exactly 0. Point lights from 2 to
/// 1e5 times that error from the plane keep their facing within the slack, as above
/// (the bound, `sigma`, is about a hundred times the error here).
#[test]
fn slack_covers_the_plane_construction_error() {
    let mut rng = gnomon_shadowmath::rng::SplitMix64::new(11);
    let mut r = |s: f32| (rng.next_f32() * 2.0 - 1.0) * s;
    let (mut positive, mut inexact) = (0, 0);
    for _ in 0..200 {
        let a = Vec3::new(r(1000.0), r(1000.0), r(1000.0));
        let b = Vec3::new(r(1000.0), r(1000.0), r(1000.0));
        let (p, t) = ([a, b, a * 2.0], [[0u32, 1, 2]]);
        let planes = FacePlanes::new(&p, &t);
        if planes.d[0] != 0.0 {
            inexact += 1;
        }
        let (n, _) = unit_normal_and_centre(a, b, a * 2.0);
        let error = f64::from(planes.d[0].abs()).max(1e-20)
            / f64::from(planes.nx[0])
                .hypot(f64::from(planes.ny[0]))
                .hypot(f64::from(planes.nz[0]));
        for k in [
            2.0, -3.0, 5.0, -8.0, 20.0, -50.0, 300.0, -1e3, 5e3, -2e4, 1e5,
        ] {
            let at = n * error * k;
            let light = VolumeLight::Point(at.as_vec3());
            let l = light.homogeneous().as_dvec4();
            let slack = planes.slack(0, &LightTerms::new(light));
            let facing = faces_light(a, b, a * 2.0, light);
            if slack <= 0.0 {
                continue;
            }
            positive += 1;
            for step in 0..=400 {
                let moved = (at - n * k.signum() * (slack * f64::from(step) / 400.0)).as_vec3();
                let moved = VolumeLight::Point(moved);
                if (moved.homogeneous().as_dvec4() - l).length() < slack {
                    assert_eq!(
                        faces_light(a, b, a * 2.0, moved),
                        facing,
                        "{a} {b}: {light:?} has slack {slack}, but {moved:?} faces it \
                         otherwise"
                    );
                }
            }
        }
    }
    assert!(
        inexact > 50 && positive > 200,
        "{inexact} inexact, {positive} with slack"
    );
}

/// The slack's last relative factors, `length · (1 + 1e-6)` in its denominator and the
/// final `1 - 1e-9`, leave it short of the true distance to the face's exact plane by
/// about a millionth: near the origin, where `f32` rounds a light by 6e-8 of its
/// size, lights 0.3 to 3 from each face's plane (point and directional) moved straight
/// toward it by all but 1e-8 of the slack keep their facing, and the distance left
/// over is a positive fraction of the slack below 1e-5.
#[test]
fn slack_is_within_a_millionth_of_the_distance_to_the_plane() {
    let mesh = procedural::icosphere(1, 1.0).unwrap();
    let (p, t) = (mesh.positions(), mesh.triangles());
    let planes = FacePlanes::new(p, t);
    let mut tight = 0;
    for (f, tri) in t.iter().enumerate() {
        let [a, b, c] = tri.map(|i| p[i as usize]);
        let (n, centre) = unit_normal_and_centre(a, b, c);
        for (point, origin) in [(true, centre), (false, glam::DVec3::ZERO)] {
            for delta in [0.3, -0.5, 0.9, -1.4, 2.2, -3.0] {
                let make = |v: glam::DVec3| light_at(point, v);
                let at = origin + n * delta;
                let light = make(at);
                let l = light.homogeneous().as_dvec4();
                let slack = planes.slack(f, &LightTerms::new(light));
                assert!(slack > 0.0, "face {f}, {light:?}");
                let facing = faces_light(a, b, c, light);
                let moved = make(at - n * delta.signum() * slack * (1.0 - 1e-8));
                let m = moved.homogeneous().as_dvec4();
                if (m - l).length() < slack {
                    assert_eq!(
                        faces_light(a, b, c, moved),
                        facing,
                        "face {f}: {light:?} has slack {slack}, but {moved:?} faces \
                         it otherwise"
                    );
                    tight += 1;
                }
                // The distance left to the plane, in the light's units.
                let left = (n.dot(m.truncate()) - m.w * n.dot(a.as_dvec3())).abs();
                assert!(
                    left > 0.0 && left < 1e-5 * slack,
                    "face {f}: {left} of {slack}"
                );
            }
        }
    }
    assert!(tight > t.len() * 3, "{tight} lights moved within the slack");
}

/// Where the rounding of a plane to `f32` is most of the slack's bound: 20 000 small
/// random triangles near the origin or about 1 from it, and lights about 1 away nearly
/// in each face's plane (the products `nᵢ lᵢ` and the offset, each below 1, large and
/// cancelling), from 1e-9 to 1e-5 from it. Moved toward the plane by up to all but 1e-8
/// of the slack, none faces it otherwise. (A bound that drops any one of the four
/// products is caught only where the rounding is near its worst, hence the count.)
#[test]
fn slack_covers_the_rounding_of_small_planes_to_f32() {
    let mut rng = gnomon_shadowmath::rng::SplitMix64::new(7);
    let mut r = |s: f32| (rng.next_f32() * 2.0 - 1.0) * s;
    let (mut positive, mut tight) = (0, 0);
    for i in 0..20_000 {
        // Near the origin, or about 1 from it (then the offset `d` is a large term too).
        let size = if i % 2 == 0 { 0.1 } else { 1.0 };
        let a = Vec3::new(r(size), r(size), r(size));
        let [b, c] = [0; 2].map(|_| a + Vec3::new(r(0.01), r(0.01), r(0.01)));
        let planes = FacePlanes::new(&[a, b, c], &[[0, 1, 2]]);
        let (n, _) = unit_normal_and_centre(a, b, c);
        let inside = if i % 4 < 2 {
            n.any_orthonormal_vector()
        } else {
            n.cross(Vec3::new(r(1.0), r(1.0), r(1.0)).as_dvec3())
                .normalize()
        };
        let origin = a.as_dvec3() + inside * f64::from(r(1.0).abs() + 0.5);
        for k in 0..17 {
            let delta = 1e-9 * 10f64.powf(f64::from(k) / 4.0);
            for delta in [delta, -delta] {
                let light = VolumeLight::Point((origin + n * delta).as_vec3());
                let l = light.homogeneous().as_dvec4();
                let slack = planes.slack(0, &LightTerms::new(light));
                if slack <= 0.0 {
                    continue;
                }
                positive += 1;
                let facing = faces_light(a, b, c, light);
                let at = l.truncate();
                for step in [0.5, 0.9, 0.99, 1.0 - 1e-8] {
                    let moved =
                        VolumeLight::Point((at - n * delta.signum() * slack * step).as_vec3());
                    if (moved.homogeneous().as_dvec4() - l).length() < slack {
                        tight += 1;
                        assert_eq!(
                            faces_light(a, b, c, moved),
                            facing,
                            "{a} {b} {c}: {light:?} has slack {slack}, but {moved:?} \
                             faces them otherwise"
                        );
                    }
                }
            }
        }
    }
    assert!(positive > 1000 && tight > 1000, "{positive} {tight}");
}

/// A light exactly in a face's plane has no slack: a move however small to the front
/// side puts it in front (`slack` with `sigma / λ` for `sigma · λ` fails this test).
/// The hard case for the bound is the `f64` construction of the plane's offset `d`: for
/// a plane through the origin whose face lies about 2^45 from it, `d`'s rounding is
/// about 2^-53 of `|n| |a|`, far above the filter's relative term for a light 2^9 to
/// 2^15 from the origin (about 2^-21 of `|n| |l|`). The construction error is `sigma`
/// per unit of the light's norm `λ`, so only `sigma · λ` covers it there.
#[test]
fn a_light_in_the_plane_of_a_far_face_through_the_origin_has_no_slack() {
    let mut rng = gnomon_shadowmath::rng::SplitMix64::new(5);
    let mut lattice = || {
        let mut v = || (rng.next_f32() * 2.0 - 1.0) * 8_388_607.0;
        Vec3::new(v().round(), v().round(), v().round())
    };
    let (mut inexact, mut lights) = (0, 0);
    for _ in 0..300 {
        // Multiples of 2^22 up to 2^45: a + b is exact, and 0, a, b, a + b are coplanar.
        let [a, b] = [0; 2].map(|_| lattice() * 2f32.powi(22));
        let c = a + b;
        let planes = FacePlanes::new(&[a, b, c], &[[0, 1, 2]]);
        if planes.d[0] != 0.0 {
            inexact += 1;
        }
        for k in [31, 33, 35, 37] {
            // Exactly in the plane (a power-of-two multiple of a + b).
            let light = VolumeLight::Point(c * 2f32.powi(-k));
            assert_eq!(plane_side(a, b, c, light), 0.0, "{a} {b}: {light:?}");
            let slack = planes.slack(0, &LightTerms::new(light));
            lights += 1;
            assert!(
                slack == 0.0,
                "{a} {b}: {light:?} lies in the face's plane, yet has slack {slack}"
            );
        }
    }
    assert!(inexact > 100 && lights == 1200, "{inexact} {lights}");
}

/// The AVX2 filter is the one that runs wherever the CPU has AVX2 (the linear path's
/// speed in BENCHMARKS.md was measured with it): the dispatch asks the CPU, not a
/// constant.
#[cfg(target_arch = "x86_64")]
#[test]
fn the_avx2_filter_is_chosen_wherever_the_cpu_has_it() {
    assert_eq!(simd::avx2(), std::is_x86_feature_detected!("avx2"));
}

#[test]
fn byte_packing() {
    for pattern in [0u8, 1, 0x80, 0xA5, 0xFF, 0x3C] {
        let bytes: [u8; 8] = std::array::from_fn(|i| (pattern >> i) & 1);
        assert_eq!(pack_bytes(u64::from_le_bytes(bytes)), u64::from(pattern));
    }
}

#[test]
fn filter_survives_extreme_coordinates() {
    let big = procedural::icosphere(1, 1e18).unwrap();
    check_against_exact(
        big.positions(),
        big.triangles(),
        VolumeLight::Point(Vec3::ZERO),
    );
    check_against_exact(
        big.positions(),
        big.triangles(),
        VolumeLight::Point(Vec3::splat(3e18)),
    );
    let tiny = procedural::icosphere(1, 1e-30).unwrap();
    check_against_exact(
        tiny.positions(),
        tiny.triangles(),
        VolumeLight::Point(Vec3::splat(1.5e-30)),
    );
    check_against_exact(
        tiny.positions(),
        tiny.triangles(),
        VolumeLight::Directional {
            toward_light: Vec3::new(1.0, 1e-20, 0.0),
        },
    );
}

/// The face whose coordinates differ in magnitude by 2^60 (`light.rs`'s exactness test):
/// the filter leaves it to the exact predicate, which now finds it light-facing.
#[test]
fn a_face_with_coordinates_far_apart_is_classified_exactly() {
    let (big, tiny) = (2f32.powi(30), 2f32.powi(-30));
    let positions = [
        Vec3::new(big, 0.0, 0.0),
        Vec3::new(tiny, 1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];
    let tris = [[0u32, 1, 2]];
    for toward_light in [Vec3::Z, Vec3::NEG_Z] {
        let light = VolumeLight::Directional { toward_light };
        check_against_exact(&positions, &tris, light);
        let planes = FacePlanes::new(&positions, &tris);
        let mut words = [0u64];
        let _ = planes.classify_words(0, &mut words, light, &positions, &tris);
        assert_eq!(bit(&words, 0), toward_light == Vec3::Z);
    }
}
