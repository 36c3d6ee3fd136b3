//! Ambient occlusion, the lecture's last part: the sky's occlusion per pixel, written into
//! the technique's target (0 = open sky, 1 = fully occluded), the quantity of the ray-traced
//! reference (`gnomon_geometry::reference::Quantity::Ao`) with the same radius.
//!
//! - [`SsaoSettings`]: Crytek-style SSAO from a G-buffer;
//! - [`GtaoSettings`]: ground-truth AO (horizon search) from a G-buffer;
//! - [`super::baked_ao`]: per-vertex or per-texel AO precomputed by ray casting when the
//!   technique is prepared, then drawn "at no extra cost";
//! - [`SsdoSettings`]: screen-space directional occlusion with a bounce, which writes light
//!   (the reference's `SkyBounce`), not occlusion.

use crate::error::{GpuError, SettingError};
use crate::kit::render_target;
use crate::passes::ao::{
    MAX_AO_BLUR, MAX_SSAO_SAMPLES, ScreenAoFrame, ScreenAoKind, ScreenAoPass, SsdoLight,
};
use crate::passes::deferred::{GBuffer, GBufferPass};
use crate::techniques::interface::{FrameInputs, FrameTargets, FrameTechnique, Prepare, Recorder};
use glam::{Mat4, Vec2, Vec3};
use gnomon_shadowmath::kernels::GTAO_QUALITY;
use gnomon_shadowmath::kernels::stratified_square;
use gnomon_shadowmath::kernels::{rotation_noise_tile, ssao_hemisphere};
use gnomon_shadowmath::{Camera, Light, Sky};

/// Crytek-style SSAO (see [`crate::ScreenAoPass`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SsaoSettings {
    /// Kernel points, 1..=[`MAX_SSAO_SAMPLES`].
    pub samples: u32,
    /// The radius, world units (the reference's maximum distance).
    pub radius: f32,
    /// The depth bias, world units: how far in front of a kernel point a surface must be
    /// to occlude it.
    pub bias: f32,
    /// The bilateral blur's side, pixels, 0..=[`MAX_AO_BLUR`] (0 or 1: none; 4 matches the
    /// noise tile).
    pub blur: u32,
    /// The seed of the kernel and of the rotation tile.
    pub seed: u64,
}

impl Default for SsaoSettings {
    fn default() -> Self {
        Self {
            samples: 16,
            radius: 1.0,
            bias: 0.02,
            blur: 4,
            seed: 7,
        }
    }
}

/// GTAO's quality levels: slices × steps per side, from [`GTAO_QUALITY`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GtaoQuality {
    /// 1 slice, 2 steps per side.
    Low,
    /// 2 × 2.
    Medium,
    /// 3 × 3.
    High,
    /// 9 × 3.
    Ultra,
}

impl GtaoQuality {
    /// Its (slices, steps per side).
    #[must_use]
    pub fn slices_and_steps(self) -> (u32, u32) {
        let (_, slices, steps) = GTAO_QUALITY[self as usize];
        (slices, steps)
    }

    /// Its name in [`GTAO_QUALITY`].
    #[must_use]
    pub fn name(self) -> &'static str {
        GTAO_QUALITY[self as usize].0
    }
}

/// Ground-truth AO (see [`crate::ScreenAoPass`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GtaoSettings {
    /// Slices and steps.
    pub quality: GtaoQuality,
    /// The radius, world units.
    pub radius: f32,
    /// The width over which occluders fade out before the radius, as a fraction of it
    /// (XeGTAO uses 0.615; a small one matches the reference's hard cut-off).
    pub falloff: f32,
    /// The bilateral blur's side, pixels (as [`SsaoSettings::blur`]).
    pub blur: u32,
    /// How far below each sample the horizon is taken, along the normal, world units: the
    /// receiver's own plane, reconstructed from depth with rounding, then stays under its
    /// tangent horizon.
    pub bias: f32,
}

impl Default for GtaoSettings {
    fn default() -> Self {
        Self {
            quality: GtaoQuality::High,
            radius: 1.0,
            falloff: 0.1,
            blur: 4,
            bias: 0.02,
        }
    }
}

