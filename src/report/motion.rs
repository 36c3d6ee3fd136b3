//! The report's "In motion" group: techniques prepared once and driven through the
//! built-in animation, each frame against its own reference, compared in sets (tight
//! against stable focusing under the orbit, fixed cascade splits against SDSM, a fixed
//! PCF box against a disk rotated per pixel, accumulation with a fixed sample pattern
//! against one per frame, baked AO against SSAO and GTAO under a moving caster, a shadow map against stencil volumes under the whole animation). Each set is a
//! table, a plot of error and flicker over time (SVG), and per row an animated picture
//! (APNG) of the technique beside the reference and the error.

use super::Group;
pub use super::model::MotionRow;
use super::model::Panel;
use crate::args::{AoArgs, QualityArg};
use crate::image_io::{file_stem, grey, hard_error_map, heat_map, write_apng};
use crate::measure::motion::{Motion, MotionPicture, SharedReferences, measure_motion_with};
use crate::measure::{Method, RowError};
use crate::scene::builtin::{MainLight, animation, scene};
use crate::soft::{Sampler, SoftKind};
use gnomon_geometry::animation::Animation;
use gnomon_gpu::{
    CascadeSettings, DiskKernel, Filter, GpuContext, KernelRadius, Partition, SamplePattern,
    ShadowMapSettings, StencilVolumeSettings,
};
use gnomon_shadowmath::Fit;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// What of an animation moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Moves {
    /// The camera path.
    pub camera: bool,
    /// The light paths.
    pub lights: bool,
    /// The instance paths.
    pub instances: bool,
}

impl Moves {
    /// Everything.
    pub const ALL: Self = Self {
        camera: true,
        lights: true,
        instances: true,
    };
    /// The camera alone.
    pub const CAMERA: Self = Self {
        camera: true,
        lights: false,
        instances: false,
    };
    /// The instances alone.
    pub const INSTANCES: Self = Self {
        camera: false,
        lights: false,
        instances: true,
    };

    /// `animation` with the paths of what does not move dropped.
    #[must_use]
    pub fn apply(self, mut animation: Animation) -> Animation {
        if !self.camera {
            animation.camera = None;
        }
        if !self.lights {
            animation.lights.clear();
        }
        if !self.instances {
            animation.instances.clear();
        }
        animation
    }

    /// In words: `camera, lights, instances`.
    #[must_use]
    pub fn words(self) -> String {
        let mut w = Vec::new();
        for (on, name) in [
            (self.camera, "camera"),
            (self.lights, "lights"),
            (self.instances, "instances"),
        ] {
            if on {
                w.push(name);
            }
        }
        w.join(", ")
    }
}

/// One row of the group, before it is measured.
#[derive(Debug, Clone)]
pub struct MotionSpec {
    /// The comparison it belongs to (the rows of one set share their frames' references).
    pub set: &'static str,
    /// Its name in the set.
    pub name: &'static str,
    /// The built-in scene's main light.
    pub light: MainLight,
    /// What moves.
    pub moves: Moves,
    /// How it is rendered.
    pub method: Method,
}

/// Each set: its title, its short name for the terminal, what it shows, and how fast its
/// frames play: `Some(fps)` for a clip of the animation's start at that rate (the frames of
/// a real-time run, where shimmer shows), `None` for frames spread over the whole
/// animation.
pub const SETS: &[(&str, &str, &str, Option<f32>)] = &[
    (
        "Focusing while the camera orbits",
        "focusing",
        "A map fitted tightly to the view changes its texel grid every frame, so shadow edges crawl; stable focusing (a rotation-invariant sphere, rounded up, its origin snapped to texels) keeps the grid still and pays in resolution.",
        Some(30.0),
    ),
    (
        "Cascade splits while the camera orbits",
        "cascades",
        "Fixed practical splits against SDSM's splits from each frame's depths: the sampled depth range moves the splits and the texel size with every frame.",
        Some(30.0),
    ),
    (
        "A fixed kernel against per-pixel noise",
        "kernels",
        "A 9×9 PCF box is the same pattern every frame; a Vogel disk rotated per pixel by screen-space noise turns banding into noise that stays on the screen while the surfaces move under it.",
        Some(30.0),
    ),
    (
        "A fixed sample pattern against one per frame",
        "accumulation",
        "Sixteen shadow maps from points of the area light: with the same points every frame the sampling error stays on the surfaces (bands that move only with the light); with points jittered afresh each frame it becomes noise that changes every frame, which only a temporal filter would average out.",
        Some(30.0),
    ),
    (
        "Ambient occlusion with a moving caster",
        "AO",
        "The lecture: baked AO suits static scenes only. The sphere rolls over the ground; the bake keeps the occlusion of where it stood, while SSAO and GTAO see each frame as it is.",
        None,
    ),
    (
        "The whole animation",
        "whole",
        "The camera orbits, the sun sinks and turns, the sphere rolls: the shadow map refits every frame, the stencil volumes re-extrude every silhouette.",
        None,
    ),
];

