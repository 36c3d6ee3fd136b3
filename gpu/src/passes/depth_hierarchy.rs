//! A min/max hierarchy of a shadow map, for backprojection's kernel search (Guennebaud,
//! Barthe and Paulin 2006 search theirs in a min/max mip-map): two levels, each texel the
//! least and greatest depth of a square of [`HIERARCHY_BLOCKS`] map texels, so that a
//! search region of up to 1 024 texels a side is read in at most 9 × 9 texels of one level.
//! Levels are separate `R32Uint` textures of the depths' bits (min and max apart; every
//! backend renders `R32Uint`, where GL renders no 32-bit float target), written by render
//! passes, so that no texture is read and written in one pass on any backend.

use crate::capabilities::Capabilities;
use crate::kit::texture_entry;
use crate::passes::render_pipeline;
use std::collections::HashMap;
use std::sync::Mutex;

/// Map texels per side of one texel of each level.
pub const HIERARCHY_BLOCKS: [u32; 2] = [16, 128];

/// The levels' format: the depths' bits.
pub const HIERARCHY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

/// One level: its least and greatest depths, as 2-D arrays (one layer per map layer).
#[derive(Debug)]
pub struct HierarchyLevel {
    /// Least depths, all layers.
    pub min: wgpu::TextureView,
    /// Greatest depths, all layers.
    pub max: wgpu::TextureView,
    min_layers: Vec<wgpu::TextureView>,
    max_layers: Vec<wgpu::TextureView>,
}

/// The hierarchy of one map size and layer count.
#[derive(Debug)]
pub struct DepthHierarchy {
    /// The map's side, texels.
    pub resolution: u32,
    /// The map's layers.
    pub layers: u32,
    /// The levels, finest first.
    pub levels: [HierarchyLevel; 2],
}

impl DepthHierarchy {
    /// The textures for a map of `resolution` texels and `layers` layers (1 × 1 texels for
    /// a `resolution` of 0: the stand-in bound where no hierarchy is read).
    #[must_use]
    pub fn new(
        device: &wgpu::Device,
        capabilities: &Capabilities,
        resolution: u32,
        layers: u32,
    ) -> Self {
        let allocated = capabilities.array_layers(layers);
        let level = |block: u32| {
            let side = resolution.div_ceil(block).max(1);
            let make = |label| {
                let texture = device.create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: side,
                        height: side,
                        depth_or_array_layers: allocated,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: HIERARCHY_FORMAT,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING
                        | if resolution > 0 {
                            wgpu::TextureUsages::RENDER_ATTACHMENT
                        } else {
                            wgpu::TextureUsages::empty()
                        },
                    view_formats: &[],
                });
                let array = texture.create_view(&wgpu::TextureViewDescriptor {
                    label: Some(label),
                    dimension: Some(wgpu::TextureViewDimension::D2Array),
                    ..wgpu::TextureViewDescriptor::default()
                });
                let layers = (0..layers)
                    .map(|layer| {
                        texture.create_view(&wgpu::TextureViewDescriptor {
                            label: Some(label),
                            dimension: Some(wgpu::TextureViewDimension::D2),
                            base_array_layer: layer,
                            array_layer_count: Some(1),
                            ..wgpu::TextureViewDescriptor::default()
                        })
                    })
                    .collect();
                (array, layers)
            };
            let (min, min_layers) = make("gnomon depth hierarchy min");
            let (max, max_layers) = make("gnomon depth hierarchy max");
            HierarchyLevel {
                min,
                max,
                min_layers,
                max_layers,
            }
        };
        Self {
            resolution,
            layers,
            levels: [level(HIERARCHY_BLOCKS[0]), level(HIERARCHY_BLOCKS[1])],
        }
    }
}

/// Builds [`DepthHierarchy`] levels from a shadow map.
#[derive(Debug)]
pub struct DepthHierarchyPass {
    module: wgpu::ShaderModule,
    depth_layout: wgpu::BindGroupLayout,
    level_layout: wgpu::BindGroupLayout,
    /// Per (level, layer).
    pipelines: Mutex<HashMap<(usize, u32), wgpu::RenderPipeline>>,
}

impl DepthHierarchyPass {
    /// The pass.
    #[must_use]
    pub fn new(device: &wgpu::Device) -> Self {
        let module = crate::scene::scene_shader(
            device,
            "gnomon depth_hierarchy.wgsl",
            include_str!("../../shaders/depth_hierarchy.wgsl"),
        );
        let float = wgpu::TextureSampleType::Float { filterable: false };
        let array = wgpu::TextureViewDimension::D2Array;
        let depth_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon depth hierarchy from the map"),
            entries: &[texture_entry(0, float, array)],
        });
        let bits = wgpu::TextureSampleType::Uint;
        let level_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon depth hierarchy from a level"),
            entries: &[texture_entry(1, bits, array), texture_entry(2, bits, array)],
        });
        Self {
            module,
            depth_layout,
            level_layout,
            pipelines: Mutex::default(),
        }
    }

    fn pipeline(&self, device: &wgpu::Device, level: usize, layer: u32) -> wgpu::RenderPipeline {
        let mut cache = self
            .pipelines
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        cache
            .entry((level, layer))
            .or_insert_with(|| {
                let block = if level == 0 {
                    HIERARCHY_BLOCKS[0]
                } else {
                    HIERARCHY_BLOCKS[1] / HIERARCHY_BLOCKS[0]
                };
                let constants = [("BLOCK", f64::from(block)), ("LAYER", f64::from(layer))];
                let target = Some(wgpu::ColorTargetState {
                    format: HIERARCHY_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                });
                let (groups, fragment) = if level == 0 {
                    (&self.depth_layout, "fs_from_depth")
                } else {
                    (&self.level_layout, "fs_from_level")
                };
                render_pipeline(
                    device,
                    "gnomon depth hierarchy",
                    &self.module,
                    &[Some(groups)],
                    ("vs_fullscreen", &[]),
                    (fragment, &constants),
                    &[target.clone(), target],
                    None,
                )
            })
            .clone()
    }

    /// Records both levels of `hierarchy` from `depths` (the map as a 2-D array view of
    /// raw depths, the [`crate::ShadowMapArray::array_view`]), for its first
    /// `hierarchy.layers` layers.
    pub fn record(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        depths: &wgpu::TextureView,
        hierarchy: &DepthHierarchy,
    ) {
        let view = |binding, v| wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::TextureView(v),
        };
        for level in 0..2 {
            let group = if level == 0 {
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("gnomon depth hierarchy from the map"),
                    layout: &self.depth_layout,
                    entries: &[view(0, depths)],
                })
            } else {
                let below = &hierarchy.levels[0];
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("gnomon depth hierarchy from a level"),
                    layout: &self.level_layout,
                    entries: &[view(1, &below.min), view(2, &below.max)],
                })
            };
            let out = &hierarchy.levels[level];
            for layer in 0..hierarchy.layers {
                let pipeline = self.pipeline(device, level, layer);
                let target = |v| {
                    Some(wgpu::RenderPassColorAttachment {
                        view: v,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                            store: wgpu::StoreOp::Store,
                        },
                    })
                };
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("gnomon depth hierarchy"),
                    color_attachments: &[
                        target(&out.min_layers[layer as usize]),
                        target(&out.max_layers[layer as usize]),
                    ],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &group, &[]);
                pass.draw(0..3, 0..1);
            }
        }
    }
}
