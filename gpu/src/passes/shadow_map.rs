//! The shadow-map technique (Williams 1978) as two reusable passes: [`ShadowDepthPass`]
//! renders casters into a depth map from the light, and [`VisibilityPass`] writes each
//! camera pixel's visibility (1 = lit) by comparing against it. Both draw into textures the
//! caller owns, so another renderer can reuse them with its own device.

use crate::capabilities::Capabilities;
use crate::context::GpuError;
use crate::host::{HostVertexLayout, SCENE_CASTER_LAYOUT, ShadowCasters};
use crate::passes::depth_hierarchy::{DepthHierarchy, DepthHierarchyPass};
use crate::scene::{
    GpuScene, clearing_pass, depth_state, one_group_layout, scene_shader,
    specialised_scene_pipeline,
};
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3, Vec4};

/// The most cascades one visibility pass reads: cascades share one texture array.
pub const MAX_CASCADES: usize = 4;
/// The most layers of a shadow-map array: the six faces of a point light's cube map.
pub const MAX_LAYERS: usize = 6;

/// The main light as the visibility pass sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrameLight {
    /// A directional light: the unit direction toward it. Maps are orthographic (or warped)
    /// and may be cascaded.
    Directional(Vec3),
    /// A spot light at this position: one perspective map (layer 0).
    Spot(Vec3),
    /// A point light at this position: six cube faces in layers 0..6 in the order of
    /// `gnomon_shadowmath::cube_face_matrices` (+X, −X, +Y, −Y, +Z, −Z). Each lookup takes
    /// the face of the major axis of its (offset) point's direction from the light, the
    /// cube-map rule, so the faces meet without seams.
    Point(Vec3),
}

impl FrameLight {
    /// The unit direction from `p` toward the light.
    #[must_use]
    pub fn toward(&self, p: Vec3) -> Vec3 {
        match *self {
            Self::Directional(l) => l.normalize_or_zero(),
            Self::Spot(q) | Self::Point(q) => (q - p).normalize_or_zero(),
        }
    }

    /// The uniform form: xyz, and w = 0 (directional), 1 (spot) or 2 (point).
    pub(crate) fn to_uniform(self) -> [f32; 4] {
        match self {
            Self::Directional(l) => l.normalize_or_zero().extend(0.0).to_array(),
            Self::Spot(q) => q.extend(1.0).to_array(),
            Self::Point(q) => q.extend(2.0).to_array(),
        }
    }
}

/// The shadow map's format.
pub const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The camera depth buffer's format.
pub const CAMERA_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Which faces the depth pass rasterises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DepthCull {
    /// Cull back faces: the light-facing surfaces are stored (acne-prone).
    #[default]
    Back,
    /// Cull front faces, "back-sided surfaces only" (lecture): closed casters store their
    /// far side, which removes acne on lit surfaces.
    Front,
    /// Draw both sides.
    None,
}

/// Options of the depth pass.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DepthPassOptions {
    /// Face culling.
    pub cull: DepthCull,
    /// Raster depth bias: constant, in units of the depth format's precision.
    pub depth_bias_constant: i32,
    /// Raster depth bias: slope factor (multiplies the depth slope of each triangle).
    pub depth_bias_slope: f32,
}

impl DepthPassOptions {
    /// The same options for mirrored maps (cube faces), whose triangles wind the other
    /// way: back and front culling swap.
    #[must_use]
    pub fn mirrored(self) -> Self {
        Self {
            cull: match self.cull {
                DepthCull::Back => DepthCull::Front,
                DepthCull::Front => DepthCull::Back,
                DepthCull::None => DepthCull::None,
            },
            ..self
        }
    }
}

/// Renders casters into depth maps from the light: one map, or one layer per cascade.
#[derive(Debug)]
pub struct ShadowDepthPass {
    pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    /// Bytes between the per-layer matrices in `uniform` (the device's uniform offset
    /// alignment).
    stride: u64,
    /// The casters' vertex layout the pipeline reads.
    vertex_layout: HostVertexLayout,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct LightUniform {
    light_clip_from_world: [[f32; 4]; 4],
}

const _: () = assert!(std::mem::size_of::<LightUniform>() == 64);

impl ShadowDepthPass {
    /// Creates the pass's pipeline and buffers, for [`GpuScene`]'s casters.
    #[must_use]
    pub fn new(device: &wgpu::Device, options: DepthPassOptions) -> Self {
        Self::build(device, options, SCENE_CASTER_LAYOUT)
    }

    /// Creates the pass for a host's own vertex buffers, described by `layout` (the vertex
    /// contract of [`crate::host`]); record it with a [`ShadowCasters`] of that layout.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for a layout that breaks the contract or the device's
    /// limits, naming the field.
    pub fn for_layout(
        device: &wgpu::Device,
        options: DepthPassOptions,
        layout: HostVertexLayout,
    ) -> Result<Self, GpuError> {
        layout.validate(&device.limits())?;
        Ok(Self::build(device, options, layout))
    }

    /// The vertex layout the pass was made for.
    #[must_use]
    pub fn vertex_layout(&self) -> HostVertexLayout {
        self.vertex_layout
    }

