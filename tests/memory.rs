//! Heap per triangle of each CPU pipeline stage, held to bounds (BENCHMARKS.md has the
//! 10 M-triangle run). One test only: the counting allocator is process-wide, and tests
//! running beside each other would share its counts.

use gnomon::memory::CountingAllocator;

#[global_allocator]
static HEAP: CountingAllocator = CountingAllocator::new();

#[test]
fn pipeline_heap_per_triangle_stays_within_bounds() {
    // The allocator counts what it is given.
    let before = HEAP.live();
    HEAP.reset_peak();
    let block = vec![7u8; 1 << 20];
    assert!(HEAP.live() >= before + (1 << 20));
    drop(block);
    assert!(HEAP.peak() >= before + (1 << 20));

    let report = gnomon::scale::run(200_000, &HEAP).expect("the pipeline runs and checks out");
    println!("{report}");
    assert!((190_000..=210_000).contains(&report.triangles));
    let per_triangle = |name: &str| {
        let s = report
            .stages
            .iter()
            .find(|s| s.name.starts_with(name))
            .unwrap_or_else(|| panic!("no stage {name}"));
        s.retained_bytes as f64 / report.triangles as f64
    };
    // Mesh: 12 bytes per triangle of indices plus 12 per vertex (V = F/2 on a torus).
    let mesh = per_triangle("mesh");
    assert!((17.0..=19.0).contains(&mesh), "mesh {mesh} B/triangle");
    for (name, most) in [
        ("adjacency", 64.0),
        ("caster", 64.0),
        ("silhouette (linear)", 16.0),
        ("silhouette hierarchy", 96.0),
        ("shadow volume", 40.0),
    ] {
        let bytes = per_triangle(name);
        assert!(
            bytes > 0.0 && bytes <= most,
            "{name}: {bytes} B/triangle > {most}"
        );
    }
    let peak = report.peak_heap_bytes as f64 / report.triangles as f64;
    assert!(peak <= 320.0, "peak heap {peak} B/triangle");
    assert!(report.silhouette_edges > 0 && report.volume_triangles > report.triangles / 2);
}
