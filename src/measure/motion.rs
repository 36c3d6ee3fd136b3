//! Techniques in motion: a method prepared once and driven through an animation's frames,
//! each frame measured against the CPU reference of that frame, and the frames compared
//! with each other for flicker.
//!
//! Flicker is what a still frame cannot show: for hard visibility, the share of pixels
//! (receivers in both frames) whose lit/shadowed state changes from one frame to the next
//! while the reference's does not; for soft values, the mean frame-to-frame change in
//! excess of the reference's.

use super::{Against, Method, Metrics, RowError, SoftNumbers};
use gnomon_geometry::animation::Animation;
use gnomon_geometry::compare::{compare_hard, compare_soft};
use gnomon_geometry::reference::{ReferenceImage, pixel_world_position};
use gnomon_geometry::scene::Scene;
use gnomon_gpu::{FrameInputs, GpuContext, VisibilityRenderer};
use gnomon_shadowmath::{Camera, Projection};
use serde::Serialize;
use std::time::Instant;

/// One frame of a method in motion.
#[derive(Debug, Clone, Serialize)]
pub struct MotionFrame {
    /// The animation's time, seconds.
    pub time: f32,
    /// Hard figures against this frame's reference (hard methods).
    pub hard: Option<Metrics>,
    /// Soft figures against this frame's reference (soft methods).
    pub soft: Option<SoftNumbers>,
    /// Flicker against the frame before (none for the first frame): percent of the pixels
    /// that are receivers in both frames, for hard methods; the mean excess change, for
    /// soft ones.
    pub flicker: Option<f64>,
    /// Hard flicker split as the still-frame metrics are: the percent of the paired points
    /// within 2 pixels of a shadow edge of this frame's reference that flicker, and of
    /// those further away (hard methods, after the first frame).
    pub flicker_band: Option<f64>,
    /// The same, away from the edges.
    pub flicker_away: Option<f64>,
    /// The CPU time of the frame's update (instances, fitting, silhouettes, uploads), ms.
    pub update_ms: f64,
    /// The frame's wall time: update, passes and the visibility's read-back, ms.
    pub frame_ms: f64,
}

/// A method measured over an animation.
#[derive(Debug, Clone, Serialize)]
pub struct Motion {
    /// What the frames are measured against: hard, soft, ao, sky or sky-bounce.
    pub against: &'static str,
    /// Samples per pixel of each frame's reference (1 for hard visibility).
    pub reference_spp: u32,
    /// Every frame, in order.
    pub frames: Vec<MotionFrame>,
}

impl Motion {
    /// The still-frame error of each frame: the mismatch percent (hard) or the MAE (soft).
    #[must_use]
    pub fn errors(&self) -> Vec<f64> {
        self.frames
            .iter()
            .map(|f| match (&f.hard, &f.soft) {
                (Some(h), _) => h.mismatch_percent,
                (None, Some(s)) => s.mae,
                (None, None) => 0.0,
            })
            .collect()
    }

    /// The mean and the worst of [`errors`](Self::errors).
    #[must_use]
    pub fn error_mean_and_worst(&self) -> (f64, f64) {
        mean_and_max(&self.errors())
    }

    /// The mean and the worst flicker between successive frames.
    #[must_use]
    pub fn flicker_mean_and_worst(&self) -> (f64, f64) {
        let f: Vec<f64> = self.frames.iter().filter_map(|f| f.flicker).collect();
        mean_and_max(&f)
    }

    /// The mean hard flicker in the edge band and away from it, where measured.
    #[must_use]
    pub fn flicker_band_and_away(&self) -> Option<(f64, f64)> {
        let band: Vec<f64> = self.frames.iter().filter_map(|f| f.flicker_band).collect();
        let away: Vec<f64> = self.frames.iter().filter_map(|f| f.flicker_away).collect();
        if band.is_empty() {
            return None;
        }
        Some((mean_and_max(&band).0, mean_and_max(&away).0))
    }

