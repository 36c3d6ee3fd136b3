//! Reference images by ray casting: exact hard visibility, soft visibility of an area light
//! with its standard error, and ambient occlusion, per pixel of a camera. Every GPU
//! technique is compared against these.
//!
//! Conventions: visibility is 1 where the light is seen and 0 where it is blocked; a surface
//! facing away from the light gets 0 (it receives no direct light). Ambient occlusion is the
//! occluded fraction of the cosine-weighted hemisphere within a maximum distance: 1 is fully
//! occluded, 0 is open sky (the lecture's "visibility" is `1 - ao`). A spot light's
//! visibility is that of a point light at its position: the cone is a shading term, not a
//! shadow.

use crate::bvh::{Hit, SceneBvh};
use crate::scene::{Scene, SceneLight};
use glam::{Vec2, Vec3};
use gnomon_shadowmath::rng::SplitMix64;
use gnomon_shadowmath::sky::luminance;
use gnomon_shadowmath::{AreaLight, Camera, Light, Sky};
use std::fmt;

/// What to compute per pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity {
    /// Hard visibility of the scene's main light (a point, spot or directional light).
    Hard,
    /// Soft visibility of the scene's main light, an area light, from `spp` stratified
    /// samples per pixel.
    Soft,
    /// Ambient occlusion from `spp` cosine-weighted rays up to `max_distance` world units.
    Ao {
        /// Occluders further than this do not count.
        max_distance: f32,
    },
    /// Directional occlusion of a sky (the quantity SSDO estimates): the cosine-weighted
    /// mean of the sky's radiance over the directions that no surface blocks within
    /// `max_distance`, `(1/π) ∫ L_sky(ω) V(ω) cos θ dω`, from `spp` rays: the open sky's
    /// exact [`Sky::irradiance`] of the normal, less each blocked ray's sky radiance (so an
    /// open surface gets the irradiance exactly, with no noise).
    Sky {
        /// Occluders further than this do not count.
        max_distance: f32,
        /// The sky.
        sky: Sky,
    },
    /// [`Quantity::Sky`] plus one diffuse bounce of the main light: a ray blocked within
    /// `max_distance` at a surface point `q` brings, instead of the sky, the radiance of
    /// `q` lit directly by the main light: `luminance(albedo(q)) · max(n_q·l, 0) · V(q)`
    /// (the light's intensity is 1, a spot light's cone cuts it, `n_q` faces the ray's
    /// origin, and `V` is hard visibility). This is what SSDO with its indirect bounce
    /// estimates from the lit G-buffer. Needs a point, spot or directional main light.
    SkyBounce {
        /// Occluders further than this do not count.
        max_distance: f32,
        /// The sky.
        sky: Sky,
    },
}

/// Options of [`render`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceOptions {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Samples per pixel for soft shadows and AO (rounded up to a square for strata).
    pub spp: u32,
    /// The quantity.
    pub quantity: Quantity,
    /// Seed of the sample jitter.
    pub seed: u64,
}

/// A reference image and its per-pixel buffers.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceImage {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// The quantity per pixel, row-major from the top-left; 0 where nothing is hit.
    pub value: Vec<f32>,
    /// The standard error of `value` (0 for hard visibility and sky).
    pub std_error: Vec<f32>,
    /// View depth along the camera's forward direction, world units; infinity for sky.
    pub depth: Vec<f32>,
    /// Unit geometric normal facing the camera; zero for sky.
    pub normal: Vec<Vec3>,
    /// Whether the pixel sees a receiver.
    pub receiver: Vec<bool>,
}

impl ReferenceImage {
    /// The mean standard error over receiver pixels.
    #[must_use]
    pub fn mean_std_error(&self) -> f32 {
        let (s, n) = self
            .std_error
            .iter()
            .zip(&self.receiver)
            .filter(|(_, r)| **r)
            .fold((0.0f64, 0usize), |(s, n), (e, _)| {
                (s + f64::from(*e), n + 1)
            });
        if n == 0 { 0.0 } else { (s / n as f64) as f32 }
    }
}

