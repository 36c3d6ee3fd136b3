//! Every tolerance of gnomon-geometry, named once.
//!
//! Topology decisions (zero area, facing) use exact arithmetic and need no tolerance; the
//! values here only classify near-degenerate input for reports.

/// A face whose area is below `SLIVER_RELATIVE_AREA * longest_edge²` is reported as a
/// sliver. `1e-7` is about the relative precision of `f32` (2^-23 ≈ 1.2e-7): below it the
/// face's normal is dominated by rounding.
pub const SLIVER_RELATIVE_AREA: f64 = 1e-7;
