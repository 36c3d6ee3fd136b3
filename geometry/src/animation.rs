//! Scenes in motion: keyframed tracks, camera paths, light paths and instance animation,
//! evaluated at a time into the scene's pose and camera.
//!
//! An [`Animation`] is data beside a [`Scene`]: it never changes the scene's layout (its
//! meshes, instance count and light kinds), only where the instances, the lights and the
//! default view's camera stand at each time, so that a renderer prepared for the layout
//! draws every frame without preparing again. [`Animation::pose`] writes the pose of time
//! `t` into a scene of the same layout; [`Animation::camera`] gives the camera.

use crate::scene::{Scene, SceneLight};
use glam::{Affine3A, Quat, Vec3};
use gnomon_shadowmath::{Camera, Light};
use std::fmt;

mod nodes;
pub use nodes::{NodeChain, NodeLink};

/// Why an animation cannot be played.
#[derive(Debug, Clone, PartialEq)]
pub enum AnimationError {
    /// A track has no keyframe.
    NoKeys {
        /// The track, as the animation names it: `instance 2 translation`.
        track: String,
    },
    /// A keyframe time is not finite, or not after the one before it.
    Unsorted {
        /// The track.
        track: String,
        /// The keyframe's index.
        key: usize,
        /// Its time, seconds.
        time: f32,
    },
    /// A keyframe value is not finite (NaN or infinite).
    NonFinite {
        /// The track.
        track: String,
        /// The keyframe's index.
        key: usize,
    },
    /// The duration is not a positive, finite number of seconds.
    Duration(f32),
    /// A parameter of a path is out of its range.
    Parameter {
        /// The path.
        path: String,
        /// What is wrong.
        problem: String,
    },
    /// An animation names an instance or light the scene does not have.
    Missing {
        /// What it names: `instance 7`, `light 2`.
        what: String,
        /// How many of them the scene has.
        count: usize,
    },
    /// A light path does not suit the light it animates (a sun path on a point light).
    WrongLight {
        /// The light's index.
        light: usize,
        /// What the path needs.
        needs: &'static str,
    },
}

impl fmt::Display for AnimationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoKeys { track } => write!(f, "{track}: no keyframes"),
            Self::Unsorted { track, key, time } => write!(
                f,
                "{track}: keyframe {key} at {time} s is not after the keyframe before it \
                 (times must be finite and strictly increasing)"
            ),
            Self::NonFinite { track, key } => {
                write!(f, "{track}: keyframe {key} has a value that is not finite")
            }
            Self::Duration(d) => write!(f, "the duration {d} s is not positive and finite"),
            Self::Parameter { path, problem } => write!(f, "{path}: {problem}"),
            Self::Missing { what, count } => {
                write!(f, "the animation names {what}, and the scene has {count}")
            }
            Self::WrongLight { light, needs } => write!(f, "light {light}: its path {needs}"),
        }
    }
}

impl std::error::Error for AnimationError {}

/// How a track's value runs between two keyframes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// The earlier keyframe's value until the next keyframe.
    Step,
    /// Linear (spherical for rotations).
    #[default]
    Linear,
    /// A cubic Hermite spline through the keyframes with an in and an out tangent at each
    /// (glTF's `CUBICSPLINE`; tangents are per second); rotations normalised after.
    CubicSpline,
}

/// A value that a track interpolates.
pub trait Keyframe: Copy {
    /// The value a fraction `s` in [0, 1] of the way from `self` to `other`.
    fn blend(self, other: Self, s: f32) -> Self;
    /// Whether it is a valid keyframe value: every component finite (and a rotation
    /// non-zero).
    fn finite(self) -> bool;
    /// Whether every component is finite (a tangent's test).
    fn components_finite(self) -> bool;
    /// `self * a + other * b`, component by component (a spline's weighted sum).
    fn weighted(self, a: f32, other: Self, b: f32) -> Self;
    /// The value made valid after a spline's sum (a rotation normalised); itself otherwise.
    fn tidy(self) -> Self {
        self
    }
}

