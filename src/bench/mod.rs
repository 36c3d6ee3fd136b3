//! `gnomon bench silhouettes`: silhouette extraction as a benchmark people run on their own
//! meshes (issue 18).
//!
//! For each mesh and light path it first checks that every exact extractor gives the same
//! edges, then times each one (median over repetitions) next to three baselines measured in
//! the same run:
//! - `naive`: the textbook hash-map loop ([`NaiveSilhouette`]);
//! - `engine`: the loop of Doom 3 and OGRE, an edge list `(v0, v1, f0, f1)` built once and
//!   an inexact `f32` facing byte per face; its disagreements with the exact edges are
//!   counted;
//! - two physical limits: `probe`, the bandwidth probe that streams the arrays the linear
//!   path reads ([`Caster::bandwidth_probe`]), and `compute`, the cheapest classification
//!   (one `f32` plane evaluation and compare per face, no exactness, no edges).

mod plot;
pub use plot::{markdown, svg_plot};

use glam::{Vec3, Vec4};
use gnomon_geometry::silhouette::{
    Caster, DirectedEdge, HierarchicalSilhouette, IncrementalSilhouette, NaiveSilhouette,
    OpenMeshPolicy, Silhouette, SilhouetteHierarchy, VolumeLight,
};
use gnomon_geometry::{Mesh, VertexId, procedural};
use std::collections::HashMap;
use std::hint::black_box;
use std::time::Instant;

/// The largest mesh the naive hash-map loop is checked and timed on: above it one call
/// takes most of a second, and 16 lights times six paths would take minutes.
pub const NAIVE_MAX_TRIANGLES: usize = 400_000;

/// The light paths each mesh is timed along.
pub const PATHS: [&str; 3] = ["random", "orbit", "drift"];

/// The extractors and baselines, in table order.
pub const METHODS: [&str; 9] = [
    "naive",
    "engine",
    "linear",
    "parallel",
    "hierarchical",
    "incremental",
    "extrude",
    "probe",
    "compute",
];

/// One mesh, one light kind and path: the median time per call of each method.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Row {
    /// The mesh's name.
    pub mesh: String,
    /// Its triangles (caps included).
    pub triangles: usize,
    /// `point` or `directional`.
    pub light: &'static str,
    /// `random`, `orbit` or `drift`.
    pub path: &'static str,
    /// Nanoseconds per triangle, by method (see [`METHODS`]); a method that was not run
    /// (naive above [`NAIVE_MAX_TRIANGLES`]) is absent.
    pub ns_per_triangle: Vec<(String, f64)>,
    /// Silhouette edges (with multiplicity), mean over the path's lights.
    pub edges: f64,
    /// Silhouette loops (connected components of the edges), mean over the path's lights.
    pub loops: f64,
    /// Edges where the engine-style loop disagrees with the exact answer (the size of the
    /// multisets' symmetric difference), summed over the path's lights.
    pub engine_disagreements: usize,
}

impl Row {
    /// The time of `method`, ns per triangle.
    #[must_use]
    pub fn ns(&self, method: &str) -> Option<f64> {
        self.ns_per_triangle
            .iter()
            .find(|(m, _)| m == method)
            .map(|(_, v)| *v)
    }
}

/// The lights of a path around `mesh`: `random` (8 points on a shell of 3 bounding radii,
/// or 8 directions), `orbit` (16 steps around the mesh, 22.5° each) and `drift` (16 steps
/// of 1e-3 of the radius, the case incremental extraction is for).
#[must_use]
pub fn lights(mesh: &Mesh, kind: &str, path: &str) -> Vec<VolumeLight> {
    let b = mesh.bounds().expect("a caster has vertices");
    let c = b.center();
    let r = b.diagonal_length() * 0.5;
    let mut rng = gnomon_shadowmath::rng::SplitMix64::new(0x5eed);
    let dirs: Vec<Vec3> = match path {
        "random" => (0..8)
            .map(|_| {
                loop {
                    let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
                    if let Some(u) = v.try_normalize() {
                        break u;
                    }
                }
            })
            .collect(),
        "orbit" => (0..16)
            .map(|k| {
                let a = k as f32 * std::f32::consts::TAU / 16.0;
                Vec3::new(a.cos(), 0.45, a.sin()).normalize()
            })
            .collect(),
        _ => (0..16)
            .map(|k| {
                (Vec3::new(0.3, 1.0, 0.2).normalize() + Vec3::X * (k as f32 * 1e-3)).normalize()
            })
            .collect(),
    };
    dirs.into_iter()
        .map(|d| {
            if kind == "point" {
                VolumeLight::Point(c + d * 3.0 * r)
            } else {
                VolumeLight::Directional { toward_light: d }
            }
        })
        .collect()
}

