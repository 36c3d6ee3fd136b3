//! The pure crates in your own engine: a mesh's silhouette and its closed shadow volume for
//! a light, with no GPU.
//!
//! Loads an OBJ (the first argument; by default the Stanford bunny from `../shared/models`,
//! or an icosphere where that is absent), prepares it once as a [`Caster`], then per light:
//! the exact silhouette, the volume (sides, near cap, far cap at infinity) as homogeneous
//! vertices and indices ready for a vertex buffer, and a check on the CPU: on a grid of
//! points behind the mesh, the volume's count (what a z-fail stencil counts) is positive
//! exactly where a shadow ray to the light hits the mesh. Exits non-zero where they
//! disagree.
//!
//! ```sh
//! cargo run --release --example silhouette_volume [FILE.obj]
//! ```

use glam::Vec3;
use gnomon::geometry::silhouette::{
    Caster, Extrusion, OpenMeshPolicy, ShadowVolume, Silhouette, VolumeLight, volume_winding_number,
};
use gnomon::geometry::{ObjOptions, load_obj, procedural};
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("silhouette_volume: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<bool, String> {
    let bunny = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/models/stanford-bunny.obj");
    let (name, mesh) = match std::env::args_os().nth(1) {
        Some(file) => {
            let import = load_obj(std::path::Path::new(&file), ObjOptions::default())
                .map_err(|e| format!("{}: {e}", file.to_string_lossy()))?;
            (file.to_string_lossy().into_owned(), import.mesh)
        }
        None if bunny.is_file() => {
            let import = load_obj(&bunny, ObjOptions::default()).map_err(|e| e.to_string())?;
            ("the Stanford bunny".to_string(), import.mesh)
        }
        None => (
            "an icosphere".to_string(),
            procedural::icosphere(5, 1.0).map_err(|e| e.to_string())?,
        ),
    };
    // Open meshes (the bunny has holes in its base) get their planar holes capped; a hole
    // that cannot be capped is an error naming it.
    let caster = Caster::new(&mesh, OpenMeshPolicy::default()).map_err(|e| e.to_string())?;
    let bounds = caster.bounds();
    let centre = bounds.center();
    let reach = bounds.diagonal_length();
    println!(
        "{name}: {} triangles, {} edges, formulation {:?}",
        caster.face_count(),
        caster.edge_count(),
        caster.formulation()
    );

    let mut silhouette = Silhouette::new();
    let mut volume = ShadowVolume::new();
    let mut ok = true;
    let lights = [
        (
            "point light above",
            VolumeLight::Point(centre + Vec3::new(0.3, 2.0, 0.4) * reach),
        ),
        (
            "point light beside",
            VolumeLight::Point(centre + Vec3::new(2.0, 0.2, 0.0) * reach),
        ),
        (
            "directional light",
            VolumeLight::Directional {
                toward_light: Vec3::new(0.3, 1.0, 0.2).normalize(),
            },
        ),
    ];
    for (label, light) in lights {
        let started = Instant::now();
        caster
            .silhouette(light, &mut silhouette)
            .map_err(|e| e.to_string())?;
        let extracted = started.elapsed();
        caster
            .extrude(&silhouette, Extrusion::Infinite, &mut volume)
            .map_err(|e| e.to_string())?;
        let extruded = started.elapsed() - extracted;
        // A grid of points on a plane behind the mesh, across the light: each is in the
        // volume (count > 0) exactly where the segment from it to the light hits the mesh,
        // tested here by brute force.
        let away = match light {
            VolumeLight::Point(p) => (centre - p).normalize(),
            VolumeLight::Directional { toward_light } => -toward_light,
        };
        let (u, v) = away.any_orthonormal_pair();
        let (mut shadowed, mut wrong) = (0, 0);
        const SIDE: i32 = 24;
        for i in 0..SIDE {
            for j in 0..SIDE {
                let s = |k: i32| (f64::from(k) + 0.5) / f64::from(SIDE) - 0.5;
                let p = centre + away * reach + (u * s(i) as f32 + v * s(j) as f32) * reach * 1.5;
                let count = volume_winding_number(&volume.vertices, &volume.indices, p);
                let hit = occluded(caster.positions(), caster.triangles(), p, light);
                shadowed += usize::from(count > 0);
                wrong += usize::from((count > 0) != hit || count < 0);
            }
        }
        println!(
            "  {label}: {} silhouette edges in {:.1} µs ({:.2} ns/triangle), volume of {} \
             triangles ({} sides, {} near cap, {} far cap) in {:.1} µs; {shadowed} of {} \
             points behind it in the volume, {wrong} disagreeing with a shadow ray",
            silhouette.edges().len(),
            extracted.as_secs_f64() * 1e6,
            extracted.as_secs_f64() * 1e9 / caster.face_count() as f64,
            volume.triangle_count(),
            volume.sides.len() / 3,
            volume.near_cap.len() / 3,
            volume.far_cap.len() / 3,
            extruded.as_secs_f64() * 1e6,
            SIDE * SIDE
        );
        ok &= wrong == 0 && shadowed > 0;
    }
    if !ok {
        eprintln!("silhouette_volume: the volume and the shadow rays disagree");
    }
    Ok(ok)
}

/// Whether the segment from `p` to the light crosses a triangle (Möller-Trumbore, f64).
fn occluded(positions: &[Vec3], triangles: &[[u32; 3]], p: Vec3, light: VolumeLight) -> bool {
    let o = p.as_dvec3();
    let (dir, t_max) = match light {
        VolumeLight::Point(l) => (l.as_dvec3() - o, 1.0),
        VolumeLight::Directional { toward_light } => (toward_light.as_dvec3(), f64::INFINITY),
    };
    triangles.iter().any(|t| {
        let [a, b, c] = t.map(|i| positions[i as usize].as_dvec3());
        let (e1, e2) = (b - a, c - a);
        let q = dir.cross(e2);
        let det = e1.dot(q);
        if det.abs() < 1e-18 {
            return false;
        }
        let s = o - a;
        let u = s.dot(q) / det;
        let r = s.cross(e1);
        let v = dir.dot(r) / det;
        let t = e2.dot(r) / det;
        u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 1e-9 && t < t_max
    })
}
