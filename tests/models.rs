//! The shared real meshes, checked against their measured topology
//! (`../shared/models/README.md`), as indexed in the file, without welding.

mod support;

use gnomon::geometry::{MeshReport, ObjOptions, ReportOptions, load_obj};
use std::path::PathBuf;

fn models_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/models");
    dir.is_dir().then_some(dir)
}

struct Expected {
    file: &'static str,
    triangles: usize,
    vertices: usize,
    referenced: usize,
    closed: bool,
    edge_manifold: bool,
    components: usize,
    euler: i64,
}

const TABLE: [Expected; 6] = [
    Expected {
        file: "spot.obj",
        triangles: 5856,
        vertices: 2930,
        referenced: 2930,
        closed: true,
        edge_manifold: true,
        components: 1,
        euler: 2,
    },
    Expected {
        file: "fandisk.obj",
        triangles: 12946,
        vertices: 6475,
        referenced: 6475,
        closed: true,
        edge_manifold: true,
        components: 1,
        euler: 2,
    },
    Expected {
        file: "rocker-arm.obj",
        triangles: 20088,
        vertices: 10044,
        referenced: 10044,
        closed: true,
        edge_manifold: true,
        components: 1,
        euler: 0,
    },
    Expected {
        file: "stanford-bunny.obj",
        triangles: 69451,
        vertices: 35947,
        referenced: 34834,
        closed: false,
        edge_manifold: true,
        components: 1,
        euler: -3,
    },
    Expected {
        file: "suzanne.obj",
        triangles: 968,
        vertices: 507,
        referenced: 507,
        closed: false,
        edge_manifold: false,
        components: 4,
        euler: 3,
    },
    Expected {
        file: "teapot.obj",
        triangles: 6320,
        vertices: 3644,
        referenced: 3644,
        closed: false,
        edge_manifold: true,
        components: 19,
        euler: -34,
    },
];

#[test]
fn reports_agree_with_the_measured_topology_table() {
    // Every model in the table, or a counted skip (a failure under CI=true).
    if TABLE.iter().any(|e| support::model(e.file).is_none()) {
        return;
    }
    let dir = models_dir().expect("the models are there");
    for e in &TABLE {
        let import = load_obj(dir.join(e.file), ObjOptions::default())
            .unwrap_or_else(|err| panic!("{}: {err}", e.file));
        let r = MeshReport::new(&import.mesh, ReportOptions::default());
        let name = e.file;
        assert_eq!(r.face_count, e.triangles, "{name} triangles");
        assert_eq!(r.vertex_count, e.vertices, "{name} vertices");
        assert_eq!(
            r.referenced_vertex_count, e.referenced,
            "{name} referenced vertices"
        );
        assert_eq!(r.is_closed(), e.closed, "{name} closed\n{r}");
        assert_eq!(
            r.is_edge_manifold(),
            e.edge_manifold,
            "{name} edge-manifold\n{r}"
        );
        assert_eq!(r.components, e.components, "{name} components\n{r}");
        assert_eq!(
            r.euler_characteristic, e.euler,
            "{name} Euler characteristic\n{r}"
        );
        if e.closed {
            assert!(r.is_oriented() && r.is_vertex_manifold(), "{name}\n{r}");
            assert_eq!(r.genus(), Some(((2 - e.euler) / 2) as u64), "{name} genus");
        }
    }
}

#[test]
fn the_finer_defects_match_the_independent_tools() {
    // The three models it reads, or a counted skip (a failure under CI=true).
    if ["suzanne.obj", "teapot.obj", "stanford-bunny.obj"]
        .iter()
        .any(|f| support::model(f).is_none())
    {
        return;
    }
    let dir = models_dir().expect("the models are there");
    let report = |f: &str| {
        MeshReport::new(
            &load_obj(dir.join(f), ObjOptions::default()).unwrap().mesh,
            ReportOptions::default(),
        )
    };
    // suzanne: 1 edge with more than 2 faces, 2 directed edges used twice (trimesh).
    let s = report("suzanne.obj");
    assert_eq!(s.non_manifold_edges.count, 1);
    assert_eq!(s.repeated_directed_edges, 2);
    // teapot: 38 non-manifold vertices (libigl), consistently wound.
    let t = report("teapot.obj");
    assert_eq!(t.bowtie_vertices.count, 38);
    assert!(t.is_oriented());
    // bunny: open, consistently wound, every boundary chain closes.
    let b = report("stanford-bunny.obj");
    assert!(b.is_oriented() && b.is_vertex_manifold());
    assert!(!b.boundary_loops.is_empty());
    assert!(b.boundary_loops.iter().all(|l| l.closed));
    let loop_edges: usize = b.boundary_loops.iter().map(|l| l.half_edges.len()).sum();
    assert_eq!(loop_edges, b.boundary_edges.count);
}
