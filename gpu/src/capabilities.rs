//! What the adapter can do, asked once when the context is made and read by every pass.
//!
//! wgpu runs on WebGPU-class adapters (Vulkan, Metal, DX12) and on downlevel ones (GL/GLES,
//! WebGL2), and the two differ in ways that change pictures, not only speed. gnomon never
//! assumes a capability: it asks the adapter's downlevel flags, limits and per-format
//! features here, chooses formats from the answers, and a technique that cannot run says
//! which capability it lacks ([`GpuError::Unsupported`]).

use crate::error::GpuError;
use std::fmt;

/// The visibility (and later AO) target's format, chosen per adapter: the first of these
/// that the adapter can render to and sample.
///
/// | format | precision | enough for |
/// |---|---|---|
/// | `R32Float` | 24-bit mantissa | everything, debug views included |
/// | `R16Float` | 11-bit mantissa: steps of 1/2048 in [0.5, 1], exact for 0, 1 and small integers | hard visibility (1 bit), soft visibility and AO (8 bits and more), the cascade-index and texels-per-pixel debug views (3 significant digits) |
/// | `R8Unorm` | steps of 1/255 in [0, 1], clamped | hard visibility, soft visibility and AO at 8 bits; not the debug views (values above 1) |
///
/// The hard-shadow metrics threshold visibility at 0.5, so every format gives the same
/// mismatch counts; soft quantities measured on an 8-bit target carry an extra
/// quantisation error of up to 1/510.
pub const VISIBILITY_FORMATS: [wgpu::TextureFormat; 3] = [
    wgpu::TextureFormat::R32Float,
    wgpu::TextureFormat::R16Float,
    wgpu::TextureFormat::R8Unorm,
];

/// The adapter's answers, in the form the passes need.
#[derive(Debug, Clone, PartialEq)]
pub struct Capabilities {
    /// The backend (Vulkan, GL, Metal, DX12).
    pub backend: wgpu::Backend,
    /// The visibility target's format (see [`VISIBILITY_FORMATS`]).
    pub visibility_format: wgpu::TextureFormat,
    /// The depth-stencil format for stencil passes: `Depth32FloatStencil8` with the
    /// feature, otherwise `Depth24PlusStencil8`.
    pub depth_stencil_format: wgpu::TextureFormat,
    /// `Depth32Float` can be rendered and sampled with a comparison sampler (shadow maps).
    pub depth_comparison: bool,
    /// Depth textures can be copied to buffers (downlevel `DEPTH_TEXTURE_AND_BUFFER_COPIES`;
    /// GL cannot). Without it a depth buffer is read in a shader instead.
    pub depth_readback: bool,
    /// The raster depth bias may be clamped (downlevel `DEPTH_BIAS_CLAMP`; GL cannot).
    pub depth_bias_clamp: bool,
    /// Depth clipping can be turned off (`DEPTH_CLIP_CONTROL`), for infinite shadow volumes
    /// by depth clamping.
    pub unclipped_depth: bool,
    /// GPU timestamps around a pass's commands (`TIMESTAMP_QUERY` and
    /// `TIMESTAMP_QUERY_INSIDE_ENCODERS`).
    pub timestamps: bool,
    /// Compute shaders (downlevel `COMPUTE_SHADERS`).
    pub compute: bool,
    /// Storage buffers per shader stage (0 where compute is missing).
    pub storage_buffers_per_stage: u32,
    /// Indirect draws and dispatches (downlevel `INDIRECT_EXECUTION`).
    pub indirect: bool,
    /// The largest index value a draw may use: `u32::MAX` with downlevel
    /// `FULL_DRAW_INDEX_UINT32`, else 2^24 − 1 (all GLES 3.0 promises; wgpu does not check
    /// it, so gnomon does).
    pub max_index_value: u32,
    /// Indexed draws may add a base vertex (downlevel `BASE_VERTEX`); without it
    /// [`GpuScene`](crate::GpuScene) stores absolute indices.
    pub base_vertex: bool,
    /// The largest 2-D texture side, texels (shadow-map resolution and frame size).
    pub max_texture_side: u32,
    /// The most layers of an array texture.
    pub max_array_layers: u32,
    /// Whether an array texture with one layer, or with a multiple of six square layers, can
    /// be viewed as a 2-D array. GL cannot: its backend makes such textures `TEXTURE_2D` or
    /// `TEXTURE_CUBE_MAP`, and a 2-D array view of them reads garbage.
    pub any_array_layer_count: bool,
    /// The format of variance shadow maps' moments, rendered, filtered and mip-mapped:
    /// `Rg32Float` with `FLOAT32_FILTERABLE` where it is renderable, else `Rgba16Float`
    /// (core WebGPU: renderable and filterable everywhere, at half-float precision), or
    /// `None` where neither is.
    pub moments_format: Option<wgpu::TextureFormat>,
    /// The four-channel moments of exponential variance shadow maps: `Rgba32Float` with
    /// `FLOAT32_FILTERABLE` where it is renderable, else `Rgba16Float` (whose range limits the
    /// exponents), or `None`.
    pub moments4_format: Option<wgpu::TextureFormat>,
    /// The G-buffer's normal and material targets (deferred shading, screen-space AO):
    /// `Rgba32Float` where it is renderable (forward and deferred shading then agree to
    /// float rounding), else `Rgba16Float` (core WebGPU, and GL), or `None` where neither is.
    pub gbuffer_format: Option<wgpu::TextureFormat>,
    /// Whether passes are recorded inside debug groups (named regions a GPU debugger
    /// shows). Off on drivers of Mesa before 23: lavapipe of Mesa 22.3.6 crashes (SIGSEGV)
    /// in `vkCmdBeginDebugUtilsLabelEXT` when wgpu's debug flags enable the labels (debug
    /// builds, `WGPU_DEBUG=1`), and a release run on llvmpipe GL of the same Mesa crashed
    /// once where debug groups were the new code on its path; Mesa 23 and later were not
    /// tried here.
    pub debug_groups: bool,
}

