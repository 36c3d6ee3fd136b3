//! Variance shadow maps as a technique: the shadow-map technique's depth pass, then
//! [`VsmPass`]'s moments, blur, mip chain and Chebyshev visibility. Directional lights
//! (one focused, unwarped map) and spot lights, so also an area light through its proxy.

use super::diagnostics::Diagnostics;
use super::interface::{FrameInputs, FrameTargets, FrameTechnique, Prepare, Recorder};
use super::kit::scene_bounds;
use super::shadow_map::{ShadowMapSettings, ShadowMapTechnique, not_updated};
use crate::error::{GpuError, SettingError};
use crate::kit::CAMERA_DEPTH_FORMAT;
use crate::lookup::{Filter, FrameLight};
use crate::passes::vsm::{VsmFrame, VsmPass, VsmTargets};
use gnomon_geometry::scene::SceneLight;
use gnomon_shadowmath::Light;

/// The most texels the blur reaches on each side.
pub const MAX_VSM_BLUR: u32 = 16;

/// Which moments a variance shadow map keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MomentWarp {
    /// Depth and depth² (Donnelly & Lauritzen 2006).
    #[default]
    Variance,
    /// Exponential variance shadow maps (Lauritzen & McCool 2008): the moments of
    /// `exp(c+ d)` and `-exp(-c- d)`, whose bounds bleed far less. The exponents follow the
    /// format: (40, 5) in `Rgba32Float`, (5, 5) in `Rgba16Float` (`exp(2c)` must fit).
    Exponential,
}

/// EVSM's exponents for a moments format.
#[must_use]
pub fn evsm_exponents(format: wgpu::TextureFormat) -> (f32, f32) {
    if format == wgpu::TextureFormat::Rgba32Float {
        (40.0, 5.0)
    } else {
        (5.0, 5.0)
    }
}

/// Variance shadow maps: the settings.
#[derive(Debug, Clone, PartialEq)]
pub struct VsmSettings {
    /// The depth map: its resolution, fit and raster bias (no cascades, warps or filter).
    pub map: ShadowMapSettings,
    /// The separable box blur's half width, texels (0 to [`MAX_VSM_BLUR`]).
    pub blur_radius: u32,
    /// The smallest variance, in squared depth units (directional maps: NDC depth; spot
    /// maps: distance over the map's range).
    pub min_variance: f32,
    /// Light-bleeding reduction, 0 (none) to below 1.
    pub bleed_reduction: f32,
    /// Plain or exponential moments.
    pub warp: MomentWarp,
}

impl Default for VsmSettings {
    fn default() -> Self {
        Self {
            map: ShadowMapSettings {
                focus: gnomon_shadowmath::FocusOptions {
                    resolution: 1024,
                    ..gnomon_shadowmath::FocusOptions::default()
                },
                ..ShadowMapSettings::default()
            },
            blur_radius: 2,
            min_variance: 2e-6,
            bleed_reduction: 0.2,
            warp: MomentWarp::Variance,
        }
    }
}

impl VsmSettings {
    /// `Ok` for settings the technique can run.
    ///
    /// # Errors
    /// The setting out of its range, with its value ([`SettingError`]).
    pub fn validate(&self) -> Result<(), SettingError> {
        if self.map.cascades.is_some() || self.map.focus.warp != gnomon_shadowmath::Warp::None {
            return Err(SettingError::new(
                "variance shadow map",
                "cascaded or warped",
                "one unwarped map (no cascades or warps)",
            ));
        }
        if self.map.filter != Filter::Nearest {
            return Err(SettingError::new(
                "variance shadow map filter",
                format!("{:?}", self.map.filter),
                "nearest: the moments are filtered, not comparisons (no PCF kernel)",
            ));
        }
        SettingError::at_most("VSM blur radius", self.blur_radius, MAX_VSM_BLUR)?;
        SettingError::non_negative("VSM minimum variance", self.min_variance)?;
        SettingError::fraction("VSM light-bleeding reduction", self.bleed_reduction)
    }
}

