//! Oracles from outside the renderer: cases whose answer has a closed form, against the
//! CPU references (soft visibility through `render`, AO through `ambient_occlusion`) and the
//! penumbra-wedge math, and the baked AO against an estimate sampled another way.
//!
//! Each comparison allows the reference's own standard error (4σ, where σ is what the
//! reference reports, or the binomial bound where it reports none) plus one sample's worth
//! or the stated discretisation of the geometry; the closed forms are in the comments.

use glam::{Affine3A, Vec2, Vec3};
use gnomon_geometry::Mesh;
use gnomon_geometry::bvh::SceneBvh;
use gnomon_geometry::reference::{
    Quantity, ReferenceOptions, ambient_occlusion, bake_vertex_ao, pixel_world_position, render,
};
use gnomon_geometry::scene::{Instance, Material, Scene, SceneLight, View};
use gnomon_shadowmath::wedge::{WedgeLight, wedge_visibility};
use gnomon_shadowmath::{AreaLight, AreaShape, Camera, Projection};

/// A horizontal quad at height `y` over `[x0, x1] × [z0, z1]`, facing up.
fn quad_up(x0: f32, x1: f32, z0: f32, z1: f32, y: f32) -> Mesh {
    Mesh::new(
        vec![
            Vec3::new(x1, y, z0),
            Vec3::new(x0, y, z0),
            Vec3::new(x0, y, z1),
            Vec3::new(x1, y, z1),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap()
}

fn tris(mesh: &Mesh) -> Vec<[Vec3; 3]> {
    mesh.triangles()
        .iter()
        .map(|t| t.map(|i| mesh.positions()[i as usize]))
        .collect()
}

/// The share of the unit disk where `x > c` (a circular segment over π).
fn disk_share_beyond(c: f64) -> f64 {
    if c <= -1.0 {
        return 1.0;
    }
    if c >= 1.0 {
        return 0.0;
    }
    (c.acos() - c * (1.0 - c * c).sqrt()) / std::f64::consts::PI
}

// --- Soft shadows: a half-plane occluder ------------------------------------------------

/// Light centre height over the ground, and the occluder's height.
const LIGHT_Y: f32 = 6.0;
const OCCLUDER_Y: f32 = 3.0;

/// The ground (a receiver, y = 0) and an opaque half-plane at `OCCLUDER_Y` over x < 0 (a
/// caster, not a receiver), under `light`; a camera between the two looks straight down at
/// the ground (6 m × 4 m of it), so every pixel is a ground point.
fn half_plane_scene(light: AreaLight) -> (Scene, Camera) {
    let camera = Camera::look_at(
        Vec3::new(0.0, 2.0, 0.0),
        Vec3::ZERO,
        Vec3::Z,
        Projection::Perspective {
            fov_y_radians: std::f32::consts::FRAC_PI_2,
            aspect: 1.5,
            near: 0.1,
            far: None,
        },
    )
    .unwrap();
    let m = Material::default();
    let scene = Scene {
        meshes: vec![
            quad_up(-50.0, 50.0, -50.0, 50.0, 0.0),
            quad_up(-60.0, 0.0, -60.0, 60.0, OCCLUDER_Y),
        ],
        instances: vec![
            Instance {
                mesh: 0,
                transform: Affine3A::IDENTITY,
                material: m,
                caster: false,
                receiver: true,
            },
            Instance {
                mesh: 1,
                transform: Affine3A::IDENTITY,
                material: m,
                caster: true,
                receiver: false,
            },
        ],
        views: vec![View {
            name: "down".into(),
            camera,
        }],
        lights: vec![SceneLight::Area(light)],
        ambient: 0.1,
    };
    (scene, camera)
}

/// The light's share a ground point `(px, 0, pz)` sees past the half-plane's edge: a light
/// point `q` (at height `LIGHT_Y`) is hidden exactly where the segment to it crosses the
/// occluder's height at x < 0, that is where `q.x < px (1 - LIGHT_Y / OCCLUDER_Y)`. So the
/// share is the light's area beyond that line over its area: linear for a rectangle, a
/// circular segment for a disk.
fn half_plane_share(light: &AreaLight, px: f32) -> f64 {
    let t = f64::from(px) * (1.0 - f64::from(LIGHT_Y / OCCLUDER_Y)) - f64::from(light.centre.x);
    match light.shape {
        AreaShape::Rectangle { half_extents } => {
            let w = f64::from(half_extents.x);
            ((w - t) / (2.0 * w)).clamp(0.0, 1.0)
        }
        AreaShape::Disk { radius } => disk_share_beyond(t / f64::from(radius)),
        AreaShape::Sphere { .. } => unreachable!("the cases use flat lights"),
    }
}

fn lights() -> Vec<(&'static str, AreaLight)> {
    let down = |shape| AreaLight::new(Vec3::new(0.0, LIGHT_Y, 0.0), Vec3::NEG_Y, Vec3::X, shape);
    vec![
        (
            "rectangle 3 m × 2 m",
            down(AreaShape::Rectangle {
                half_extents: Vec2::new(1.5, 1.0),
            })
            .unwrap(),
        ),
        (
            "disk of radius 1.5 m",
            down(AreaShape::Disk { radius: 1.5 }).unwrap(),
        ),
    ]
}

#[test]
fn the_soft_reference_of_a_half_plane_is_the_closed_form_within_its_standard_error() {
    let (width, height, spp) = (48u32, 32u32, 256u32);
    for (name, light) in lights() {
        let (scene, camera) = half_plane_scene(light);
        let bvh = SceneBvh::new(&scene).unwrap();
        let options = ReferenceOptions {
            width,
            height,
            spp,
            quantity: Quantity::Soft,
            seed: 11,
        };
        let image = render(&scene, &bvh, &camera, options, &|_| {}).unwrap();
        let (mut worst, mut sum, mut penumbra) = (0.0f64, 0.0f64, 0usize);
        for i in 0..image.value.len() {
            assert!(image.receiver[i], "{name}: pixel {i} sees the ground");
            let p = pixel_world_position(&camera, width, height, i, image.depth[i]);
            let truth = half_plane_share(&light, p.x);
            let got = f64::from(image.value[i]);
            // The reference's σ is 0 where all its samples agree, which a thin sliver of
            // light can escape; the binomial σ of the closed form bounds the stratified
            // estimate's error there.
            let sigma =
                f64::from(image.std_error[i]).max((truth * (1.0 - truth) / f64::from(spp)).sqrt());
            let allowed = 4.0 * sigma + 1.0 / f64::from(spp);
            assert!(
                (got - truth).abs() <= allowed,
                "{name}: pixel {i} at x = {:.3}: reference {got} ± {sigma}, closed form {truth}",
                p.x
            );
            worst = worst.max((got - truth).abs());
            sum += got - truth;
            penumbra += usize::from(truth > 0.01 && truth < 0.99);
        }
        let bias = sum / image.value.len() as f64;
        eprintln!("{name}: worst {worst:.4}, mean signed error {bias:.5}, {penumbra} penumbra px");
        // Half the view is in the penumbra (|x| < 1.5 of ±3), and the reference is
        // unbiased: its mean signed error is below 4 mean standard errors over √pixels.
        assert!(penumbra > 600, "{name}: {penumbra} penumbra pixels");
        let mean_sigma = f64::from(image.mean_std_error()) / (image.value.len() as f64).sqrt();
        assert!(
            bias.abs() <= 4.0 * mean_sigma + 1e-4,
            "{name}: mean signed error {bias}, σ of the mean {mean_sigma}"
        );
    }
}

#[test]
fn the_wedge_math_of_a_half_plane_is_the_closed_form() {
    // The half-plane's silhouette from the light is its boundary, run the way its
    // light-facing (upward) face runs.
    let mesh = quad_up(-60.0, 0.0, -60.0, 60.0, OCCLUDER_Y);
    let c = mesh.positions();
    let edges: Vec<(Vec3, Vec3)> = (0..4).map(|k| (c[k], c[(k + 1) % 4])).collect();
    for (name, light) in lights() {
        let wedges = WedgeLight::new(&light, gnomon_shadowmath::wedge::DEFAULT_DISK_SIDES).unwrap();
        // A rectangle is its own polygon, so one loop's sum is exact but for f32 rounding
        // (measured 6.0e-8); the disk is the equal-area 24-gon (measured 9.2e-5: its
        // corners and sides cross the line where the circle does, in equal parts).
        let tolerance = match light.shape {
            AreaShape::Rectangle { .. } => 1e-6,
            _ => 1.5e-4,
        };
        let mut worst = 0.0f64;
        // Half-step offsets keep points off x = 0, where the light's centre is on the edge's
        // plane and the hard volume's answer is a tie.
        for k in 0..240 {
            let px = -3.0 + 6.0 * (k as f32 + 0.5) / 240.0;
            for pz in [-1.7f32, 0.0, 0.9] {
                let p = Vec3::new(px, 0.0, pz);
                // The hard volume's answer at the light's centre: above the half-plane?
                let centre_lit = px > 0.0;
                let got = f64::from(wedge_visibility(&wedges, p, Vec3::Y, centre_lit, &edges));
                let truth = half_plane_share(&light, px);
                worst = worst.max((got - truth).abs());
                assert!(
                    (got - truth).abs() <= tolerance,
                    "{name}: at {p}: wedges {got}, closed form {truth}"
                );
            }
        }
        eprintln!("{name}: wedges within {worst:.2e} of the closed form");
    }
}

// --- Ambient occlusion ------------------------------------------------------------------

/// A vertical quad in the plane x = 0 over `y ∈ [0, h]`, `z ∈ [z0, z1]`.
fn wall_x(h: f32, z0: f32, z1: f32) -> Vec<[Vec3; 3]> {
    let v = |y, z| Vec3::new(0.0, y, z);
    vec![
        [v(0.0, z0), v(h, z0), v(h, z1)],
        [v(0.0, z0), v(h, z1), v(0.0, z1)],
    ]
}

/// A vertical quad in the plane z = 0 over `y ∈ [0, h]`, `x ∈ [x0, x1]`.
fn wall_z(h: f32, x0: f32, x1: f32) -> Vec<[Vec3; 3]> {
    let v = |x, y| Vec3::new(x, y, 0.0);
    vec![
        [v(x0, 0.0), v(x1, h), v(x0, h)],
        [v(x0, 0.0), v(x1, 0.0), v(x1, h)],
    ]
}

/// The AO reference at `p` (normal +y) from 4096 rays, as `(ao, σ)`.
fn ao_at(tris: &[[Vec3; 3]], p: Vec3, max_distance: f32, seed: u64) -> (f64, f64) {
    let bvh = SceneBvh::from_triangles(tris).unwrap();
    let (ao, sigma) = ambient_occlusion(&bvh, p, Vec3::Y, max_distance, 4096, seed);
    (f64::from(ao), f64::from(sigma))
}

fn assert_near(what: &str, got: (f64, f64), truth: f64, geometry: f64) {
    let (ao, sigma) = got;
    // The reference's σ is 0 where every ray agrees; the binomial bound covers that.
    let sigma = sigma.max((truth * (1.0 - truth) / 4096.0).sqrt());
    eprintln!("{what}: reference {ao:.4} ± {sigma:.4}, closed form {truth:.4}");
    assert!(
        (ao - truth).abs() <= 4.0 * sigma + geometry,
        "{what}: reference {ao} ± {sigma}, closed form {truth}"
    );
}

#[test]
fn ao_at_the_foot_of_a_wall_is_a_circular_segment() {
    // A cosine-weighted ray leaves a floor point as a uniform point (x, y) of the unit disk
    // (Malley), x toward the wall. From distance a to the wall it meets the wall after
    // a / x, so within max distance D exactly where x > a / D: AO = the disk's share
    // beyond a / D. The wall (100 m high and wide) holds every hit within D.
    let wall = wall_x(100.0, -100.0, 100.0);
    for (a, d) in [(0.25f32, 1.0f32), (0.5, 1.0), (0.9, 1.0), (0.01, 1000.0)] {
        let got = ao_at(&wall, Vec3::new(-a, 0.0, 0.0), d, 21);
        let truth = disk_share_beyond(f64::from(a / d));
        assert_near(&format!("wall at {a} m, D = {d} m"), got, truth, 1e-3);
    }
}

/// The share of the unit disk where `x > c1` and `y > c2`: over x from c1 to the top
/// `√(1 - c2²)`, the height `√(1 - x²) - c2`, whose integral is `F(x) - c2 x` with
/// `F(x) = (x √(1 - x²) + asin x) / 2`.
fn disk_share_beyond_both(c1: f64, c2: f64) -> f64 {
    let top = (1.0 - c2 * c2).max(0.0).sqrt();
    if c1 >= top {
        return 0.0;
    }
    let f = |x: f64| 0.5 * (x * (1.0 - x * x).max(0.0).sqrt() + x.asin());
    (f(top) - f(c1) - c2 * (top - c1)) / std::f64::consts::PI
}

#[test]
fn ao_in_a_right_angled_corner_is_the_union_of_two_segments() {
    // Walls x = 0 (over z ≤ 0) and z = 0 (over x ≤ 0) meet in a corner; from (-a, 0, -b) a
    // ray is blocked within D exactly where its disk point has x > a / D or y > b / D (a ray
    // that reaches the plane x = 0 beyond the corner crossed the other wall before). AO =
    // share(x > a/D) + share(y > b/D) - share(both); at the corner itself, 3/4.
    let mut corner = wall_x(100.0, -100.0, 0.0);
    corner.extend(wall_z(100.0, -100.0, 0.0));
    for (a, b, d) in [
        (0.3f32, 0.3f32, 1.0f32),
        (0.2, 0.6, 1.0),
        (0.01, 0.01, 1000.0),
    ] {
        let got = ao_at(&corner, Vec3::new(-a, 0.0, -b), d, 22);
        let (c1, c2) = (f64::from(a / d), f64::from(b / d));
        let truth = disk_share_beyond(c1) + disk_share_beyond(c2) - disk_share_beyond_both(c1, c2);
        assert_near(
            &format!("corner at ({a}, {b}) m, D = {d} m"),
            got,
            truth,
            1e-3,
        );
    }
    assert!((disk_share_beyond_both(0.0, 0.0) - 0.25).abs() < 1e-9);
}

/// The upper hemisphere of radius `r` around the origin, open where the angle from +y is
/// below `hole`: rings from `hole` to the horizon, `segments` around.
fn dome_with_a_hole(r: f32, hole: f32, rings: u32, segments: u32) -> Vec<[Vec3; 3]> {
    let point = |i: u32, j: u32| {
        let theta = hole + (std::f32::consts::FRAC_PI_2 - hole) * i as f32 / rings as f32;
        let phi = std::f32::consts::TAU * j as f32 / segments as f32;
        Vec3::new(
            theta.sin() * phi.cos(),
            theta.cos(),
            theta.sin() * phi.sin(),
        ) * r
    };
    let mut out = Vec::new();
    for i in 0..rings {
        for j in 0..segments {
            let (a, b) = (point(i, j), point(i, j + 1));
            let (c, d) = (point(i + 1, j + 1), point(i + 1, j));
            out.push([a, b, c]);
            out.push([a, c, d]);
        }
    }
    out
}

#[test]
fn ao_under_a_dome_with_a_hole_is_cos_squared_of_the_hole() {
    // From the dome's centre every ray meets the dome (radius 1 < D) except those within
    // the hole's half angle α of the zenith; cosine-weighted, those are sin²α of the
    // hemisphere, so AO = cos²α. The hole's rim is a 512-gon inscribed in its circle, which
    // narrows it by (π/512)²/2 ≈ 2e-5 of its width.
    for deg in [20.0f32, 45.0, 70.0] {
        let alpha = deg.to_radians();
        let dome = dome_with_a_hole(1.0, alpha, 32, 512);
        let got = ao_at(&dome, Vec3::ZERO, 10.0, 23);
        let truth = f64::from(alpha.cos()).powi(2);
        assert_near(&format!("hole of {deg}°"), got, truth, 1e-3);
    }
}

// --- Baked AO against another estimator -------------------------------------------------

/// xorshift64*, a generator the reference does not use.
struct XorShift(u64);

impl XorShift {
    fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// AO at `p` (unit normal `n`) from `rays` directions uniform over the hemisphere, each
/// weighted by `2 cos θ` (cosine-weighted AO = ∫ V cos θ dω / π, and a uniform direction
/// has density 1 / 2π): another sampling of the same integral than the reference's
/// cosine-weighted strata. Returns `(ao, σ)`.
fn uniform_hemisphere_ao(
    bvh: &SceneBvh,
    p: Vec3,
    n: Vec3,
    max_distance: f32,
    rays: u32,
    rng: &mut XorShift,
) -> (f64, f64) {
    let t = n.any_orthonormal_vector();
    let b = n.cross(t);
    let origin = p + n * (1e-4 * bvh.scale().max(1e-3));
    let (mut s, mut s2) = (0.0f64, 0.0f64);
    for _ in 0..rays {
        let z = rng.next_f64();
        let phi = std::f64::consts::TAU * rng.next_f64();
        let r = (1.0 - z * z).max(0.0).sqrt();
        let d = t * (r * phi.cos()) as f32 + b * (r * phi.sin()) as f32 + n * z as f32;
        let v = if bvh.occluded(origin, d, 0.0, max_distance) {
            2.0 * z
        } else {
            0.0
        };
        s += v;
        s2 += v * v;
    }
    let k = f64::from(rays);
    let mean = s / k;
    let var = (s2 / k - mean * mean).max(0.0) / (k - 1.0);
    (mean, var.sqrt())
}

#[test]
fn baked_vertex_ao_agrees_with_an_independently_sampled_estimate() {
    // A torus whose inner side sees the far side of its own ring within 1 m.
    let torus = gnomon_geometry::procedural::torus(1.0, 0.4, 24, 12).unwrap();
    let bvh = SceneBvh::from_triangles(&tris(&torus)).unwrap();
    let (rays, max_distance) = (1024u32, 1.0f32);
    let baked = bake_vertex_ao(&torus, &bvh, rays, max_distance, 5, &|_| {});
    let mut normals = vec![Vec3::ZERO; torus.vertex_count()];
    for t in torus.triangles() {
        let [a, b, c] = t.map(|i| torus.positions()[i as usize]);
        for &i in t {
            normals[i as usize] += (b - a).cross(c - a);
        }
    }
    let mut rng = XorShift(0x9E37_79B9_7F4A_7C15);
    let (mut beyond, mut occluded, mut sum_diff, mut sum_var) = (0usize, 0usize, 0.0, 0.0);
    let n = torus.vertex_count();
    for v in 0..n {
        let (ours, sigma) = uniform_hemisphere_ao(
            &bvh,
            torus.positions()[v],
            normals[v].normalize(),
            max_distance,
            4096,
            &mut rng,
        );
        let b = f64::from(baked[v]);
        // The bake's own error is at most the binomial one of its rays.
        let sigma_bake = (b * (1.0 - b) / f64::from(rays)).sqrt();
        let var = sigma * sigma + sigma_bake * sigma_bake;
        let allowed = 4.0 * var.sqrt() + 1.0 / f64::from(rays);
        sum_var += var;
        beyond += usize::from((b - ours).abs() > allowed);
        occluded += usize::from(ours > 0.05);
        sum_diff += b - ours;
    }
    eprintln!(
        "torus: {n} vertices, {occluded} occluded, {beyond} beyond 4σ, mean difference {:.5}",
        sum_diff / n as f64
    );
    // Measured: 72 of the 288 vertices (the inner quarter of the tube) above 0.05.
    assert!(occluded >= 48, "{occluded} of {n} vertices occluded");
    // 4σ: the chance of one vertex beyond is about 6e-5, so none of these few hundred.
    assert_eq!(beyond, 0, "{beyond} of {n} vertices beyond 4σ");
    // And no bias between the two: the mean difference (measured -0.00031) within 4σ of
    // the mean.
    let sigma_mean = sum_var.sqrt() / n as f64;
    assert!(
        (sum_diff / n as f64).abs() <= 4.0 * sigma_mean,
        "mean difference {}, σ of the mean {sigma_mean}",
        sum_diff / n as f64
    );
}
