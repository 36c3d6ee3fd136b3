//! The main job as a report: every technique of the built-in scene (or a scene file),
//! measured against the CPU reference and timed, written as `index.html` (one
//! self-contained page, the images beside it), `report.json` and `report.md`, with a
//! one-line-per-technique terminal summary.
//!
//! The row table ([`rows()`], in [`mod@rows`]) is data: each [`RowSpec`] names its
//! group, its lecture caption, its light and view, and a [`Method`]; [`measure::run`]
//! measures every row the same way. A technique joins the report by adding its rows there.

pub mod charts;
pub mod markup;
pub mod measure;
pub mod model;
pub mod motion;
pub mod page;
pub mod rows;
pub mod text;

pub use crate::measure::Method;
pub use rows::{AO_RADIUS, RowSpec, ao_rows, default_rows, rows, soft_rows, volume_rows};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The lecture's sections, in its order: the page groups its rows under them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Group {
    /// No shadows at all: the error and cost floor.
    Baseline,
    /// Flat shadows and projected textures.
    FlatAndProjected,
    /// Shadow maps and their bias.
    ShadowMaps,
    /// Focusing, warping and cascades.
    AliasingFixes,
    /// Stencil shadow volumes.
    Volumes,
    /// Soft shadows.
    SoftShadows,
    /// Ambient occlusion and deferred shading.
    AmbientOcclusion,
    /// Techniques prepared once and driven through the animation.
    InMotion,
}

impl Group {
    /// Every group, in the page's order.
    pub const ALL: [Self; 8] = [
        Self::Baseline,
        Self::FlatAndProjected,
        Self::ShadowMaps,
        Self::AliasingFixes,
        Self::Volumes,
        Self::SoftShadows,
        Self::AmbientOcclusion,
        Self::InMotion,
    ];

    /// The heading.
    #[must_use]
    pub fn title(self) -> &'static str {
        match self {
            Self::Baseline => "Baseline",
            Self::FlatAndProjected => "Flat shadows and projected textures",
            Self::ShadowMaps => "Shadow maps and bias",
            Self::AliasingFixes => "Aliasing: focusing, warping, cascades",
            Self::Volumes => "Shadow volumes",
            Self::SoftShadows => "Soft shadows",
            Self::AmbientOcclusion => "Ambient occlusion and deferred shading",
            Self::InMotion => "In motion",
        }
    }

    /// What the lecture says of the group, in a sentence.
    #[must_use]
    pub fn summary(self) -> &'static str {
        match self {
            Self::Baseline => {
                "Everything lit: the error of ignoring shadows, and the frame cost every other row is divided by."
            }
            Self::FlatAndProjected => {
                "Draw the casters again, squashed onto the ground, or as a texture seen from the light: fast and simple, but no self-shadowing and no shadows on curved or other objects."
            }
            Self::ShadowMaps => {
                "Render depth from the light, compare at every pixel: any geometry, cost independent of the scene, but a stored depth per texel shadows its own surface unless biased, and too much bias detaches shadows from contacts."
            }
            Self::AliasingFixes => {
                "More texels do not fix a grazing ground: focus the map on what is visible, warp it (LiSPSM) so near texels are small, cascade several maps along the view, partition it by the view's faces, or fit the cascades to the depths the frame sees (SDSM)."
            }
            Self::Volumes => {
                "Extrude the silhouette away from the light and count entries and exits in the stencil buffer: pixel-exact shadows, at the price of silhouettes, closed meshes and fill rate."
            }
            Self::SoftShadows => {
                "An area light gives penumbrae whose width grows with the distance from caster to receiver. Sampling the light is right and slow; filtering one map is fast and right only where its assumptions hold. Measured against the area light's ray-traced visibility: mean and 99th-percentile absolute error, and the share of pixels at least 0.1 too light."
            }
            Self::InMotion => {
                "Real-time shadows are frames in sequence. Each technique is prepared once and updated every frame of the built-in animation (the camera orbits, the sun sinks and turns, a sphere rolls), and every frame is measured against its own ray-traced reference. Flicker is what a still frame cannot show: of the surface points two successive frames both see, the share whose lit or shadowed state changes while the reference's does not (for soft and AO values, the mean change beyond the reference's). Each animation shows the technique, the reference and the error side by side."
            }
            Self::AmbientOcclusion => {
                "The fraction of the hemisphere a point sees unoccluded: the shadow of the sky. Pictures show the sky's visibility, 1 − AO, against the ray-traced AO within the same radius (1 m); SSDO's and its baseline's show the sky's light with the sun's bounce, against the ray-traced one; the frames are deferred, with a shadow map for the sun and the AO on the ambient term. Deferred shading writes a G-buffer once and shades each pixel once."
            }
        }
    }

    /// The lecture's techniques of this group that gnomon does not render on the GPU yet;
    /// empty where every one has rows.
    #[must_use]
    pub fn not_yet(self) -> &'static [&'static str] {
        match self {
            Self::SoftShadows => &["moment shadow maps"],
            Self::AmbientOcclusion => &[],
            Self::Volumes => &[],
            _ => &[],
        }
    }
}

/// Writes `index.html`, `report.json`, `report.md` and the error-against-cost charts
/// (`chart-*.svg`) into `out`, and returns the page's path.
///
/// # Errors
/// I/O errors, naming the file.
pub fn write(report: &measure::Report, out: &Path) -> Result<PathBuf, String> {
    let put = |name: &str, text: &str| {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok::<PathBuf, String>(path)
    };
    for q in charts::Quantity::ALL {
        let points = charts::points(report, q);
        if !points.is_empty() {
            put(q.file(), &charts::svg(q, &points))?;
        }
    }
    put("report.json", &text::json(report)?)?;
    put("report.md", &text::markdown(report))?;
    put("index.html", &page::html(report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_are_in_the_lecture_order_and_name_what_is_missing() {
        assert_eq!(Group::ALL[0], Group::Baseline);
        assert_eq!(*Group::ALL.last().unwrap(), Group::InMotion);
        assert!(Group::SoftShadows.not_yet().contains(&"moment shadow maps"));
        for built in ["PCSS", "penumbra wedges", "smoothies"] {
            assert!(
                !Group::SoftShadows
                    .not_yet()
                    .iter()
                    .any(|t| t.contains(built)),
                "{built}"
            );
        }
        assert!(Group::ShadowMaps.not_yet().is_empty());
        for g in Group::ALL {
            assert!(!g.title().is_empty() && !g.summary().is_empty());
        }
    }
}