impl Keyframe for f32 {
    fn components_finite(self) -> bool {
        self.is_finite()
    }
    fn blend(self, other: Self, s: f32) -> Self {
        self + (other - self) * s
    }
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn weighted(self, a: f32, other: Self, b: f32) -> Self {
        self * a + other * b
    }
}

impl Keyframe for Vec3 {
    fn components_finite(self) -> bool {
        self.is_finite()
    }
    fn blend(self, other: Self, s: f32) -> Self {
        self.lerp(other, s)
    }
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn weighted(self, a: f32, other: Self, b: f32) -> Self {
        self * a + other * b
    }
}

impl Keyframe for Quat {
    fn components_finite(self) -> bool {
        self.is_finite()
    }
    fn blend(self, other: Self, s: f32) -> Self {
        self.slerp(other, s)
    }
    fn finite(self) -> bool {
        self.is_finite() && self.length_squared() > 0.0
    }
    fn weighted(self, a: f32, other: Self, b: f32) -> Self {
        self * a + other * b
    }
    fn tidy(self) -> Self {
        // A spline can pass through zero only for keys that cancel; keep the identity there.
        if self.length_squared() > 1e-12 {
            self.normalize()
        } else {
            Quat::IDENTITY
        }
    }
}

/// Keyframes of one value over time: before the first keyframe the value is the first's,
/// after the last the last's.
#[derive(Debug, Clone, PartialEq)]
pub struct Track<T> {
    keys: Vec<(f32, T)>,
    interpolation: Interpolation,
    /// Each keyframe's (in, out) tangent, per second: for [`Interpolation::CubicSpline`]
    /// only, empty otherwise.
    tangents: Vec<(T, T)>,
}

impl<T: Keyframe> Track<T> {
    /// A track of `keys` (time in seconds, value), interpolated by `interpolation`.
    /// `name` names the track in errors.
    ///
    /// # Errors
    /// No keyframe, times that are not finite and strictly increasing, or a value that is
    /// not finite; [`Interpolation::CubicSpline`], which needs tangents
    /// ([`Track::cubic_spline`]).
    pub fn new(
        name: &str,
        keys: Vec<(f32, T)>,
        interpolation: Interpolation,
    ) -> Result<Self, AnimationError> {
        if interpolation == Interpolation::CubicSpline {
            return Err(AnimationError::Parameter {
                path: name.into(),
                problem: "a cubic spline needs a tangent pair at each keyframe".into(),
            });
        }
        Self::checked(name, keys, interpolation, Vec::new())
    }

    /// A cubic Hermite spline through `keys`, with each keyframe's (in, out) tangent in
    /// `tangents` (units per second, as glTF's `CUBICSPLINE` stores them).
    ///
    /// # Errors
    /// As [`Track::new`], a tangent count other than the keyframe count, or a tangent that
    /// is not finite.
    pub fn cubic_spline(
        name: &str,
        keys: Vec<(f32, T)>,
        tangents: Vec<(T, T)>,
    ) -> Result<Self, AnimationError> {
        if tangents.len() != keys.len() {
            return Err(AnimationError::Parameter {
                path: name.into(),
                problem: format!(
                    "{} tangent pairs for {} keyframes",
                    tangents.len(),
                    keys.len()
                ),
            });
        }
        // A zero quaternion is a fine tangent: finiteness only.
        if let Some(key) = tangents
            .iter()
            .position(|&(a, b)| !(a.components_finite() && b.components_finite()))
        {
            return Err(AnimationError::NonFinite {
                track: format!("{name} tangent"),
                key,
            });
        }
        Self::checked(name, keys, Interpolation::CubicSpline, tangents)
    }

