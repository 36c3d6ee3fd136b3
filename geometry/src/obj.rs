//! Wavefront OBJ import (through tobj) and export.
//!
//! Import validates the text line by line before tobj parses it, so every problem that can
//! be pinned to a line is reported with its line number, and inputs that make tobj panic
//! (out-of-range negative indices) are rejected before tobj sees them. A panic that gets
//! through anyway is caught and returned as [`ObjError::ParserPanicked`].
//!
//! Semantics:
//! - every `o`/`g` group is merged into one mesh;
//! - vertices keep the file's indexing, unreferenced ones included: tobj reindexes each
//!   group, so its corners are mapped back to the file's indices (and its coordinates are
//!   checked against the line scan's);
//! - n-gons are triangulated with [`crate::triangulate_polygon`] (fan when convex, constrained
//!   Delaunay otherwise); a polygon that cannot be triangulated exactly (self-intersecting,
//!   pinched, collinear) is fanned and reported in [`ObjImport::warnings`];
//! - points (`p`), lines (`l`), normals and materials are ignored; a missing `mtllib` file
//!   is not an error;
//! - texture coordinates are kept per triangle corner ([`Mesh::uvs`]) when every face has
//!   them (a seam gives one vertex two UVs), and dropped otherwise;
//! - faces with fewer than three corners, index 0, indices out of range, and non-finite
//!   coordinates are errors.

use crate::mesh::{Mesh, MeshError};
use crate::polygon::{PolygonError, triangulate_polygon};
use crate::weld::{WeldError, WeldOptions, weld};
use glam::Vec3;
use std::fmt;
use std::io::{self, Write};
use std::path::Path;

/// Options for [`parse_obj`] and [`load_obj`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObjOptions {
    /// Weld the merged mesh after import. `None` (the default) keeps the file's indexing:
    /// two vertices at one position stay two vertices.
    pub weld: Option<WeldOptions>,
}

/// A problem found on import that did not stop it.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjWarning {
    /// A polygon was fan-triangulated because exact triangulation failed; its triangles may
    /// overlap or be flipped.
    PolygonFanned {
        /// The polygon's 1-based line, when known.
        line: Option<usize>,
        /// Its corner count.
        corners: usize,
        /// Why exact triangulation failed.
        reason: PolygonError,
    },
}

impl fmt::Display for ObjWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::PolygonFanned {
                line,
                corners,
                reason,
            } => {
                if let Some(l) = line {
                    write!(f, "line {l}: ")?;
                }
                write!(
                    f,
                    "{corners}-gon fanned ({reason}); its triangles may overlap"
                )
            }
        }
    }
}

/// The imported mesh and what the import did.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjImport {
    /// The merged, triangulated, optionally welded mesh.
    pub mesh: Mesh,
    /// How many `o`/`g` groups (tobj models) were merged.
    pub groups: usize,
    /// How many polygons with more than three corners were triangulated.
    pub polygons: usize,
    /// How many vertices welding merged (0 without welding).
    pub welded_vertices: usize,
    /// How many faces collapsed under welding and were dropped.
    pub dropped_faces: usize,
    /// Problems that did not stop the import.
    pub warnings: Vec<ObjWarning>,
}

/// Why an OBJ file was rejected.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjError {
    /// The file could not be read.
    Io {
        /// The path.
        path: String,
        /// The system's message.
        message: String,
    },
    /// A line is not valid UTF-8.
    InvalidUtf8 {
        /// The 1-based line.
        line: usize,
    },
    /// A `v` line is malformed or has a non-finite coordinate.
    BadVertex {
        /// The 1-based line.
        line: usize,
        /// What is wrong.
        problem: String,
    },
    /// An `f` line is malformed or refers to something that does not exist.
    BadFace {
        /// The 1-based line.
        line: usize,
        /// What is wrong.
        problem: String,
    },
    /// tobj rejected the file after the line checks passed.
    Parse {
        /// tobj's error.
        cause: String,
    },
    /// tobj panicked; the message is kept.
    ParserPanicked {
        /// The panic message.
        cause: String,
    },
    /// The merged mesh is invalid (for example, over the u32 range).
    Mesh(MeshError),
    /// Welding was refused.
    Weld(WeldError),
}

