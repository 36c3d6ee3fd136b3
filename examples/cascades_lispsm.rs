//! The pure crates in your own engine: shadow-map matrices for a directional light — one
//! focused map, LiSPSM, and cascades (alone and with LiSPSM) — and what each buys, measured
//! with the aliasing metric of Lloyd et al. (screen pixels per shadow-map texel, lower is
//! better) over a ground plane seen at a grazing angle. No GPU: the matrices are what your
//! renderer would upload.
//!
//! Exits non-zero unless LiSPSM and the cascades each lower the median aliasing factor of
//! the single focused map, as the lecture says they should here (the light from above and
//! behind the camera).
//!
//! ```sh
//! cargo run --release --example cascades_lispsm
//! ```

use glam::{Mat4, Vec3, Vec4};
use gnomon::shadowmath::aliasing::aliasing_over_plane;
use gnomon::shadowmath::{
    Aabb, Camera, Cascades, FocusOptions, Projection, SplitScheme, Warp, fit_cascades,
    fit_directional,
};
use std::process::ExitCode;

const SIZE: (u32, u32) = (512, 384);
const RESOLUTION: u32 = 1024;

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("cascades_lispsm: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<bool, String> {
    // A camera 1.7 m above a 200 m ground, looking a little down; the sun from above and
    // behind it.
    let camera = Camera::look_at(
        Vec3::new(0.0, 1.7, 0.0),
        Vec3::new(0.0, 0.0, -20.0),
        Vec3::Y,
        Projection::Perspective {
            fov_y_radians: 60f32.to_radians(),
            aspect: SIZE.0 as f32 / SIZE.1 as f32,
            near: 0.1,
            far: Some(100.0),
        },
    )
    .map_err(|e| e.to_string())?;
    let direction = Vec3::new(0.3, -1.0, 0.6).normalize();
    let scene = Aabb::new(Vec3::new(-100.0, 0.0, -100.0), Vec3::new(100.0, 2.0, 100.0));
    let range = (0.1, 100.0);
    let ground = Vec4::new(0.0, 1.0, 0.0, 0.0);
    let world_from_clip = camera.clip_from_world().inverse();
    let median = |map_for: &dyn Fn(Vec3) -> Option<Mat4>| {
        aliasing_over_plane(
            &world_from_clip,
            SIZE,
            4,
            ground,
            RESOLUTION,
            |p| p.x.abs() < 100.0 && p.z.abs() < 100.0,
            map_for,
        )
    };

    let focus = |warp| FocusOptions {
        resolution: RESOLUTION,
        warp,
        ..FocusOptions::default()
    };
    let single = |warp| {
        fit_directional(&camera, range, direction, &scene, focus(warp)).map_err(|e| e.to_string())
    };
    let cascades = |warp| -> Result<Cascades, String> {
        fit_cascades(
            &camera,
            range,
            4,
            &SplitScheme::Practical { lambda: 0.75 },
            direction,
            &scene,
            focus(warp),
        )
        .map_err(|e| e.to_string())
    };
    let view_depth = |p: Vec3| camera.forward.dot(p - camera.eye);

    let mut medians = Vec::new();
    println!(
        "aliasing factor over the ground, {}x{} screen, {RESOLUTION}² maps (median, 95th percentile):",
        SIZE.0, SIZE.1
    );
    for (name, warp) in [
        ("focused", Warp::None),
        (
            "LiSPSM",
            Warp::Lispsm {
                near_override: None,
            },
        ),
    ] {
        let map = single(warp)?;
        let m = map.light_clip_from_world;
        let stats = median(&|_| Some(m)).ok_or("no pixel measured")?;
        println!(
            "  {name:>20}: {:.3}, {:.3}  (diagnostics: {:?})",
            stats.p50, stats.p95, map.diagnostics
        );
        println!(
            "  {:>20}  light_clip_from_world = {:?}",
            "",
            m.to_cols_array()
        );
        medians.push(stats.p50);
    }
    for (name, warp) in [
        ("4 cascades", Warp::None),
        (
            "4 cascades + LiSPSM",
            Warp::Lispsm {
                near_override: None,
            },
        ),
    ] {
        let c = cascades(warp)?;
        let stats = median(&|p| {
            c.map_for_depth(view_depth(p))
                .map(|m| m.light_clip_from_world)
        })
        .ok_or("no pixel measured")?;
        println!(
            "  {name:>20}: {:.3}, {:.3}  (splits {:?})",
            stats.p50, stats.p95, c.splits
        );
        medians.push(stats.p50);
    }
    let ok = medians[1] < medians[0] && medians[2] < medians[0] && medians[3] < medians[0];
    if !ok {
        eprintln!("cascades_lispsm: a warp or the cascades did not lower the median");
    }
    Ok(ok)
}