/// The set of this title.
#[must_use]
pub fn set(
    title: &str,
) -> Option<&'static (&'static str, &'static str, &'static str, Option<f32>)> {
    SETS.iter().find(|s| s.0 == title)
}

/// The group's rows.
#[must_use]
pub fn motion_specs() -> Vec<MotionSpec> {
    let map = ShadowMapSettings::default().with_resolution(512);
    let four = map.clone().with_cascades(CascadeSettings::new(4));
    let sdsm = map.clone().with_partition(Partition::Sdsm {
        count: 4,
        scheme: CascadeSettings::new(4).scheme,
    });
    let soft = |kind| Method::Soft {
        kind,
        map: ShadowMapSettings::default(),
    };
    let ao = AoArgs {
        radius: super::AO_RADIUS,
        ..AoArgs::default()
    };
    let spec = |set, name, light, moves, method| MotionSpec {
        set,
        name,
        light,
        moves,
        method,
    };
    let (orbit, sun) = (Moves::CAMERA, MainLight::Sun);
    vec![
        spec(
            SETS[0].0,
            "512², tight",
            sun,
            orbit,
            Method::ShadowMap(map.clone().with_fit(Fit::Tight)),
        ),
        spec(
            SETS[0].0,
            "512², stable",
            sun,
            orbit,
            Method::ShadowMap(map.clone().with_fit(Fit::Stable)),
        ),
        spec(
            SETS[1].0,
            "512², 4 cascades",
            sun,
            orbit,
            Method::ShadowMap(four),
        ),
        spec(
            SETS[1].0,
            "512², SDSM, 4 cascades",
            sun,
            orbit,
            Method::ShadowMap(sdsm),
        ),
        spec(
            SETS[2].0,
            "PCF 9×9",
            MainLight::Area,
            orbit,
            soft(SoftKind::Pcf(Filter::Box { size: 9 })),
        ),
        spec(
            SETS[2].0,
            "PCF Vogel 16, 3 texels",
            MainLight::Area,
            orbit,
            soft(SoftKind::Pcf(Filter::Disk {
                kernel: DiskKernel::Vogel,
                taps: 16,
                radius: KernelRadius::Texels(3.0),
            })),
        ),
        spec(
            SETS[3].0,
            "accumulation 16, fixed",
            MainLight::Area,
            orbit,
            soft(SoftKind::Accumulation {
                samples: 16,
                sample: Sampler::ShadowMap,
                pattern: SamplePattern::Fixed,
            }),
        ),
        spec(
            SETS[3].0,
            "accumulation 16, per frame",
            MainLight::Area,
            orbit,
            soft(SoftKind::Accumulation {
                samples: 16,
                sample: Sampler::ShadowMap,
                pattern: SamplePattern::PerFrame,
            }),
        ),
        spec(
            SETS[4].0,
            "baked per-vertex AO",
            sun,
            Moves::INSTANCES,
            Method::Ao(AoArgs::baked(&ao)),
        ),
        spec(
            SETS[4].0,
            "SSAO 16",
            sun,
            Moves::INSTANCES,
            Method::Ao(AoArgs::ssao(&AoArgs {
                ao_samples: Some(16),
                ..ao.clone()
            })),
        ),
        spec(
            SETS[4].0,
            "GTAO high",
            sun,
            Moves::INSTANCES,
            Method::Ao(AoArgs::gtao(&AoArgs {
                quality: QualityArg::High,
                ..ao
            })),
        ),
        spec(
            SETS[5].0,
            "shadow map 2048²",
            sun,
            Moves::ALL,
            Method::ShadowMap(ShadowMapSettings::default()),
        ),
        spec(
            SETS[5].0,
            "stencil volumes",
            sun,
            Moves::ALL,
            Method::Stencil(StencilVolumeSettings::default()),
        ),
    ]
}

