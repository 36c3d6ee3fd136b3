//! The meshes of the built-in scene, made only from procedural generators.
//!
//! The scene model itself (instances, camera, lights) comes with the ground-truth work; this
//! is the list of meshes it is built from, so that `gnomon` without arguments has something
//! real to check.

use glam::Vec3;
use gnomon_geometry::{Mesh, procedural};

/// The built-in scene's meshes, by name: a long ground slab (grazing-angle aliasing), a torus
/// knot and spheres (curved self-shadowing), a box for stacking, and a thin post (contact
/// shadows and peter-panning).
///
/// # Panics
/// Never for these fixed parameters; the generators' validation is tested.
#[must_use]
pub fn meshes() -> Vec<(&'static str, Mesh)> {
    let ok = |r: Result<Mesh, procedural::ParameterError>| r.expect("fixed parameters are valid");
    vec![
        ("ground", ok(procedural::slab(100.0, 64, 0.5))),
        (
            "torus knot",
            ok(procedural::torus_knot(2, 3, 1.0, 0.25, 256, 24)),
        ),
        ("sphere", ok(procedural::icosphere(4, 0.75))),
        ("box", ok(procedural::cuboid(Vec3::splat(0.5), 2))),
        ("post", ok(procedural::cylinder(0.05, 0.05, 2.0, 16))),
    ]
}
