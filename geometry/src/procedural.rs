//! Procedural meshes, closed and consistently wound outward by construction.
//!
//! Every generator returns a valid, closed, edge- and vertex-manifold, outward-wound mesh
//! for every accepted parameter value; the property tests check this over parameter ranges.
//! Sizes span 100 triangles to several million, for tests and benchmarks:
//!
//! | generator | triangles |
//! |---|---|
//! | [`icosphere`] | 20 · 4^level (level 9: 5.2 M) |
//! | [`uv_sphere`] | 2 · segments · (rings - 1) |
//! | [`torus`], [`torus_knot`] | 2 · segments · tube_segments |
//! | [`cuboid`] | 12 · n² |
//! | [`cylinder`] | 4 · segments (2 · segments for a cone) |
//! | [`slab`], [`terrain`] | 4 · n² + 8 · n |

use crate::adjacency::{Adjacency, EdgeKind};
use crate::mesh::Mesh;
use crate::weld::{WeldOptions, weld};
use glam::Vec3;
use gnomon_shadowmath::rng::SplitMix64;
use std::collections::HashMap;
use std::f32::consts::{PI, TAU};
use std::fmt;

/// A generator parameter out of its range.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterError {
    /// The generator.
    pub generator: &'static str,
    /// The parameter.
    pub parameter: &'static str,
    /// What is wrong with it.
    pub problem: String,
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: parameter `{}` {}",
            self.generator, self.parameter, self.problem
        )
    }
}

impl std::error::Error for ParameterError {}

fn positive(
    generator: &'static str,
    parameter: &'static str,
    v: f32,
) -> Result<(), ParameterError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParameterError {
            generator,
            parameter,
            problem: format!("must be finite and positive, got {v}"),
        })
    }
}

fn at_least(
    generator: &'static str,
    parameter: &'static str,
    v: u32,
    min: u32,
    max: u32,
) -> Result<(), ParameterError> {
    if (min..=max).contains(&v) {
        Ok(())
    } else {
        Err(ParameterError {
            generator,
            parameter,
            problem: format!("must be in {min}..={max}, got {v}"),
        })
    }
}

