//! Projected-texture shadows (lecture, "Using textures") as a technique: the occluder
//! texture, then the receivers.

use super::interface::{FrameInputs, FrameTargets, FrameTechnique, Prepare, Recorder};
use super::shadow_map::{ShadowMapSettings, fit_for_camera};
use crate::error::GpuError;
use crate::kit::CAMERA_DEPTH_FORMAT;
use crate::passes::projected::ProjectedTexturePass;
use crate::scene::directional;
use glam::Mat4;
use gnomon_geometry::scene::Scene;
use gnomon_geometry::scene::SceneLight;
use gnomon_shadowmath::{Camera, Fit, FocusOptions, Warp};

pub(crate) struct Projected {
    pass: ProjectedTexturePass,
    depth: wgpu::TextureView,
    resolution: u32,
}

impl Projected {
    pub(crate) fn prepare(
        at: &Prepare<'_>,
        receivers: &[usize],
        resolution: u32,
    ) -> Result<Self, GpuError> {
        let pass = ProjectedTexturePass::new(
            at.device,
            at.capabilities.visibility_format,
            at.scene,
            &at.light,
            receivers,
            resolution,
        )?;
        let depth = at.attachment("gnomon projected depth", CAMERA_DEPTH_FORMAT);
        Ok(Self {
            pass,
            depth,
            resolution,
        })
    }
}

impl FrameTechnique for Projected {
    fn update(
        &mut self,
        _device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        let m = projected_light_matrix(frame.scene, &frame.light, frame.camera, self.resolution)?;
        self.pass.update(queue, &frame.light, frame.camera, m)
    }

    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        recorder.pass("projected texture", &mut |encoder| {
            self.pass.record_texture(encoder, targets.scene);
            Ok(())
        })?;
        recorder.pass("projected receivers", &mut |encoder| {
            self.pass
                .record_receivers(encoder, targets.scene, targets.visibility, &self.depth);
            Ok(())
        })
    }
}

/// The light matrix of projected-texture shadows: a map fitted to the view like a
/// focused shadow map (tight, unwarped) of `resolution` texels.
pub(crate) fn projected_light_matrix(
    scene: &Scene,
    light: &SceneLight,
    camera: &Camera,
    resolution: u32,
) -> Result<Mat4, GpuError> {
    let direction = directional(light, "projected-texture shadows")?;
    let light = gnomon_shadowmath::Light::Directional { direction };
    let settings = ShadowMapSettings {
        focus: FocusOptions {
            fit: Fit::Tight,
            warp: Warp::None,
            resolution,
        },
        ..ShadowMapSettings::default()
    };
    let bounds = super::kit::scene_bounds(scene)
        .ok_or_else(|| GpuError::InvalidArgument("the scene has no vertices".into()))?;
    let maps = fit_for_camera(&bounds, camera, &light, &settings)?.maps;
    maps.into_iter()
        .flatten()
        .next()
        .map(|m| m.light_clip_from_world)
        .ok_or_else(|| GpuError::InvalidArgument("the light sees nothing of the view".into()))
}
