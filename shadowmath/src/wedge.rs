//! Penumbra wedges (Assarsson & Akenine-Möller 2003, "A geometry-based soft shadow volume
//! algorithm using graphics hardware"): the share of an area light that one silhouette
//! edge takes away from a receiver point, and the region of space where that share can be
//! non-zero (the edge's wedge).
//!
//! Seen from a receiver point `p`, every occluder's silhouette loop projects onto the
//! light's plane as a closed polygon. Its covered share of the light follows from Green's
//! theorem as a sum over the loop's edges of the signed area of the triangle (light centre,
//! projected edge) clipped to the light. Each triangle is its angular sector from the
//! centre less the part of the sector beyond the projected edge. The sectors add up to the
//! winding number of the loop around the centre (one full light), which is what a hard
//! shadow volume from the light's centre counts. So
//!
//! `visible share = centre_lit · |K| / |L| + Σ_edges edge_term`,
//!
//! where `L` is the light polygon, `K` its part above the receiver's horizon, and each
//! edge's term is the signed area of `K` inside its sector beyond it, over `|L|`. The
//! term is zero unless the projected edge crosses the light, that is outside the edge's
//! wedge, so only the wedges need drawing. The sum is exact for one silhouette loop; where
//! the projections of several loops overlap, their shares add (the method's
//! approximation), and the result is clamped to `[0, 1]`.
//!
//! Choices:
//! - A disk light is the regular polygon of `disk_sides` sides with the disk's area.
//! - A sphere light is the disk of its radius facing the receiver (the reference's sphere
//!   emits from its whole surface, so its projected brightness is not uniform: this is an
//!   approximation).
//! - Edge points at or behind the receiver's level (toward the light) or beyond the
//!   light's plane cannot hide the light and are clipped away before projection. The
//!   segment that would close a loop clipped at the receiver's level projects
//!   `1 / NEAR_CLIP` times farther out than the loop's other points, beyond the light,
//!   where its term is 0, so the sum stays exact (tested with occluders that straddle the
//!   level of a receiver under a tilted light); it is not, where an occluder passes within
//!   about `NEAR_CLIP` of the light's height of the receiver.
//! - The silhouette is the one from the light's centre (the method's other
//!   approximation).
//!
//! The GPU's `wedges.wgsl` computes the same terms per pixel; these functions are its
//! reference and its tests' oracle.

use crate::Aabb;
use crate::light::{AreaLight, AreaShape};
use glam::{Vec2, Vec3};
use std::fmt;

/// The disk's polygon sides by default: the equal-area 24-gon's radius is within 0.6% of
/// the disk's everywhere.
pub const DEFAULT_DISK_SIDES: u32 = 24;

/// The most disk sides (the GPU's polygon arrays hold 32 corners, and each clip adds one).
pub const MAX_DISK_SIDES: u32 = 28;

/// Edge points closer to the receiver than this share of the light's height are clipped
/// away: they project to the far ends of the light's plane.
pub const NEAR_CLIP: f32 = 1e-3;

/// Why a light cannot cast wedges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WedgeError {
    /// A disk's polygon needs 3 to [`MAX_DISK_SIDES`] sides.
    DiskSides(u32),
}

impl fmt::Display for WedgeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::DiskSides(n) => write!(
                f,
                "penumbra wedges: a disk light's polygon needs 3 to {MAX_DISK_SIDES} sides, not {n}"
            ),
        }
    }
}

impl std::error::Error for WedgeError {}

/// An area light as penumbra wedges see it: a convex polygon around its centre.
#[derive(Debug, Clone, PartialEq)]
pub struct WedgeLight {
    /// The centre, world units.
    pub centre: Vec3,
    /// The emitting side's unit normal (rectangles and disks).
    pub normal: Vec3,
    /// The unit tangent: the polygon's first axis.
    pub tangent: Vec3,
    /// The polygon's corners, counter-clockwise in `(tangent, normal × tangent)`
    /// coordinates around the centre.
    pub polygon: Vec<Vec2>,
    /// The polygon's area.
    pub area: f32,
    /// A sphere: the polygon faces each receiver, and there is no back side.
    pub sphere: bool,
}

/// The light's plane as one receiver point sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightFrame {
    /// The light's centre.
    pub centre: Vec3,
    /// Unit direction from the receiver's side toward the light's plane.
    pub up: Vec3,
    /// The polygon's first axis.
    pub tangent: Vec3,
    /// Its second axis.
    pub bitangent: Vec3,
    /// The receiver's distance below the light's plane, along `up` (positive).
    pub height: f32,
}

