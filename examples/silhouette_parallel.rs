//! Where rayon pays for the linear silhouette, and what two cores can give at most.
//!
//! For torus knots and icospheres from 10 k to 1.3 M triangles (point lights of the
//! `random` path of `gnomon bench silhouettes`), prints ns per triangle of the linear path
//! on one thread, of `Caster::silhouette_split` (rayon, one run of faces per thread,
//! whatever the size), their ratio, and the ceiling: the bandwidth probe on two threads at
//! once against one thread (how much more the two cores stream together). Times are the
//! best of nine ~20 ms samples; `silhouette_parallel` runs the split from
//! `PARALLEL_MIN_FACES` faces and the single-threaded path below it.
//!
//! ```sh
//! cargo run --release --example silhouette_parallel
//! ```

use gnomon::bench::{best_time, lights};
use gnomon::geometry::procedural;
use gnomon::geometry::silhouette::{Caster, OpenMeshPolicy, PARALLEL_MIN_FACES, Silhouette};
use std::hint::black_box;

fn main() -> Result<(), String> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "{threads} hardware threads; silhouette_parallel splits from {PARALLEL_MIN_FACES} faces\n"
    );
    println!(
        "| mesh | triangles | linear ns/tri | split ns/tri | linear ÷ split | probe, two threads ÷ one |"
    );
    println!("|---|---|---|---|---|---|");
    let mut meshes = Vec::new();
    for (s, t) in [(500, 10), (1250, 20), (2500, 20), (5000, 20), (10000, 50)] {
        let m = procedural::torus_knot(2, 3, 1.0, 0.25, s, t).map_err(|e| e.to_string())?;
        meshes.push((format!("knot-{}k", m.triangle_count() / 1000), m));
    }
    for l in [5, 6, 7, 8] {
        let m = procedural::icosphere(l, 1.0).map_err(|e| e.to_string())?;
        meshes.push((format!("ico-{}k", m.triangle_count() / 1000), m));
    }
    for (name, mesh) in meshes {
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).map_err(|e| e.to_string())?;
        let tris = caster.face_count() as f64;
        let path = lights(&mesh, "point", "random");
        let mut s = Silhouette::new();
        let (mut linear, mut split) = (f64::MAX, f64::MAX);
        // Alternate, so that drift on a shared machine hits both alike.
        for _ in 0..3 {
            linear = linear.min(best_time(9, || {
                for &l in &path {
                    black_box(caster.silhouette(l, &mut s).ok());
                }
            }));
            split = split.min(best_time(9, || {
                for &l in &path {
                    black_box(caster.silhouette_split(l, &mut s).ok());
                }
            }));
        }
        let one = best_time(9, || {
            black_box(caster.bandwidth_probe());
        });
        let two = best_time(9, || {
            std::thread::scope(|scope| {
                let other = scope.spawn(|| black_box(caster.bandwidth_probe()));
                black_box(caster.bandwidth_probe());
                other.join().expect("the probe does not panic");
            });
        });
        let per_tri = 1e9 / tris / path.len() as f64;
        println!(
            "| {name} | {tris} | {:.2} | {:.2} | {:.2} | {:.2} |",
            linear * per_tri,
            split * per_tri,
            linear / split,
            2.0 * one / two,
        );
    }
    Ok(())
}
