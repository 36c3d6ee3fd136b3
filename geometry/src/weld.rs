//! Vertex welding: merge vertices at the same position, exactly or within a distance.

use crate::ids::{FaceId, VertexId};
use crate::mesh::Mesh;
use glam::Vec3;
use std::collections::HashMap;
use std::fmt;

/// Options for [`weld`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeldOptions {
    /// `None` (the default) merges vertices whose coordinates are bit-for-bit equal
    /// (with -0.0 equal to +0.0). `Some(d)` merges a vertex into the first earlier kept
    /// vertex within Euclidean distance `d` (world units); the result depends on vertex order
    /// when clusters are wider than `d`.
    pub tolerance: Option<f32>,
    /// Remove faces that end up using one vertex twice. Default `true`.
    pub drop_collapsed_faces: bool,
}

impl Default for WeldOptions {
    fn default() -> Self {
        Self {
            tolerance: None,
            drop_collapsed_faces: true,
        }
    }
}

impl WeldOptions {
    /// Exact welding (the default).
    #[must_use]
    pub fn exact() -> Self {
        Self::default()
    }

    /// Welding within `distance` world units.
    #[must_use]
    pub fn within(distance: f32) -> Self {
        Self {
            tolerance: Some(distance),
            ..Self::default()
        }
    }
}

/// Why welding was refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WeldError {
    /// The tolerance is negative, NaN or infinite.
    InvalidTolerance {
        /// The tolerance given.
        tolerance: f32,
    },
    /// The tolerance is so small next to the coordinates that grid cells overflow.
    ToleranceTooSmall {
        /// The tolerance given.
        tolerance: f32,
        /// A vertex whose coordinates divided by the tolerance exceed 2^62.
        vertex: VertexId,
    },
}

impl fmt::Display for WeldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidTolerance { tolerance } => write!(
                f,
                "weld tolerance {tolerance} is not a finite non-negative distance"
            ),
            Self::ToleranceTooSmall { tolerance, vertex } => write!(
                f,
                "weld tolerance {tolerance} is too small for the coordinates of {vertex}; use exact welding"
            ),
        }
    }
}

impl std::error::Error for WeldError {}

/// The welded mesh and how it relates to the input.
#[derive(Debug, Clone, PartialEq)]
pub struct Welded {
    /// The mesh after welding, with vertices in order of first appearance.
    pub mesh: Mesh,
    /// For each input vertex, the vertex it became.
    pub vertex_map: Vec<VertexId>,
    /// How many input vertices were merged into an earlier one.
    pub merged_vertices: usize,
    /// The input faces that collapsed and were dropped.
    pub dropped_faces: Vec<FaceId>,
}

fn exact_key(p: Vec3) -> [u32; 3] {
    // Adding 0.0 turns -0.0 into +0.0; the mesh holds no NaN.
    (p + Vec3::ZERO).to_array().map(f32::to_bits)
}

