//! Silhouette extraction and extrusion: the headline benchmark.
//!
//! Every implementation runs on the same caster and light in the same process, next to two
//! baselines: the textbook hash-map loop (`naive`) and a bandwidth probe that only streams
//! the input arrays the fast path reads (`probe`). BENCHMARKS.md reports the ratios.
//!
//! `GNOMON_BENCH_BIG=1` adds the 4M-triangle meshes.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use gnomon::geometry::silhouette::{
    Caster, Extrusion, Facing, HierarchicalSilhouette, IncrementalSilhouette, NaiveSilhouette,
    OpenMeshPolicy, ShadowVolume, Silhouette, SilhouetteHierarchy, VolumeLight,
};
use gnomon::geometry::{Mesh, ObjOptions, load_obj, procedural};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

fn meshes() -> Vec<(String, Mesh)> {
    let mut out = Vec::new();
    let big = std::env::var_os("GNOMON_BENCH_BIG").is_some();
    // Torus knots with 2 * segments * tube triangles: 10k, 100k, 1M (and 4M).
    let mut knots = vec![(500, 10), (2500, 20), (10000, 50)];
    if big {
        knots.push((20000, 100));
    }
    for (s, t) in knots {
        let m = procedural::torus_knot(2, 3, 1.0, 0.25, s, t).unwrap();
        out.push((format!("knot-{}k", m.triangle_count() / 1000), m));
    }
    // Icospheres: 20k, 328k, 1.3M (and 5.2M) triangles.
    let mut levels = vec![5, 7, 8];
    if big {
        levels.push(9);
    }
    for l in levels {
        let m = procedural::icosphere(l, 1.0).unwrap();
        out.push((format!("ico-{}k", m.triangle_count() / 1000), m));
    }
    let models = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/models");
    for name in ["spot", "fandisk", "rocker-arm", "stanford-bunny"] {
        if let Ok(i) = load_obj(models.join(format!("{name}.obj")), ObjOptions::default()) {
            out.push((name.to_string(), i.mesh));
        }
    }
    out
}

/// A point light at 3 bounding radii from the bounding-box centre, and a directional light.
fn lights(mesh: &Mesh) -> [(&'static str, VolumeLight); 2] {
    let c = mesh.bounds().unwrap().center();
    let r = mesh
        .positions()
        .iter()
        .map(|p| p.distance(c))
        .fold(0.0f32, f32::max);
    [
        (
            "point",
            VolumeLight::Point(c + Vec3::new(0.3, 1.0, 0.2).normalize() * 3.0 * r),
        ),
        (
            "directional",
            VolumeLight::Directional {
                toward_light: Vec3::new(0.3, 1.0, 0.2),
            },
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("silhouette");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    for (name, mesh) in meshes() {
        let caster = Caster::new(&mesh, OpenMeshPolicy::CapHoles).unwrap();
        let naive = (mesh.triangle_count() <= 1_500_000).then(|| NaiveSilhouette::new(&caster));
        let tree = SilhouetteHierarchy::new(&caster);
        group.throughput(Throughput::Elements(caster.face_count() as u64));
        group.bench_function(BenchmarkId::new("probe", &name), |b| {
            b.iter(|| black_box(caster.bandwidth_probe()));
        });
        for (kind, light) in lights(&mesh) {
            let id = |imp: &str| BenchmarkId::new(format!("{imp}/{kind}"), &name);
            let mut s = Silhouette::new();
            let mut facing = Facing::new();
            group.bench_function(id("classify"), |b| {
                b.iter(|| caster.classify(black_box(light), &mut facing).unwrap());
            });
            group.bench_function(id("linear"), |b| {
                b.iter(|| caster.silhouette(black_box(light), &mut s).unwrap());
            });
            group.bench_function(id("rayon"), |b| {
                b.iter(|| {
                    caster
                        .silhouette_parallel(black_box(light), &mut s)
                        .unwrap()
                });
            });
            let mut h = HierarchicalSilhouette::new();
            group.bench_function(id("hierarchical"), |b| {
                b.iter(|| tree.silhouette(&caster, black_box(light), &mut h).unwrap());
            });
            // Incremental: the light moves by 1e-3 of the mesh size each frame, back and forth.
            let mut inc = IncrementalSilhouette::new(&tree);
            let nudge = Vec3::X * 1e-3 * mesh.bounds().unwrap().diagonal_length();
            let moved = match light {
                VolumeLight::Point(p) => VolumeLight::Point(p + nudge),
                VolumeLight::Directional { toward_light } => VolumeLight::Directional {
                    toward_light: toward_light + Vec3::X * 1e-3,
                },
            };
            let mut flip = false;
            group.bench_function(id("incremental"), |b| {
                b.iter(|| {
                    flip = !flip;
                    let l = if flip { moved } else { light };
                    inc.update(&tree, &caster, black_box(l)).unwrap();
                });
            });
            if let Some(naive) = &naive {
                group.bench_function(id("naive"), |b| {
                    b.iter(|| black_box(naive.extract(&caster, black_box(light)).unwrap()));
                });
            }
            caster.silhouette(light, &mut s).unwrap();
            let mut v = ShadowVolume::new();
            group.bench_function(id("extrude"), |b| {
                b.iter(|| caster.extrude(&s, Extrusion::Infinite, &mut v).unwrap());
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
