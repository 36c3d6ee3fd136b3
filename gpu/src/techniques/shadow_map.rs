//! The shadow-map technique end to end, for the CLI and the tests: the maps fitted with
//! gnomon-shadowmath for the scene's main light (directional: focused, warped or cascaded;
//! spot: one perspective map; point: six cube faces), then the visibility through a camera.

use super::{FrameTargets, FrameTechnique, Prepare, run_visibility};
use crate::capabilities::Capabilities;
use crate::context::{GpuContext, GpuError};
use crate::passes::shadow_map::{
    CAMERA_DEPTH_FORMAT, DepthPassOptions, Filter, FrameLight, LookupBias, MAX_CASCADES,
    ShadowDepthPass, ShadowMapArray, VisibilityFrame, VisibilityOutput, VisibilityPass,
};
use crate::scene::main_light;
use gnomon_geometry::scene::Scene;
use gnomon_shadowmath::{
    Aabb, Camera, FocusOptions, FocusedMap, Light, Projection, SplitScheme, cube_face_matrices,
    fit_cascades, fit_directional, point_light_range, spot_light_matrix,
};

/// Cascaded shadow maps: the view range cut into slices, one focused (and optionally
/// warped, by the settings' `focus.warp`) map per slice, in one texture array.
#[derive(Debug, Clone, PartialEq)]
pub struct CascadeSettings {
    /// 1 to [`MAX_CASCADES`].
    pub count: usize,
    /// How the range is cut.
    pub scheme: SplitScheme,
    /// The fraction (0..1) of each cascade's range that fades into the next.
    pub blend_band: f32,
    /// One warp per cascade, near to far ("cascades + warping" with a different warp per
    /// slice, for example LiSPSM near and none far); empty: every cascade uses the
    /// settings' `focus.warp`.
    pub warps: Vec<gnomon_shadowmath::Warp>,
}

/// The shadow-map technique's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadowMapSettings {
    /// Focusing, warp and resolution (per cascade when cascaded).
    pub focus: FocusOptions,
    /// Depth-pass culling and raster bias.
    pub depth: DepthPassOptions,
    /// The receiver-side bias.
    pub bias: LookupBias,
    /// Use this `light_clip_from_world` instead of fitting one (custom fits, tests of the
    /// not-covered policy), for directional and spot lights; point lights always use their
    /// cube faces. The automatic bias measures its texels per fragment like any map's.
    pub map_override: Option<glam::Mat4>,
    /// Cascades; a single map when `None`.
    pub cascades: Option<CascadeSettings>,
    /// Visibility, or a debug view.
    pub output: VisibilityOutput,
    /// How the comparisons are filtered: hard (nearest), PCF or PCSS.
    pub filter: Filter,
}

