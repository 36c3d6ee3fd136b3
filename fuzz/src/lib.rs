//! The fuzz harnesses. Each function takes the fuzzer's input, drives one input boundary of
//! gnomon, and panics only when gnomon breaks a promise: a panic inside gnomon, a volume
//! that is not closed for a closed caster, implementations that disagree, or a non-finite
//! result where the docs promise a finite one. `tests/fuzz_corpus.rs` in the root package
//! includes this file and replays the committed corpus through the same functions; each
//! function returns the deepest [`Stage`] its input reached, which the replay counts.

use arbitrary::Arbitrary;
use glam::{Vec3, Vec4};
use gnomon::geometry::silhouette::{
    Caster, Extrusion, HierarchicalSilhouette, IncrementalSilhouette, NaiveSilhouette,
    OpenMeshPolicy, ShadowVolume, Silhouette, SilhouetteHierarchy, VolumeLight,
};
use gnomon::geometry::{
    Mesh, MeshReport, ObjOptions, ReportOptions, WeldOptions, orient, parse_obj,
};
use std::collections::HashMap;

/// How far an input went: each harness returns the deepest stage it reached (the stages
/// of one harness are in order; `None` means it stopped before its first).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    /// Stopped at the input's own limits or decoding, before any gnomon code ran.
    None,
    /// `obj_import`: an OBJ file parsed into a mesh.
    ObjImported,
    /// `mesh_pipeline`: `Mesh::new` accepted the triangles.
    MeshBuilt,
    /// `mesh_pipeline`: `Caster::new` accepted the mesh under the input's policy.
    CasterBuilt,
    /// `mesh_pipeline`: the four silhouette extractors ran and agreed on the edges.
    SilhouettesCompared,
    /// `mesh_pipeline`: the volume was extruded and checked closed and finite.
    VolumeChecked,
    /// `mesh_pipeline`: that, for a closed caster with at least 8 silhouette edges (the
    /// case shadow volumes are for, not a lone triangle or a degenerate sliver).
    ClosedCasterEdges,
    /// `caps`: a loop triangulated, and the triangulation checked.
    CapTriangulated,
    /// `scene_toml`: a scene file parsed and validated.
    SceneParsed,
    /// `shadowmath`: a directional map fitted and checked finite.
    MapFitted,
    /// `shadowmath`: that, for input in a realistic range (finite and moderate, the camera
    /// outside the scene box, a usable field of view), with the warp it asked for (not a
    /// fallback to the uniform map), and four cascades fitted and checked finite.
    MapRealistic,
    /// `gltf_scene`: a glTF or GLB file read into a scene that validates.
    GltfParsed,
}

/// Bytes as an OBJ file: import must return a mesh or an error, never panic, and a mesh it
/// returns must have valid indices (checked by `Mesh::new` again).
pub fn obj_import(data: &[u8]) -> Stage {
    let mut stage = Stage::None;
    for weld in [None, Some(WeldOptions::exact())] {
        if let Ok(import) = parse_obj(data, ObjOptions { weld }) {
            let (p, t) = import.mesh.into_parts();
            Mesh::new(p, t).expect("an imported mesh is valid");
            stage = Stage::ObjImported;
        }
    }
    stage
}

/// A small mesh on an integer grid (so that shared vertices, closed shapes and exact
/// degeneracies are all likely), a light and a policy.
#[derive(Debug, Clone, Arbitrary)]
pub struct MeshInput {
    /// Vertex coordinates on a grid of step 1/4 in [-2, 2).
    pub vertices: Vec<[i8; 3]>,
    /// Triangles as indices (taken modulo the vertex count).
    pub triangles: Vec<[u8; 3]>,
    /// The light on the same grid, scaled by 4, and whether it is directional.
    pub light: [i8; 3],
    /// Directional light.
    pub directional: bool,
    /// 0 reject, 1 Doom, 2 cap.
    pub policy: u8,
}

impl MeshInput {
    /// The bytes that `arbitrary` decodes into this input (each vector element behind an
    /// odd "one more" byte, an even byte to end it, integers little-endian): how the seed
    /// corpus is written.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        for v in &self.vertices {
            out.push(1);
            out.extend(v.map(|c| c as u8));
        }
        out.push(0);
        for t in &self.triangles {
            out.push(1);
            out.extend(t);
        }
        out.push(0);
        out.extend(self.light.map(|c| c as u8));
        out.push(u8::from(self.directional));
        out.push(self.policy);
        out
    }
}

