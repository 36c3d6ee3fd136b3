//! Cascade splits, the cascade of a depth, the blend across a seam and the errors, each at
//! its bounds (written for the survivors of the mutation run of issue 34).

use glam::Mat4;
use gnomon_shadowmath::{
    CascadeError, Cascades, SplitError, SplitScheme, cascade_blend, split_distances,
};
use gnomon_shadowmath::{FocusDiagnostics, FocusError, FocusedMap};

#[test]
fn the_range_and_the_count_at_their_bounds() {
    let u = SplitScheme::Uniform;
    for (near, far) in [
        (0.0, 10.0),
        (1.0, 1.0),
        (2.0, 1.0),
        (1.0, f32::INFINITY),
        (f32::NAN, 2.0),
    ] {
        let e = split_distances(near, far, 2, &u).unwrap_err();
        assert!(matches!(e, SplitError::BadRange { .. }), "{near} {far}");
    }
    assert!(split_distances(1.0, 1.0001, 2, &u).is_ok());
    for count in [0, 17] {
        assert_eq!(
            split_distances(1.0, 9.0, count, &u),
            Err(SplitError::BadCount { count })
        );
    }
    assert_eq!(split_distances(1.0, 9.0, 1, &u).unwrap(), [1.0, 9.0]);
    assert_eq!(split_distances(1.0, 9.0, 16, &u).unwrap().len(), 17);
}

#[test]
fn lambda_is_in_zero_to_one_with_both_ends() {
    for lambda in [-0.01, 1.01, f32::NAN] {
        assert!(matches!(
            split_distances(1.0, 100.0, 2, &SplitScheme::Practical { lambda }),
            Err(SplitError::BadLambda { .. })
        ));
    }
    // λ = 0 is the uniform split, λ = 1 the logarithmic one.
    let at = |lambda| split_distances(1.0, 100.0, 2, &SplitScheme::Practical { lambda }).unwrap();
    assert!((at(0.0)[1] - 50.5).abs() < 1e-4);
    assert!((at(1.0)[1] - 10.0).abs() < 1e-4);
}

#[test]
fn manual_splits_are_count_minus_one_increasing_distances_strictly_inside() {
    let manual = |inner: Vec<f32>| split_distances(1.0, 9.0, 3, &SplitScheme::Manual(inner));
    assert_eq!(manual(vec![2.0, 5.0]).unwrap(), [1.0, 2.0, 5.0, 9.0]);
    for bad in [
        vec![2.0],
        vec![2.0, 5.0, 6.0],
        vec![1.0, 5.0],
        vec![2.0, 9.0],
        vec![f32::NAN, 5.0],
        vec![3.0, 3.0],
        vec![5.0, 2.0],
    ] {
        assert_eq!(manual(bad.clone()), Err(SplitError::BadManual), "{bad:?}");
    }
}

#[test]
fn the_blend_fades_the_last_band_of_a_cascade_into_the_next() {
    let splits = [1.0, 2.0, 4.0, 8.0];
    // Cascade 0 spans 1..2: with a band of half, the fade runs from 1.5 to 2.
    for (depth, weight) in [(1.2, 0.0), (1.5, 0.0), (1.75, 0.5), (1.95, 0.9)] {
        let (i, w) = cascade_blend(&splits, depth, 0.5).unwrap();
        assert_eq!(i, 0, "{depth}");
        assert!((w - weight).abs() < 1e-5, "{depth}: {w}, want {weight}");
    }
    // Cascade 1 spans 2..4: a quarter band runs from 3.5.
    let (i, w) = cascade_blend(&splits, 3.75, 0.25).unwrap();
    assert_eq!(i, 1);
    assert!((w - 0.5).abs() < 1e-5, "{w}");
    // A band over 1 is the whole cascade.
    let (_, w) = cascade_blend(&splits, 1.5, 2.0).unwrap();
    assert!((w - 0.5).abs() < 1e-5, "{w}");
    // With five cascades the fourth still blends into the fifth, and the fifth does not.
    let five = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
    let (i, w) = cascade_blend(&five, 4.75, 0.5).unwrap();
    assert_eq!(i, 3);
    assert!((w - 0.5).abs() < 1e-5, "{w}");
    assert_eq!(cascade_blend(&five, 5.75, 0.5), Some((4, 0.0)));
    // No band, or the last cascade: no blend.
    assert_eq!(cascade_blend(&splits, 1.9, 0.0), Some((0, 0.0)));
    assert_eq!(cascade_blend(&splits, 7.9, 0.5), Some((2, 0.0)));
    assert_eq!(cascade_blend(&splits, 0.5, 0.5), None);
    assert_eq!(cascade_blend(&splits, 8.0, 0.5), None);
}

#[test]
fn each_depth_gets_its_cascades_map() {
    let map = |k: f32| FocusedMap {
        light_clip_from_world: Mat4::from_scale(glam::Vec3::splat(k)),
        diagnostics: FocusDiagnostics::default(),
    };
    let c = Cascades {
        splits: vec![1.0, 2.0, 4.0, 8.0],
        maps: vec![Some(map(1.0)), None, Some(map(3.0))],
    };
    assert_eq!(c.map_for_depth(1.5), Some(&map(1.0)));
    assert_eq!(c.map_for_depth(3.0), None);
    assert_eq!(c.map_for_depth(4.0), Some(&map(3.0)));
    assert_eq!(c.map_for_depth(9.0), None);
}

#[test]
fn errors_say_what_is_wrong() {
    for (e, text) in [
        (
            SplitError::BadRange {
                near: 0.0,
                far: 5.0,
            },
            "cascade range near 0, far 5 is not 0 < near < far < inf",
        ),
        (
            SplitError::BadCount { count: 17 },
            "cascade count 17 is outside 1..=16",
        ),
        (
            SplitError::BadLambda { lambda: 1.5 },
            "split lambda 1.5 is outside [0, 1]",
        ),
        (
            SplitError::BadManual,
            "manual splits must be count - 1 increasing distances inside (near, far)",
        ),
    ] {
        assert_eq!(e.to_string(), text);
        assert_eq!(CascadeError::Split(e).to_string(), text);
    }
    assert_eq!(
        CascadeError::Focus(FocusError::BadLight).to_string(),
        "light direction is zero or not finite"
    );
}
