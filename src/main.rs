//! The `gnomon` command.

use clap::{Parser, Subcommand};
use gnomon::{check, volume};
use gnomon_geometry::silhouette::Caster;
use gnomon_geometry::{MeshReport, ReportOptions, write_obj};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser, Debug)]
#[command(
    name = "gnomon",
    version,
    about = "Real-time shadows, measured against ray-traced ground truth"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

// Parsed once per run: the size of the largest variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand, Debug)]
enum Command {
    /// The main job, also what `gnomon` with no command runs: render the scene with every
    /// technique and its CPU reference, and write OUT/index.html (each technique beside the
    /// reference, with its error and its cost), OUT/report.json and OUT/report.md.
    Showcase {
        /// The measured pictures' size, WxH.
        #[arg(long, default_value = "256x192")]
        size: String,
        /// A scene file (TOML); the built-in scene when absent. Rows that need the built-in
        /// scene (its point and spot lights, its ground plane) are listed as not run.
        #[arg(long)]
        scene: Option<PathBuf>,
        /// Only these technique families, comma-separated (the no-shadow frame is still
        /// timed, as the baseline).
        #[arg(long, value_enum, value_delimiter = ',')]
        techniques: Option<Vec<gnomon::technique::TechniqueName>>,
        /// The output directory.
        #[arg(short, long, default_value = "out")]
        out: PathBuf,
        /// One timed frame per row at 640x360 and 16 spp references: for a quick look.
        #[arg(long)]
        quick: bool,
    },
    /// Report a mesh's topology: manifoldness, orientation, components, Euler characteristic,
    /// boundary loops, degenerate faces.
    Check {
        /// The OBJ file.
        file: PathBuf,
        /// Weld vertices within this distance first (0 welds identical positions only).
        #[arg(long, value_name = "EPS")]
        weld: Option<f32>,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Print the aliasing table: screen pixels per shadow-map texel for uniform, focused,
    /// warped (PSM, LiSPSM, TSM) and cascaded maps over a grazing ground plane.
    Aliasing {
        /// Shadow map resolution.
        #[arg(long, default_value_t = 2048)]
        resolution: u32,
        /// Screen size, WxH.
        #[arg(long, default_value = "512x384")]
        size: String,
        /// Sample every N pixels.
        #[arg(long, default_value_t = 2)]
        step: u32,
    },
    /// Render a ray-traced reference image of the built-in scene: hard visibility of the
    /// sun (or `hard-point` / `hard-spot` for the point or spot light), soft visibility of the area light,
    /// ambient occlusion, or the sky light that SSDO estimates (`sky`: directional occlusion
    /// of the default sky; `sky-bounce`: plus one bounce of the sun). Writes
    /// DIR/QUANTITY.png and DIR/QUANTITY.raw.
    Reference {
        /// A scene file (TOML, see the README); the built-in scene when absent.
        #[arg(long)]
        scene: Option<PathBuf>,
        /// hard, hard-point, hard-spot, soft, ao, sky or sky-bounce.
        #[arg(long, default_value = "hard")]
        quantity: String,
        /// The view: grazing (default), overview or light-facing.
        #[arg(long)]
        view: Option<String>,
        /// Image size, WxH.
        #[arg(long, default_value = "512x384")]
        size: String,
        /// Samples per pixel (soft and ao).
        #[arg(long, default_value_t = 256)]
        spp: u32,
        /// AO and sky maximum distance, world units.
        #[arg(long, default_value_t = 2.0)]
        ao_distance: f32,
        /// Output directory.
        #[arg(short, long, default_value = "out")]
        output: PathBuf,
    },
    /// Render a technique on the GPU: the shaded picture (ambient in shadow, Blinn-Phong
    /// when lit) as a PNG, optionally the main light's raw visibility, and the visibility's
    /// error against the CPU reference of the same pixels.
    Render {
        /// A scene file (TOML); the built-in scene with the sun when absent.
        #[arg(long)]
        scene: Option<PathBuf>,
        /// The view.
        #[arg(long)]
        view: Option<String>,
        /// The technique. The shadow-map options apply to shadow-map, the volume options
        /// to stencil-volume.
        #[arg(long, value_enum, default_value = "shadow-map")]
        technique: gnomon::technique::TechniqueName,
        /// The shadow-map options.
        #[command(flatten)]
        shadow_map: gnomon::technique::ShadowMapArgs,
        /// The stencil-volume options.
        #[command(flatten)]
        volumes: gnomon::technique::VolumeArgs,
        /// The soft-shadow options (pcss, accumulation).
        #[command(flatten)]
        soft: gnomon::soft::SoftArgs,
        /// The ambient-occlusion options (ssao, gtao, baked-ao).
        #[command(flatten)]
        ao: gnomon::ao::AoArgs,
        /// Shade deferred: a G-buffer, then one full-screen lighting pass (any technique).
        #[arg(long)]
        deferred: bool,
        /// Time this many frames (after an untimed one) and print each pass's median time.
        #[arg(long, default_value_t = 1)]
        frames: u32,
        /// The built-in scene's main light: sun, point (a cube map), spot (one
        /// perspective map) or area (a disk, for pcf, pcss and accumulation). Ignored with
        /// --scene.
        #[arg(long, default_value = "sun")]
        light: String,
        /// Image size, WxH.
        #[arg(long, default_value = "512x384")]
        size: String,
        /// The PNG to write.
        #[arg(short, long, default_value = "out/render.png")]
        output: PathBuf,
        /// Also write the visibility as a raw image.
        #[arg(long)]
        visibility: Option<PathBuf>,
    },
    /// Bake per-vertex ambient occlusion of a mesh by ray casting, written as PLY (an `ao`
    /// property and grey colours) or as OBJ with vertex colours.
    BakeAo {
        /// The OBJ file.
        file: PathBuf,
        /// Rays per vertex.
        #[arg(long, default_value_t = 256)]
        rays: u32,
        /// Occluders further than this count as open, in bounding-box diagonals.
        #[arg(long, default_value_t = 0.25)]
        distance: f32,
        /// Weld vertices within this distance first (0 welds identical positions only).
        #[arg(long, value_name = "EPS")]
        weld: Option<f32>,
        /// Output file (.ply or .obj).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Compare two raw images over the first one's receiver pixels: hard-shadow mismatch
    /// (all, and away from boundaries), false shadow and false lit counts; MAE, RMSE and the
    /// 99th percentile for continuous values.
    Compare {
        /// The reference.
        reference: PathBuf,
        /// The image to judge.
        test: PathBuf,
        /// Boundary distance in pixels for the "away from boundaries" count.
        #[arg(long, default_value_t = 2)]
        k: u32,
        /// Write an error heat map PNG here.
        #[arg(long)]
        heat_map: Option<PathBuf>,
    },
    /// Build a mesh's shadow volume for one light, write it as OBJ (far vertices pushed to
    /// a finite distance for viewing) and print silhouette and volume statistics.
    Volume {
        /// The OBJ file.
        file: PathBuf,
        /// The light: x,y,z for a point light, or x,y,z,0 for a direction toward the light.
        #[arg(long, value_name = "X,Y,Z[,W]", allow_hyphen_values = true)]
        light: String,
        /// What to do with holes and edges with 3+ faces: cap, doom or reject.
        #[arg(long, default_value = "cap")]
        policy: String,
        /// Weld vertices within this distance first (0 welds identical positions only).
        #[arg(long, value_name = "EPS")]
        weld: Option<f32>,
        /// How far to push the far vertices in the OBJ, in bounding-box diagonals.
        #[arg(long, default_value_t = 2.0)]
        view_distance: f32,
        /// Where to write the volume.
        #[arg(short, long, value_name = "OUT.obj")]
        output: PathBuf,
    },
    /// Benchmarks people run: `gnomon bench silhouettes [FILE.obj ...]`.
    Bench {
        #[command(subcommand)]
        what: BenchCommand,
    },
    /// Put a procedural torus knot of about N triangles through the whole CPU pipeline
    /// (validation, adjacency, report, caster, silhouettes, volume) and print the heap each
    /// stage keeps, its peak while building, and its time.
    Scale {
        /// About how many triangles (from 1000 to 200 million).
        #[arg(long, default_value_t = 10_000_000)]
        triangles: usize,
    },
}

/// What `gnomon bench` measures.
#[derive(Debug, Subcommand)]
enum BenchCommand {
    /// Silhouette extraction: every CPU extractor (naive, linear, parallel, hierarchical,
    /// incremental), the engine-style edge-list loop as a peer, the extrusion, and two
    /// limits (the bandwidth probe, the cheapest per-face classification), per mesh, light
    /// kind and light path (random, orbit, drift). Checks first that every exact extractor
    /// gives the same edges. Prints a Markdown table and writes log-log plots (SVG).
    Silhouettes {
        /// OBJ files; the procedural suite (torus knots 10 k to 1 M, icospheres 20 k to
        /// 1.3 M triangles) when none.
        files: Vec<PathBuf>,
        /// Add the 4 M and 5.2 M meshes to the procedural suite.
        #[arg(long)]
        big: bool,
        /// Milliseconds to spend per method, mesh and path (about).
        #[arg(long, default_value_t = 40)]
        budget_ms: u64,
        /// Where the plots (and silhouettes.json) go.
        #[arg(long, default_value = "out/bench")]
        out: PathBuf,
        /// Also write OUT/silhouettes.json, and print the JSON instead of the table.
        #[arg(long)]
        json: bool,
    },
}

/// Counts heap bytes for `gnomon scale`; otherwise the system allocator.
#[global_allocator]
static HEAP: gnomon::memory::CountingAllocator = gnomon::memory::CountingAllocator::new();

/// Lavapipe (Mesa 22.3) tries a Wayland connection while wgpu creates its Vulkan instance,
/// and libwayland prints "error: XDG_RUNTIME_DIR is invalid or not set in the environment."
/// twice when that variable is unset or relative, which a headless user cannot act on.
/// Where it is unset or relative, point it at the temporary directory: the connection
/// attempt then fails quietly (no compositor socket there), and nothing else this program
/// runs reads the variable. A desktop session's own value is left alone.
fn quiet_window_system_probes() {
    let valid = std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| Path::new(&d).is_absolute());
    if !valid {
        // SAFETY: called first thing in `main`, before any other thread exists, so no
        // thread can read the environment while it changes.
        #[allow(unsafe_code)]
        unsafe {
            std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
        }
    }
}

fn main() -> ExitCode {
    quiet_window_system_probes();
    let cli = Cli::parse();
    match cli.command {
        None => showcase(&gnomon::report::measure::Options::default()),
        Some(Command::Showcase {
            size,
            scene,
            techniques,
            out,
            quick,
        }) => {
            let Some(size) = parse_size(&size) else {
                return usage(&format!(
                    "--size {size:?} is not WxH with positive integers"
                ));
            };
            let mut options = gnomon::report::measure::Options {
                size,
                scene,
                techniques,
                out,
                ..gnomon::report::measure::Options::default()
            };
            if quick {
                options = options.quick();
            }
            showcase(&options)
        }
        Some(Command::Check { file, weld, json }) => {
            if let Some(d) = weld.filter(|d| !(d.is_finite() && *d >= 0.0)) {
                eprintln!("gnomon: --weld {d} is not a finite non-negative distance");
                return ExitCode::from(2);
            }
            let started = Instant::now();
            let import = match check::load(&file, weld) {
                Ok(i) => i,
                Err(e) => {
                    eprintln!("gnomon: {}: {e}", file.display());
                    return ExitCode::FAILURE;
                }
            };
            let report = check::analyse(&import);
            if json {
                println!("{:#}", check::report_json(&import, &report));
            } else {
                println!("{}", file.display());
                for w in &import.warnings {
                    println!("warning: {w}");
                }
                if import.welded_vertices > 0 || import.dropped_faces > 0 {
                    println!(
                        "welded: {} vertices merged, {} collapsed faces dropped",
                        import.welded_vertices, import.dropped_faces
                    );
                }
                print!("{report}");
                println!("time: {:.1} ms", started.elapsed().as_secs_f64() * 1e3);
            }
            ExitCode::SUCCESS
        }
        Some(Command::Volume {
            file,
            light,
            policy,
            weld,
            view_distance,
            output,
        }) => volume(&file, &light, &policy, weld, view_distance, &output),
        Some(Command::Reference {
            scene,
            quantity,
            view,
            size,
            spp,
            ao_distance,
            output,
        }) => {
            let Some(size) = parse_size(&size) else {
                return usage(&format!(
                    "--size {size:?} is not WxH with positive integers"
                ));
            };
            if spp == 0 || !(ao_distance.is_finite() && ao_distance > 0.0) {
                return usage("--spp and --ao-distance must be positive");
            }
            let (name, q, light) = match gnomon::reference::parse_quantity(&quantity, ao_distance) {
                Ok(x) => x,
                Err(e) => return usage(&e),
            };
            let scene = match scene {
                Some(path) => match gnomon::scene_file::load_scene_with_warnings(&path) {
                    Ok((s, warnings)) => {
                        for w in warnings {
                            eprintln!("gnomon: {}: warning: {w}", path.display());
                        }
                        s
                    }
                    Err(e) => return failure(&e),
                },
                None => gnomon::builtin::scene(light),
            };
            match gnomon::reference::run(
                name,
                q,
                &scene,
                view.as_deref(),
                size,
                spp,
                Some(&output),
                true,
            ) {
                Ok(r) => {
                    println!(
                        "{}: {}x{}, {} spp, {:.2} s, {:.2} Mrays/s, mean standard error {:.4} over {} receiver pixels; wrote {}",
                        r.name,
                        size.0,
                        size.1,
                        spp,
                        r.seconds,
                        r.rays as f64 / r.seconds / 1e6,
                        r.mean_std_error,
                        r.receivers,
                        output.join(format!("{name}.png")).display()
                    );
                    ExitCode::SUCCESS
                }
                Err(e) => failure(&e),
            }
        }
        Some(Command::Render {
            scene,
            view,
            technique,
            shadow_map,
            volumes,
            soft,
            ao,
            deferred,
            frames,
            light,
            size,
            output,
            visibility,
        }) => {
            let Some(size) = parse_size(&size) else {
                return usage(&format!(
                    "--size {size:?} is not WxH with positive integers"
                ));
            };
            // A G-buffer channel is a debug view of any technique's frame.
            let gbuffer_channel = match shadow_map.debug.as_str() {
                "gbuffer-depth" => Some(gnomon::gpu::GBufferChannel::Depth),
                "gbuffer-normal" => Some(gnomon::gpu::GBufferChannel::Normal),
                "gbuffer-albedo" => Some(gnomon::gpu::GBufferChannel::Albedo),
                _ => None,
            };
            let overdraw = shadow_map.debug == "overdraw";
            if overdraw && technique != gnomon::technique::TechniqueName::StencilVolume {
                return usage("--debug overdraw is a view of --technique stencil-volume");
            }
            let mut shadow_map = shadow_map;
            if gbuffer_channel.is_some() || overdraw {
                shadow_map.debug = "visibility".into();
            }
            let settings = match gnomon::technique::shadow_map_settings(&shadow_map) {
                Ok(s) => s,
                Err(e) => return usage(&e),
            };
            let volume_settings = match gnomon::technique::volume_settings(&volumes) {
                Ok(s) => s,
                Err(e) => return usage(&e),
            };
            let scene = match scene {
                Some(path) => match gnomon::scene_file::load_scene_with_warnings(&path) {
                    Ok((s, warnings)) => {
                        for w in warnings {
                            eprintln!("gnomon: {}: warning: {w}", path.display());
                        }
                        s
                    }
                    Err(e) => return failure(&e),
                },
                None => gnomon::builtin::scene(match light.as_str() {
                    "sun" => gnomon::builtin::MainLight::Sun,
                    "point" => gnomon::builtin::MainLight::Point,
                    "spot" => gnomon::builtin::MainLight::Spot,
                    "area" => gnomon::builtin::MainLight::Area,
                    other => {
                        return usage(&format!(
                            "--light {other:?} is not one of sun, point, spot, area"
                        ));
                    }
                }),
            };
            let soft_kind = match technique {
                gnomon::technique::TechniqueName::Pcf => Some(gnomon::soft::SoftKind::Pcf(
                    if shadow_map.kernel.is_none() {
                        gnomon::gpu::Filter::Box { size: 9 }
                    } else {
                        settings.filter
                    },
                )),
                gnomon::technique::TechniqueName::Pcss => {
                    Some(gnomon::soft::SoftKind::Pcss(soft.light_size))
                }
                gnomon::technique::TechniqueName::Vsm => Some(gnomon::soft::SoftKind::Vsm {
                    blur: soft.vsm_blur,
                    bleed: soft.bleed,
                }),
                gnomon::technique::TechniqueName::ContactHardening => {
                    Some(gnomon::soft::SoftKind::ContactHardening(soft.light_size))
                }
                gnomon::technique::TechniqueName::Backprojection => {
                    Some(gnomon::soft::SoftKind::Backprojection { grid: soft.grid })
                }
                gnomon::technique::TechniqueName::Evsm => Some(gnomon::soft::SoftKind::Evsm {
                    blur: soft.vsm_blur,
                    bleed: soft.bleed,
                }),
                gnomon::technique::TechniqueName::PenumbraWedges => Some(
                    gnomon::soft::SoftKind::PenumbraWedges(gnomon::gpu::PenumbraWedgeSettings {
                        volumes: volume_settings,
                        ..gnomon::gpu::PenumbraWedgeSettings::default()
                    }),
                ),
                gnomon::technique::TechniqueName::Smoothies => Some(
                    gnomon::soft::SoftKind::Smoothies(gnomon::gpu::SmoothieSettings::default()),
                ),
                gnomon::technique::TechniqueName::Accumulation => {
                    Some(gnomon::soft::SoftKind::Accumulation {
                        samples: soft.samples,
                        sample: soft.sample_technique,
                    })
                }
                _ => None,
            };
            if let Some(channel) = gbuffer_channel {
                return gbuffer_view(&scene, view.as_deref(), size, channel, &output);
            }
            if overdraw {
                return overdraw_view(&scene, view.as_deref(), size, &volume_settings, &output);
            }
            render_gpu(
                &scene,
                view.as_deref(),
                size,
                technique,
                &settings,
                &volume_settings,
                soft_kind.as_ref(),
                &ao,
                (deferred, frames),
                &output,
                visibility.as_deref(),
            )
        }
        Some(Command::BakeAo {
            file,
            rays,
            distance,
            weld,
            output,
        }) => bake(&file, rays, distance, weld, &output),
        Some(Command::Compare {
            reference,
            test,
            k,
            heat_map,
        }) => compare(&reference, &test, k, heat_map.as_deref()),
        Some(Command::Bench {
            what:
                BenchCommand::Silhouettes {
                    files,
                    big,
                    budget_ms,
                    out,
                    json,
                },
        }) => {
            if budget_ms == 0 || budget_ms > 60_000 {
                return usage("--budget-ms must be between 1 and 60000");
            }
            let options = gnomon::bench::BenchOptions {
                files,
                big,
                budget: budget_ms as f64 / 1000.0,
                out,
                json,
            };
            match gnomon::bench::run(&options) {
                Ok((rows, table, written)) => {
                    if json {
                        match serde_json::to_string_pretty(&rows) {
                            Ok(text) => println!("{text}"),
                            Err(e) => return failure(&e.to_string()),
                        }
                    } else {
                        print!("{table}");
                    }
                    for path in written {
                        eprintln!("wrote {}", path.display());
                    }
                    ExitCode::SUCCESS
                }
                Err(e) => failure(&e),
            }
        }
        Some(Command::Scale { triangles }) => {
            if !(1000..=200_000_000).contains(&triangles) {
                return usage("--triangles must be between 1000 and 200000000");
            }
            match gnomon::scale::run(triangles, &HEAP) {
                Ok(report) => {
                    println!("{report}");
                    ExitCode::SUCCESS
                }
                Err(e) => failure(&e),
            }
        }
        Some(Command::Aliasing {
            resolution,
            size,
            step,
        }) => {
            let Some((w, h)) = parse_size(&size) else {
                return usage(&format!(
                    "--size {size:?} is not WxH with positive integers"
                ));
            };
            if resolution == 0 || step == 0 {
                return usage("--resolution and --step must be positive");
            }
            print!(
                "{}",
                gnomon::aliasing::markdown(gnomon::aliasing::Setup {
                    resolution,
                    size: (w, h),
                    step,
                })
            );
            ExitCode::SUCCESS
        }
    }
}

fn volume(
    file: &Path,
    light: &str,
    policy: &str,
    weld: Option<f32>,
    view_distance: f32,
    output: &Path,
) -> ExitCode {
    let light = match volume::parse_light(light) {
        Ok(l) => l,
        Err(e) => return usage(&e),
    };
    let policy = match volume::parse_policy(policy) {
        Ok(p) => p,
        Err(e) => return usage(&e),
    };
    if let Some(d) = weld.filter(|d| !(d.is_finite() && *d >= 0.0)) {
        return usage(&format!("--weld {d} is not a finite non-negative distance"));
    }
    if !(view_distance.is_finite() && view_distance > 0.0) {
        return usage(&format!("--view-distance {view_distance} is not positive"));
    }
    let import = match check::load(file, weld) {
        Ok(i) => i,
        Err(e) => return failure(&format!("{}: {e}", file.display())),
    };
    let caster = match Caster::new(&import.mesh, policy) {
        Ok(c) => c,
        Err(e) => return failure(&format!("{}: {e}", file.display())),
    };
    print!("{}\n{}", file.display(), caster.report());
    let distance = view_distance * caster.bounds().diagonal_length().max(f32::MIN_POSITIVE);
    let (stats, mesh) = match volume::build(&caster, light, distance) {
        Ok(x) => x,
        Err(e) => return failure(&format!("{}: {e}", file.display())),
    };
    print!("light: {light:?}\n{stats}");
    let written = std::fs::File::create(output).and_then(|f| {
        let mut w = std::io::BufWriter::new(f);
        write_obj(&mesh, &mut w)?;
        std::io::Write::flush(&mut w)
    });
    if let Err(e) = written {
        return failure(&format!("{}: {e}", output.display()));
    }
    println!("wrote {}", output.display());
    ExitCode::SUCCESS
}

/// The camera of `view` (the default one when `None`) at the aspect of `size`, and a GPU
/// context: what `gnomon render` draws with.
fn camera_and_gpu(
    scene: &gnomon_geometry::scene::Scene,
    view: Option<&str>,
    size: (u32, u32),
) -> Result<(gnomon_shadowmath::Camera, gnomon::gpu::GpuContext), String> {
    let v = scene
        .view(view)
        .ok_or_else(|| format!("no view {:?}", view.unwrap_or("")))?;
    let mut camera = v.camera;
    if let gnomon_shadowmath::Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = size.0 as f32 / size.1 as f32;
    }
    let gpu = gnomon::gpu::GpuContext::new_headless().map_err(|e| e.to_string())?;
    Ok((camera, gpu))
}