    fn checked(
        name: &str,
        keys: Vec<(f32, T)>,
        interpolation: Interpolation,
        tangents: Vec<(T, T)>,
    ) -> Result<Self, AnimationError> {
        if keys.is_empty() {
            return Err(AnimationError::NoKeys { track: name.into() });
        }
        let mut last = f32::NEG_INFINITY;
        for (key, &(time, value)) in keys.iter().enumerate() {
            if !(time.is_finite() && time > last) {
                return Err(AnimationError::Unsorted {
                    track: name.into(),
                    key,
                    time,
                });
            }
            if !value.finite() {
                return Err(AnimationError::NonFinite {
                    track: name.into(),
                    key,
                });
            }
            last = time;
        }
        Ok(Self {
            keys,
            interpolation,
            tangents,
        })
    }

    /// A track that holds `value` at every time.
    ///
    /// # Errors
    /// A value that is not finite.
    pub fn constant(name: &str, value: T) -> Result<Self, AnimationError> {
        Self::new(name, vec![(0.0, value)], Interpolation::Step)
    }

    /// The keyframes.
    #[must_use]
    pub fn keys(&self) -> &[(f32, T)] {
        &self.keys
    }

    /// The value at `time` seconds.
    #[must_use]
    pub fn sample(&self, time: f32) -> T {
        let keys = &self.keys;
        let after = keys.partition_point(|(t, _)| *t <= time);
        if after == 0 {
            return keys[0].1;
        }
        if after == keys.len() {
            return keys[keys.len() - 1].1;
        }
        let (t0, v0) = keys[after - 1];
        let (t1, v1) = keys[after];
        let s = ((time - t0) / (t1 - t0)).clamp(0.0, 1.0);
        match self.interpolation {
            Interpolation::Step => v0,
            Interpolation::Linear => v0.blend(v1, s),
            Interpolation::CubicSpline => {
                // glTF's Hermite form: the out tangent of the key before, the in tangent of
                // the key after, each scaled by the interval.
                let dt = t1 - t0;
                let (b0, a1) = (self.tangents[after - 1].1, self.tangents[after].0);
                let (s2, s3) = (s * s, s * s * s);
                v0.weighted(2.0 * s3 - 3.0 * s2 + 1.0, b0, (s3 - 2.0 * s2 + s) * dt)
                    .weighted(1.0, v1, -2.0 * s3 + 3.0 * s2)
                    .weighted(1.0, a1, (s3 - s2) * dt)
                    .tidy()
            }
        }
    }
}

/// Where the camera of the scene's default view goes.
#[derive(Debug, Clone, PartialEq)]
pub enum CameraPath {
    /// Round `target` on a circle of `radius` at `height` above it, starting at
    /// `start_degrees` (0 on +z, 90 on +x) and turning `degrees_per_second`, looking at the
    /// target.
    Orbit {
        /// What it looks at.
        target: Vec3,
        /// The circle's radius, world units (positive).
        radius: f32,
        /// The eye's height above the target, world units.
        height: f32,
        /// Where on the circle it starts, degrees.
        start_degrees: f32,
        /// How fast it turns, degrees per second (negative: clockwise seen from above).
        degrees_per_second: f32,
    },
    /// The eye and the point it looks at, each keyframed (a dolly is two keyframes of the
    /// eye and one of the target).
    Keys {
        /// The eye.
        eye: Track<Vec3>,
        /// What it looks at.
        target: Track<Vec3>,
    },
    /// A camera node's chain (glTF): the eye at the node's origin, looking down its -Z with
    /// its +Y up.
    Nodes(NodeChain),
}

impl CameraPath {
    fn validate(&self) -> Result<(), AnimationError> {
        if let Self::Orbit {
            target,
            radius,
            height,
            start_degrees,
            degrees_per_second,
        } = self
        {
            let finite = target.is_finite()
                && height.is_finite()
                && start_degrees.is_finite()
                && degrees_per_second.is_finite();
            if !(finite && radius.is_finite() && *radius > 0.0) {
                return Err(AnimationError::Parameter {
                    path: "camera orbit".into(),
                    problem: "the radius must be positive and every number finite".into(),
                });
            }
        }
        Ok(())
    }

