//! A thin renderer composing the passes, for the CLI and the tests: shadow-map visibility
//! of a scene's directional main light through a camera.

use crate::context::{GpuContext, GpuError};
use crate::scene::GpuScene;
use crate::shadow_map::{
    CAMERA_DEPTH_FORMAT, DepthPassOptions, SHADOW_FORMAT, ShadowDepthPass, VISIBILITY_FORMAT,
    VisibilityFrame, VisibilityPass, render_target,
};
use gnomon_geometry::scene::{Scene, SceneLight};
use gnomon_shadowmath::{
    Aabb, Camera, FocusOptions, FocusedMap, Light, Projection, fit_directional,
};

/// How the receiver's lookup is biased.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LookupBias {
    /// None: the raw comparison (acne everywhere surfaces face the light at an angle).
    None,
    /// A constant in depth units.
    Constant(f32),
    /// gnomon-shadowmath's automatic bias: a normal offset of `(√2/2 + r) t sin θ` from
    /// the map's local texel size `t` (measured per fragment, so warped maps work) and the
    /// filter radius `r` (0 for nearest lookups), plus a 1e-6 depth constant.
    Automatic,
}

/// The shadow-map technique's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadowMapSettings {
    /// Focusing, warp and resolution.
    pub focus: FocusOptions,
    /// Depth-pass culling and raster bias.
    pub depth: DepthPassOptions,
    /// The receiver-side bias.
    pub bias: LookupBias,
    /// Use this `light_clip_from_world` instead of fitting one (custom fits, tests of the
    /// not-covered policy). Its texel size for the automatic bias is taken from its x row.
    pub map_override: Option<glam::Mat4>,
}

impl Default for ShadowMapSettings {
    fn default() -> Self {
        Self {
            focus: FocusOptions::default(),
            depth: DepthPassOptions::default(),
            bias: LookupBias::Automatic,
            map_override: None,
        }
    }
}

/// What a shadow-map render produced.
#[derive(Debug, Clone)]
pub struct VisibilityImage {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Visibility per pixel, row-major from the top-left; 0 for background.
    pub value: Vec<f32>,
    /// The fitted map.
    pub map: FocusedMap,
}

/// The bounds of every instance's world-space vertices.
fn scene_bounds(scene: &Scene) -> Option<Aabb> {
    Aabb::from_points(scene.instances.iter().flat_map(|i| {
        scene.meshes[i.mesh]
            .positions()
            .iter()
            .map(move |&p| i.transform.transform_point3(p))
    }))
}

/// Renders the visibility of `scene`'s main light (directional) through `camera`.
///
/// # Errors
/// [`GpuError::InvalidArgument`] for a main light that is not directional, an invalid
/// scene or a fit that fails; any validation error of the passes.
pub fn render_shadow_map_visibility(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    settings: &ShadowMapSettings,
) -> Result<VisibilityImage, GpuError> {
    scene
        .validate()
        .map_err(|e| GpuError::InvalidArgument(e.to_string()))?;
    let Some(SceneLight::Hard(Light::Directional { direction })) = scene.lights.first().copied()
    else {
        return Err(GpuError::InvalidArgument(
            "the shadow-map renderer needs a directional main light".into(),
        ));
    };
    let bounds = scene_bounds(scene)
        .ok_or_else(|| GpuError::InvalidArgument("the scene has no vertices".into()))?;
    let (near, far) = match camera.projection {
        Projection::Perspective { near, far, .. } => (near, far.unwrap_or(1e3)),
        Projection::Orthographic { near, far, .. } => (near.max(1e-3), far),
    };
    let map = match settings.map_override {
        Some(m) => FocusedMap {
            light_clip_from_world: m,
            diagnostics: gnomon_shadowmath::FocusDiagnostics::default(),
        },
        None => fit_directional(camera, (near, far), direction, &bounds, settings.focus)
            .map_err(|e| GpuError::InvalidArgument(e.to_string()))?,
    };
    let m = map.light_clip_from_world;
    let resolution = settings.focus.resolution;
    let (constant, offset) = match settings.bias {
        LookupBias::None => (0.0, 0.0),
        LookupBias::Constant(c) => (c, 0.0),
        // bias::automatic with a unit texel at grazing incidence: the shader supplies the
        // texel size and sin θ per fragment.
        LookupBias::Automatic => {
            let b = gnomon_shadowmath::bias::automatic(1.0, 0.0, 0.0, f32::INFINITY);
            (b.constant_depth, b.normal_offset_world)
        }
    };
    let frame = VisibilityFrame {
        clip_from_world: camera.clip_from_world(),
        light_clip_from_world: m,
        toward_light: -direction,
        constant_depth_bias: constant,
        normal_offset_texels: offset,
        map_resolution: resolution,
    };
    let visibility = gpu.scoped(|device| {
        let gpu_scene = GpuScene::upload(device, scene);
        let depth_pass = ShadowDepthPass::new(device, settings.depth);
        let vis_pass = VisibilityPass::new(device);
        let shadow = render_target(
            device,
            "gnomon shadow map",
            (resolution, resolution),
            SHADOW_FORMAT,
            wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let vis = render_target(
            device,
            "gnomon visibility",
            size,
            VISIBILITY_FORMAT,
            wgpu::TextureUsages::COPY_SRC,
        );
        let depth = render_target(
            device,
            "gnomon camera depth",
            size,
            CAMERA_DEPTH_FORMAT,
            wgpu::TextureUsages::empty(),
        );
        let shadow_view = shadow.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("gnomon shadow map frame"),
        });
        depth_pass.record(gpu.queue(), &mut encoder, &gpu_scene, m, &shadow_view);
        vis_pass.record(
            device,
            gpu.queue(),
            &mut encoder,
            &gpu_scene,
            &frame,
            &shadow_view,
            &vis.create_view(&wgpu::TextureViewDescriptor::default()),
            &depth.create_view(&wgpu::TextureViewDescriptor::default()),
        );
        gpu.queue().submit([encoder.finish()]);
        vis
    })?;
    let bytes = gpu.read_texture(&visibility)?;
    let value = bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    Ok(VisibilityImage {
        width: size.0,
        height: size.1,
        value,
        map,
    })
}