/// Writes an RGB picture of `size` as a PNG at `output`, making its folder.
fn write_rgb(output: &Path, size: (u32, u32), rgb: &[u8]) -> Result<(), String> {
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    gnomon::image_io::write_png(output, size.0, size.1, 3, rgb)
}

/// `gnomon render --debug gbuffer-*`: one channel of the scene's G-buffer as a PNG.
fn gbuffer_view(
    scene: &gnomon_geometry::scene::Scene,
    view: Option<&str>,
    size: (u32, u32),
    channel: gnomon::gpu::GBufferChannel,
    output: &Path,
) -> ExitCode {
    let (camera, gpu) = match camera_and_gpu(scene, view, size) {
        Ok(c) => c,
        Err(e) => return failure(&e),
    };
    let rgba = match gnomon::gpu::render_gbuffer_channel(&gpu, scene, &camera, size, channel) {
        Ok(p) => p,
        Err(e) => return failure(&e.to_string()),
    };
    let rgb: Vec<u8> = rgba
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    if let Err(e) = write_rgb(output, size, &rgb) {
        return failure(&e);
    }
    println!("adapter: {}", gpu.describe());
    println!("G-buffer {channel:?} channel; wrote {}", output.display());
    ExitCode::SUCCESS
}

/// `gnomon render --technique stencil-volume --debug overdraw`: the volumes' fragments per
/// pixel as a heat map (black 0, through red and yellow, to white at the frame's largest
/// count), and the counts.
fn overdraw_view(
    scene: &gnomon_geometry::scene::Scene,
    view: Option<&str>,
    size: (u32, u32),
    settings: &gnomon::gpu::StencilVolumeSettings,
    output: &Path,
) -> ExitCode {
    let (camera, gpu) = match camera_and_gpu(scene, view, size) {
        Ok(c) => c,
        Err(e) => return failure(&e),
    };
    let picture = match gnomon::technique::overdraw(&gpu, scene, &camera, size, settings) {
        Ok(p) => p,
        Err(e) => return failure(&e.to_string()),
    };
    if let Err(e) = write_rgb(output, size, &picture.rgb) {
        return failure(&e);
    }
    println!("adapter: {}", gpu.describe());
    println!(
        "stencil overdraw: {}; wrote {}",
        picture.summary(),
        output.display()
    );
    ExitCode::SUCCESS
}