    fn build(
        device: &wgpu::Device,
        options: DepthPassOptions,
        vertex_layout: HostVertexLayout,
    ) -> Self {
        let shader = vertex_layout.shader(
            device,
            "gnomon shadow_depth.wgsl",
            include_str!("../../shaders/shadow_depth.wgsl"),
        );
        let mut entry = uniform_entry(0, wgpu::ShaderStages::VERTEX);
        if let wgpu::BindingType::Buffer {
            has_dynamic_offset,
            min_binding_size,
            ..
        } = &mut entry.ty
        {
            *has_dynamic_offset = true;
            *min_binding_size = wgpu::BufferSize::new(std::mem::size_of::<LightUniform>() as u64);
        }
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon shadow depth layout"),
            entries: &[entry],
        });
        let stride = u64::from(device.limits().min_uniform_buffer_offset_alignment)
            .max(std::mem::size_of::<LightUniform>() as u64);
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon shadow depth uniform"),
            size: stride * MAX_LAYERS as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon shadow depth bind group"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &uniform,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<LightUniform>() as u64),
                }),
            }],
        });
        let pipeline_layout =
            one_group_layout(device, "gnomon shadow depth pipeline layout", &layout);
        let cull_mode = match options.cull {
            DepthCull::Back => Some(wgpu::Face::Back),
            DepthCull::Front => Some(wgpu::Face::Front),
            DepthCull::None => None,
        };
        let mut depth = depth_state(SHADOW_FORMAT, true, wgpu::CompareFunction::Less);
        depth.bias = wgpu::DepthBiasState {
            constant: options.depth_bias_constant,
            slope_scale: options.depth_bias_slope,
            clamp: 0.0,
        };
        let (vertex, instance) = vertex_layout.attributes();
        let buffers = vertex_layout.buffers(&vertex, &instance);
        let pipeline = specialised_scene_pipeline(
            device,
            "gnomon shadow depth pipeline",
            &pipeline_layout,
            &shader,
            "vs_main",
            None,
            Some(depth),
            cull_mode,
            &buffers,
            &[],
        );
        Self {
            pipeline,
            uniform,
            bind_group,
            stride,
            vertex_layout,
        }
    }

    /// Records one depth pass per layer: the casters (a [`GpuScene`], or a host's
    /// [`ShadowCasters`]) seen through each matrix into its target (a 2-D
    /// [`SHADOW_FORMAT`] view, for example one layer of an array), cleared to 1 first. The
    /// matrices are written to the pass's buffer at once, so record it once per submission.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for more than [`MAX_LAYERS`] layers, or casters whose
    /// vertex layout is not the one the pass was made for.
    pub fn record<C: ShadowCasters + ?Sized>(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &C,
        layers: &[(Mat4, &wgpu::TextureView)],
    ) -> Result<(), GpuError> {
        if scene.vertex_layout() != self.vertex_layout {
            return Err(GpuError::InvalidArgument(format!(
                "the casters' vertex layout {:?} is not the layout this shadow depth pass \
                 was made for, {:?}",
                scene.vertex_layout(),
                self.vertex_layout
            )));
        }
        if layers.len() > MAX_LAYERS {
            return Err(GpuError::InvalidArgument(format!(
                "{} shadow-map layers; at most {MAX_LAYERS}",
                layers.len()
            )));
        }
        for (slot, (m, target)) in layers.iter().enumerate() {
            let offset = self.stride * slot as u64;
            queue.write_buffer(
                &self.uniform,
                offset,
                bytemuck::bytes_of(&LightUniform {
                    light_clip_from_world: m.to_cols_array_2d(),
                }),
            );
            self.record_layer(encoder, scene, offset as u32, target);
        }
        Ok(())
    }

    fn record_layer<C: ShadowCasters + ?Sized>(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &C,
        offset: u32,
        target: &wgpu::TextureView,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("gnomon shadow depth pass"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: target,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[offset]);
        scene.draw_casters(&mut pass);
    }
}

/// How the receiver's lookup is biased (the lecture's "Other bias methods").
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LookupBias {
    /// None: the raw comparison (acne everywhere surfaces face the light at an angle).
    None,
    /// A constant in depth units subtracted from the receiver's depth.
    Constant(f32),
    /// `gnomon_shadowmath::bias::slope_scaled_depth`: `slope * tan θ + constant`, clamped
    /// to `max`, all in depth units.
    SlopeScaled {
        /// Depth units.
        constant: f32,
        /// Depth units per unit of tan θ.
        slope: f32,
        /// The clamp, depth units.
        max: f32,
    },
    /// `gnomon_shadowmath::bias::is_lit_relative`: lit when `depth * (1 - epsilon)` is
    /// not beyond the stored depth.
    Relative(f32),
    /// `gnomon_shadowmath::bias::normal_offset_world` with this many texels at grazing
    /// incidence, the texel size measured per fragment.
    NormalOffset(f32),
    /// Receiver-plane depth bias (Isidoro 2006): the receiver's plane, from its screen
    /// derivatives, is evaluated at the centre of the texel the lookup reads, plus this
    /// constant. Falls back to the constant alone where the plane is edge-on in the map.
    ReceiverPlane(f32),
    /// gnomon-shadowmath's automatic bias: a normal offset of `(√2/2 + r) t sin θ` from
    /// the map's local texel size `t` (measured per fragment from the map's uv Jacobian,
    /// so warped and non-square texels work) and the filter radius `r` (0 for nearest
    /// lookups), a corner margin of half a texel width along the light, and a 1e-6 depth
    /// constant.
    Automatic,
}

