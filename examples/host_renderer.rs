//! Embedding gnomon's shadow map and stencil shadow volumes in your own wgpu renderer.
//!
//! The "host" here owns everything: its wgpu instance, adapter and device, its vertex format
//! (normal, a packed colour, then a `vec4` world-space position at byte 16 of 32, unlike
//! gnomon's own), its camera pass and its shader. From gnomon it takes three things:
//! - the light's matrix, from `gnomon_shadowmath::fit_directional` (pure math);
//! - [`ShadowDepthPass::for_layout`], which draws the host's own vertex buffers into a depth
//!   map the host made, through the [`ShadowCasters`] trait;
//! - the WGSL lookup (`gnomon_gpu::wgsl::SHADOW_LOOKUP`), pasted before the host's fragment
//!   shader, which calls `gnomon_shadow_visibility` with its own bindings.
//!
//! Then stencil shadow volumes ([`run_volumes`]): the casters' volumes from the pure crates
//! (silhouette and extrusion on the CPU), drawn by gnomon's [`StencilVolumePass`] into the
//! host's own depth-stencil target, its depth pre-pass reading the host's vertex buffer
//! (`with_host_prepass`, `record_host_prepass`).
//!
//! Each picture is measured against gnomon's CPU ray-traced reference, and against
//! gnomon's own renderer (given the same light matrix), and the example exits non-zero if
//! either is off by more than the stated tolerance. CI runs it on GL and on Vulkan (as
//! tests/gpu_host.rs too).
//!
//! ```sh
//! cargo run --release --example host_renderer
//! ```

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use gnomon::geometry::compare::compare_hard;
use gnomon::geometry::scene::{Scene, SceneLight};
use gnomon::geometry::silhouette::{
    Caster, Extrusion, OpenMeshPolicy, ShadowVolume, Silhouette, VolumeLight,
};
use gnomon::gpu::wgpu;
use gnomon::gpu::{
    Capabilities, DepthPassOptions, FrameLight, HostVertexLayout, LookupBias, SHADOW_FORMAT,
    ShadowCasters, ShadowDepthPass, ShadowMapSettings, StencilVolumePass, StencilVolumeSettings,
    VolumeDraw, VolumeMode, wgsl,
};
use gnomon::shadowmath::{Aabb, Camera, FocusOptions, Light, Projection, fit_directional};
use std::process::ExitCode;

const SIZE: (u32, u32) = (256, 192);
const RESOLUTION: u32 = 2048;
/// The host's picture may differ from the reference in this share of the receivers' pixels
/// (gnomon's own shadow map with the automatic bias measures 0.197% on this view, on GL
/// and on Vulkan; a wrong vertex layout measures 2.1%, caught in tests/gpu_host.rs).
const REFERENCE_TOLERANCE: f64 = 0.005;
/// And from gnomon's own visibility pass, given the same matrix, in this share: the same
/// lookup in the same WGSL, so only rounding (flat normals computed differently) may differ.
const GNOMON_TOLERANCE: f64 = 0.001;

/// The host's vertex: not gnomon's layout.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct HostVertex {
    normal: [f32; 3],
    colour: u32,
    position: [f32; 4],
}

/// Where gnomon finds the position in it: byte 16, four floats, world space.
pub const HOST_LAYOUT: HostVertexLayout = HostVertexLayout {
    array_stride: std::mem::size_of::<HostVertex>() as u64,
    position_offset: 16,
    position_format: wgpu::VertexFormat::Float32x4,
    instance_transform: None,
};

/// The host's casters: one non-indexed vertex buffer.
struct HostMeshes {
    buffer: wgpu::Buffer,
    casters: u32,
    layout: HostVertexLayout,
}

impl ShadowCasters for HostMeshes {
    fn vertex_layout(&self) -> HostVertexLayout {
        self.layout
    }

    fn draw_casters(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_vertex_buffer(0, self.buffer.slice(..));
        pass.draw(0..self.casters, 0..1);
    }
}