#[allow(clippy::too_many_arguments)]
fn render_gpu(
    scene: &gnomon_geometry::scene::Scene,
    view: Option<&str>,
    size: (u32, u32),
    technique: gnomon::technique::TechniqueName,
    settings: &gnomon::gpu::ShadowMapSettings,
    volume_settings: &gnomon::gpu::StencilVolumeSettings,
    soft: Option<&gnomon::soft::SoftKind>,
    ao: &gnomon::ao::AoArgs,
    (deferred, frames): (bool, u32),
    output: &Path,
    visibility: Option<&Path>,
) -> ExitCode {
    let (camera, gpu) = match camera_and_gpu(scene, view, size) {
        Ok(c) => c,
        Err(e) => return failure(&e),
    };
    let ground = glam::Vec4::new(0.0, 1.0, 0.0, 0.0);
    // The reference of these pixels, for every technique but none.
    let reference = || {
        gnomon::technique::hard_reference(scene, &camera, size)
            .map_err(gnomon::technique::RowError::from)
    };
    use gnomon::technique::TechniqueName;
    let (frame_technique, measured) = match technique {
        TechniqueName::Pcf
        | TechniqueName::Pcss
        | TechniqueName::Accumulation
        | TechniqueName::Vsm
        | TechniqueName::Evsm
        | TechniqueName::ContactHardening
        | TechniqueName::Backprojection
        | TechniqueName::PenumbraWedges
        | TechniqueName::Smoothies => {
            let Some(kind) = soft else {
                return failure("no soft-shadow settings");
            };
            let t = match gnomon::soft::technique(kind, scene, &camera, settings) {
                Ok(t) => t,
                Err(e) => return failure(&e),
            };
            let area = matches!(
                scene.lights.first(),
                Some(gnomon_geometry::scene::SceneLight::Area(_))
            );
            let reference = if area {
                gnomon::soft::soft_reference(scene, &camera, size, 256)
            } else {
                gnomon::technique::hard_reference(scene, &camera, size)
            };
            let measured = reference
                .map_err(gnomon::technique::RowError::from)
                .and_then(|r| gnomon::soft::measure_soft(&gpu, scene, &camera, size, &t, &r))
                .map(|m| {
                    let against = if area {
                        "against the 256-spp area-light reference"
                    } else {
                        "against the hard reference"
                    };
                    // Accumulation's hard samples are 0 or 1: the per-pixel standard
                    // error follows from the mean.
                    let error = match t {
                        gnomon::gpu::Technique::Accumulation(ref a) => {
                            let n = a.side() * a.side();
                            let e: f32 = m
                                .value
                                .iter()
                                .map(|&v| gnomon::gpu::binary_standard_error(v, n))
                                .sum::<f32>()
                                / m.value.len().max(1) as f32;
                            format!("; {n} samples, mean standard error {e:.4}")
                        }
                        _ => String::new(),
                    };
                    (
                        format!("{}{error} ({against})", gnomon::soft::soft_line("soft", &m)),
                        None,
                    )
                });
            (t, Some(measured))
        }
        TechniqueName::Ssao
        | TechniqueName::Gtao
        | TechniqueName::BakedAo
        | TechniqueName::BakedTextureAo
        | TechniqueName::Ssdo => {
            let kind = match technique {
                TechniqueName::Ssao => gnomon::ao::AoKind::ssao(ao),
                TechniqueName::Gtao => gnomon::ao::AoKind::gtao(ao),
                TechniqueName::Ssdo => gnomon::ao::AoKind::ssdo(ao),
                TechniqueName::BakedTextureAo => gnomon::ao::AoKind::baked_texture(ao),
                _ => gnomon::ao::AoKind::baked(ao),
            };
            let t = kind.technique();
            let measured = gnomon::ao::ao_reference(scene, &camera, size, kind.quantity(), 256)
                .map_err(gnomon::technique::RowError::from)
                .and_then(|r| {
                    gnomon::ao::measure_ao(&gpu, scene, &camera, size, &kind, &r).map(|m| (m, r))
                })
                .and_then(|(m, r)| {
                    let line = gnomon::ao::ao_line(&kind.name(), &m);
                    let note = match kind {
                        // SSDO beside its baseline, SSAO with as many samples times the
                        // open sky, against the same reference.
                        gnomon::ao::AoKind::Ssdo(s) => {
                            let baseline = gnomon::ao::AoKind::ssdo_baseline(&s);
                            let mut b =
                                gnomon::ao::measure_ao(&gpu, scene, &camera, size, &baseline, &r)?;
                            // Measured against SSDO's reference, with or without the bounce.
                            b.quantity = kind.quantity_name();
                            Some(format!(
                                "baseline {}",
                                gnomon::ao::ao_line(&baseline.name(), &b).trim_start()
                            ))
                        }
                        // "Slow precomputation, free rendering": the bake against a frame.
                        gnomon::ao::AoKind::Baked(settings) => {
                            let started = std::time::Instant::now();
                            gnomon::gpu::bake_scene_vertex_ao(scene, &settings)
                                .map_err(gnomon::technique::RowError::from)?;
                            Some(format!(
                                "the bake took {:.3} s on the CPU",
                                started.elapsed().as_secs_f64()
                            ))
                        }
                        gnomon::ao::AoKind::BakedTexture(settings) => {
                            let started = std::time::Instant::now();
                            let (textured, _, _) =
                                gnomon::gpu::bake_scene_texture_ao(scene, &settings)
                                    .map_err(gnomon::technique::RowError::from)?;
                            Some(format!(
                                "the bake took {:.3} s on the CPU ({} instance(s) with a {}² texture, the others per vertex)",
                                started.elapsed().as_secs_f64(),
                                textured.len(),
                                settings.resolution
                            ))
                        }
                        _ => None,
                    };
                    Ok((
                        format!(
                            "{line} (against the 256-spp ray-traced {} within {})",
                            kind.quantity_name(),
                            kind.radius()
                        ),
                        note,
                    ))
                });
            (t, Some(measured))
        }
        TechniqueName::None => (gnomon::gpu::Technique::None, None),
        TechniqueName::Planar => (
            gnomon::gpu::Technique::Planar {
                receiver: 0,
                plane: ground,
            },
            Some(
                reference()
                    .and_then(|r| gnomon::technique::measure_planar(&gpu, scene, &camera, size, &r))
                    .map(|m| (gnomon::technique::planar_line("planar", &m), None)),
            ),
        ),
        TechniqueName::ProjectedTexture => (
            gnomon::gpu::Technique::ProjectedTexture {
                receivers: vec![0],
                resolution: 2048,
            },
            Some(
                reference()
                    .and_then(|r| {
                        gnomon::technique::measure_projected(&gpu, scene, &camera, size, &r)
                    })
                    .map(|m| {
                        (
                            gnomon::technique::planar_line("projected texture", &m),
                            None,
                        )
                    }),
            ),
        ),
        TechniqueName::StencilVolume | TechniqueName::StencilTwoPass => (
            if technique == TechniqueName::StencilTwoPass {
                gnomon::gpu::Technique::StencilTwoPass(*volume_settings)
            } else {
                gnomon::gpu::Technique::StencilVolume(*volume_settings)
            },
            Some(
                reference()
                    .and_then(|r| {
                        gnomon::technique::measure_stencil(
                            &gpu,
                            scene,
                            &camera,
                            size,
                            (volume_settings, technique == TechniqueName::StencilTwoPass),
                            &r,
                        )
                    })
                    .map(|(m, stats)| {
                        (
                            gnomon::technique::volume_line("stencil volumes", &m, &stats),
                            None,
                        )
                    }),
            ),
        ),
        TechniqueName::ShadowMap => (
            gnomon::gpu::Technique::ShadowMap(settings.clone()),
            Some(
                reference()
                    .and_then(|r| {
                        gnomon::technique::measure_shadow_map(
                            &gpu, scene, &camera, size, settings, &r,
                        )
                    })
                    .map(|m| {
                        let note = m
                            .image
                            .diagnostics
                            .maps
                            .iter()
                            .flatten()
                            .find_map(|m| m.diagnostics.degenerated)
                            .map(str::to_string);
                        (gnomon::technique::report_line("shadow map", &m), note)
                    }),
            ),
        ),
    };
    let (line, note) = match measured.transpose() {
        Ok(m) => m.unwrap_or_else(|| ("no shadows: everything is lit".into(), None)),
        Err(e) => return failure(&e.to_string()),
    };
    let path = if deferred {
        gnomon::gpu::ShadingPath::Deferred
    } else {
        gnomon::gpu::ShadingPath::Forward
    };
    // SSDO's bounce reads the main light's visibility: its frame has the default shadow map.
    let frame_settings = if frame_technique.writes_sky_light() {
        gnomon::gpu::FrameSettings {
            shadows: gnomon::gpu::Technique::ShadowMap(gnomon::gpu::ShadowMapSettings::default()),
            occlusion: Some(frame_technique.clone()),
            path,
        }
    } else {
        gnomon::gpu::FrameSettings::of(&frame_technique).with_path(path)
    };
    let frame =
        match gnomon::gpu::render_frame_with(&gpu, scene, &camera, size, &frame_settings, frames) {
            Ok(f) => f,
            Err(e) => return failure(&e.to_string()),
        };
    // An AO technique's picture is the sky's visibility, 1 - occlusion, in grey: what was
    // measured (in the shaded frame the sun's light hides most of it).
    let occlusion = frame.occlusion.clone();
    let value = occlusion
        .clone()
        .unwrap_or_else(|| frame.visibility.clone());
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty())
        && let Err(e) = std::fs::create_dir_all(dir)
    {
        return failure(&format!("{}: {e}", dir.display()));
    }
    let debug_view = if technique == TechniqueName::ShadowMap {
        settings.output
    } else {
        gnomon::gpu::VisibilityOutput::Visibility
    };
    let written = if let Some(o) = &occlusion {
        // SSDO's value is light already.
        let light = frame_technique.writes_sky_light();
        let grey: Vec<u8> = o
            .iter()
            .map(|v| {
                let v = v.clamp(0.0, 1.0);
                ((if light { v } else { 1.0 - v }) * 255.0).round() as u8
            })
            .collect();
        gnomon::image_io::write_png(output, size.0, size.1, 1, &grey)
    } else if debug_view == gnomon::gpu::VisibilityOutput::Visibility {
        let rgb: Vec<u8> = frame
            .colour
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        gnomon::image_io::write_png(output, size.0, size.1, 3, &rgb)
    } else {
        let rgb = gnomon::technique::debug_colours(debug_view, &value);
        gnomon::image_io::write_png(output, size.0, size.1, 3, &rgb)
    };
    if let Err(e) = written {
        return failure(&e);
    }
    if let Some(path) = visibility {
        let raw = gnomon::image_io::RawImage {
            width: size.0,
            height: size.1,
            mask: vec![true; value.len()],
            value: value.clone(),
        };
        if let Err(e) = gnomon::image_io::write_raw(path, &raw) {
            return failure(&e);
        }
    }
    println!("adapter: {}", gpu.describe());
    let passes: Vec<String> = frame
        .passes
        .iter()
        .map(|p| format!("{} {:.1}", p.name, p.seconds * 1e3))
        .collect();
    println!(
        "frame: {:.1} ms at {}x{} (median of {}; {}), ms: {}",
        frame.total_seconds() * 1e3,
        size.0,
        size.1,
        frames.max(1),
        if deferred { "deferred" } else { "forward" },
        passes.join(", ")
    );
    match debug_view {
        gnomon::gpu::VisibilityOutput::Visibility => println!("{line}"),
        gnomon::gpu::VisibilityOutput::CascadeIndex => {
            let mut counts = [0usize; gnomon::gpu::MAX_CASCADES];
            for v in value.iter().filter(|v| **v >= 1.0) {
                counts[(*v as usize - 1).min(counts.len() - 1)] += 1;
            }
            println!("pixels per cascade: {counts:?}");
        }
        gnomon::gpu::VisibilityOutput::TexelsPerPixel => {
            let mut v: Vec<f32> = value.iter().copied().filter(|v| *v > 0.0).collect();
            v.sort_by(f32::total_cmp);
            if let (Some(lo), Some(hi)) = (v.first(), v.last()) {
                println!(
                    "shadow-map texels per pixel: min {lo:.3}, median {:.3}, max {hi:.3}",
                    v[v.len() / 2]
                );
            }
        }
    }
    if let Some(d) = note {
        println!("note: {d}");
    }
    println!("wrote {}", output.display());
    ExitCode::SUCCESS
}

