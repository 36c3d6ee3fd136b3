//! A host renderer's own geometry and shaders with gnomon's passes (issue 17, part 6): the
//! `host_renderer` example, run as a test, and the vertex contract's refusals.

mod support;

#[path = "../examples/host_renderer.rs"]
#[allow(dead_code)]
mod host_renderer;

use gnomon::gpu::{
    DepthPassOptions, GpuError, GpuScene, HostVertexLayout, InstanceTransform, SHADOW_FORMAT,
    ShadowDepthPass,
};

fn out_dir(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("gnomon-host-{name}-{}", std::process::id()))
}

#[test]
fn a_host_vertex_format_and_the_wgsl_lookup_match_the_reference_and_gnomons_own_renderer() {
    if support::skip_requested() {
        support::skipped(&support::test_name(), "GNOMON_SKIP_GPU=1");
        return;
    }
    let m = host_renderer::run(&out_dir("right")).expect("the example runs");
    eprintln!("{m:?}");
    assert!(m.receivers > 10_000, "{m:?}");
    // The same lookup on the same geometry: no pixel apart (measured: 0 on llvmpipe's GL
    // and lavapipe), and the reference error gnomon's own renderer has (0.197%).
    assert!(m.within_tolerance(), "{m:?}");
    assert!(m.apart <= m.receivers / 1000, "{m:?}");
    assert!((m.host_mismatch - m.gnomon_mismatch).abs() < 1e-3, "{m:?}");
    // The figures beside those tolerances: exactly 0 pixels apart, so exactly gnomon's
    // error, and that within 1.5× of its 0.197%.
    assert_eq!(m.apart, 0, "{m:?}");
    assert_eq!(m.host_mismatch, m.gnomon_mismatch, "{m:?}");
    assert!(m.host_mismatch <= 1.5 * 0.00197, "{m:?}");
}

#[test]
fn a_wrong_vertex_layout_is_caught_by_the_measurement() {
    if support::skip_requested() {
        support::skipped(&support::test_name(), "GNOMON_SKIP_GPU=1");
        return;
    }
    // The position read from byte 0, where the host keeps its normal: the casters shrink
    // to unit vectors about the origin and their shadows go.
    let wrong = HostVertexLayout {
        position_offset: 0,
        ..host_renderer::HOST_LAYOUT
    };
    let m = host_renderer::run_with(&out_dir("wrong"), wrong).expect("the example runs");
    eprintln!("{m:?}");
    // Measured: 2.1% against the reference (tolerance 0.5%), 572 pixels apart from
    // gnomon's own renderer (tolerance 0.1%, 27 pixels).
    assert!(!m.within_tolerance(), "{m:?}");
    assert!(m.host_mismatch > 0.01, "{m:?}");
    assert!(m.apart > m.receivers / 100, "{m:?}");
    // Held near the figures (both backends): the error within 1.5× of 2.12% either way.
    support::near_figure("the wrong layout's error", m.host_mismatch, 0.0212);
    assert!(3 * m.apart >= 2 * 572 && 2 * m.apart <= 3 * 572, "{m:?}");
}