    /// The median update and frame times, ms, over the frames after the first (the first
    /// frame's update makes the technique's lazily sized buffers).
    #[must_use]
    pub fn median_times_ms(&self) -> (f64, f64) {
        let rest = if self.frames.len() > 1 {
            &self.frames[1..]
        } else {
            &self.frames[..]
        };
        let median = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(0.0)
        };
        (
            median(rest.iter().map(|f| f.update_ms).collect()),
            median(rest.iter().map(|f| f.frame_ms).collect()),
        )
    }

    /// `gnomon animate`'s line for it, the name right-aligned.
    #[must_use]
    pub fn line(&self, name: &str) -> String {
        let (mean, worst) = self.error_mean_and_worst();
        let (flicker, flicker_worst) = self.flicker_mean_and_worst();
        let (update, frame) = self.median_times_ms();
        let n = self.frames.len();
        if self.against == "hard" {
            let (band, away) = self.flicker_band_and_away().unwrap_or((0.0, 0.0));
            format!(
                "{name:>28}: {mean:>7.3}% mismatched on average, {worst:.3}% in the worst frame; flicker {flicker:.3}% (worst {flicker_worst:.3}%; {band:.3}% in the edge band, {away:.3}% away); {update:.3} ms CPU update, {frame:.1} ms a frame ({n} frames)"
            )
        } else {
            format!(
                "{name:>28}: MAE {mean:.4} on average, {worst:.4} in the worst frame; flicker {flicker:.4} (worst {flicker_worst:.4}); {update:.3} ms CPU update, {frame:.1} ms a frame ({n} frames)"
            )
        }
    }
}

fn mean_and_max(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (0.0, 0.0);
    }
    (
        v.iter().sum::<f64>() / v.len() as f64,
        v.iter().copied().fold(f64::MIN, f64::max),
    )
}

/// How far from a pixel's centre (pixels, per axis) a point reprojected from the next frame
/// may land and still be compared there.
pub const NEAR: f32 = 0.1;

/// One frame's reference and its camera, as flicker pairs its pixels.
#[derive(Debug, Clone, Copy)]
pub struct Seen<'a> {
    /// The frame's reference (value, view depth, receivers).
    pub reference: &'a ReferenceImage,
    /// The camera it was rendered through.
    pub camera: &'a Camera,
}

/// The pixels of frame `b` paired with the pixel of frame `a` that saw the same surface
/// point: each receiver pixel of `b` is moved to the world by its reference depth and
/// projected through `a`'s camera; it is kept where it lands within [`NEAR`] of a pixel's
/// centre that is a receiver at the same view depth (within 1%: not occluded in `a`).
/// With a still camera every receiver pairs with itself; a moving one pairs a sample of
/// them, each with the pixel that saw the same point. Pairs are `(index in a, index in
/// b)`.
#[must_use]
pub fn same_points(a: Seen<'_>, b: Seen<'_>) -> Vec<(usize, usize)> {
    let (w, h) = (b.reference.width, b.reference.height);
    let clip_from_world = a.camera.clip_from_world();
    let forward = a.camera.forward.normalize();
    let mut pairs = Vec::new();
    for (j, &receiver) in b.reference.receiver.iter().enumerate() {
        let depth = b.reference.depth[j];
        if !(receiver && depth.is_finite()) {
            continue;
        }
        let world = pixel_world_position(b.camera, w, h, j, depth);
        let clip = clip_from_world * world.extend(1.0);
        if clip.w <= 0.0 {
            continue;
        }
        let ndc = clip.truncate() / clip.w;
        let fx = (ndc.x * 0.5 + 0.5) * a.reference.width as f32;
        let fy = (0.5 - ndc.y * 0.5) * a.reference.height as f32;
        let (x, y) = (fx.floor(), fy.floor());
        // Only points that land within NEAR of a pixel's centre: a nearest-pixel lookup
        // further off would compare other points, and count every edge's resampling as
        // flicker.
        if (fx - x - 0.5).abs() > NEAR || (fy - y - 0.5).abs() > NEAR {
            continue;
        }
        if !(x >= 0.0 && y >= 0.0 && x < a.reference.width as f32 && y < a.reference.height as f32)
        {
            continue;
        }
        let i = y as usize * a.reference.width as usize + x as usize;
        let seen = (world - a.camera.eye).dot(forward);
        if a.reference.receiver[i] && (a.reference.depth[i] - seen).abs() <= 0.01 * seen.abs() {
            pairs.push((i, j));
        }
    }
    pairs
}