fn bake(file: &Path, rays: u32, distance: f32, weld: Option<f32>, output: &Path) -> ExitCode {
    if rays == 0 || !(distance.is_finite() && distance > 0.0) {
        return usage("--rays and --distance must be positive");
    }
    if let Some(d) = weld.filter(|d| !(d.is_finite() && *d >= 0.0)) {
        return usage(&format!("--weld {d} is not a finite non-negative distance"));
    }
    let import = match check::load(file, weld) {
        Ok(i) => i,
        Err(e) => return failure(&format!("{}: {e}", file.display())),
    };
    let mesh = import.mesh;
    let tris: Vec<[glam::Vec3; 3]> = mesh
        .triangles()
        .iter()
        .map(|t| t.map(|i| mesh.positions()[i as usize]))
        .collect();
    let bvh = match gnomon_geometry::bvh::SceneBvh::from_triangles(&tris) {
        Ok(b) => b,
        Err((t, v)) => {
            return failure(&format!(
                "{}: triangle {t}, corner {v}: coordinate too large for the ray tracer",
                file.display()
            ));
        }
    };
    let reach = distance * mesh.bounds().map_or(1.0, |b| b.diagonal_length());
    let bar = indicatif::ProgressBar::new(mesh.vertex_count() as u64);
    let started = Instant::now();
    let ao = gnomon_geometry::reference::bake_vertex_ao(&mesh, &bvh, rays, reach, 1, &|n| {
        bar.inc(u64::from(n));
    });
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();
    if let Err(e) = gnomon::bake::write_baked(output, &mesh, &ao) {
        return failure(&e);
    }
    let mean = ao.iter().map(|a| f64::from(*a)).sum::<f64>() / ao.len().max(1) as f64;
    println!(
        "{}: {} vertices, {rays} rays each, reach {reach:.4}, {seconds:.2} s ({:.2} Mrays/s), mean AO {mean:.4}; wrote {}",
        file.display(),
        mesh.vertex_count(),
        mesh.vertex_count() as f64 * f64::from(rays) / seconds / 1e6,
        output.display()
    );
    ExitCode::SUCCESS
}

