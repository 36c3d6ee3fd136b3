//! Soft shadows from an area light.
//!
//! - [`area_light_proxy`] stands a spot light at the area light's centre, aimed at what the
//!   camera sees, so that one-map techniques (PCF and PCSS, [`crate::Filter`]) and the
//!   shading can take a scene whose main light is an area light.
//! - [`Technique::Accumulation`](super::Technique::Accumulation) averages N hard shadows,
//!   each from a stratified point sample of the light, rendered by shadow map or by stencil
//!   volume: the lecture's "soft shadows through sampling", and the GPU's estimate of what the
//!   ray-traced reference computes.

use super::diagnostics::Diagnostics;
use super::interface::{
    EncoderRecorder, FrameInputs, FrameTargets, FrameTechnique, Prepare, Recorder,
};
use super::kit::area_light_proxy;
use super::shadow_map::ShadowMapTechnique;
use super::stencil_volume::StencilVolumes;
use crate::error::{GpuError, SettingError};
use crate::kit::render_target;
use crate::passes::accumulate::AccumulatePass;
use crate::techniques::shadow_map::ShadowMapSettings;
use crate::techniques::stencil_volume::StencilVolumeSettings;
use gnomon_geometry::scene::{Scene, SceneLight};
use gnomon_shadowmath::{AreaLight, Camera, Light};

/// How each hard sample of [`AccumulationSettings`] is rendered.
// Settings, made once per frame: the size of the larger variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum SampleTechnique {
    /// A spot-light shadow map from the sample, aimed as the proxy's (these settings; no
    /// cascades or warps).
    ShadowMap(ShadowMapSettings),
    /// Stencil shadow volumes from the sample as a point light: exact hard shadows.
    StencilVolume(StencilVolumeSettings),
}

/// Accumulation soft shadows: the settings.
#[derive(Debug, Clone, PartialEq)]
pub struct AccumulationSettings {
    /// Samples over the light, rounded up to a square (a stratified, jittered `n × n` grid,
    /// as the reference draws them): 4, 16, 64, 256...
    pub samples: u32,
    /// How each sample's hard shadow is rendered.
    pub sample: SampleTechnique,
    /// The jitter's seed (and the order's).
    pub seed: u64,
    /// Progressive mode: add this many samples per frame to a running sum kept across
    /// frames, and show the mean so far, until all `samples` are in (then the picture
    /// stays). `None` renders every sample each frame.
    pub per_frame: Option<u32>,
    /// The same points of the light every frame, or new ones each frame.
    pub pattern: SamplePattern,
}

/// Where accumulation's samples fall on the light from frame to frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SamplePattern {
    /// The same jittered strata every frame: a few samples' banding stays where it is.
    #[default]
    Fixed,
    /// Strata jittered afresh for each frame's time (the seed mixed with it): the banding
    /// becomes noise that changes every frame, as a temporal filter would want. A frame of
    /// a given time is the same however it is reached.
    PerFrame,
}

impl Default for AccumulationSettings {
    fn default() -> Self {
        Self {
            samples: 16,
            sample: SampleTechnique::ShadowMap(ShadowMapSettings {
                focus: gnomon_shadowmath::FocusOptions {
                    resolution: 1024,
                    ..gnomon_shadowmath::FocusOptions::default()
                },
                ..ShadowMapSettings::default()
            }),
            seed: 1,
            per_frame: None,
            pattern: SamplePattern::Fixed,
        }
    }
}

/// The standard error of a mean of `n` samples that are each 0 or 1, as accumulation's hard
/// samples are (nearest shadow-map comparisons, stencil volumes): `sqrt(p (1 - p) / (n - 1))`
/// for the mean `p`, the sample standard deviation over √n. This is what the reference
/// reports per pixel, computed here from the mean alone; 0 for `n` < 2.
#[must_use]
pub fn binary_standard_error(mean: f32, n: u32) -> f32 {
    if n < 2 {
        return 0.0;
    }
    let p = mean.clamp(0.0, 1.0);
    (p * (1.0 - p) * n as f32 / (n as f32 - 1.0) / n as f32).sqrt()
}

/// The most samples one accumulation takes: integer sums stay exact in half floats up to
/// 2048.
pub const MAX_ACCUMULATION_SAMPLES: u32 = 2048;

impl AccumulationSettings {
    /// The side of the sample grid: `samples` rounded up to a square.
    #[must_use]
    pub fn side(&self) -> u32 {
        f64::from(self.samples.max(1)).sqrt().ceil() as u32
    }
}

