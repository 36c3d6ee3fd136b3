//! GPU-compute silhouettes against the CPU's linear path, timed: icospheres of the levels
//! given (default 5: 20 480 triangles), a point light moving around each, the median of 9
//! extractions. Every GPU extraction is checked against the CPU's edges first; the example
//! exits non-zero on any difference.
//!
//! ```text
//! cargo run --release --example gpu_silhouettes -- 5 7 8
//! ```
//!
//! On a software adapter (lavapipe, llvmpipe) the "GPU" time is CPU time too, spent in the
//! driver's compute threads, plus three small read-backs per extraction.

use glam::Vec3;
use gnomon::geometry::procedural;
use gnomon::geometry::silhouette::{Caster, OpenMeshPolicy, Silhouette, VolumeLight};
use gnomon::gpu::{GpuContext, GpuSilhouettePass};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let levels: Vec<u32> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let levels = if levels.is_empty() { vec![5] } else { levels };
    let gpu = GpuContext::new_headless()?;
    println!("adapter: {}", gpu.describe());
    println!(
        "| triangles | CPU linear, ms | GPU (2 dispatches + 3 read-backs), ms | GPU ÷ CPU | faces decided on the CPU |"
    );
    println!("|---|---|---|---|---|");
    let pass = gpu.scoped(|device| GpuSilhouettePass::new(device, gpu.capabilities()))??;
    for level in levels {
        let mesh = procedural::icosphere(level, 1.0)?;
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject)?;
        let uploaded = gpu.scoped(|device| pass.upload(device, &caster))??;
        let (mut cpu, mut on_gpu) = (Silhouette::new(), Silhouette::new());
        let (mut cpu_ms, mut gpu_ms, mut unsure) = (Vec::new(), Vec::new(), 0);
        for k in 0..9 {
            let a = k as f32 * 0.7;
            let light = VolumeLight::Point(Vec3::new(3.0 * a.cos(), 1.5, 3.0 * a.sin()));
            let t = Instant::now();
            caster.silhouette(light, &mut cpu)?;
            cpu_ms.push(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            let stats = gpu.scoped(|device| {
                pass.extract(device, gpu.queue(), &uploaded, &caster, light, &mut on_gpu)
            })??;
            gpu_ms.push(t.elapsed().as_secs_f64() * 1e3);
            unsure += stats.unsure_faces;
            if on_gpu.sorted_edges() != cpu.sorted_edges() || on_gpu.facing() != cpu.facing() {
                return Err(
                    format!("level {level}, light {k}: the GPU's silhouette differs").into(),
                );
            }
        }
        let (c, g) = (median(cpu_ms), median(gpu_ms));
        println!(
            "| {} | {c:.3} | {g:.3} | {:.1}× | {unsure} |",
            caster.face_count(),
            g / c
        );
    }
    Ok(())
}
