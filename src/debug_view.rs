//! The debug views of `gnomon render` and the report: cascade indices and texel densities
//! as colours, and stencil volumes' overdraw as a heat map.

use crate::measure::RowError;
use gnomon_geometry::scene::Scene;
use gnomon_gpu::{GpuContext, StencilVolumeSettings, VisibilityOutput, VolumeStats};
use gnomon_shadowmath::Camera;

/// The debug views as RGB: cascade index as one colour per cascade (lighter in the blend
/// band), texels per pixel on a log scale (blue below one texel per pixel, through white
/// at one, to red at 8 or more). Background pixels (value 0) are black.
#[must_use]
pub fn debug_colours(output: VisibilityOutput, values: &[f32]) -> Vec<u8> {
    const CASCADE: [[u8; 3]; 4] = [[230, 80, 60], [70, 170, 80], [60, 110, 220], [230, 200, 60]];
    let mut rgb = Vec::with_capacity(values.len() * 3);
    for &v in values {
        let c = match output {
            VisibilityOutput::Visibility => {
                let g = (v.clamp(0.0, 1.0) * 255.0) as u8;
                [g, g, g]
            }
            VisibilityOutput::CascadeIndex if v < 1.0 => [0, 0, 0],
            VisibilityOutput::CascadeIndex => {
                let i = (v.floor() as usize - 1).min(CASCADE.len() - 1);
                let blend = (v - v.floor()) * 2.0;
                CASCADE[i].map(|x| (f32::from(x) + (255.0 - f32::from(x)) * 0.5 * blend) as u8)
            }
            VisibilityOutput::TexelsPerPixel => {
                if v <= 0.0 {
                    [0, 0, 0]
                } else {
                    // log2 in [-3, 3] → blue, white, red.
                    let t = (v.log2() / 3.0).clamp(-1.0, 1.0);
                    let s = |x: f32| (255.0 * x.clamp(0.0, 1.0)) as u8;
                    if t < 0.0 {
                        [s(1.0 + t), s(1.0 + t), 255]
                    } else {
                        [255, s(1.0 - t), s(1.0 - t)]
                    }
                }
            }
        };
        rgb.extend_from_slice(&c);
    }
    rgb
}

/// The stencil volumes' overdraw as a picture: the volume fragments per pixel, counted on
/// the GPU, as a heat map (black 0, through red and yellow, to white at the frame's largest
/// count), with its numbers.
#[derive(Debug, Clone)]
pub struct Overdraw {
    /// RGB, 3 bytes a pixel.
    pub rgb: Vec<u8>,
    /// Volume fragments in all.
    pub fragments: f64,
    /// Pixels with at least one fragment.
    pub touched: usize,
    /// The largest count of one pixel.
    pub max: f32,
    /// Pixels in the frame.
    pub pixels: usize,
    /// What was drawn.
    pub stats: VolumeStats,
}

impl Overdraw {
    /// One line of the counts.
    #[must_use]
    pub fn summary(&self) -> String {
        format!(
            "{:.0} volume fragments ({:.2} per pixel of the frame), {} pixels touched ({:.2} \
             each), at most {:.0}; {} casters ({} culled, {} z-fail), {} volume triangles",
            self.fragments,
            self.fragments / self.pixels.max(1) as f64,
            self.touched,
            self.fragments / self.touched.max(1) as f64,
            self.max,
            self.stats.casters,
            self.stats.culled,
            self.stats.z_fail,
            self.stats.triangles
        )
    }
}

/// Renders the stencil volumes' overdraw ([`gnomon_gpu::render_stencil_overdraw`]) and
/// colours it.
///
/// # Errors
/// GPU errors, and capabilities the adapter lacks.
pub fn overdraw(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    settings: &StencilVolumeSettings,
) -> Result<Overdraw, RowError> {
    let (count, stats) = gnomon_gpu::render_stencil_overdraw(gpu, scene, camera, size, settings)?;
    let fragments: f64 = count.iter().map(|&c| f64::from(c)).sum();
    let max = count.iter().copied().fold(0.0f32, f32::max);
    let touched = count.iter().filter(|&&c| c > 0.0).count();
    let zeros = vec![0.0; count.len()];
    let mask = vec![true; count.len()];
    let rgb = crate::image_io::heat_map(&count, &zeros, &mask, max.max(1.0));
    Ok(Overdraw {
        rgb,
        fragments,
        touched,
        max,
        pixels: count.len(),
        stats,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn debug_colours_separate_cascades_and_densities() {
        let rgb = debug_colours(
            VisibilityOutput::CascadeIndex,
            &[1.0, 2.0, 3.0, 4.0, 1.5, 0.0],
        );
        let px: Vec<&[u8]> = rgb.chunks(3).collect();
        for i in 0..4 {
            for j in 0..i {
                assert_ne!(px[i], px[j]);
            }
        }
        // A blend band lightens its cascade's colour; the background is black.
        assert!(px[4].iter().zip(px[0]).all(|(b, a)| b > a));
        assert_eq!(px[5], &[0, 0, 0]);
        let t = debug_colours(VisibilityOutput::TexelsPerPixel, &[0.0, 0.125, 1.0, 8.0]);
        assert_eq!(&t[0..3], &[0, 0, 0]);
        assert_eq!(&t[3..6], &[0, 0, 255]);
        assert_eq!(&t[6..9], &[255, 255, 255]);
        assert_eq!(&t[9..12], &[255, 0, 0]);
    }
}