/// The accumulation technique, prepared: the light's strata, one hard technique moved
/// over the samples, and the running sum.
pub(crate) struct Accumulation {
    /// The strata of the unit square, in the order they are summed.
    strata: Vec<glam::Vec2>,
    /// The strata's side and seed, and whether they are drawn again each frame.
    side: u32,
    seed: u64,
    pattern: SamplePattern,
    sample: SampleTechnique,
    pass: AccumulatePass,
    sums: [wgpu::Texture; 2],
    sample_target: wgpu::Texture,
    /// The hard technique, updated to each sample's light in turn.
    hard: Box<dyn FrameTechnique>,
    /// The scene the samples are drawn of: the prepared layout, copied once, its
    /// instances kept in step with the frame's (`record` has no scene of its own).
    scene: Scene,
    /// This frame's area light, its proxy spot light and the camera: each sample stands
    /// its own light in for the area light.
    frame: Option<(AreaLight, Light, Camera)>,
    /// The camera and light the running sum is of (its instances are `scene`'s): a
    /// progressive sum restarts when they change.
    summed: Option<(Camera, SceneLight)>,
    /// Progressive mode's samples per frame.
    per_frame: Option<u32>,
    /// Whether the samples' passes go in debug groups ([`crate::Capabilities`]).
    debug_groups: bool,
    /// Samples in the running sum.
    done: usize,
}

impl Accumulation {
    pub(crate) fn prepare(
        at: &Prepare<'_>,
        settings: &AccumulationSettings,
    ) -> Result<Self, GpuError> {
        let bad = |m: String| GpuError::InvalidArgument(m);
        let side = settings.side();
        SettingError::within(
            "accumulation samples (rounded up to a square)",
            if settings.samples == 0 {
                0
            } else {
                side * side
            },
            1,
            MAX_ACCUMULATION_SAMPLES,
        )?;
        let SceneLight::Area(area) = at.light else {
            return Err(bad("soft shadows need an area main light".into()));
        };
        if settings.per_frame.is_some() && settings.pattern == SamplePattern::PerFrame {
            return Err(bad(
                "a progressive sum keeps its samples from frame to frame: it takes the fixed \
                 pattern, not a per-frame one"
                    .into(),
            ));
        }
        if let Some(n) = settings.per_frame {
            SettingError::within(
                "progressive samples a frame",
                n,
                1,
                MAX_ACCUMULATION_SAMPLES,
            )?;
        }
        // The strata in a shuffled order, so that every prefix (a progressive frame) is
        // spread over the whole light; the full sum does not depend on the order.
        let strata = shuffled_strata(side, settings.seed);
        if let SampleTechnique::ShadowMap(s) = &settings.sample
            && (s.cascades.is_some() || s.focus.warp != gnomon_shadowmath::Warp::None)
        {
            return Err(bad(
                "accumulation samples are spot-light maps: no cascades or warps".into(),
            ));
        }
        let device = at.device;
        let format = at.capabilities.visibility_format;
        let target = |label| {
            render_target(
                device,
                label,
                at.size,
                format,
                wgpu::TextureUsages::TEXTURE_BINDING,
            )
        };
        // The hard technique, prepared for a scene whose main light is a sample's kind:
        // a spot light (the area light through its proxy) or a point light.
        let hard: Box<dyn FrameTechnique> = match &settings.sample {
            SampleTechnique::ShadowMap(s) => Box::new(ShadowMapTechnique::prepare(at, s)?),
            SampleTechnique::StencilVolume(s) => Box::new(StencilVolumes::prepare(
                &Prepare {
                    light: SceneLight::Hard(
                        Light::point(area.centre)
                            .map_err(|e| bad(format!("light sample {}: {e}", area.centre)))?,
                    ),
                    ..*at
                },
                s,
            )?),
        };
        Ok(Self {
            strata,
            side,
            seed: settings.seed,
            pattern: settings.pattern,
            sample: settings.sample.clone(),
            pass: AccumulatePass::new(device, format),
            sums: [
                target("gnomon accumulation sum a"),
                target("gnomon accumulation sum b"),
            ],
            sample_target: target("gnomon accumulation sample"),
            hard,
            scene: at.scene.clone(),
            frame: None,
            summed: None,
            per_frame: settings.per_frame,
            debug_groups: at.capabilities.debug_groups,
            done: 0,
        })
    }

    /// The main light of sample `k`: a spot light at the stratum's point of the area
    /// light, aimed as the proxy is, or a point light there.
    fn sample_light(&self, area: &AreaLight, spot: &Light, k: usize) -> Result<Light, GpuError> {
        let q = area.point(self.strata[k]);
        match &self.sample {
            SampleTechnique::ShadowMap(_) => {
                let Light::Spot {
                    direction,
                    half_angle_radians,
                    ..
                } = *spot
                else {
                    unreachable!("the proxy is a spot light")
                };
                Light::spot(q, direction, half_angle_radians)
            }
            SampleTechnique::StencilVolume(_) => Light::point(q),
        }
        .map_err(|e| GpuError::InvalidArgument(format!("light sample {q}: {e}")))
    }
}

