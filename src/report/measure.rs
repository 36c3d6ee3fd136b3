//! Measuring the report: the CPU references, then every row (its visibility against the
//! reference, its error heat map, its shaded frame and its frame time against `none`).

pub use super::model::{
    Cost, Images, MeshLine, Metrics, Panel, PassCost, PlaneMetrics, ReferenceLine, Report, Row,
    SoftNumbers, Status,
};
use super::{Group, RowSpec, rows};
use crate::args::TechniqueName;
use crate::image_io::{file_stem, grey, hard_error_map, heat_map, write_png};
use crate::measure::motion::with_aspect;
use crate::measure::{Against, Measurement, Method, RowError, sky_visibility};
use crate::scene::builtin::MainLight;
use gnomon_geometry::reference::ReferenceImage;
use gnomon_geometry::scene::Scene;
use gnomon_geometry::{MeshReport, ReportOptions};
use gnomon_gpu::GpuContext;
use gnomon_shadowmath::Camera;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// What to measure, and where to write it.
#[derive(Debug, Clone)]
pub struct Options {
    /// The measured pictures' size, pixels (references, visibility, shaded frames).
    pub size: (u32, u32),
    /// The timed frames' size, pixels.
    pub timing_size: (u32, u32),
    /// Timed frames per row (after one untimed warm-up frame); frames slower than
    /// [`SLOW_FRAME_SECONDS`] are timed once.
    pub frames: u32,
    /// Samples per pixel of the AO reference.
    pub spp: u32,
    /// Samples per pixel of the soft-shadow reference the soft rows are measured against.
    pub soft_spp: u32,
    /// A scene file; the built-in scene when `None`.
    pub scene: Option<PathBuf>,
    /// Only these technique families (the `none` row is always timed, as the baseline).
    pub techniques: Option<Vec<TechniqueName>>,
    /// The output directory.
    pub out: PathBuf,
    /// Show progress bars (on a terminal).
    pub progress: bool,
    /// The "In motion" group's frames (built-in scene only); none when `None`.
    pub motion: Option<super::motion::MotionOptions>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            size: (256, 192),
            timing_size: (1280, 720),
            frames: 5,
            spp: 64,
            soft_spp: 1024,
            scene: None,
            techniques: None,
            out: PathBuf::from("out"),
            progress: true,
            motion: Some(super::motion::MotionOptions {
                size: (160, 120),
                frames: 24,
                spp: 16,
            }),
        }
    }
}

impl Options {
    /// `--quick`: one timed frame per row at 640×360, 16-spp AO and 256-spp soft
    /// references; 12 motion frames at 128×96 with 8-spp references.
    #[must_use]
    pub fn quick(mut self) -> Self {
        self.timing_size = (640, 360);
        self.frames = 1;
        self.spp = 16;
        self.soft_spp = 256;
        if let Some(m) = &mut self.motion {
            *m = super::motion::MotionOptions {
                size: (128, 96),
                frames: 12,
                spp: 8,
            };
        }
        self
    }
}

/// A bar over `len` steps (hidden off a terminal or when not asked for).
fn bar(progress: bool, len: usize, what: &str) -> indicatif::ProgressBar {
    let bar = if progress {
        indicatif::ProgressBar::new(len as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{prefix:>12} [{bar:30}] {pos}/{len} {msg}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(what.to_string());
    bar
}

fn machine() -> String {
    let cores = std::thread::available_parallelism().map_or(0, std::num::NonZero::get);
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines()
                .find_map(|l| l.strip_prefix("model name"))
                .map(|l| l.trim_start_matches([' ', '\t', ':']).trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    format!("{model}, {cores} cores, {}", std::env::consts::OS)
}

/// The UTC date and time of `seconds` since the Unix epoch, as `YYYY-MM-DD HH:MM UTC`.
#[must_use]
pub fn utc_date(seconds: u64) -> String {
    let days = (seconds / 86_400) as i64;
    let rem = seconds % 86_400;
    // Civil date from days since 1970-01-01 (proleptic Gregorian, 400-year eras).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60
    )
}

fn now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    utc_date(secs)
}

fn light_name(light: MainLight) -> &'static str {
    match light {
        MainLight::Sun => "sun",
        MainLight::Point => "point",
        MainLight::Spot => "spot",
        MainLight::Area => "area",
    }
}

