//! `Camera::look_at`'s input checks at their boundaries: every value just outside its range
//! is an error that names it, every value just inside is a camera (so that a check turned
//! inclusive, or one of its conditions dropped, fails here).

use glam::Vec3;
use gnomon_shadowmath::{Camera, Projection};

fn perspective(fov_y_radians: f32, aspect: f32, near: f32, far: Option<f32>) -> Projection {
    Projection::Perspective {
        fov_y_radians,
        aspect,
        near,
        far,
    }
}

fn orthographic(half_width: f32, half_height: f32, near: f32, far: f32) -> Projection {
    Projection::Orthographic {
        half_width,
        half_height,
        near,
        far,
    }
}

fn camera(eye: Vec3, target: Vec3, up: Vec3, projection: Projection) -> Result<Camera, String> {
    Camera::look_at(eye, target, up, projection).map_err(|e| e.to_string())
}

fn good() -> Projection {
    perspective(1.0, 1.5, 0.1, Some(100.0))
}

#[test]
fn each_non_finite_position_alone_is_an_error() {
    let (e, t, u) = (Vec3::new(0.0, 1.0, 5.0), Vec3::ZERO, Vec3::Y);
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let b = Vec3::new(bad, 0.0, 0.0);
        for (what, eye, target, up) in [("eye", b, t, u), ("target", e, b, u), ("up", e, t, b)] {
            let err = camera(eye, target, up, good()).expect_err(what);
            assert_eq!(
                err, "invalid camera: non-finite eye, target or up",
                "{what}"
            );
        }
    }
    assert!(camera(e, t, u, good()).is_ok());
}

#[test]
fn the_eye_on_the_target_and_up_along_the_view_are_errors() {
    let e = Vec3::new(0.0, 1.0, 5.0);
    assert_eq!(
        camera(e, e, Vec3::Y, good()).unwrap_err(),
        "invalid camera: eye and target coincide"
    );
    assert_eq!(
        camera(Vec3::Y, Vec3::ZERO, Vec3::Y, good()).unwrap_err(),
        "invalid camera: up is parallel to the view direction"
    );
}

#[test]
fn perspective_parameters_at_their_bounds() {
    let at = |p| camera(Vec3::new(0.0, 1.0, 5.0), Vec3::ZERO, Vec3::Y, p);
    let pi = std::f32::consts::PI;
    // The field of view: open at 0 and at π.
    for fov in [0.0, pi, -1.0, f32::NAN] {
        let err = at(perspective(fov, 1.5, 0.1, None)).unwrap_err();
        assert!(
            err.contains("fov_y_radians") && err.contains("outside (0, pi)"),
            "{err}"
        );
    }
    for fov in [1e-6, pi - 1e-6] {
        assert!(at(perspective(fov, 1.5, 0.1, None)).is_ok(), "{fov}");
    }
    // The aspect: positive and finite.
    for aspect in [0.0, -1.0, f32::INFINITY, f32::NAN] {
        let err = at(perspective(1.0, aspect, 0.1, None)).unwrap_err();
        assert!(err.starts_with("invalid camera: aspect"), "{aspect}: {err}");
    }
    assert!(at(perspective(1.0, 1e-6, 0.1, None)).is_ok());
    // The near plane: positive and finite.
    for near in [0.0, -0.1, f32::INFINITY, f32::NAN] {
        let err = at(perspective(1.0, 1.5, near, None)).unwrap_err();
        assert!(err.contains("must be positive"), "{near}: {err}");
    }
    assert!(at(perspective(1.0, 1.5, 1e-6, None)).is_ok());
    // The far plane: finite and past the near one; or none, at infinity.
    for far in [0.1, 0.05, f32::INFINITY, f32::NAN] {
        let err = at(perspective(1.0, 1.5, 0.1, Some(far))).unwrap_err();
        assert!(err.contains("must exceed near 0.1"), "{far}: {err}");
    }
    assert!(at(perspective(1.0, 1.5, 0.1, Some(0.1001))).is_ok());
    assert!(at(perspective(1.0, 1.5, 0.1, None)).is_ok());
}

#[test]
fn orthographic_parameters_at_their_bounds() {
    let at = |p| camera(Vec3::new(0.0, 1.0, 5.0), Vec3::ZERO, Vec3::Y, p);
    // Each half size alone: positive and finite.
    for bad in [0.0, -1.0, f32::INFINITY, f32::NAN] {
        for p in [
            orthographic(bad, 1.0, 0.0, 10.0),
            orthographic(1.0, bad, 0.0, 10.0),
        ] {
            let err = at(p).unwrap_err();
            assert!(err.contains("half sizes must be positive"), "{bad}: {err}");
        }
    }
    assert!(at(orthographic(1e-6, 1e-6, 0.0, 10.0)).is_ok());
    // Near and far: each finite alone, far past near (a box around the eye is allowed).
    for (near, far) in [
        (f32::NAN, 10.0),
        (f32::NEG_INFINITY, 10.0),
        (0.0, f32::NAN),
        (0.0, f32::INFINITY),
        (5.0, 5.0),
        (5.0, 4.0),
    ] {
        let err = at(orthographic(1.0, 1.0, near, far)).unwrap_err();
        assert!(
            err.starts_with("invalid camera: near"),
            "{near} {far}: {err}"
        );
    }
    assert!(at(orthographic(1.0, 1.0, -5.0, -4.999)).is_ok());
}