    /// The eye and the target at `time`.
    #[must_use]
    pub fn eye_and_target(&self, time: f32) -> (Vec3, Vec3) {
        let (eye, target, _) = self.eye_target_up(time);
        (eye, target)
    }

    /// The eye, the target and the up direction at `time` (+y but for a node's camera).
    #[must_use]
    pub fn eye_target_up(&self, time: f32) -> (Vec3, Vec3, Vec3) {
        let (eye, target) = match self {
            Self::Orbit {
                target,
                radius,
                height,
                start_degrees,
                degrees_per_second,
            } => {
                let a = (start_degrees + degrees_per_second * time).to_radians();
                let eye = *target + Vec3::new(radius * a.sin(), *height, radius * a.cos());
                (eye, *target)
            }
            Self::Keys { eye, target } => (eye.sample(time), target.sample(time)),
            Self::Nodes(chain) => {
                let world = chain.world(time);
                let eye = world.transform_point3(Vec3::ZERO);
                let forward = world.transform_vector3(Vec3::NEG_Z);
                return (eye, eye + forward, world.transform_vector3(Vec3::Y));
            }
        };
        (eye, target, Vec3::Y)
    }
}

/// How a light moves.
#[derive(Debug, Clone, PartialEq)]
pub enum LightPath {
    /// A directional light (the sun) at an elevation above the horizon and an azimuth
    /// (degrees: 0 toward +z, 90 toward +x; the light comes from there), each keyframed.
    Sun {
        /// Degrees above the horizon (above 0 and at most 90 for a shadow on the ground).
        elevation: Track<f32>,
        /// Degrees round the vertical.
        azimuth: Track<f32>,
    },
    /// A point or spot light's position, or an area light's centre, keyframed; a spot
    /// light keeps its direction and cone, an area light its orientation and shape.
    Position(Track<Vec3>),
    /// A light node's chain (glTF): a directional light shines down the node's -Z, a point
    /// light stands at its origin, a spot light both; an area light's centre follows the
    /// origin, its orientation and shape kept.
    Nodes(NodeChain),
}

/// How an instance moves, on top of its place in the scene.
#[derive(Debug, Clone, PartialEq)]
pub enum InstancePath {
    /// Keyframed translation, rotation and scale (each optional: the rest's where absent),
    /// replacing the instance's own.
    Keys {
        /// The translation.
        translation: Option<Track<Vec3>>,
        /// The rotation.
        rotation: Option<Track<Quat>>,
        /// The scale per axis.
        scale: Option<Track<Vec3>>,
    },
    /// A turn about `axis` through the instance's origin, `degrees_per_second`, after its
    /// own transform.
    Spin {
        /// The axis, in the instance's object space (non-zero).
        axis: Vec3,
        /// How fast it turns.
        degrees_per_second: f32,
    },
    /// A mesh node's chain (glTF): the instance's transform is the chain's world
    /// transform, replacing its own.
    Nodes(NodeChain),
}

impl InstancePath {
    fn validate(&self, i: usize) -> Result<(), AnimationError> {
        if let Self::Spin {
            axis,
            degrees_per_second,
        } = self
            && !(axis.is_finite() && axis.length_squared() > 0.0 && degrees_per_second.is_finite())
        {
            return Err(AnimationError::Parameter {
                path: format!("instance {i} spin"),
                problem: "the axis must be non-zero and the numbers finite".into(),
            });
        }
        Ok(())
    }

    /// The instance's transform at `time`, from its transform at rest.
    #[must_use]
    pub fn transform(&self, rest: Affine3A, time: f32) -> Affine3A {
        match self {
            Self::Keys {
                translation,
                rotation,
                scale,
            } => {
                let (s, r, t) = rest.to_scale_rotation_translation();
                Affine3A::from_scale_rotation_translation(
                    scale.as_ref().map_or(s, |k| k.sample(time)),
                    rotation.as_ref().map_or(r, |k| k.sample(time).normalize()),
                    translation.as_ref().map_or(t, |k| k.sample(time)),
                )
            }
            Self::Spin {
                axis,
                degrees_per_second,
            } => {
                let turn = Quat::from_axis_angle(
                    axis.normalize(),
                    (degrees_per_second * time).to_radians(),
                );
                rest * Affine3A::from_quat(turn)
            }
            Self::Nodes(chain) => chain.world(time),
        }
    }
}