/// The scene a row renders and the name of its light, or why the row cannot run: a scene
/// file runs the built-in sun's rows when its main light is hard and the area light's rows
/// when it is an area light; the built-in point and spot lights' rows need the built-in
/// scene.
fn row_scene(file: Option<&Scene>, light: MainLight) -> Result<(Scene, &'static str), String> {
    let Some(s) = file else {
        return Ok((crate::scene::builtin::scene(light), light_name(light)));
    };
    let area = matches!(
        s.lights.first(),
        Some(gnomon_geometry::scene::SceneLight::Area(_))
    );
    match light {
        MainLight::Sun if !area => Ok((s.clone(), "scene")),
        MainLight::Area if area => Ok((s.clone(), "scene")),
        MainLight::Sun => Err("a hard-shadow row; the scene's main light is an area light".into()),
        MainLight::Area => {
            Err("a soft-shadow row; the scene's main light is not an area light".into())
        }
        other => Err(format!(
            "the built-in scene's {} light; a scene file has its own light",
            light_name(other)
        )),
    }
}

fn write_grey(dir: &Path, file: &str, size: (u32, u32), value: &[f32]) -> Result<(), String> {
    write_png(&dir.join(file), size.0, size.1, 1, &grey(value, None))
}

/// Frames slower than this are timed once rather than `Options::frames` times.
pub const SLOW_FRAME_SECONDS: f64 = 0.4;

fn costs(frame: &gnomon_gpu::Frame, base: f64) -> Cost {
    let total = frame.total_seconds();
    Cost {
        frame_ms: 1e3 * total,
        ratio_to_none: if base > 0.0 { total / base } else { 0.0 },
        passes: frame
            .passes
            .iter()
            .map(|p| PassCost {
                name: p.name.to_string(),
                ms: 1e3 * p.seconds,
                gpu_ms: p.gpu_seconds.map(|g| 1e3 * g),
            })
            .collect(),
    }
}

/// A reference image, computed once per (light, view) and written as a PNG.
struct References<'a> {
    out: &'a Path,
    size: (u32, u32),
    file_scene: Option<&'a Scene>,
    soft_spp: u32,
    ao_spp: u32,
    cache: HashMap<(&'static str, &'static str, String), (ReferenceImage, String)>,
    lines: Vec<ReferenceLine>,
}

impl References<'_> {
    /// The reference `against` of `scene` through `camera`.
    fn get(
        &mut self,
        against: Against,
        light: &'static str,
        scene: &Scene,
        view: &str,
        camera: &Camera,
    ) -> Result<&(ReferenceImage, String), String> {
        let what = against.name();
        let key = (what, light, view.to_string());
        if !self.cache.contains_key(&key) {
            let started = std::time::Instant::now();
            let spp = match against {
                Against::Hard => 1,
                Against::Soft => self.soft_spp,
                Against::Ambient(_) => self.ao_spp,
            };
            let image = against
                .reference(scene, camera, self.size, spp)
                .map_err(|e| e.to_string())?;
            let file = format!("reference-{what}-{light}-{}.png", file_stem(view));
            // AO is shown as the sky's visibility, 1 - AO, as the rows show it.
            let shown: Vec<f32> = if what == "ao" {
                sky_visibility(&image.value)
            } else {
                image.value.clone()
            };
            write_grey(self.out, &file, self.size, &shown)?;
            self.lines.push(ReferenceLine {
                name: format!("{what}, {light}, {view}"),
                image: file.clone(),
                spp,
                seconds: started.elapsed().as_secs_f64(),
                mean_std_error: image.mean_std_error(),
            });
            self.cache.insert(key.clone(), (image, file));
        }
        Ok(&self.cache[&key])
    }
}