/// The host's camera uniform; `bias` is gnomon's `GnomonBias`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct HostUniform {
    clip_from_world: [[f32; 4]; 4],
    light_clip_from_world: [[f32; 4]; 4],
    toward_light: [f32; 4],
    resolution: [f32; 4],
    bias: wgsl::WgslBias,
}

const HOST_SHADER: &str = r"
struct Host {
    clip_from_world: mat4x4<f32>,
    light_clip_from_world: mat4x4<f32>,
    toward_light: vec4<f32>,
    resolution: vec4<f32>,
    bias: GnomonBias,
};
@group(0) @binding(0) var<uniform> host: Host;
@group(0) @binding(1) var shadow: texture_depth_2d;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;

struct In {
    @location(0) normal: vec3<f32>,
    @location(1) colour: u32,
    @location(2) position: vec4<f32>,
};
struct Out {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs(v: In) -> Out {
    var out: Out;
    out.clip = host.clip_from_world * vec4<f32>(v.position.xyz, 1.0);
    out.world = v.position.xyz;
    out.normal = v.normal;
    return out;
}

@fragment
fn fs(in: Out, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let n = select(-1.0, 1.0, front) * normalize(in.normal);
    let lit = gnomon_shadow_visibility(shadow, shadow_sampler, host.light_clip_from_world,
        host.resolution.x, in.world, n, host.toward_light.xyz, host.bias);
    return vec4<f32>(lit, lit, lit, 1.0);
}
";

fn main() -> ExitCode {
    let out = std::path::Path::new("out");
    let mut ok = true;
    for (what, result) in [
        ("shadow map", run(out)),
        ("stencil volumes", run_volumes(out)),
    ] {
        println!("{what}:");
        ok &= report(result);
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

/// Prints one measurement; whether it is within the tolerances.
fn report(result: Result<Measured, String>) -> bool {
    match result {
        Ok(r) => {
            println!("  host device: {}", r.host_adapter);
            println!("  gnomon's renderer: {}", r.gnomon_adapter);
            println!(
                "  host renderer vs reference: {:.3}% of {} receiver pixels differ (tolerance {:.1}%)",
                100.0 * r.host_mismatch,
                r.receivers,
                100.0 * REFERENCE_TOLERANCE
            );
            println!(
                "  gnomon's own vs reference: {:.3}%",
                100.0 * r.gnomon_mismatch
            );
            println!(
                "  host vs gnomon's own: {} pixels, {:.3}% (tolerance {:.1}%)",
                r.apart,
                100.0 * r.apart as f64 / r.receivers.max(1) as f64,
                100.0 * GNOMON_TOLERANCE
            );
            if !r.within_tolerance() {
                eprintln!("host_renderer: outside the tolerance");
            }
            r.within_tolerance()
        }
        Err(e) => {
            eprintln!("host_renderer: {e}");
            false
        }
    }
}

/// What the example measured.
#[derive(Debug)]
pub struct Measured {
    /// The host's adapter and backend.
    pub host_adapter: String,
    /// gnomon's renderer's adapter and backend.
    pub gnomon_adapter: String,
    /// The receivers' pixels.
    pub receivers: usize,
    /// The share of them where the host's picture and the reference disagree.
    pub host_mismatch: f64,
    /// The same for gnomon's own renderer.
    pub gnomon_mismatch: f64,
    /// Receiver pixels where the host and gnomon's own renderer disagree.
    pub apart: usize,
}

impl Measured {
    /// Both comparisons within their tolerances.
    #[must_use]
    pub fn within_tolerance(&self) -> bool {
        self.host_mismatch <= REFERENCE_TOLERANCE
            && self.apart as f64 <= GNOMON_TOLERANCE * self.receivers as f64
    }
}

/// The host's triangles in world space, casters first; returns them and the casters'
/// vertex count.
fn host_vertices(scene: &Scene) -> (Vec<HostVertex>, u32) {
    let mut casters = Vec::new();
    let mut others = Vec::new();
    for instance in &scene.instances {
        let mesh = &scene.meshes[instance.mesh];
        let out = if instance.caster {
            &mut casters
        } else {
            &mut others
        };
        for t in mesh.triangles() {
            let p = t.map(|i| {
                instance
                    .transform
                    .transform_point3(mesh.positions()[i as usize])
            });
            let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
            for q in p {
                out.push(HostVertex {
                    normal: n.to_array(),
                    colour: 0xffff_ffff,
                    position: q.extend(1.0).to_array(),
                });
            }
        }
    }
    let count = casters.len() as u32;
    casters.extend(others);
    (casters, count)
}

/// The host's own device: the first adapter wgpu offers (as `WGPU_BACKEND` allows).
struct Host {
    adapter: wgpu::Adapter,
    device: wgpu::Device,
    queue: wgpu::Queue,
    name: String,
}

fn host_device() -> Result<Host, String> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    let adapter = adapters
        .into_iter()
        .next()
        .ok_or("no GPU adapter: install Mesa's GL or Vulkan drivers (mesa-vulkan-drivers)")?;
    let info = adapter.get_info();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("host device"),
        required_limits: adapter.limits(),
        ..Default::default()
    }))
    .map_err(|e| e.to_string())?;
    Ok(Host {
        adapter,
        device,
        queue,
        name: format!("{}, {:?}", info.name, info.backend),
    })
}