/// The middle third of a strip: the frame's picture beside its reference and the error, as
/// one RGB image three frames wide. AO is shown as the sky's visibility, 1 − AO.
#[must_use]
pub fn strip(picture: &MotionPicture<'_>, against: &str) -> Vec<u8> {
    let r = picture.reference;
    let (w, h) = (r.width as usize, r.height as usize);
    let shown = |v: &[f32]| -> Vec<f32> {
        if against == "ao" {
            crate::measure::sky_visibility(v)
        } else {
            v.to_vec()
        }
    };
    let (test, truth) = (shown(picture.value), shown(&r.value));
    let mask = Some(r.receiver.as_slice());
    let (a, b) = (grey(&test, mask), grey(&truth, mask));
    let error = if against == "hard" {
        hard_error_map(&r.value, picture.value, &r.receiver)
    } else {
        heat_map(&r.value, picture.value, &r.receiver, 0.25)
    };
    let mut out = Vec::with_capacity(9 * w * h);
    for y in 0..h {
        for part in [&a, &b] {
            for &g in &part[y * w..(y + 1) * w] {
                out.extend_from_slice(&[g, g, g]);
            }
        }
        out.extend_from_slice(&error[3 * y * w..3 * (y + 1) * w]);
    }
    out
}

/// An SVG plot of each series' error per frame (above) and flicker between frames (below)
/// over the animation's time, one colour per series, with its legend.
#[must_use]
pub fn svg_plot(title: &str, series: &[(&str, &Motion)], duration: f32) -> String {
    const COLOURS: [&str; 4] = ["#f0b429", "#4dabf7", "#ff6b6b", "#63e6be"];
    let (w, left, right, top, panel, gap) = (720.0f64, 70.0, 190.0, 36.0, 130.0, 46.0);
    let h = top + 2.0 * panel + gap + 40.0;
    let hard = series.first().is_some_and(|(_, m)| m.against == "hard");
    let (error_unit, flicker_unit) = if hard {
        ("% mismatched", "% flicker")
    } else {
        ("MAE", "excess change")
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\"><rect width=\"{w}\" height=\"{h}\" fill=\"white\"/><text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">{}</text>",
        (left + w - right) / 2.0,
        super::markup::escape(title)
    );
    let x = |t: f32| left + f64::from(t / duration.max(1e-6)) * (w - left - right);
    let panels: [(&str, Points); 2] = [(error_unit, error_points), (flicker_unit, flicker_points)];
    for (p, (unit, values)) in panels.iter().enumerate() {
        let y0 = top + p as f64 * (panel + gap);
        let points: Vec<Vec<(f32, f64)>> = series.iter().map(|(_, m)| values(m)).collect();
        let max = points
            .iter()
            .flatten()
            .map(|&(_, v)| v)
            .fold(0.0f64, f64::max)
            .max(1e-9)
            * 1.1;
        let y = |v: f64| y0 + panel - v / max * panel;
        let _ = writeln!(
            out,
            "<path d=\"M{left} {y0} V{} H{}\" stroke=\"black\" fill=\"none\"/><text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text><text x=\"{}\" y=\"{}\" text-anchor=\"end\">0</text><text x=\"{left}\" y=\"{}\">{unit}</text>",
            y0 + panel,
            w - right,
            left - 6.0,
            y0 + 4.0,
            format_value(max, hard),
            left - 6.0,
            y0 + panel + 4.0,
            y0 - 6.0
        );
        for (k, pts) in points.iter().enumerate() {
            let d: Vec<String> = pts
                .iter()
                .map(|&(t, v)| format!("{:.1},{:.1}", x(t), y(v)))
                .collect();
            let _ = writeln!(
                out,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\"/>",
                d.join(" "),
                COLOURS[k % COLOURS.len()]
            );
        }
    }
    let bottom = top + 2.0 * panel + gap;
    let _ = writeln!(
        out,
        "<text x=\"{left}\" y=\"{}\" text-anchor=\"middle\">0 s</text><text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{duration} s</text>",
        bottom + 16.0,
        w - right,
        bottom + 16.0
    );
    for (k, (name, _)) in series.iter().enumerate() {
        let ly = top + 10.0 + 20.0 * k as f64;
        let _ = writeln!(
            out,
            "<rect x=\"{}\" y=\"{}\" width=\"14\" height=\"4\" fill=\"{}\"/><text x=\"{}\" y=\"{}\">{}</text>",
            w - right + 12.0,
            ly - 4.0,
            COLOURS[k % COLOURS.len()],
            w - right + 32.0,
            ly,
            super::markup::escape(name)
        );
    }
    out.push_str("</svg>\n");
    out
}

