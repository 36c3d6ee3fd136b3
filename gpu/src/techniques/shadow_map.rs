//! The shadow-map technique end to end, for the CLI and the tests: the maps fitted with
//! gnomon-shadowmath for the scene's main light (directional: focused, warped or cascaded;
//! spot: one perspective map; point: six cube faces), then the visibility through a camera.

use super::diagnostics::Diagnostics;
use super::interface::{FrameInputs, FrameTargets, FrameTechnique, Prepare, Recorder};
use super::kit::{SceneBounds, frame_light, shading_light, view_range};
pub(crate) use super::shadow_map_settings::{Partition, ShadowMapSettings};
use crate::capabilities::Capabilities;
use crate::error::{GpuError, SettingError};
use crate::kit::CAMERA_DEPTH_FORMAT;
use crate::lookup::{LightKind, MAX_CASCADES, VisibilityFrame, VisibilityOutput};
use crate::passes::shadow_depth::{ShadowDepthPass, ShadowMapArray};
use crate::passes::visibility::VisibilityPass;
use gnomon_geometry::scene::SceneLight;
use gnomon_shadowmath::partition::fit_face_partition;
use gnomon_shadowmath::{
    Aabb, Camera, FocusOptions, FocusedMap, Light, SplitScheme, cube_face_matrices, fit_cascades,
    fit_directional, point_light_range, spot_light_matrix,
};

/// The shadow-map technique, prepared: the fitted maps, the depth pass into them and the
/// camera's visibility pass; for SDSM, the reductions that fit the maps each frame.
pub(crate) struct ShadowMapTechnique {
    settings: ShadowMapSettings,
    /// The map array's layers: the most maps the settings fit.
    layers: u32,
    /// The last frame's maps, splits and visibility frame.
    maps: Vec<Option<FocusedMap>>,
    splits: Vec<f32>,
    frame: Option<VisibilityFrame>,
    depth_pass: ShadowDepthPass,
    visibility_pass: VisibilityPass,
    array: ShadowMapArray,
    camera_depth: wgpu::TextureView,
    sdsm: Option<SdsmStage>,
    /// This frame's caster transforms, in scene order.
    casters: Vec<glam::Affine3A>,
    /// The cache of the depth layers: the matrices and caster transforms they were last
    /// drawn with. A frame whose maps and casters are the same draws no depth pass.
    drawn: std::cell::RefCell<Option<(Vec<glam::Mat4>, Vec<glam::Affine3A>)>>,
    /// Whether this frame reused the layers.
    reused: std::cell::Cell<bool>,
    /// The scene's box, kept per instance from frame to frame.
    bounds: SceneBounds,
}

/// SDSM's per-frame fit: the camera's depth (the frame's G-buffer where it is deferred,
/// else its own), the two reductions, and what the fit needs.
struct SdsmStage {
    /// Its own G-buffer and pass for the camera's depth, in a forward frame only.
    own_depth: Option<(
        crate::passes::deferred::GBuffer,
        crate::passes::deferred::GBufferPass,
    )>,
    range: crate::passes::depth_reduce::DepthReducePass,
    bounds: crate::passes::depth_reduce::SdsmBoundsPass,
    size: (u32, u32),
    count: usize,
    scheme: SplitScheme,
    settings: ShadowMapSettings,
    /// This frame's camera and light, set by the update.
    view: Option<SdsmView>,
}

/// What SDSM's fit takes from the frame's inputs.
struct SdsmView {
    camera: Camera,
    near: f32,
    direction: glam::Vec3,
    scene_bounds: Aabb,
    light: Light,
}

impl SdsmStage {
    /// The margin, as a fraction of each cascade's extent, added to each side of the
    /// reduced boxes: the pixels' world points come back through a 32-bit depth buffer,
    /// while the visibility pass looks up the rasteriser's interpolated positions.
    const MARGIN: f32 = 2e-3;

