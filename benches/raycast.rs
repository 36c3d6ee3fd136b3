//! Ray casting for the ground truth: BVH build, closest hit and occlusion per core, against
//! brute force (every triangle) in the same run.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use gnomon::geometry::bvh::SceneBvh;
use gnomon::geometry::{ObjOptions, load_obj};
use gnomon::scene::builtin::{MainLight, scene};
use gnomon::shadowmath::rng::SplitMix64;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

fn rays(bvh: &SceneBvh, n: usize, seed: u64) -> Vec<(Vec3, Vec3)> {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for i in 0..bvh.triangle_count() as u32 {
        for p in bvh.triangle(i) {
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    let mut rng = SplitMix64::new(seed);
    let mut r = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
    (0..n)
        .map(|_| {
            let o = lo + (hi - lo) * r();
            let t = bvh.triangle(
                (r().x * bvh.triangle_count() as f32) as u32 % bvh.triangle_count() as u32,
            );
            (o, (t[0] + t[1] + t[2]) / 3.0 - o)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("raycast");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    let mut cases: Vec<(String, Vec<[Vec3; 3]>)> = Vec::new();
    let bunny =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/models/stanford-bunny.obj");
    if let Ok(i) = load_obj(&bunny, ObjOptions::default()) {
        let m = i.mesh;
        cases.push((
            "stanford-bunny".into(),
            m.triangles()
                .iter()
                .map(|t| t.map(|k| m.positions()[k as usize]))
                .collect(),
        ));
    }
    let s = scene(MainLight::Sun);
    let built = SceneBvh::new(&s).unwrap();
    cases.push((
        "default-scene".into(),
        (0..built.triangle_count() as u32)
            .map(|i| built.triangle(i))
            .collect(),
    ));
    for (name, tris) in cases {
        group.throughput(Throughput::Elements(tris.len() as u64));
        group.bench_function(BenchmarkId::new("build", &name), |b| {
            b.iter(|| SceneBvh::from_triangles(black_box(&tris)).unwrap());
        });
        let bvh = SceneBvh::from_triangles(&tris).unwrap();
        let rs = rays(&bvh, 4096, 1);
        group.throughput(Throughput::Elements(rs.len() as u64));
        group.bench_function(BenchmarkId::new("closest-hit", &name), |b| {
            b.iter(|| {
                rs.iter()
                    .filter(|(o, d)| bvh.closest_hit(*o, *d, 1e-4, f32::INFINITY).is_some())
                    .count()
            });
        });
        group.bench_function(BenchmarkId::new("occlusion", &name), |b| {
            b.iter(|| {
                rs.iter()
                    .filter(|(o, d)| bvh.occluded(*o, *d, 1e-4, 1.0))
                    .count()
            });
        });
        let few = &rs[..64];
        group.throughput(Throughput::Elements(few.len() as u64));
        group.bench_function(BenchmarkId::new("brute-force", &name), |b| {
            b.iter(|| {
                few.iter()
                    .filter(|(o, d)| {
                        bvh.closest_hit_brute_force(*o, *d, 1e-4, f32::INFINITY)
                            .is_some()
                    })
                    .count()
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