/// Why a reference could not be rendered.
#[derive(Debug, Clone, PartialEq)]
pub enum ReferenceError {
    /// The quantity needs a kind of main light the scene does not have.
    WrongLight(&'static str),
    /// A size or sample count is zero.
    Empty,
}

impl fmt::Display for ReferenceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::WrongLight(w) => write!(f, "{w}"),
            Self::Empty => write!(f, "image size and samples per pixel must be positive"),
        }
    }
}

impl std::error::Error for ReferenceError {}

/// The world ray through the centre of pixel `(x, y)`: origin and unit direction.
#[must_use]
pub fn primary_ray(camera: &Camera, width: u32, height: u32, x: f32, y: f32) -> (Vec3, Vec3) {
    let inv = camera.clip_from_world().inverse();
    let ndc = Vec2::new(x / width as f32 * 2.0 - 1.0, 1.0 - y / height as f32 * 2.0);
    let near = if camera.reverse_z { 1.0 } else { 0.0 };
    let a = inv.project_point3(ndc.extend(near));
    let b = inv.project_point3(ndc.extend(0.5));
    (a, (b - a).normalize())
}

/// The world point of pixel `index` (row-major) at view depth `depth` (along the camera's
/// forward direction, as [`ReferenceImage::depth`] stores it).
#[must_use]
pub fn pixel_world_position(
    camera: &Camera,
    width: u32,
    height: u32,
    index: usize,
    depth: f32,
) -> Vec3 {
    let (x, y) = (
        (index as u32 % width) as f32 + 0.5,
        (index as u32 / width) as f32 + 0.5,
    );
    let (_, dir) = primary_ray(camera, width, height, x, y);
    camera.eye + dir * (depth / dir.dot(camera.forward.normalize()))
}

/// An offset that lifts ray origins off their surface: relative to the scene's size.
fn epsilon(bvh_scale: f32) -> f32 {
    1e-4 * bvh_scale.max(1e-3)
}

struct Context<'a> {
    bvh: &'a SceneBvh,
    scene: &'a Scene,
    camera: &'a Camera,
    options: ReferenceOptions,
    eps: f32,
}

/// One pixel: (value, std error, depth, normal, receiver).
type Pixel = (f32, f32, f32, Vec3, bool);