/// Screen-space directional occlusion with one bounce (see [`crate::ScreenAoPass`] and
/// `gpu/shaders/ssdo.wgsl`): it writes the light of `sky` that reaches each pixel plus the
/// main light's bounce from nearby lit surfaces, the ray-traced reference's `SkyBounce`
/// quantity (`Sky` with `bounce` off). It needs the frame's shadow visibility.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SsdoSettings {
    /// Cosine-weighted directions, 1..=[`MAX_SSAO_SAMPLES`].
    pub directions: u32,
    /// Steps along each direction, 1..=16 (1 is the paper's single point).
    pub steps: u32,
    /// The radius, world units.
    pub radius: f32,
    /// The depth bias, world units (as [`SsaoSettings::bias`]).
    pub bias: f32,
    /// The bilateral blur's side, pixels (as [`SsaoSettings::blur`]).
    pub blur: u32,
    /// Whether blocked directions bring the main light's bounce.
    pub bounce: bool,
    /// The sky.
    pub sky: Sky,
    /// The seed of the directions and of the rotation tile.
    pub seed: u64,
}

impl Default for SsdoSettings {
    fn default() -> Self {
        Self {
            directions: 16,
            steps: 4,
            radius: 1.0,
            bias: 0.02,
            blur: 4,
            bounce: true,
            sky: Sky::default(),
            seed: 7,
        }
    }
}

/// The most steps along one SSDO direction.
pub const MAX_SSDO_STEPS: u32 = 16;

pub(crate) fn check_radius(radius: f32) -> Result<(), SettingError> {
    SettingError::positive("AO radius", radius)
}

fn check_blur(blur: u32) -> Result<(), SettingError> {
    SettingError::at_most("AO blur side (pixels)", blur, MAX_AO_BLUR)
}

/// Screen-space AO, prepared: its G-buffer (unless the frame lends one), the estimate and
/// the blur.
pub(crate) struct ScreenAo {
    gbuffer_pass: GBufferPass,
    gbuffer: GBuffer,
    pass: ScreenAoPass,
    /// The frame's values for a camera (SSDO's light is set each frame).
    spec: Box<dyn Fn(Camera) -> ScreenAoFrame>,
    /// This frame's values, set by the update.
    frame: Option<ScreenAoFrame>,
    raw: wgpu::TextureView,
    clip_from_world: Mat4,
    names: [&'static str; 3],
}

impl ScreenAo {
    /// `frame` gives the frame's values for each frame's camera; `radius` and `blur` are
    /// the ones it writes.
    fn new(
        at: &Prepare<'_>,
        kind: ScreenAoKind,
        (radius, blur): (f32, u32),
        frame: impl Fn(Camera) -> ScreenAoFrame + 'static,
    ) -> Result<Self, GpuError> {
        check_radius(radius)?;
        check_blur(blur)?;
        let format = at.capabilities.visibility_format;
        let raw = render_target(
            at.device,
            "gnomon raw ao",
            at.size,
            format,
            wgpu::TextureUsages::TEXTURE_BINDING,
        )
        .create_view(&wgpu::TextureViewDescriptor::default());
        Ok(Self {
            gbuffer_pass: GBufferPass::new(at.device, at.capabilities)?,
            gbuffer: GBuffer::new(at.device, at.capabilities, at.size)?,
            pass: ScreenAoPass::new(at.device, format, kind),
            raw,
            clip_from_world: Mat4::IDENTITY,
            names: match kind {
                ScreenAoKind::Ssao => ["ao g-buffer", "ssao", "ao blur"],
                ScreenAoKind::Gtao => ["ao g-buffer", "gtao", "ao blur"],
                ScreenAoKind::Ssdo => ["ao g-buffer", "ssdo", "ao blur"],
            },
            spec: Box::new(frame),
            frame: None,
        })
    }

    pub(crate) fn ssao(at: &Prepare<'_>, s: &SsaoSettings) -> Result<Self, GpuError> {
        SettingError::within("SSAO samples", s.samples, 1, MAX_SSAO_SAMPLES)?;
        SettingError::non_negative("SSAO bias", s.bias)?;
        let (radius, bias, blur) = (s.radius, s.bias, s.blur);
        let (kernel, noise) = (ssao_hemisphere(s.samples, s.seed), noise_tile(s.seed));
        let frame = move |camera| ScreenAoFrame {
            camera,
            radius,
            bias,
            kernel: kernel.clone(),
            slices: 0,
            steps: 0,
            falloff: 0.0,
            noise,
            blur,
            blur_depth_tolerance: 0.05,
            ssdo: None,
        };
        Self::new(at, ScreenAoKind::Ssao, (radius, blur), frame)
    }