/// The direction of travel of a sun at `elevation_degrees` above the horizon and
/// `azimuth_degrees` round the vertical (0 toward +z, 90 toward +x: where it shines from).
#[must_use]
pub fn sun_direction(elevation_degrees: f32, azimuth_degrees: f32) -> Vec3 {
    let (e, a) = (elevation_degrees.to_radians(), azimuth_degrees.to_radians());
    -Vec3::new(e.cos() * a.sin(), e.sin(), e.cos() * a.cos())
}

/// A scene's motion over `duration` seconds (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    /// How long it runs, seconds; a player samples `0..duration`.
    pub duration: f32,
    /// The default view's camera path (the view's own camera where `None`).
    pub camera: Option<CameraPath>,
    /// Light paths, by light index.
    pub lights: Vec<(usize, LightPath)>,
    /// Instance paths, by instance index.
    pub instances: Vec<(usize, InstancePath)>,
}

impl Animation {
    /// Whether it moves anything.
    #[must_use]
    pub fn is_still(&self) -> bool {
        self.camera.is_none() && self.lights.is_empty() && self.instances.is_empty()
    }

    /// Checks it against `scene`: a positive duration, paths of lights and instances the
    /// scene has, a sun path only on a directional light, and each path's parameters.
    ///
    /// # Errors
    /// The first problem found.
    pub fn validate(&self, scene: &Scene) -> Result<(), AnimationError> {
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(AnimationError::Duration(self.duration));
        }
        if let Some(c) = &self.camera {
            c.validate()?;
        }
        for (l, path) in &self.lights {
            let Some(light) = scene.lights.get(*l) else {
                return Err(AnimationError::Missing {
                    what: format!("light {l}"),
                    count: scene.lights.len(),
                });
            };
            let sun = matches!(light, SceneLight::Hard(Light::Directional { .. }));
            match path {
                LightPath::Sun { .. } if !sun => {
                    return Err(AnimationError::WrongLight {
                        light: *l,
                        needs: "(sun) needs a directional light",
                    });
                }
                LightPath::Position(_) if sun => {
                    return Err(AnimationError::WrongLight {
                        light: *l,
                        needs: "(position) needs a light with a position",
                    });
                }
                _ => {}
            }
        }
        for (i, path) in &self.instances {
            if *i >= scene.instances.len() {
                return Err(AnimationError::Missing {
                    what: format!("instance {i}"),
                    count: scene.instances.len(),
                });
            }
            path.validate(*i)?;
        }
        Ok(())
    }

    /// Writes the pose at `time` (seconds) of `rest` into `scene`, a scene of the same
    /// layout (a clone of `rest` to start with): each animated instance's transform and
    /// each animated light. Everything else of `scene` is left as it is.
    ///
    /// # Errors
    /// A light path that makes no light at that time (a sun below the horizon is allowed;
    /// a non-finite position is not), or an index the scene does not have.
    pub fn pose(&self, rest: &Scene, time: f32, scene: &mut Scene) -> Result<(), AnimationError> {
        for (i, path) in &self.instances {
            let (Some(at_rest), Some(now)) = (rest.instances.get(*i), scene.instances.get_mut(*i))
            else {
                return Err(AnimationError::Missing {
                    what: format!("instance {i}"),
                    count: rest.instances.len().min(scene.instances.len()),
                });
            };
            let transform = path.transform(at_rest.transform, time);
            let m = glam::Mat4::from(transform);
            // The scene's own test of a transform: finite and invertible.
            if !m.is_finite() || m.determinant().abs() <= f32::MIN_POSITIVE {
                return Err(AnimationError::Parameter {
                    path: format!("instance {i}"),
                    problem: format!(
                        "at {time} s its transform is not finite or singular (a zero scale?)"
                    ),
                });
            }
            now.transform = transform;
        }
        for (l, path) in &self.lights {
            let (Some(at_rest), Some(now)) = (rest.lights.get(*l), scene.lights.get_mut(*l)) else {
                return Err(AnimationError::Missing {
                    what: format!("light {l}"),
                    count: rest.lights.len().min(scene.lights.len()),
                });
            };
            let bad = |e: &dyn fmt::Display| AnimationError::Parameter {
                path: format!("light {l}"),
                problem: format!("at {time} s: {e}"),
            };
            *now = match (path, *at_rest) {
                (LightPath::Sun { elevation, azimuth }, SceneLight::Hard(_)) => {
                    let d = sun_direction(elevation.sample(time), azimuth.sample(time));
                    SceneLight::Hard(Light::directional(d).map_err(|e| bad(&e))?)
                }
                (LightPath::Position(track), SceneLight::Hard(Light::Point { .. })) => {
                    SceneLight::Hard(Light::point(track.sample(time)).map_err(|e| bad(&e))?)
                }
                (
                    LightPath::Position(track),
                    SceneLight::Hard(Light::Spot {
                        direction,
                        half_angle_radians,
                        ..
                    }),
                ) => {
                    // The direction and cone as they were (not normalised again).
                    let Light::Point { position } =
                        Light::point(track.sample(time)).map_err(|e| bad(&e))?
                    else {
                        unreachable!("Light::point makes a point light")
                    };
                    SceneLight::Hard(Light::Spot {
                        position,
                        direction,
                        half_angle_radians,
                    })
                }
                (LightPath::Position(track), SceneLight::Area(mut area)) => {
                    area.centre = track.sample(time);
                    SceneLight::Area(area)
                }
                (LightPath::Nodes(chain), light) => {
                    let world = chain.world(time);
                    let position = world.transform_point3(Vec3::ZERO);
                    let direction = world.transform_vector3(Vec3::NEG_Z);
                    match light {
                        SceneLight::Hard(Light::Directional { .. }) => {
                            SceneLight::Hard(Light::directional(direction).map_err(|e| bad(&e))?)
                        }
                        SceneLight::Hard(Light::Point { .. }) => {
                            SceneLight::Hard(Light::point(position).map_err(|e| bad(&e))?)
                        }
                        SceneLight::Hard(Light::Spot {
                            half_angle_radians, ..
                        }) => SceneLight::Hard(
                            Light::spot(position, direction, half_angle_radians)
                                .map_err(|e| bad(&e))?,
                        ),
                        SceneLight::Area(mut area) => {
                            area.centre = position;
                            SceneLight::Area(area)
                        }
                    }
                }
                _ => {
                    return Err(AnimationError::WrongLight {
                        light: *l,
                        needs: "does not suit the light's kind",
                    });
                }
            };
        }
        Ok(())
    }

    /// The camera at `time`: `rest` (the default view's camera) moved along the camera path,
    /// its projection kept; `rest` itself without a path.
    ///
    /// # Errors
    /// A path whose eye meets its target, or looks straight up or down.
    pub fn camera(&self, rest: &Camera, time: f32) -> Result<Camera, AnimationError> {
        let Some(path) = &self.camera else {
            return Ok(*rest);
        };
        let (eye, target, up) = path.eye_target_up(time);
        let mut camera = Camera::look_at(eye, target, up, rest.projection).map_err(|e| {
            AnimationError::Parameter {
                path: "camera".into(),
                problem: format!("at {time} s: {e}"),
            }
        })?;
        camera.reverse_z = rest.reverse_z;
        Ok(camera)
    }

    /// The times of `frames` frames spread over the duration, the first at 0 and the last
    /// one frame short of the duration (a loop's frames).
    #[must_use]
    pub fn frame_times(&self, frames: usize) -> Vec<f32> {
        (0..frames)
            .map(|k| self.duration * k as f32 / frames.max(1) as f32)
            .collect()
    }
}

#[cfg(test)]
mod tests;