/// The engine-style silhouette (Doom 3, OGRE): an edge list built once, an inexact `f32`
/// facing byte per face, one pass over the edges.
#[derive(Debug, Clone)]
pub struct EngineLoop {
    planes: Vec<Vec4>,
    /// `(v0, v1, f0, f1)`: `f0` uses the edge as `v0 → v1`; `f1` is `u32::MAX` for a
    /// boundary edge.
    edges: Vec<[u32; 4]>,
    facing: Vec<u8>,
}

impl EngineLoop {
    /// Builds the edge list of `mesh`'s triangles, pairing each edge with the first face
    /// that uses it the other way (edges used more than twice get extra entries, as the
    /// engines' builders do).
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        let p = mesh.positions();
        let planes = mesh
            .triangles()
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| p[i as usize]);
                let n = (b - a).cross(c - a);
                n.extend(n.dot(a))
            })
            .collect();
        let mut open: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        let mut edges: Vec<[u32; 4]> = Vec::new();
        for (f, t) in mesh.triangles().iter().enumerate() {
            for i in 0..3 {
                let (a, b) = (t[i], t[(i + 1) % 3]);
                if let Some(list) = open.get_mut(&(b, a))
                    && let Some(e) = list.pop()
                {
                    edges[e][3] = f as u32;
                    continue;
                }
                open.entry((a, b)).or_default().push(edges.len());
                edges.push([a, b, f as u32, u32::MAX]);
            }
        }
        Self {
            planes,
            edges,
            facing: vec![0; mesh.triangle_count()],
        }
    }

    /// The face planes `(n, n·a)`, unnormalised, as the loop evaluates them.
    #[must_use]
    pub fn planes(&self) -> &[Vec4] {
        &self.planes
    }

    /// The silhouette for `light` into `out`: edges where the two faces' bytes differ,
    /// oriented along the light-facing face; a boundary edge when its face is dark (Doom's
    /// rule: the missing neighbour faces the light), reversed.
    pub fn extract(&mut self, light: VolumeLight, out: &mut Vec<DirectedEdge>) {
        let l = light.homogeneous();
        for (f, pl) in self.facing.iter_mut().zip(&self.planes) {
            *f = u8::from(pl.x * l.x + pl.y * l.y + pl.z * l.z - pl.w * l.w > 0.0);
        }
        out.clear();
        for &[a, b, f0, f1] in &self.edges {
            let lit0 = self.facing[f0 as usize];
            let lit1 = if f1 == u32::MAX {
                1
            } else {
                self.facing[f1 as usize]
            };
            if lit0 != lit1 {
                let (from, to) = if lit0 == 1 { (a, b) } else { (b, a) };
                out.push(DirectedEdge {
                    from: VertexId(from),
                    to: VertexId(to),
                });
            }
        }
    }
}

/// The cheapest classification: one `f32` plane evaluation and compare per face into a
/// byte, over the caster's own planes. Returns the light-facing count (so the work is kept).
#[must_use]
pub fn compute_limit(planes: &[Vec4], light: Vec4, facing: &mut [u8]) -> usize {
    for (f, pl) in facing.iter_mut().zip(planes) {
        *f = u8::from(pl.x * light.x + pl.y * light.y + pl.z * light.z - pl.w * light.w > 0.0);
    }
    facing.iter().map(|&b| usize::from(b)).sum()
}