/// A 2-D texture of the host's.
fn host_texture(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// The built-in scene, its first view at [`SIZE`]'s aspect, and the sun's direction.
fn builtin_view() -> Result<(Scene, Camera, Vec3), String> {
    let scene = gnomon::scene::builtin::scene(gnomon::scene::builtin::MainLight::Sun);
    let mut camera: Camera = scene.views[0].camera;
    if let Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = SIZE.0 as f32 / SIZE.1 as f32;
    }
    let Some(SceneLight::Hard(Light::Directional { direction })) = scene.lights.first().copied()
    else {
        return Err("the built-in scene's main light is not the sun".into());
    };
    Ok((scene, camera, direction))
}

/// Renders the built-in scene as the host, measures it, and writes OUT/host-renderer.png.
///
/// # Errors
/// No adapter, or any GPU or reference error, as a message.
pub fn run(out: &std::path::Path) -> Result<Measured, String> {
    run_with(out, HOST_LAYOUT)
}

/// [`run`], telling gnomon that the position lies where `layout` says (a test gives a wrong
/// one, to see the measurement catch it).
///
/// # Errors
/// As [`run`].
pub fn run_with(out: &std::path::Path, layout: HostVertexLayout) -> Result<Measured, String> {
    let (scene, camera, direction) = builtin_view()?;

    // 1. The light's matrix: gnomon's tight fit of the view range, pure math.
    let (vertices, casters) = host_vertices(&scene);
    let bounds = Aabb::from_points(vertices.iter().map(|v| Vec3::from_slice(&v.position[..3])))
        .ok_or("an empty scene")?;
    let near = match camera.projection {
        Projection::Perspective { near, .. } | Projection::Orthographic { near, .. } => near,
    };
    let far = bounds
        .corners()
        .iter()
        .map(|&c| camera.forward.dot(c - camera.eye))
        .fold(near * 2.0, f32::max);
    let focus = FocusOptions {
        resolution: RESOLUTION,
        ..FocusOptions::default()
    };
    let light = fit_directional(&camera, (near, far), direction, &bounds, focus)
        .map_err(|e| e.to_string())?
        .light_clip_from_world;

    // 2. The host's device, buffers and targets.
    let Host {
        device,
        queue,
        name: host_adapter,
        ..
    } = host_device()?;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("host vertices"),
        size: std::mem::size_of_val(vertices.as_slice()) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    queue.write_buffer(&buffer, 0, bytemuck::cast_slice(&vertices));
    let meshes = HostMeshes {
        buffer,
        casters,
        layout,
    };
    let shadow = host_texture(
        &device,
        "host shadow map",
        (RESOLUTION, RESOLUTION),
        SHADOW_FORMAT,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
    );
    let shadow_view = shadow.create_view(&wgpu::TextureViewDescriptor::default());
    let colour = host_texture(
        &device,
        "host colour",
        SIZE,
        wgpu::TextureFormat::Rgba8Unorm,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
    );
    let depth = host_texture(
        &device,
        "host depth",
        SIZE,
        wgpu::TextureFormat::Depth32Float,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
    );

    // 3. gnomon's depth pass over the host's vertex buffer.
    let depth_pass = ShadowDepthPass::for_layout(&device, DepthPassOptions::default(), layout)
        .map_err(|e| e.to_string())?;

    // 4. The host's camera pass, calling gnomon's lookup.
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("host shader"),
        source: wgpu::ShaderSource::Wgsl(format!("{}\n{HOST_SHADER}", wgsl::SHADOW_LOOKUP).into()),
    });
    let uniform = HostUniform {
        clip_from_world: camera.clip_from_world().to_cols_array_2d(),
        light_clip_from_world: light.to_cols_array_2d(),
        toward_light: (-direction.normalize()).extend(0.0).to_array(),
        resolution: [RESOLUTION as f32, 0.0, 0.0, 0.0],
        bias: wgsl::WgslBias::new(LookupBias::Automatic),
    };
    let uniform_buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("host uniform"),
        size: std::mem::size_of::<HostUniform>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    queue.write_buffer(&uniform_buffer, 0, bytemuck::bytes_of(&uniform));
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("host shadow sampler"),
        compare: Some(wgpu::CompareFunction::LessEqual),
        ..Default::default()
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("host camera pipeline"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: HOST_LAYOUT.array_stride,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Uint32, 2 => Float32x4],
            })],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: wgpu::TextureFormat::Depth32Float,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }),
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            targets: &[Some(wgpu::TextureFormat::Rgba8Unorm.into())],
        }),
        multiview_mask: None,
        cache: None,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("host bind group"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform_buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&shadow_view),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::Sampler(&sampler),
            },
        ],
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("host frame"),
    });
    depth_pass
        .record(&queue, &mut encoder, &meshes, &[(light, &shadow_view)])
        .map_err(|e| e.to_string())?;
    {
        let colour_view = colour.create_view(&wgpu::TextureViewDescriptor::default());
        let depth_view = depth.create_view(&wgpu::TextureViewDescriptor::default());
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("host camera pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &colour_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.set_vertex_buffer(0, meshes.buffer.slice(..));
        pass.draw(0..vertices.len() as u32, 0..1);
    }
    let host = read_red(&device, &queue, encoder, &colour)?;

    // 5. Measured: against the ray-traced reference, and against gnomon's own renderer
    // with the same matrix and bias.
    let gpu = gnomon::gpu::GpuContext::new_headless().map_err(|e| e.to_string())?;
    let settings = ShadowMapSettings {
        focus,
        map_override: Some(light),
        bias: LookupBias::Automatic,
        ..ShadowMapSettings::default()
    };
    let own = gnomon::gpu::render_visibility(
        &gpu,
        &scene,
        &camera,
        SIZE,
        &gnomon::gpu::Technique::ShadowMap(settings.clone()),
    )
    .map_err(|e| e.to_string())?;
    let compared = Compared {
        scene: &scene,
        camera: &camera,
        host: &host,
        own: &own.value,
    };
    compared.measure(host_adapter, &gpu, &out.join("host-renderer.png"))
}

