//! `gnomon scale`: a large procedural mesh through the whole CPU pipeline (validation,
//! adjacency, manifold report, caster, silhouette, hierarchy, shadow volume), with the heap
//! each stage keeps, its peak while building, and its time.

use crate::memory::{CountingAllocator, peak_resident_bytes};
use glam::Vec3;
use gnomon_geometry::silhouette::{
    Caster, Extrusion, HierarchicalSilhouette, OpenMeshPolicy, ShadowVolume, Silhouette,
    SilhouetteHierarchy, VolumeLight,
};
use gnomon_geometry::{Adjacency, Mesh, MeshReport, ReportOptions, procedural};
use std::fmt;
use std::time::Instant;

/// One stage of the pipeline.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage {
    /// What was built.
    pub name: &'static str,
    /// Heap bytes the result keeps.
    pub retained_bytes: usize,
    /// The most heap bytes live at once while building it, above what was live before.
    pub peak_extra_bytes: usize,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// What [`run`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleReport {
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Vertices of the mesh.
    pub vertices: usize,
    /// Silhouette edges for the test light.
    pub silhouette_edges: usize,
    /// Triangles of its shadow volume.
    pub volume_triangles: usize,
    /// The stages, in order.
    pub stages: Vec<Stage>,
    /// The most heap bytes live at once over the whole pipeline (the mesh included).
    pub peak_heap_bytes: usize,
    /// The process's peak resident set, where the system reports it.
    pub peak_resident_bytes: Option<u64>,
}

impl fmt::Display for ScaleReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const MIB: f64 = 1024.0 * 1024.0;
        writeln!(
            f,
            "torus knot: {} triangles, {} vertices; {} silhouette edges, {} volume triangles",
            self.triangles, self.vertices, self.silhouette_edges, self.volume_triangles
        )?;
        writeln!(
            f,
            "| stage | kept (MiB) | bytes/triangle | peak while building (MiB) | seconds |"
        )?;
        writeln!(f, "|---|---|---|---|---|")?;
        for s in &self.stages {
            writeln!(
                f,
                "| {} | {:.1} | {:.1} | {:.1} | {:.3} |",
                s.name,
                s.retained_bytes as f64 / MIB,
                s.retained_bytes as f64 / self.triangles as f64,
                s.peak_extra_bytes as f64 / MIB,
                s.seconds
            )?;
        }
        write!(
            f,
            "peak heap {:.1} MiB ({:.1} bytes/triangle)",
            self.peak_heap_bytes as f64 / MIB,
            self.peak_heap_bytes as f64 / self.triangles as f64
        )?;
        if let Some(rss) = self.peak_resident_bytes {
            write!(f, "; peak resident set {:.1} MiB", rss as f64 / MIB)?;
        }
        Ok(())
    }
}

/// Builds `f` and measures it against `heap`.
fn stage<T>(
    heap: &CountingAllocator,
    name: &'static str,
    stages: &mut Vec<Stage>,
    f: impl FnOnce() -> Result<T, String>,
) -> Result<T, String> {
    let before = heap.live();
    heap.reset_peak();
    let start = Instant::now();
    let value = f()?;
    let seconds = start.elapsed().as_secs_f64();
    stages.push(Stage {
        name,
        retained_bytes: heap.live().saturating_sub(before),
        peak_extra_bytes: heap.peak().saturating_sub(before),
        seconds,
    });
    Ok(value)
}

/// The torus-knot resolution closest to `triangles` (`2 * segments * tube` triangles).
fn knot_resolution(triangles: usize) -> (u32, u32) {
    let tube = ((triangles as f64 / 2.0).sqrt() / 8.0).clamp(3.0, 256.0) as u32;
    let segments = (triangles as f64 / (2.0 * f64::from(tube)))
        .round()
        .clamp(3.0, 65_536.0);
    (segments as u32, tube)
}