/// Measures the report: references, then every row. Row failures are rows with
/// [`Status::Failed`]; only setup errors (the scene file, the output directory, the
/// reference renders) are `Err`.
///
/// # Errors
/// A message naming what failed.
pub fn run(gpu: Option<&GpuContext>, options: &Options) -> Result<Report, String> {
    let out = options.out.as_path();
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let (file_scene, warnings) = match &options.scene {
        Some(path) => {
            let (scene, warnings) =
                crate::scene::file::load_scene_with_warnings(path).map_err(|e| e.to_string())?;
            (Some(scene), warnings)
        }
        None => (None, Vec::new()),
    };
    let meshes = if file_scene.is_none() {
        crate::scene::builtin::meshes()
            .into_iter()
            .map(|(name, mesh)| {
                let r = MeshReport::new(&mesh, ReportOptions::default());
                MeshLine {
                    name: name.to_string(),
                    triangles: r.face_count,
                    closed: r.is_closed(),
                    oriented: r.is_oriented(),
                    genus: r.genus(),
                }
            })
            .collect()
    } else {
        Vec::new()
    };
    let mut references = References {
        out,
        size: options.size,
        file_scene: file_scene.as_ref(),
        soft_spp: options.soft_spp,
        ao_spp: options.spp,
        cache: HashMap::new(),
        lines: Vec::new(),
    };
    // What of a glTF scene was not used: on the page, in the JSON and on the terminal.
    let notes = warnings
        .iter()
        .map(|w| format!("scene file warning: {w}"))
        .collect();
    let mut report = Report {
        generator: format!("gnomon {}", env!("CARGO_PKG_VERSION")),
        date: now(),
        machine: machine(),
        adapter: String::new(),
        capabilities: None,
        scene: options
            .scene
            .as_ref()
            .map_or("built-in".to_string(), |p| p.display().to_string()),
        size: options.size,
        timing_size: options.timing_size,
        frames: options.frames,
        meshes,
        references: Vec::new(),
        rows: Vec::new(),
        panels: Vec::new(),
        motion: Vec::new(),
        motion_setting: None,
        notes,
    };
    let Some(gpu) = gpu else {
        report.adapter = "none".into();
        report.references = references.lines;
        return Ok(report);
    };
    report.adapter = gpu.describe();
    report.capabilities = Some(gpu.capabilities().to_string());
    let base_scene = file_scene
        .clone()
        .unwrap_or_else(|| crate::scene::builtin::scene(MainLight::Sun));
    let Some(base_view) = base_scene.view(None) else {
        return Err("the scene has no view".into());
    };
    let base_camera = with_aspect(base_view.camera, options.size);
    let specs = rows(gpu, &base_scene, &base_camera);
    let row_bar = bar(options.progress, specs.len(), "techniques");
    let mut baseline = None;
    for spec in &specs {
        row_bar.set_message(spec.name.clone());
        let wanted = options
            .techniques
            .as_ref()
            .is_none_or(|t| t.contains(&TechniqueName::family(&spec.method)));
        if wanted || matches!(spec.method, Method::None) {
            let row = measure_row(gpu, spec, options, &mut references, &mut baseline);
            if wanted {
                report.rows.push(row);
            }
        }
        row_bar.inc(1);
    }
    row_bar.finish_and_clear();
    if options
        .techniques
        .as_ref()
        .is_none_or(|t| t.contains(&TechniqueName::ShadowMap))
    {
        report.panels = panels(
            gpu,
            &base_scene,
            &base_camera,
            options,
            file_scene.is_none(),
        )?;
    }
    if options
        .techniques
        .as_ref()
        .is_none_or(|t| t.contains(&TechniqueName::StencilVolume))
    {
        report
            .panels
            .extend(overdraw_panels(gpu, &base_scene, &base_camera, options)?);
    }
    if let Some(motion) = options.motion {
        if file_scene.is_some() {
            report.notes.push(
                "the In motion group plays the built-in scene's animation, so a scene file's report has none"
                    .into(),
            );
        } else {
            let specs: Vec<_> = super::motion::motion_specs()
                .into_iter()
                .filter(|s| {
                    options
                        .techniques
                        .as_ref()
                        .is_none_or(|t| t.contains(&TechniqueName::family(&s.method)))
                })
                .collect();
            let motion_bar = bar(options.progress, specs.len(), "in motion");
            let (rows, panels) =
                super::motion::measure_group(gpu, &specs, motion, out, &motion_bar);
            motion_bar.finish_and_clear();
            report.motion = rows;
            report.panels.extend(panels);
            report.motion_setting = Some(super::model::MotionSetting {
                size: motion.size,
                frames: motion.frames,
                spp: motion.spp,
            });
        }
    }
    report.references = references.lines;
    Ok(report)
}