impl LookupBias {
    /// A slope-scaled bias derived from an orthographic map instead of tuned by hand: the
    /// depth change across half a texel diagonal per unit of tan θ, `slope = (√2/2) t z'`,
    /// where `t` is the map's texel size in world units (from its x row) and `z'` its depth
    /// per world unit (its z row), plus a 1e-6 constant for Depth32Float rounding, clamped
    /// at `max_texels` texels of lateral error. `None` for a matrix that is not an
    /// orthographic map (w depends on position) or is singular.
    #[must_use]
    pub fn slope_scaled_for_map(
        light_clip_from_world: Mat4,
        resolution: u32,
        max_texels: f32,
    ) -> Option<Self> {
        let m = light_clip_from_world;
        let w_row = m.row(3);
        if w_row.truncate().length_squared() > 0.0 || w_row.w == 0.0 || resolution == 0 {
            return None;
        }
        let x_per_world = m.row(0).truncate().length() / w_row.w;
        let z_per_world = m.row(2).truncate().length() / w_row.w;
        if !(x_per_world > 0.0 && z_per_world > 0.0 && x_per_world.is_finite()) {
            return None;
        }
        let texel = 2.0 / (x_per_world * resolution as f32);
        let slope = std::f32::consts::FRAC_1_SQRT_2 * texel * z_per_world;
        Some(Self::SlopeScaled {
            constant: 1e-6,
            slope,
            max: slope * max_texels.max(0.0),
        })
    }
}

/// What the visibility pass writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VisibilityOutput {
    /// Visibility of the main light, 1 = lit.
    #[default]
    Visibility,
    /// One plus the cascade index (0 stays the background), plus half the blend weight of
    /// the next cascade in a blend band.
    CascadeIndex,
    /// Shadow-map texels per screen pixel (the larger side of a pixel's footprint in the
    /// map, in texels): above 1 the map is finer than the screen, below 1 it is blocky.
    TexelsPerPixel,
}

/// The most taps of a disk kernel (Poisson, Vogel, PCSS's search and filter).
pub const MAX_DISK_TAPS: u32 = 64;
/// The largest box kernel side, texels.
pub const MAX_BOX_SIZE: u32 = 17;

/// Which disk of taps a [`Filter::Disk`] or [`Filter::Pcss`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DiskKernel {
    /// A Poisson disk (Bridson's dart throwing, `gnomon_shadowmath::poisson_disk`).
    Poisson,
    /// A Vogel (golden-angle) spiral, `gnomon_shadowmath::vogel_disk`.
    #[default]
    Vogel,
}

/// A filter radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KernelRadius {
    /// In texels of the map that is looked up.
    Texels(f32),
    /// In world units across the light: converted per fragment with the local texel size,
    /// so the kernel keeps its world size across cascades and warps.
    World(f32),
}