/// A plot's points: (time, value).
type Points = fn(&Motion) -> Vec<(f32, f64)>;

/// Each frame's still-frame error.
fn error_points(m: &Motion) -> Vec<(f32, f64)> {
    m.frames.iter().map(|f| f.time).zip(m.errors()).collect()
}

/// Each frame's flicker against the frame before (none for the first).
fn flicker_points(m: &Motion) -> Vec<(f32, f64)> {
    m.frames
        .iter()
        .filter_map(|f| f.flicker.map(|v| (f.time, v)))
        .collect()
}

fn format_value(v: f64, hard: bool) -> String {
    if hard {
        format!("{v:.2}%")
    } else {
        format!("{v:.4}")
    }
}

/// How the group is measured.
#[derive(Debug, Clone, Copy)]
pub struct MotionOptions {
    /// The frames' size.
    pub size: (u32, u32),
    /// Frames over the 8 s animation.
    pub frames: usize,
    /// Samples per pixel of each frame's soft and AO references.
    pub spp: u32,
}

/// Measures the group's rows on the built-in scene; writes each row's APNG and each set's
/// plot into `out`. Returns the rows and the group's panels (one per set: its table and
/// plot, and its rows' animations).
#[must_use]
pub fn measure_group(
    gpu: &GpuContext,
    specs: &[MotionSpec],
    options: MotionOptions,
    out: &Path,
    progress: &indicatif::ProgressBar,
) -> (Vec<MotionRow>, Vec<Panel>) {
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let mut shared = SharedReferences::new();
    let mut set_start = 0;
    // Rows of one light, one motion and one pace see the same frames: they share the
    // frames' references (the shared set starts afresh where the quantity changes too).
    let frames_of = |spec: &MotionSpec| (spec.light, spec.moves, set(spec.set).and_then(|s| s.3));
    for (k, spec) in specs.iter().enumerate() {
        if k > 0 && frames_of(&specs[k - 1]) != frames_of(spec) {
            shared = SharedReferences::new();
        }
        progress.set_message(format!("{}: {}", spec.set, spec.name));
        rows.push(measure_one(gpu, spec, options, out, &mut shared));
        progress.inc(1);
        let last = specs.get(k + 1).is_none_or(|n| n.set != spec.set);
        if last {
            panels.push(set_panel(spec.set, &rows[set_start..], out));
            set_start = rows.len();
        }
    }
    (rows, panels)
}