    /// Reduces this frame's depth and fits the cascades: the splits over the seen range,
    /// the maps over each cascade's box. A frame that sees nothing keeps no map (all lit).
    fn fit(&self, targets: &FrameTargets<'_>) -> Result<gnomon_shadowmath::Cascades, GpuError> {
        let v = self.view.as_ref().ok_or_else(not_updated)?;
        let depth = match (&self.own_depth, targets.gbuffer) {
            (None, Some(g)) => &g.depth_view,
            (Some((gbuffer, pass)), _) => {
                let mut encoder =
                    targets
                        .device
                        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                            label: Some("gnomon sdsm camera depth"),
                        });
                pass.record(
                    targets.queue,
                    &mut encoder,
                    targets.scene,
                    v.camera.clip_from_world(),
                    gbuffer,
                );
                targets.queue.submit([encoder.finish()]);
                &gbuffer.depth_view
            }
            (None, None) => {
                return Err(GpuError::InvalidArgument(
                    "SDSM prepared for a deferred frame was given no G-buffer".into(),
                ));
            }
        };
        let (range, _) =
            self.range
                .reduce_on(targets.device, targets.queue, depth, self.size, false)?;
        if range.pixels == 0 {
            return Ok(gnomon_shadowmath::Cascades {
                splits: split_distances_or_near(v.near, self.count, &self.scheme)?,
                maps: vec![None; self.count],
            });
        }
        let bad = |e: String| GpuError::InvalidArgument(e);
        let splits = gnomon_shadowmath::sdsm::splits_from_depth_range(
            v.near,
            range.view_depths(&v.camera),
            self.count,
            &self.scheme,
        )
        .map_err(|e| bad(e.to_string()))?;
        let view = gnomon_shadowmath::sdsm::light_view(v.direction, v.camera.forward)
            .map_err(|e| bad(e.to_string()))?;
        let boxes = self.bounds.reduce_on(
            targets.device,
            targets.queue,
            depth,
            self.size,
            &v.camera,
            view,
            &splits,
        )?;
        let padded: Vec<Option<(glam::Vec3, glam::Vec3)>> = boxes
            .iter()
            .map(|b| {
                b.map(|(lo, hi)| {
                    let pad = (hi - lo).max_element() * Self::MARGIN;
                    (lo - glam::Vec3::splat(pad), hi + glam::Vec3::splat(pad))
                })
            })
            .collect();
        Ok(gnomon_shadowmath::sdsm::fit_to_bounds(
            view,
            splits,
            &padded,
            &v.scene_bounds,
        ))
    }
}

/// Splits from the near plane for a frame that sees nothing (their values do not matter:
/// no map is drawn).
fn split_distances_or_near(
    near: f32,
    count: usize,
    scheme: &SplitScheme,
) -> Result<Vec<f32>, GpuError> {
    gnomon_shadowmath::split_distances(near, near * 2.0, count, scheme)
        .map_err(|e| GpuError::InvalidArgument(e.to_string()))
}

impl ShadowMapTechnique {
    pub(crate) fn prepare(
        at: &Prepare<'_>,
        settings: &ShadowMapSettings,
    ) -> Result<Self, GpuError> {
        check_shadow_map(at.capabilities, settings)?;
        settings.filter.validate()?;
        // An area main light is seen through its proxy spot light (fitted each frame): one
        // perspective map from its centre, for PCF and PCSS.
        let kind = match at.light {
            SceneLight::Area(_) => LightKind::Spot,
            SceneLight::Hard(light) => light.into(),
        };
        if settings.filter.searches_blockers() && kind != LightKind::Spot {
            return Err(GpuError::InvalidArgument(
                "PCSS needs a light with a position and one perspective map: a spot light, or \
                 an area light through its proxy (area_light_proxy)"
                    .into(),
            ));
        }
        let layers = map_layers(kind, settings)?;
        let device = at.device;
        let sdsm = match (&settings.partition, kind) {
            (Partition::Sdsm { count, scheme }, LightKind::Directional) => {
                // A deferred frame's own G-buffer holds the camera's depth.
                let own_depth = if at.deferred {
                    None
                } else {
                    Some((
                        crate::passes::deferred::GBuffer::new(device, at.capabilities, at.size)?,
                        crate::passes::deferred::GBufferPass::new(device, at.capabilities)?,
                    ))
                };
                Some(SdsmStage {
                    own_depth,
                    range: crate::passes::depth_reduce::DepthReducePass::new(
                        device,
                        at.capabilities,
                    )?,
                    bounds: crate::passes::depth_reduce::SdsmBoundsPass::new(
                        device,
                        at.capabilities,
                    )?,
                    size: at.size,
                    count: *count,
                    scheme: scheme.clone(),
                    view: None,
                    settings: settings.clone(),
                })
            }
            _ => None,
        };
        let depth = match kind {
            LightKind::Point => settings.depth.mirrored(),
            _ => settings.depth,
        };
        Ok(Self {
            settings: settings.clone(),
            layers,
            depth_pass: ShadowDepthPass::new(device, depth),
            visibility_pass: VisibilityPass::new(device, at.capabilities),
            array: ShadowMapArray::new(device, at.capabilities, settings.focus.resolution, layers),
            camera_depth: at.attachment("gnomon camera depth", CAMERA_DEPTH_FORMAT),
            maps: Vec::new(),
            splits: Vec::new(),
            frame: None,
            sdsm,
            casters: Vec::new(),
            drawn: std::cell::RefCell::new(None),
            reused: std::cell::Cell::new(false),
            bounds: SceneBounds::default(),
        })
    }