/// Stencil shadow volumes drawn by the host: the casters' volumes from the pure crates
/// (`Caster::silhouette` and `extrude`, z-fail with caps at infinity), gnomon's
/// [`StencilVolumePass`] over the host's own depth-stencil target, with its depth pre-pass
/// reading the host's vertex buffer. Measured against the reference, and against gnomon's
/// own stencil volumes (z-fail) of the same scene; writes OUT/host-volumes.png.
///
/// # Errors
/// As [`run`].
pub fn run_volumes(out: &std::path::Path) -> Result<Measured, String> {
    let (scene, camera, direction) = builtin_view()?;
    let toward_light = -direction.normalize();
    let (vertices, _) = host_vertices(&scene);
    let host = host_device()?;
    let (device, queue) = (&host.device, &host.queue);
    let capabilities = Capabilities::new(&host.adapter, device).map_err(|e| e.to_string())?;

    // 1. The volumes, on the CPU: each caster in world space, z-fail, extruded to infinity.
    let (mut points, mut indices, mut draws) = (Vec::new(), Vec::<u32>::new(), Vec::new());
    let (mut silhouette, mut volume) = (Silhouette::new(), ShadowVolume::new());
    let light = VolumeLight::Directional { toward_light };
    for instance in scene.instances.iter().filter(|i| i.caster) {
        let mesh = &scene.meshes[instance.mesh];
        let world: Vec<Vec3> = mesh
            .positions()
            .iter()
            .map(|&p| instance.transform.transform_point3(p))
            .collect();
        let world = gnomon::geometry::Mesh::new(world, mesh.triangles().to_vec())
            .map_err(|e| e.to_string())?;
        let caster = Caster::new(&world, OpenMeshPolicy::default()).map_err(|e| e.to_string())?;
        caster
            .silhouette(light, &mut silhouette)
            .map_err(|e| e.to_string())?;
        caster
            .extrude(&silhouette, Extrusion::Infinite, &mut volume)
            .map_err(|e| e.to_string())?;
        let base = points.len() as u32;
        let first = indices.len() as u32;
        points.extend(volume.vertices.iter().map(|v| v.to_array()));
        indices.extend(volume.indices.iter().map(|&i| base + i));
        let at = |k: usize| first + k as u32;
        draws.push(VolumeDraw {
            z_fail: true,
            sides: at(volume.sides.start)..at(volume.sides.end),
            caps: at(volume.near_cap.start)..at(volume.far_cap.end.max(volume.near_cap.end)),
        });
    }
    let buffer = |label, bytes: &[u8], usage| {
        let b = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.len() as u64,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&b, 0, bytes);
        b
    };
    let volume_vertices = buffer(
        "host volume vertices",
        bytemuck::cast_slice(&points),
        wgpu::BufferUsages::VERTEX,
    );
    let volume_indices = buffer(
        "host volume indices",
        bytemuck::cast_slice(&indices),
        wgpu::BufferUsages::INDEX,
    );
    let scene_vertices = buffer(
        "host vertices",
        bytemuck::cast_slice(&vertices),
        wgpu::BufferUsages::VERTEX,
    );
    let meshes = HostMeshes {
        buffer: scene_vertices,
        casters: vertices.len() as u32,
        layout: HOST_LAYOUT,
    };

    // 2. gnomon's stencil pass, on the host's targets. Volumes at infinity need an
    // infinite far plane.
    let mut infinite = camera;
    if let Projection::Perspective { far, .. } = &mut infinite.projection {
        *far = None;
    }
    let visibility = host_texture(
        device,
        "host volume visibility",
        SIZE,
        wgpu::TextureFormat::Rgba8Unorm,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
    );
    let depth_stencil = host_texture(
        device,
        "host depth-stencil",
        SIZE,
        capabilities.depth_stencil_format,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
    );
    let visibility_view = visibility.create_view(&wgpu::TextureViewDescriptor::default());
    let ds_view = depth_stencil.create_view(&wgpu::TextureViewDescriptor::default());
    let pass = StencilVolumePass::new(
        device,
        &capabilities,
        wgpu::TextureFormat::Rgba8Unorm,
        false,
    )
    .with_host_prepass(device, HOST_LAYOUT)
    .map_err(|e| e.to_string())?;
    let clip = infinite.clip_from_world();
    pass.write_frame(queue, clip, FrameLight::Directional(toward_light), clip);
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("host volumes"),
    });
    pass.record_host_prepass(&mut encoder, &meshes, &visibility_view, &ds_view)
        .map_err(|e| e.to_string())?;
    pass.record_volumes(
        &mut encoder,
        &ds_view,
        &volume_vertices,
        &volume_indices,
        &draws,
        None,
    );
    pass.record_shadow(&mut encoder, &visibility_view, &ds_view, None);
    let host_value = read_red(device, queue, encoder, &visibility)?;

    // 3. Measured as the shadow map is.
    let gpu = gnomon::gpu::GpuContext::new_headless().map_err(|e| e.to_string())?;
    let settings = StencilVolumeSettings {
        mode: VolumeMode::ZFail,
        ..StencilVolumeSettings::default()
    };
    let (own, _) = gnomon::gpu::render_visibility(
        &gpu,
        &scene,
        &camera,
        SIZE,
        &gnomon::gpu::Technique::StencilVolume(settings),
    )
    .map(|v| {
        let s = v.diagnostics.volumes.unwrap_or_default();
        (v.value, s)
    })
    .map_err(|e| e.to_string())?;
    let compared = Compared {
        scene: &scene,
        camera: &camera,
        host: &host_value,
        own: &own,
    };
    compared.measure(host.name.clone(), &gpu, &out.join("host-volumes.png"))
}

