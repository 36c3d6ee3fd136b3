//! Polygon triangulation: a fan for convex polygons, a constrained Delaunay triangulation
//! (spade) of the polygon projected onto its best-fit plane otherwise.

use glam::{DVec3, Vec3};
use spade::{ConstrainedDelaunayTriangulation, HasPosition, Point2, Triangulation};
use std::collections::VecDeque;
use std::fmt;

/// The largest ratio of a non-convex polygon's extent in its plane to its shortest edge
/// that [`triangulate_polygon`] accepts: 2^30, six bits past what `f32` corners resolve.
/// Found by fuzzing `obj_import`: a five-corner face with one coordinate of 6e13 and the
/// others near 1 made spade's bulk loader loop forever.
pub const MAX_SPAN_OVER_EDGE: f64 = 1_073_741_824.0;

/// Why a polygon could not be triangulated exactly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PolygonError {
    /// Fewer than three corners.
    TooFewCorners {
        /// The corner count.
        corners: usize,
    },
    /// The corners are collinear or coincident: no plane, no area.
    NoArea,
    /// Two corners land on one point of the best-fit plane (a pinched loop).
    RepeatedCorner,
    /// Two edges of the polygon cross.
    SelfIntersecting,
    /// A coordinate is outside the range spade's exact predicates accept, or the polygon
    /// spans more than [`MAX_SPAN_OVER_EDGE`] times its shortest edge (a range no `f32`
    /// input places faithfully, and one on which spade's bulk loader can loop forever).
    OutOfRange,
}

impl fmt::Display for PolygonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooFewCorners { corners } => write!(f, "polygon has {corners} corners, 3 needed"),
            Self::NoArea => write!(f, "polygon corners are collinear"),
            Self::RepeatedCorner => write!(f, "polygon visits one point twice"),
            Self::SelfIntersecting => write!(f, "polygon edges cross each other"),
            Self::OutOfRange => write!(
                f,
                "polygon coordinates are too large or too small for exact triangulation"
            ),
        }
    }
}

impl std::error::Error for PolygonError {}

/// The area-weighted normal of a polygon (Newell's method), in `f64`.
#[must_use]
pub fn newell_normal(corners: &[Vec3]) -> DVec3 {
    let n = corners.len();
    let centre = corners.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / n.max(1) as f64;
    (0..n)
        .map(|i| {
            let a = corners[i].as_dvec3() - centre;
            let b = corners[(i + 1) % n].as_dvec3() - centre;
            a.cross(b)
        })
        .sum::<DVec3>()
        * 0.5
}

#[derive(Clone, Copy)]
struct Corner {
    position: Point2<f64>,
}

impl HasPosition for Corner {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.position
    }
}

/// Triangulates a simple polygon given by its corners in order. The triangles index into
/// `corners` and keep the polygon's winding (their normals agree with [`newell_normal`]).
///
/// Convex polygons are fanned from corner 0. Other polygons are projected onto the plane
/// of their Newell normal and triangulated with spade's constrained Delaunay triangulation;
/// the faces inside the boundary are selected by parity across constraint edges.
///
/// # Errors
/// [`PolygonError`] when the polygon has no area, repeats a point, or crosses itself.
pub fn triangulate_polygon(corners: &[Vec3]) -> Result<Vec<[u32; 3]>, PolygonError> {
    let n = corners.len();
    if n < 3 {
        return Err(PolygonError::TooFewCorners { corners: n });
    }
    // A corner visited twice: spade's bulk loader, given duplicate points and constraint
    // edges through them at once, can loop forever (found by fuzzing: a 14-corner face
    // with repeats and one coordinate of 6e15), so it never sees them.
    let mut keys: Vec<[u32; 3]> = corners
        .iter()
        .map(|p| (*p + Vec3::ZERO).to_array().map(f32::to_bits))
        .collect();
    keys.sort_unstable();
    if keys.windows(2).any(|w| w[0] == w[1]) {
        return Err(PolygonError::RepeatedCorner);
    }
    let normal = newell_normal(corners);
    if normal.length_squared() == 0.0 || !normal.is_finite() {
        return Err(PolygonError::NoArea);
    }
    let normal = normal.normalize();
    let u = normal.any_orthonormal_vector();
    let v = normal.cross(u);
    let origin = corners[0].as_dvec3();
    let flat: Vec<[f64; 2]> = corners
        .iter()
        .map(|p| {
            let d = p.as_dvec3() - origin;
            [d.dot(u), d.dot(v)]
        })
        .collect();
    if is_convex(&flat) {
        return Ok((1..n as u32 - 1).map(|i| [0, i, i + 1]).collect());
    }
    let (lo, hi) = flat.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), &[x, y]| ([lo[0].min(x), lo[1].min(y)], [hi[0].max(x), hi[1].max(y)]),
    );
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let shortest = (0..n)
        .map(|i| {
            let (a, b) = (flat[i], flat[(i + 1) % n]);
            (a[0] - b[0]).hypot(a[1] - b[1])
        })
        .fold(f64::INFINITY, f64::min);
    // NaN spans fail this too.
    let in_range = span <= shortest * MAX_SPAN_OVER_EDGE;
    if !in_range {
        return Err(PolygonError::OutOfRange);
    }
    let vertices: Vec<Corner> = flat
        .iter()
        .map(|&[x, y]| Corner {
            position: Point2::new(x, y),
        })
        .collect();
    let edges: Vec<[usize; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
    let mut conflict = false;
    let cdt: ConstrainedDelaunayTriangulation<Corner> =
        ConstrainedDelaunayTriangulation::try_bulk_load_cdt(vertices, edges, |_| conflict = true)
            .map_err(|_| PolygonError::OutOfRange)?;
    if cdt.num_vertices() != n {
        return Err(PolygonError::RepeatedCorner);
    }
    if conflict || cdt.num_constraints() != n {
        return Err(PolygonError::SelfIntersecting);
    }
    // Bulk loading keeps the input order, so vertex handle i is corner i.
    let inside = inside_faces(&cdt);
    let mut out = Vec::with_capacity(n - 2);
    for face in cdt.inner_faces() {
        if inside[face.fix().index()] {
            let [a, b, c] = face.vertices().map(|v| v.fix().index() as u32);
            out.push([a, b, c]);
        }
    }
    if out.len() != n - 2 {
        // A simple polygon always has n - 2 triangles; anything else means the boundary
        // touched itself without crossing.
        return Err(PolygonError::SelfIntersecting);
    }
    Ok(out)
}

