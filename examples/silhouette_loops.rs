//! Where the linear silhouette's time goes, and which pair loop suits which face order.
//!
//! For the procedural suite and the shared models, along the `random` light path of
//! `gnomon bench silhouettes`, prints ns per triangle of: the whole linear path with each
//! pair loop ([`PairLoop::Branching`], [`PairLoop::Masked`]) and with the one
//! [`Caster::new`] chose; the facing classification alone; the engine-style loop; and the
//! compute limit. Each time is the best of seven ~20 ms samples, and the two pair loops are
//! timed alternately three times each, so that drift on a shared machine hits both alike.
//! The share of twins in their own block decides the choice ([`SCATTERED_BELOW`]).
//!
//! ```sh
//! cargo run --release --example silhouette_loops
//! ```

use gnomon::bench::{EngineLoop, best_time, compute_limit, lights, standard_meshes};
use gnomon::geometry::silhouette::{
    Caster, Facing, OpenMeshPolicy, PairLoop, SCATTERED_BELOW, Silhouette,
};
use gnomon::geometry::{Mesh, ObjOptions, load_obj};
use std::hint::black_box;

fn main() -> Result<(), String> {
    let mut meshes: Vec<(String, Mesh)> = standard_meshes(false);
    let models = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/models");
    for m in [
        "fandisk",
        "rocker-arm",
        "spot",
        "stanford-bunny",
        "suzanne",
        "teapot",
    ] {
        let path = models.join(format!("{m}.obj"));
        match load_obj(&path, ObjOptions::default()) {
            Ok(import) => meshes.push((m.into(), import.mesh)),
            Err(e) => println!("SKIPPED: {}: {e}", path.display()),
        }
    }
    println!(
        "| mesh | triangles | light | twins in own block | chosen | branching | masked | classify | engine | compute | engine ÷ chosen |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, mesh) in &meshes {
        let mut caster =
            Caster::new(mesh, OpenMeshPolicy::CapHoles).map_err(|e| format!("{name}: {e}"))?;
        let chosen = caster.pair_loop();
        let tris = caster.face_count();
        let capped = Mesh::new(caster.positions().to_vec(), caster.triangles().to_vec())
            .map_err(|e| format!("{name}: {e}"))?;
        let mut engine = EngineLoop::new(&capped);
        let planes = engine.planes().to_vec();
        for kind in ["point", "directional"] {
            let path = lights(mesh, kind, "random");
            let per_tri = 1e9 / tris as f64 / path.len() as f64;
            let mut s = Silhouette::new();
            let (mut branching, mut masked) = (f64::MAX, f64::MAX);
            for _ in 0..3 {
                for (pair_loop, best) in [
                    (PairLoop::Branching, &mut branching),
                    (PairLoop::Masked, &mut masked),
                ] {
                    caster.set_pair_loop(pair_loop);
                    let t = best_time(7, || {
                        for &l in &path {
                            black_box(caster.silhouette(l, &mut s).ok());
                        }
                    });
                    *best = best.min(t);
                }
            }
            caster.set_pair_loop(chosen);
            let mut facing = Facing::new();
            let classify = best_time(7, || {
                for &l in &path {
                    black_box(caster.classify(l, &mut facing).ok());
                }
            });
            let mut edges = Vec::new();
            let engine_t = best_time(7, || {
                for &l in &path {
                    engine.extract(black_box(l), &mut edges);
                }
            });
            let mut bytes = vec![0u8; tris];
            let compute = best_time(7, || {
                for &l in &path {
                    black_box(compute_limit(
                        &planes,
                        black_box(l.homogeneous()),
                        &mut bytes,
                    ));
                }
            });
            let chosen_t = if chosen == PairLoop::Branching {
                branching
            } else {
                masked
            };
            println!(
                "| {name} | {tris} | {kind} | {:.0}% | {chosen:?} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
                100.0 * caster.twins_in_own_block(),
                branching * per_tri,
                masked * per_tri,
                classify * per_tri,
                engine_t * per_tri,
                compute * per_tri,
                engine_t / chosen_t,
            );
        }
    }
    println!(
        "\nns per triangle; a caster below {:.0}% of twins in their own block gets the masked loop.",
        100.0 * SCATTERED_BELOW
    );
    Ok(())
}
