//! A scene file's `[animation]`: the TOML keys of camera, light and instance paths, read
//! into a [`gnomon_geometry::animation::Animation`] and checked against the scene.
//!
//! ```toml
//! [animation]
//! duration = 8.0
//! interpolation = "linear"          # or "step", for every track
//!
//! [animation.camera]                 # an orbit, or keyframes: eye = [[t, x, y, z], ...]
//! orbit = { target = [0, 0.8, 0], radius = 12, height = 3, degrees_per_second = 22.5 }
//!
//! [[animation.light]]                # the sun by elevation and azimuth, [t, degrees] ...
//! light = 0
//! elevation = [[0, 60], [8, 40]]
//! azimuth = [[0, 52], [8, 82]]
//!
//! [[animation.instance]]             # keyframes, or spin = { axis, degrees_per_second }
//! instance = 2
//! translation = [[0, -3, 0, 1], [8, 1, 0, 1]]
//! ```

use super::SceneError;
use glam::{EulerRot, Quat, Vec3};
use gnomon_geometry::animation::{
    Animation, CameraPath, InstancePath, Interpolation, Keyframe, LightPath, Track,
};
use gnomon_geometry::scene::Scene;
use serde::Deserialize;

/// Keyframes as the file writes them: `[time, value...]` rows.
type Rows = Vec<Vec<f32>>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct AnimationEntry {
    duration: f32,
    #[serde(default)]
    interpolation: InterpolationEntry,
    camera: Option<CameraEntry>,
    #[serde(default)]
    light: Vec<LightEntry>,
    #[serde(default)]
    instance: Vec<InstanceEntry>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
enum InterpolationEntry {
    Step,
    #[default]
    Linear,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraEntry {
    orbit: Option<OrbitEntry>,
    eye: Option<Rows>,
    target: Option<Rows>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OrbitEntry {
    target: [f32; 3],
    radius: f32,
    #[serde(default)]
    height: f32,
    #[serde(default)]
    start_degrees: f32,
    degrees_per_second: f32,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LightEntry {
    light: usize,
    elevation: Option<Rows>,
    azimuth: Option<Rows>,
    position: Option<Rows>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InstanceEntry {
    instance: usize,
    translation: Option<Rows>,
    rotate_degrees: Option<Rows>,
    scale: Option<Rows>,
    spin: Option<SpinEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpinEntry {
    axis: [f32; 3],
    degrees_per_second: f32,
}

/// A track of `rows` (`[time, value...]`, `width` values each), each row's values made a
/// keyframe by `make`.
fn track<T: Keyframe>(
    name: &str,
    rows: &Rows,
    width: &[usize],
    interpolation: Interpolation,
    make: impl Fn(&[f32]) -> T,
) -> Result<Track<T>, SceneError> {
    let mut keys = Vec::with_capacity(rows.len());
    for (k, row) in rows.iter().enumerate() {
        let Some((&time, values)) = row.split_first() else {
            return Err(SceneError::item(name, format!("keyframe {k} is empty")));
        };
        if !width.contains(&values.len()) {
            let widths: Vec<String> = width.iter().map(|w| (w + 1).to_string()).collect();
            return Err(SceneError::item(
                name,
                format!(
                    "keyframe {k} has {} numbers, not {} (a time, then the value)",
                    row.len(),
                    widths.join(" or ")
                ),
            ));
        }
        keys.push((time, make(values)));
    }
    Track::new(name, keys, interpolation).map_err(|e| SceneError::item("animation", e))
}

fn vec3(v: &[f32]) -> Vec3 {
    Vec3::new(v[0], v[1], v[2])
}

impl AnimationEntry {
    /// The animation, checked against `scene`.
    pub(super) fn read(&self, scene: &Scene) -> Result<Animation, SceneError> {
        let interpolation = match self.interpolation {
            InterpolationEntry::Step => Interpolation::Step,
            InterpolationEntry::Linear => Interpolation::Linear,
        };
        let points = |name: &str, rows: &Rows| track(name, rows, &[3], interpolation, vec3);
        let numbers = |name: &str, rows: &Rows| track(name, rows, &[1], interpolation, |v| v[0]);
        let camera = match &self.camera {
            None => None,
            Some(CameraEntry {
                orbit: Some(o),
                eye: None,
                target: None,
            }) => Some(CameraPath::Orbit {
                target: Vec3::from(o.target),
                radius: o.radius,
                height: o.height,
                start_degrees: o.start_degrees,
                degrees_per_second: o.degrees_per_second,
            }),
            Some(CameraEntry {
                orbit: None,
                eye: Some(eye),
                target: Some(target),
            }) => Some(CameraPath::Keys {
                eye: points("animation camera eye", eye)?,
                target: points("animation camera target", target)?,
            }),
            Some(_) => {
                return Err(SceneError::item(
                    "animation camera",
                    "give an `orbit`, or both `eye` and `target` keyframes",
                ));
            }
        };
        let mut lights = Vec::new();
        for (i, l) in self.light.iter().enumerate() {
            let what = format!("animation light {i} (light {})", l.light);
            let path = match (&l.elevation, &l.azimuth, &l.position) {
                (Some(e), Some(a), None) => LightPath::Sun {
                    elevation: numbers(&format!("{what} elevation"), e)?,
                    azimuth: numbers(&format!("{what} azimuth"), a)?,
                },
                (None, None, Some(p)) => {
                    LightPath::Position(points(&format!("{what} position"), p)?)
                }
                _ => {
                    return Err(SceneError::item(
                        what,
                        "give `elevation` and `azimuth` (a sun), or `position`",
                    ));
                }
            };
            lights.push((l.light, path));
        }
        let mut instances = Vec::new();
        for (i, e) in self.instance.iter().enumerate() {
            let what = format!("animation instance {i} (instance {})", e.instance);
            let keyed = e.translation.is_some() || e.rotate_degrees.is_some() || e.scale.is_some();
            let path = match (&e.spin, keyed) {
                (Some(s), false) => InstancePath::Spin {
                    axis: Vec3::from(s.axis),
                    degrees_per_second: s.degrees_per_second,
                },
                (None, true) => InstancePath::Keys {
                    translation: e
                        .translation
                        .as_ref()
                        .map(|r| points(&format!("{what} translation"), r))
                        .transpose()?,
                    rotation: e
                        .rotate_degrees
                        .as_ref()
                        .map(|r| {
                            track(
                                &format!("{what} rotate_degrees"),
                                r,
                                &[3],
                                interpolation,
                                |v| {
                                    let r = vec3(v) * (std::f32::consts::PI / 180.0);
                                    Quat::from_euler(EulerRot::XYZ, r.x, r.y, r.z)
                                },
                            )
                        })
                        .transpose()?,
                    scale: e
                        .scale
                        .as_ref()
                        .map(|r| {
                            track(&format!("{what} scale"), r, &[1, 3], interpolation, |v| {
                                if v.len() == 1 {
                                    Vec3::splat(v[0])
                                } else {
                                    vec3(v)
                                }
                            })
                        })
                        .transpose()?,
                },
                _ => {
                    return Err(SceneError::item(
                        what,
                        "give `spin`, or any of `translation`, `rotate_degrees` and `scale`",
                    ));
                }
            };
            instances.push((e.instance, path));
        }
        let animation = Animation {
            duration: self.duration,
            camera,
            lights,
            instances,
        };
        animation
            .validate(scene)
            .map_err(|e| SceneError::item("animation", e))?;
        Ok(animation)
    }
}
