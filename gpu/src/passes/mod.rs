//! Reusable passes: each a struct owning its pipelines, bind-group layouts and buffers,
//! with a `record` method that draws into textures the caller owns, so that another
//! renderer can reuse it with its own `wgpu::Device`.

pub(crate) mod accumulate;
pub(crate) mod ao;
pub(crate) mod deferred;
pub(crate) mod depth_hierarchy;
pub(crate) mod depth_reduce;
pub(crate) mod planar;
pub(crate) mod projected;
pub(crate) mod shading;
pub(crate) mod shadow_depth;
pub(crate) mod silhouette;
pub(crate) mod smoothies;
pub(crate) mod stencil_volume;
pub(crate) mod visibility;
pub(crate) mod vsm;
pub(crate) mod wedges;

/// A compute pipeline of one WGSL source and entry point, with one bind-group layout of
/// `entries`, every object labelled `label`.
pub(crate) fn compute_pipeline(
    device: &wgpu::Device,
    label: &str,
    source: &str,
    entry: &str,
    entries: &[wgpu::BindGroupLayoutEntry],
) -> (wgpu::ComputePipeline, wgpu::BindGroupLayout) {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries,
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(&pipeline_layout),
        module: &module,
        entry_point: Some(entry),
        compilation_options: wgpu::PipelineCompilationOptions::default(),
        cache: None,
    });
    (pipeline, layout)
}

/// A compute stage's buffer binding: a uniform, or a storage buffer.
pub(crate) fn compute_buffer(
    binding: u32,
    ty: wgpu::BufferBindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A compute stage's depth texture, loaded as an unfilterable float (which GL can do).
pub(crate) fn compute_depth(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// A render pipeline of `module`'s `vertex` and `fragment` entry points (the fragment
/// stage specialised by `constants`) over bind-group layouts `groups`, reading `buffers`,
/// writing `targets` with an optional depth state: triangles, no culling, one sample.
#[allow(clippy::too_many_arguments)]
pub(crate) fn render_pipeline(
    device: &wgpu::Device,
    label: &str,
    module: &wgpu::ShaderModule,
    groups: &[Option<&wgpu::BindGroupLayout>],
    (vertex, buffers): (&str, &[Option<wgpu::VertexBufferLayout<'_>>]),
    (fragment, constants): (&str, &[(&str, f64)]),
    targets: &[Option<wgpu::ColorTargetState>],
    depth: Option<wgpu::DepthStencilState>,
) -> wgpu::RenderPipeline {
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: groups,
        immediate_size: 0,
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(vertex),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            buffers,
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: depth,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fragment),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants,
                ..wgpu::PipelineCompilationOptions::default()
            },
            targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}