impl fmt::Display for ObjError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io { path, message } => write!(f, "cannot read {path}: {message}"),
            Self::InvalidUtf8 { line } => write!(f, "line {line}: not valid UTF-8"),
            Self::BadVertex { line, problem } => write!(f, "line {line}: bad vertex: {problem}"),
            Self::BadFace { line, problem } => write!(f, "line {line}: bad face: {problem}"),
            Self::Parse { cause } => write!(f, "obj parser rejected the file: {cause}"),
            Self::ParserPanicked { cause } => write!(f, "obj parser failed: {cause}"),
            Self::Mesh(e) => write!(f, "invalid mesh: {e}"),
            Self::Weld(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for ObjError {}

/// Reads and imports an OBJ file.
///
/// # Errors
/// [`ObjError::Io`] when the file cannot be read, and every error of [`parse_obj`].
pub fn load_obj(path: impl AsRef<Path>, options: ObjOptions) -> Result<ObjImport, ObjError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| ObjError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse_obj(&bytes, options)
}

/// What the line checks found: every position and every face's resolved corners, in
/// file order.
struct Scan {
    positions: Vec<Vec3>,
    corners: Vec<u32>,
    /// Per face: its line and the end of its corners in `corners`.
    faces: Vec<(usize, usize)>,
    /// Each `vt` line's (u, v), `None` where it is not two finite numbers.
    uv_values: Vec<Option<glam::Vec2>>,
    /// Per corner (parallel to `corners`): its texture index, if it has one.
    corner_uvs: Vec<Option<u32>>,
}

/// Resolves one OBJ index (1-based, or negative relative to the count so far).
fn resolve(token: &str, count: usize, what: &str) -> Result<usize, String> {
    let value: i64 = token
        .parse()
        .map_err(|_| format!("{what} index `{token}` is not an integer in the i64 range"))?;
    if value == 0 {
        return Err(format!("{what} index 0 is invalid (indices start at 1)"));
    }
    let resolved = if value > 0 {
        (value - 1) as u64
    } else {
        let back = value.unsigned_abs();
        if back > count as u64 {
            return Err(format!(
                "relative {what} index {value} reaches before the first of {count} so far"
            ));
        }
        count as u64 - back
    };
    if resolved >= count as u64 {
        return Err(format!(
            "{what} index {value} is out of range: {count} defined so far"
        ));
    }
    Ok(resolved as usize)
}