/// Whether debug groups are safe on an adapter: not on a driver of Mesa before 23, Vulkan
/// or GL (see [`Capabilities::debug_groups`]).
#[must_use]
pub fn debug_groups_work(driver_info: &str) -> bool {
    let mesa_major = driver_info
        .split_once("Mesa ")
        .and_then(|(_, v)| v.split('.').next())
        .and_then(|major| major.trim().parse::<u32>().ok());
    mesa_major.is_none_or(|m| m >= 23)
}

impl Capabilities {
    /// Asks `adapter` (and `device`, for the features it was created with).
    ///
    /// # Errors
    /// [`GpuError::Unsupported`] when no visibility format is renderable, or the colour
    /// format of the shaded frame is not.
    pub fn new(adapter: &wgpu::Adapter, device: &wgpu::Device) -> Result<Self, GpuError> {
        let info = adapter.get_info();
        let downlevel = adapter.get_downlevel_capabilities().flags;
        let features = device.features();
        let limits = device.limits();
        let usable = |format: wgpu::TextureFormat, usages: wgpu::TextureUsages| {
            adapter
                .get_texture_format_features(format)
                .allowed_usages
                .contains(usages)
        };
        let target = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
        let visibility_format = VISIBILITY_FORMATS
            .into_iter()
            .find(|&f| usable(f, target | wgpu::TextureUsages::COPY_SRC))
            .ok_or_else(|| GpuError::Unsupported {
                technique: "every technique".into(),
                needs: "a renderable single-channel format (R32Float, R16Float or R8Unorm)".into(),
            })?;
        if !usable(crate::COLOUR_FORMAT, target | wgpu::TextureUsages::COPY_SRC) {
            return Err(GpuError::Unsupported {
                technique: "shaded frames".into(),
                needs: format!("a renderable {:?}", crate::COLOUR_FORMAT),
            });
        }
        let depth_stencil_format = if features.contains(wgpu::Features::DEPTH32FLOAT_STENCIL8) {
            wgpu::TextureFormat::Depth32FloatStencil8
        } else {
            wgpu::TextureFormat::Depth24PlusStencil8
        };
        let compute = downlevel.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS);
        let filterable_f32 = |format: wgpu::TextureFormat| {
            features.contains(wgpu::Features::FLOAT32_FILTERABLE)
                && usable(format, target)
                && adapter
                    .get_texture_format_features(format)
                    .flags
                    .contains(wgpu::TextureFormatFeatureFlags::FILTERABLE)
        };
        let half = usable(wgpu::TextureFormat::Rgba16Float, target)
            .then_some(wgpu::TextureFormat::Rgba16Float);
        let moments_format = if filterable_f32(wgpu::TextureFormat::Rg32Float) {
            Some(wgpu::TextureFormat::Rg32Float)
        } else {
            half
        };
        let moments4_format = if filterable_f32(wgpu::TextureFormat::Rgba32Float) {
            Some(wgpu::TextureFormat::Rgba32Float)
        } else {
            half
        };
        let gbuffer_format = [
            wgpu::TextureFormat::Rgba32Float,
            wgpu::TextureFormat::Rgba16Float,
        ]
        .into_iter()
        .find(|&f| usable(f, target));
        Ok(Self {
            debug_groups: debug_groups_work(&info.driver_info),
            gbuffer_format,
            moments_format,
            moments4_format,
            backend: info.backend,
            visibility_format,
            depth_stencil_format,
            depth_comparison: usable(crate::SHADOW_FORMAT, target)
                && downlevel.contains(wgpu::DownlevelFlags::COMPARISON_SAMPLERS),
            depth_readback: downlevel
                .contains(wgpu::DownlevelFlags::DEPTH_TEXTURE_AND_BUFFER_COPIES),
            depth_bias_clamp: downlevel.contains(wgpu::DownlevelFlags::DEPTH_BIAS_CLAMP),
            unclipped_depth: features.contains(wgpu::Features::DEPTH_CLIP_CONTROL),
            timestamps: features.contains(
                wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS,
            ),
            compute,
            storage_buffers_per_stage: if compute {
                limits.max_storage_buffers_per_shader_stage
            } else {
                0
            },
            indirect: downlevel.contains(wgpu::DownlevelFlags::INDIRECT_EXECUTION),
            max_index_value: if downlevel.contains(wgpu::DownlevelFlags::FULL_DRAW_INDEX_UINT32) {
                u32::MAX
            } else {
                (1 << 24) - 1
            },
            base_vertex: downlevel.contains(wgpu::DownlevelFlags::BASE_VERTEX),
            max_texture_side: limits.max_texture_dimension_2d,
            max_array_layers: limits.max_texture_array_layers,
            any_array_layer_count: info.backend != wgpu::Backend::Gl,
        })
    }

    /// Whether the visibility format holds values above 1 (the debug views need it).
    #[must_use]
    pub fn visibility_is_float(&self) -> bool {
        self.visibility_format != wgpu::TextureFormat::R8Unorm
    }

    /// How many layers to allocate for an array texture that must hold `layers` and be
    /// viewed as a 2-D array: `layers` itself where any count works, otherwise the next
    /// count that is at least 2 and not a multiple of 6 (see
    /// [`any_array_layer_count`](Self::any_array_layer_count)).
    #[must_use]
    pub fn array_layers(&self, layers: u32) -> u32 {
        let mut n = layers.max(1);
        if !self.any_array_layer_count {
            n = n.max(2);
            if n.is_multiple_of(6) {
                n += 1;
            }
        }
        n
    }

    /// `Ok` for a frame size the adapter can render: not empty, within its largest
    /// texture.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for an empty size; as
    /// [`check_texture_side`](Self::check_texture_side) for one too large.
    pub(crate) fn check_frame_size(&self, size: (u32, u32)) -> Result<(), GpuError> {
        if size.0 == 0 || size.1 == 0 {
            return Err(GpuError::InvalidArgument(format!("frame size {size:?}")));
        }
        self.check_texture_side("frames", size.0.max(size.1))
    }

    /// `Ok` when a square texture of `side` texels fits the adapter.
    ///
    /// # Errors
    /// [`GpuError::Unsupported`] naming `technique` and the limit.
    pub fn check_texture_side(&self, technique: &str, side: u32) -> Result<(), GpuError> {
        if side > self.max_texture_side {
            return Err(GpuError::Unsupported {
                technique: technique.into(),
                needs: format!(
                    "textures of {side} texels a side (this adapter's limit is {})",
                    self.max_texture_side
                ),
            });
        }
        Ok(())
    }
}