fn vertex(v: [i8; 3]) -> Vec3 {
    Vec3::new(
        f32::from(v[0] % 8),
        f32::from(v[1] % 8),
        f32::from(v[2] % 8),
    ) * 0.25
}

/// Report, repair, silhouettes (all implementations, compared) and the volume, checked for
/// closedness.
pub fn mesh_pipeline(input: &MeshInput) -> Stage {
    if input.vertices.is_empty() || input.vertices.len() > 64 || input.triangles.len() > 128 {
        return Stage::None;
    }
    let n = input.vertices.len();
    let positions: Vec<Vec3> = input.vertices.iter().map(|&v| vertex(v)).collect();
    let tris: Vec<[u32; 3]> = input
        .triangles
        .iter()
        .map(|t| t.map(|i| u32::from(i) % n as u32))
        .collect();
    let Ok(mut mesh) = Mesh::new(positions, tris) else {
        return Stage::None;
    };
    let report = MeshReport::new(&mesh, ReportOptions::default());
    let _ = report.to_string();
    let closed = report.is_closed();
    let _ = orient(&mut mesh);
    let policy = match input.policy % 3 {
        0 => OpenMeshPolicy::Reject,
        1 => OpenMeshPolicy::DoomBoundary,
        _ => OpenMeshPolicy::CapHoles,
    };
    let Ok(caster) = Caster::new(&mesh, policy) else {
        return Stage::MeshBuilt;
    };
    let l = Vec3::new(
        f32::from(input.light[0]),
        f32::from(input.light[1]),
        f32::from(input.light[2]),
    ) * 0.25;
    let light = if input.directional {
        VolumeLight::Directional { toward_light: l }
    } else {
        VolumeLight::Point(l)
    };
    let mut s = Silhouette::new();
    let linear = caster.silhouette(light, &mut s).map(|()| s.sorted_edges());
    let naive = NaiveSilhouette::new(&caster)
        .extract(&caster, light)
        .map(|mut e| {
            e.sort_unstable();
            e
        });
    let tree = SilhouetteHierarchy::new(&caster);
    let mut h = HierarchicalSilhouette::new();
    let hier = tree
        .silhouette(&caster, light, &mut h)
        .map(|()| h.sorted_edges());
    let mut inc = IncrementalSilhouette::new(&tree);
    let incremental = inc
        .update(&tree, &caster, light)
        .map(|()| inc.sorted_edges());
    // Which face a light on the surface reports may differ between paths; the outcome may not.
    assert_eq!(linear.is_ok(), naive.is_ok(), "naive vs linear outcome");
    assert_eq!(
        linear.is_ok(),
        hier.is_ok(),
        "hierarchical vs linear outcome"
    );
    assert_eq!(
        linear.is_ok(),
        incremental.is_ok(),
        "incremental vs linear outcome"
    );
    let Ok(edges) = linear else {
        return Stage::CasterBuilt;
    };
    assert_eq!(Ok(&edges), naive.as_ref(), "naive edges");
    assert_eq!(Ok(&edges), hier.as_ref(), "hierarchical edges");
    assert_eq!(Ok(&edges), incremental.as_ref(), "incremental edges");
    // Compared; from here on a failure is the volume's.
    let mut v = ShadowVolume::new();
    caster
        .extrude(&s, Extrusion::Infinite, &mut v)
        .expect("a fresh silhouette extrudes");
    // The volume is a closed chain: every directed edge matched by its reverse.
    let mut balance: HashMap<(u32, u32), i64> = HashMap::new();
    for t in v.indices.chunks_exact(3) {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            if a != b {
                *balance.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
            }
        }
    }
    assert!(balance.values().all(|&b| b == 0), "volume is not closed");
    assert!(
        v.vertices.iter().all(|p| p.is_finite()),
        "non-finite volume vertex"
    );
    if closed && edges.len() >= 8 {
        return Stage::ClosedCasterEdges;
    }
    Stage::VolumeChecked
}