/// Hard flicker between two frames: of the surface points both frames see on receivers
/// ([`same_points`]), the percent whose lit state (value at least 0.5) in `test` changes
/// while the reference's does not.
#[must_use]
pub fn hard_flicker(
    pairs: &[(usize, usize)],
    a: (&ReferenceImage, &[f32]),
    b: (&ReferenceImage, &[f32]),
) -> f64 {
    let lit = |v: f32| v >= 0.5;
    let flicker = pairs
        .iter()
        .filter(|&&(i, j)| lit(a.1[i]) != lit(b.1[j]) && lit(a.0.value[i]) == lit(b.0.value[j]))
        .count();
    100.0 * flicker as f64 / pairs.len().max(1) as f64
}

/// [`hard_flicker`] over the pairs whose point in frame `b` is in `near_b` (the edge band of
/// `b`'s reference, [`gnomon_geometry::compare::near_boundary`]), and over the others:
/// `(band, away)` percents of their own pairs.
#[must_use]
pub fn hard_flicker_split(
    pairs: &[(usize, usize)],
    a: (&ReferenceImage, &[f32]),
    b: (&ReferenceImage, &[f32]),
    near_b: &[bool],
) -> (f64, f64) {
    type Pairs = Vec<(usize, usize)>;
    let (band, away): (Pairs, Pairs) = pairs.iter().partition(|&&(_, j)| near_b[j]);
    (hard_flicker(&band, a, b), hard_flicker(&away, a, b))
}

/// Soft flicker between two frames: over the same surface points ([`same_points`]), the
/// mean of `|Δtest| - |Δreference|` where positive (the change the reference does not
/// have).
#[must_use]
pub fn soft_flicker(
    pairs: &[(usize, usize)],
    a: (&ReferenceImage, &[f32]),
    b: (&ReferenceImage, &[f32]),
) -> f64 {
    let excess: f64 = pairs
        .iter()
        .map(|&(i, j)| {
            let d = (b.1[j] - a.1[i]).abs() - (b.0.value[j] - a.0.value[i]).abs();
            f64::from(d.max(0.0))
        })
        .sum();
    excess / pairs.len().max(1) as f64
}

/// `camera` with its perspective aspect set to `size`'s (the report's and the motion
/// measurements' frames).
#[must_use]
pub fn with_aspect(mut camera: Camera, size: (u32, u32)) -> Camera {
    if let Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = size.0 as f32 / size.1 as f32;
    }
    camera
}

/// One measured frame's pictures, as [`measure_motion_with`] hands them on.
#[derive(Debug, Clone, Copy)]
pub struct MotionPicture<'a> {
    /// The frame's index.
    pub index: usize,
    /// The animation's time, seconds.
    pub time: f32,
    /// The frame's reference.
    pub reference: &'a ReferenceImage,
    /// The technique's value at each pixel.
    pub value: &'a [f32],
}

/// The references of one animation's frames, kept for the next method measured over the
/// same frames (the report's rows of one comparison share them): the caller keeps the
/// scene, the animation, the view, the size and the frame count the same; a different
/// quantity, sample count or frame count starts them afresh.
#[derive(Debug, Clone, Default)]
pub struct SharedReferences {
    key: Option<(&'static str, u32, usize)>,
    frames: Vec<ReferenceImage>,
}

impl SharedReferences {
    /// None yet.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// How many frames' references it holds.
    #[must_use]
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether it holds none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }
}