    pub(crate) fn gtao(at: &Prepare<'_>, s: &GtaoSettings) -> Result<Self, GpuError> {
        if !(s.falloff.is_finite() && s.falloff > 0.0 && s.falloff <= 1.0) {
            return Err(SettingError::new(
                "GTAO falloff",
                s.falloff,
                "a fraction of the radius in (0, 1]",
            )
            .into());
        }
        SettingError::non_negative("GTAO bias", s.bias)?;
        let (slices, steps) = s.quality.slices_and_steps();
        let (radius, bias, blur, falloff) = (s.radius, s.bias, s.blur, s.falloff);
        let noise = noise_tile(0);
        let frame = move |camera| ScreenAoFrame {
            camera,
            radius,
            bias,
            kernel: Vec::new(),
            slices,
            steps,
            falloff,
            noise,
            blur,
            blur_depth_tolerance: 0.05,
            ssdo: None,
        };
        Self::new(at, ScreenAoKind::Gtao, (radius, blur), frame)
    }

    pub(crate) fn ssdo(at: &Prepare<'_>, s: &SsdoSettings) -> Result<Self, GpuError> {
        SettingError::within("SSDO directions", s.directions, 1, MAX_SSAO_SAMPLES)?;
        SettingError::within("SSDO steps per direction", s.steps, 1, MAX_SSDO_STEPS)?;
        SettingError::non_negative("SSDO bias", s.bias)?;
        s.sky
            .validate()
            .map_err(|e| GpuError::InvalidArgument(e.to_string()))?;
        // Stratified points of the unit square, which the shader shifts per pixel and maps
        // to cosine-weighted directions (as `cosine_hemisphere` does).
        let side = f64::from(s.directions).sqrt().ceil() as u32;
        let kernel: Vec<Vec3> = stratified_square(side, s.seed)
            .into_iter()
            .take(s.directions as usize)
            .map(|p| ((p + Vec2::ONE) * 0.5).extend(0.0))
            .collect();
        let (radius, bias, blur) = (s.radius, s.bias, s.blur);
        let (sky, bounce, steps) = (s.sky, s.bounce, s.steps);
        let noise = noise_tile(s.seed);
        let frame = move |camera| ScreenAoFrame {
            camera,
            radius,
            bias,
            kernel: kernel.clone(),
            slices: 0,
            steps: 0,
            falloff: 0.0,
            noise,
            blur,
            blur_depth_tolerance: 0.05,
            ssdo: Some(SsdoLight {
                sky,
                bounce,
                steps,
                light: crate::lookup::FrameLight::Directional(Vec3::Y),
                cone: None,
            }),
        };
        Self::new(at, ScreenAoKind::Ssdo, (radius, blur), frame)
    }
}

fn noise_tile(seed: u64) -> [Vec2; 16] {
    let tile = rotation_noise_tile(4, seed);
    std::array::from_fn(|i| tile[i])
}

impl FrameTechnique for ScreenAo {
    fn update(
        &mut self,
        _device: &wgpu::Device,
        _queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        let mut f = (self.spec)(*frame.camera);
        if let Some(ssdo) = &mut f.ssdo {
            let light =
                crate::techniques::kit::shading_light(&frame.light, frame.scene, frame.camera)?;
            ssdo.light = crate::techniques::kit::frame_light(&light);
            ssdo.cone = match light {
                Light::Spot {
                    direction,
                    half_angle_radians,
                    ..
                } => Some((direction, half_angle_radians.cos())),
                _ => None,
            };
        }
        self.clip_from_world = frame.camera.clip_from_world();
        self.frame = Some(f);
        Ok(())
    }

    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        let gbuffer = targets.gbuffer.unwrap_or(&self.gbuffer);
        recorder.pass(self.names[0], &mut |encoder| {
            // A deferred frame lends its G-buffer: nothing to draw.
            if targets.gbuffer.is_none() {
                self.gbuffer_pass.record(
                    targets.queue,
                    encoder,
                    targets.scene,
                    self.clip_from_world,
                    &self.gbuffer,
                );
            }
            Ok(())
        })?;
        recorder.pass(self.names[1], &mut |encoder| {
            self.pass.record_estimate(
                targets.device,
                targets.queue,
                encoder,
                self.frame
                    .as_ref()
                    .ok_or_else(super::shadow_map::not_updated)?,
                gbuffer,
                targets.lit,
                &self.raw,
            )
        })?;
        recorder.pass(self.names[2], &mut |encoder| {
            self.pass.record_blur(
                targets.device,
                encoder,
                gbuffer,
                &self.raw,
                targets.visibility,
            );
            Ok(())
        })
    }
}