/// The connected components of the edges' vertices: the silhouette's loops on a closed
/// caster.
#[must_use]
pub fn loops(edges: &[DirectedEdge]) -> usize {
    let mut parent: HashMap<u32, u32> = HashMap::new();
    fn find(parent: &mut HashMap<u32, u32>, x: u32) -> u32 {
        let mut r = x;
        while let Some(&p) = parent.get(&r) {
            if p == r {
                break;
            }
            r = p;
        }
        let mut y = x;
        while y != r {
            let next = parent[&y];
            parent.insert(y, r);
            y = next;
        }
        r
    }
    for e in edges {
        parent.entry(e.from.0).or_insert(e.from.0);
        parent.entry(e.to.0).or_insert(e.to.0);
        let (a, b) = (find(&mut parent, e.from.0), find(&mut parent, e.to.0));
        if a != b {
            parent.insert(a, b);
        }
    }
    let keys: Vec<u32> = parent.keys().copied().collect();
    let mut roots: Vec<u32> = keys.into_iter().map(|k| find(&mut parent, k)).collect();
    roots.sort_unstable();
    roots.dedup();
    roots.len()
}

/// The size of the symmetric difference of two edge multisets.
#[must_use]
pub fn disagreements(a: &[DirectedEdge], b: &[DirectedEdge]) -> usize {
    let mut count: HashMap<DirectedEdge, i64> = HashMap::new();
    for e in a {
        *count.entry(*e).or_default() += 1;
    }
    for e in b {
        *count.entry(*e).or_default() -= 1;
    }
    count.values().map(|v| v.unsigned_abs() as usize).sum()
}

/// The median seconds per call of `f` over the path's lights: each light is run enough
/// times for about `budget` seconds in all, at least three. A method whose one call takes
/// longer than the budget (naive on large meshes) is timed once on each of the first two
/// lights instead.
fn time_per_call(lights: usize, budget: f64, mut f: impl FnMut(usize)) -> f64 {
    // Warm-up, and a first estimate from the first light.
    let t = Instant::now();
    f(0);
    let first = t.elapsed().as_secs_f64();
    if first > budget {
        let n = lights.min(2);
        let t = Instant::now();
        for k in 0..n {
            f(k);
        }
        return t.elapsed().as_secs_f64() / n as f64;
    }
    for k in 1..lights {
        f(k);
    }
    let once = {
        let t = Instant::now();
        for k in 0..lights {
            f(k);
        }
        t.elapsed().as_secs_f64() / lights as f64
    };
    let reps = ((budget / (once * lights as f64).max(1e-9)) as usize).clamp(3, 200);
    let mut samples = Vec::with_capacity(reps);
    for _ in 0..reps {
        let t = Instant::now();
        for k in 0..lights {
            f(k);
        }
        samples.push(t.elapsed().as_secs_f64() / lights as f64);
    }
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// The best of `samples` runs of about 20 ms each, in seconds per call of `f` (after three
/// warm-up calls): for the examples that compare two code paths on a shared machine, where
/// the best sample is the one least disturbed.
pub fn best_time(samples: u32, mut f: impl FnMut()) -> f64 {
    for _ in 0..3 {
        f();
    }
    let mut best = f64::MAX;
    for _ in 0..samples {
        let t = Instant::now();
        let mut n = 0u32;
        while t.elapsed().as_secs_f64() < 0.02 {
            f();
            n += 1;
        }
        best = best.min(t.elapsed().as_secs_f64() / f64::from(n));
    }
    best
}

/// Why a mesh could not be benchmarked.
#[derive(Debug, Clone, PartialEq)]
pub enum BenchError {
    /// The mesh cannot be a caster.
    Caster(String, String),
    /// An exact extractor disagreed with the linear path (a bug: nothing is timed).
    Mismatch {
        /// The mesh.
        mesh: String,
        /// The extractor.
        method: &'static str,
        /// The light's index in its path.
        light: usize,
    },
    /// Extraction failed for a light (on the surface, inside the caster).
    Light(String, String),
}

impl std::fmt::Display for BenchError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Caster(m, e) => write!(f, "{m}: {e}"),
            Self::Mismatch {
                mesh,
                method,
                light,
            } => write!(
                f,
                "{mesh}: {method} gives other edges than linear for light {light}; nothing timed"
            ),
            Self::Light(m, e) => write!(f, "{m}: {e}"),
        }
    }
}