impl fmt::Display for Capabilities {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let yes = |b: bool| if b { "yes" } else { "no" };
        write!(
            f,
            "visibility {:?}, depth-stencil {:?}, depth readback {}, depth-bias clamp {}, \
             unclipped depth {}, timestamps {}, compute {} ({} storage buffers), indirect {}, \
             max index {}, max texture {}, moments {} (EVSM {}), G-buffer {}",
            self.visibility_format,
            self.depth_stencil_format,
            yes(self.depth_readback),
            yes(self.depth_bias_clamp),
            yes(self.unclipped_depth),
            yes(self.timestamps),
            yes(self.compute),
            self.storage_buffers_per_stage,
            yes(self.indirect),
            self.max_index_value,
            self.max_texture_side,
            self.moments_format
                .map_or("none".to_string(), |m| format!("{m:?}")),
            self.moments4_format
                .map_or("none".to_string(), |m| format!("{m:?}")),
            self.gbuffer_format
                .map_or("none".to_string(), |m| format!("{m:?}"))
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn caps(backend: wgpu::Backend) -> Capabilities {
        Capabilities {
            backend,
            visibility_format: wgpu::TextureFormat::R16Float,
            depth_stencil_format: wgpu::TextureFormat::Depth24PlusStencil8,
            depth_comparison: true,
            depth_readback: false,
            depth_bias_clamp: false,
            unclipped_depth: true,
            timestamps: true,
            compute: true,
            storage_buffers_per_stage: 16,
            indirect: true,
            max_index_value: (1 << 24) - 1,
            base_vertex: true,
            max_texture_side: 8192,
            max_array_layers: 256,
            any_array_layer_count: backend != wgpu::Backend::Gl,
            moments_format: Some(wgpu::TextureFormat::Rgba16Float),
            moments4_format: Some(wgpu::TextureFormat::Rgba16Float),
            gbuffer_format: Some(wgpu::TextureFormat::Rgba16Float),
            debug_groups: true,
        }
    }

    #[test]
    fn debug_groups_are_off_on_drivers_of_mesa_before_23() {
        assert!(!debug_groups_work("Mesa 22.3.6 (LLVM 15.0.6)"));
        assert!(debug_groups_work("Mesa 24.0.1"));
        assert!(!debug_groups_work("4.5 (Core Profile) Mesa 22.3.6"));
        assert!(debug_groups_work("4.6 (Core Profile) Mesa 24.1.0"));
        assert!(debug_groups_work("NVIDIA 550.54"));
        assert!(debug_groups_work(""));
    }

    #[test]
    fn gl_array_layer_counts_avoid_2d_and_cube_textures() {
        let gl = caps(wgpu::Backend::Gl);
        assert_eq!(gl.array_layers(1), 2);
        assert_eq!(gl.array_layers(4), 4);
        assert_eq!(gl.array_layers(6), 7);
        assert_eq!(gl.array_layers(12), 13);
        for n in 1..40 {
            let m = gl.array_layers(n);
            assert!(m >= n && m >= 2 && !m.is_multiple_of(6), "{n} -> {m}");
        }
        let vk = caps(wgpu::Backend::Vulkan);
        for n in 1..40 {
            assert_eq!(vk.array_layers(n), n);
        }
    }

    #[test]
    fn texture_limits_name_the_technique() {
        let c = caps(wgpu::Backend::Gl);
        assert!(c.check_texture_side("shadow map", 8192).is_ok());
        let e = c.check_texture_side("shadow map", 8193).unwrap_err();
        assert_eq!(
            e.to_string(),
            "shadow map is not supported on this adapter: it needs textures of 8193 texels a side (this adapter's limit is 8192)"
        );
    }
}
