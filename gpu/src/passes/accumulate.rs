//! [`AccumulatePass`]: a full-screen weighted sum of two single-channel images into a
//! third, `out = a·wa + b·wb`. Soft shadows by accumulation add each hard sample to a running
//! sum with it and divide by the count at the end, on every adapter (no float blending).

use crate::kit::{texture_entry, uniform_entry};
use crate::scene::{clearing_pass, fullscreen_pipeline, fullscreen_shader, one_group_layout};

/// The weighted sum of two images, as a reusable pass.
#[derive(Debug)]
pub struct AccumulatePass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

/// One prepared sum: its inputs and weights, bound once, drawn any number of times.
#[derive(Debug)]
pub struct AccumulateStep {
    bind_group: wgpu::BindGroup,
    _weights: wgpu::Buffer,
}

impl AccumulatePass {
    /// The pass writing `format` (a single-channel float format, for example
    /// [`crate::Capabilities::visibility_format`]).
    #[must_use]
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let shader = fullscreen_shader(
            device,
            "gnomon accumulate.wgsl",
            include_str!("../../shaders/accumulate.wgsl"),
        );
        let unfilterable = wgpu::TextureSampleType::Float { filterable: false };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon accumulate layout"),
            entries: &[
                texture_entry(0, unfilterable, wgpu::TextureViewDimension::D2),
                texture_entry(1, unfilterable, wgpu::TextureViewDimension::D2),
                uniform_entry(2, wgpu::ShaderStages::FRAGMENT),
            ],
        });
        let pipeline_layout = one_group_layout(device, "gnomon accumulate pipeline", &layout);
        let pipeline = fullscreen_pipeline(
            device,
            "gnomon accumulate",
            &pipeline_layout,
            &shader,
            "fs_main",
            format,
        );
        Self { pipeline, layout }
    }

    /// Binds `a` and `b` (views of textures with `TEXTURE_BINDING`, of the target's size)
    /// with weights `wa` and `wb`.
    #[must_use]
    pub fn step(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        a: &wgpu::TextureView,
        b: &wgpu::TextureView,
        wa: f32,
        wb: f32,
    ) -> AccumulateStep {
        let weights = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon accumulate weights"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&weights, 0, bytemuck::cast_slice(&[wa, wb, 0.0, 0.0]));
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon accumulate bind group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(a),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(b),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: weights.as_entire_binding(),
                },
            ],
        });
        AccumulateStep {
            bind_group,
            _weights: weights,
        }
    }

    /// Records `step` into `out` (a view of the pass's format, neither of the step's
    /// inputs), overwriting every pixel.
    pub fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        step: &AccumulateStep,
        out: &wgpu::TextureView,
    ) {
        let mut pass = clearing_pass(
            encoder,
            "gnomon accumulate pass",
            out,
            wgpu::Color::BLACK,
            None,
        );
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &step.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