/// The VSM technique, prepared.
pub(crate) struct Vsm {
    map: ShadowMapTechnique,
    pass: VsmPass,
    targets: VsmTargets,
    settings: VsmSettings,
    /// The moments' exponents (EVSM), from the moments' format.
    exponents: Option<(f32, f32)>,
    /// This frame's values, set by the update.
    frame: Option<VsmFrame>,
    camera_depth: wgpu::TextureView,
}

impl Vsm {
    pub(crate) fn prepare(at: &Prepare<'_>, settings: &VsmSettings) -> Result<Self, GpuError> {
        settings.validate()?;
        let format = match settings.warp {
            MomentWarp::Variance => at.capabilities.moments_format,
            MomentWarp::Exponential => at.capabilities.moments4_format,
        };
        let Some(format) = format else {
            return Err(GpuError::Unsupported {
                technique: "variance shadow maps".into(),
                needs:
                    "a renderable, filterable float format for the moments (Rg32Float, Rgba32Float or Rgba16Float)"
                        .into(),
            });
        };
        if matches!(at.light, SceneLight::Hard(Light::Point { .. })) {
            return Err(point_light());
        }
        let map = ShadowMapTechnique::prepare(at, &settings.map)?;
        let resolution = settings.map.focus.resolution;
        Ok(Self {
            exponents: (settings.warp == MomentWarp::Exponential).then(|| evsm_exponents(format)),
            settings: settings.clone(),
            frame: None,
            pass: VsmPass::new(at.device, format, at.capabilities.visibility_format),
            targets: VsmTargets::new(at.device, format, resolution),
            camera_depth: at.attachment("gnomon vsm camera depth", CAMERA_DEPTH_FORMAT),
            map,
        })
    }
}

fn point_light() -> GpuError {
    GpuError::InvalidArgument(
        "variance shadow maps take a directional or spot light (no cube maps)".into(),
    )
}

impl FrameTechnique for Vsm {
    fn diagnostics(&self) -> Diagnostics {
        self.map.diagnostics()
    }

    fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        self.map.update(device, queue, frame)?;
        let map_frame = self.map.frame()?;
        let light = map_frame.light;
        let range = match light {
            FrameLight::Point(_) => return Err(point_light()),
            FrameLight::Directional(_) => 1.0,
            FrameLight::Spot(p) => scene_bounds(frame.scene)
                .map_or(1.0, |b| {
                    b.corners()
                        .iter()
                        .map(|c| c.distance(p))
                        .fold(0.0_f32, f32::max)
                })
                .max(1e-3),
        };
        self.frame = Some(VsmFrame {
            clip_from_world: frame.camera.clip_from_world(),
            light_clip_from_world: map_frame.light_clip_from_world[0],
            light,
            min_variance: self.settings.min_variance,
            bleed_reduction: self.settings.bleed_reduction,
            range,
            blur_radius: self.settings.blur_radius,
            exponents: self.exponents,
        });
        Ok(())
    }

    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        let (device, queue) = (targets.device, targets.queue);
        let depth = &self.map.array().array_view;
        recorder.pass("shadow depth", &mut |encoder| {
            self.map.record_depth(targets, encoder)
        })?;
        recorder.pass("moments and blur", &mut |encoder| {
            let frame = self.frame.as_ref().ok_or_else(not_updated)?;
            self.pass
                .record_moments(device, queue, encoder, frame, depth, &self.targets);
            Ok(())
        })?;
        recorder.pass("mip chain", &mut |encoder| {
            self.pass.record_mips(device, encoder, depth, &self.targets);
            Ok(())
        })?;
        recorder.pass("visibility", &mut |encoder| {
            self.pass.record_visibility(
                device,
                encoder,
                targets.scene,
                depth,
                &self.targets,
                targets.visibility,
                &self.camera_depth,
            );
            Ok(())
        })
    }
}
