//! The shadow-map lookup's vocabulary, without wgpu: the main light as the lookup sees it,
//! how a lookup is biased and filtered, what it writes, and the per-frame values of the
//! visibility pass. The passes that read it ([`crate::VisibilityPass`], the VSM and
//! smoothie passes) and the WGSL lookup library ([`crate::wgsl`]) share these types.

use crate::error::SettingError;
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum VisibilityOutput {
    /// Visibility of the main light, 1 = lit.
    #[default]
    Visibility = 0,
    /// One plus the cascade index (0 stays the background), plus half the blend weight of
    /// the next cascade in a blend band.
    CascadeIndex = 1,
    /// Shadow-map texels per screen pixel (the larger side of a pixel's footprint in the
    /// map, in texels): above 1 the map is finer than the screen, below 1 it is blocky.
    TexelsPerPixel = 2,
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
    /// The setting out of its range, with its value ([`SettingError`]).
    pub fn validate(&self) -> Result<(), SettingError> {
        let taps = |t: u32, what: &str| SettingError::within(what, t, 1, MAX_DISK_TAPS);
        let positive = |x: f32, what: &str| SettingError::positive(what, x);
        match *self {
            Self::Nearest | Self::Hardware2x2 => Ok(()),
            Self::Tent { size } => {
                if matches!(size, 3 | 5 | 7) {
                    Ok(())
                } else {
                    Err(SettingError::new("tent size", size, "3, 5 or 7"))
                }
            }
            Self::Box { size } => {
                if size % 2 == 1 && size <= MAX_BOX_SIZE {
                    Ok(())
                } else {
                    Err(SettingError::new(
                        "box size",
                        size,
                        format!("odd and at most {MAX_BOX_SIZE}"),
                    ))
                }
            }
            Self::Disk {
                taps: n, radius, ..
            } => {
                taps(n, "disk taps")?;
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
                taps(search_taps, "PCSS search taps")?;
                taps(filter_taps, "PCSS filter taps")
            }
            Self::ContactHardening {
                light_size,
                nearest_blocker,
                taps: n,
                max_radius_texels,
            } => {
                positive(light_size, "contact-hardening light size")?;
                positive(
                    nearest_blocker,
                    "contact-hardening nearest blocker distance",
                )?;
                positive(max_radius_texels, "contact-hardening largest radius")?;
                taps(n, "contact-hardening taps")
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
                for (what, v) in [
                    ("backprojection light normal", light_normal),
                    ("backprojection light tangent", light_tangent),
                ] {
                    if !unit(v) {
                        return Err(SettingError::new(what, v, "a unit vector"));
                    }
                }
                if light_normal.dot(light_tangent).abs() > 1e-3 {
                    return Err(SettingError::new(
                        "backprojection light tangent",
                        light_tangent,
                        "perpendicular to the light's normal",
                    ));
                }
                positive(half_extents.x, "backprojection light half width")?;
                positive(half_extents.y, "backprojection light half height")?;
                positive(nearest_blocker, "backprojection nearest blocker distance")?;
                positive(max_radius_texels, "backprojection largest radius")?;
                SettingError::within("backprojection grid", grid, 1, MAX_BACKPROJECTION_GRID)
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

/// The kind of the main light, as the visibility shader's `LIGHT_KIND` constant takes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LightKind {
    /// One orthographic (or warped) map, or cascades.
    #[default]
    Directional = 0,
    /// One perspective map.
    Spot = 1,
    /// Six cube faces.
    Point = 2,
}

/// The bias formula the shader's `BIAS_MODE` constant selects (the numbers of each live in
/// the uniform's `GnomonBias`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum BiasMode {
    /// A constant depth bias and a normal offset, either possibly 0 (none, constant, normal
    /// offset and the automatic bias).
    #[default]
    Plain = 0,
    /// Slope-scaled, clamped.
    Slope = 1,
    /// Relative to the depth.
    Relative = 2,
    /// The receiver's plane at the texel centre.
    ReceiverPlane = 3,
}

/// The lookup the shader's `FILTER` constant selects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum FilterMode {
    /// One nearest comparison.
    #[default]
    Nearest = 0,
    /// The hardware 2×2.
    Hardware = 1,
    /// A box of nearest comparisons.
    Box = 2,
    /// A disk of taps.
    Disk = 3,
    /// PCSS.
    Pcss = 4,
    /// Castaño's tent.
    Tent = 5,
    /// Contact hardening from PCSS's search taps.
    Contact = 6,
    /// Backprojection.
    Backprojection = 7,
}

/// One variant of the visibility pipeline: its light kind, bias formula, filter and
/// output, chosen from a [`VisibilityFrame`]. Each is a pipeline-overridable constant of
/// the shader ([`constants`](Self::constants)), so the driver compiles only the lookup the
/// frame takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct VisibilityKey {
    /// `LIGHT_KIND`.
    pub light: LightKind,
    /// `BIAS_MODE`.
    pub bias: BiasMode,
    /// `FILTER`.
    pub filter: FilterMode,
    /// `OUTPUT`.
    pub output: VisibilityOutput,
}