/// An animation played through one method: the scene posed at each time, the camera moved,
/// and the technique prepared at the first frame and updated at every later one. The
/// motion measurements and the soak drive it.
#[derive(Debug)]
pub struct Player<'a> {
    rest: &'a Scene,
    animation: &'a Animation,
    method: &'a Method,
    size: (u32, u32),
    base: Camera,
    /// The pose of the last frame.
    pub scene: Scene,
    renderer: Option<VisibilityRenderer<Box<dyn gnomon_gpu::FrameTechnique>>>,
}

impl<'a> Player<'a> {
    /// Checks `animation` against `rest` and finds the view (`None`: the scene's first).
    ///
    /// # Errors
    /// An animation that does not play on the scene, or no such view.
    pub fn new(
        rest: &'a Scene,
        animation: &'a Animation,
        view: Option<&str>,
        size: (u32, u32),
        method: &'a Method,
    ) -> Result<Self, RowError> {
        animation
            .validate(rest)
            .map_err(|e| RowError::Failed(format!("the animation: {e}")))?;
        let view = rest
            .view(view)
            .ok_or_else(|| RowError::Failed(format!("no view {:?}", view.unwrap_or(""))))?;
        Ok(Self {
            rest,
            animation,
            method,
            size,
            base: with_aspect(view.camera, size),
            scene: rest.clone(),
            renderer: None,
        })
    }

    /// Poses [`Self::scene`] at `time` and returns the camera there.
    ///
    /// # Errors
    /// A pose or camera the animation cannot make at that time.
    pub fn pose(&mut self, time: f32) -> Result<Camera, RowError> {
        let failed = |e: gnomon_geometry::animation::AnimationError| {
            RowError::Failed(format!("the animation at {time} s: {e}"))
        };
        self.animation
            .pose(self.rest, time, &mut self.scene)
            .map_err(failed)?;
        self.animation.camera(&self.base, time).map_err(failed)
    }

    /// Renders the frame of animation time `time`, telling the technique its clock is
    /// `clock` (the same, but for a looping soak, whose clock keeps running): the camera
    /// and the technique's visibility.
    ///
    /// # Errors
    /// As [`Self::pose`], and the technique's preparation and GPU errors.
    pub fn frame(
        &mut self,
        gpu: &GpuContext,
        time: f32,
        clock: f32,
    ) -> Result<(Camera, gnomon_gpu::Visibility), RowError> {
        let camera = self.pose(time)?;
        if self.renderer.is_none() {
            let technique = self.method.technique(&self.scene, &camera)?;
            self.renderer = Some(VisibilityRenderer::new(
                gpu,
                &self.scene,
                self.size,
                &technique,
            )?);
        }
        let r = self.renderer.as_mut().expect("prepared above");
        let image = r.render(gpu, &FrameInputs::new(&self.scene, &camera, clock)?)?;
        Ok((camera, image))
    }

    /// Drops the technique (its GPU objects), keeping the pose.
    pub fn finish(&mut self) {
        self.renderer = None;
    }
}

/// Measures `method` over `frames` frames of `animation` played on `rest` through the
/// view `view` (the animation's camera path where it has one): the technique is prepared
/// once, for the first frame, and updated for each; each frame's visibility is measured
/// against its own reference (`spp` samples per pixel for soft and ambient ones).
///
/// # Errors
/// A method that cannot move yet (SSDO and its baseline, whose value is a deferred
/// frame's); an animation that does not play on the scene; GPU and reference errors.
#[allow(clippy::too_many_arguments)]
pub fn measure_motion(
    gpu: &GpuContext,
    rest: &Scene,
    animation: &Animation,
    view: Option<&str>,
    size: (u32, u32),
    method: &Method,
    frames: usize,
    spp: u32,
) -> Result<Motion, RowError> {
    measure_motion_with(
        gpu,
        rest,
        animation,
        view,
        size,
        method,
        frames,
        spp,
        &mut SharedReferences::new(),
        &mut |_| {},
    )
}

