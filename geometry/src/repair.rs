//! Orientation repair: consistent winding per component, closed components outward.

use crate::adjacency::Adjacency;
use crate::ids::{FaceId, HalfEdgeId};
use crate::mesh::Mesh;
use std::collections::VecDeque;

/// What [`orient`] changed and what it could not fix.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct OrientationRepair {
    /// Faces whose winding was reversed.
    pub flipped_faces: usize,
    /// Groups of faces connected through two-face edges (the unit of orientation).
    pub groups: usize,
    /// Closed groups that were consistent but inward, and were reversed as a whole.
    pub turned_outward: usize,
    /// One face of each non-orientable group (a Möbius strip, a Klein bottle). These groups
    /// are left exactly as they were given.
    pub non_orientable: Vec<FaceId>,
    /// One face of each open group. Open groups are made consistent, but "outward" has no
    /// meaning for them, so the side their first face chose is kept.
    pub open_groups: Vec<FaceId>,
}

/// Makes the winding consistent within each group of faces connected through two-face
/// edges (breadth-first from the group's lowest face, which keeps its winding), then
/// reverses each closed group whose signed volume is negative, so that it faces outward.
///
/// Edges with three or more faces do not propagate orientation: there is no consistent
/// choice across a fin, so the faces on either side are oriented as separate groups.
/// Non-orientable groups are reported in [`OrientationRepair::non_orientable`] and left
/// untouched; they are never "fixed" silently.
pub fn orient(mesh: &mut Mesh) -> OrientationRepair {
    let adjacency = Adjacency::new(mesh);
    let face_count = mesh.triangle_count();
    // Per face: whether to flip it, once visited.
    let mut flip: Vec<Option<bool>> = vec![None; face_count];
    let mut repair = OrientationRepair::default();
    let mut queue = VecDeque::new();
    let mut group = Vec::new();
    let origin = mesh.volume_origin();
    for seed in 0..face_count {
        if flip[seed].is_some() {
            continue;
        }
        repair.groups += 1;
        flip[seed] = Some(false);
        queue.push_back(seed as u32);
        group.clear();
        let mut orientable = true;
        let mut closed = true;
        while let Some(f) = queue.pop_front() {
            group.push(f);
            let f_flip = flip[f as usize] == Some(true);
            for corner in 0..3 {
                let h = HalfEdgeId::new(FaceId(f), corner);
                let Some(twin) = adjacency.twin(h) else {
                    if adjacency.edge_of(h).is_some() {
                        closed = false;
                    }
                    continue;
                };
                let n = twin.face().index();
                // After flips the two half-edges must start at different vertices.
                let same_start = adjacency.source(h) == adjacency.source(twin);
                let wanted = same_start != f_flip;
                match flip[n] {
                    None => {
                        flip[n] = Some(wanted);
                        queue.push_back(n as u32);
                    }
                    Some(have) if have != wanted => orientable = false,
                    Some(_) => {}
                }
            }
        }
        if !orientable {
            repair.non_orientable.push(FaceId(seed as u32));
            for &f in &group {
                flip[f as usize] = Some(false);
            }
            continue;
        }
        if closed {
            let volume: f64 = group
                .iter()
                .map(|&f| {
                    let v = mesh.face_signed_volume(FaceId(f), origin);
                    if flip[f as usize] == Some(true) {
                        -v
                    } else {
                        v
                    }
                })
                .sum();
            if volume < 0.0 {
                repair.turned_outward += 1;
                for &f in &group {
                    let x = flip[f as usize].unwrap_or(false);
                    flip[f as usize] = Some(!x);
                }
            }
        } else {
            repair.open_groups.push(FaceId(seed as u32));
        }
    }
    for (f, x) in flip.iter().enumerate() {
        if *x == Some(true) {
            mesh.flip_face(FaceId(f as u32));
            repair.flipped_faces += 1;
        }
    }
    repair
}