/// Checks every `v` and `f` line, with line numbers.
fn scan(bytes: &[u8]) -> Result<Scan, ObjError> {
    let mut normals = 0usize;
    // Each `vt`'s (u, v), `None` where it does not parse to two finite numbers.
    let mut uv_values: Vec<Option<glam::Vec2>> = Vec::new();
    let mut corner_uvs: Vec<Option<u32>> = Vec::new();
    let mut positions: Vec<Vec3> = Vec::new();
    let mut corners_out: Vec<u32> = Vec::new();
    let mut faces = Vec::new();
    for (i, raw) in bytes.split(|b| *b == b'\n').enumerate() {
        let line = i + 1;
        let text = std::str::from_utf8(raw).map_err(|_| ObjError::InvalidUtf8 { line })?;
        let mut tokens = text.split_whitespace();
        match tokens.next() {
            Some("v") => {
                let values: Vec<&str> = tokens.collect();
                if values.len() < 3 {
                    return Err(ObjError::BadVertex {
                        line,
                        problem: format!("{} coordinates, 3 needed", values.len()),
                    });
                }
                let mut xyz = [0.0f32; 3];
                for (k, t) in values.iter().enumerate() {
                    let x: f32 = t.parse().map_err(|_| ObjError::BadVertex {
                        line,
                        problem: format!("`{t}` is not a number"),
                    })?;
                    if !x.is_finite() {
                        return Err(ObjError::BadVertex {
                            line,
                            problem: format!("coordinate `{t}` is not finite"),
                        });
                    }
                    if k < 3 {
                        xyz[k] = x;
                    }
                }
                crate::mesh::check_counts(positions.len() + 1, 0).map_err(ObjError::Mesh)?;
                positions.push(Vec3::from(xyz));
            }
            Some("vt") => {
                let mut n = tokens.map(str::parse::<f32>);
                uv_values.push(match (n.next(), n.next()) {
                    (Some(Ok(u)), Some(Ok(v))) if u.is_finite() && v.is_finite() => {
                        Some(glam::Vec2::new(u, v))
                    }
                    (Some(Ok(u)), None) if u.is_finite() => Some(glam::Vec2::new(u, 0.0)),
                    _ => None,
                });
            }
            Some("vn") => normals += 1,
            Some("f") => {
                let corners: Vec<&str> = tokens.collect();
                if corners.len() < 3 {
                    return Err(ObjError::BadFace {
                        line,
                        problem: format!("{} corners, 3 needed", corners.len()),
                    });
                }
                for c in &corners {
                    let bad = |problem| ObjError::BadFace { line, problem };
                    let parts: Vec<&str> = c.split('/').collect();
                    if parts.len() > 3 {
                        return Err(bad(format!("corner `{c}` has more than three parts")));
                    }
                    let v = resolve(parts[0], positions.len(), "position").map_err(bad)?;
                    let uv = match parts.get(1).filter(|t| !t.is_empty()) {
                        Some(t) => {
                            Some(resolve(t, uv_values.len(), "texture").map_err(bad)? as u32)
                        }
                        None => None,
                    };
                    corner_uvs.push(uv);
                    if let Some(n) = parts.get(2).filter(|n| !n.is_empty()) {
                        resolve(n, normals, "normal").map_err(bad)?;
                    }
                    corners_out.push(v as u32);
                }
                faces.push((line, corners_out.len()));
            }
            _ => {}
        }
    }
    Ok(Scan {
        positions,
        corners: corners_out,
        faces,
        uv_values,
        corner_uvs,
    })
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(ToString::to_string)
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

/// Imports OBJ text: checks lines, parses with tobj, merges groups, triangulates polygons,
/// validates, and optionally welds.
///
/// # Errors
/// [`ObjError`] naming the line where it can; see the module docs for the rules.
pub fn parse_obj(bytes: &[u8], options: ObjOptions) -> Result<ObjImport, ObjError> {
    let scanned = scan(bytes)?;
    let load = tobj::LoadOptions {
        triangulate: false,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let result = std::panic::catch_unwind(|| {
        let mut reader = io::BufReader::new(bytes);
        tobj::load_obj_buf(&mut reader, &load, |_| Ok(Default::default()))
    })
    .map_err(|p| ObjError::ParserPanicked {
        cause: panic_message(p.as_ref()),
    })?;
    let (models, _materials) = result.map_err(|e| ObjError::Parse {
        cause: e.to_string(),
    })?;

    // tobj's faces, in model order, are the file's faces in order; each model indexes its
    // own copy of the positions. Map every corner back to the file's index, and check that
    // tobj read the same coordinates there.
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(scanned.corners.len() / 3);
    // Per triangle corner, while every face so far has texture coordinates.
    let mut uvs: Option<Vec<[glam::Vec2; 3]>> = Some(Vec::with_capacity(triangles.capacity()));
    let mut warnings = Vec::new();
    let mut polygons = 0;
    let mut face = 0usize;
    let mut corner_start = 0usize;
    for model in &models {
        let m = &model.mesh;
        // tobj leaves `face_arities` empty when every face is a triangle.
        let arities: Box<dyn Iterator<Item = u32>> = if m.face_arities.is_empty() {
            Box::new(std::iter::repeat_n(3, m.indices.len() / 3))
        } else {
            Box::new(m.face_arities.iter().copied())
        };
        let mut local_start = 0usize;
        for arity in arities {
            let arity = arity as usize;
            let disagree = |detail: &str| ObjError::Parse {
                cause: format!("tobj and the line scan disagree at face {face}: {detail}"),
            };
            let &(line, corner_end) = scanned
                .faces
                .get(face)
                .ok_or_else(|| disagree("extra face"))?;
            let global = &scanned.corners[corner_start..corner_end];
            if global.len() != arity {
                return Err(disagree("corner count"));
            }
            for (k, &g) in global.iter().enumerate() {
                let l = m.indices[local_start + k] as usize;
                let read = Vec3::new(
                    m.positions[3 * l],
                    m.positions[3 * l + 1],
                    m.positions[3 * l + 2],
                );
                if read.to_array().map(f32::to_bits)
                    != scanned.positions[g as usize].to_array().map(f32::to_bits)
                {
                    return Err(disagree("coordinates"));
                }
            }
            // From the line scan: tobj fills in coordinates for corners that have none.
            let face_uv: Option<Vec<glam::Vec2>> = scanned.corner_uvs[corner_start..corner_end]
                .iter()
                .map(|t| t.and_then(|t| scanned.uv_values[t as usize]))
                .collect();
            let before = triangles.len();
            if arity == 3 {
                triangles.push([global[0], global[1], global[2]]);
            } else {
                polygons += 1;
                let points: Vec<Vec3> = global
                    .iter()
                    .map(|&g| scanned.positions[g as usize])
                    .collect();
                match triangulate_polygon(&points) {
                    Ok(tris) => {
                        triangles.extend(tris.iter().map(|t| t.map(|k| global[k as usize])))
                    }
                    Err(reason) => {
                        warnings.push(ObjWarning::PolygonFanned {
                            line: Some(line),
                            corners: arity,
                            reason,
                        });
                        triangles
                            .extend((1..arity - 1).map(|k| [global[0], global[k], global[k + 1]]));
                    }
                }
            }
            // The new triangles' corners are the face's corners: find each one's UV.
            match (&mut uvs, &face_uv) {
                (Some(out), Some(face_uv)) => {
                    for t in &triangles[before..] {
                        out.push(t.map(|g| {
                            let k = global.iter().position(|&c| c == g).unwrap_or(0);
                            face_uv[k]
                        }));
                    }
                }
                _ => uvs = None,
            }
            local_start += arity;
            corner_start = corner_end;
            face += 1;
        }
    }
    if face != scanned.faces.len() {
        return Err(ObjError::Parse {
            cause: format!(
                "tobj read {face} faces, the line scan {}",
                scanned.faces.len()
            ),
        });
    }
    let positions = scanned.positions;
    let mesh = Mesh::new(positions, triangles).map_err(ObjError::Mesh)?;
    let mut import = ObjImport {
        mesh,
        groups: models.len(),
        polygons,
        welded_vertices: 0,
        dropped_faces: 0,
        warnings,
    };
    let mut uvs = uvs.filter(|u| !u.is_empty());
    if let Some(w) = options.weld {
        let welded = weld(&import.mesh, w).map_err(ObjError::Weld)?;
        import.mesh = welded.mesh;
        import.welded_vertices = welded.merged_vertices;
        import.dropped_faces = welded.dropped_faces.len();
        // Welding keeps the other faces in order.
        if let Some(u) = &mut uvs {
            let dropped: std::collections::HashSet<u32> =
                welded.dropped_faces.iter().map(|f| f.0).collect();
            let mut k = 0u32;
            u.retain(|_| {
                k += 1;
                !dropped.contains(&(k - 1))
            });
        }
    }
    if let Some(u) = uvs {
        import.mesh = import.mesh.with_uvs(u).map_err(ObjError::Mesh)?;
    }
    Ok(import)
}

/// Writes a mesh as OBJ: `v` lines in full round-trip precision, then `f` lines (1-based).
///
/// # Errors
/// The writer's I/O errors.
pub fn write_obj(mesh: &Mesh, out: &mut impl Write) -> io::Result<()> {
    writeln!(
        out,
        "# gnomon: {} vertices, {} triangles",
        mesh.vertex_count(),
        mesh.triangle_count()
    )?;
    for p in mesh.positions() {
        writeln!(out, "v {:?} {:?} {:?}", p.x, p.y, p.z)?;
    }
    for [a, b, c] in mesh.triangles() {
        writeln!(out, "f {} {} {}", a + 1, b + 1, c + 1)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{MeshReport, ReportOptions};

    fn parse(s: &str) -> Result<ObjImport, ObjError> {
        parse_obj(s.as_bytes(), ObjOptions::default())
    }

    const TRI: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

    #[test]
    fn texture_coordinates_follow_every_corner_or_none() {
        let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
                    f 1/1 2/2 3/3 4/4\n";
        let import = parse(quad).unwrap();
        let uvs = import
            .mesh
            .uvs()
            .expect("every face has texture coordinates");
        assert_eq!(uvs.len(), import.mesh.triangles().len());
        for (t, uv) in import.mesh.triangles().iter().zip(uvs) {
            for (&v, &u) in t.iter().zip(uv) {
                // Here each vertex's UV is its xy.
                assert_eq!(u, import.mesh.positions()[v as usize].truncate());
            }
        }
        // One face without them: none at all.
        let mixed = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n\
                     f 1/1 2/2 3/3\nf 2 4 3\n";
        assert_eq!(parse(mixed).unwrap().mesh.uvs(), None);
        assert_eq!(parse(&format!("{TRI}f 1 2 3\n")).unwrap().mesh.uvs(), None);
    }

    fn line_of(e: &ObjError) -> Option<usize> {
        match e {
            ObjError::InvalidUtf8 { line }
            | ObjError::BadVertex { line, .. }
            | ObjError::BadFace { line, .. } => Some(*line),
            _ => None,
        }
    }

    #[test]
    fn a_triangle_imports() {
        let i = parse(&format!("{TRI}f 1 2 3\n")).unwrap();
        assert_eq!(i.mesh.triangle_count(), 1);
        assert_eq!(i.groups, 1);
    }

    #[test]
    fn tobj_overflow_panics_become_errors() {
        for face in ["f 1/1 2/1 3/-5", "f 1/-8888888888888888 2 3", "f 1//-9 2 3"] {
            let e = parse(&format!("{TRI}vt 0 0\n{face}\n")).unwrap_err();
            assert_eq!(line_of(&e), Some(5), "{face}: {e}");
        }
    }

    #[test]
    fn bad_face_indices_name_the_line() {
        let cases = [
            ("f 0 1 2", "index 0"),
            ("f 1 2 4", "out of range"),
            ("f 1 2 99999999999999999999999", "not an integer"),
            ("f -4 1 2", "before the first"),
            ("f", "0 corners"),
            ("f 1", "1 corners"),
            ("f 1 2", "2 corners"),
            ("f 1/2/3/4 2 3", "more than three parts"),
        ];
        for (face, needle) in cases {
            let e = parse(&format!("{TRI}{face}\n")).unwrap_err();
            assert_eq!(line_of(&e), Some(4), "{face}");
            assert!(e.to_string().contains(needle), "{face}: {e}");
        }
    }

    #[test]
    fn a_face_before_any_vertex_is_an_error() {
        let e = parse("f 1 2 3\nv 0 0 0\n").unwrap_err();
        assert_eq!(line_of(&e), Some(1));
    }

    #[test]
    fn non_finite_and_short_vertices_are_errors() {
        for (v, needle) in [
            ("v nan 0 0", "not finite"),
            ("v inf -inf 0", "not finite"),
            ("v 1 0 0 nan", "not finite"),
            ("v 1 2", "2 coordinates"),
            ("v 1 x 2", "not a number"),
        ] {
            let e = parse(&format!("# c\n{v}\n")).unwrap_err();
            assert_eq!(line_of(&e), Some(2), "{v}");
            assert!(e.to_string().contains(needle), "{v}: {e}");
        }
    }

    #[test]
    fn invalid_utf8_and_nul_bytes_are_errors_not_panics() {
        let mut bytes = TRI.as_bytes().to_vec();
        bytes.extend_from_slice(b"# \xff\xfe\nf 1 2 3\n");
        assert_eq!(
            parse_obj(&bytes, ObjOptions::default()).unwrap_err(),
            ObjError::InvalidUtf8 { line: 4 }
        );
        let e = parse(&format!("{TRI}v 0\0 1 2\n")).unwrap_err();
        assert_eq!(line_of(&e), Some(4));
    }

    #[test]
    fn crlf_and_a_missing_mtllib_are_fine() {
        let i =
            parse("mtllib nowhere.mtl\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nusemtl x\r\nf 1 2 3\r\n")
                .unwrap();
        assert_eq!(i.mesh.triangle_count(), 1);
    }

    #[test]
    fn repeated_index_faces_are_kept_and_reported() {
        let i = parse(&format!("{TRI}f 1 1 2\nf 1 2 3\n")).unwrap();
        let r = MeshReport::new(&i.mesh, ReportOptions::default());
        assert_eq!(r.degenerate_faces.count, 1);
    }

    #[test]
    fn a_concave_pentagon_is_triangulated_without_flips() {
        let i = parse("v 0 0 0\nv 2 0 0\nv 2 2 0\nv 1 0.5 0\nv 0 2 0\nf 1 2 3 4 5\n").unwrap();
        assert_eq!(i.polygons, 1);
        assert!(i.warnings.is_empty());
        let m = &i.mesh;
        assert_eq!(m.triangle_count(), 3);
        for f in 0..3 {
            let [a, b, c] = m.face_positions(crate::FaceId(f));
            assert!((b - a).cross(c - a).z > 0.0, "face {f} flipped");
        }
    }

    #[test]
    fn a_self_intersecting_polygon_is_fanned_with_a_warning() {
        let i = parse("v 0 0 0\nv 2 0 0\nv 2 2 0\nv 1 -1 0\nv 0 2 0\nf 1 2 3 4 5\n").unwrap();
        assert!(matches!(
            i.warnings.as_slice(),
            [ObjWarning::PolygonFanned {
                line: Some(6),
                corners: 5,
                reason: PolygonError::SelfIntersecting
            }]
        ));
    }

    const CUBE_V: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n";

    #[test]
    fn a_closed_cube_split_into_groups_stays_closed() {
        let text = format!(
            "{CUBE_V}g bottom\nf 1 4 3 2\ng top\nf 5 6 7 8\ng sides\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"
        );
        let i = parse(&text).unwrap();
        assert_eq!(i.groups, 3);
        assert_eq!(i.mesh.vertex_count(), 8);
        let r = MeshReport::new(&i.mesh, ReportOptions::default());
        assert!(r.is_closed() && r.is_oriented(), "{r}");
        assert_eq!(r.genus(), Some(0));
        assert!(i.mesh.signed_volume() > 0.0);
    }

    #[test]
    fn a_cube_with_unwelded_corners_is_open_until_welded() {
        // Each quad has its own four vertices.
        let quads = [
            [0, 3, 2, 1],
            [4, 5, 6, 7],
            [0, 1, 5, 4],
            [1, 2, 6, 5],
            [2, 3, 7, 6],
            [3, 0, 4, 7],
        ];
        let corners: Vec<[f32; 3]> = CUBE_V
            .lines()
            .map(|l| {
                let v: Vec<f32> = l[2..].split(' ').map(|x| x.parse().unwrap()).collect();
                [v[0], v[1], v[2]]
            })
            .collect();
        let mut text = String::new();
        for (k, q) in quads.iter().enumerate() {
            for &c in q {
                let p = corners[c];
                text += &format!("v {} {} {}\n", p[0], p[1], p[2]);
            }
            let b = 4 * k + 1;
            text += &format!("f {} {} {} {}\n", b, b + 1, b + 2, b + 3);
        }
        let raw = parse(&text).unwrap();
        let r = MeshReport::new(&raw.mesh, ReportOptions::default());
        assert_eq!(r.components, 6);
        assert_eq!(r.boundary_loops.len(), 6);
        let welded = parse_obj(
            text.as_bytes(),
            ObjOptions {
                weld: Some(WeldOptions::within(1e-6)),
            },
        )
        .unwrap();
        assert!(MeshReport::new(&welded.mesh, ReportOptions::default()).is_closed());
    }

    #[test]
    fn a_cube_with_a_t_junction_is_open() {
        // The top is split in two along x = 0.5, but the side faces do not use the new
        // vertices 9 and 10: the cracks along the T-junctions are boundary edges.
        let text = format!(
            "{CUBE_V}v 0.5 0 1\nv 0.5 1 1\nf 1 4 3 2\nf 5 9 10 8\nf 9 6 7 10\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"
        );
        let r = MeshReport::new(&parse(&text).unwrap().mesh, ReportOptions::default());
        assert!(!r.is_closed());
        assert_eq!(r.boundary_edges.count, 6);
    }

    #[test]
    fn export_round_trips_exactly() {
        let mesh = crate::procedural::torus(1.7, 0.3, 9, 5).unwrap();
        let mut text = Vec::new();
        write_obj(&mesh, &mut text).unwrap();
        let back = parse_obj(&text, ObjOptions::default()).unwrap().mesh;
        assert_eq!(back, mesh);
    }

    #[test]
    fn a_polygon_with_100k_corners_imports() {
        let n = 100_000;
        let mut text = String::new();
        for i in 0..n {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            text += &format!("v {} {} 0\n", a.cos(), a.sin());
        }
        text += "f";
        for i in 1..=n {
            text += &format!(" {i}");
        }
        text += "\n";
        let i = parse(&text).unwrap();
        assert_eq!(i.mesh.triangle_count(), n - 2);
    }
}
