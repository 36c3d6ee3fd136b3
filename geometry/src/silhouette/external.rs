//! Silhouettes classified elsewhere: the data a GPU pass needs to run the same `f32` facing
//! filter as [`Caster::silhouette`], and the two CPU steps around it, the exact decision of
//! the faces the filter left unsure and the edges the fast pair loop does not see
//! (boundary edges under Doom's rule, multiplicity edges). With them, a GPU classification
//! gives exactly the CPU's facing bits and edges.

use super::caster::Caster;
use super::extract::{DirectedEdge, Silhouette, VolumeError};
use super::light::{VolumeLight, coplanar_point_in_triangle, plane_side};
use crate::ids::FaceId;

/// A caster's arrays as a facing filter on another processor reads them, face `f` at index
/// `f`: `[nx, ny, nz, d]` of its plane (the light `(x, w)` faces it when
/// `n·x - d w > 0`), the plane's construction error `sigma` per unit of `|x|₁ + |w|`, its
/// vertex ids, and per half-edge `3f + i` (the edge from vertex `i` to `i + 1`) the face
/// across it, or `f` itself where the edge is a boundary or multiplicity edge.
#[derive(Debug, Clone, Copy)]
pub struct FilterArrays<'a> {
    /// The plane normals' x.
    pub nx: &'a [f32],
    /// The plane normals' y.
    pub ny: &'a [f32],
    /// The plane normals' z.
    pub nz: &'a [f32],
    /// The planes' offsets.
    pub d: &'a [f32],
    /// The planes' error bounds.
    pub sigma: &'a [f32],
    /// The triangles.
    pub triangles: &'a [[u32; 3]],
    /// The face across each half-edge.
    pub twins: &'a [u32],
}