impl LookupBias {
    /// The formula the shader applies for this bias.
    #[must_use]
    pub fn mode(&self) -> BiasMode {
        match self {
            Self::SlopeScaled { .. } => BiasMode::Slope,
            Self::Relative(_) => BiasMode::Relative,
            Self::ReceiverPlane(_) => BiasMode::ReceiverPlane,
            Self::None | Self::Constant(_) | Self::NormalOffset(_) | Self::Automatic => {
                BiasMode::Plain
            }
        }
    }
}

impl Filter {
    /// The shader's lookup for this filter.
    #[must_use]
    pub fn mode(&self) -> FilterMode {
        match self {
            Self::Nearest => FilterMode::Nearest,
            Self::Hardware2x2 => FilterMode::Hardware,
            Self::Box { .. } => FilterMode::Box,
            Self::Tent { .. } => FilterMode::Tent,
            Self::Disk { .. } => FilterMode::Disk,
            Self::Pcss { .. } => FilterMode::Pcss,
            Self::ContactHardening { .. } => FilterMode::Contact,
            Self::Backprojection { .. } => FilterMode::Backprojection,
        }
    }
}

impl FrameLight {
    /// The light's kind.
    #[must_use]
    pub fn kind(&self) -> LightKind {
        match self {
            Self::Directional(_) => LightKind::Directional,
            Self::Spot(_) => LightKind::Spot,
            Self::Point(_) => LightKind::Point,
        }
    }
}

impl VisibilityKey {
    /// The variant `frame` takes.
    #[must_use]
    pub fn of(frame: &VisibilityFrame) -> Self {
        Self {
            light: frame.light.kind(),
            bias: frame.bias.mode(),
            filter: frame.filter.mode(),
            output: frame.output,
        }
    }

    /// The shader's override constants, by name.
    #[must_use]
    pub fn constants(&self) -> [(&'static str, f64); 4] {
        [
            ("LIGHT_KIND", f64::from(self.light as u32)),
            ("BIAS_MODE", f64::from(self.bias as u32)),
            ("FILTER", f64::from(self.filter as u32)),
            ("OUTPUT", f64::from(self.output as u32)),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The uniform's fourth number of a light is its kind, as the shared shaders read it.
    #[test]
    fn a_frame_light_carries_its_kind_in_the_uniform() {
        for light in [
            FrameLight::Directional(Vec3::Y),
            FrameLight::Spot(Vec3::ONE),
            FrameLight::Point(Vec3::ONE),
        ] {
            assert_eq!(light.to_uniform()[3], light.kind() as u32 as f32);
        }
    }

    /// Every bias and filter takes the shader variant of its formula.
    #[test]
    fn each_bias_and_filter_takes_its_variant() {
        assert_eq!(LookupBias::Automatic.mode(), BiasMode::Plain);
        assert_eq!(LookupBias::NormalOffset(1.0).mode(), BiasMode::Plain);
        assert_eq!(LookupBias::Relative(1e-3).mode(), BiasMode::Relative);
        assert_eq!(
            LookupBias::ReceiverPlane(1e-5).mode(),
            BiasMode::ReceiverPlane
        );
        assert_eq!(
            LookupBias::SlopeScaled {
                constant: 0.0,
                slope: 1.0,
                max: 1.0
            }
            .mode(),
            BiasMode::Slope
        );
        assert_eq!(Filter::Tent { size: 5 }.mode(), FilterMode::Tent);
        assert_eq!(Filter::Box { size: 3 }.mode(), FilterMode::Box);
        assert_eq!(Filter::Hardware2x2.mode(), FilterMode::Hardware);
    }
}