impl std::error::Error for BenchError {}

/// Benchmarks one mesh along every light kind and path, with `budget` seconds per
/// method and path (about).
///
/// # Errors
/// [`BenchError`] when the mesh is no caster, a light fails, or an exact extractor
/// disagrees with the linear path.
pub fn bench_mesh(name: &str, mesh: &Mesh, budget: f64) -> Result<Vec<Row>, BenchError> {
    let caster = Caster::new(mesh, OpenMeshPolicy::CapHoles)
        .map_err(|e| BenchError::Caster(name.into(), e.to_string()))?;
    let tris = caster.face_count();
    let naive = (tris <= NAIVE_MAX_TRIANGLES).then(|| NaiveSilhouette::new(&caster));
    let tree = SilhouetteHierarchy::new(&caster);
    // The engine loop sees the caster's own triangles (caps included), as the exact paths do.
    let capped = Mesh::new(caster.positions().to_vec(), caster.triangles().to_vec())
        .map_err(|e| BenchError::Caster(name.into(), e.to_string()))?;
    let mut engine = EngineLoop::new(&capped);
    let planes = engine.planes.clone();
    let mut rows = Vec::new();
    for kind in ["point", "directional"] {
        for path in PATHS {
            let path_lights = lights(mesh, kind, path);
            let n = path_lights.len();
            let light_err = |e: gnomon_geometry::silhouette::VolumeError| {
                BenchError::Light(name.into(), e.to_string())
            };
            // Check every exact extractor against linear first, and gather the counts.
            let (mut s, mut other) = (Silhouette::new(), Silhouette::new());
            let mut h = HierarchicalSilhouette::new();
            let mut inc = IncrementalSilhouette::new(&tree);
            let (mut edges, mut loop_count, mut engine_bad) = (0usize, 0usize, 0usize);
            let mut engine_edges = Vec::new();
            for (k, &light) in path_lights.iter().enumerate() {
                caster.silhouette(light, &mut s).map_err(light_err)?;
                let exact = s.sorted_edges();
                edges += exact.len();
                loop_count += loops(&exact);
                let mismatch = |method| BenchError::Mismatch {
                    mesh: name.into(),
                    method,
                    light: k,
                };
                caster
                    .silhouette_parallel(light, &mut other)
                    .map_err(light_err)?;
                if other.sorted_edges() != exact {
                    return Err(mismatch("parallel"));
                }
                tree.silhouette(&caster, light, &mut h).map_err(light_err)?;
                let mut he = h.edges().to_vec();
                he.sort_unstable();
                if he != exact {
                    return Err(mismatch("hierarchical"));
                }
                inc.update(&tree, &caster, light).map_err(light_err)?;
                let mut ie = inc.edges().to_vec();
                ie.sort_unstable();
                if ie != exact {
                    return Err(mismatch("incremental"));
                }
                if let Some(naive) = &naive {
                    let mut ne = naive.extract(&caster, light).map_err(light_err)?;
                    ne.sort_unstable();
                    if ne != exact {
                        return Err(mismatch("naive"));
                    }
                }
                engine.extract(light, &mut engine_edges);
                engine_bad += disagreements(&engine_edges, &exact);
            }
            let per_tri = |seconds: f64| seconds * 1e9 / tris as f64;
            let mut times: Vec<(String, f64)> = Vec::new();
            if let Some(naive) = &naive {
                let t = time_per_call(n, budget, |k| {
                    black_box(naive.extract(&caster, path_lights[k]).ok());
                });
                times.push(("naive".into(), per_tri(t)));
            }
            let t = time_per_call(n, budget, |k| {
                engine.extract(black_box(path_lights[k]), &mut engine_edges);
            });
            times.push(("engine".into(), per_tri(t)));
            let t = time_per_call(n, budget, |k| {
                black_box(caster.silhouette(path_lights[k], &mut s).ok());
            });
            times.push(("linear".into(), per_tri(t)));
            let t = time_per_call(n, budget, |k| {
                black_box(caster.silhouette_parallel(path_lights[k], &mut s).ok());
            });
            times.push(("parallel".into(), per_tri(t)));
            let t = time_per_call(n, budget, |k| {
                black_box(tree.silhouette(&caster, path_lights[k], &mut h).ok());
            });
            times.push(("hierarchical".into(), per_tri(t)));
            let t = time_per_call(n, budget, |k| {
                black_box(inc.update(&tree, &caster, path_lights[k]).ok());
            });
            times.push(("incremental".into(), per_tri(t)));
            // Extrusion of each light's silhouette (computed outside the timing).
            let silhouettes: Vec<Silhouette> = path_lights
                .iter()
                .map(|&l| {
                    let mut s = Silhouette::new();
                    caster.silhouette(l, &mut s).map(|()| s)
                })
                .collect::<Result<_, _>>()
                .map_err(light_err)?;
            let mut v = gnomon_geometry::silhouette::ShadowVolume::new();
            let t = time_per_call(n, budget, |k| {
                black_box(
                    caster
                        .extrude(
                            &silhouettes[k],
                            gnomon_geometry::silhouette::Extrusion::Infinite,
                            &mut v,
                        )
                        .ok(),
                );
            });
            times.push(("extrude".into(), per_tri(t)));
            let t = time_per_call(n, budget, |_| {
                black_box(caster.bandwidth_probe());
            });
            times.push(("probe".into(), per_tri(t)));
            let mut facing = vec![0u8; tris];
            let t = time_per_call(n, budget, |k| {
                black_box(compute_limit(
                    &planes,
                    black_box(path_lights[k].homogeneous()),
                    &mut facing,
                ));
            });
            times.push(("compute".into(), per_tri(t)));
            rows.push(Row {
                mesh: name.into(),
                triangles: tris,
                light: kind,
                path,
                ns_per_triangle: times,
                edges: edges as f64 / n as f64,
                loops: loop_count as f64 / n as f64,
                engine_disagreements: engine_bad,
            });
        }
    }
    Ok(rows)
}

