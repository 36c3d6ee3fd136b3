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
        out.indices
            .reserve(3 * (near_faces + if apex { 0 } else { dark_count }));
        let start = out.indices.len();
        for (f, t) in self.triangles.iter().enumerate() {
            let lit = (words[f >> 6] >> (f & 63)) & 1 == 1;
            match (self.formulation, lit) {
                (CapFormulation::LightFacing, true) => out.indices.extend(*t),
                (CapFormulation::DarkFaces, false) => out.indices.extend([t[0], t[2], t[1]]),
                _ => {}
            }
        }
        out.near_cap = start..out.indices.len();
        let start = out.indices.len();
        if !apex {
            for (f, t) in self.triangles.iter().enumerate() {
                if (words[f >> 6] >> (f & 63)) & 1 == 0 {
                    out.indices.extend(t.map(|i| i + v32));
                }
            }
        }
        out.far_cap = start..out.indices.len();
        debug_assert!(
            out.vertices.len() == if apex { v + 1 } else { 2 * v },
            "vertex layout"
        );
        Ok(())
    }
}