fn compare(reference: &Path, test: &Path, k: u32, heat_map: Option<&Path>) -> ExitCode {
    use gnomon::image_io::read_raw;
    use gnomon_geometry::compare::{compare_hard, compare_soft};
    let (a, b) = match (read_raw(reference), read_raw(test)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => return failure(&e),
    };
    if (a.width, a.height) != (b.width, b.height) {
        return failure(&format!(
            "sizes differ: {}x{} and {}x{}",
            a.width, a.height, b.width, b.height
        ));
    }
    let binary = |v: &[f32]| v.iter().all(|x| *x == 0.0 || *x == 1.0);
    let soft = compare_soft(&a.value, &b.value, &a.mask);
    println!(
        "receiver pixels: {}\nMAE {:.5}, RMSE {:.5}, p99 {:.5}",
        soft.pixels, soft.mae, soft.rmse, soft.p99
    );
    if binary(&a.value) {
        let h = compare_hard(
            &a.value,
            &b.value,
            &a.mask,
            a.width as usize,
            a.height as usize,
            k,
        );
        println!(
            "hard: mismatched {} ({:.3}%), away from boundaries (k = {}) {} of {} ({:.3}%), false shadow {}, false lit {}",
            h.mismatched,
            100.0 * h.mismatch_fraction(),
            h.k,
            h.away_mismatched,
            h.away_pixels,
            100.0 * h.away_fraction(),
            h.false_shadow,
            h.false_lit
        );
    }
    if let Some(path) = heat_map {
        let rgb = gnomon::image_io::heat_map(&a.value, &b.value, &a.mask, 1.0);
        if let Err(e) = gnomon::image_io::write_png(path, a.width, a.height, 3, &rgb) {
            return failure(&e);
        }
        println!("wrote {}", path.display());
    }
    ExitCode::SUCCESS
}

