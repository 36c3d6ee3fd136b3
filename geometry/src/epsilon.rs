//! Every tolerance of gnomon-geometry, named once.
//!
//! Topology decisions (zero area, facing) use exact arithmetic and need no tolerance; the
//! values here only classify near-degenerate input for reports.

/// A face whose area is below `SLIVER_RELATIVE_AREA * longest_edge²` is reported as a
/// sliver. `1e-7` is about the relative precision of `f32` (2^-23 ≈ 1.2e-7): below it the
/// face's normal is dominated by rounding.
pub const SLIVER_RELATIVE_AREA: f64 = 1e-7;

/// A boundary loop is capped (policy `CapHoles`) only when its largest distance from its
/// best-fit (Newell) plane is at most this fraction of its bounding-box diagonal. Beyond a
/// quarter the projection onto that plane folds the rim over itself for ordinary holes,
/// and the cap would cut through the surface; the triangulation also checks that the
/// projection is a simple polygon.
pub const CAP_MAX_DEVIATION_RELATIVE: f64 = 0.25;