/// How the visibility pass filters its comparisons (the lecture's PCF and PCSS).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Filter {
    /// One nearest texel, compared: hard shadows, exactly the lookup semantics.
    #[default]
    Nearest,
    /// The hardware 2×2: one tap of a comparison sampler with linear filtering, which
    /// weights the four nearest comparisons bilinearly.
    Hardware2x2,
    /// Castaño's tent PCF (2013): a `size` × `size` tent (3, 5 or 7 texels) from
    /// `((size + 1) / 2)²` taps of a linear comparison sampler, weighted as
    /// `gnomon_shadowmath::tent_taps` weights them.
    Tent {
        /// 3, 5 or 7.
        size: u32,
    },
    /// PCF over an odd `size` × `size` box of nearest comparisons (1 to
    /// [`MAX_BOX_SIZE`]), equally weighted.
    Box {
        /// The side, texels (odd).
        size: u32,
    },
    /// PCF over a disk of `taps` nearest comparisons, rotated per pixel by interleaved
    /// gradient noise, so that the banding of few taps becomes noise.
    Disk {
        /// Poisson or Vogel.
        kernel: DiskKernel,
        /// 1 to [`MAX_DISK_TAPS`].
        taps: u32,
        /// The disk's radius.
        radius: KernelRadius,
    },
    /// Percentage-closer soft shadows (Fernando 2005), for lights with a position (spot
    /// lights, and the proxy of an area light): a blocker search over the region the light
    /// can be seen through, the average blocker distance, the penumbra width
    /// `light_size (d_r − d_b) / d_b`, then disk PCF of that width.
    Pcss {
        /// The light's size (diameter), world units.
        light_size: f32,
        /// The nearest a blocker can be to the light, world units (the nearest caster):
        /// it bounds the search region.
        nearest_blocker: f32,
        /// Blocker-search taps, 1 to [`MAX_DISK_TAPS`].
        search_taps: u32,
        /// Filter taps, 1 to [`MAX_DISK_TAPS`].
        filter_taps: u32,
        /// Neither the search nor the filter reaches further than this, texels.
        max_radius_texels: f32,
    },
    /// PCSS's blocker search alone, its taps reused (after Filament's DPCF): the search disk's
    /// Vogel taps are ordered by radius, so its innermost `taps (radius / search)²` taps (at
    /// least 4) are the ones inside the penumbra radius PCSS would filter with, and their
    /// unblocked share is that PCF, at half PCSS's taps.
    ContactHardening {
        /// The light's size (diameter), world units.
        light_size: f32,
        /// The nearest a blocker can be to the light, world units.
        nearest_blocker: f32,
        /// Search taps, 1 to [`MAX_DISK_TAPS`].
        taps: u32,
        /// The search reaches no further than this, texels.
        max_radius_texels: f32,
    },
    /// Soft shadow mapping by backprojection (Guennebaud, Barthe and Paulin 2006, its
    /// flat, single-level variant): the region of the map through which the receiver can
    /// see the light is cut into `grid × grid` cells; each cell whose depth (at its centre
    /// texel) is in front of the receiver is a micro-occluder, a square at that depth,
    /// projected from the receiver onto the light's plane and clipped to the light's
    /// rectangle exactly (a projected square is a general quad on a tilted light); the
    /// clipped areas, summed and clamped to the light's area, are what is hidden. The
    /// light's centre is the map's position (the proxy spot light of an area light).
    Backprojection {
        /// The light's unit normal.
        light_normal: glam::Vec3,
        /// Its unit tangent (the rectangle's first axis), perpendicular to the normal.
        light_tangent: glam::Vec3,
        /// The rectangle's half extents along the tangent and the bitangent, world units
        /// (a disk is taken as the square of its area).
        half_extents: glam::Vec2,
        /// The nearest a blocker can be to the light, world units: it bounds the search.
        nearest_blocker: f32,
        /// Cells per side of the search region, 1 to [`MAX_BACKPROJECTION_GRID`].
        grid: u32,
        /// The search reaches no further than this, texels.
        max_radius_texels: f32,
    },
}

/// The most cells per side of a [`Filter::Backprojection`] search.
pub const MAX_BACKPROJECTION_GRID: u32 = 16;

impl Filter {
    /// Whether it searches for blockers (PCSS and its contact-hardening variant), which
    /// needs a light with a position.
    #[must_use]
    pub fn searches_blockers(&self) -> bool {
        matches!(
            self,
            Self::Pcss { .. } | Self::ContactHardening { .. } | Self::Backprojection { .. }
        )
    }

    /// `Ok` for settings the pass can run.
    ///
    /// # Errors
    /// A message naming the bad value.
    pub fn validate(&self) -> Result<(), String> {
        let taps_ok = |t: u32, what: &str| {
            if (1..=MAX_DISK_TAPS).contains(&t) {
                Ok(())
            } else {
                Err(format!("{what} {t} is not between 1 and {MAX_DISK_TAPS}"))
            }
        };
        let positive = |x: f32, what: &str| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(format!("{what} {x} is not a finite positive number"))
            }
        };
        match *self {
            Self::Nearest | Self::Hardware2x2 => Ok(()),
            Self::Tent { size } => {
                if matches!(size, 3 | 5 | 7) {
                    Ok(())
                } else {
                    Err(format!("tent size {size} is not 3, 5 or 7"))
                }
            }
            Self::Box { size } => {
                if size % 2 == 1 && size <= MAX_BOX_SIZE {
                    Ok(())
                } else {
                    Err(format!(
                        "box size {size} is not odd and at most {MAX_BOX_SIZE}"
                    ))
                }
            }
            Self::Disk { taps, radius, .. } => {
                taps_ok(taps, "disk taps")?;
                match radius {
                    KernelRadius::Texels(r) => positive(r, "disk radius (texels)"),
                    KernelRadius::World(r) => positive(r, "disk radius (world)"),
                }
            }
            Self::Pcss {
                light_size,
                nearest_blocker,
                search_taps,
                filter_taps,
                max_radius_texels,
            } => {
                positive(light_size, "PCSS light size")?;
                positive(nearest_blocker, "PCSS nearest blocker distance")?;
                positive(max_radius_texels, "PCSS largest radius")?;
                taps_ok(search_taps, "PCSS search taps")?;
                taps_ok(filter_taps, "PCSS filter taps")
            }
            Self::ContactHardening {
                light_size,
                nearest_blocker,
                taps,
                max_radius_texels,
            } => {
                positive(light_size, "contact-hardening light size")?;
                positive(
                    nearest_blocker,
                    "contact-hardening nearest blocker distance",
                )?;
                positive(max_radius_texels, "contact-hardening largest radius")?;
                taps_ok(taps, "contact-hardening taps")
            }
            Self::Backprojection {
                light_normal,
                light_tangent,
                half_extents,
                nearest_blocker,
                grid,
                max_radius_texels,
            } => {
                let unit = |v: glam::Vec3| v.is_finite() && (v.length() - 1.0).abs() < 1e-3;
                if !(unit(light_normal) && unit(light_tangent)) {
                    return Err(
                        "backprojection: the light's normal and tangent must be unit vectors"
                            .into(),
                    );
                }
                if light_normal.dot(light_tangent).abs() > 1e-3 {
                    return Err(
                        "backprojection: the light's tangent must be perpendicular to its normal"
                            .into(),
                    );
                }
                positive(half_extents.x, "backprojection light half width")?;
                positive(half_extents.y, "backprojection light half height")?;
                positive(nearest_blocker, "backprojection nearest blocker distance")?;
                positive(max_radius_texels, "backprojection largest radius")?;
                if (1..=MAX_BACKPROJECTION_GRID).contains(&grid) {
                    Ok(())
                } else {
                    Err(format!(
                        "backprojection grid {grid} is not between 1 and {MAX_BACKPROJECTION_GRID}"
                    ))
                }
            }
        }
    }

    /// The unit-disk taps the shader reads (empty for box and single-tap filters).
    #[must_use]
    pub fn disk_taps(&self) -> Vec<glam::Vec2> {
        let disk = |kernel: DiskKernel, n: u32| match kernel {
            DiskKernel::Vogel => gnomon_shadowmath::kernels::vogel_disk(n, 0.0),
            DiskKernel::Poisson => {
                // The widest spacing whose dart throwing fills the unit disk with at least
                // n points, so that the first n cover the whole disk.
                let n = n.max(1) as usize;
                let mut spacing = 2.0 / (n as f32).sqrt();
                loop {
                    let taps = gnomon_shadowmath::kernels::poisson_disk(spacing, 4 * n, 7);
                    if taps.len() >= n || spacing <= 0.011 {
                        break taps.into_iter().take(n).collect();
                    }
                    spacing *= 0.95;
                }
            }
        };
        match *self {
            Self::Disk { kernel, taps, .. } => disk(kernel, taps),
            // PCSS searches and filters with one Vogel disk of the larger count: the search
            // reads its first `search_taps`, the filter its first `filter_taps`.
            Self::Pcss {
                search_taps,
                filter_taps,
                ..
            } => disk(DiskKernel::Vogel, search_taps.max(filter_taps)),
            Self::ContactHardening { taps, .. } => disk(DiskKernel::Vogel, taps),
            _ => Vec::new(),
        }
    }
}

