//! The glTF reader's bytes: buffers from the GLB chunk, `data:` URIs or files, and
//! accessors read after every range is checked (not through the `gltf` crate's reader,
//! which asserts on what it is given).

use base64::Engine;
use std::path::Path;

/// An accessor of float scalars (`width` 1) or vectors, read as one flat list.
pub(super) fn read_floats(
    accessor: &gltf::Accessor,
    buffers: &[Vec<u8>],
    what: &str,
    width: usize,
) -> Result<Vec<f32>, String> {
    use gltf::accessor::Dimensions;
    let dimensions = match width {
        1 => Dimensions::Scalar,
        3 => Dimensions::Vec3,
        _ => Dimensions::Vec4,
    };
    if accessor.data_type() != gltf::accessor::DataType::F32
        || accessor.dimensions() != dimensions
        || accessor.normalized()
    {
        return Err(format!(
            "{what}: {:?} {:?}, not float {dimensions:?} (quantised animations are not read)",
            accessor.data_type(),
            accessor.dimensions()
        ));
    }
    let (bytes, stride, count) = accessor_bytes(accessor, buffers, what)?;
    let mut out = Vec::with_capacity(count * width);
    for i in 0..count {
        for c in 0..width {
            let at = i * stride + 4 * c;
            out.push(f32::from_le_bytes([
                bytes[at],
                bytes[at + 1],
                bytes[at + 2],
                bytes[at + 3],
            ]));
        }
    }
    Ok(out)
}

pub(super) fn name(n: Option<&str>) -> String {
    n.map_or_else(String::new, |n| format!(" ({n:?})"))
}

/// Every buffer's bytes: the GLB's binary chunk, `data:` URIs, or files beside the glTF.
pub(super) fn load_buffers(
    document: &gltf::Document,
    blob: Option<&[u8]>,
    base: Option<&Path>,
) -> Result<Vec<Vec<u8>>, String> {
    let mut out = Vec::new();
    for buffer in document.buffers() {
        let what = format!("buffer {}{}", buffer.index(), name(buffer.name()));
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob
                .ok_or_else(|| format!("{what}: the GLB has no binary chunk"))?
                .to_vec(),
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (_, payload) = rest
                        .split_once(";base64,")
                        .ok_or_else(|| format!("{what}: a data URI that is not base64"))?;
                    base64::engine::general_purpose::STANDARD
                        .decode(payload)
                        .map_err(|e| format!("{what}: its base64: {e}"))?
                } else {
                    let base = base.ok_or_else(|| {
                        format!("{what}: an external file {uri:?}, and no folder to find it in")
                    })?;
                    if uri.contains("://") {
                        return Err(format!("{what}: {uri:?} is not a local file"));
                    }
                    let path = base.join(uri);
                    std::fs::read(&path).map_err(|e| format!("{what}: {}: {e}", path.display()))?
                }
            }
        };
        if data.len() < buffer.length() {
            return Err(format!(
                "{what}: {} bytes, shorter than its byteLength {}",
                data.len(),
                buffer.length()
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// The bytes of `accessor`'s elements, checked: its view inside its buffer, every element
/// inside its view. Returns (bytes of the view from the accessor's offset, stride, count).
pub(super) fn accessor_bytes<'b>(
    accessor: &gltf::Accessor,
    buffers: &'b [Vec<u8>],
    what: &str,
) -> Result<(&'b [u8], usize, usize), String> {
    if accessor.sparse().is_some() {
        return Err(format!("{what}: sparse accessors are not supported"));
    }
    let view = accessor
        .view()
        .ok_or_else(|| format!("{what}: an accessor with no buffer view"))?;
    let buffer = &buffers[view.buffer().index()];
    let view_end = view
        .offset()
        .checked_add(view.length())
        .filter(|&e| e <= view.buffer().length() && e <= buffer.len())
        .ok_or_else(|| {
            format!(
                "{what}: buffer view {} (offset {}, {} bytes) runs past its buffer's {} bytes",
                view.index(),
                view.offset(),
                view.length(),
                view.buffer().length()
            )
        })?;
    let size = accessor.size();
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(format!(
            "{what}: stride {stride} is less than the element's {size} bytes"
        ));
    }
    let count = accessor.count();
    if count == 0 {
        return Err(format!("{what}: an accessor of no elements"));
    }
    let end = (count - 1)
        .checked_mul(stride)
        .and_then(|x| x.checked_add(accessor.offset()))
        .and_then(|x| x.checked_add(size))
        .filter(|&e| e <= view.length())
        .ok_or_else(|| {
            format!(
                "{what}: accessor {} ({count} elements of {size} bytes, stride {stride}, offset \
                 {}) runs past its view's {} bytes",
                accessor.index(),
                accessor.offset(),
                view.length()
            )
        })?;
    let start = view.offset() + accessor.offset();
    debug_assert!(view.offset() + end <= view_end);
    Ok((&buffer[start..view.offset() + end], stride, count))
}