/// A boundary loop for the cap triangulation.
#[derive(Debug, Clone, Arbitrary)]
pub struct LoopInput {
    /// Corners on a grid of step 1/8, with an out-of-plane wobble.
    pub corners: Vec<[i8; 3]>,
    /// Extra scale exponent, to reach tiny and huge coordinates.
    pub exponent: i8,
}

/// Caps a loop: a triangulation or an error, and a triangulation indexes the loop.
pub fn caps(input: &LoopInput) -> Stage {
    if input.corners.len() > 256 {
        return Stage::None;
    }
    let scale = 2f32.powi(i32::from(input.exponent) % 100);
    let corners: Vec<Vec3> = input
        .corners
        .iter()
        .map(|c| Vec3::new(f32::from(c[0]), f32::from(c[1]), f32::from(c[2]) * 0.01) * scale)
        .collect();
    if let Ok(tris) = gnomon::geometry::triangulate_polygon(&corners) {
        assert!(
            tris.iter().flatten().all(|&i| (i as usize) < corners.len()),
            "triangle index outside the loop"
        );
        assert_eq!(
            tris.len(),
            corners.len().saturating_sub(2),
            "a simple polygon has n - 2 triangles"
        );
        return Stage::CapTriangulated;
    }
    Stage::None
}

/// Arbitrary floats for the shadow-map math.
#[derive(Debug, Clone, Arbitrary)]
pub struct MathInput {
    /// Camera eye, target, light direction, scene box corners, slice.
    pub floats: [f32; 17],
    /// Warp and fit choice.
    pub choice: u8,
    /// Map resolution.
    pub resolution: u16,
}

impl MathInput {
    /// The bytes that `arbitrary` decodes into this input (little-endian floats by their
    /// bits, then the choice and the resolution): how the seed corpus is written.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out: Vec<u8> = self.floats.iter().flat_map(|f| f.to_le_bytes()).collect();
        out.push(self.choice);
        out.extend(self.resolution.to_le_bytes());
        out
    }
}

/// Focusing, warps, cascades and bias: an error, or finite output.
pub fn shadowmath(input: &MathInput) -> Stage {
    let mut stage = Stage::None;
    use gnomon::shadowmath::*;
    let f = &input.floats;
    let v3 = |i: usize| Vec3::new(f[i], f[i + 1], f[i + 2]);
    let projection = Projection::Perspective {
        fov_y_radians: f[15],
        aspect: 1.5,
        near: 0.1,
        far: None,
    };
    let Ok(camera) = Camera::look_at(v3(0), v3(3), Vec3::Y, projection) else {
        return Stage::None;
    };
    let scene = Aabb::new(v3(9), v3(12));
    let fit = [Fit::Scene, Fit::Tight, Fit::Stable][usize::from(input.choice % 3)];
    let warp = match (input.choice / 3) % 4 {
        0 => Warp::None,
        1 => Warp::Psm,
        2 => Warp::Lispsm {
            near_override: None,
        },
        _ => Warp::Tsm { focus: 0.5 },
    };
    let options = FocusOptions {
        fit,
        warp,
        resolution: u32::from(input.resolution),
    };
    let mut undegenerated = false;
    if let Ok(map) = fit_directional(&camera, (0.1, f[16].abs()), v3(6), &scene, options) {
        let m = map.light_clip_from_world;
        if scene.min.is_finite() && scene.max.is_finite() && scene.diagonal_length().is_finite() {
            assert!(
                m.is_finite() || !v3(0).is_finite(),
                "non-finite map for finite input"
            );
        }
        undegenerated = map.diagnostics.degenerated.is_none();
        stage = Stage::MapFitted;
    }
    let cascades = fit_cascades(
        &camera,
        (0.1, f[16].abs()),
        4,
        &SplitScheme::Practical { lambda: 0.75 },
        v3(6),
        &scene,
        options,
    );
    if stage == Stage::MapFitted && undegenerated && realistic(input) {
        if let Ok(c) = &cascades {
            assert!(
                c.maps
                    .iter()
                    .all(|m| m.map_or(true, |m| m.light_clip_from_world.is_finite())),
                "non-finite cascade for realistic input"
            );
            stage = Stage::MapRealistic;
        }
    }
    let b = bias::automatic(f[0], f[1], f[2], f[3]);
    if f[0].is_finite()
        && f[2].is_finite()
        && f[3].is_finite()
        && f[0].abs() < 1e30
        && f[2].abs() < 1e30
    {
        assert!(
            b.normal_offset_world.is_finite() && b.corner_world.is_finite(),
            "automatic bias not finite"
        );
    }
    let _ = sample_position(m4(f), v3(0));
    let _ = planar_shadow_matrix(
        Vec4::new(f[0], f[1], f[2], f[3]),
        Vec4::new(f[4], f[5], f[6], f[7]),
    );
    stage
}

