//! `gnomon reference` and the default run's ground truth: render reference images of the
//! built-in scene and write them as PNG and raw files.

use crate::image_io::{RawImage, grey, write_png, write_raw};
use crate::scene::builtin::MainLight;
use gnomon_geometry::bvh::SceneBvh;
use gnomon_geometry::reference::{Quantity, ReferenceImage, ReferenceOptions, render};
use std::path::Path;
use std::time::Instant;

/// What one render measured.
#[derive(Debug, Clone)]
pub struct RenderReport {
    /// The quantity's name.
    pub name: &'static str,
    /// Wall time of the render, seconds.
    pub seconds: f64,
    /// Rays cast (primary plus shadow or AO rays, estimated from the sample counts).
    pub rays: u64,
    /// Mean standard error over receiver pixels.
    pub mean_std_error: f32,
    /// Receiver pixels.
    pub receivers: usize,
    /// The image.
    pub image: ReferenceImage,
}

/// `gnomon reference --quantity`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum QuantityArg {
    /// Hard visibility of the built-in scene's sun.
    Hard,
    /// Hard visibility of its point light.
    HardPoint,
    /// Hard visibility of its spot light.
    HardSpot,
    /// Soft visibility of its area light.
    Soft,
    /// Ambient occlusion within `--ao-distance`.
    Ao,
    /// The default sky's light within `--ao-distance`.
    Sky,
    /// The sky's light with one bounce of the sun.
    SkyBounce,
}

impl QuantityArg {
    /// Its name, the quantity it renders (the sky quantities use the default
    /// [`gnomon_shadowmath::Sky`] and `ao_distance`) and the built-in scene's light for it.
    #[must_use]
    pub fn quantity(self, ao_distance: f32) -> (&'static str, Quantity, MainLight) {
        let sky = gnomon_shadowmath::Sky::default();
        match self {
            Self::Hard => ("hard", Quantity::Hard, MainLight::Sun),
            Self::HardPoint => ("hard-point", Quantity::Hard, MainLight::Point),
            Self::HardSpot => ("hard-spot", Quantity::Hard, MainLight::Spot),
            Self::Soft => ("soft", Quantity::Soft, MainLight::Area),
            Self::Ao => (
                "ao",
                Quantity::Ao {
                    max_distance: ao_distance,
                },
                MainLight::Sun,
            ),
            Self::Sky => (
                "sky",
                Quantity::Sky {
                    max_distance: ao_distance,
                    sky,
                },
                MainLight::Sun,
            ),
            Self::SkyBounce => (
                "sky-bounce",
                Quantity::SkyBounce {
                    max_distance: ao_distance,
                    sky,
                },
                MainLight::Sun,
            ),
        }
    }
}

/// Renders one quantity of `scene` through view `view`, and writes
/// `DIR/NAME.png` and `DIR/NAME.raw` when `out` is given.
///
/// # Errors
/// A message for an unknown view, a render error or an I/O error.
#[allow(clippy::too_many_arguments)]
pub fn run(
    name: &'static str,
    quantity: Quantity,
    scene: &gnomon_geometry::scene::Scene,
    view: Option<&str>,
    size: (u32, u32),
    spp: u32,
    out: Option<&Path>,
    progress: bool,
) -> Result<RenderReport, String> {
    let Some(v) = scene.view(view) else {
        let names: Vec<&str> = scene.views.iter().map(|v| v.name.as_str()).collect();
        return Err(format!(
            "no view {:?}; the views are {}",
            view.unwrap_or(""),
            names.join(", ")
        ));
    };
    let mut camera = v.camera;
    if let gnomon_shadowmath::Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = size.0 as f32 / size.1 as f32;
    }
    let bvh = SceneBvh::new(scene).map_err(|e| e.to_string())?;
    let bar = if progress {
        indicatif::ProgressBar::new(u64::from(size.1))
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_message(name);
    let started = Instant::now();
    let options = ReferenceOptions {
        width: size.0,
        height: size.1,
        spp,
        quantity,
        seed: 1,
    };
    let image = render(scene, &bvh, &camera, options, &|rows| {
        bar.inc(u64::from(rows))
    })
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();
    let hits = image.depth.iter().filter(|d| d.is_finite()).count() as u64;
    let per_hit = match quantity {
        Quantity::Hard => 1,
        // Samples are stratified on a square grid: spp rounds up to the next square.
        Quantity::Soft | Quantity::Ao { .. } | Quantity::Sky { .. } => {
            let side = f64::from(spp.max(1)).sqrt().ceil() as u64;
            side * side
        }
        // At most one shadow ray more per blocked sky ray.
        Quantity::SkyBounce { .. } => {
            let side = f64::from(spp.max(1)).sqrt().ceil() as u64;
            2 * side * side
        }
    };
    let rays = u64::from(size.0) * u64::from(size.1) + hits * per_hit;
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let raw = RawImage {
            width: size.0,
            height: size.1,
            value: image.value.clone(),
            mask: image.receiver.clone(),
        };
        write_raw(&dir.join(format!("{name}.raw")), &raw)?;
        let shown: Vec<f32> = match quantity {
            // AO is shown as visibility (white = open), like the lecture's pictures.
            Quantity::Ao { .. } => image.value.iter().map(|a| 1.0 - a).collect(),
            _ => image.value.clone(),
        };
        write_png(
            &dir.join(format!("{name}.png")),
            size.0,
            size.1,
            1,
            &grey(
                &shown,
                Some(
                    &image
                        .depth
                        .iter()
                        .map(|d| d.is_finite())
                        .collect::<Vec<_>>(),
                ),
            ),
        )?;
    }
    Ok(RenderReport {
        name,
        seconds,
        rays,
        mean_std_error: image.mean_std_error(),
        receivers: image.receiver.iter().filter(|r| **r).count(),
        image,
    })
}