fn parse_size(text: &str) -> Option<(u32, u32)> {
    let (w, h) = text.split_once(['x', 'X'])?;
    let (w, h) = (w.trim().parse().ok()?, h.trim().parse().ok()?);
    (w > 0 && h > 0 && w <= 16384 && h <= 16384).then_some((w, h))
}

fn usage(message: &str) -> ExitCode {
    eprintln!("gnomon: {message}");
    ExitCode::from(2)
}

fn failure(message: &str) -> ExitCode {
    eprintln!("gnomon: {message}");
    ExitCode::FAILURE
}

/// The main job (`gnomon` alone, or `gnomon showcase`): the scene's meshes, then every
/// technique measured against its reference and timed, written as `OUT/index.html`,
/// `OUT/report.json` and `OUT/report.md`, with a one-line-per-row summary.
fn showcase(options: &gnomon::report::measure::Options) -> ExitCode {
    let mut ok = true;
    match &options.scene {
        Some(path) => println!("gnomon: scene {}", path.display()),
        None => {
            println!("gnomon: built-in scene");
            for (name, mesh) in gnomon::builtin::meshes() {
                let r = MeshReport::new(&mesh, ReportOptions::default());
                println!(
                    "{name:>12}: {:>7} triangles, closed {}, oriented {}, genus {}",
                    r.face_count,
                    r.is_closed(),
                    r.is_oriented(),
                    r.genus().map_or("-".to_string(), |g| g.to_string())
                );
                ok &= r.is_closed() && r.is_oriented();
            }
        }
    }
    let (gpu, no_gpu) = match gnomon::gpu::GpuContext::new_headless() {
        Ok(gpu) => (Some(gpu), None),
        Err(e) => {
            println!("  skipped, no GPU rows: {e}");
            (None, Some(format!("no GPU rows: {e}")))
        }
    };
    let mut report = match gnomon::report::measure::run(gpu.as_ref(), options) {
        Ok(r) => r,
        Err(e) => return failure(&e),
    };
    report.notes.extend(no_gpu);
    println!(
        "\nreference images (CPU ray tracing, {}x{}), written to {}:",
        options.size.0,
        options.size.1,
        options.out.display()
    );
    for r in &report.references {
        println!(
            "{:>24}: {:>3} spp, {:>6.2} s, mean standard error {:.4}",
            r.name, r.spp, r.seconds, r.mean_std_error
        );
    }
    if gpu.is_some() {
        println!(
            "\nGPU techniques (main light's visibility at {}x{} against the reference; shaded frames timed at {}x{}):",
            options.size.0, options.size.1, options.timing_size.0, options.timing_size.1
        );
        print!("{}", gnomon::report::text::summary(&report));
        ok &= report.ok();
    }
    match gnomon::report::write(&report, &options.out) {
        Ok(page) => println!(
            "\nwrote {} (and report.json, report.md beside it)",
            page.display()
        ),
        Err(e) => {
            eprintln!("gnomon: {e}");
            ok = false;
        }
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `gnomon` alone runs the showcase with [`gnomon::report::measure::Options::default`];
    /// `gnomon showcase` with no flags must mean the same (tests/report.rs runs the
    /// showcase, and .ci/run runs `cargo run --release` itself).
    #[test]
    fn no_command_is_the_showcase_with_its_defaults() {
        assert!(Cli::try_parse_from(["gnomon"]).unwrap().command.is_none());
        let Some(Command::Showcase {
            size,
            scene,
            techniques,
            out,
            quick,
        }) = Cli::try_parse_from(["gnomon", "showcase"]).unwrap().command
        else {
            panic!("gnomon showcase is not the showcase");
        };
        let defaults = gnomon::report::measure::Options::default();
        assert_eq!(parse_size(&size), Some(defaults.size));
        assert_eq!(scene, defaults.scene);
        assert_eq!(techniques, defaults.techniques);
        assert_eq!(out, defaults.out);
        assert!(!quick);
    }
}
