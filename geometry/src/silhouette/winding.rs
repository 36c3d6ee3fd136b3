//! Winding numbers: of a closed triangle mesh around a point, and of a shadow volume (with
//! vertices at infinity) around a point. The second is the count a z-fail stencil gives.

use glam::{DVec3, DVec4, Vec3, Vec4};

/// The signed solid angle of the spherical triangle with corner directions `a`, `b`, `c`
/// (not necessarily unit), positive when `det(a, b, c) > 0` (Van Oosterom & Strackee 1983).
#[must_use]
fn solid_angle(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    if la == 0.0 || lb == 0.0 || lc == 0.0 {
        return 0.0;
    }
    let (a, b, c) = (a / la, b / lb, c / lc);
    let numerator = a.dot(b.cross(c));
    let denominator = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
    2.0 * numerator.atan2(denominator)
}

/// The generalised winding number of triangles around `p` (Jacobson et al. 2013): the sum
/// of their signed solid angles over 4π. For a closed, outward-wound mesh it is 1 inside
/// and 0 outside; it is not defined on the surface.
#[must_use]
pub fn mesh_winding_number(positions: &[Vec3], triangles: &[[u32; 3]], p: Vec3) -> f64 {
    let p = p.as_dvec3();
    let sum: f64 = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize].as_dvec3() - p);
            solid_angle(a, b, c)
        })
        .sum();
    sum / (4.0 * std::f64::consts::PI)
}

/// The direction from `p` to a homogeneous vertex: `v.xyz - p` for w = 1, and `v.xyz` for a
/// point at infinity (w = 0).
fn toward(v: DVec4, p: DVec3) -> DVec3 {
    if v.w == 0.0 {
        v.truncate()
    } else {
        v.truncate() / v.w - p
    }
}

/// The winding number of a shadow volume around `p`: the sum of the signed solid angles of
/// its triangles, whose vertices may lie at infinity (w = 0), over 4π, rounded to the
/// nearest integer. A point strictly inside the shadow of the caster gets a positive count
/// (1 for a simple volume); the count is undefined on the volume's surface.
///
/// This is what a z-fail stencil counts at a pixel whose depth is `p`.
#[must_use]
pub fn volume_winding_number(vertices: &[Vec4], indices: &[u32], p: Vec3) -> i64 {
    let pd = p.as_dvec3();
    let sum: f64 = indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| toward(vertices[i as usize].as_dvec4(), pd));
            solid_angle(a, b, c)
        })
        .sum();
    (sum / (4.0 * std::f64::consts::PI)).round() as i64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::procedural;

    #[test]
    fn inside_and_outside_a_sphere() {
        let s = procedural::icosphere(2, 1.0).unwrap();
        let w_in = mesh_winding_number(s.positions(), s.triangles(), Vec3::new(0.1, 0.2, 0.3));
        let w_out = mesh_winding_number(s.positions(), s.triangles(), Vec3::new(1.5, 0.0, 0.0));
        assert!((w_in - 1.0).abs() < 1e-9, "{w_in}");
        assert!(w_out.abs() < 1e-9, "{w_out}");
    }

    /// Off the origin the mesh's vertices are taken relative to the point, not mirrored:
    /// a sphere centred at (3, 0, 0) winds once around a point inside it and not around its
    /// mirror image. The volume's homogeneous vertices may have any w: `(2P, 2)` is `P`.
    #[test]
    fn winding_off_the_origin_and_with_any_w() {
        let s = procedural::icosphere(2, 1.0).unwrap();
        let shift = Vec3::new(3.0, 0.0, 0.0);
        let p: Vec<Vec3> = s.positions().iter().map(|&v| v + shift).collect();
        let t = s.triangles();
        let inside = Vec3::new(3.1, 0.2, -0.1);
        assert!((mesh_winding_number(&p, t, inside) - 1.0).abs() < 1e-9);
        assert!(mesh_winding_number(&p, t, -inside).abs() < 1e-9);
        let indices: Vec<u32> = t.iter().flatten().copied().collect();
        for w in [1.0f32, 2.0, 0.5] {
            let v: Vec<Vec4> = p.iter().map(|&q| (q * w).extend(w)).collect();
            assert_eq!(volume_winding_number(&v, &indices, inside), 1, "w {w}");
            assert_eq!(volume_winding_number(&v, &indices, -inside), 0, "w {w}");
        }
    }
}