/// Whether every turn of the 2-D polygon is a strict left turn and the turns add up to one
/// full revolution (so a pentagram, whose turns are all left, is not convex).
fn is_convex(p: &[[f64; 2]]) -> bool {
    let n = p.len();
    let mut total = 0.0;
    for i in 0..n {
        let (a, b, c) = (p[i], p[(i + 1) % n], p[(i + 2) % n]);
        let (e0, e1) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
        let cross = e0[0] * e1[1] - e0[1] * e1[0];
        let dot = e0[0] * e1[0] + e0[1] * e1[1];
        if cross <= 0.0 {
            return false;
        }
        total += cross.atan2(dot);
    }
    (total - std::f64::consts::TAU).abs() < 1e-6
}

/// Marks the inner faces that lie inside the constraint boundary: parity of constraint
/// crossings from the outer face.
fn inside_faces<V: HasPosition<Scalar = f64>>(
    cdt: &ConstrainedDelaunayTriangulation<V>,
) -> Vec<bool> {
    let count = cdt.all_faces().len();
    let mut state: Vec<Option<bool>> = vec![None; count];
    let mut queue = VecDeque::new();
    for face in cdt.inner_faces() {
        for e in face.adjacent_edges() {
            if e.rev().face().is_outer() {
                let idx = face.fix().index();
                let inside = cdt.is_constraint_edge(e.as_undirected().fix());
                if state[idx].is_none() {
                    state[idx] = Some(inside);
                    queue.push_back(face.fix());
                }
            }
        }
    }
    while let Some(fixed) = queue.pop_front() {
        let face = cdt.face(fixed);
        let here = state[fixed.index()].unwrap_or(false);
        for e in face.adjacent_edges() {
            let Some(neighbour) = e.rev().face().as_inner() else {
                continue;
            };
            let idx = neighbour.fix().index();
            if state[idx].is_none() {
                state[idx] = Some(here != cdt.is_constraint_edge(e.as_undirected().fix()));
                queue.push_back(neighbour.fix());
            }
        }
    }
    state.into_iter().map(|s| s == Some(true)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(p: &[[f32; 2]]) -> Vec<Vec3> {
        p.iter().map(|q| Vec3::new(q[0], 0.0, -q[1])).collect()
    }

    fn area_normal(corners: &[Vec3], tris: &[[u32; 3]]) -> DVec3 {
        tris.iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| corners[i as usize].as_dvec3());
                (b - a).cross(c - a) * 0.5
            })
            .sum()
    }

    #[test]
    fn a_convex_quad_is_fanned() {
        let q = v(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        assert_eq!(triangulate_polygon(&q).unwrap(), vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn a_concave_pentagon_keeps_its_winding_and_area() {
        // An arrow head: corner 3 points inward.
        let p = v(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, 0.5], [0.0, 2.0]]);
        let tris = triangulate_polygon(&p).unwrap();
        assert_eq!(tris.len(), 3);
        let n = area_normal(&p, &tris);
        let expected = newell_normal(&p);
        assert!((n - expected).length() < 1e-9, "{n} vs {expected}");
        // A fan from corner 0 would have produced a flipped triangle (0, 2, 3)... check none
        // of ours is flipped.
        for t in &tris {
            let [a, b, c] = t.map(|i| p[i as usize].as_dvec3());
            assert!((b - a).cross(c - a).dot(expected) > 0.0);
        }
    }

    #[test]
    fn bad_polygons_are_named() {
        assert_eq!(
            triangulate_polygon(&v(&[[0.0, 0.0], [1.0, 0.0]])),
            Err(PolygonError::TooFewCorners { corners: 2 })
        );
        assert_eq!(
            triangulate_polygon(&v(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])),
            Err(PolygonError::NoArea)
        );
        let bowtie = v(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, -1.0], [0.0, 2.0]]);
        assert_eq!(
            triangulate_polygon(&bowtie),
            Err(PolygonError::SelfIntersecting)
        );
        let pinched = v(&[
            [0.0, 0.0],
            [1.0, 1.0],
            [2.0, 0.0],
            [2.0, 2.0],
            [1.0, 1.0],
            [0.0, 2.0],
        ]);
        assert_eq!(
            triangulate_polygon(&pinched),
            Err(PolygonError::RepeatedCorner)
        );
    }

    /// `triangulate_polygon(&face)` on a thread: a hang fails the test instead of stalling
    /// the run.
    fn within_20_seconds(face: Vec<Vec3>) -> Result<Vec<[u32; 3]>, PolygonError> {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(triangulate_polygon(&face));
        });
        rx.recv_timeout(std::time::Duration::from_secs(20))
            .expect("triangulate_polygon hung")
    }

    /// Found by fuzzing `obj_import` (CI, 2026-12-15): spade's bulk loader looped forever on
    /// this non-convex face, one corner 6e13 away from the others. It is out of range now.
    #[test]
    fn a_face_spanning_far_more_than_its_edges_is_out_of_range_not_a_hang() {
        let face = vec![
            Vec3::new(1.0, 2.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(1.0, 0.0, 60_000_018_000_000.0),
            Vec3::new(2.0, 2.0, 0.0),
            Vec3::new(0.0, 3.0, 0.0),
        ];
        let got = within_20_seconds(face);
        assert_eq!(got, Err(PolygonError::OutOfRange));
        // A non-convex L stretched a million times along x is within range, and still
        // triangulates into its four triangles.
        let l: Vec<Vec3> = [
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ]
        .iter()
        .map(|&(x, y)| Vec3::new(x * 1e6, y, 0.0))
        .collect();
        assert_eq!(triangulate_polygon(&l).map(|t| t.len()), Ok(4));
    }

    /// Found by fuzzing `obj_import`: spade's bulk loader looped forever on this face (corners
    /// visited twice, one coordinate of 6e15). It must return an error at once; the thread
    /// and the timeout turn a regression into a failure instead of a hung test run.
    #[test]
    fn repeated_corners_with_huge_coordinates_do_not_hang() {
        let big = Vec3::new(1.0, 0.0, 6_000_001_700_000_000.0);
        let p = |x: f32, y: f32| Vec3::new(x, y, 0.0);
        let face = vec![
            p(1.0, 2.0),
            p(0.0, 2.0),
            big,
            p(2.0, 2.0),
            big,
            p(1.0, 1.0),
            p(2.0, 2.0),
            p(1.0, 2.0),
            big,
            big,
            p(0.0, 3.0),
            big,
            p(2.0, 2.0),
            p(0.0, 3.0),
        ];
        let got = within_20_seconds(face);
        assert_eq!(got, Err(PolygonError::RepeatedCorner));
        // -0 and +0 are one corner.
        let signed = v(&[[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [-0.0, -0.0], [0.0, 2.0]]);
        assert_eq!(
            triangulate_polygon(&signed),
            Err(PolygonError::RepeatedCorner)
        );
    }

    #[test]
    fn a_large_concave_polygon_is_triangulated() {
        // A 2000-point star with alternating radii.
        let n = 2000;
        let p: Vec<Vec3> = (0..n)
            .map(|i| {
                let a = i as f32 / n as f32 * std::f32::consts::TAU;
                let r = if i % 2 == 0 { 1.0 } else { 0.6 };
                Vec3::new(r * a.cos(), r * a.sin(), 0.0)
            })
            .collect();
        let tris = triangulate_polygon(&p).unwrap();
        assert_eq!(tris.len(), n - 2);
        assert!((area_normal(&p, &tris) - newell_normal(&p)).length() < 1e-6);
    }
}