/// The standard suite: torus knots of 10 k, 100 k and 1 M triangles and icospheres of
/// 20 k, 328 k and 1.3 M (with `big`, also 4 M and 5.2 M).
#[must_use]
pub fn standard_meshes(big: bool) -> Vec<(String, Mesh)> {
    let mut out = Vec::new();
    let mut knots = vec![(500, 10), (2500, 20), (10000, 50)];
    if big {
        knots.push((20000, 100));
    }
    for (s, t) in knots {
        let m = procedural::torus_knot(2, 3, 1.0, 0.25, s, t).expect("constant parameters");
        out.push((format!("knot-{}k", m.triangle_count() / 1000), m));
    }
    let mut levels = vec![5, 7, 8];
    if big {
        levels.push(9);
    }
    for l in levels {
        let m = procedural::icosphere(l, 1.0).expect("constant parameters");
        out.push((format!("ico-{}k", m.triangle_count() / 1000), m));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_engine_loop_agrees_on_a_sphere_and_counts_loops() {
        let mesh = procedural::icosphere(3, 1.0).unwrap();
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let light = VolumeLight::Point(Vec3::new(0.2, 4.0, 0.1));
        let mut s = Silhouette::new();
        caster.silhouette(light, &mut s).unwrap();
        let mut engine = EngineLoop::new(&mesh);
        let mut e = Vec::new();
        engine.extract(light, &mut e);
        // Far from any face plane, f32 facing is right: the same edges, one loop.
        assert_eq!(disagreements(&e, s.edges()), 0);
        assert_eq!(loops(s.edges()), 1);
        // The measure counts a missing and an extra edge.
        let mut fewer = e.clone();
        let gone = fewer.pop().unwrap();
        assert_eq!(disagreements(&fewer, s.edges()), 1);
        fewer.push(DirectedEdge {
            from: gone.to,
            to: gone.from,
        });
        assert_eq!(disagreements(&fewer, s.edges()), 2);
    }

    #[test]
    fn the_plot_is_svg_with_a_line_per_method() {
        let rows: Vec<Row> = [1000usize, 10_000, 100_000]
            .iter()
            .map(|&t| Row {
                mesh: format!("mesh{t}"),
                triangles: t,
                light: "point",
                path: "random",
                ns_per_triangle: vec![("linear".into(), 2.0), ("probe".into(), 1.0)],
                edges: 10.0,
                loops: 1.0,
                engine_disagreements: 0,
            })
            .collect();
        let svg = svg_plot(&rows, "t", &["linear", "probe"], None);
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        // One family of three sizes: a line per method.
        assert_eq!(svg.matches("<polyline").count(), 2);
        let ratio = svg_plot(&rows, "t", &["linear"], Some("probe"));
        assert!(ratio.contains("time ÷ probe"));
    }
}

/// What `gnomon bench silhouettes` was asked.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// OBJ files; the standard procedural suite when empty.
    pub files: Vec<std::path::PathBuf>,
    /// Add the 4 M and 5.2 M meshes to the standard suite.
    pub big: bool,
    /// About this many seconds per method, mesh and path.
    pub budget: f64,
    /// Where the plots (and with `json`, `silhouettes.json`) go.
    pub out: std::path::PathBuf,
    /// Write JSON too (and print it instead of the table).
    pub json: bool,
}

