//! gnomon's WGSL for a host renderer's own shaders.
//!
//! WGSL has no includes: paste [`SHADOW_LOOKUP`] before your shader's source and call its
//! `gnomon_*` functions. They are pure (every texture, sampler and number is a parameter;
//! no bindings, no globals), so they fit any bind-group layout. gnomon's own
//! [`VisibilityPass`](crate::VisibilityPass) is built on the same functions: what a host
//! calls is what gnomon's tests measure against the ray-traced reference.
//!
//! | function | what it does |
//! |---|---|
//! | `gnomon_map_point(m, p)` | the map point (u, v, depth, w) of a world point |
//! | `gnomon_map_covers(q)` | w > 0, uv and depth in [0, 1] (outside: lit) |
//! | `gnomon_cube_face(r)` | the cube face of a direction from a point light |
//! | `gnomon_texel_size_world(m, res, p, l)` | the map's local texel size, world units (warped maps too) |
//! | `gnomon_bias_offsets(m, res, p, n, l, cos, bias)` | the normal offset and the texel-depth term |
//! | `gnomon_receiver_plane(dpdx, dpdy)` | the receiver plane's depth gradient in uv |
//! | `gnomon_reference_depth(q, res, cos, bias, texel_depth, plane)` | the biased depth to compare |
//! | `gnomon_compare` / `gnomon_compare_layer` | one comparison (the hardware 2×2 with a linear comparison sampler) |
//! | `gnomon_tap_reference(reference, gradient, offset)` | a filter tap's depth on the receiver plane |
//! | `gnomon_pcf_box_layer(map, s, uv, layer, reference, res, side, gradient)` | box PCF |
//! | `gnomon_pcf_tent_layer(map, s, uv, layer, reference, res, n, gradient)` | Castaño's n×n tent from bilinear taps (a linear comparison sampler) |
//! | `gnomon_cascade(depth, splits, count, band)` | the cascade index and blend weight |
//! | `gnomon_shadow_visibility(map, s, m, res, p, n, l, bias)` | the whole lookup of one directional or spot map |
//!
//! The filters take a `texture_depth_2d_array` and a layer (a host with one map binds a
//! one-layer array); PCSS, the disk kernels and backprojection are not in the library yet:
//! they read the visibility pass's uniform.
//!
//! The bias is a `GnomonBias` struct; [`WgslBias`] is its Rust twin, made from a
//! [`LookupBias`] and written into the host's own uniform buffer.
//!
//! ```
//! use gnomon_gpu::{LookupBias, wgsl};
//!
//! let host_shader = format!(
//!     "{}\n@group(0) @binding(0) var map: texture_depth_2d;\n...",
//!     wgsl::SHADOW_LOOKUP
//! );
//! let bias = wgsl::WgslBias::new(LookupBias::Automatic);
//! assert_eq!(bytemuck::bytes_of(&bias).len(), 32);
//! # let _ = host_shader;
//! ```

use crate::lookup::{BiasMode, LookupBias};
use bytemuck::{Pod, Zeroable};

/// The shadow-map lookup library (`gpu/shaders/shadow_lookup.wgsl`).
pub const SHADOW_LOOKUP: &str = include_str!("../shaders/shadow_lookup.wgsl");

/// The WGSL `GnomonBias` struct of [`SHADOW_LOOKUP`], byte for byte (32 bytes, a valid
/// uniform member at any 16-byte offset).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct WgslBias {
    /// Depth units subtracted from the receiver's depth.
    pub constant: f32,
    /// Normal offset, texels at grazing incidence.
    pub normal_offset_texels: f32,
    /// The depth change over this many texel widths along the light, subtracted too.
    pub texel_depth: f32,
    /// The formula: a [`BiasMode`] (0 plain, 1 slope-scaled, 2 relative, 3 receiver-plane).
    pub mode: u32,
    /// Slope-scaled: depth units per unit of tan θ.
    pub slope: f32,
    /// Slope-scaled: the clamp.
    pub max: f32,
    /// Relative: the epsilon.
    pub epsilon: f32,
    /// Padding.
    pub pad: f32,
}

const _: () = assert!(std::mem::size_of::<WgslBias>() == 32);

impl WgslBias {
    /// The lookup's numbers for `bias`, as gnomon's visibility pass uses them.
    #[must_use]
    pub fn new(bias: LookupBias) -> Self {
        let plain = Self::zeroed();
        match bias {
            LookupBias::None => plain,
            LookupBias::Constant(c) => Self {
                constant: c,
                ..plain
            },
            LookupBias::SlopeScaled {
                constant,
                slope,
                max,
            } => Self {
                constant,
                mode: BiasMode::Slope as u32,
                slope,
                max,
                ..plain
            },
            LookupBias::Relative(epsilon) => Self {
                mode: BiasMode::Relative as u32,
                epsilon,
                ..plain
            },
            LookupBias::NormalOffset(t) => Self {
                normal_offset_texels: t,
                ..plain
            },
            LookupBias::ReceiverPlane(c) => Self {
                constant: c,
                mode: BiasMode::ReceiverPlane as u32,
                ..plain
            },
            LookupBias::Automatic => {
                // bias::automatic for a unit texel at grazing incidence: the shader
                // supplies the texel size and sin θ per fragment, and the corner margin
                // for a unit texel is the margin in texel widths.
                let b = gnomon_shadowmath::bias::automatic(1.0, 0.0, 0.0, f32::INFINITY);
                Self {
                    constant: b.constant_depth,
                    normal_offset_texels: b.normal_offset_world,
                    texel_depth: b.corner_world,
                    ..plain
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_library_names_every_function_of_its_table_and_declares_no_binding() {
        for f in [
            "fn gnomon_map_point(",
            "fn gnomon_map_covers(",
            "fn gnomon_cube_face(",
            "fn gnomon_texel_size_world(",
            "fn gnomon_bias_offsets(",
            "fn gnomon_receiver_plane(",
            "fn gnomon_reference_depth(",
            "fn gnomon_compare(",
            "fn gnomon_compare_layer(",
            "fn gnomon_cascade(",
            "fn gnomon_wedge(",
            "fn gnomon_tap_reference(",
            "fn gnomon_pcf_box_layer(",
            "fn gnomon_pcf_tent_layer(",
            "fn gnomon_shadow_visibility(",
        ] {
            assert!(SHADOW_LOOKUP.contains(f), "{f}");
        }
        assert!(!SHADOW_LOOKUP.contains("@group"));
        assert!(!SHADOW_LOOKUP.contains("var<private>"));
    }

    #[test]
    fn the_library_is_valid_wgsl_on_its_own() {
        let module = naga::front::wgsl::parse_str(SHADOW_LOOKUP).expect("parses");
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .expect("validates");
    }

    #[test]
    fn every_bias_maps_to_its_mode_and_numbers() {
        assert_eq!(WgslBias::new(LookupBias::None), WgslBias::zeroed());
        let slope = WgslBias::new(LookupBias::SlopeScaled {
            constant: 1e-4,
            slope: 2e-3,
            max: 1e-2,
        });
        assert_eq!((slope.mode, slope.slope, slope.max), (1, 2e-3, 1e-2));
        assert_eq!(WgslBias::new(LookupBias::Relative(1e-3)).mode, 2);
        assert_eq!(WgslBias::new(LookupBias::ReceiverPlane(1e-5)).mode, 3);
        let auto = WgslBias::new(LookupBias::Automatic);
        assert_eq!(auto.mode, 0);
        assert!(auto.normal_offset_texels > 0.7 && auto.texel_depth > 0.0);
    }
}