#[test]
fn a_pass_refuses_casters_of_another_layout_and_bad_layouts() {
    let gpu = gpu!();
    let scene = gnomon::scene::builtin::scene(gnomon::scene::builtin::MainLight::Sun);
    let uploaded = GpuScene::upload(gpu.device(), gpu.capabilities(), &scene).unwrap();
    let pass = ShadowDepthPass::for_layout(
        gpu.device(),
        DepthPassOptions::default(),
        HostVertexLayout::world_positions(16, 0),
    )
    .unwrap();
    let map = gpu
        .device()
        .create_texture(&gnomon::gpu::wgpu::TextureDescriptor {
            label: Some("test map"),
            size: gnomon::gpu::wgpu::Extent3d {
                width: 64,
                height: 64,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: gnomon::gpu::wgpu::TextureDimension::D2,
            format: SHADOW_FORMAT,
            usage: gnomon::gpu::wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
    let view = map.create_view(&Default::default());
    let mut encoder = gpu.device().create_command_encoder(&Default::default());
    let err = pass
        .record(
            gpu.queue(),
            &mut encoder,
            &uploaded,
            &[(glam::Mat4::IDENTITY, &view)],
        )
        .unwrap_err();
    assert!(
        matches!(&err, GpuError::InvalidArgument(m) if m.contains("vertex layout")),
        "{err}"
    );
    // A matrix that does not fit its instance row is named before any pipeline is made.
    let err = ShadowDepthPass::for_layout(
        gpu.device(),
        DepthPassOptions::default(),
        HostVertexLayout {
            instance_transform: Some(InstanceTransform {
                array_stride: 64,
                offset: 16,
            }),
            ..HostVertexLayout::world_positions(12, 0)
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("instance transform"), "{err}");
    // gnomon's own layout draws its scene, without a validation error.
    let own = ShadowDepthPass::new(gpu.device(), DepthPassOptions::default());
    gpu.scoped(|_| {
        own.record(
            gpu.queue(),
            &mut encoder,
            &uploaded,
            &[(glam::Mat4::IDENTITY, &view)],
        )
    })
    .unwrap()
    .unwrap();
    gpu.queue().submit([encoder.finish()]);
    gpu.wait_idle().unwrap();
}

#[test]
fn stencil_volumes_over_a_host_depth_stencil_target_and_vertex_format_match_gnomons_own() {
    if support::skip_requested() {
        support::skipped(&support::test_name(), "GNOMON_SKIP_GPU=1");
        return;
    }
    let m = host_renderer::run_volumes(&out_dir("volumes")).expect("the example runs");
    eprintln!("{m:?}");
    // Measured: 0.104% against the reference, as gnomon's own z-fail volumes, and no pixel
    // apart, on llvmpipe's GL and lavapipe.
    assert!(m.within_tolerance(), "{m:?}");
    assert!(m.apart <= m.receivers / 1000, "{m:?}");
    assert!((m.host_mismatch - m.gnomon_mismatch).abs() < 1e-3, "{m:?}");
    // The figures beside those tolerances: exactly 0 apart, and 1.5× of 0.104%.
    assert_eq!(m.apart, 0, "{m:?}");
    assert_eq!(m.host_mismatch, m.gnomon_mismatch, "{m:?}");
    assert!(m.host_mismatch <= 1.5 * 0.00104, "{m:?}");
}

#[test]
fn the_host_pre_pass_refuses_what_it_was_not_made_for() {
    let gpu = gpu!();
    let scene = gnomon::scene::builtin::scene(gnomon::scene::builtin::MainLight::Sun);
    let uploaded = GpuScene::upload(gpu.device(), gpu.capabilities(), &scene).unwrap();
    let size = gnomon::gpu::wgpu::Extent3d {
        width: 32,
        height: 24,
        depth_or_array_layers: 1,
    };
    let target = |format| {
        gpu.device()
            .create_texture(&gnomon::gpu::wgpu::TextureDescriptor {
                label: Some("test target"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: gnomon::gpu::wgpu::TextureDimension::D2,
                format,
                usage: gnomon::gpu::wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default())
    };
    let visibility = target(gnomon::gpu::wgpu::TextureFormat::Rgba8Unorm);
    let ds = target(gpu.capabilities().depth_stencil_format);
    let plain = gnomon::gpu::StencilVolumePass::new(
        gpu.device(),
        gpu.capabilities(),
        gnomon::gpu::wgpu::TextureFormat::Rgba8Unorm,
        false,
    );
    let mut encoder = gpu.device().create_command_encoder(&Default::default());
    let err = plain
        .record_host_prepass(&mut encoder, &uploaded, &visibility, &ds)
        .unwrap_err();
    assert!(err.to_string().contains("no host pre-pass"), "{err}");
    let host = plain
        .with_host_prepass(gpu.device(), host_renderer::HOST_LAYOUT)
        .unwrap();
    let err = host
        .record_host_prepass(&mut encoder, &uploaded, &visibility, &ds)
        .unwrap_err();
    assert!(err.to_string().contains("vertex layout"), "{err}");
}
