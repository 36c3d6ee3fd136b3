//! What a technique reports beside its picture each frame ([`Diagnostics`]): the fitted
//! maps and splits, the volumes', wedges' and smoothies' counts, the samples summed.

use gnomon_shadowmath::FocusedMap;

/// What a prepared technique's last frame was, beside its picture: each field is filled by
/// the techniques it concerns and left empty by the others.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Diagnostics {
    /// Shadow maps: the fitted maps, one per cascade, part or cube face (`None` for a
    /// cascade that sees nothing of the scene: everything in it is lit).
    pub maps: Vec<Option<FocusedMap>>,
    /// Shadow maps: the split distances (view depth), `maps.len() + 1` of them for
    /// cascades; for a single map, the camera's near and far.
    pub splits: Vec<f32>,
    /// Stencil volumes (and the hard volumes of penumbra wedges).
    pub volumes: Option<VolumeStats>,
    /// Penumbra wedges.
    pub wedges: Option<WedgeStats>,
    /// Smoothies.
    pub smoothies: Option<SmoothieStats>,
    /// Accumulation: the light samples in the running sum.
    pub samples: Option<usize>,
    /// Shadow maps: whether this frame reused the last frame's depth layers (the same
    /// matrices, and casters that did not move), drawing no depth pass.
    pub map_reused: Option<bool>,
}

/// What the last frame's volumes were.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct VolumeStats {
    /// Caster instances in the scene.
    pub casters: usize,
    /// Of those, the ones CC culling left out.
    pub culled: usize,
    /// Of the drawn ones, the ones counted with z-fail.
    pub z_fail: usize,
    /// Silhouette edges, with multiplicity, over the drawn casters.
    pub silhouette_edges: usize,
    /// Volume triangles drawn (sides, and caps for z-fail).
    pub triangles: usize,
    /// Whether the silhouettes were extracted on the GPU (asked, and the adapter has
    /// compute).
    pub gpu_silhouettes: bool,
    /// GPU extraction: the faces its filter left to the CPU's exact predicate.
    pub unsure_faces: usize,
}

/// What the last frame's wedges were.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WedgeStats {
    /// Silhouette edges (one wedge each).
    pub edges: usize,
    /// Screen triangles drawn for them.
    pub triangles: usize,
    /// Wedges drawn over the whole screen, because a bound point was behind the eye.
    pub whole_screen: usize,
}

/// What the last frame's smoothies were.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SmoothieStats {
    /// Silhouette edges, over every caster.
    pub edges: usize,
    /// Smoothies drawn (edges behind the light or seen end-on have none).
    pub smoothies: usize,
    /// Their width, in the light's NDC.
    pub width: f32,
}