/// The host's visibility and gnomon's own, of the same view.
struct Compared<'a> {
    scene: &'a Scene,
    camera: &'a Camera,
    host: &'a [f32],
    own: &'a [f32],
}

impl Compared<'_> {
    /// Both against the ray-traced reference, and against each other on the receivers;
    /// writes the host's picture to `png`.
    fn measure(
        &self,
        host_adapter: String,
        gpu: &gnomon::gpu::GpuContext,
        png: &std::path::Path,
    ) -> Result<Measured, String> {
        let reference = gnomon::measure::hard::hard_reference(self.scene, self.camera, SIZE)?;
        let (w, h) = (SIZE.0 as usize, SIZE.1 as usize);
        let compare = |v: &[f32]| compare_hard(&reference.value, v, &reference.receiver, w, h, 2);
        let apart = (0..w * h)
            .filter(|&i| reference.receiver[i] && (self.host[i] >= 0.5) != (self.own[i] >= 0.5))
            .count();
        if let Some(dir) = png.parent() {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        let grey: Vec<u8> = self.host.iter().map(|&v| (v * 255.0) as u8).collect();
        gnomon::image_io::write_png(png, SIZE.0, SIZE.1, 1, &grey)?;
        Ok(Measured {
            host_adapter,
            gnomon_adapter: gpu.describe(),
            receivers: reference.receiver.iter().filter(|&&r| r).count(),
            host_mismatch: compare(self.host).mismatch_fraction(),
            gnomon_mismatch: compare(self.own).mismatch_fraction(),
            apart,
        })
    }
}

/// Submits `encoder` with a copy of `texture`'s red channel, and reads it back as [0, 1].
fn read_red(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    mut encoder: wgpu::CommandEncoder,
    texture: &wgpu::Texture,
) -> Result<Vec<f32>, String> {
    let (w, h) = (texture.width(), texture.height());
    let row =
        (4 * w).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("host readback"),
        size: u64::from(row * h),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: None,
            },
        },
        texture.size(),
    );
    queue.submit([encoder.finish()]);
    buffer.slice(..).map_async(wgpu::MapMode::Read, |_| {});
    // GL's wait is bounded (about 2 s) even when asked to be indefinite: wait again.
    let mut waited = 0;
    loop {
        match device.poll(wgpu::PollType::wait_indefinitely()) {
            Ok(_) => break,
            Err(wgpu::PollError::Timeout) if waited < 60 => waited += 1,
            Err(e) => return Err(e.to_string()),
        }
    }
    let data = buffer
        .slice(..)
        .get_mapped_range()
        .map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            out.push(f32::from(data[(y * row + 4 * x) as usize]) / 255.0);
        }
    }
    Ok(out)
}