/// The `side × side` jittered strata of `seed`, in a shuffled order (so that every prefix,
/// a progressive frame, is spread over the whole light; the full sum does not depend on the
/// order).
fn shuffled_strata(side: u32, seed: u64) -> Vec<glam::Vec2> {
    let mut strata = gnomon_shadowmath::kernels::stratified_square(side, seed);
    let mut rng = gnomon_shadowmath::rng::SplitMix64::new(seed ^ 0x5EED);
    for i in (1..strata.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        strata.swap(i, j);
    }
    strata
}

/// The seed of a per-frame pattern at `time`: the settings' seed mixed with the time's bits.
fn frame_seed(seed: u64, time: f32) -> u64 {
    seed ^ u64::from(time.to_bits()).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

fn view(t: &wgpu::Texture) -> wgpu::TextureView {
    t.create_view(&wgpu::TextureViewDescriptor::default())
}

impl FrameTechnique for Accumulation {
    /// Aims the proxy for the frame's camera; a progressive sum restarts when the camera,
    /// the light or an instance moved.
    fn diagnostics(&self) -> Diagnostics {
        Diagnostics {
            samples: Some(self.done),
            ..self.hard.diagnostics()
        }
    }

    fn update(
        &mut self,
        _device: &wgpu::Device,
        _queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        let proxy = area_light_proxy(&frame.light, frame.scene, frame.camera)?;
        let moved = self.scene.instances != frame.scene.instances;
        if moved {
            self.scene.instances.clone_from(&frame.scene.instances);
        }
        let now = (*frame.camera, frame.light);
        if moved || self.summed != Some(now) {
            self.done = 0;
            self.summed = Some(now);
        }
        if self.pattern == SamplePattern::PerFrame {
            self.strata = shuffled_strata(self.side, frame_seed(self.seed, frame.time));
        }
        self.frame = Some((proxy.area, proxy.spot, *frame.camera));
        Ok(())
    }

    /// The samples are recorded and submitted one at a time inside the first pass (the
    /// hard technique updated to each sample's light), so that only one sample's
    /// resources exist at once; the recorder's encoder gets the final average. GPU
    /// timestamps around the first pass therefore cover none of its samples: its CPU
    /// wall-clock (submit and wait) is its cost.
    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        recorder.pass("hard samples", &mut |_| self.record_samples(targets))?;
        recorder.pass("average", &mut |encoder| {
            let sums = [view(&self.sums[0]), view(&self.sums[1])];
            let done = self.done.max(1);
            let total = &sums[done % 2];
            let step = self.pass.step(
                targets.device,
                targets.queue,
                total,
                total,
                1.0 / done as f32,
                0.0,
            );
            self.pass.record(encoder, &step, targets.visibility);
            Ok(())
        })
    }
}

impl Accumulation {
    /// This frame's samples (all, or a progressive sum's next batch) into the running sum,
    /// each in its own submission.
    fn record_samples(&mut self, targets: &FrameTargets<'_>) -> Result<(), GpuError> {
        let (device, queue) = (targets.device, targets.queue);
        let sums = [view(&self.sums[0]), view(&self.sums[1])];
        let n = self.strata.len();
        let sample_view = view(&self.sample_target);
        let Some((area, spot, camera)) = self.frame.take() else {
            return Err(super::shadow_map::not_updated());
        };
        // Every sample each frame, or the next batch of a progressive sum.
        let (start, end) = match self.per_frame {
            None => (0, n),
            Some(b) => (self.done, (self.done + b as usize).min(n)),
        };
        self.done = end;
        // The running sum starts at 0: the first step adds the first sample to itself
        // weighted 0.
        for k in start..end {
            let light = SceneLight::Hard(self.sample_light(&area, &spot, k)?);
            let mut sub = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("gnomon accumulation sample"),
            });
            let sample_targets = FrameTargets {
                visibility: &sample_view,
                ..*targets
            };
            let inputs = FrameInputs {
                scene: &self.scene,
                light,
                camera: &camera,
                time: 0.0,
            };
            self.hard.update(device, queue, &inputs)?;
            self.hard.record(
                &sample_targets,
                &mut EncoderRecorder {
                    encoder: &mut sub,
                    debug_groups: self.debug_groups,
                },
            )?;
            let (from, to) = (&sums[k % 2], &sums[(k + 1) % 2]);
            let step = if k == 0 {
                self.pass
                    .step(device, queue, &sample_view, &sample_view, 1.0, 0.0)
            } else {
                self.pass.step(device, queue, from, &sample_view, 1.0, 1.0)
            };
            self.pass.record(&mut sub, &step, to);
            queue.submit([sub.finish()]);
            if k % 8 == 7 {
                crate::context::wait_for_submissions(device)
                    .map_err(|e| GpuError::DeviceLost(e.to_string()))?;
            }
        }
        self.frame = Some((area, spot, camera));
        Ok(())
    }
}
