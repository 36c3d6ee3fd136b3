//! `gnomon check`: load a mesh, weld it if asked, and report its topology.

use gnomon_geometry::{
    MeshReport, ObjError, ObjImport, ObjOptions, ReportOptions, WeldOptions, load_obj,
};
use serde_json::{Value, json};
use std::path::Path;

/// Loads `path` as OBJ, welding within `weld` world units when given (0 = exact).
///
/// # Errors
/// The import error, naming the file's line where known.
pub fn load(path: &Path, weld: Option<f32>) -> Result<ObjImport, ObjError> {
    let weld = weld.map(|d| {
        if d == 0.0 {
            WeldOptions::exact()
        } else {
            WeldOptions::within(d)
        }
    });
    load_obj(path, ObjOptions { weld })
}

/// The report as JSON: every count, flag and example list, and every boundary loop.
#[must_use]
pub fn report_json(import: &ObjImport, report: &MeshReport) -> Value {
    let ids = |v: &[u32]| Value::from(v.to_vec());
    json!({
        "vertices": report.vertex_count,
        "referenced_vertices": report.referenced_vertex_count,
        "faces": report.face_count,
        "edges": report.edge_count,
        "components": report.components,
        "closed": report.is_closed(),
        "edge_manifold": report.is_edge_manifold(),
        "vertex_manifold": report.is_vertex_manifold(),
        "oriented": report.is_oriented(),
        "euler_characteristic": report.euler_characteristic,
        "genus": report.genus(),
        "repeated_directed_edges": report.repeated_directed_edges,
        "boundary_edges": { "count": report.boundary_edges.count,
            "examples": ids(&report.boundary_edges.examples.iter().map(|e| e.0).collect::<Vec<_>>()) },
        "non_manifold_edges": { "count": report.non_manifold_edges.count,
            "examples": ids(&report.non_manifold_edges.examples.iter().map(|e| e.0).collect::<Vec<_>>()) },
        "inconsistently_wound_edges": { "count": report.inconsistently_wound_edges.count,
            "examples": ids(&report.inconsistently_wound_edges.examples.iter().map(|e| e.0).collect::<Vec<_>>()) },
        "bowtie_vertices": { "count": report.bowtie_vertices.count,
            "examples": ids(&report.bowtie_vertices.examples.iter().map(|v| v.0).collect::<Vec<_>>()) },
        "degenerate_faces": { "count": report.degenerate_faces.count,
            "examples": report.degenerate_faces.examples.iter()
                .map(|(f, d)| json!({ "face": f.0, "kind": d.to_string() })).collect::<Vec<_>>() },
        "boundary_loops": report.boundary_loops.iter().map(|l| json!({
            "closed": l.closed,
            "vertices": l.vertices.iter().map(|v| v.0).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "import": {
            "groups": import.groups,
            "polygons_triangulated": import.polygons,
            "welded_vertices": import.welded_vertices,
            "dropped_faces": import.dropped_faces,
            "warnings": import.warnings.iter().map(ToString::to_string).collect::<Vec<_>>(),
        },
    })
}

/// Analyses an imported mesh with the default report options.
#[must_use]
pub fn analyse(import: &ObjImport) -> MeshReport {
    MeshReport::new(&import.mesh, ReportOptions::default())
}