/// Per-frame values of the visibility pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisibilityFrame {
    /// The camera.
    pub clip_from_world: Mat4,
    /// The view depth of a world point is `dot(xyz, p) + w` (the camera's forward axis);
    /// cascades are chosen by it.
    pub view_depth: Vec4,
    /// The maps' matrices, one per layer of the shadow-map array: the first
    /// `cascade_count` are used, or all six faces of a point light.
    pub light_clip_from_world: [Mat4; MAX_LAYERS],
    /// 1 for a single map, up to [`MAX_CASCADES`] (directional lights only).
    pub cascade_count: u32,
    /// The `cascade_count + 1` split distances in view depth; unused entries are ignored.
    pub splits: [f32; MAX_CASCADES + 1],
    /// The fraction of each cascade's depth range (0..1) that fades into the next.
    pub blend_band: f32,
    /// The main light.
    pub light: FrameLight,
    /// The receiver-side bias.
    pub bias: LookupBias,
    /// The map's resolution, texels.
    pub map_resolution: u32,
    /// What to write.
    pub output: VisibilityOutput,
    /// How the comparisons are filtered.
    pub filter: Filter,
    /// For a face partition (`gnomon_shadowmath::partition`): each part's two wedge
    /// planes, and the map of a point is the part whose wedge holds it, not the cascade of
    /// its depth. `None`: maps are chosen by view depth.
    pub wedges: Option<[[Vec4; 2]; MAX_CASCADES]>,
}

impl VisibilityFrame {
    /// One map, `light_clip_from_world`, for `camera`, writing visibility.
    #[must_use]
    pub fn single(
        camera: &gnomon_shadowmath::Camera,
        light_clip_from_world: Mat4,
        light: FrameLight,
        bias: LookupBias,
        map_resolution: u32,
    ) -> Self {
        let mut maps = [Mat4::ZERO; MAX_LAYERS];
        maps[0] = light_clip_from_world;
        Self {
            clip_from_world: camera.clip_from_world(),
            view_depth: camera.forward.extend(-camera.forward.dot(camera.eye)),
            light_clip_from_world: maps,
            cascade_count: 1,
            splits: [0.0; MAX_CASCADES + 1],
            blend_band: 0.0,
            light,
            bias,
            map_resolution,
            output: VisibilityOutput::Visibility,
            filter: Filter::Nearest,
            wedges: None,
        }
    }
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct FrameUniform {
    clip_from_world: [[f32; 4]; 4],
    view_depth: [f32; 4],
    toward_light: [f32; 4],
    bias: [f32; 4],
    bias2: [f32; 4],
    cascade: [f32; 4],
    splits: [f32; 8],
    light_clip_from_world: [[[f32; 4]; 4]; MAX_LAYERS],
    // x: filter mode; y: box side or disk taps; z: disk radius; w: radius in world units
    // (1) or texels (0). PCSS: y filter taps, z largest radius (texels), w light size.
    filter: [f32; 4],
    // PCSS: x search taps, y nearest blocker distance; zw unused.
    filter2: [f32; 4],
    // The inverse of layer 0's matrix (PCSS turns blocker depths into distances with it).
    light_world_from_clip: [[f32; 4]; 4],
    // Unit-disk taps, two per vec4.
    taps: [[f32; 4]; (MAX_DISK_TAPS / 2) as usize],
    // A face partition's wedge planes, two per part.
    wedges: [[f32; 4]; 2 * MAX_CASCADES],
}

const _: () = assert!(std::mem::size_of::<FrameUniform>() == 560 + 32 + 64 + 512 + 128);

impl FrameUniform {
    /// The pipeline-overridable constants of visibility.wgsl, from the numbers the uniform
    /// carries: light kind, bias mode, filter, output.
    fn specialisation(&self) -> [u32; 4] {
        [
            self.toward_light[3],
            self.bias[3],
            self.filter[0],
            self.cascade[2],
        ]
        .map(|v| v as u32)
    }

