//! Penumbra wedges' coverage (issue 15): for one convex occluder, the hard centre test plus
//! the per-edge terms equal the exact share of the light that the occluder leaves, found by
//! clipping the light polygon with the occluder's projection; and every receiver whose
//! edge term is not zero lies inside the edge's wedge bound.

use glam::{Vec2, Vec3};
use gnomon_shadowmath::wedge::{
    DEFAULT_DISK_SIDES, LightFrame, NEAR_CLIP, WedgeLight, clip_half_plane, clip_hull_to_box,
    convex_hull, edge_term, polygon_area, project, wedge_bound, wedge_visibility,
};
use gnomon_shadowmath::{Aabb, AreaLight, AreaShape};
use proptest::prelude::*;

fn light(kind: u8, size: f32, tilt: f32) -> WedgeLight {
    let normal = Vec3::new(tilt, -1.0, 0.3 * tilt).normalize();
    let shape = match kind % 3 {
        0 => AreaShape::Rectangle {
            half_extents: Vec2::new(size, 0.6 * size),
        },
        1 => AreaShape::Disk { radius: size },
        _ => AreaShape::Sphere { radius: size },
    };
    let area = AreaLight::new(Vec3::new(0.5, 10.0, -0.3), normal, Vec3::X, shape).unwrap();
    WedgeLight::new(&area, DEFAULT_DISK_SIDES).unwrap()
}

/// A convex polygon of `corners` corners at height `y`, counter-clockwise seen from above
/// (its light-facing side), around `(x, z)`.
fn occluder(x: f32, z: f32, y: f32, radius: f32, corners: usize, spin: f32) -> Vec<Vec3> {
    (0..corners)
        .map(|k| {
            let a = spin + std::f32::consts::TAU * k as f32 / corners as f32;
            // Counter-clockwise seen from +y: x = cos, z = -sin.
            Vec3::new(x + radius * a.cos(), y, z - radius * a.sin())
        })
        .collect()
}

/// The occluder's part between the receiver's level and the light's plane (the only part
/// that can hide the light), clipped in 3-D and projected onto the light's plane.
fn projected(frame: &LightFrame, p: Vec3, occ: &[Vec3]) -> Vec<Vec2> {
    let mut poly = occ.to_vec();
    for (sign, bound) in [(1.0, NEAR_CLIP * frame.height), (-1.0, frame.height)] {
        let side = |x: Vec3| sign * ((x - p).dot(frame.up) - bound);
        let mut out = Vec::new();
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            if side(a) >= 0.0 {
                out.push(a);
            }
            if (side(a) >= 0.0) != (side(b) >= 0.0) {
                out.push(a + (b - a) * (side(a) / (side(a) - side(b))));
            }
        }
        poly = out;
    }
    poly.iter().map(|&x| project(frame, p, x)).collect()
}

/// The exact visible share: the light above the horizon, less its part inside the
/// occluder's projection.
fn exact(light: &WedgeLight, p: Vec3, n: Vec3, occ: &[Vec3]) -> f32 {
    let Some(frame) = light.frame(p) else {
        return 0.0;
    };
    let visible = light.visible_polygon(&frame, p, n);
    let mut q = projected(&frame, p, occ);
    if q.len() < 3 {
        return polygon_area(&visible) / light.area;
    }
    if polygon_area(&q) < 0.0 {
        q.reverse();
    }
    let mut covered = visible.clone();
    for i in 0..q.len() {
        let (a, b) = (q[i], q[(i + 1) % q.len()]);
        let d = b - a;
        // Keep the left of a → b.
        covered = clip_half_plane(&covered, d.perp(), -d.perp().dot(a));
    }
    ((polygon_area(&visible) - polygon_area(&covered)) / light.area).clamp(0.0, 1.0)
}

