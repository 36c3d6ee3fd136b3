//! `gnomon aliasing`: the aliasing table of the lecture's "Aliasing issues: solutions".
//!
//! Scene: a 200 m ground plane, a camera 1.8 m above one edge looking at the horizon across
//! it (near 0.1, far 200), and a directional light at 30° elevation, (a) from behind the
//! camera and (b) facing it (the "duelling frusta" case). For each way of fitting the map
//! (uniform, focused, PSM, LiSPSM, TSM, 4 cascades, 4 cascades + LiSPSM, face partitions
//! with and without LiSPSM, SDSM cascades from the seen samples) it measures the
//! aliasing factor of Lloyd et al. (screen pixels per shadow-map texel, worst direction)
//! over the ground pixels and reports percentiles.

use glam::Vec3;
use gnomon_shadowmath::aliasing::{AliasingStats, aliasing_over_plane, pixel_on_plane};
use gnomon_shadowmath::partition::fit_face_partition;
use gnomon_shadowmath::sdsm;
use gnomon_shadowmath::{
    Aabb, Camera, Fit, FocusOptions, Projection, SplitScheme, Warp, fit_cascades, fit_directional,
};
use std::fmt::Write;

/// One row: a technique and what it measured.
#[derive(Debug, Clone)]
pub struct Row {
    /// The technique.
    pub name: &'static str,
    /// Percentiles over the ground pixels; `None` when nothing could be measured.
    pub stats: Option<AliasingStats>,
    /// Warp diagnostics worth reporting (fallbacks).
    pub note: String,
}

/// The table's parameters.
#[derive(Debug, Clone, Copy)]
pub struct Setup {
    /// Shadow map resolution (square). Default 2048.
    pub resolution: u32,
    /// Screen size in pixels. Default 512×384.
    pub size: (u32, u32),
    /// Sample every `step` pixels. Default 2.
    pub step: u32,
}

impl Default for Setup {
    fn default() -> Self {
        Self {
            resolution: 2048,
            size: (512, 384),
            step: 2,
        }
    }
}

/// The scene's camera.
///
/// # Panics
/// Never: the parameters are constants that [`Camera::look_at`] accepts.
#[must_use]
pub fn camera(size: (u32, u32)) -> Camera {
    Camera::look_at(
        Vec3::new(0.0, 1.8, 100.0),
        Vec3::new(0.0, 1.8, -100.0),
        Vec3::Y,
        Projection::Perspective {
            fov_y_radians: 60f32.to_radians(),
            aspect: size.0 as f32 / size.1 as f32,
            near: 0.1,
            far: Some(200.0),
        },
    )
    .expect("constant camera is valid")
}

/// The scene's bounds: the ground and casters up to 4 m tall.
#[must_use]
pub fn scene() -> Aabb {
    Aabb::new(Vec3::new(-100.0, 0.0, -100.0), Vec3::new(100.0, 4.0, 100.0))
}

