//! The headless GPU context, on whatever adapter the machine has (lavapipe in CI).
//! These tests FAIL when no adapter exists: a GPU test never passes by skipping.

use gnomon_gpu::{GpuContext, GpuError, wgpu};

fn gpu() -> GpuContext {
    match GpuContext::new_headless() {
        Ok(g) => g,
        Err(e) => panic!("no GPU context, so the GPU tests cannot run: {e}"),
    }
}

#[test]
fn a_clear_reads_back_exactly_with_row_padding() {
    let gpu = gpu();
    eprintln!("adapter: {:?}", gpu.adapter_info());
    // 67 texels * 4 bytes = 268 bytes per row: not a multiple of 256, so padding matters.
    let (width, height) = (67, 13);
    let texture = gpu
        .scoped(|device| {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("test target"),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("clear"),
            });
            {
                let _pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("clear pass"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color {
                                r: 1.0,
                                g: 0.0,
                                b: 0.2,
                                a: 1.0,
                            }),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
            }
            gpu.queue().submit([encoder.finish()]);
            texture
        })
        .expect("no validation error");
    let pixels = gpu.read_texture(&texture).expect("readback");
    assert_eq!(pixels.len(), (width * height * 4) as usize);
    for (i, px) in pixels.chunks_exact(4).enumerate() {
        // 0.2 * 255 = 51 in UNORM.
        assert_eq!(px, [255, 0, 51, 255], "texel {i}");
    }
}

#[test]
fn validation_errors_are_returned_not_ignored() {
    let gpu = gpu();
    let result = gpu.scoped(|device| {
        // MAP_READ may only be combined with COPY_DST: invalid on every adapter.
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("invalid buffer"),
            size: 16,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        })
    });
    assert!(matches!(result, Err(GpuError::Validation(_))), "{result:?}");
    // The next scope starts clean.
    assert!(gpu.scoped(|_| ()).is_ok());
    assert!(gpu.check_health().is_ok());
}