impl Caster {
    /// The arrays of the facing filter and of the fast pair loop.
    #[must_use]
    pub fn filter_arrays(&self) -> FilterArrays<'_> {
        FilterArrays {
            nx: &self.planes.nx,
            ny: &self.planes.ny,
            nz: &self.planes.nz,
            d: &self.planes.d,
            sigma: &self.planes.sigma,
            triangles: &self.triangles,
            twins: &self.twins,
        }
    }

    /// Decides exactly ([`plane_side`]) the faces whose bit is set in `unsure` (32 faces
    /// per word, face `f` at bit `f % 32` of word `f / 32`), setting their bits in `front`
    /// where they face the light, and checks what [`Caster::classify`] checks: a point
    /// light on a face, or inside a closed caster. Returns how many faces it decided. An
    /// outside filter must only set `front` for faces it is sure of, and flag the rest.
    ///
    /// # Errors
    /// As [`Caster::classify`]; [`VolumeError::SilhouetteMismatch`] when the word counts
    /// are not the caster's.
    pub fn decide_unsure(
        &self,
        light: VolumeLight,
        front: &mut [u32],
        unsure: &[u32],
    ) -> Result<usize, VolumeError> {
        let light = light.validate()?;
        let words = self.triangles.len().div_ceil(32);
        if front.len() != words || unsure.len() != words {
            return Err(VolumeError::SilhouetteMismatch);
        }
        let mut decided = 0;
        let mut touching: Option<FaceId> = None;
        for (w, &word) in unsure.iter().enumerate() {
            let mut m = word;
            while m != 0 {
                let j = m.trailing_zeros() as usize;
                m &= m - 1;
                let f = 32 * w + j;
                if f >= self.triangles.len() {
                    return Err(VolumeError::SilhouetteMismatch);
                }
                decided += 1;
                let [a, b, c] = self.triangles[f].map(|i| self.positions[i as usize]);
                let side = plane_side(a, b, c, light);
                if side > 0.0 {
                    front[w] |= 1 << j;
                } else {
                    front[w] &= !(1 << j);
                    if side == 0.0
                        && touching.is_none()
                        && let VolumeLight::Point(p) = light
                        && coplanar_point_in_triangle(a, b, c, p)
                    {
                        touching = Some(FaceId(f as u32));
                    }
                }
            }
        }
        if let Some(face) = touching {
            return Err(VolumeError::LightOnSurface { face });
        }
        self.check_inside(light)?;
        Ok(decided)
    }

    /// Fills `out` with the silhouette whose facing bits are `front` (32 faces per word,
    /// after [`decide_unsure`](Self::decide_unsure)) and whose manifold-pair edges are
    /// `pairs` (each light-facing face's edges whose twin is dark, from vertex `i` to
    /// `i + 1`, in any order), adding the boundary and multiplicity edges on the CPU as
    /// [`Caster::silhouette`] does. The result extrudes like any silhouette.
    ///
    /// # Errors
    /// [`VolumeError::SilhouetteMismatch`] when the word count is not the caster's, a bit
    /// past the last face is set, an edge names a vertex out of range, or there are more
    /// edges than the caster can have.
    pub fn silhouette_from_pairs(
        &self,
        light: VolumeLight,
        front: &[u32],
        pairs: &[DirectedEdge],
        out: &mut Silhouette,
    ) -> Result<(), VolumeError> {
        let light = light.validate()?;
        let faces = self.triangles.len();
        if front.len() != faces.div_ceil(32) {
            return Err(VolumeError::SilhouetteMismatch);
        }
        if let Some(&last) = front.last()
            && !faces.is_multiple_of(32)
            && last >> (faces % 32) != 0
        {
            return Err(VolumeError::SilhouetteMismatch);
        }
        let vertices = self.positions.len() as u32;
        if pairs.len() > self.pair_count
            || pairs
                .iter()
                .any(|e| e.from.0 >= vertices || e.to.0 >= vertices)
        {
            return Err(VolumeError::SilhouetteMismatch);
        }
        out.prepare(self);
        out.facing.reset(faces);
        for (w, &word) in front.iter().enumerate() {
            out.facing.words[w / 2] |= u64::from(word) << (32 * (w % 2));
        }
        out.storage[..pairs.len()].copy_from_slice(pairs);
        let mut len = pairs.len();
        let words = std::mem::take(&mut out.facing.words);
        self.collect_rest(&words, &mut out.storage, &mut len);
        out.facing.words = words;
        out.len = len;
        out.light = Some(light);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::procedural;
    use crate::silhouette::{Facing, OpenMeshPolicy};
    use glam::Vec3;

    /// An outside classification that is unsure of every face, then the pair loop over
    /// the decided bits: the same facing and edges as the CPU's own path, on a closed and
    /// an open (Doom's rule) caster.
    #[test]
    fn an_all_unsure_filter_gives_the_cpu_silhouette() {
        let closed = procedural::icosphere(2, 1.0).unwrap();
        let mut triangles = closed.triangles().to_vec();
        triangles.truncate(triangles.len() - 7);
        let open = crate::Mesh::new(closed.positions().to_vec(), triangles).unwrap();
        for (mesh, policy) in [
            (closed, OpenMeshPolicy::Reject),
            (open, OpenMeshPolicy::DoomBoundary),
        ] {
            let caster = Caster::new(&mesh, policy).unwrap();
            let arrays = caster.filter_arrays();
            let faces = arrays.triangles.len();
            for light in [
                VolumeLight::Point(Vec3::new(0.3, 4.0, -0.2)),
                VolumeLight::Directional {
                    toward_light: Vec3::new(-0.4, 1.0, 0.3),
                },
            ] {
                let mut front = vec![0u32; faces.div_ceil(32)];
                let mut unsure = vec![0u32; faces.div_ceil(32)];
                for f in 0..faces {
                    unsure[f / 32] |= 1 << (f % 32);
                }
                assert_eq!(
                    caster.decide_unsure(light, &mut front, &unsure).unwrap(),
                    faces
                );
                let bit = |f: usize| front[f / 32] >> (f % 32) & 1 == 1;
                let mut pairs = Vec::new();
                for f in (0..faces).filter(|&f| bit(f)) {
                    let t = arrays.triangles[f];
                    for i in 0..3 {
                        if !bit(arrays.twins[3 * f + i] as usize) {
                            pairs.push(DirectedEdge {
                                from: crate::ids::VertexId(t[i]),
                                to: crate::ids::VertexId(t[(i + 1) % 3]),
                            });
                        }
                    }
                }
                let mut outside = Silhouette::new();
                caster
                    .silhouette_from_pairs(light, &front, &pairs, &mut outside)
                    .unwrap();
                let mut cpu = Silhouette::new();
                caster.silhouette(light, &mut cpu).unwrap();
                assert_eq!(outside.facing(), cpu.facing());
                assert_eq!(outside.sorted_edges(), cpu.sorted_edges());
                // Shapes that cannot be this caster's are refused.
                assert!(
                    caster
                        .silhouette_from_pairs(light, &front[1..], &pairs, &mut outside)
                        .is_err()
                );
            }
        }
    }

    /// Word counts that are not the caster's, for either array alone, or an unsure bit
    /// past the last face, are refused as a mismatch, not read out of range.
    #[test]
    fn decide_unsure_refuses_shapes_that_are_not_the_casters() {
        let mesh = procedural::icosphere(1, 1.0).unwrap();
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let faces = caster.face_count();
        assert_ne!(faces % 32, 0);
        let words = faces.div_ceil(32);
        let light = VolumeLight::Point(Vec3::new(0.0, 3.0, 0.0));
        let mismatch = Err(VolumeError::SilhouetteMismatch);
        let (mut front, unsure) = (vec![0u32; words], vec![0u32; words]);
        let mut short = vec![0u32; words - 1];
        assert_eq!(caster.decide_unsure(light, &mut short, &unsure), mismatch);
        assert_eq!(
            caster.decide_unsure(light, &mut front, &unsure[1..]),
            mismatch
        );
        let mut past = unsure.clone();
        past[words - 1] = 1 << (faces % 32);
        assert_eq!(caster.decide_unsure(light, &mut front, &past), mismatch);
        assert_eq!(caster.decide_unsure(light, &mut front, &unsure), Ok(0));
    }

    /// Every face unsure, `front` starting with every face's bit set (the decisions must clear
    /// as well as set), and lights that lie in face planes (a face in the light's plane
    /// does not face it): the decided bits are [`Caster::classify`]'s.
    #[test]
    fn decided_bits_are_the_cpu_facing_whatever_front_held() {
        let mesh = procedural::cuboid(Vec3::ONE, 3).unwrap();
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let faces = caster.face_count();
        let words = faces.div_ceil(32);
        let mut unsure = vec![0u32; words];
        for f in 0..faces {
            unsure[f / 32] |= 1 << (f % 32);
        }
        let mut in_plane = 0;
        for light in [
            VolumeLight::Directional {
                toward_light: Vec3::X,
            },
            VolumeLight::Directional {
                toward_light: Vec3::new(1.0, 1.0, 0.0),
            },
            VolumeLight::Point(Vec3::new(3.0, 1.0, 0.5)),
            VolumeLight::Point(Vec3::new(2.5, 1.0, 1.0)),
        ] {
            let mut front = unsure.clone();
            assert_eq!(caster.decide_unsure(light, &mut front, &unsure), Ok(faces));
            let mut facing = Facing::new();
            caster.classify(light, &mut facing).unwrap();
            let cpu: Vec<u32> = facing
                .words()
                .iter()
                .flat_map(|&w| [w as u32, (w >> 32) as u32])
                .take(words)
                .collect();
            assert_eq!(front, cpu, "{light:?}");
            in_plane += (0..faces)
                .filter(|&f| {
                    let [a, b, c] = caster.triangles[f].map(|i| caster.positions[i as usize]);
                    plane_side(a, b, c, light) == 0.0
                })
                .count();
        }
        assert!(in_plane > 0);
    }

    /// `silhouette_from_pairs` takes up to one edge per manifold pair, and refuses more, a
    /// set bit past the last face, and an edge with either end out of range.
    #[test]
    fn silhouette_from_pairs_refuses_what_cannot_be_the_casters() {
        let mesh = procedural::icosphere(1, 1.0).unwrap();
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let faces = caster.face_count();
        assert_ne!(faces % 32, 0);
        let words = faces.div_ceil(32);
        let light = VolumeLight::Point(Vec3::new(0.0, 3.0, 0.0));
        let mismatch = Err(VolumeError::SilhouetteMismatch);
        let edge = |from: u32, to: u32| DirectedEdge {
            from: crate::ids::VertexId(from),
            to: crate::ids::VertexId(to),
        };
        let front = vec![0u32; words];
        let mut out = Silhouette::new();
        let full = vec![edge(0, 1); caster.edge_count()];
        assert_eq!(
            caster.silhouette_from_pairs(light, &front, &full, &mut out),
            Ok(())
        );
        assert_eq!(out.edges().len(), full.len());
        let mut more = full.clone();
        more.push(edge(0, 1));
        assert_eq!(
            caster.silhouette_from_pairs(light, &front, &more, &mut out),
            mismatch
        );
        let mut past = front.clone();
        past[words - 1] = 1 << (faces % 32);
        assert_eq!(
            caster.silhouette_from_pairs(light, &past, &[], &mut out),
            mismatch
        );
        let v = caster.positions.len() as u32;
        for bad in [edge(v, 0), edge(0, v)] {
            assert_eq!(
                caster.silhouette_from_pairs(light, &front, &[bad], &mut out),
                mismatch
            );
        }
    }
}