/// Runs the benchmark: the rows, the Markdown table, and the plot files written.
///
/// # Errors
/// A message naming the file or mesh that failed.
pub fn run(options: &BenchOptions) -> Result<(Vec<Row>, String, Vec<std::path::PathBuf>), String> {
    let meshes: Vec<(String, Mesh)> = if options.files.is_empty() {
        standard_meshes(options.big)
    } else {
        options
            .files
            .iter()
            .map(|f| {
                let import = gnomon_geometry::load_obj(f, gnomon_geometry::ObjOptions::default())
                    .map_err(|e| format!("{}: {e}", f.display()))?;
                let name = f
                    .file_stem()
                    .map_or_else(|| f.display().to_string(), |s| s.to_string_lossy().into());
                Ok((name, import.mesh))
            })
            .collect::<Result<_, String>>()?
    };
    let mut rows = Vec::new();
    for (name, mesh) in &meshes {
        rows.extend(bench_mesh(name, mesh, options.budget).map_err(|e| e.to_string())?);
    }
    std::fs::create_dir_all(&options.out).map_err(|e| format!("{}: {e}", options.out.display()))?;
    let mut written = Vec::new();
    for kind in ["point", "directional"] {
        let these: Vec<Row> = rows
            .iter()
            .filter(|r| r.light == kind && r.path == "random")
            .cloned()
            .collect();
        for (file, title, methods, base) in [
            (
                format!("silhouettes-{kind}.svg"),
                format!("Silhouette extraction, {kind} light: ns per triangle"),
                &METHODS[..],
                None,
            ),
            (
                format!("silhouettes-{kind}-vs-probe.svg"),
                format!("Silhouette extraction, {kind} light: time ÷ bandwidth probe"),
                &[
                    "engine",
                    "linear",
                    "parallel",
                    "hierarchical",
                    "incremental",
                    "compute",
                ][..],
                Some("probe"),
            ),
        ] {
            let path = options.out.join(file);
            std::fs::write(&path, svg_plot(&these, &title, methods, base))
                .map_err(|e| format!("{}: {e}", path.display()))?;
            written.push(path);
        }
    }
    if options.json {
        let path = options.out.join("silhouettes.json");
        let text = serde_json::to_string_pretty(&rows).map_err(|e| e.to_string())?;
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
    }
    let table = markdown(&rows);
    Ok((rows, table, written))
}