/// The volumes group's panels: the stencil overdraw heat map (volume fragments per pixel,
/// counted on the GPU) without and with CC culling, as `gnomon render --technique
/// stencil-volume --debug overdraw [--cc]` writes it.
fn overdraw_panels(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    options: &Options,
) -> Result<Vec<Panel>, String> {
    let mut panels = Vec::new();
    for (cc_culling, file, title) in [
        (
            false,
            "overdraw-auto.png",
            "Stencil overdraw, volumes auto (black 0, white the most)",
        ),
        (
            true,
            "overdraw-cc.png",
            "Stencil overdraw, volumes auto + CC culling",
        ),
    ] {
        let settings = gnomon_gpu::StencilVolumeSettings {
            cc_culling,
            ..gnomon_gpu::StencilVolumeSettings::default()
        };
        match crate::debug_view::overdraw(gpu, scene, camera, options.size, &settings) {
            Ok(picture) => {
                write_png(
                    &options.out.join(file),
                    options.size.0,
                    options.size.1,
                    3,
                    &picture.rgb,
                )?;
                panels.push(Panel {
                    group: Group::Volumes,
                    title: title.into(),
                    text: Some(picture.summary()),
                    image: Some(file.into()),
                    animations: Vec::new(),
                });
            }
            Err(RowError::Unsupported(e)) => panels.push(Panel {
                group: Group::Volumes,
                title: title.into(),
                text: Some(format!("not rendered: {e}")),
                image: None,
                animations: Vec::new(),
            }),
            Err(RowError::Failed(e)) => return Err(e),
        }
    }
    Ok(panels)
}

/// The aliasing group's panels: the aliasing table, and the texel-density and cascade
/// debug views of the 512² four-cascade map.
fn panels(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    options: &Options,
    builtin: bool,
) -> Result<Vec<Panel>, String> {
    let mut panels = Vec::new();
    if builtin {
        panels.push(Panel {
            group: Group::AliasingFixes,
            title: "Aliasing factor: screen pixels per shadow-map texel over the ground (gnomon aliasing)".into(),
            text: Some(crate::aliasing::markdown(crate::aliasing::Setup {
                resolution: 2048,
                size: (512, 384),
                step: 4,
            })),
            image: None,
            animations: Vec::new(),
        });
    }
    for (debug, output, title) in [
        (
            "texels",
            gnomon_gpu::VisibilityOutput::TexelsPerPixel,
            "Texel density, 512², 4 cascades (blue: under one texel per pixel, red: magnified)",
        ),
        (
            "cascade",
            gnomon_gpu::VisibilityOutput::CascadeIndex,
            "Cascade index, 512², 4 cascades",
        ),
    ] {
        let mut settings = gnomon_gpu::ShadowMapSettings::default()
            .with_resolution(512)
            .with_cascades(gnomon_gpu::CascadeSettings::new(4));
        settings.output = output;
        match gnomon_gpu::render_visibility(
            gpu,
            scene,
            camera,
            options.size,
            &gnomon_gpu::Technique::ShadowMap(settings.clone()),
        ) {
            Ok(image) => {
                let rgb = crate::debug_view::debug_colours(settings.output, &image.value);
                let file = format!("debug-{debug}.png");
                write_png(
                    &options.out.join(&file),
                    options.size.0,
                    options.size.1,
                    3,
                    &rgb,
                )?;
                panels.push(Panel {
                    group: Group::AliasingFixes,
                    title: title.into(),
                    text: None,
                    image: Some(file),
                    animations: Vec::new(),
                });
            }
            Err(e) => panels.push(Panel {
                group: Group::AliasingFixes,
                title: title.into(),
                text: Some(format!("not rendered: {e}")),
                image: None,
                animations: Vec::new(),
            }),
        }
    }
    Ok(panels)
}