/// [`measure_motion`], taking the frames' references from `shared` where it holds them
/// (and keeping those it makes there), and handing each frame's pictures to `on_frame` as
/// it is measured (for an animated picture of the technique beside its reference).
///
/// # Errors
/// As [`measure_motion`].
#[allow(clippy::too_many_arguments)]
pub fn measure_motion_with(
    gpu: &GpuContext,
    rest: &Scene,
    animation: &Animation,
    view: Option<&str>,
    size: (u32, u32),
    method: &Method,
    frames: usize,
    spp: u32,
    shared: &mut SharedReferences,
    on_frame: &mut dyn FnMut(MotionPicture<'_>),
) -> Result<Motion, RowError> {
    if let Method::Ao(kind) = method
        && kind.is_light()
    {
        return Err(RowError::Unsupported(
            "SSDO is measured from a deferred frame, which does not move yet".into(),
        ));
    }
    let mut player = Player::new(rest, animation, view, size, method)?;
    let against = Against::of(method, rest);
    let spp = if against == Against::Hard { 1 } else { spp };
    // Every frame is rendered first, and only then are the references ray traced: their
    // thread pool and the software adapter's would share the cores, and the frame times
    // would measure that.
    let mut rendered = Vec::with_capacity(frames);
    for time in animation.frame_times(frames) {
        let started = Instant::now();
        let (camera, image) = player.frame(gpu, time, time)?;
        let frame_ms = 1e3 * started.elapsed().as_secs_f64();
        rendered.push((
            time,
            camera,
            image.value,
            1e3 * image.update_seconds,
            frame_ms,
        ));
    }
    player.finish();
    let key = Some((against.name(), spp, frames));
    if shared.key != key {
        *shared = SharedReferences {
            key,
            frames: Vec::new(),
        };
    }
    let mut out = Vec::with_capacity(frames);
    let mut previous: Option<(ReferenceImage, Vec<f32>, Camera)> = None;
    for (time, camera, value, update_ms, frame_ms) in rendered {
        player.pose(time)?;
        let scene = &player.scene;
        let k = out.len();
        let reference = match shared.frames.get(k) {
            Some(r) => r.clone(),
            None => {
                let r = against.reference(scene, &camera, size, spp)?;
                shared.frames.push(r.clone());
                r
            }
        };
        let (hard, soft) = if against == Against::Hard {
            let h = compare_hard(
                &reference.value,
                &value,
                &reference.receiver,
                size.0 as usize,
                size.1 as usize,
                2,
            );
            (Some(Metrics::from_hard(&h)), None)
        } else {
            let m = compare_soft(&reference.value, &value, &reference.receiver);
            let mean = |v: &[f32]| super::ao::masked_mean(v, &reference.receiver);
            (
                None,
                Some(SoftNumbers {
                    receiver_pixels: m.pixels,
                    mae: m.mae,
                    rmse: m.rmse,
                    p99: m.p99,
                    false_lit_percent: super::soft::false_lit_percent(
                        &reference.value,
                        &value,
                        &reference.receiver,
                    ),
                    mean: mean(&value),
                    reference_mean: mean(&reference.value),
                }),
            )
        };
        let flicker = previous.as_ref().map(|(r, v, c)| {
            let pairs = same_points(
                Seen {
                    reference: r,
                    camera: c,
                },
                Seen {
                    reference: &reference,
                    camera: &camera,
                },
            );
            let (a, b) = ((r, v.as_slice()), (&reference, value.as_slice()));
            if against == Against::Hard {
                let near = gnomon_geometry::compare::near_boundary(
                    &reference.value,
                    &reference.receiver,
                    size.0 as usize,
                    size.1 as usize,
                    2,
                );
                let (band, away) = hard_flicker_split(&pairs, a, b, &near);
                (hard_flicker(&pairs, a, b), Some(band), Some(away))
            } else {
                (soft_flicker(&pairs, a, b), None, None)
            }
        });
        let (flicker, flicker_band, flicker_away) = match flicker {
            Some((f, band, away)) => (Some(f), band, away),
            None => (None, None, None),
        };
        on_frame(MotionPicture {
            index: k,
            time,
            reference: &reference,
            value: &value,
        });
        out.push(MotionFrame {
            time,
            hard,
            soft,
            flicker,
            flicker_band,
            flicker_away,
            update_ms,
            frame_ms,
        });
        previous = Some((reference, value, camera));
    }
    Ok(Motion {
        against: against.name(),
        reference_spp: spp,
        frames: out,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(value: Vec<f32>, receiver: Vec<bool>) -> ReferenceImage {
        let n = value.len();
        ReferenceImage {
            width: n as u32,
            height: 1,
            value,
            std_error: vec![0.0; n],
            depth: vec![1.0; n],
            normal: vec![glam::Vec3::Y; n],
            receiver,
        }
    }

    #[test]
    fn flicker_counts_only_changes_the_reference_lacks() {
        // Pixel 0: both change (an edge that moved): no flicker. Pixel 1: only the test
        // changes: flicker. Pixel 2: nothing changes. Pixel 3: not paired.
        let a = image(vec![1.0, 1.0, 0.0, 1.0], vec![true; 4]);
        let b = image(vec![0.0, 1.0, 0.0, 1.0], vec![true; 4]);
        let pairs = [(0, 0), (1, 1), (2, 2)];
        let f = hard_flicker(
            &pairs,
            (&a, &[1.0, 1.0, 0.0, 1.0]),
            (&b, &[0.0, 0.0, 0.0, 0.0]),
        );
        assert!((f - 100.0 / 3.0).abs() < 1e-9, "{f}");
        // Split: pixels 0 and 1 near an edge of b (0 flickers not, 1 does), pixel 2 away.
        let (band, away) = hard_flicker_split(
            &pairs,
            (&a, &[1.0, 1.0, 0.0, 1.0]),
            (&b, &[0.0, 0.0, 0.0, 0.0]),
            &[true, true, false, false],
        );
        assert_eq!((band, away), (50.0, 0.0));
        // Soft: pixel 0 changes by 1 where the reference changes by 1 (no excess); pixel 1
        // by 0.3 where the reference stands still.
        let s = soft_flicker(
            &pairs,
            (&a, &[1.0, 0.5, 0.0, 1.0]),
            (&b, &[0.0, 0.8, 0.0, 0.0]),
        );
        assert!((s - 0.1).abs() < 1e-6, "{s}");
        assert_eq!(mean_and_max(&[]), (0.0, 0.0));
        assert_eq!(mean_and_max(&[1.0, 3.0]), (2.0, 3.0));
    }

    /// A still camera pairs every receiver with itself; a camera that turned pairs the
    /// points both frames see, at the pixel that saw them.
    #[test]
    fn same_points_follow_the_surface() {
        let scene = crate::scene::builtin::scene(crate::scene::builtin::MainLight::Sun);
        let size = (64, 48);
        let camera = with_aspect(scene.views[0].camera, size);
        let r = super::super::hard::hard_reference(&scene, &camera, size).unwrap();
        let seen = Seen {
            reference: &r,
            camera: &camera,
        };
        let pairs = same_points(seen, seen);
        let receivers = r.receiver.iter().filter(|&&x| x).count();
        assert!(
            pairs.len() as f64 > 0.99 * receivers as f64,
            "{} of {receivers}",
            pairs.len()
        );
        assert!(pairs.iter().all(|(i, j)| i == j));
        let mut turned = camera;
        let step = glam::Quat::from_rotation_y(2f32.to_radians());
        turned.forward = step * camera.forward;
        let r2 = super::super::hard::hard_reference(&scene, &turned, size).unwrap();
        let moved = same_points(
            seen,
            Seen {
                reference: &r2,
                camera: &turned,
            },
        );
        // A 2° turn of a 50° view shifts the picture by about 2.5 pixels of 64; a sample
        // of the points land near a pixel's centre.
        assert!(
            moved.len() > 20 && moved.len() < receivers / 2,
            "{}",
            moved.len()
        );
        let shift: f64 = moved
            .iter()
            .map(|&(i, j)| (i % 64) as f64 - (j % 64) as f64)
            .sum::<f64>()
            / moved.len() as f64;
        assert!(shift.abs() > 1.5 && shift.abs() < 4.0, "{shift}");
    }
}
