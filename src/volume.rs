//! `gnomon volume`: build a mesh's shadow volume for one light, write it as OBJ, and print
//! silhouette and volume statistics.

use gnomon_geometry::silhouette::{Caster, Extrusion, ShadowVolume, Silhouette, VolumeLight};
use gnomon_geometry::{Mesh, MeshError};
use std::collections::HashMap;
use std::fmt;
use std::time::Instant;

/// What building one volume measured.
#[derive(Debug, Clone)]
pub struct VolumeStats {
    /// Faces, caps included.
    pub faces: usize,
    /// Faces that face the light.
    pub facing: usize,
    /// Silhouette edges (with multiplicity).
    pub silhouette_edges: usize,
    /// Closed silhouette loops, counted by walking the directed edges.
    pub loops: usize,
    /// The largest number of silhouette edges at one vertex.
    pub max_vertex_degree: usize,
    /// Triangles: sides, near cap, far cap.
    pub triangles: [usize; 3],
    /// Silhouette extraction time, microseconds.
    pub silhouette_us: f64,
    /// Extrusion time, microseconds.
    pub extrude_us: f64,
}

impl fmt::Display for VolumeStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "faces: {} ({} facing the light)",
            self.faces, self.facing
        )?;
        writeln!(
            f,
            "silhouette: {} edges in {} loops, max vertex degree {}",
            self.silhouette_edges, self.loops, self.max_vertex_degree
        )?;
        let [s, n, far] = self.triangles;
        writeln!(
            f,
            "volume: {} triangles ({s} sides, {n} near cap, {far} far cap)",
            s + n + far
        )?;
        writeln!(
            f,
            "time: silhouette {:.1} us, extrusion {:.1} us",
            self.silhouette_us, self.extrude_us
        )
    }
}

/// Builds the infinite volume for the statistics and a finite one, `view_distance` world
/// units long, as a mesh for viewing.
///
/// # Errors
/// A message for a light on or inside the caster, or a volume the OBJ writer cannot hold.
pub fn build(
    caster: &Caster,
    light: VolumeLight,
    view_distance: f32,
) -> Result<(VolumeStats, Mesh), String> {
    let mut s = Silhouette::new();
    caster
        .silhouette(light, &mut s)
        .map_err(|e| e.to_string())?;
    // Time a second, warm run: the buffers are allocated by then.
    let started = Instant::now();
    caster
        .silhouette(light, &mut s)
        .map_err(|e| e.to_string())?;
    let silhouette_us = started.elapsed().as_secs_f64() * 1e6;
    let mut v = ShadowVolume::new();
    caster
        .extrude(&s, Extrusion::Infinite, &mut v)
        .map_err(|e| e.to_string())?;
    let started = Instant::now();
    caster
        .extrude(&s, Extrusion::Infinite, &mut v)
        .map_err(|e| e.to_string())?;
    let extrude_us = started.elapsed().as_secs_f64() * 1e6;
    let triangles = [v.sides.len() / 3, v.near_cap.len() / 3, v.far_cap.len() / 3];

    let mut out: HashMap<u32, Vec<u32>> = HashMap::new();
    let mut degree: HashMap<u32, usize> = HashMap::new();
    for e in s.edges() {
        out.entry(e.from.0).or_default().push(e.to.0);
        *degree.entry(e.from.0).or_default() += 1;
        *degree.entry(e.to.0).or_default() += 1;
    }
    // Count loops by consuming the directed edges walk by walk.
    let mut loops = 0;
    let mut starts: Vec<u32> = out.keys().copied().collect();
    starts.sort_unstable();
    for start in starts {
        while out.get(&start).is_some_and(|v| !v.is_empty()) {
            let mut at = start;
            while let Some(next) = out.get_mut(&at).and_then(Vec::pop) {
                at = next;
                if at == start {
                    break;
                }
            }
            loops += 1;
        }
    }
    let stats = VolumeStats {
        faces: caster.face_count(),
        facing: s.facing().count_facing(),
        silhouette_edges: s.edges().len(),
        loops,
        max_vertex_degree: degree.values().copied().max().unwrap_or(0),
        triangles,
        silhouette_us,
        extrude_us,
    };

    caster
        .extrude(
            &s,
            Extrusion::Finite {
                distance: view_distance,
            },
            &mut v,
        )
        .map_err(|e| e.to_string())?;
    let positions = v.vertices.iter().map(|p| p.truncate()).collect();
    let tris = v
        .indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    let mesh = Mesh::new(positions, tris).map_err(|e: MeshError| e.to_string())?;
    Ok((stats, mesh))
}
