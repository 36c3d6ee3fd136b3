//! What the report holds, as its JSON writes it: the run's setting, the meshes, the
//! references, every row's figures, cost and pictures, and the panels.

use super::Group;
pub use crate::measure::{Metrics, PlaneMetrics, SoftNumbers};
use serde::Serialize;

/// A mesh of the scene and its topology.
#[derive(Debug, Clone, Serialize)]
pub struct MeshLine {
    /// Its name.
    pub name: String,
    /// Triangles.
    pub triangles: usize,
    /// Closed (every edge has two faces).
    pub closed: bool,
    /// Consistently oriented.
    pub oriented: bool,
    /// Genus, where defined.
    pub genus: Option<u64>,
}

/// A CPU reference image.
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceLine {
    /// What it shows (`hard`, `soft`, `ao`, or `hard` of another light and view).
    pub name: String,
    /// Its picture, relative to the page.
    pub image: String,
    /// Samples per pixel.
    pub spp: u32,
    /// Wall time, seconds.
    pub seconds: f64,
    /// Mean standard error over receiver pixels.
    pub mean_std_error: f32,
}

/// One pass of a timed frame.
#[derive(Debug, Clone, Serialize)]
pub struct PassCost {
    /// The pass.
    pub name: String,
    /// Median CPU wall-clock, milliseconds (submitted and waited for alone).
    pub ms: f64,
    /// Median time between GPU timestamps, milliseconds, where the adapter has them.
    pub gpu_ms: Option<f64>,
}

/// A row's timed frame.
#[derive(Debug, Clone, Serialize)]
pub struct Cost {
    /// The frame: the sum of its passes, milliseconds.
    pub frame_ms: f64,
    /// The frame over the `none` frame of the same run.
    pub ratio_to_none: f64,
    /// Its passes.
    pub passes: Vec<PassCost>,
}

/// Whether a row has numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    /// Measured.
    Measured,
    /// The adapter cannot run it, or the scene does not suit it: the reason says which.
    Skipped,
    /// It failed: the run exits non-zero.
    Failed,
}

/// A row's pictures, relative to the page.
#[derive(Debug, Clone, Serialize)]
pub struct Images {
    /// The shaded frame.
    pub shaded: String,
    /// The main light's visibility.
    pub visibility: String,
    /// The error heat map against the reference.
    pub error: String,
    /// The reference it is compared with.
    pub reference: String,
}

/// A measured row.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Its group.
    pub group: Group,
    /// Its name.
    pub name: String,
    /// Its technique family (the `--technique` name).
    pub technique: String,
    /// The lecture's line about it.
    pub caption: String,
    /// The light (`sun`, `point` or `spot` of the built-in scene, `scene` for a file's).
    pub light: String,
    /// The view.
    pub view: String,
    /// Whether it has numbers.
    pub status: Status,
    /// Why not, for skipped and failed rows.
    pub reason: Option<String>,
    /// The hard-shadow metrics.
    pub metrics: Option<Metrics>,
    /// The soft-shadow metrics (soft rows).
    pub soft: Option<SoftNumbers>,
    /// The timed frame.
    pub cost: Option<Cost>,
    /// Technique-specific facts (for volumes: casters, culled, z-fail, edges, triangles).
    pub notes: Option<String>,
    /// The pictures.
    pub images: Option<Images>,
}

/// An extra panel of a group: a table or a debug picture.
#[derive(Debug, Clone, Serialize)]
pub struct Panel {
    /// Its group.
    pub group: Group,
    /// Its title.
    pub title: String,
    /// A Markdown table or text.
    pub text: Option<String>,
    /// A picture, relative to the page.
    pub image: Option<String>,
    /// Animated pictures (name, file relative to the page), shown side by side.
    pub animations: Vec<(String, String)>,
}

/// The whole report.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// `gnomon` and its version.
    pub generator: String,
    /// When it was made (UTC).
    pub date: String,
    /// The machine: CPU model and cores.
    pub machine: String,
    /// The adapter and backend, or why there is none.
    pub adapter: String,
    /// The adapter's capabilities, as `gnomon` prints them.
    pub capabilities: Option<String>,
    /// The scene: `built-in` or the file.
    pub scene: String,
    /// The measured pictures' size.
    pub size: (u32, u32),
    /// The timed frames' size.
    pub timing_size: (u32, u32),
    /// Timed frames per row.
    pub frames: u32,
    /// The scene's meshes (built-in scene only).
    pub meshes: Vec<MeshLine>,
    /// The CPU references.
    pub references: Vec<ReferenceLine>,
    /// The technique rows.
    pub rows: Vec<Row>,
    /// Extra panels (the aliasing table, the texel-density view, the motion sets).
    pub panels: Vec<Panel>,
    /// The "In motion" group's rows: each technique over the animation's frames.
    pub motion: Vec<MotionRow>,
    /// The motion frames' size and count, and their soft and AO references' samples.
    pub motion_setting: Option<MotionSetting>,
    /// What the report left out, and why (beside the skipped rows).
    pub notes: Vec<String>,
}

/// A measured row of the group.
#[derive(Debug, Clone, Serialize)]
pub struct MotionRow {
    /// Its set.
    pub set: String,
    /// Its name.
    pub name: String,
    /// The light.
    pub light: String,
    /// What moves.
    pub moves: String,
    /// Why it has no figures (skipped or failed), where it has none.
    pub reason: Option<String>,
    /// Whether it failed (the run then exits non-zero).
    pub failed: bool,
    /// The frames' figures.
    pub motion: Option<crate::measure::motion::Motion>,
    /// Its animated picture (technique | reference | error), relative to the page.
    pub animation: Option<String>,
}

/// How the "In motion" group was measured.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct MotionSetting {
    /// The frames' size.
    pub size: (u32, u32),
    /// Frames over the animation.
    pub frames: usize,
    /// Samples per pixel of the soft and AO references of each frame.
    pub spp: u32,
}

impl Report {
    /// Whether no row failed and the GPU part ran.
    #[must_use]
    pub fn ok(&self) -> bool {
        self.rows.iter().all(|r| r.status != Status::Failed)
            && self.motion.iter().all(|r| !r.failed)
    }
}