    fn new(frame: &VisibilityFrame) -> Self {
        // bias: constant, normal offset texels, resolution, mode; bias2: slope, max,
        // epsilon, texel depth (the lookup library's GnomonBias, packed).
        let b = crate::wgsl::WgslBias::new(frame.bias);
        let (constant, offset, mode) = (b.constant, b.normal_offset_texels, b.mode as f32);
        let bias2 = [b.slope, b.max, b.epsilon, b.texel_depth];
        let output = match frame.output {
            VisibilityOutput::Visibility => 0.0,
            VisibilityOutput::CascadeIndex => 1.0,
            VisibilityOutput::TexelsPerPixel => 2.0,
        };
        let (filter, filter2) = match frame.filter {
            Filter::Nearest => ([0.0; 4], [0.0; 4]),
            Filter::Hardware2x2 => ([1.0, 0.0, 0.0, 0.0], [0.0; 4]),
            Filter::Box { size } => ([2.0, size as f32, 0.0, 0.0], [0.0; 4]),
            Filter::Tent { size } => ([5.0, size as f32, 0.0, 0.0], [0.0; 4]),
            Filter::Disk { taps, radius, .. } => {
                let (r, world) = match radius {
                    KernelRadius::Texels(r) => (r, 0.0),
                    KernelRadius::World(r) => (r, 1.0),
                };
                ([3.0, taps as f32, r, world], [0.0; 4])
            }
            Filter::Pcss {
                light_size,
                nearest_blocker,
                search_taps,
                filter_taps,
                max_radius_texels,
            } => (
                [4.0, filter_taps as f32, max_radius_texels, light_size],
                [search_taps as f32, nearest_blocker, 0.0, 0.0],
            ),
            Filter::ContactHardening {
                light_size,
                nearest_blocker,
                taps,
                max_radius_texels,
            } => (
                [6.0, taps as f32, max_radius_texels, light_size],
                [taps as f32, nearest_blocker, 0.0, 0.0],
            ),
            Filter::Backprojection {
                grid,
                nearest_blocker,
                half_extents,
                max_radius_texels,
                ..
            } => (
                [7.0, grid as f32, max_radius_texels, 0.0],
                [0.0, nearest_blocker, half_extents.x, half_extents.y],
            ),
        };
        let mut taps = [[0.0; 4]; (MAX_DISK_TAPS / 2) as usize];
        for (k, t) in frame
            .filter
            .disk_taps()
            .iter()
            .take(MAX_DISK_TAPS as usize)
            .enumerate()
        {
            taps[k / 2][2 * (k % 2)] = t.x;
            taps[k / 2][2 * (k % 2) + 1] = t.y;
        }
        // Backprojection has no taps: its light's frame takes their place.
        if let Filter::Backprojection {
            light_normal,
            light_tangent,
            ..
        } = frame.filter
        {
            taps[0] = light_normal.extend(0.0).to_array();
            taps[1] = light_tangent.extend(0.0).to_array();
        }
        let count = frame.cascade_count.clamp(1, MAX_CASCADES as u32);
        let mut splits = [0.0; 8];
        splits[..=MAX_CASCADES].copy_from_slice(&frame.splits);
        Self {
            clip_from_world: frame.clip_from_world.to_cols_array_2d(),
            view_depth: frame.view_depth.to_array(),
            toward_light: frame.light.to_uniform(),
            bias: [constant, offset, frame.map_resolution as f32, mode],
            bias2,
            cascade: [
                count as f32,
                frame.blend_band.clamp(0.0, 1.0),
                output,
                if frame.wedges.is_some() { 1.0 } else { 0.0 },
            ],
            splits,
            light_clip_from_world: frame.light_clip_from_world.map(|m| m.to_cols_array_2d()),
            filter,
            filter2,
            light_world_from_clip: frame.light_clip_from_world[0].inverse().to_cols_array_2d(),
            taps,
            wedges: frame.wedges.map_or([[0.0; 4]; 2 * MAX_CASCADES], |w| {
                let mut out = [[0.0; 4]; 2 * MAX_CASCADES];
                for (k, pair) in w.iter().enumerate() {
                    out[2 * k] = pair[0].to_array();
                    out[2 * k + 1] = pair[1].to_array();
                }
                out
            }),
        }
    }
}

/// Writes per-pixel visibility (1 = lit) from a shadow map, into a target of the format
/// it was made for (see [`crate::VISIBILITY_FORMATS`]).
#[derive(Debug)]
pub struct VisibilityPass {
    shader: wgpu::ShaderModule,
    pipeline_layout: wgpu::PipelineLayout,
    visibility_format: wgpu::TextureFormat,
    /// One pipeline per specialisation (light kind, bias mode, filter, output), made on
    /// first use: the shader's branches on them are pipeline-overridable constants, so the
    /// driver compiles only the lookup a frame takes (the hard lookup 7.4× faster on
    /// llvmpipe GL than one pipeline branching on uniforms, BENCHMARKS.md).
    pipelines: std::sync::Mutex<std::collections::HashMap<[u32; 4], wgpu::RenderPipeline>>,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    sampler: wgpu::Sampler,
    linear_sampler: wgpu::Sampler,
    /// Backprojection's min/max hierarchy: its pass, and the last map size's levels.
    hierarchy_pass: DepthHierarchyPass,
    hierarchy: std::sync::Mutex<Option<std::sync::Arc<DepthHierarchy>>>,
    /// A 1 × 1 stand-in, bound where no hierarchy is read.
    no_hierarchy: DepthHierarchy,
    capabilities: Capabilities,
}

impl VisibilityPass {
    /// Creates the pass's pipeline, sampler and buffers, writing the adapter's visibility
    /// format.
    #[must_use]
    pub fn new(device: &wgpu::Device, capabilities: &Capabilities) -> Self {
        let visibility_format = capabilities.visibility_format;
        let shader = scene_shader(
            device,
            "gnomon visibility.wgsl",
            &format!(
                "{}\n{}",
                crate::wgsl::SHADOW_LOOKUP,
                include_str!("../../shaders/visibility.wgsl")
            ),
        );
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon visibility layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                texture_entry(
                    1,
                    wgpu::TextureSampleType::Depth,
                    wgpu::TextureViewDimension::D2Array,
                ),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
                // The same map read as raw depths, for PCSS's blocker search.
                texture_entry(
                    3,
                    wgpu::TextureSampleType::Float { filterable: false },
                    wgpu::TextureViewDimension::D2Array,
                ),
                // Backprojection's min/max hierarchy: two levels, min and max apart, as the
                // depths' bits.
                texture_entry(
                    4,
                    wgpu::TextureSampleType::Uint,
                    wgpu::TextureViewDimension::D2Array,
                ),
                texture_entry(
                    5,
                    wgpu::TextureSampleType::Uint,
                    wgpu::TextureViewDimension::D2Array,
                ),
                texture_entry(
                    6,
                    wgpu::TextureSampleType::Uint,
                    wgpu::TextureViewDimension::D2Array,
                ),
                texture_entry(
                    7,
                    wgpu::TextureSampleType::Uint,
                    wgpu::TextureViewDimension::D2Array,
                ),
            ],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon visibility uniform"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // Nearest texel, compared: hard shadows exactly as the lookup semantics define.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("gnomon shadow comparison sampler"),
            compare: Some(wgpu::CompareFunction::LessEqual),
            mag_filter: wgpu::FilterMode::Nearest,
            min_filter: wgpu::FilterMode::Nearest,
            ..wgpu::SamplerDescriptor::default()
        });
        // The hardware 2×2: the four nearest comparisons, weighted bilinearly.
        let linear_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("gnomon shadow linear comparison sampler"),
            compare: Some(wgpu::CompareFunction::LessEqual),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..wgpu::SamplerDescriptor::default()
        });
        let pipeline_layout =
            one_group_layout(device, "gnomon visibility pipeline layout", &layout);
        let pass = Self {
            shader,
            pipeline_layout,
            visibility_format,
            pipelines: std::sync::Mutex::default(),
            layout,
            uniform,
            sampler,
            linear_sampler,
            hierarchy_pass: DepthHierarchyPass::new(device),
            hierarchy: std::sync::Mutex::default(),
            no_hierarchy: DepthHierarchy::new(device, capabilities, 0, 1),
            capabilities: capabilities.clone(),
        };
        // The plain hard-shadow lookup is made at once, so that a shader error shows here.
        // (All zeros: a directional light, the plain bias, nearest, visibility.)
        pass.pipeline(device, &FrameUniform::zeroed());
        pass
    }

    /// The pipeline specialised for `uniform`'s light kind, bias mode, filter and output.
    fn pipeline(&self, device: &wgpu::Device, uniform: &FrameUniform) -> wgpu::RenderPipeline {
        let key = uniform.specialisation();
        let mut cache = self
            .pipelines
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        cache
            .entry(key)
            .or_insert_with(|| {
                let constants = [
                    ("LIGHT_KIND", f64::from(key[0])),
                    ("BIAS_MODE", f64::from(key[1])),
                    ("FILTER", f64::from(key[2])),
                    ("OUTPUT", f64::from(key[3])),
                ];
                specialised_scene_pipeline(
                    device,
                    "gnomon visibility pipeline",
                    &self.pipeline_layout,
                    &self.shader,
                    "vs_main",
                    Some(("fs_main", self.visibility_format)),
                    Some(depth_state(
                        CAMERA_DEPTH_FORMAT,
                        true,
                        wgpu::CompareFunction::Less,
                    )),
                    None,
                    &crate::scene::SCENE_LAYOUTS,
                    &constants,
                )
            })
            .clone()
    }

    /// Records the camera pass: `scene` into `visibility` (a view of the pass's format,
    /// cleared to 0) with `depth` (a [`CAMERA_DEPTH_FORMAT`] view, cleared to 1), reading
    /// `shadow_map` (a [`SHADOW_FORMAT`] 2-D array view with at least
    /// `frame.cascade_count` layers). The frame is written to the pass's buffer at once, so
    /// record it once per submission.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        frame: &VisibilityFrame,
        shadow_map: &wgpu::TextureView,
        visibility: &wgpu::TextureView,
        depth: &wgpu::TextureView,
    ) {
        let mut uniform = FrameUniform::new(frame);
        // Backprojection searches its kernel in the map's min/max hierarchy, built here
        // before the pass.
        let hierarchy = match &frame.filter {
            Filter::Backprojection { .. } => {
                let layers = match frame.light {
                    FrameLight::Point(_) => 6,
                    _ => frame.cascade_count.max(1),
                };
                let mut cached = self
                    .hierarchy
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
                let fits = cached
                    .as_ref()
                    .is_some_and(|h| h.resolution == frame.map_resolution && h.layers == layers);
                if !fits {
                    *cached = Some(std::sync::Arc::new(DepthHierarchy::new(
                        device,
                        &self.capabilities,
                        frame.map_resolution,
                        layers,
                    )));
                }
                let h = cached.clone().expect("made above");
                self.hierarchy_pass.record(device, encoder, shadow_map, &h);
                uniform.filter2[0] = 1.0;
                Some(h)
            }
            _ => None,
        };
        let levels = hierarchy
            .as_deref()
            .map_or(&self.no_hierarchy.levels, |h| &h.levels);
        let pipeline = self.pipeline(device, &uniform);
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&uniform));
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon visibility bind group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(shadow_map),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(
                        if matches!(frame.filter, Filter::Hardware2x2 | Filter::Tent { .. }) {
                            &self.linear_sampler
                        } else {
                            &self.sampler
                        },
                    ),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(shadow_map),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::TextureView(&levels[0].min),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: wgpu::BindingResource::TextureView(&levels[0].max),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: wgpu::BindingResource::TextureView(&levels[1].min),
                },
                wgpu::BindGroupEntry {
                    binding: 7,
                    resource: wgpu::BindingResource::TextureView(&levels[1].max),
                },
            ],
        });
        let mut pass = clearing_pass(
            encoder,
            "gnomon visibility pass",
            visibility,
            wgpu::Color::BLACK,
            Some(depth),
        );
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        scene.draw_all(&mut pass);
    }
}

