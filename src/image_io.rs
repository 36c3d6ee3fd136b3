//! Image files: PNG (8-bit grey or RGB) and the raw `f32` format that `gnomon compare` reads.
//!
//! Raw format, little-endian: the 8 bytes `GNOMONF1`, then `u32` width, height and channel
//! count (2), then `width * height` pixels of two `f32`: the value and the receiver mask
//! (1 or 0), row-major from the top-left.

use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::Path;

const MAGIC: &[u8; 8] = b"GNOMONF1";

/// A single-channel image with a receiver mask.
#[derive(Debug, Clone, PartialEq)]
pub struct RawImage {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Values, row-major.
    pub value: Vec<f32>,
    /// Receiver mask.
    pub mask: Vec<bool>,
}

/// Writes a raw image.
///
/// # Errors
/// I/O errors, with the path.
pub fn write_raw(path: &Path, img: &RawImage) -> Result<(), String> {
    let mut w = BufWriter::new(File::create(path).map_err(|e| format!("{}: {e}", path.display()))?);
    let mut bytes = Vec::with_capacity(20 + img.value.len() * 8);
    bytes.extend_from_slice(MAGIC);
    for x in [img.width, img.height, 2] {
        bytes.extend_from_slice(&x.to_le_bytes());
    }
    for (v, m) in img.value.iter().zip(&img.mask) {
        bytes.extend_from_slice(&v.to_le_bytes());
        bytes.extend_from_slice(&(if *m { 1.0f32 } else { 0.0 }).to_le_bytes());
    }
    w.write_all(&bytes)
        .and_then(|()| w.flush())
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads a raw image.
///
/// # Errors
/// A message naming the file and what is wrong (magic, header, size).
pub fn read_raw(path: &Path) -> Result<RawImage, String> {
    let mut bytes = Vec::new();
    File::open(path)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let fail = |what: &str| format!("{}: {what}", path.display());
    if bytes.len() < 20 || &bytes[..8] != MAGIC {
        return Err(fail("not a gnomon raw image (bad magic or header)"));
    }
    let word =
        |i: usize| u32::from_le_bytes(bytes[8 + 4 * i..12 + 4 * i].try_into().expect("4 bytes"));
    let (width, height, channels) = (word(0), word(1), word(2));
    if channels != 2 {
        return Err(fail(&format!("{channels} channels, expected 2")));
    }
    let n = (width as usize)
        .checked_mul(height as usize)
        .ok_or_else(|| fail("size overflows"))?;
    if bytes.len() != 20 + n * 8 {
        return Err(fail(&format!(
            "{} bytes of pixels for {width}x{height}, expected {}",
            bytes.len() - 20,
            n * 8
        )));
    }
    let f =
        |i: usize| f32::from_le_bytes(bytes[20 + 4 * i..24 + 4 * i].try_into().expect("4 bytes"));
    let value = (0..n).map(|p| f(2 * p)).collect();
    let mask = (0..n).map(|p| f(2 * p + 1) > 0.5).collect();
    Ok(RawImage {
        width,
        height,
        value,
        mask,
    })
}

/// Writes an 8-bit PNG: grey (`channels` 1) or RGB (3).
///
/// # Errors
/// I/O or encoder errors, with the path.
pub fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    channels: u8,
    data: &[u8],
) -> Result<(), String> {
    let file = File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut enc = png::Encoder::new(BufWriter::new(file), width, height);
    enc.set_color(if channels == 3 {
        png::ColorType::Rgb
    } else {
        png::ColorType::Grayscale
    });
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc
        .write_header()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    w.write_image_data(data)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Writes an animated PNG (APNG) of 8-bit RGB `frames`, each `width × height`, shown
/// `delay_ms` milliseconds apiece and looping; viewers without APNG show the first frame.
///
/// # Errors
/// No frames, a frame of the wrong length, I/O or encoder errors, with the path.
pub fn write_apng(
    path: &Path,
    width: u32,
    height: u32,
    frames: &[Vec<u8>],
    delay_ms: u16,
) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let want = 3 * width as usize * height as usize;
    if let Some(k) = frames.iter().position(|f| f.len() != want) {
        return Err(fail(&format!(
            "frame {k} has {} bytes, not {want} ({width}x{height} RGB)",
            frames[k].len()
        )));
    }
    let count = u32::try_from(frames.len()).map_err(|e| fail(&e))?;
    let file = File::create(path).map_err(|e| fail(&e))?;
    let mut enc = png::Encoder::new(BufWriter::new(file), width, height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_animated(count, 0).map_err(|e| fail(&e))?;
    enc.set_frame_delay(delay_ms, 1000).map_err(|e| fail(&e))?;
    let mut w = enc.write_header().map_err(|e| fail(&e))?;
    for frame in frames {
        w.write_image_data(frame).map_err(|e| fail(&e))?;
    }
    w.finish().map_err(|e| fail(&e))
}

/// Values in [0, 1] as 8-bit grey; pixels outside the mask as black.
#[must_use]
pub fn grey(values: &[f32], mask: Option<&[bool]>) -> Vec<u8> {
    values
        .iter()
        .enumerate()
        .map(|(i, v)| {
            if mask.is_some_and(|m| !m[i]) {
                0
            } else {
                (v.clamp(0.0, 1.0) * 255.0).round() as u8
            }
        })
        .collect()
}

/// An error heat map (RGB): 0 black, rising through red and yellow to white at `scale`;
/// pixels outside the mask dark blue.
#[must_use]
pub fn heat_map(a: &[f32], b: &[f32], mask: &[bool], scale: f32) -> Vec<u8> {
    let mut out = Vec::with_capacity(a.len() * 3);
    for i in 0..a.len() {
        if !mask[i] {
            out.extend_from_slice(&[0, 0, 48]);
            continue;
        }
        let e = ((a[i] - b[i]).abs() / scale.max(1e-9)).clamp(0.0, 1.0) * 3.0;
        let c = |x: f32| (x.clamp(0.0, 1.0) * 255.0) as u8;
        out.extend_from_slice(&[c(e), c(e - 1.0), c(e - 2.0)]);
    }
    out
}

/// A hard-shadow error map (RGB) of `test` against `reference` (both thresholded at 0.5):
/// agreeing pixels in a dim grey of the reference (so the scene stays readable), false
/// shadow (acne, shadowed where the reference is lit) red, false light (leaks, lit where it
/// is shadowed) cyan; pixels outside the mask dark blue.
#[must_use]
pub fn hard_error_map(reference: &[f32], test: &[f32], mask: &[bool]) -> Vec<u8> {
    let mut out = Vec::with_capacity(reference.len() * 3);
    for ((&r, &t), &m) in reference.iter().zip(test).zip(mask) {
        let (lit_r, lit_t) = (r >= 0.5, t >= 0.5);
        out.extend_from_slice(&match (m, lit_r, lit_t) {
            (false, ..) => [0, 0, 48],
            (true, true, false) => [255, 40, 40],
            (true, false, true) => [40, 230, 255],
            (true, true, true) => [96, 96, 96],
            (true, false, false) => [40, 40, 40],
        });
    }
    out
}

/// A row name as a file name: lower-case ASCII letters and digits, runs of anything else
/// as one `-`.
#[must_use]
pub fn file_stem(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') && !out.is_empty() {
            out.push('-');
        }
    }
    out.trim_end_matches('-').to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_stems_are_plain() {
        assert_eq!(
            file_stem("512²: 4 cascades + LiSPSM"),
            "512-4-cascades-lispsm"
        );
        assert_eq!(file_stem("constant 5e-3"), "constant-5e-3");
    }

    #[test]
    fn the_hard_error_map_tells_acne_from_leaks() {
        let reference = [1.0, 0.0, 1.0, 0.0, 1.0];
        let test = [1.0, 0.0, 0.0, 1.0, 0.0];
        let mask = [true, true, true, true, false];
        let rgb = hard_error_map(&reference, &test, &mask);
        let px: Vec<&[u8]> = rgb.chunks(3).collect();
        assert_eq!(px.len(), 5);
        assert_eq!(px[2], [255, 40, 40], "acne is red");
        assert_eq!(px[3], [40, 230, 255], "a leak is cyan");
        assert_eq!(px[4], [0, 0, 48], "outside the mask");
        assert!(
            px[0][0] > px[1][0],
            "lit agreement is lighter than shadowed agreement"
        );
        assert!(px[0][0] < 128, "agreement stays dim beside an error");
    }

    #[test]
    fn an_apng_holds_every_frame_and_refuses_a_short_one() {
        let dir = std::env::temp_dir().join(format!("gnomon-apng-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.png");
        let frames: Vec<Vec<u8>> = (0..3u8).map(|k| vec![40 * k; 3 * 4 * 2]).collect();
        write_apng(&path, 4, 2, &frames, 125).unwrap();
        let decoder = png::Decoder::new(std::io::BufReader::new(File::open(&path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let control = reader.info().animation_control.unwrap();
        assert_eq!((control.num_frames, control.num_plays), (3, 0));
        let mut buffer = vec![0; reader.output_buffer_size().unwrap()];
        for k in 0..3u8 {
            reader.next_frame(&mut buffer).unwrap();
            assert_eq!(buffer[..24], vec![40 * k; 24][..], "frame {k}");
        }
        let e = write_apng(&path, 4, 2, &[vec![0; 5]], 125).unwrap_err();
        assert!(e.contains("frame 0 has 5 bytes"), "{e}");
        assert!(write_apng(&path, 4, 2, &[], 125).is_err());
    }
}