fn build(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Mesh {
    Mesh::new(positions, triangles).expect("generators emit finite positions and valid indices")
}

/// A sphere from a subdivided icosahedron: 20 · 4^level triangles of nearly equal size.
///
/// # Errors
/// When `radius` is not finite and positive, or `level > 10` (21 M triangles).
pub fn icosphere(level: u32, radius: f32) -> Result<Mesh, ParameterError> {
    at_least("icosphere", "level", level, 0, 10)?;
    positive("icosphere", "radius", radius)?;
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| Vec3::from(*p).normalize())
    .collect();
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::with_capacity(tris.len() * 3 / 2);
        let mut next = Vec::with_capacity(tris.len() * 4);
        let mut mid = |a: u32, b: u32, positions: &mut Vec<Vec3>| -> u32 {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                positions.push((positions[a as usize] + positions[b as usize]).normalize());
                (positions.len() - 1) as u32
            })
        };
        for [a, b, c] in tris {
            let ab = mid(a, b, &mut positions);
            let bc = mid(b, c, &mut positions);
            let ca = mid(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    for p in &mut positions {
        *p *= radius;
    }
    Ok(build(positions, tris))
}

/// A latitude-longitude sphere with one vertex at each pole.
///
/// # Errors
/// When `radius` is not positive, `segments < 3` or `rings < 2`, or the mesh would exceed
/// 2^28 triangles.
pub fn uv_sphere(segments: u32, rings: u32, radius: f32) -> Result<Mesh, ParameterError> {
    at_least("uv_sphere", "segments", segments, 3, 1 << 14)?;
    at_least("uv_sphere", "rings", rings, 2, 1 << 14)?;
    positive("uv_sphere", "radius", radius)?;
    let mut positions = vec![Vec3::new(0.0, radius, 0.0)];
    for r in 1..rings {
        let theta = PI * r as f32 / rings as f32;
        for s in 0..segments {
            let phi = TAU * s as f32 / segments as f32;
            positions.push(
                radius
                    * Vec3::new(
                        theta.sin() * phi.cos(),
                        theta.cos(),
                        -theta.sin() * phi.sin(),
                    ),
            );
        }
    }
    positions.push(Vec3::new(0.0, -radius, 0.0));
    let south = (positions.len() - 1) as u32;
    let ring = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
    let mut tris = Vec::new();
    for s in 0..segments {
        tris.push([0, ring(1, s), ring(1, s + 1)]);
        for r in 1..rings - 1 {
            let (a, b, c, d) = (
                ring(r, s),
                ring(r + 1, s),
                ring(r + 1, s + 1),
                ring(r, s + 1),
            );
            tris.push([a, b, c]);
            tris.push([a, c, d]);
        }
        tris.push([ring(rings - 1, s), south, ring(rings - 1, s + 1)]);
    }
    Ok(build(positions, tris))
}

/// Quads of a periodic `u × v` grid of vertices `u * nv + v`, wound with outward normals
/// when the `v` tangent × `u` tangent points outward.
fn periodic_grid(nu: u32, nv: u32) -> Vec<[u32; 3]> {
    let id = |u: u32, v: u32| (u % nu) * nv + (v % nv);
    let mut tris = Vec::with_capacity(2 * (nu * nv) as usize);
    for u in 0..nu {
        for v in 0..nv {
            let (a, b, c, d) = (id(u, v), id(u + 1, v), id(u + 1, v + 1), id(u, v + 1));
            tris.push([a, c, b]);
            tris.push([a, d, c]);
        }
    }
    tris
}

/// A torus around the y axis.
///
/// # Errors
/// When a radius is not positive, `minor_radius >= major_radius` (self-intersecting),
/// or a segment count is below 3.
pub fn torus(
    major_radius: f32,
    minor_radius: f32,
    segments: u32,
    tube_segments: u32,
) -> Result<Mesh, ParameterError> {
    positive("torus", "major_radius", major_radius)?;
    positive("torus", "minor_radius", minor_radius)?;
    if minor_radius >= major_radius {
        return Err(ParameterError {
            generator: "torus",
            parameter: "minor_radius",
            problem: format!("must be below major_radius {major_radius}, got {minor_radius}"),
        });
    }
    at_least("torus", "segments", segments, 3, 1 << 14)?;
    at_least("torus", "tube_segments", tube_segments, 3, 1 << 14)?;
    let mut positions = Vec::with_capacity((segments * tube_segments) as usize);
    for u in 0..segments {
        let a = TAU * u as f32 / segments as f32;
        let radial = Vec3::new(a.cos(), 0.0, -a.sin());
        for v in 0..tube_segments {
            let b = TAU * v as f32 / tube_segments as f32;
            positions.push(
                radial * (major_radius + minor_radius * b.cos())
                    - Vec3::Y * (minor_radius * b.sin()),
            );
        }
    }
    Ok(build(positions, periodic_grid(segments, tube_segments)))
}

/// A (p, q) torus knot: a tube of radius `tube_radius` around the curve that winds `p` times
/// around the y axis and `q` times through the hole of a torus of radii (`radius`,
/// `radius / 2`). The tube's frame follows the torus normal, so it closes without a seam.
///
/// # Errors
/// When a radius is not positive, `p` or `q` is zero, or a segment count is below 3.
pub fn torus_knot(
    p: u32,
    q: u32,
    radius: f32,
    tube_radius: f32,
    segments: u32,
    tube_segments: u32,
) -> Result<Mesh, ParameterError> {
    at_least("torus_knot", "p", p, 1, 64)?;
    at_least("torus_knot", "q", q, 1, 64)?;
    positive("torus_knot", "radius", radius)?;
    positive("torus_knot", "tube_radius", tube_radius)?;
    at_least("torus_knot", "segments", segments, 3, 1 << 16)?;
    at_least("torus_knot", "tube_segments", tube_segments, 3, 1 << 12)?;
    let (big_r, small_r) = (radius, radius * 0.5);
    let (pf, qf) = (p as f32, q as f32);
    let curve = |t: f32| {
        let rho = big_r + small_r * (qf * t).cos();
        Vec3::new(
            rho * (pf * t).cos(),
            small_r * (qf * t).sin(),
            -rho * (pf * t).sin(),
        )
    };
    let mut positions = Vec::with_capacity((segments * tube_segments) as usize);
    for u in 0..segments {
        let t = TAU * u as f32 / segments as f32;
        let centre = curve(t);
        // Analytic tangent and the normal of the underlying torus at the curve point.
        let rho = big_r + small_r * (qf * t).cos();
        let drho = -small_r * qf * (qf * t).sin();
        let tangent = Vec3::new(
            drho * (pf * t).cos() - rho * pf * (pf * t).sin(),
            small_r * qf * (qf * t).cos(),
            -drho * (pf * t).sin() - rho * pf * (pf * t).cos(),
        )
        .normalize();
        let normal = Vec3::new(
            (qf * t).cos() * (pf * t).cos(),
            (qf * t).sin(),
            -(qf * t).cos() * (pf * t).sin(),
        );
        let binormal = tangent.cross(normal);
        for v in 0..tube_segments {
            let b = TAU * v as f32 / tube_segments as f32;
            positions.push(centre + tube_radius * (b.cos() * normal + b.sin() * binormal));
        }
    }
    Ok(build(positions, periodic_grid(segments, tube_segments)))
}

/// A box centred on the origin, each face split into `subdivisions²` quads.
///
/// # Errors
/// When a half extent is not positive or `subdivisions` is 0 or above 4096.
pub fn cuboid(half_extents: Vec3, subdivisions: u32) -> Result<Mesh, ParameterError> {
    for (name, v) in [
        ("half_extents.x", half_extents.x),
        ("half_extents.y", half_extents.y),
        ("half_extents.z", half_extents.z),
    ] {
        positive("cuboid", name, v)?;
    }
    at_least("cuboid", "subdivisions", subdivisions, 1, 4096)?;
    let n = subdivisions;
    let mut positions = Vec::new();
    let mut tris = Vec::new();
    // Each face: an outward axis and two in-plane axes with u × v = outward.
    let faces = [
        (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    ];
    // Grid coordinates in [-1, 1], computed identically on every face so shared edges weld.
    let coord = |i: u32| (2.0 * i as f32 - n as f32) / n as f32;
    for (w, u, v) in faces {
        let base = positions.len() as u32;
        for j in 0..=n {
            for i in 0..=n {
                positions.push((w + u * coord(i) + v * coord(j)) * half_extents);
            }
        }
        let id = |i: u32, j: u32| base + j * (n + 1) + i;
        for j in 0..n {
            for i in 0..n {
                tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
    }
    let welded =
        weld(&build(positions, tris), WeldOptions::exact()).expect("exact welding cannot fail");
    Ok(welded.mesh)
}

/// A capped cylinder or cone along +y from `y = 0` to `y = height`. A zero radius gives a
/// single apex vertex (a cone); the two radii may not both be zero.
///
/// Triangles: for each non-zero radius, `segments` side triangles and `segments` cap
/// triangles fanned around the cap's centre.
///
/// # Errors
/// When `height` is not positive, a radius is negative or not finite, both radii are zero,
/// or `segments < 3`.
pub fn cylinder(
    bottom_radius: f32,
    top_radius: f32,
    height: f32,
    segments: u32,
) -> Result<Mesh, ParameterError> {
    positive("cylinder", "height", height)?;
    for (name, r) in [("bottom_radius", bottom_radius), ("top_radius", top_radius)] {
        if !(r.is_finite() && r >= 0.0) {
            return Err(ParameterError {
                generator: "cylinder",
                parameter: name,
                problem: format!("must be finite and non-negative, got {r}"),
            });
        }
    }
    if bottom_radius == 0.0 && top_radius == 0.0 {
        return Err(ParameterError {
            generator: "cylinder",
            parameter: "bottom_radius",
            problem: "and top_radius cannot both be zero".into(),
        });
    }
    at_least("cylinder", "segments", segments, 3, 1 << 20)?;
    let mut positions = Vec::new();
    let mut tris = Vec::new();
    // A ring: either `segments` vertices or one apex vertex.
    let ring = |radius: f32, y: f32, positions: &mut Vec<Vec3>| -> Vec<u32> {
        if radius == 0.0 {
            positions.push(Vec3::new(0.0, y, 0.0));
            vec![(positions.len() - 1) as u32; segments as usize]
        } else {
            (0..segments)
                .map(|s| {
                    let a = TAU * s as f32 / segments as f32;
                    positions.push(Vec3::new(radius * a.cos(), y, -radius * a.sin()));
                    (positions.len() - 1) as u32
                })
                .collect()
        }
    };
    let bottom = ring(bottom_radius, 0.0, &mut positions);
    let top = ring(top_radius, height, &mut positions);
    let s = segments as usize;
    for i in 0..s {
        let j = (i + 1) % s;
        // Angles grow counter-clockwise seen from +y.
        if bottom_radius > 0.0 {
            tris.push([bottom[i], bottom[j], top[j]]);
        }
        if top_radius > 0.0 {
            tris.push([bottom[i], top[j], top[i]]);
        }
    }
    for (r, rim, y, up) in [
        (bottom_radius, &bottom, 0.0, false),
        (top_radius, &top, height, true),
    ] {
        if r == 0.0 {
            continue;
        }
        positions.push(Vec3::new(0.0, y, 0.0));
        let c = (positions.len() - 1) as u32;
        for i in 0..s {
            let j = (i + 1) % s;
            tris.push(if up {
                [c, rim[i], rim[j]]
            } else {
                [c, rim[j], rim[i]]
            });
        }
    }
    Ok(build(positions, tris))
}

/// A closed solid whose top is the height field `height(x, z)` over the square
/// `[-half_size, half_size]²` sampled on an `n × n` grid, with vertical sides and a flat
/// bottom at `y = -depth`. Heights must stay above `-depth`.
fn height_field(
    generator: &'static str,
    half_size: f32,
    n: u32,
    depth: f32,
    height: impl Fn(f32, f32) -> f32,
) -> Result<Mesh, ParameterError> {
    positive(generator, "half_size", half_size)?;
    positive(generator, "depth", depth)?;
    at_least(generator, "resolution", n, 1, 8192)?;
    let side = n + 1;
    let coord = |i: u32| -half_size + 2.0 * half_size * i as f32 / n as f32;
    let mut positions = Vec::with_capacity(2 * (side * side) as usize);
    for layer in 0..2 {
        for j in 0..side {
            for i in 0..side {
                let (x, z) = (coord(i), coord(j));
                let y = if layer == 0 { height(x, z) } else { -depth };
                positions.push(Vec3::new(x, y, z));
            }
        }
    }
    if let Some(bad) = positions
        .iter()
        .take((side * side) as usize)
        .find(|p| !(p.y.is_finite() && p.y > -depth))
    {
        return Err(ParameterError {
            generator,
            parameter: "height",
            problem: format!(
                "must stay finite and above -depth, got {} at ({}, {})",
                bad.y, bad.x, bad.z
            ),
        });
    }
    let id = |layer: u32, i: u32, j: u32| layer * side * side + j * side + i;
    let mut top_tris = Vec::with_capacity((2 * n * n) as usize);
    let mut tris = Vec::with_capacity((4 * n * n + 8 * n) as usize);
    for j in 0..n {
        for i in 0..n {
            // Top: normal +y for (v00, v01, v10); the bottom is the mirror image.
            let (a, b, c, d) = (
                id(0, i, j),
                id(0, i, j + 1),
                id(0, i + 1, j),
                id(0, i + 1, j + 1),
            );
            top_tris.push([a, b, c]);
            top_tris.push([c, b, d]);
            let (a, b, c, d) = (
                id(1, i, j),
                id(1, i, j + 1),
                id(1, i + 1, j),
                id(1, i + 1, j + 1),
            );
            tris.push([a, c, b]);
            tris.push([c, d, b]);
        }
    }
    // Sides: every boundary half-edge a -> b of the top gets the quad (b, a, a', b').
    let top = Mesh::new(positions.clone(), top_tris).expect("valid grid");
    let adjacency = Adjacency::new(&top);
    let below = side * side;
    for e in adjacency.edges_of_kind(EdgeKind::Boundary) {
        let h = adjacency.edge_half_edges(e)[0];
        let (a, b) = (adjacency.source(h).0, adjacency.target(h).0);
        tris.push([b, a, a + below]);
        tris.push([b, a + below, b + below]);
    }
    let (_, mut all) = top.into_parts();
    all.extend(tris);
    Ok(build(positions, all))
}

/// A flat ground slab: a closed box whose top is the plane `y = 0`, subdivided into an
/// `resolution × resolution` grid, `depth` thick.
///
/// # Errors
/// When a size is not positive or `resolution` is 0 or above 8192.
pub fn slab(half_size: f32, resolution: u32, depth: f32) -> Result<Mesh, ParameterError> {
    height_field("slab", half_size, resolution, depth, |_, _| 0.0)
}

/// A closed terrain block: a smooth pseudo-random height field (a sum of four seeded sine
/// octaves, heights within ±`amplitude`) on top of a flat bottom `amplitude + depth` below
/// the mean.
///
/// # Errors
/// When a size is not positive, `amplitude` is negative, or `resolution` is 0 or above 8192.
pub fn terrain(
    half_size: f32,
    resolution: u32,
    amplitude: f32,
    depth: f32,
    seed: u64,
) -> Result<Mesh, ParameterError> {
    if !(amplitude.is_finite() && amplitude >= 0.0) {
        return Err(ParameterError {
            generator: "terrain",
            parameter: "amplitude",
            problem: format!("must be finite and non-negative, got {amplitude}"),
        });
    }
    positive("terrain", "depth", depth)?;
    // The octave phases and directions come from the shared seeded generator.
    let mut rng = SplitMix64::new(seed);
    let mut next = || rng.next_f32();
    let octaves: Vec<(f32, f32, f32, f32)> = (0..4)
        .map(|k| {
            let angle = TAU * next();
            let frequency = (k + 1) as f32 * 1.9 / half_size.max(f32::MIN_POSITIVE);
            (
                angle.cos() * frequency,
                angle.sin() * frequency,
                TAU * next(),
                0.5f32.powi(k),
            )
        })
        .collect();
    let norm: f32 = octaves.iter().map(|o| o.3).sum();
    height_field(
        "terrain",
        half_size,
        resolution,
        amplitude + depth,
        |x, z| {
            amplitude / norm
                * octaves
                    .iter()
                    .map(|&(fx, fz, phase, w)| w * (fx * x + fz * z + phase).sin())
                    .sum::<f32>()
        },
    )
}

/// The faces of a mesh whose winding [`crate::orient`] would reverse; used by tests of the
/// generators' "outward by construction" promise.
#[cfg(test)]
fn faces_needing_repair(mesh: &Mesh) -> usize {
    let mut copy = mesh.clone();
    crate::repair::orient(&mut copy).flipped_faces
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{MeshReport, ReportOptions};
    use proptest::prelude::*;

    fn assert_closed_outward(mesh: &Mesh, genus: u64) {
        let r = MeshReport::new(mesh, ReportOptions::default());
        assert!(r.is_closed(), "{r}");
        assert!(r.is_vertex_manifold(), "{r}");
        assert!(r.is_oriented(), "{r}");
        assert_eq!(r.components, 1, "{r}");
        assert_eq!(r.genus(), Some(genus), "{r}");
        assert_eq!(r.degenerate_faces.count, 0, "{r}");
        assert!(
            mesh.signed_volume() > 0.0,
            "inward: {}",
            mesh.signed_volume()
        );
        assert_eq!(faces_needing_repair(mesh), 0);
    }

    #[test]
    fn icosphere_sizes() {
        for level in 0..5 {
            let m = icosphere(level, 2.0).unwrap();
            assert_eq!(m.triangle_count(), 20 * 4usize.pow(level));
            assert!(
                m.positions()
                    .iter()
                    .all(|p| (p.length() - 2.0).abs() < 1e-5)
            );
        }
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = icosphere(2, f32::NAN).unwrap_err();
        assert_eq!(e.parameter, "radius");
        assert!(
            e.to_string().starts_with("icosphere: parameter `radius`"),
            "{e}"
        );
        assert_eq!(torus(1.0, 1.5, 8, 8).unwrap_err().parameter, "minor_radius");
        assert_eq!(
            cylinder(0.0, 0.0, 1.0, 8).unwrap_err().parameter,
            "bottom_radius"
        );
        assert_eq!(uv_sphere(2, 4, 1.0).unwrap_err().parameter, "segments");
        assert_eq!(
            terrain(10.0, 4, -1.0, 1.0, 0).unwrap_err().parameter,
            "amplitude"
        );
    }

    #[test]
    fn a_cone_has_one_apex() {
        let cone = cylinder(1.0, 0.0, 2.0, 16).unwrap();
        assert_closed_outward(&cone, 0);
        assert_eq!(cone.vertex_count(), 16 + 1 + 1);
        let inverted = cylinder(0.0, 1.0, 2.0, 16).unwrap();
        assert_closed_outward(&inverted, 0);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        #[test]
        fn spheres_are_closed_genus_0(level in 0u32..4, segments in 3u32..24, rings in 2u32..16, r in 0.01f32..100.0) {
            assert_closed_outward(&icosphere(level, r).unwrap(), 0);
            assert_closed_outward(&uv_sphere(segments, rings, r).unwrap(), 0);
        }

        #[test]
        fn tori_and_knots_are_closed_genus_1(
            segments in 3u32..40, tube in 3u32..12, major in 1.0f32..10.0, ratio in 0.05f32..0.9,
            p in 1u32..5, q in 1u32..5,
        ) {
            assert_closed_outward(&torus(major, major * ratio, segments, tube).unwrap(), 1);
            // Knots need enough segments per winding to stay non-degenerate.
            let knot = torus_knot(p, q, major, major * 0.1, 16 * (p + q) + segments, tube).unwrap();
            assert_closed_outward(&knot, 1);
        }

        #[test]
        fn boxes_cylinders_and_height_fields_are_closed_genus_0(
            n in 1u32..8, hx in 0.1f32..10.0, hy in 0.1f32..10.0, hz in 0.1f32..10.0,
            segments in 3u32..32, r0 in 0.0f32..3.0, r1 in 0.1f32..3.0, seed in any::<u64>(),
        ) {
            assert_closed_outward(&cuboid(Vec3::new(hx, hy, hz), n).unwrap(), 0);
            assert_closed_outward(&cylinder(r0, r1, hy, segments).unwrap(), 0);
            assert_closed_outward(&cylinder(r1, r0, hy, segments).unwrap(), 0);
            assert_closed_outward(&slab(hx, n, 0.1).unwrap(), 0);
            assert_closed_outward(&terrain(hx, n + 4, hy, 0.5, seed).unwrap(), 0);
        }
    }
}