fn measure_row(
    gpu: &GpuContext,
    spec: &RowSpec,
    options: &Options,
    references: &mut References<'_>,
    baseline: &mut Option<f64>,
) -> Row {
    let mut row = Row {
        group: spec.group,
        name: spec.name.clone(),
        technique: clap::ValueEnum::to_possible_value(&TechniqueName::family(&spec.method))
            .map_or(String::new(), |v| v.get_name().to_string()),
        caption: spec.caption.to_string(),
        light: light_name(spec.light).to_string(),
        view: spec.view.unwrap_or("").to_string(),
        status: Status::Skipped,
        reason: None,
        metrics: None,
        soft: None,
        cost: None,
        notes: None,
        images: None,
    };
    let file_scene = references.file_scene.is_some();
    if file_scene && spec.method.needs_builtin_ground() {
        row.reason = Some("needs the built-in scene's ground plane as its receiver".into());
        return row;
    }
    let (scene, light) = match row_scene(references.file_scene, spec.light) {
        Ok(x) => x,
        Err(why) => {
            row.reason = Some(why);
            return row;
        }
    };
    row.light = light.to_string();
    let Some(view) = scene.view(spec.view) else {
        row.reason = Some(format!(
            "the scene has no view {:?}",
            spec.view.unwrap_or("")
        ));
        return row;
    };
    row.view = view.name.clone();
    let camera = with_aspect(view.camera, options.size);
    match measure_parts(
        gpu, spec, options, references, &scene, light, &view.name, &camera, baseline,
    ) {
        Ok((seen, cost, images)) => {
            row.status = Status::Measured;
            row.metrics = seen.hard;
            row.soft = seen.soft;
            row.notes = seen.notes;
            row.cost = Some(cost);
            row.images = Some(images);
        }
        Err(RowError::Unsupported(e)) => row.reason = Some(e),
        Err(RowError::Failed(e)) => {
            row.status = Status::Failed;
            row.reason = Some(e);
        }
    }
    row
}

#[allow(clippy::too_many_arguments)]
fn measure_parts(
    gpu: &GpuContext,
    spec: &RowSpec,
    options: &Options,
    references: &mut References<'_>,
    scene: &Scene,
    light: &'static str,
    view: &str,
    camera: &Camera,
    baseline: &mut Option<f64>,
) -> Result<(Measurement, Cost, Images), RowError> {
    let size = options.size;
    let soft = spec.method.is_soft() || spec.method.is_ao();
    let (reference, reference_file) =
        references.get(Against::of(&spec.method, scene), light, scene, view, camera)?;
    let reference_file = reference_file.clone();
    let seen = crate::measure::measure(gpu, scene, camera, size, &spec.method, reference)?;
    let stem = file_stem(&spec.name);
    let dir = options.out.as_path();
    let images = Images {
        shaded: format!("{stem}-shaded.png"),
        visibility: format!("{stem}-visibility.png"),
        error: format!("{stem}-error.png"),
        reference: reference_file,
    };
    if spec.method.shows_occlusion() {
        write_grey(dir, &images.visibility, size, &sky_visibility(&seen.value))?;
    } else {
        write_grey(dir, &images.visibility, size, &seen.value)?;
    }
    let heat = if soft {
        heat_map(&reference.value, &seen.value, &reference.receiver, 0.5)
    } else {
        hard_error_map(&reference.value, &seen.value, &reference.receiver)
    };
    write_png(&dir.join(&images.error), size.0, size.1, 3, &heat)?;
    let frame = spec.method.frame(scene, camera)?;
    let shaded = gnomon_gpu::render_frame_with(gpu, scene, camera, size, &frame, 1)?;
    let rgb: Vec<u8> = shaded
        .colour
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    write_png(&dir.join(&images.shaded), size.0, size.1, 3, &rgb)?;
    let wide = with_aspect(*camera, options.timing_size);
    let time = |frames| {
        gnomon_gpu::render_frame_with(gpu, scene, &wide, options.timing_size, &frame, frames)
    };
    // A frame that takes longer than SLOW_FRAME_SECONDS is timed once (after its warm-up):
    // its noise is small beside its cost, and five of them would dominate the run.
    let mut timed = time(1)?;
    if timed.total_seconds() < SLOW_FRAME_SECONDS && options.frames > 1 {
        timed = time(options.frames)?;
    }
    if matches!(spec.method, Method::None) && baseline.is_none() {
        *baseline = Some(timed.total_seconds());
    }
    let cost = costs(&timed, baseline.unwrap_or(0.0));
    Ok((seen, cost, images))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_dates_are_civil_dates() {
        assert_eq!(utc_date(0), "1970-01-01 00:00 UTC");
        // 2000-02-29 12:34 UTC, a leap day in a century leap year.
        assert_eq!(utc_date(951_827_640), "2000-02-29 12:34 UTC");
        // 2026-12-15 14:25 UTC.
        assert_eq!(utc_date(1_797_344_700), "2026-12-15 14:25 UTC");
    }

    #[test]
    fn quick_is_cheaper_in_every_knob() {
        let d = Options::default();
        let q = Options::default().quick();
        assert!(q.frames < d.frames && q.spp < d.spp);
        assert!(q.timing_size.0 * q.timing_size.1 < d.timing_size.0 * d.timing_size.1);
    }
}