    /// The visibility pass's frame: the maps' matrices and the light.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] before the first [`FrameTechnique::update`].
    pub(crate) fn frame(&self) -> Result<&VisibilityFrame, GpuError> {
        self.frame.as_ref().ok_or_else(not_updated)
    }

    /// The map array the depth pass renders.
    pub(crate) fn array(&self) -> &ShadowMapArray {
        &self.array
    }
}

/// The error of a technique recorded before its first update.
pub(crate) fn not_updated() -> GpuError {
    GpuError::InvalidArgument("a technique was recorded before its first update".into())
}

/// The most maps `settings` can fit for a light of `kind`: the layers of the map array.
fn map_layers(kind: LightKind, settings: &ShadowMapSettings) -> Result<u32, GpuError> {
    Ok(match kind {
        LightKind::Point => 6,
        LightKind::Spot => 1,
        LightKind::Directional if settings.map_override.is_some() => 1,
        LightKind::Directional => match (&settings.partition, &settings.cascades) {
            (Partition::Faces, _) => MAX_CASCADES as u32,
            (Partition::Sdsm { count, .. }, _) => (*count).clamp(1, MAX_CASCADES) as u32,
            (Partition::None, Some(c)) => c.count.clamp(1, MAX_CASCADES) as u32,
            (Partition::None, None) => 1,
        },
    })
}

impl From<Light> for LightKind {
    fn from(light: Light) -> Self {
        match light {
            Light::Directional { .. } => Self::Directional,
            Light::Spot { .. } => Self::Spot,
            Light::Point { .. } => Self::Point,
        }
    }
}

impl FrameTechnique for ShadowMapTechnique {
    /// Fits the maps to the frame's camera and main light (an area light through its
    /// proxy spot light); SDSM fits them in its first pass, from this frame's depth.
    fn diagnostics(&self) -> Diagnostics {
        Diagnostics {
            maps: self.maps.clone(),
            splits: self.splits.clone(),
            map_reused: Some(self.reused.get()),
            ..Diagnostics::default()
        }
    }

    fn update(
        &mut self,
        _device: &wgpu::Device,
        _queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        let scene = frame.scene;
        self.casters.clear();
        self.casters.extend(
            scene
                .instances
                .iter()
                .filter(|i| i.caster)
                .map(|i| i.transform),
        );
        let light = shading_light(&frame.light, scene, frame.camera)?;
        let bounds = self
            .bounds
            .get(scene)
            .ok_or_else(|| GpuError::InvalidArgument("the scene has no vertices".into()))?;
        let fitted = fit_for_camera(&bounds, frame.camera, &light, &self.settings)?;
        if fitted.maps.len() > self.layers as usize {
            return Err(GpuError::InvalidArgument(format!(
                "the frame's light needs {} maps; the technique was prepared for {}",
                fitted.maps.len(),
                self.layers
            )));
        }
        if let Some(stage) = &mut self.sdsm {
            let Light::Directional { direction } = light else {
                return Err(GpuError::InvalidArgument(
                    "SDSM was prepared for a directional main light".into(),
                ));
            };
            stage.view = Some(SdsmView {
                camera: *frame.camera,
                near: view_range(frame.camera, &bounds).0,
                direction,
                scene_bounds: bounds,
                light,
            });
        }
        self.frame = Some(visibility_frame(
            frame.camera,
            &light,
            &fitted,
            &self.settings,
        ));
        self.maps = fitted.maps;
        self.splits = fitted.splits;
        Ok(())
    }

    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        if self.sdsm.is_some() {
            recorder.pass("sdsm reduce", &mut |_| self.fit_sdsm(targets))?;
        }
        recorder.pass("shadow depth", &mut |encoder| {
            self.record_depth(targets, encoder)
        })?;
        recorder.pass("visibility", &mut |encoder| {
            let frame = self.frame.as_ref().ok_or_else(not_updated)?;
            self.visibility_pass.record(
                targets.device,
                targets.queue,
                encoder,
                targets.scene,
                frame,
                &self.array.array_view,
                targets.visibility,
                &self.camera_depth,
            );
            Ok(())
        })
    }
}