impl Context<'_> {
    fn pixel(&self, index: usize) -> Pixel {
        let o = &self.options;
        let (x, y) = (
            (index as u32 % o.width) as f32 + 0.5,
            (index as u32 / o.width) as f32 + 0.5,
        );
        let (origin, dir) = primary_ray(self.camera, o.width, o.height, x, y);
        let Some(hit) = self.bvh.closest_hit(origin, dir, 0.0, f32::INFINITY) else {
            return (0.0, 0.0, f32::INFINITY, Vec3::ZERO, false);
        };
        let n = if hit.normal.dot(dir) > 0.0 {
            -hit.normal
        } else {
            hit.normal
        };
        let depth = (hit.position - self.camera.eye).dot(self.camera.forward.normalize());
        let receiver = self.scene.instances[hit.instance as usize].receiver;
        let mut rng = SplitMix64::new(o.seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let (value, err) = match o.quantity {
            Quantity::Hard => (self.hard(&hit, n), 0.0),
            Quantity::Soft => self.soft(&hit, n, &mut rng),
            Quantity::Ao { max_distance } => self.ao(&hit, n, max_distance, &mut rng),
            Quantity::Sky { max_distance, sky } => {
                self.sky(&hit, n, max_distance, &sky, false, &mut rng)
            }
            Quantity::SkyBounce { max_distance, sky } => {
                self.sky(&hit, n, max_distance, &sky, true, &mut rng)
            }
        };
        (value, err, depth, n, receiver)
    }

    fn hard(&self, hit: &Hit, n: Vec3) -> f32 {
        let SceneLight::Hard(light) = self.scene.lights[0] else {
            return 0.0;
        };
        let p = hit.position + n * self.eps;
        let (to_light, t_max) = match light {
            Light::Directional { direction } => (-direction, f32::INFINITY),
            Light::Point { position } | Light::Spot { position, .. } => (position - p, 1.0),
        };
        if n.dot(to_light) <= 0.0 {
            return 0.0;
        }
        f32::from(u8::from(!self.bvh.occluded(p, to_light, 0.0, t_max)))
    }

    /// The main light's direct lighting of `p` (normal `n`, facing the side to light):
    /// `max(n·l, 0)`, times hard visibility, cut by a spot light's cone.
    fn direct(&self, p: Vec3, n: Vec3) -> f32 {
        let SceneLight::Hard(light) = self.scene.lights[0] else {
            return 0.0;
        };
        let p = p + n * self.eps;
        let (to_light, t_max) = match light {
            Light::Directional { direction } => (-direction, f32::INFINITY),
            Light::Point { position } | Light::Spot { position, .. } => (position - p, 1.0),
        };
        let l = to_light.normalize_or_zero();
        if let Light::Spot {
            direction,
            half_angle_radians,
            ..
        } = light
            && (-l).dot(direction.normalize_or_zero()) < half_angle_radians.cos()
        {
            return 0.0;
        }
        let cos = n.dot(l);
        if cos <= 0.0 || self.bvh.occluded(p, to_light, 0.0, t_max) {
            return 0.0;
        }
        cos
    }

    fn sky(
        &self,
        hit: &Hit,
        n: Vec3,
        max_distance: f32,
        sky: &Sky,
        bounce: bool,
        rng: &mut SplitMix64,
    ) -> (f32, f32) {
        let samples = strata(self.options.spp, rng);
        let p = hit.position + n * self.eps;
        let (t, b) = basis(n);
        // The open sky's exact irradiance, corrected by each blocked ray: the blocked ray
        // takes its sky radiance away and brings its bounce. Unbiased (the sky's radiance
        // over cosine-weighted rays averages to the irradiance), and exact where nothing
        // is blocked, so open surfaces carry no noise.
        let open = sky.irradiance(n);
        let values: Vec<f32> = samples
            .iter()
            .map(|&s| {
                let d = cosine_direction(s, n, t, b);
                match self.bvh.closest_hit(p, d, 0.0, max_distance) {
                    None => open,
                    Some(_) if !bounce => open - sky.radiance(d),
                    Some(q) => {
                        let nq = if q.normal.dot(d) > 0.0 {
                            -q.normal
                        } else {
                            q.normal
                        };
                        let albedo = self.scene.instances[q.instance as usize].material.albedo;
                        open - sky.radiance(d) + luminance(albedo) * self.direct(q.position, nq)
                    }
                }
            })
            .collect();
        mean_and_error(&values)
    }

    fn soft(&self, hit: &Hit, n: Vec3, rng: &mut SplitMix64) -> (f32, f32) {
        let SceneLight::Area(light) = self.scene.lights[0] else {
            return (0.0, 0.0);
        };
        let samples = strata(self.options.spp, rng);
        let p = hit.position + n * self.eps;
        let values: Vec<f32> = samples
            .iter()
            .map(|&s| visible_from(self.bvh, &light, p, n, light.point(s)))
            .collect();
        mean_and_error(&values)
    }

    fn ao(&self, hit: &Hit, n: Vec3, max_distance: f32, rng: &mut SplitMix64) -> (f32, f32) {
        let samples = strata(self.options.spp, rng);
        let p = hit.position + n * self.eps;
        let (t, b) = basis(n);
        let values: Vec<f32> = samples
            .iter()
            .map(|&s| {
                let d = cosine_direction(s, n, t, b);
                f32::from(u8::from(self.bvh.occluded(p, d, 0.0, max_distance)))
            })
            .collect();
        mean_and_error(&values)
    }
}