/// Input in the range a renderer gives: every float finite, positions and the far plane
/// within 1e4, a field of view of 0.2 to 2.5 rad, a scene box 0.01 to 1e4 across with the
/// eye outside it, a light direction of some length and a far plane past the near one.
pub fn realistic(input: &MathInput) -> bool {
    let f = &input.floats;
    let v3 = |i: usize| Vec3::new(f[i], f[i + 1], f[i + 2]);
    let scene = gnomon::shadowmath::Aabb::new(v3(9), v3(12));
    let diagonal = scene.diagonal_length();
    f.iter().all(|x| x.is_finite() && x.abs() <= 1e4)
        && (0.2..=2.5).contains(&f[15])
        && f[16].abs() > 0.2
        && (0.01..=1e4).contains(&diagonal)
        && !scene.contains(v3(0))
        && v3(6).length() > 1e-3
        && input.resolution >= 16
}

fn m4(f: &[f32; 17]) -> glam::Mat4 {
    glam::Mat4::from_cols_slice(&f[..16])
}

/// Text as a scene file: a scene or an error message naming the problem, never a panic.
pub fn scene_toml(data: &[u8]) -> Stage {
    if let Ok(text) = std::str::from_utf8(data) {
        // Only procedural meshes (OBJ paths would touch the file system), and only small
        // integers, so that no generator is asked for millions of triangles.
        let big_integer = text
            .split(|c: char| !c.is_ascii_digit())
            .any(|run| run.len() > 2 && run.parse::<u64>().is_ok_and(|n| n > 64));
        if text.contains("obj") || big_integer || text.len() > 8192 {
            return Stage::None;
        }
        match gnomon::scene::file::parse_animated_scene(text, std::path::Path::new(".")) {
            Ok((scene, animation)) => {
                scene.validate().expect("a parsed scene validates");
                // An animation that parsed was checked against the scene: it poses it at
                // any time into a scene that validates, or names why not, never panics.
                if let Some(a) = animation {
                    let mut posed = scene.clone();
                    for t in [-1.0, 0.0, 0.5 * a.duration, a.duration, 1e6] {
                        if a.pose(&scene, t, &mut posed).is_ok() {
                            posed.validate().expect("a posed scene validates");
                        }
                        if let Some(v) = scene.views.first() {
                            let _ = a.camera(&v.camera, t);
                        }
                    }
                }
                return Stage::SceneParsed;
            }
            Err(e) => assert!(!e.to_string().is_empty(), "empty error message"),
        }
    }
    Stage::None
}

/// Bytes as a glTF or GLB file (no external buffers): a scene or a named error, never a
/// panic; a scene it returns validates.
pub fn gltf_scene(data: &[u8]) -> Stage {
    if data.len() > 1 << 16 {
        return Stage::None;
    }
    match gnomon::scene::gltf::parse_gltf(data, None) {
        Ok(import) => {
            import.scene.validate().expect("a glTF scene validates");
            assert!(!import.scene.views.is_empty() && !import.scene.lights.is_empty());
            // Its animation poses the scene at any time into one that validates, or names
            // why not.
            if let Some(a) = &import.animation {
                let mut posed = import.scene.clone();
                for t in [-1.0, 0.0, 0.5 * a.duration, a.duration, 1e6] {
                    if a.pose(&import.scene, t, &mut posed).is_ok() {
                        posed.validate().expect("a posed scene validates");
                    }
                    let _ = a.camera(&import.scene.views[0].camera, t);
                }
            }
            Stage::GltfParsed
        }
        Err(e) => {
            assert!(!e.to_string().is_empty(), "empty error message");
            Stage::None
        }
    }
}