impl ShadowMapTechnique {
    /// SDSM's fit from this frame's depth: the splits and the maps.
    fn fit_sdsm(&mut self, targets: &FrameTargets<'_>) -> Result<(), GpuError> {
        let Some(stage) = &self.sdsm else {
            return Ok(());
        };
        let cascades = stage.fit(targets)?;
        let fitted = Fitted {
            maps: cascades.maps,
            splits: cascades.splits,
            wedges: None,
        };
        let v = stage.view.as_ref().ok_or_else(not_updated)?;
        self.frame = Some(visibility_frame(
            &v.camera,
            &v.light,
            &fitted,
            &stage.settings,
        ));
        self.maps = fitted.maps;
        self.splits = fitted.splits;
        Ok(())
    }

    /// The depth pass into the maps fitted this frame, unless the settings cache still maps
    /// and the layers hold them already: the same matrices, drawn with the same caster
    /// transforms (a spot or point light and casters that stood still, or a stable fit whose
    /// snapped window did not move).
    pub(crate) fn record_depth(
        &self,
        targets: &FrameTargets<'_>,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<(), GpuError> {
        let frame = self.frame.as_ref().ok_or_else(not_updated)?;
        let matrices = &frame.light_clip_from_world[..self.maps.len()];
        let same = self.settings.cache_still_maps
            && self
                .drawn
                .borrow()
                .as_ref()
                .is_some_and(|(m, c)| m == matrices && *c == self.casters);
        self.reused.set(same);
        if same {
            return Ok(());
        }
        let layers: Vec<(glam::Mat4, &wgpu::TextureView)> = matrices
            .iter()
            .copied()
            .zip(&self.array.layer_views)
            .collect();
        self.depth_pass
            .record(targets.queue, encoder, targets.scene, &layers)?;
        // What the layers now hold, kept only where a later frame may reuse them (no copies
        // each frame with the cache off).
        if self.settings.cache_still_maps {
            let mut drawn = self.drawn.borrow_mut();
            match drawn.as_mut() {
                Some((m, c)) => {
                    m.clear();
                    m.extend_from_slice(matrices);
                    c.clone_from(&self.casters);
                }
                None => *drawn = Some((matrices.to_vec(), self.casters.clone())),
            }
        }
        Ok(())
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

/// What a fit gives the frame: the maps, their splits, and a face partition's wedges.
#[derive(Debug, Clone)]
pub(crate) struct Fitted {
    pub maps: Vec<Option<FocusedMap>>,
    pub splits: Vec<f32>,
    pub wedges: Option<[[glam::Vec4; 2]; MAX_CASCADES]>,
}

impl From<(Vec<Option<FocusedMap>>, Vec<f32>)> for Fitted {
    fn from((maps, splits): (Vec<Option<FocusedMap>>, Vec<f32>)) -> Self {
        Self {
            maps,
            splits,
            wedges: None,
        }
    }
}

/// The maps (one per cascade or part, one for a spot light, six cube faces for a point
/// light) and the splits for `camera`. SDSM's maps are `None` until a frame's reduction
/// fits them.
pub(crate) fn fit_for_camera(
    bounds: &Aabb,
    camera: &Camera,
    light: &Light,
    settings: &ShadowMapSettings,
) -> Result<Fitted, GpuError> {
    let bounds = *bounds;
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
        _ if settings.partition != Partition::None => Err(only_directional("partitions")),
        _ if settings.focus.warp != gnomon_shadowmath::Warp::None => Err(only_directional("warps")),
        Light::Spot { .. } => {
            let m = match settings.map_override {
                Some(m) => m,
                None => spot_light_matrix(light, &bounds).ok_or_else(|| {
                    GpuError::InvalidArgument("the spot light points away from the scene".into())
                })?,
            };
            Ok((vec![Some(map(m))], vec![near, far]).into())
        }
        Light::Point { position } => {
            let (n, f) = point_light_range(position, &bounds).ok_or_else(|| {
                GpuError::InvalidArgument("the point light's range is empty".into())
            })?;
            let faces = cube_face_matrices(position, n, f);
            Ok((
                faces.iter().map(|&m| Some(map(m))).collect::<Vec<_>>(),
                vec![near, far],
            )
                .into())
        }
    }
}

/// The visibility pass's frame for these maps.
pub(crate) fn visibility_frame(
    camera: &Camera,
    light: &Light,
    fitted: &Fitted,
    settings: &ShadowMapSettings,
) -> VisibilityFrame {
    let (maps, splits) = (&fitted.maps, &fitted.splits);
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
    frame.wedges = fitted.wedges;
    frame
}

/// The maps and splits the settings ask for.
fn fit_maps(
    camera: &Camera,
    (near, far): (f32, f32),
    direction: glam::Vec3,
    bounds: &Aabb,
    settings: &ShadowMapSettings,
) -> Result<Fitted, GpuError> {
    let bad = |e: String| GpuError::InvalidArgument(e);
    if let Some(m) = settings.map_override {
        let map = FocusedMap {
            light_clip_from_world: m,
            diagnostics: gnomon_shadowmath::FocusDiagnostics::default(),
        };
        return Ok((vec![Some(map)], vec![near, far]).into());
    }
    if settings.partition != Partition::None && settings.cascades.is_some() {
        return Err(bad(
            "a partition (faces or SDSM) replaces cascades; ask for one of them".into(),
        ));
    }
    match &settings.partition {
        Partition::None => {}
        Partition::Faces => {
            let parts = fit_face_partition(camera, (near, far), direction, bounds, settings.focus)
                .map_err(|e| bad(e.to_string()))?;
            let mut wedges = [[glam::Vec4::ZERO; 2]; MAX_CASCADES];
            for (w, part) in wedges.iter_mut().zip(&parts.parts) {
                *w = part.planes;
            }
            return Ok(Fitted {
                maps: parts.parts.iter().map(|p| Some(p.map)).collect(),
                splits: vec![near, far],
                wedges: Some(wedges),
            });
        }
        Partition::Sdsm { count, scheme } => {
            SettingError::within("SDSM cascades", *count, 1, MAX_CASCADES)?;
            if settings.focus.warp != gnomon_shadowmath::Warp::None {
                return Err(bad(
                    "SDSM fits orthographic maps to the seen samples; warps apply to one map, \
                     cascades and face partitions"
                        .into(),
                ));
            }
            // The splits are checked now; the frame's reduction replaces them.
            let splits = gnomon_shadowmath::split_distances(near, far, *count, scheme)
                .map_err(|e| bad(e.to_string()))?;
            return Ok((vec![None; *count], splits).into());
        }
    }
    match &settings.cascades {
        None => {
            let map = fit_directional(camera, (near, far), direction, bounds, settings.focus)
                .map_err(|e| bad(e.to_string()))?;
            Ok((vec![Some(map)], vec![near, far]).into())
        }
        Some(c) => {
            SettingError::within("cascades", c.count, 1, MAX_CASCADES)?;
            SettingError::within("cascade blend band", c.blend_band, 0.0, 1.0)?;
            if !c.warps.is_empty() && c.warps.len() != c.count {
                return Err(SettingError::new(
                    "per-cascade warps",
                    c.warps.len(),
                    format!("none or one per cascade ({})", c.count),
                )
                .into());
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
            Ok((cascades.maps, cascades.splits).into())
        }
    }
}