/// Merges coincident vertices and remaps the faces.
///
/// # Errors
/// [`WeldError`] when the tolerance is unusable.
pub fn weld(mesh: &Mesh, options: WeldOptions) -> Result<Welded, WeldError> {
    let positions = mesh.positions();
    let mut kept: Vec<Vec3> = Vec::new();
    let mut vertex_map = Vec::with_capacity(positions.len());
    match options.tolerance {
        Some(t) if !(t.is_finite() && t >= 0.0) => {
            return Err(WeldError::InvalidTolerance { tolerance: t });
        }
        Some(t) if t > 0.0 => {
            const LIMIT: f64 = (1u64 << 62) as f64;
            let inv = 1.0 / f64::from(t);
            let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
            for (i, &p) in positions.iter().enumerate() {
                let scaled = p.as_dvec3() * inv;
                if scaled.abs().max_element() >= LIMIT {
                    return Err(WeldError::ToleranceTooSmall {
                        tolerance: t,
                        vertex: VertexId(i as u32),
                    });
                }
                let cell = scaled.floor().to_array().map(|c| c as i64);
                let mut found: Option<u32> = None;
                for dx in -1..=1 {
                    for dy in -1..=1 {
                        for dz in -1..=1 {
                            let key = [cell[0] + dx, cell[1] + dy, cell[2] + dz];
                            let Some(list) = cells.get(&key) else {
                                continue;
                            };
                            for &k in list {
                                if kept[k as usize].distance(p) <= t && found.is_none_or(|f| k < f)
                                {
                                    found = Some(k);
                                }
                            }
                        }
                    }
                }
                let id = found.unwrap_or_else(|| {
                    let id = kept.len() as u32;
                    kept.push(p);
                    cells.entry(cell).or_default().push(id);
                    id
                });
                vertex_map.push(VertexId(id));
            }
        }
        _ => {
            let mut seen: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len());
            for &p in positions {
                let id = *seen.entry(exact_key(p)).or_insert_with(|| {
                    kept.push(p);
                    (kept.len() - 1) as u32
                });
                vertex_map.push(VertexId(id));
            }
        }
    }
    let mut triangles = Vec::with_capacity(mesh.triangle_count());
    let mut dropped_faces = Vec::new();
    for (f, t) in mesh.triangles().iter().enumerate() {
        let n = t.map(|v| vertex_map[v as usize].0);
        if options.drop_collapsed_faces && (n[0] == n[1] || n[1] == n[2] || n[0] == n[2]) {
            dropped_faces.push(FaceId(f as u32));
        } else {
            triangles.push(n);
        }
    }
    let merged_vertices = positions.len() - kept.len();
    let mesh =
        Mesh::new(kept, triangles).expect("welding keeps positions finite and indices in range");
    Ok(Welded {
        mesh,
        vertex_map,
        merged_vertices,
        dropped_faces,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(p: &[[f32; 3]], t: &[[u32; 3]]) -> Mesh {
        Mesh::new(p.iter().map(|x| Vec3::from(*x)).collect(), t.to_vec()).unwrap()
    }

    #[test]
    fn exact_weld_merges_equal_positions_and_signed_zeros() {
        let mesh = m(
            &[
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [-0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, -1.0, 0.0],
            ],
            &[[0, 1, 2], [3, 5, 4]],
        );
        let w = weld(&mesh, WeldOptions::exact()).unwrap();
        assert_eq!(w.merged_vertices, 2);
        assert_eq!(w.mesh.vertex_count(), 4);
        assert_eq!(w.mesh.triangles(), &[[0, 1, 2], [0, 3, 1]]);
    }

    #[test]
    fn tolerance_weld_merges_near_points_only() {
        let mesh = m(
            &[
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1e-4, 0.0, 0.0],
                [1.0, 1e-4, 0.0],
                [0.0, -1.0, 0.0],
            ],
            &[[0, 1, 2], [3, 5, 4]],
        );
        assert_eq!(
            weld(&mesh, WeldOptions::exact()).unwrap().merged_vertices,
            0
        );
        let w = weld(&mesh, WeldOptions::within(1e-3)).unwrap();
        assert_eq!(w.merged_vertices, 2);
        assert_eq!(w.mesh.triangles(), &[[0, 1, 2], [0, 3, 1]]);
    }

    #[test]
    fn collapsed_faces_are_dropped_and_named() {
        let mesh = m(
            &[[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            &[[0, 1, 2]],
        );
        let w = weld(&mesh, WeldOptions::exact()).unwrap();
        assert_eq!(w.dropped_faces, vec![FaceId(0)]);
        assert!(w.mesh.is_empty());
        let keep = WeldOptions {
            drop_collapsed_faces: false,
            ..WeldOptions::exact()
        };
        assert_eq!(weld(&mesh, keep).unwrap().mesh.triangles(), &[[0, 0, 1]]);
    }

    #[test]
    fn bad_tolerances_are_errors() {
        let mesh = m(&[[1e30, 0.0, 0.0]], &[]);
        for t in [-1.0, f32::NAN, f32::INFINITY] {
            assert!(matches!(
                weld(&mesh, WeldOptions::within(t)),
                Err(WeldError::InvalidTolerance { .. })
            ));
        }
        assert!(matches!(
            weld(&mesh, WeldOptions::within(1e-30)),
            Err(WeldError::ToleranceTooSmall {
                vertex: VertexId(0),
                ..
            })
        ));
        // Zero tolerance is exact welding.
        assert!(weld(&mesh, WeldOptions::within(0.0)).is_ok());
    }
}