/// Whether the light point `q` lights `p` (normal `n`): in front of both, and unblocked.
fn visible_from(bvh: &SceneBvh, light: &AreaLight, p: Vec3, n: Vec3, q: Vec3) -> f32 {
    let d = q - p;
    let emits = match light.shape {
        gnomon_shadowmath::AreaShape::Sphere { .. } => true,
        _ => light.normal.dot(-d) > 0.0,
    };
    if n.dot(d) <= 0.0 || !emits {
        return 0.0;
    }
    f32::from(u8::from(!bvh.occluded(p, d, 0.0, 1.0 - 1e-4)))
}

/// `spp` stratified samples of `[-1, 1]²` (rounded up to a square), jittered.
fn strata(spp: u32, rng: &mut SplitMix64) -> Vec<Vec2> {
    let n = (f64::from(spp.max(1))).sqrt().ceil() as u32;
    gnomon_shadowmath::kernels::stratified_square(n, rng.next_u64())
}

fn mean_and_error(values: &[f32]) -> (f32, f32) {
    let n = values.len().max(1) as f64;
    let mean = values.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
    let var = values
        .iter()
        .map(|&v| (f64::from(v) - mean).powi(2))
        .sum::<f64>()
        / (n - 1.0).max(1.0);
    (mean as f32, (var / n).sqrt() as f32)
}

fn basis(n: Vec3) -> (Vec3, Vec3) {
    let t = n.any_orthonormal_vector();
    (t, n.cross(t))
}

/// A cosine-weighted direction around `n` for a sample in `[-1, 1]²` (Malley's method on
/// the concentric disk).
fn cosine_direction(s: Vec2, n: Vec3, t: Vec3, b: Vec3) -> Vec3 {
    let Vec2 { x, y } = gnomon_shadowmath::kernels::concentric_disk(s);
    let z = (1.0 - x * x - y * y).max(0.0).sqrt();
    t * x + b * y + n * z
}

/// Renders a reference image of `scene` through `camera` (in parallel with the `parallel`
/// feature). `progress` is called with the number of finished rows.
///
/// # Errors
/// [`ReferenceError`] for an empty image, or a main light of the wrong kind (hard shadows
/// need a point, spot or directional light; soft shadows an area light).
pub fn render(
    scene: &Scene,
    bvh: &SceneBvh,
    camera: &Camera,
    options: ReferenceOptions,
    progress: &(dyn Fn(u32) + Sync),
) -> Result<ReferenceImage, ReferenceError> {
    if options.width == 0 || options.height == 0 || options.spp == 0 {
        return Err(ReferenceError::Empty);
    }
    match (options.quantity, scene.lights.first()) {
        (Quantity::Hard, Some(SceneLight::Hard(_)))
        | (Quantity::Soft, Some(SceneLight::Area(_))) => {}
        (Quantity::SkyBounce { .. }, Some(SceneLight::Hard(_))) => {}
        (Quantity::Ao { .. } | Quantity::Sky { .. }, _) => {}
        (Quantity::SkyBounce { .. }, _) => {
            return Err(ReferenceError::WrongLight(
                "the sky bounce needs a point, spot or directional main light",
            ));
        }
        (Quantity::Hard, _) => {
            return Err(ReferenceError::WrongLight(
                "hard shadows need a point, spot or directional main light",
            ));
        }
        (Quantity::Soft, _) => {
            return Err(ReferenceError::WrongLight(
                "soft shadows need an area main light",
            ));
        }
    }
    let scale = bvh.scale();
    let ctx = Context {
        bvh,
        scene,
        camera,
        options,
        eps: epsilon(scale),
    };
    let w = options.width as usize;
    let rows: Vec<Vec<Pixel>> = {
        let row = |y: usize| {
            let r: Vec<Pixel> = (0..w).map(|x| ctx.pixel(y * w + x)).collect();
            progress(1);
            r
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            (0..options.height as usize)
                .into_par_iter()
                .map(row)
                .collect()
        }
        #[cfg(not(feature = "parallel"))]
        {
            (0..options.height as usize).map(row).collect()
        }
    };
    let n = w * options.height as usize;
    let mut img = ReferenceImage {
        width: options.width,
        height: options.height,
        value: Vec::with_capacity(n),
        std_error: Vec::with_capacity(n),
        depth: Vec::with_capacity(n),
        normal: Vec::with_capacity(n),
        receiver: Vec::with_capacity(n),
    };
    for (v, e, d, nrm, r) in rows.into_iter().flatten() {
        img.value.push(v);
        img.std_error.push(e);
        img.depth.push(d);
        img.normal.push(nrm);
        img.receiver.push(r);
    }
    Ok(img)
}