/// A fragment-stage texture binding of `sample_type` and `view_dimension`.
pub(crate) fn texture_entry(
    binding: u32,
    sample_type: wgpu::TextureSampleType,
    view_dimension: wgpu::TextureViewDimension,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension,
            multisampled: false,
        },
        count: None,
    }
}

pub(crate) fn uniform_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A single-sample, single-layer 2-D texture of `(width, height)` texels usable as a render
/// attachment (plus `extra` usages): the targets every pass of this crate draws into.
#[must_use]
pub fn render_target(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    extra: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | extra,
        view_formats: &[],
    })
}

/// A shadow-map texture array of `layers` square layers of `resolution` texels, with its
/// array view (for [`VisibilityPass`]) and one 2-D view per layer (for
/// [`ShadowDepthPass`]). Where the adapter cannot view every layer count as an array (GL),
/// the texture has a spare layer or two ([`Capabilities::array_layers`]).
#[derive(Debug)]
pub struct ShadowMapArray {
    /// The texture.
    pub texture: wgpu::Texture,
    /// All layers, as a 2-D array view.
    pub array_view: wgpu::TextureView,
    /// Each layer, as a 2-D view.
    pub layer_views: Vec<wgpu::TextureView>,
}

impl ShadowMapArray {
    /// Creates the texture and its views. `layers` is clamped to 1..=[`MAX_LAYERS`].
    #[must_use]
    pub fn new(
        device: &wgpu::Device,
        capabilities: &Capabilities,
        resolution: u32,
        layers: u32,
    ) -> Self {
        let layers = layers.clamp(1, MAX_LAYERS as u32);
        let allocated = capabilities.array_layers(layers);
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("gnomon shadow map array"),
            size: wgpu::Extent3d {
                width: resolution,
                height: resolution,
                depth_or_array_layers: allocated,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: SHADOW_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let array_view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("gnomon shadow map array view"),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..wgpu::TextureViewDescriptor::default()
        });
        let layer_views = (0..layers)
            .map(|layer| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("gnomon shadow map layer view"),
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..wgpu::TextureViewDescriptor::default()
                })
            })
            .collect();
        Self {
            texture,
            array_view,
            layer_views,
        }
    }
}