impl WedgeLight {
    /// The polygon of `light`: a rectangle's own corners, a disk's equal-area regular
    /// polygon of `disk_sides` sides (a sphere's too, for its silhouette disk).
    ///
    /// # Errors
    /// [`WedgeError::DiskSides`] for a disk or sphere with fewer than 3 or more than
    /// [`MAX_DISK_SIDES`] sides.
    pub fn new(light: &AreaLight, disk_sides: u32) -> Result<Self, WedgeError> {
        let (polygon, sphere) = match light.shape {
            AreaShape::Rectangle { half_extents: h } => (
                vec![
                    Vec2::new(-h.x, -h.y),
                    Vec2::new(h.x, -h.y),
                    Vec2::new(h.x, h.y),
                    Vec2::new(-h.x, h.y),
                ],
                false,
            ),
            AreaShape::Disk { radius } | AreaShape::Sphere { radius } => {
                if !(3..=MAX_DISK_SIDES).contains(&disk_sides) {
                    return Err(WedgeError::DiskSides(disk_sides));
                }
                (
                    regular_polygon(radius, disk_sides),
                    matches!(light.shape, AreaShape::Sphere { .. }),
                )
            }
        };
        Ok(Self {
            centre: light.centre,
            normal: light.normal,
            tangent: light.tangent,
            area: polygon_area(&polygon),
            polygon,
            sphere,
        })
    }

    /// The light's plane seen from `p`, or `None` where `p` is behind the light (or at
    /// its centre).
    #[must_use]
    pub fn frame(&self, p: Vec3) -> Option<LightFrame> {
        let (up, tangent) = if self.sphere {
            let up = (self.centre - p).try_normalize()?;
            let t = (self.tangent - up * self.tangent.dot(up))
                .try_normalize()
                .or_else(|| (self.normal - up * self.normal.dot(up)).try_normalize())?;
            (up, t)
        } else {
            (-self.normal, self.tangent)
        };
        let height = (self.centre - p).dot(up);
        if !(height > 0.0 && height.is_finite()) {
            return None;
        }
        // The emitting normal points away from the light, so that (tangent, bitangent,
        // -up) is right-handed, as `AreaLight::point` lays the polygon out.
        let bitangent = (-up).cross(tangent);
        Some(LightFrame {
            centre: self.centre,
            up,
            tangent,
            bitangent,
            height,
        })
    }

    /// Corners of a box around the light in world space (4 for a rectangle or a disk, 8
    /// for a sphere): every wedge bound extrudes each edge away from each of them.
    #[must_use]
    pub fn corners(&self) -> Vec<Vec3> {
        let b = self.normal.cross(self.tangent);
        let reach = self.polygon.iter().fold(Vec2::ZERO, |m, c| m.max(c.abs()));
        let mut out = Vec::with_capacity(8);
        let layers: &[f32] = if self.sphere { &[-1.0, 1.0] } else { &[0.0] };
        let r = reach.max_element();
        for &z in layers {
            for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let (x, y) = if self.sphere {
                    (sx * r, sy * r)
                } else {
                    (sx * reach.x, sy * reach.y)
                };
                out.push(self.centre + self.tangent * x + b * y + self.normal * (z * r));
            }
        }
        out
    }

    /// The part of the light above the horizon of the receiver at `p` with unit normal
    /// `n`, in the frame's coordinates.
    #[must_use]
    pub fn visible_polygon(&self, frame: &LightFrame, p: Vec3, n: Vec3) -> Vec<Vec2> {
        // Light points y = c + u t + v b are above the horizon where (y - p) · n > 0.
        let along = Vec2::new(frame.tangent.dot(n), frame.bitangent.dot(n));
        clip_half_plane(&self.polygon, along, (frame.centre - p).dot(n))
    }
}

/// The regular polygon of `sides` sides with the area of the disk of `radius`,
/// counter-clockwise from the first axis.
#[must_use]
pub fn regular_polygon(radius: f32, sides: u32) -> Vec<Vec2> {
    let n = sides as f32;
    let step = std::f32::consts::TAU / n;
    // (n / 2) R² sin(2π / n) = π r².
    let r = radius * (std::f32::consts::PI / (0.5 * n * step.sin())).sqrt();
    (0..sides)
        .map(|k| {
            let a = step * k as f32;
            Vec2::new(a.cos(), a.sin()) * r
        })
        .collect()
}

