//! Shadow-volume extrusion: side quads from the silhouette, and the two caps for z-fail.

use super::caster::{CapFormulation, Caster};
use super::extract::{Silhouette, VolumeError};
use super::light::VolumeLight;
use glam::{Vec3, Vec4};
use std::ops::Range;

/// How far the volume reaches.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Extrusion {
    /// To infinity: far vertices are points at infinity, `(P - L, 0)` for a point light.
    /// Draw with an infinite-far projection or with depth clamping. A directional light's
    /// far vertices all coincide, so its sides are triangles and it needs no far cap.
    #[default]
    Infinite,
    /// A finite distance (world units) beyond each vertex, away from the light, for
    /// renderers without an infinite projection. Shadows end there.
    Finite {
        /// World units from each vertex to its far copy.
        distance: f32,
    },
}

/// A shadow volume: homogeneous vertices and one index buffer split into ranges.
///
/// Vertex layout: the caster's `V` vertices as `(P, 1)` first, then their far copies in
/// the same order (`V` of them), or one shared point at infinity for an infinitely
/// extruded directional light. Triangles wind counter-clockwise seen from outside the
/// volume.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ShadowVolume {
    /// Homogeneous positions: `w = 1` near the caster, `w = 0` at infinity.
    pub vertices: Vec<Vec4>,
    /// Triangles: the sides, then the near cap, then the far cap.
    pub indices: Vec<u32>,
    /// The side quads (two triangles per silhouette edge) or triangles (one per edge for an
    /// infinitely extruded directional light). z-pass draws these only.
    pub sides: Range<usize>,
    /// The near cap: the light-facing faces (or the reversed dark faces for an open caster,
    /// see [`CapFormulation`]).
    pub near_cap: Range<usize>,
    /// The far cap: the dark faces pushed away from the light. Empty for an infinitely
    /// extruded directional light.
    pub far_cap: Range<usize>,
}

impl ShadowVolume {
    /// Empty buffers, reused by [`Caster::extrude`].
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// What z-pass draws: the sides.
    #[must_use]
    pub fn z_pass_indices(&self) -> &[u32] {
        &self.indices[self.sides.clone()]
    }

    /// What z-fail draws: sides and both caps, the whole closed volume.
    #[must_use]
    pub fn z_fail_indices(&self) -> &[u32] {
        &self.indices
    }

    /// The number of triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

impl Caster {
    /// Builds the shadow volume of `silhouette` (extracted from this caster) into `out`,
    /// reusing its buffers.
    ///
    /// Side quads are split along the diagonal from the lower vertex id's near copy, so two
    /// casters sharing an edge give identical triangles and no cracks.
    ///
    /// # Errors
    /// [`VolumeError::SilhouetteMismatch`] when `silhouette` was not extracted from this
    /// caster (or its extraction failed); [`VolumeError::Light`] for a finite distance that
    /// is not positive and finite.
    pub fn extrude(
        &self,
        silhouette: &Silhouette,
        extrusion: Extrusion,
        out: &mut ShadowVolume,
    ) -> Result<(), VolumeError> {
        let Some(light) = silhouette.light() else {
            return Err(VolumeError::SilhouetteMismatch);
        };
        if silhouette.facing().len() != self.face_count() {
            return Err(VolumeError::SilhouetteMismatch);
        }
        if let Extrusion::Finite { distance } = extrusion
            && !(distance.is_finite() && distance > 0.0)
        {
            return Err(VolumeError::BadExtrusion { distance });
        }
        let v = self.positions.len();
        let v32 = v as u32;
        out.vertices.clear();
        out.indices.clear();
        out.vertices
            .extend(self.positions.iter().map(|p| p.extend(1.0)));
        let apex = matches!(
            (light, extrusion),
            (VolumeLight::Directional { .. }, Extrusion::Infinite)
        );
        match (light, extrusion) {
            (VolumeLight::Point(l), Extrusion::Infinite) => {
                out.vertices
                    .extend(self.positions.iter().map(|&p| (p - l).extend(0.0)));
            }
            (VolumeLight::Directional { toward_light }, Extrusion::Infinite) => {
                out.vertices.push((-toward_light).extend(0.0));
            }
            (VolumeLight::Point(l), Extrusion::Finite { distance }) => {
                out.vertices.extend(
                    self.positions
                        .iter()
                        .map(|&p| (p + (p - l).normalize_or_zero() * distance).extend(1.0)),
                );
            }
            (VolumeLight::Directional { toward_light }, Extrusion::Finite { distance }) => {
                let away: Vec3 = -toward_light.normalize();
                out.vertices.extend(
                    self.positions
                        .iter()
                        .map(|&p| (p + away * distance).extend(1.0)),
                );
            }
        }

        // Sides.
        let edges = silhouette.edges();
        if apex {
            out.indices.reserve(edges.len() * 3);
            for e in edges {
                out.indices.extend([e.to.0, e.from.0, v32]);
            }
        } else {
            out.indices.reserve(edges.len() * 6);
            for e in edges {
                let (a, b) = (e.from.0, e.to.0);
                let (af, bf) = (a + v32, b + v32);
                if a < b {
                    out.indices.extend([b, a, bf, a, af, bf]);
                } else {
                    out.indices.extend([b, a, af, b, af, bf]);
                }
            }
        }
        out.sides = 0..out.indices.len();

        // Caps.
        let words = silhouette.facing().words();
        let facing_count = silhouette.facing().count_facing();
        let dark_count = self.face_count() - facing_count;
        let near_faces = match self.formulation {
            CapFormulation::LightFacing => facing_count,
            CapFormulation::DarkFaces => dark_count,
        };
        let far_faces = if apex { 0 } else { dark_count };
        // Size the index buffer once and fill both caps in one pass over the facing words,
        // visiting only the faces each cap takes.
        let near_start = out.indices.len();
        let far_start = near_start + 3 * near_faces;
        out.indices.resize(far_start + 3 * far_faces, 0);
        let (near_slice, far_slice) = out.indices[near_start..].split_at_mut(3 * near_faces);
        let (mut n, mut f) = (0usize, 0usize);
        let faces = self.triangles.len();
        for (w, &word) in words.iter().enumerate() {
            let base = w * 64;
            let valid = if faces - base >= 64 {
                u64::MAX
            } else {
                (1u64 << (faces - base)) - 1
            };
            let (lit, dark) = (word, !word & valid);
            let near_bits = match self.formulation {
                CapFormulation::LightFacing => lit,
                CapFormulation::DarkFaces => dark,
            };
            let mut m = near_bits;
            while m != 0 {
                let t = self.triangles[base + m.trailing_zeros() as usize];
                m &= m - 1;
                let t = match self.formulation {
                    CapFormulation::LightFacing => t,
                    CapFormulation::DarkFaces => [t[0], t[2], t[1]],
                };
                near_slice[n..n + 3].copy_from_slice(&t);
                n += 3;
            }
            if !apex {
                let mut m = dark;
                while m != 0 {
                    let t = self.triangles[base + m.trailing_zeros() as usize];
                    m &= m - 1;
                    far_slice[f..f + 3].copy_from_slice(&t.map(|i| i + v32));
                    f += 3;
                }
            }
        }
        debug_assert!(n == near_slice.len() && f == far_slice.len(), "cap counts");
        out.near_cap = near_start..far_start;
        out.far_cap = far_start..out.indices.len();
        debug_assert!(
            out.vertices.len() == if apex { v + 1 } else { 2 * v },
            "vertex layout"
        );
        Ok(())
    }
}