fn measure_one(
    gpu: &GpuContext,
    spec: &MotionSpec,
    options: MotionOptions,
    out: &Path,
    shared: &mut SharedReferences,
) -> MotionRow {
    let mut row = MotionRow {
        set: spec.set.to_string(),
        name: spec.name.to_string(),
        light: format!("{:?}", spec.light).to_lowercase(),
        moves: spec.moves.words(),
        reason: None,
        failed: false,
        motion: None,
        animation: None,
    };
    let rest = scene(spec.light);
    let mut played = spec.moves.apply(animation(spec.light));
    if let Some(fps) = set(spec.set).and_then(|s| s.3) {
        played.duration = played.duration.min(options.frames as f32 / fps);
    }
    let mut strips = Vec::new();
    let against = crate::measure::Against::of(&spec.method, &rest).name();
    let result = measure_motion_with(
        gpu,
        &rest,
        &played,
        None,
        options.size,
        &spec.method,
        options.frames,
        options.spp,
        shared,
        &mut |p| strips.push(strip(&p, against)),
    );
    match result {
        Ok(m) => {
            let file = format!(
                "motion-{}.png",
                file_stem(&format!("{} {}", spec.set, spec.name))
            );
            // Shown at the animation's own pace.
            let delay = (1000.0 * played.duration / options.frames.max(1) as f32) as u16;
            match write_apng(
                &out.join(&file),
                3 * options.size.0,
                options.size.1,
                &strips,
                delay.max(20),
            ) {
                Ok(()) => row.animation = Some(file),
                Err(e) => {
                    row.failed = true;
                    row.reason = Some(e);
                }
            }
            row.motion = Some(m);
        }
        Err(RowError::Unsupported(e)) => row.reason = Some(e),
        Err(RowError::Failed(e)) => {
            row.failed = true;
            row.reason = Some(e);
        }
    }
    row
}

/// A set's panel: its table (Markdown), its plot and its rows' animations.
fn set_panel(title: &str, rows: &[MotionRow], out: &Path) -> Panel {
    let mut text = match set(title) {
        Some((_, _, caption, Some(fps))) => {
            format!("{caption} The animation's first frames at {fps} frames a second.\n\n")
        }
        Some((_, _, caption, None)) => {
            format!("{caption} Frames spread over the whole animation.\n\n")
        }
        None => String::new(),
    };
    let set = title;
    text.push_str("| technique | moves | mean error | worst frame | flicker | worst flicker | flicker, edge band / away | CPU update | frame |\n|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        match &r.motion {
            Some(m) => {
                let (mean, worst) = m.error_mean_and_worst();
                let (flicker, flicker_worst) = m.flicker_mean_and_worst();
                let (update, frame) = m.median_times_ms();
                let hard = m.against == "hard";
                let split = m
                    .flicker_band_and_away()
                    .map_or("–".to_string(), |(b, a)| format!("{b:.3}% / {a:.3}%"));
                let _ = writeln!(
                    text,
                    "| {} | {} | {} | {} | {} | {} | {split} | {update:.3} ms | {frame:.1} ms |",
                    r.name,
                    r.moves,
                    format_value(mean, hard),
                    format_value(worst, hard),
                    format_value(flicker, hard),
                    format_value(flicker_worst, hard)
                );
            }
            None => {
                let _ = writeln!(
                    text,
                    "| {} | {} | {} | | | | | | |",
                    r.name,
                    r.moves,
                    r.reason.as_deref().unwrap_or("not measured")
                );
            }
        }
    }
    let series: Vec<(&str, &Motion)> = rows
        .iter()
        .filter_map(|r| r.motion.as_ref().map(|m| (r.name.as_str(), m)))
        .collect();
    let duration = series
        .first()
        .and_then(|(_, m)| m.frames.last().map(|f| f.time))
        .unwrap_or(0.0);
    let plot = format!("motion-{}.svg", file_stem(set));
    let mut image = None;
    if !series.is_empty() {
        let duration = duration + series[0].1.frames.get(1).map_or(0.0, |f| f.time);
        match std::fs::write(out.join(&plot), svg_plot(set, &series, duration)) {
            Ok(()) => image = Some(plot),
            Err(e) => {
                let _ = writeln!(text, "\nThe plot could not be written: {e}.");
            }
        }
    }
    Panel {
        group: Group::InMotion,
        title: set.to_string(),
        text: Some(text),
        image,
        animations: rows
            .iter()
            .filter_map(|r| r.animation.clone().map(|a| (r.name.clone(), a)))
            .collect(),
    }
}
