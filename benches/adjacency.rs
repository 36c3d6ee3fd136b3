//! Adjacency build throughput against the textbook baseline, in the same run:
//! a `HashMap<(u32, u32), Vec<face>>` keyed by the sorted vertex pair.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use gnomon::geometry::{Adjacency, Mesh, ObjOptions, load_obj, procedural};
use std::collections::HashMap;
use std::hint::black_box;
use std::path::PathBuf;

fn naive(mesh: &Mesh) -> HashMap<(u32, u32), Vec<u32>> {
    let mut edges: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    for (f, t) in mesh.triangles().iter().enumerate() {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            edges
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push(f as u32);
        }
    }
    edges
}

fn meshes() -> Vec<(String, Mesh)> {
    let mut out: Vec<(String, Mesh)> = [(100, 50), (500, 100), (1000, 500)]
        .iter()
        .map(|&(s, t)| {
            let m = procedural::torus(2.0, 0.5, s, t).unwrap();
            (format!("torus-{}k", m.triangle_count() / 1000), m)
        })
        .collect();
    let models = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/models");
    for name in ["stanford-bunny", "rocker-arm"] {
        if let Ok(i) = load_obj(models.join(format!("{name}.obj")), ObjOptions::default()) {
            out.push((name.to_string(), i.mesh));
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("adjacency");
    group.sample_size(10);
    for (name, mesh) in meshes() {
        group.throughput(Throughput::Elements(mesh.triangle_count() as u64));
        group.bench_with_input(BenchmarkId::new("gnomon", &name), &mesh, |b, m| {
            b.iter(|| black_box(Adjacency::new(black_box(m))));
        });
        group.bench_with_input(BenchmarkId::new("naive-hashmap", &name), &mesh, |b, m| {
            b.iter(|| black_box(naive(black_box(m))));
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