/// The signed area of a polygon (positive counter-clockwise).
#[must_use]
pub fn polygon_area(polygon: &[Vec2]) -> f32 {
    let n = polygon.len();
    let mut twice = 0.0;
    for i in 0..n {
        twice += polygon[i].perp_dot(polygon[(i + 1) % n]);
    }
    0.5 * twice
}

/// The part of a convex polygon where `along · x + offset >= 0` (Sutherland-Hodgman).
#[must_use]
pub fn clip_half_plane(polygon: &[Vec2], along: Vec2, offset: f32) -> Vec<Vec2> {
    let n = polygon.len();
    let mut out = Vec::with_capacity(n + 1);
    for i in 0..n {
        let a = polygon[i];
        let b = polygon[(i + 1) % n];
        let (da, db) = (along.dot(a) + offset, along.dot(b) + offset);
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
}

/// The part of the edge `e0 → e1` strictly between the receiver's level and the light's
/// plane (from [`NEAR_CLIP`] of the height to the plane), or `None` where none is.
#[must_use]
pub fn clip_edge(frame: &LightFrame, p: Vec3, e0: Vec3, e1: Vec3) -> Option<(Vec3, Vec3)> {
    let (lo, hi) = (NEAR_CLIP * frame.height, frame.height);
    let (h0, h1) = ((e0 - p).dot(frame.up), (e1 - p).dot(frame.up));
    let (mut t0, mut t1) = (0.0_f32, 1.0_f32);
    let dh = h1 - h0;
    for (bound, keep_above) in [(lo, true), (hi, false)] {
        // Keep h(t) = h0 + t dh >= bound (above) or <= bound (below).
        let s = if keep_above { 1.0 } else { -1.0 };
        let f0 = s * (h0 - bound);
        let df = s * dh;
        if df == 0.0 {
            if f0 < 0.0 {
                return None;
            }
        } else {
            let t = -f0 / df;
            if df > 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 < t1).then(|| (e0 + (e1 - e0) * t0, e0 + (e1 - e0) * t1))
}

/// Where the ray from `p` through `x` meets the light's plane, in the frame's coordinates
/// around the centre (`x` clipped by [`clip_edge`]).
#[must_use]
pub fn project(frame: &LightFrame, p: Vec3, x: Vec3) -> Vec2 {
    let h = (x - p).dot(frame.up);
    let y = p + (x - p) * (frame.height / h) - frame.centre;
    Vec2::new(y.dot(frame.tangent), y.dot(frame.bitangent))
}

/// The signed share of the light that the silhouette edge `e0 → e1` (oriented as
/// gnomon-geometry orients volume edges: the way its light-facing face runs) adds to the
/// receiver at `p` beyond what its hard shadow from the centre says: the area of
/// `visible` (the light above the receiver's horizon, [`WedgeLight::visible_polygon`])
/// inside the edge's sector from the centre and beyond its projection, over the light's
/// area.
#[must_use]
pub fn edge_term(
    light: &WedgeLight,
    frame: &LightFrame,
    p: Vec3,
    visible: &[Vec2],
    e0: Vec3,
    e1: Vec3,
) -> f32 {
    let Some((e0, e1)) = clip_edge(frame, p, e0, e1) else {
        return 0.0;
    };
    let (mut a, mut b) = (project(frame, p, e0), project(frame, p, e1));
    let turn = a.perp_dot(b);
    if turn == 0.0 || !turn.is_finite() {
        return 0.0;
    }
    // An edge of a loop that runs counter-clockwise seen from the light runs clockwise in
    // the frame's coordinates (seen from the receiver): its share is added where the
    // triangle (centre, a, b) turns clockwise.
    let sign = if turn < 0.0 {
        std::mem::swap(&mut a, &mut b);
        1.0
    } else {
        -1.0
    };
    // Now (0, a, b) turns counter-clockwise: the sector is left of 0 → a and right of
    // 0 → b, and "beyond" is right of a → b.
    let mut region = clip_half_plane(visible, a.perp(), 0.0);
    region = clip_half_plane(&region, -b.perp(), 0.0);
    let ab = b - a;
    region = clip_half_plane(&region, -ab.perp(), ab.perp().dot(a));
    sign * polygon_area(&region) / light.area
}

/// The light's visible share at `p` (unit normal `n`) by penumbra wedges: whether the
/// centre is lit (the hard shadow volume's answer, `false` also where `p` faces away from
/// it), plus each silhouette edge's [`edge_term`], clamped to `[0, 1]`.
#[must_use]
pub fn wedge_visibility(
    light: &WedgeLight,
    p: Vec3,
    n: Vec3,
    centre_lit: bool,
    edges: &[(Vec3, Vec3)],
) -> f32 {
    let Some(frame) = light.frame(p) else {
        return 0.0;
    };
    let visible = light.visible_polygon(&frame, p, n);
    let lit = if centre_lit {
        polygon_area(&visible) / light.area
    } else {
        0.0
    };
    let terms: f32 = edges
        .iter()
        .map(|&(e0, e1)| edge_term(light, &frame, p, &visible, e0, e1))
        .sum();
    (lit + terms).clamp(0.0, 1.0)
}

/// Points whose convex hull holds the part of the wedge of the edge `e0 → e1` inside
/// `bounds` (the scene's box, which holds every receiver), or `None` where the edge comes
/// so close to the light that no bound is useful (draw it everywhere).
///
/// The wedge is the set of points `l + t (e - l)`, `t ≥ 1`, for `e` on the edge and `l` on
/// the light. For one `t` these points are the convex combinations of
/// `l_j + t (e_i - l_j)` over the edge's ends `e_i` and the light box's corners `l_j`
/// ([`WedgeLight::corners`]), so the edge's ends and those points at the largest `t` that
/// reaches into `bounds` hold the wedge there. That `t` is at most the farthest distance
/// from the light box to `bounds` over the nearest distance from the edge to the light.
#[must_use]
pub fn wedge_bound(
    light: &WedgeLight,
    e0: Vec3,
    e1: Vec3,
    corners: &[Vec3],
    bounds: &Aabb,
) -> Option<Vec<Vec3>> {
    let farthest = corners
        .iter()
        .flat_map(|&l| bounds.corners().map(|b| b.distance(l)))
        .fold(0.0_f32, f32::max);
    // A lower bound of the edge's distance to the light box.
    let nearest = if light.sphere {
        let r = light.polygon.iter().fold(0.0_f32, |m, c| m.max(c.length()));
        segment_distance(light.centre, e0, e1) - r * 3f32.sqrt()
    } else {
        let (h0, h1) = (
            (e0 - light.centre).dot(light.normal),
            (e1 - light.centre).dot(light.normal),
        );
        if h0.signum() == h1.signum() {
            h0.abs().min(h1.abs())
        } else {
            0.0
        }
    };
    if !(nearest > 1e-4 * farthest && farthest.is_finite()) {
        return None;
    }
    let t = (farthest / nearest).max(1.0);
    let mut out = vec![e0, e1];
    for &l in corners {
        for e in [e0, e1] {
            out.push(l + (e - l) * t);
        }
    }
    Some(out)
}

/// Points whose convex hull is the part of the hull of `points` where
/// `normal · x + offset >= 0`: the points on that side, and where every segment from one on
/// that side to one off it crosses the plane (every edge of the clipped hull is one of
/// those segments or lies on the plane).
#[must_use]
pub fn clip_hull(points: &[Vec3], normal: Vec3, offset: f32) -> Vec<Vec3> {
    let side = |p: Vec3| normal.dot(p) + offset;
    let inside: Vec<Vec3> = points.iter().copied().filter(|&p| side(p) >= 0.0).collect();
    if inside.len() == points.len() {
        return inside;
    }
    let mut out = inside.clone();
    for &a in &inside {
        for &b in points.iter().filter(|&&b| side(b) < 0.0) {
            let (da, db) = (side(a), side(b));
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
}

/// [`clip_hull`] by each face of `bounds` in turn, while the points stay fewer than
/// `max_points` (a bound left unclipped by a face is still a bound).
#[must_use]
pub fn clip_hull_to_box(points: &[Vec3], bounds: &Aabb, max_points: usize) -> Vec<Vec3> {
    let mut out = points.to_vec();
    for k in 0..3 {
        let axis = Vec3::AXES[k];
        for (normal, offset) in [(axis, -bounds.min[k]), (-axis, bounds.max[k])] {
            let next = clip_hull(&out, normal, offset);
            if next.len() > max_points {
                continue;
            }
            out = next;
        }
    }
    out
}

/// The distance from `p` to the segment `a`–`b`.
fn segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

/// The convex hull of 2-D points, counter-clockwise, without collinear points (Andrew's
/// monotone chain); fewer than 3 points for a degenerate set.
#[must_use]
pub fn convex_hull(points: &[Vec2]) -> Vec<Vec2> {
    let mut p: Vec<Vec2> = points.iter().copied().filter(|q| q.is_finite()).collect();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<Vec2> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square_light() -> WedgeLight {
        let light = AreaLight::new(
            Vec3::new(0.0, 10.0, 0.0),
            Vec3::NEG_Y,
            Vec3::X,
            AreaShape::Rectangle {
                half_extents: Vec2::splat(1.0),
            },
        )
        .unwrap();
        WedgeLight::new(&light, DEFAULT_DISK_SIDES).unwrap()
    }

    #[test]
    fn the_disk_polygon_has_the_disks_area_and_bad_sides_are_refused() {
        let disk = AreaLight::new(
            Vec3::ZERO,
            Vec3::Y,
            Vec3::X,
            AreaShape::Disk { radius: 2.0 },
        )
        .unwrap();
        for sides in [3, 8, 24, MAX_DISK_SIDES] {
            let w = WedgeLight::new(&disk, sides).unwrap();
            assert_eq!(w.polygon.len(), sides as usize);
            assert!(
                (w.area - 4.0 * std::f32::consts::PI).abs() < 1e-4,
                "{}",
                w.area
            );
        }
        for sides in [0, 2, MAX_DISK_SIDES + 1] {
            let e = WedgeLight::new(&disk, sides).unwrap_err();
            assert_eq!(e, WedgeError::DiskSides(sides));
            assert!(e.to_string().contains(&format!("not {sides}")), "{e}");
        }
        assert!((square_light().area - 4.0).abs() < 1e-6);
    }

    #[test]
    fn a_receiver_behind_the_light_sees_none_of_it() {
        let light = square_light();
        assert!(light.frame(Vec3::new(0.0, 11.0, 0.0)).is_none());
        assert_eq!(
            wedge_visibility(&light, Vec3::new(0.0, 11.0, 0.0), Vec3::Y, true, &[]),
            0.0
        );
        // Below it, with nothing in the way and facing it: all of it.
        assert!((wedge_visibility(&light, Vec3::ZERO, Vec3::Y, true, &[]) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn the_horizon_hides_the_light_below_a_tilted_receiver() {
        let light = square_light();
        // A receiver right under the centre, tilted so that its horizon passes through the
        // centre: half the light.
        let n = Vec3::new(1.0, 0.0, 0.0);
        let v = wedge_visibility(&light, Vec3::ZERO, n, true, &[]);
        assert!((v - 0.5).abs() < 1e-5, "{v}");
    }

    #[test]
    fn edges_between_the_light_and_the_receiver_level_only_are_kept() {
        let light = square_light();
        let frame = light.frame(Vec3::ZERO).unwrap();
        let p = Vec3::ZERO;
        // Wholly below the receiver, wholly above the light: nothing.
        assert!(
            clip_edge(
                &frame,
                p,
                Vec3::new(0.0, -1.0, 0.0),
                Vec3::new(1.0, -2.0, 0.0)
            )
            .is_none()
        );
        assert!(
            clip_edge(
                &frame,
                p,
                Vec3::new(0.0, 11.0, 0.0),
                Vec3::new(1.0, 12.0, 0.0)
            )
            .is_none()
        );
        // Crossing the receiver's level: cut at the near clip.
        let (a, b) = clip_edge(
            &frame,
            p,
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(0.0, 5.0, 0.0),
        )
        .unwrap();
        assert!(
            (a.y - NEAR_CLIP * 10.0).abs() < 1e-6 && b.y == 5.0,
            "{a} {b}"
        );
        // Crossing the light's plane: cut there.
        let (_, b) = clip_edge(
            &frame,
            p,
            Vec3::new(0.0, 5.0, 0.0),
            Vec3::new(0.0, 15.0, 0.0),
        )
        .unwrap();
        assert!((b.y - 10.0).abs() < 1e-5, "{b}");
    }

    #[test]
    fn hull_is_counter_clockwise_and_drops_inner_and_collinear_points() {
        let pts = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 2.0),
            Vec2::new(0.0, 2.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(f32::NAN, 0.0),
        ];
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 4, "{h:?}");
        assert!((polygon_area(&h) - 4.0).abs() < 1e-6);
        assert!(convex_hull(&[Vec2::ZERO, Vec2::ONE]).len() < 3);
    }
}