/// Runs the pipeline on a (2,3) torus knot of about `triangles` triangles, with a point
/// light outside it. `heap` must be the process's global allocator, or the byte counts
/// are zero.
///
/// It also checks what it built: the hierarchical silhouette equals the linear one, and the
/// volume is balanced (every directed edge is matched by its reverse).
///
/// # Errors
/// A message when a stage fails or a check does not hold.
pub fn run(triangles: usize, heap: &CountingAllocator) -> Result<ScaleReport, String> {
    let (segments, tube) = knot_resolution(triangles);
    let mut stages = Vec::new();
    let start_live = heap.live();
    let mut peak = 0usize;
    let mut track = |heap: &CountingAllocator| peak = peak.max(heap.peak() - start_live);

    let mesh: Mesh = stage(heap, "mesh (generated, validated)", &mut stages, || {
        procedural::torus_knot(2, 3, 4.0, 1.0, segments, tube).map_err(|e| e.to_string())
    })?;
    track(heap);
    {
        let adjacency = stage(heap, "adjacency", &mut stages, || Ok(Adjacency::new(&mesh)))?;
        track(heap);
        let report = stage(heap, "manifold report", &mut stages, || {
            Ok(MeshReport::with_adjacency(
                &mesh,
                &adjacency,
                ReportOptions::default(),
            ))
        })?;
        track(heap);
        if !(report.is_closed() && report.is_oriented()) {
            return Err(format!("the knot is not closed and oriented: {report}"));
        }
    }
    let caster = stage(
        heap,
        "caster (own adjacency, planes, twins)",
        &mut stages,
        || Caster::new(&mesh, OpenMeshPolicy::CapHoles).map_err(|e| e.to_string()),
    )?;
    track(heap);
    let bounds = caster.bounds();
    let light =
        VolumeLight::Point(bounds.max + (bounds.max - bounds.min) * Vec3::new(0.5, 0.8, 1.1));
    let silhouette = stage(heap, "silhouette (linear)", &mut stages, || {
        let mut s = Silhouette::new();
        caster
            .silhouette(light, &mut s)
            .map_err(|e| e.to_string())?;
        Ok(s)
    })?;
    track(heap);
    let hierarchy = stage(heap, "silhouette hierarchy", &mut stages, || {
        Ok(SilhouetteHierarchy::new(&caster))
    })?;
    track(heap);
    let hierarchical = stage(heap, "silhouette (hierarchical)", &mut stages, || {
        let mut s = HierarchicalSilhouette::new();
        hierarchy
            .silhouette(&caster, light, &mut s)
            .map_err(|e| e.to_string())?;
        Ok(s)
    })?;
    track(heap);
    let volume = stage(
        heap,
        "shadow volume (z-fail, infinite)",
        &mut stages,
        || {
            let mut v = ShadowVolume::new();
            caster
                .extrude(&silhouette, Extrusion::Infinite, &mut v)
                .map_err(|e| e.to_string())?;
            Ok(v)
        },
    )?;
    track(heap);

    if silhouette.sorted_edges() != hierarchical.sorted_edges() {
        return Err("the hierarchical silhouette differs from the linear one".into());
    }
    check_balanced(&volume)?;
    Ok(ScaleReport {
        triangles: mesh.triangle_count(),
        vertices: mesh.vertex_count(),
        silhouette_edges: silhouette.edges().len(),
        volume_triangles: volume.triangle_count(),
        stages,
        peak_heap_bytes: peak,
        peak_resident_bytes: peak_resident_bytes(),
    })
}

/// Every directed edge of the volume's triangles is matched by its reverse.
fn check_balanced(volume: &ShadowVolume) -> Result<(), String> {
    let key = |a: u32, b: u32| (u64::from(a) << 32) | u64::from(b);
    let mut forward = Vec::with_capacity(volume.indices.len());
    let mut backward = Vec::with_capacity(volume.indices.len());
    for t in volume.indices.chunks_exact(3) {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            forward.push(key(a, b));
            backward.push(key(b, a));
        }
    }
    forward.sort_unstable();
    backward.sort_unstable();
    if forward != backward {
        return Err("the shadow volume is not closed: a directed edge has no reverse".into());
    }
    Ok(())
}