/// The two lights: from behind the camera, and facing it, both at 30° elevation.
#[must_use]
pub fn lights() -> [(&'static str, Vec3); 2] {
    let (s, c) = 30f32.to_radians().sin_cos();
    [
        ("light behind the camera", Vec3::new(0.0, -s, -c)),
        (
            "light facing the camera (duelling frusta)",
            Vec3::new(0.0, -s, c),
        ),
    ]
}

/// Measures every row for one light direction.
#[must_use]
pub fn rows(setup: Setup, direction: Vec3) -> Vec<Row> {
    let cam = camera(setup.size);
    let world_from_clip = cam.clip_from_world().inverse();
    let plane = Vec3::Y.extend(0.0);
    let scene = scene();
    // Receivers: the 200 m ground square, up to the far plane.
    let (eye, forward) = (cam.eye, cam.forward);
    let receiver =
        |p: Vec3| p.x.abs() <= 100.0 && p.z.abs() <= 100.0 && (p - eye).dot(forward) <= 200.0;
    let measure = |map_for: &dyn Fn(Vec3) -> Option<glam::Mat4>| {
        aliasing_over_plane(
            &world_from_clip,
            setup.size,
            setup.step,
            plane,
            setup.resolution,
            receiver,
            map_for,
        )
    };
    let single = |name: &'static str, fit: Fit, warp: Warp| {
        let options = FocusOptions {
            fit,
            warp,
            resolution: setup.resolution,
        };
        match fit_directional(&cam, (0.1, 200.0), direction, &scene, options) {
            Ok(map) => {
                let m = map.light_clip_from_world;
                Row {
                    name,
                    stats: measure(&|_| Some(m)),
                    note: map.diagnostics.degenerated.unwrap_or("").to_string(),
                }
            }
            Err(e) => Row {
                name,
                stats: None,
                note: e.to_string(),
            },
        }
    };
    let cascaded = |name: &'static str, warp: Warp| {
        let options = FocusOptions {
            fit: Fit::Tight,
            warp,
            resolution: setup.resolution,
        };
        let scheme = SplitScheme::Practical { lambda: 0.75 };
        match fit_cascades(&cam, (0.1, 200.0), 4, &scheme, direction, &scene, options) {
            Ok(c) => {
                let notes: Vec<String> = c
                    .maps
                    .iter()
                    .enumerate()
                    .filter_map(|(i, m)| {
                        m.as_ref()
                            .and_then(|m| m.diagnostics.degenerated)
                            .map(|d| format!("cascade {i}: {d}"))
                    })
                    .collect();
                Row {
                    name,
                    stats: measure(&|p| {
                        c.map_for_depth((p - eye).dot(forward))
                            .map(|m| m.light_clip_from_world)
                    }),
                    note: notes.join("; "),
                }
            }
            Err(e) => Row {
                name,
                stats: None,
                note: e.to_string(),
            },
        }
    };
    // `equal_texels`: each part's resolution scaled so that the parts together have the
    // texels of 4 maps (the cascades' budget).
    let faces = |name: &'static str, warp: Warp, equal_texels: bool| {
        let options = FocusOptions {
            fit: Fit::Tight,
            warp,
            resolution: setup.resolution,
        };
        match fit_face_partition(&cam, (0.1, 200.0), direction, &scene, options) {
            Ok(parts) => {
                let n = parts.parts.len();
                let resolution = if equal_texels {
                    (f64::from(setup.resolution) * (4.0 / n as f64).sqrt()).floor() as u32
                } else {
                    setup.resolution
                };
                let texels = n as f64 * f64::from(resolution).powi(2) / 1e6;
                let mut notes = vec![format!("{n} parts of {resolution}², {texels:.1} M texels")];
                notes.extend(parts.parts.iter().enumerate().filter_map(|(i, part)| {
                    part.map
                        .diagnostics
                        .degenerated
                        .map(|d| format!("part {i}: {d}"))
                }));
                if let Some(why) = parts.single {
                    notes.push(why.to_string());
                }
                let stats = aliasing_over_plane(
                    &world_from_clip,
                    setup.size,
                    setup.step,
                    plane,
                    resolution,
                    receiver,
                    |p| parts.map_for(p).map(|m| m.light_clip_from_world),
                );
                Row {
                    name,
                    stats,
                    note: notes.join("; "),
                }
            }
            Err(e) => Row {
                name,
                stats: None,
                note: e.to_string(),
            },
        }
    };
    // SDSM: every pixel's receiver point is a depth-buffer sample, as the GPU reduces them.
    let sdsm_row = |name: &'static str| {
        let mut samples = Vec::new();
        for y in 0..setup.size.1 {
            for x in 0..setup.size.0 {
                let centre = (f64::from(x) + 0.5, f64::from(y) + 0.5);
                if let Some(p) = pixel_on_plane(&world_from_clip, setup.size, centre, plane)
                    && receiver(p)
                {
                    samples.push(p);
                }
            }
        }
        match sdsm::fit_to_samples(
            &cam,
            0.1,
            &samples,
            4,
            &SplitScheme::Logarithmic,
            direction,
            &scene,
        ) {
            Ok(c) => Row {
                name,
                stats: measure(&|p| {
                    sdsm::cascade_for_depth(&c.splits, (p - eye).dot(forward))
                        .and_then(|i| c.maps[i].as_ref())
                        .map(|m| m.light_clip_from_world)
                }),
                note: format!(
                    "splits {}",
                    c.splits
                        .iter()
                        .map(|s| format!("{s:.1}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            },
            Err(e) => Row {
                name,
                stats: None,
                note: e.to_string(),
            },
        }
    };
    vec![
        single("uniform, unfocused", Fit::Scene, Warp::None),
        single("focused", Fit::Tight, Warp::None),
        single("focused, stable", Fit::Stable, Warp::None),
        single("PSM", Fit::Tight, Warp::Psm),
        single(
            "LiSPSM",
            Fit::Tight,
            Warp::Lispsm {
                near_override: None,
            },
        ),
        single("TSM", Fit::Tight, Warp::Tsm { focus: 0.5 }),
        cascaded("4 cascades (λ = 0.75)", Warp::None),
        cascaded(
            "4 cascades + LiSPSM",
            Warp::Lispsm {
                near_override: None,
            },
        ),
        faces("face partition", Warp::None, false),
        faces(
            "face partition + LiSPSM",
            Warp::Lispsm {
                near_override: None,
            },
            false,
        ),
        faces(
            "face partition + LiSPSM, 4 maps' texels",
            Warp::Lispsm {
                near_override: None,
            },
            true,
        ),
        sdsm_row("SDSM, 4 cascades"),
    ]
}

/// The whole table as Markdown, both lights.
#[must_use]
pub fn markdown(setup: Setup) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Map {r}×{r}, screen {w}×{h}, every {s} px; aliasing = screen pixels per texel (worst \
         direction), over ground pixels.",
        r = setup.resolution,
        w = setup.size.0,
        h = setup.size.1,
        s = setup.step
    );
    for (label, dir) in lights() {
        let _ = writeln!(out, "\n{label}:\n");
        let _ = writeln!(
            out,
            "| technique | p50 | p95 | max | pixels | outside map | note |"
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|---|");
        for row in rows(setup, dir) {
            match row.stats {
                Some(s) => {
                    let _ = writeln!(
                        out,
                        "| {} | {:.3} | {:.3} | {:.2} | {} | {} | {} |",
                        row.name, s.p50, s.p95, s.max, s.samples, s.not_covered, row.note
                    );
                }
                None => {
                    let _ = writeln!(out, "| {} | – | – | – | 0 | – | {} |", row.name, row.note);
                }
            }
        }
    }
    out
}
