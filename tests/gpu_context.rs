//! The headless GPU context, on whatever adapter the machine has (lavapipe in CI).
//! These tests FAIL when no adapter exists: a GPU test never passes by skipping.

mod support;

use gnomon_gpu::{GpuError, wgpu};

#[test]
fn a_clear_reads_back_exactly_with_row_padding() {
    let gpu = gpu!();
    eprintln!("adapter: {:?}", gpu.adapter_info());
    // 67 texels * 4 bytes = 268 bytes per row: not a multiple of 256, so padding matters.
    let (width, height) = (67, 13);
    let texture = gpu
        .scoped(|device| {
            let texture = gnomon_gpu::render_target(
                device,
                "test target",
                (width, height),
                wgpu::TextureFormat::Rgba8Unorm,
                wgpu::TextureUsages::COPY_SRC,
            );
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
    let gpu = gpu!();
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

/// The backend `WGPU_BACKEND` names, if it names exactly one.
fn requested_backend() -> Option<wgpu::Backend> {
    match std::env::var("WGPU_BACKEND").ok()?.to_lowercase().as_str() {
        "vulkan" | "vk" => Some(wgpu::Backend::Vulkan),
        "gl" | "gles" | "opengl" => Some(wgpu::Backend::Gl),
        "metal" | "mtl" => Some(wgpu::Backend::Metal),
        "dx12" | "d3d12" => Some(wgpu::Backend::Dx12),
        _ => None,
    }
}

#[test]
fn the_backend_asked_for_is_the_backend_used() {
    // CI runs the GPU tests once per backend: this is what makes each run a real run on
    // that backend, not a second run on whichever adapter ranks first.
    let gpu = gpu!();
    let info = gpu.adapter_info();
    eprintln!("{} / {}", gpu.describe(), gpu.capabilities());
    assert!(gpu.describe().contains(info.backend.to_str()));
    if let Some(wanted) = requested_backend() {
        assert_eq!(info.backend, wanted, "WGPU_BACKEND asked for {wanted:?}");
    }
    assert_eq!(gpu.capabilities().backend, info.backend);
}

#[test]
fn the_visibility_format_is_renderable_and_reads_back_as_f32() {
    let gpu = gpu!();
    let format = gpu.capabilities().visibility_format;
    assert!(gnomon_gpu::VISIBILITY_FORMATS.contains(&format));
    // Values every format holds exactly, and one that only the float formats keep.
    let exact = [0.0, 1.0, 0.5, 0.25];
    for value in exact
        .into_iter()
        .chain(gpu.capabilities().visibility_is_float().then_some(3.0))
    {
        let texture = gpu
            .scoped(|device| {
                let texture = gnomon_gpu::render_target(
                    device,
                    "test visibility",
                    (9, 3),
                    format,
                    wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING,
                );
                let mut encoder = device.create_command_encoder(&Default::default());
                gnomon_gpu::clear_target(
                    &mut encoder,
                    &texture.create_view(&Default::default()),
                    value,
                );
                gpu.queue().submit([encoder.finish()]);
                texture
            })
            .expect("no validation error");
        let read = gpu.read_f32_texture(&texture).expect("readback");
        assert_eq!(read.len(), 27);
        // R8Unorm stores 0.5 and 0.25 as 128/255 and 64/255.
        let tolerance = if format == wgpu::TextureFormat::R8Unorm {
            0.5 / 255.0
        } else {
            0.0
        };
        for v in read {
            assert!(
                (f64::from(v) - value).abs() <= tolerance,
                "{format:?}: {v} for {value}"
            );
        }
    }
}

#[test]
fn what_the_adapter_cannot_do_is_a_named_error_not_a_validation_error() {
    let gpu = gpu!();
    let caps = gpu.capabilities().clone();
    // A shadow map larger than the adapter's textures.
    let scene = gnomon::scene::builtin::scene(gnomon::scene::builtin::MainLight::Sun);
    let camera = scene.views[0].camera;
    let mut settings = gnomon_gpu::ShadowMapSettings::default();
    settings.focus.resolution = caps.max_texture_side + 1;
    let e = gnomon_gpu::render_visibility(
        &gpu,
        &scene,
        &camera,
        (32, 24),
        &gnomon_gpu::Technique::ShadowMap(settings.clone()),
    )
    .expect_err("too large");
    assert!(
        matches!(&e, GpuError::Unsupported { technique, needs }
            if technique == "shadow maps" && needs.contains(&caps.max_texture_side.to_string())),
        "{e}"
    );
    // Depth readback: a Depth32Float texture copies where the adapter can (Vulkan) and is
    // refused by name where it cannot (GL).
    let depth = gpu
        .scoped(|device| {
            let texture = gnomon_gpu::render_target(
                device,
                "test depth",
                (5, 4),
                wgpu::TextureFormat::Depth32Float,
                wgpu::TextureUsages::COPY_SRC,
            );
            let mut encoder = device.create_command_encoder(&Default::default());
            encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("clear depth"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &texture.create_view(&Default::default()),
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0.75),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            gpu.queue().submit([encoder.finish()]);
            texture
        })
        .expect("no validation error");
    match gpu.read_texture(&depth) {
        Ok(bytes) => {
            assert!(caps.depth_readback);
            assert!(
                bytes
                    .chunks_exact(4)
                    .all(|b| f32::from_le_bytes(b.try_into().unwrap()) == 0.75)
            );
        }
        Err(GpuError::Unsupported { needs, .. }) => {
            assert!(!caps.depth_readback);
            assert!(needs.contains("DEPTH_TEXTURE_AND_BUFFER_COPIES"));
        }
        Err(e) => panic!("{e}"),
    }
    assert!(
        gpu.check_health().is_ok(),
        "no validation error was left behind"
    );
}

#[test]
fn gl_adapters_get_the_downlevel_answers_the_notes_list() {
    // The software adapters checked in ../shared/reference/NOTES.md: GL (llvmpipe) has no
    // R32Float render target, no depth copies and no depth-bias clamp; lavapipe has all three.
    let gpu = gpu!();
    let caps = gpu.capabilities();
    let info = gpu.adapter_info();
    if !info.name.contains("llvmpipe") {
        support::skipped(
            &support::test_name(),
            &format!("checks Mesa's software adapters, not {}", gpu.describe()),
        );
        return;
    }
    match info.backend {
        wgpu::Backend::Gl => {
            assert_eq!(caps.visibility_format, wgpu::TextureFormat::R16Float);
            assert!(!caps.depth_readback && !caps.depth_bias_clamp);
            assert!(!caps.any_array_layer_count);
            assert_eq!(caps.max_index_value, (1 << 24) - 1);
        }
        wgpu::Backend::Vulkan => {
            assert_eq!(caps.visibility_format, wgpu::TextureFormat::R32Float);
            assert!(caps.depth_readback && caps.depth_bias_clamp && caps.unclipped_depth);
            assert_eq!(caps.max_index_value, u32::MAX);
        }
        other => panic!("llvmpipe on {other:?}"),
    }
}
