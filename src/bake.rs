//! `gnomon bake-ao`: precomputed per-vertex ambient occlusion, written as PLY (with an `ao`
//! property and grey vertex colours) or as OBJ with vertex colours.

use gnomon_geometry::Mesh;
use std::io::Write;
use std::path::Path;

/// Writes `mesh` with per-vertex `ao` (1 = occluded); the colour is the visibility `1 - ao`
/// as grey. PLY when the path ends in `.ply`, OBJ (`v x y z r g b`) otherwise.
///
/// # Errors
/// I/O errors, with the path.
pub fn write_baked(path: &Path, mesh: &Mesh, ao: &[f32]) -> Result<(), String> {
    let err = |e: std::io::Error| format!("{}: {e}", path.display());
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).map_err(err)?);
    let grey = |a: f32| ((1.0 - a).clamp(0.0, 1.0) * 255.0).round() as u8;
    let ply = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ply"));
    let result = (|| -> std::io::Result<()> {
        if ply {
            writeln!(
                w,
                "ply\nformat ascii 1.0\ncomment gnomon bake-ao: ao = occluded fraction"
            )?;
            writeln!(w, "element vertex {}", mesh.vertex_count())?;
            writeln!(w, "property float x\nproperty float y\nproperty float z")?;
            writeln!(
                w,
                "property uchar red\nproperty uchar green\nproperty uchar blue"
            )?;
            writeln!(w, "property float ao")?;
            writeln!(w, "element face {}", mesh.triangle_count())?;
            writeln!(w, "property list uchar uint vertex_indices\nend_header")?;
            for (p, a) in mesh.positions().iter().zip(ao) {
                let g = grey(*a);
                writeln!(w, "{:?} {:?} {:?} {g} {g} {g} {a:?}", p.x, p.y, p.z)?;
            }
            for t in mesh.triangles() {
                writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
            }
        } else {
            writeln!(
                w,
                "# gnomon bake-ao: vertex colours are the visibility 1 - ao"
            )?;
            for (p, a) in mesh.positions().iter().zip(ao) {
                let v = 1.0 - a.clamp(0.0, 1.0);
                writeln!(w, "v {:?} {:?} {:?} {v:?} {v:?} {v:?}", p.x, p.y, p.z)?;
            }
            for t in mesh.triangles() {
                writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
            }
        }
        w.flush()
    })();
    result.map_err(err)
}