/// Ambient occlusion at one point with normal `n` (for tests and baking): the occluded
/// fraction of `spp` cosine-weighted rays within `max_distance`, and its standard error.
#[must_use]
pub fn ambient_occlusion(
    bvh: &SceneBvh,
    p: Vec3,
    n: Vec3,
    max_distance: f32,
    spp: u32,
    seed: u64,
) -> (f32, f32) {
    let mut rng = SplitMix64::new(seed);
    let samples = strata(spp, &mut rng);
    let n = n.normalize();
    let (t, b) = basis(n);
    let eps = epsilon(bvh.scale());
    let origin = p + n * eps;
    let values: Vec<f32> = samples
        .iter()
        .map(|&s| {
            f32::from(u8::from(bvh.occluded(
                origin,
                cosine_direction(s, n, t, b),
                0.0,
                max_distance,
            )))
        })
        .collect();
    mean_and_error(&values)
}

/// Per-vertex ambient occlusion of a mesh (the lecture's precomputed AO): at each vertex,
/// along its area-weighted normal, `rays` cosine-weighted rays up to `max_distance`
/// against the mesh itself. `progress` is called with the number of vertices finished.
/// Vertices that no face uses get 0.
#[must_use]
pub fn bake_vertex_ao(
    mesh: &crate::Mesh,
    bvh: &SceneBvh,
    rays: u32,
    max_distance: f32,
    seed: u64,
    progress: &(dyn Fn(u32) + Sync),
) -> Vec<f32> {
    let mut normals = vec![Vec3::ZERO; mesh.vertex_count()];
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|i| mesh.positions()[i as usize]);
        let n = (b - a).cross(c - a);
        for &i in t {
            normals[i as usize] += n;
        }
    }
    let one = |v: usize| {
        let n = normals[v];
        let ao = if n.length_squared() > 0.0 {
            ambient_occlusion(
                bvh,
                mesh.positions()[v],
                n,
                max_distance,
                rays,
                seed ^ v as u64,
            )
            .0
        } else {
            0.0
        };
        if v % 1024 == 1023 {
            progress(1024);
        }
        ao
    };
    #[cfg(feature = "parallel")]
    let out: Vec<f32> = {
        use rayon::prelude::*;
        (0..mesh.vertex_count()).into_par_iter().map(one).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let out: Vec<f32> = (0..mesh.vertex_count()).map(one).collect();
    out
}

/// Ambient occlusion baked into a texture (see [`bake_texture_ao`]).
#[derive(Debug, Clone, PartialEq)]
pub struct AoTexture {
    /// Width and height, texels.
    pub size: u32,
    /// The occlusion per texel (0 = open sky), row-major from the top: texel `(x, y)`
    /// covers `u ∈ [x, x + 1) / size`, `v ∈ (1 - (y + 1) / size, 1 - y / size]` (OBJ's v
    /// points up).
    pub texels: Vec<f32>,
    /// Whether a triangle covers the texel's centre (the others are filled from their
    /// covered neighbours, so that filtering at a seam does not fetch black).
    pub covered: Vec<bool>,
}