/// Whether the ray from `p` to the centre crosses the occluder (its projection holds the
/// centre).
fn centre_hidden(light: &WedgeLight, p: Vec3, occ: &[Vec3]) -> bool {
    let Some(frame) = light.frame(p) else {
        return true;
    };
    let q = projected(&frame, p, occ);
    if q.len() < 3 {
        return false;
    }
    let signs: Vec<f32> = (0..q.len())
        .map(|i| (q[(i + 1) % q.len()] - q[i]).perp_dot(-q[i]))
        .collect();
    signs.iter().all(|&s| s > 0.0) || signs.iter().all(|&s| s < 0.0)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn one_convex_occluder_leaves_exactly_the_share_the_edges_say(
        kind in 0u8..3,
        size in 0.2f32..2.5,
        tilt in -0.5f32..0.5,
        ox in -3.0f32..3.0,
        oz in -3.0f32..3.0,
        oy in 2.0f32..8.0,
        radius in 0.3f32..3.0,
        corners in 3usize..9,
        spin in 0.0f32..6.3,
        px in -8.0f32..8.0,
        pz in -8.0f32..8.0,
        nx in -0.6f32..0.6,
        nz in -0.6f32..0.6,
    ) {
        let light = light(kind, size, tilt);
        let occ = occluder(ox, oz, oy, radius, corners, spin);
        let p = Vec3::new(px, 0.0, pz);
        let n = Vec3::new(nx, 1.0, nz).normalize();
        let edges: Vec<(Vec3, Vec3)> =
            (0..corners).map(|i| (occ[i], occ[(i + 1) % corners])).collect();
        let hidden = centre_hidden(&light, p, &occ);
        let wedges = wedge_visibility(&light, p, n, !hidden, &edges);
        let truth = exact(&light, p, n, &occ);
        prop_assert!((wedges - truth).abs() < 2e-3, "wedges {wedges}, exact {truth}");
    }

    #[test]
    fn a_non_zero_edge_term_lies_inside_the_wedge_bound(
        kind in 0u8..3,
        size in 0.2f32..2.5,
        tilt in -0.5f32..0.5,
        a in prop::array::uniform3(-3.0f32..3.0),
        b in prop::array::uniform3(-3.0f32..3.0),
        px in -8.0f32..8.0,
        pz in -8.0f32..8.0,
    ) {
        let light = light(kind, size, tilt);
        let e0 = Vec3::new(a[0], 5.0 + a[1], a[2]);
        let e1 = Vec3::new(b[0], 5.0 + b[1], b[2]);
        let p = Vec3::new(px, 0.0, pz);
        // The scene's box holds the edge and the receiver.
        let scene = Aabb::from_points([e0, e1, p, Vec3::new(-8.5, -0.1, -8.5), Vec3::new(8.5, 9.0, 8.5)]).unwrap();
        let Some(frame) = light.frame(p) else { return Ok(()); };
        let visible = light.visible_polygon(&frame, p, Vec3::Y);
        let term = edge_term(&light, &frame, p, &visible, e0, e1);
        if term.abs() > 1e-6 {
            // Seen along the light's axis, p projects inside the bound's hull.
            let up = frame.up;
            let (u, v) = (frame.tangent, frame.bitangent);
            let Some(bound) = wedge_bound(&light, e0, e1, &light.corners(), &scene) else { return Ok(()); };
            // Clipped to the scene's box, which holds p, it still holds p.
            let bound = clip_hull_to_box(&bound, &scene, 200);
            // The bound is a 3-D hull; p lies in it, so the hull of every 2-D view of
            // the bound holds p's view. Check three views.
            for axis in [up, Vec3::X, Vec3::Z] {
                let (s, t) = if axis == up { (u, v) } else { axis.any_orthonormal_pair() };
                let view = |x: Vec3| Vec2::new(x.dot(s), x.dot(t));
                let hull = convex_hull(&bound.iter().map(|&x| view(x)).collect::<Vec<_>>());
                let q = view(p);
                let inside = (0..hull.len()).all(|i| {
                    (hull[(i + 1) % hull.len()] - hull[i]).perp_dot(q - hull[i]) >= -1e-3
                });
                prop_assert!(inside, "term {term} at {p} outside the wedge bound's view");
            }
        }
    }
}