impl Default for ShadowMapSettings {
    fn default() -> Self {
        Self {
            focus: FocusOptions::default(),
            depth: DepthPassOptions::default(),
            bias: LookupBias::Automatic,
            map_override: None,
            cascades: None,
            output: VisibilityOutput::Visibility,
            filter: Filter::Nearest,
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
    /// Visibility (or the debug value) per pixel, row-major from the top-left; 0 for
    /// background.
    pub value: Vec<f32>,
    /// The fitted maps, one per cascade; `None` for a cascade that sees nothing of the
    /// scene (everything in it is lit).
    pub maps: Vec<Option<FocusedMap>>,
    /// The split distances (view depth), `maps.len() + 1` of them; for a single map, the
    /// camera's near and far.
    pub splits: Vec<f32>,
}

/// The bounds of every instance's world-space vertices.
pub(crate) fn scene_bounds(scene: &Scene) -> Option<Aabb> {
    Aabb::from_points(scene.instances.iter().flat_map(|i| {
        scene.meshes[i.mesh]
            .positions()
            .iter()
            .map(move |&p| i.transform.transform_point3(p))
    }))
}

/// Renders the visibility of `scene`'s main light through `camera`: a focused, warped or
/// cascaded map for a directional light, one perspective map for a spot light, six cube
/// faces for a point light.
///
/// # Errors
/// [`GpuError::InvalidArgument`] for an area main light, an invalid scene, cascades or
/// warps asked of a spot or point light, or a fit that fails; any validation error of the
/// passes.
pub fn render_shadow_map_visibility(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    settings: &ShadowMapSettings,
) -> Result<VisibilityImage, GpuError> {
    let (value, technique) = run_visibility(gpu, scene, camera, size, |at| {
        ShadowMapTechnique::prepare(at, settings)
    })?;
    Ok(VisibilityImage {
        width: size.0,
        height: size.1,
        value,
        maps: technique.maps,
        splits: technique.splits,
    })
}

/// The shadow-map technique, prepared: the fitted maps, the depth pass into them and the
/// camera's visibility pass.
pub(crate) struct ShadowMapTechnique {
    maps: Vec<Option<FocusedMap>>,
    splits: Vec<f32>,
    frame: VisibilityFrame,
    depth_pass: ShadowDepthPass,
    visibility_pass: VisibilityPass,
    array: ShadowMapArray,
    camera_depth: wgpu::TextureView,
}

impl ShadowMapTechnique {
    pub(crate) fn prepare(
        at: &Prepare<'_>,
        settings: &ShadowMapSettings,
    ) -> Result<Self, GpuError> {
        check_shadow_map(at.capabilities, settings)?;
        settings
            .filter
            .validate()
            .map_err(GpuError::InvalidArgument)?;
        // An area main light is seen through its proxy spot light: one perspective map
        // from its centre, for PCF and PCSS.
        let proxy = match at.scene.lights.first() {
            Some(gnomon_geometry::scene::SceneLight::Area(_)) => {
                Some(super::soft::area_light_proxy(at.scene, at.camera)?)
            }
            _ => None,
        };
        let scene = proxy.as_ref().map_or(at.scene, |p| &p.scene);
        let at = &Prepare { scene, ..*at };
        let light = main_light(at.scene)?;
        if settings.filter.searches_blockers() && !matches!(light, Light::Spot { .. }) {
            return Err(GpuError::InvalidArgument(
                "PCSS needs a light with a position and one perspective map: a spot light, or \
                 an area light through its proxy (area_light_proxy)"
                    .into(),
            ));
        }
        let (maps, splits) = fit_for_camera(at.scene, at.camera, &light, settings)?;
        let frame = visibility_frame(at.camera, &light, &maps, &splits, settings);
        let device = at.device;
        Ok(Self {
            depth_pass: ShadowDepthPass::new(device, depth_options(&light, settings)),
            visibility_pass: VisibilityPass::new(device, at.capabilities.visibility_format),
            array: ShadowMapArray::new(
                device,
                at.capabilities,
                settings.focus.resolution,
                maps.len() as u32,
            ),
            camera_depth: at.attachment("gnomon camera depth", CAMERA_DEPTH_FORMAT),
            maps,
            splits,
            frame,
        })
    }
}

impl ShadowMapTechnique {
    /// The visibility pass's frame: the maps' matrices and the light.
    pub(crate) fn frame(&self) -> &VisibilityFrame {
        &self.frame
    }

    /// The map array the depth pass renders.
    pub(crate) fn array(&self) -> &ShadowMapArray {
        &self.array
    }

    /// Refits the maps for `scene`'s main light (another light of the same kind, giving
    /// the same number of maps), keeping the passes and the map array: accumulation moves
    /// one technique over the light's samples this way.
    pub(crate) fn relight(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        settings: &ShadowMapSettings,
    ) -> Result<(), GpuError> {
        let light = main_light(scene)?;
        let (maps, splits) = fit_for_camera(scene, camera, &light, settings)?;
        if maps.len() != self.maps.len() {
            return Err(GpuError::InvalidArgument(format!(
                "relighting {} maps with a light that needs {}",
                self.maps.len(),
                maps.len()
            )));
        }
        self.frame = visibility_frame(camera, &light, &maps, &splits, settings);
        self.maps = maps;
        self.splits = splits;
        Ok(())
    }
}

impl FrameTechnique for ShadowMapTechnique {
    fn passes(&self) -> &[&'static str] {
        &["shadow depth", "visibility"]
    }

    fn record(
        &mut self,
        pass: usize,
        targets: &FrameTargets<'_>,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<(), GpuError> {
        if pass == 0 {
            let layers: Vec<(glam::Mat4, &wgpu::TextureView)> = self.frame.light_clip_from_world
                [..self.maps.len()]
                .iter()
                .copied()
                .zip(&self.array.layer_views)
                .collect();
            self.depth_pass
                .record(targets.queue, encoder, targets.scene, &layers)
        } else {
            self.visibility_pass.record(
                targets.device,
                targets.queue,
                encoder,
                targets.scene,
                &self.frame,
                &self.array.array_view,
                targets.visibility,
                &self.camera_depth,
            );
            Ok(())
        }
    }
}

/// `Ok` when the adapter can run the shadow-map technique with `settings`: comparison
/// sampling of `Depth32Float`, the map's resolution, and a float visibility target for the
/// debug views.
pub(crate) fn check_shadow_map(
    caps: &Capabilities,
    settings: &ShadowMapSettings,
) -> Result<(), GpuError> {
    if !caps.depth_comparison {
        return Err(GpuError::Unsupported {
            technique: "shadow maps".into(),
            needs: "Depth32Float render attachments sampled with a comparison sampler".into(),
        });
    }
    caps.check_texture_side("shadow maps", settings.focus.resolution)?;
    if settings.output != VisibilityOutput::Visibility && !caps.visibility_is_float() {
        return Err(GpuError::Unsupported {
            technique: format!("the {:?} debug view", settings.output),
            needs: "a renderable float format (R32Float or R16Float) for values above 1".into(),
        });
    }
    Ok(())
}

/// The depth pass's options for this light: cube faces are mirrored.
pub(crate) fn depth_options(light: &Light, settings: &ShadowMapSettings) -> DepthPassOptions {
    if matches!(light, Light::Point { .. }) {
        settings.depth.mirrored()
    } else {
        settings.depth
    }
}

/// The visibility pass's view of a light.
pub(crate) fn frame_light(light: &Light) -> FrameLight {
    match *light {
        Light::Directional { direction } => FrameLight::Directional(-direction),
        Light::Spot { position, .. } => FrameLight::Spot(position),
        Light::Point { position } => FrameLight::Point(position),
    }
}

/// The maps (one per cascade, one for a spot light, six cube faces for a point light) and
/// the splits for `camera`.
pub(crate) fn fit_for_camera(
    scene: &Scene,
    camera: &Camera,
    light: &Light,
    settings: &ShadowMapSettings,
) -> Result<(Vec<Option<FocusedMap>>, Vec<f32>), GpuError> {
    let bounds = scene_bounds(scene)
        .ok_or_else(|| GpuError::InvalidArgument("the scene has no vertices".into()))?;
    let (near, far) = view_range(camera, &bounds);
    let map = |m: glam::Mat4| FocusedMap {
        light_clip_from_world: m,
        diagnostics: gnomon_shadowmath::FocusDiagnostics::default(),
    };
    let only_directional =
        |what: &str| GpuError::InvalidArgument(format!("{what} apply to directional lights only"));
    match *light {
        Light::Directional { direction } => {
            fit_maps(camera, (near, far), direction, &bounds, settings)
        }
        _ if settings.cascades.is_some() => Err(only_directional("cascades")),
        _ if settings.focus.warp != gnomon_shadowmath::Warp::None => Err(only_directional("warps")),
        Light::Spot { .. } => {
            let m = match settings.map_override {
                Some(m) => m,
                None => spot_light_matrix(light, &bounds).ok_or_else(|| {
                    GpuError::InvalidArgument("the spot light points away from the scene".into())
                })?,
            };
            Ok((vec![Some(map(m))], vec![near, far]))
        }
        Light::Point { position } => {
            let (n, f) = point_light_range(position, &bounds).ok_or_else(|| {
                GpuError::InvalidArgument("the point light's range is empty".into())
            })?;
            let faces = cube_face_matrices(position, n, f);
            Ok((
                faces.iter().map(|&m| Some(map(m))).collect(),
                vec![near, far],
            ))
        }
    }
}

/// The visibility pass's frame for these maps.
pub(crate) fn visibility_frame(
    camera: &Camera,
    light: &Light,
    maps: &[Option<FocusedMap>],
    splits: &[f32],
    settings: &ShadowMapSettings,
) -> VisibilityFrame {
    let mut frame = VisibilityFrame::single(
        camera,
        glam::Mat4::ZERO,
        frame_light(light),
        settings.bias,
        settings.focus.resolution,
    );
    for (slot, m) in maps.iter().enumerate() {
        // A cascade that sees nothing maps every point to w = 0: not covered, lit.
        frame.light_clip_from_world[slot] = m
            .as_ref()
            .map_or(glam::Mat4::ZERO, |m| m.light_clip_from_world);
    }
    frame.cascade_count = if matches!(light, Light::Directional { .. }) {
        maps.len() as u32
    } else {
        1
    };
    frame.splits[..splits.len()].copy_from_slice(splits);
    frame.blend_band = settings.cascades.as_ref().map_or(0.0, |c| c.blend_band);
    frame.output = settings.output;
    frame.filter = settings.filter;
    frame
}

/// The camera's near plane, and its far plane pulled in to the farthest corner of the
/// scene's box (cascades spent beyond the scene would be wasted).
pub(crate) fn view_range(camera: &Camera, bounds: &Aabb) -> (f32, f32) {
    let (near, far) = match camera.projection {
        Projection::Perspective { near, far, .. } => (near, far.unwrap_or(f32::INFINITY)),
        Projection::Orthographic { near, far, .. } => (near.max(1e-3), far),
    };
    let deepest = bounds
        .corners()
        .iter()
        .map(|&c| camera.forward.dot(c - camera.eye))
        .fold(f32::NEG_INFINITY, f32::max);
    let far = far.min(deepest.max(near * 2.0));
    (near, far)
}

/// The maps and splits the settings ask for.
fn fit_maps(
    camera: &Camera,
    (near, far): (f32, f32),
    direction: glam::Vec3,
    bounds: &Aabb,
    settings: &ShadowMapSettings,
) -> Result<(Vec<Option<FocusedMap>>, Vec<f32>), GpuError> {
    let bad = |e: String| GpuError::InvalidArgument(e);
    if let Some(m) = settings.map_override {
        let map = FocusedMap {
            light_clip_from_world: m,
            diagnostics: gnomon_shadowmath::FocusDiagnostics::default(),
        };
        return Ok((vec![Some(map)], vec![near, far]));
    }
    match &settings.cascades {
        None => {
            let map = fit_directional(camera, (near, far), direction, bounds, settings.focus)
                .map_err(|e| bad(e.to_string()))?;
            Ok((vec![Some(map)], vec![near, far]))
        }
        Some(c) => {
            if !(1..=MAX_CASCADES).contains(&c.count) {
                return Err(bad(format!(
                    "{} cascades; 1 to {MAX_CASCADES} are supported",
                    c.count
                )));
            }
            if !(0.0..=1.0).contains(&c.blend_band) {
                return Err(bad(format!(
                    "cascade blend band {} is outside 0..1",
                    c.blend_band
                )));
            }
            if !c.warps.is_empty() && c.warps.len() != c.count {
                return Err(bad(format!(
                    "{} per-cascade warps for {} cascades",
                    c.warps.len(),
                    c.count
                )));
            }
            let mut cascades = fit_cascades(
                camera,
                (near, far),
                c.count,
                &c.scheme,
                direction,
                bounds,
                settings.focus,
            )
            .map_err(|e| bad(e.to_string()))?;
            // Per-cascade warps: refit the slices whose warp differs.
            for (k, warp) in c.warps.iter().enumerate() {
                if *warp == settings.focus.warp {
                    continue;
                }
                let options = FocusOptions {
                    warp: *warp,
                    ..settings.focus
                };
                let slice = (cascades.splits[k], cascades.splits[k + 1]);
                cascades.maps[k] = match fit_directional(camera, slice, direction, bounds, options)
                {
                    Ok(m) => Some(m),
                    Err(gnomon_shadowmath::FocusError::NothingVisible) => None,
                    Err(e) => return Err(bad(e.to_string())),
                };
            }
            Ok((cascades.maps, cascades.splits))
        }
    }
}