/// Per-texel ambient occlusion of a mesh with texture coordinates (the lecture's
/// precomputed AO "stored in a texture"), baked by ray casting in texture space: every
/// texel centre that a triangle covers in UV space is mapped to its surface point, where
/// `rays` cosine-weighted rays up to `max_distance` are cast against `bvh` along the
/// interpolated vertex normal. Uncovered texels within `dilate` texels of covered ones get
/// their mean. UVs are taken modulo 1. `progress` is called with texels finished. Returns
/// `None` for a mesh without UVs or a zero size.
#[must_use]
#[allow(clippy::too_many_arguments)]
pub fn bake_texture_ao(
    mesh: &crate::Mesh,
    bvh: &SceneBvh,
    size: u32,
    rays: u32,
    max_distance: f32,
    seed: u64,
    dilate: u32,
    progress: &(dyn Fn(u32) + Sync),
) -> Option<AoTexture> {
    let uvs = mesh.uvs()?;
    if size == 0 {
        return None;
    }
    let mut normals = vec![Vec3::ZERO; mesh.vertex_count()];
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|i| mesh.positions()[i as usize]);
        let n = (b - a).cross(c - a);
        for &i in t {
            normals[i as usize] += n;
        }
    }
    // Rasterise the triangles in UV space: each covered texel centre's point and normal.
    let n = size as usize;
    let mut samples: Vec<Option<(Vec3, Vec3)>> = vec![None; n * n];
    for (t, uv) in mesh.triangles().iter().zip(uvs) {
        // Wrap the whole triangle by its first corner, so a triangle across u = 1 stays whole.
        let shift = uv[0] - Vec2::new(uv[0].x.rem_euclid(1.0), uv[0].y.rem_euclid(1.0));
        let [p0, p1, p2] = uv.map(|c| {
            let c = c - shift;
            Vec2::new(c.x, 1.0 - c.y) * size as f32
        });
        let area = (p1 - p0).perp_dot(p2 - p0);
        if area.abs() < 1e-12 {
            continue;
        }
        let lo = p0.min(p1).min(p2).floor().max(Vec2::ZERO);
        let hi = p0.max(p1).max(p2).ceil().min(Vec2::splat(size as f32));
        for y in lo.y as usize..hi.y as usize {
            for x in lo.x as usize..hi.x as usize {
                let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let w0 = (p1 - c).perp_dot(p2 - c) / area;
                let w1 = (p2 - c).perp_dot(p0 - c) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let [a, b, d] = t.map(|i| i as usize);
                let pos =
                    mesh.positions()[a] * w0 + mesh.positions()[b] * w1 + mesh.positions()[d] * w2;
                let nrm = normals[a].normalize_or_zero() * w0
                    + normals[b].normalize_or_zero() * w1
                    + normals[d].normalize_or_zero() * w2;
                if nrm.length_squared() > 0.0 {
                    samples[y * n + x] = Some((pos, nrm));
                }
            }
        }
    }
    let one = |k: usize| {
        let ao = samples[k]
            .map(|(p, nrm)| ambient_occlusion(bvh, p, nrm, max_distance, rays, seed ^ k as u64).0);
        if k % 4096 == 4095 {
            progress(4096);
        }
        ao
    };
    #[cfg(feature = "parallel")]
    let baked: Vec<Option<f32>> = {
        use rayon::prelude::*;
        (0..n * n).into_par_iter().map(one).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let baked: Vec<Option<f32>> = (0..n * n).map(one).collect();
    let covered: Vec<bool> = baked.iter().map(Option::is_some).collect();
    let mut texels: Vec<Option<f32>> = baked;
    for _ in 0..dilate {
        let before = texels.clone();
        for y in 0..n {
            for x in 0..n {
                if before[y * n + x].is_some() {
                    continue;
                }
                let (mut sum, mut count) = (0.0, 0);
                for (dx, dy) in [
                    (-1i64, 0i64),
                    (1, 0),
                    (0, -1),
                    (0, 1),
                    (-1, -1),
                    (1, 1),
                    (-1, 1),
                    (1, -1),
                ] {
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    if nx < 0 || ny < 0 || nx >= n as i64 || ny >= n as i64 {
                        continue;
                    }
                    if let Some(v) = before[ny as usize * n + nx as usize] {
                        sum += v;
                        count += 1;
                    }
                }
                if count > 0 {
                    texels[y * n + x] = Some(sum / count as f32);
                }
            }
        }
    }
    Some(AoTexture {
        size,
        texels: texels.into_iter().map(|v| v.unwrap_or(0.0)).collect(),
        covered,
    })
}
