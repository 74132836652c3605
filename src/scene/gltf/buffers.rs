//! The file's binary data: buffers (GLB chunk, data URI or a file beside the scene) and the
//! accessors into them, every offset, stride and count checked against the bytes there are.

use super::{MAX_ELEMENTS, SceneError, err};
use std::path::{Path, PathBuf};

/// The magic number that opens every GLB file.
const GLB_MAGIC: &[u8; 4] = b"glTF";

/// Checks a GLB container (12-byte header, then chunks of a 4-byte length, a 4-byte type and
/// the payload) before the `gltf` crate reads it, so a broken one is named by what is wrong
/// and where: the crate says only "expected value at line 1 column 1" for a bad magic or
/// "could not completely read the object". Returns whether the bytes are a GLB; a `.glb` file
/// that does not start with the magic is refused rather than tried as JSON.
pub(super) fn check_glb(bytes: &[u8], file: &str) -> Result<bool, SceneError> {
    let word = |at: usize| {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    if !bytes.starts_with(GLB_MAGIC) {
        if file.to_ascii_lowercase().ends_with(".glb") {
            let head: Vec<String> = bytes.iter().take(4).map(|b| format!("{b:02x}")).collect();
            return Err(err(
                file,
                format!(
                    "not a GLB file: it starts with bytes [{}], a GLB starts with the magic \
                     `glTF` (67 6c 54 46)",
                    head.join(" ")
                ),
            ));
        }
        return Ok(false);
    }
    let (Some(version), Some(declared)) = (word(4), word(8)) else {
        return Err(err(
            file,
            format!("GLB header is cut short ({} bytes; it has 12)", bytes.len()),
        ));
    };
    if version != 2 {
        return Err(err(
            file,
            format!("GLB version {version} is not supported (only 2)"),
        ));
    }
    let declared = declared as usize;
    if declared > bytes.len() {
        return Err(err(
            file,
            format!(
                "GLB header declares a length of {declared} bytes, the file holds {}",
                bytes.len()
            ),
        ));
    }
    let mut at = 12;
    let mut chunk = 0;
    while at < declared {
        let (Some(length), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(err(
                file,
                format!("GLB chunk {chunk} at byte {at}: its 8-byte header is cut short"),
            ));
        };
        let name = match &kind.to_le_bytes() {
            b"JSON" => "JSON".to_string(),
            b"BIN\0" => "BIN".to_string(),
            other => format!("type {other:02x?}"),
        };
        if chunk == 0 && name != "JSON" {
            return Err(err(
                file,
                format!("GLB chunk 0 is {name}; the first chunk must be JSON"),
            ));
        }
        let end = (at + 8).checked_add(length as usize);
        if end.is_none_or(|end| end > declared) {
            return Err(err(
                file,
                format!(
                    "GLB chunk {chunk} ({name}, at byte {at}) declares {length} bytes, past the \
                     end of the file ({declared} bytes)"
                ),
            ));
        }
        at = end.unwrap_or(declared);
        chunk += 1;
    }
    if chunk == 0 {
        return Err(err(file, "GLB file has no JSON chunk"));
    }
    Ok(true)
}

/// Resolves a URI relative to the scene's folder, refusing paths that leave it.
pub(super) fn external(folder: &Path, uri: &str, file: &str) -> Result<PathBuf, SceneError> {
    if uri.contains("://") {
        return Err(err(
            file,
            format!("`{uri}`: only data URIs and relative files are supported"),
        ));
    }
    let decoded = uri.replace("%20", " ");
    crate::files::contained_path(folder, &decoded)
        .map_err(|e| err(file, format!("file reference {e}")))
}

/// The payload of a base64 data URI; `None` when the URI is not one.
pub(super) fn data_uri(uri: &str) -> Option<Result<Vec<u8>, String>> {
    use base64::Engine;
    let rest = uri.strip_prefix("data:")?;
    let (_, payload) = rest.split_once(";base64,")?;
    Some(
        base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| e.to_string()),
    )
}

/// Every buffer of the file, in index order, each holding at least its declared length.
pub(super) struct Buffers {
    pub data: Vec<Vec<u8>>,
}

impl Buffers {
    /// Reads every buffer the document declares.
    pub fn load(gltf: &gltf::Gltf, folder: &Path, file: &str) -> Result<Buffers, SceneError> {
        let mut buffers = Buffers { data: Vec::new() };
        for b in gltf.document.buffers() {
            let data = match b.source() {
                gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                    err(
                        file,
                        format!(
                            "buffer {} refers to the GLB's BIN chunk, which the file lacks",
                            b.index()
                        ),
                    )
                })?,
                gltf::buffer::Source::Uri(uri) => match data_uri(uri) {
                    Some(r) => r.map_err(|e| {
                        err(file, format!("buffer {}: bad base64 data: {e}", b.index()))
                    })?,
                    None => external_buffer(&b, folder, uri, file)?,
                },
            };
            if data.len() < b.length() {
                return Err(err(
                    file,
                    format!(
                        "buffer {} declares {} bytes but holds {}",
                        b.index(),
                        b.length(),
                        data.len()
                    ),
                ));
            }
            buffers.data.push(data);
        }
        Ok(buffers)
    }

    /// The bytes of an accessor, checked against its view and buffer: (bytes, stride, count).
    /// An accessor without a view is zeros; a sparse one is its base (view or zeros) with the
    /// sparse values written at their indices (glTF 2.0 §3.6.2.3), then densely strided.
    fn accessor<'a>(
        &'a self,
        a: &gltf::Accessor,
        file: &str,
    ) -> Result<(std::borrow::Cow<'a, [u8]>, usize, usize), SceneError> {
        let what = format!("accessor {}", a.index());
        let count = a.count();
        if count > MAX_ELEMENTS {
            return Err(err(
                file,
                format!("{what}: count {count} is absurd (limit {MAX_ELEMENTS})"),
            ));
        }
        let elem = a.size();
        let base = match a.view() {
            Some(view) => {
                let (bytes, stride) =
                    self.view_bytes(&view, a.offset(), count, elem, &what, file)?;
                if a.sparse().is_none() {
                    return Ok((std::borrow::Cow::Borrowed(bytes), stride, count));
                }
                // Densely packed, so the sparse values can be written in place.
                let mut dense = vec![0u8; count * elem];
                for i in 0..count {
                    dense[i * elem..(i + 1) * elem]
                        .copy_from_slice(&bytes[i * stride..i * stride + elem]);
                }
                dense
            }
            None => vec![0u8; count * elem],
        };
        let mut dense = base;
        if let Some(sparse) = a.sparse() {
            self.apply_sparse(&sparse, &mut dense, count, elem, &what, file)?;
        }
        Ok((std::borrow::Cow::Owned(dense), elem, count))
    }

    /// The bytes `count` elements of `elem` bytes take at `offset` in a view: (bytes, stride).
    fn view_bytes<'a>(
        &'a self,
        view: &gltf::buffer::View,
        offset: usize,
        count: usize,
        elem: usize,
        what: &str,
        file: &str,
    ) -> Result<(&'a [u8], usize), SceneError> {
        let buffer = self.data.get(view.buffer().index()).ok_or_else(|| {
            err(
                file,
                format!("{what}: buffer {} is missing", view.buffer().index()),
            )
        })?;
        let stride = view.stride().unwrap_or(elem);
        if stride < elem {
            return Err(err(
                file,
                format!("{what}: stride {stride} is smaller than its element ({elem} bytes)"),
            ));
        }
        let needed = if count == 0 {
            0
        } else {
            stride * (count - 1) + elem
        };
        let view_end = view.offset().checked_add(view.length());
        if view_end.is_none_or(|end| end > buffer.len()) {
            return Err(err(
                file,
                format!(
                    "buffer view {} (offset {}, length {}) runs past the end of buffer {} ({} bytes)",
                    view.index(),
                    view.offset(),
                    view.length(),
                    view.buffer().index(),
                    buffer.len()
                ),
            ));
        }
        if offset
            .checked_add(needed)
            .is_none_or(|end| end > view.length())
        {
            return Err(err(
                file,
                format!(
                    "{what} ({count} elements of {elem} bytes at offset {offset}) runs past buffer view {} ({} bytes)",
                    view.index(),
                    view.length()
                ),
            ));
        }
        let start = view.offset() + offset;
        Ok((&buffer[start..start + needed], stride))
    }

    /// Writes a sparse accessor's values over its dense elements; indices must rise strictly
    /// and stay below the count (as the specification requires).
    fn apply_sparse(
        &self,
        sparse: &gltf::accessor::sparse::Sparse,
        dense: &mut [u8],
        count: usize,
        elem: usize,
        what: &str,
        file: &str,
    ) -> Result<(), SceneError> {
        use gltf::accessor::sparse::IndexType;
        let n = sparse.count();
        if n > count {
            return Err(err(
                file,
                format!("{what}: {n} sparse values for {count} elements"),
            ));
        }
        let indices = sparse.indices();
        let index_size = match indices.index_type() {
            IndexType::U8 => 1,
            IndexType::U16 => 2,
            IndexType::U32 => 4,
        };
        let sparse_what = format!("{what}'s sparse indices");
        let (index_bytes, _) = self.view_bytes(
            &indices.view(),
            indices.offset(),
            n,
            index_size,
            &sparse_what,
            file,
        )?;
        let values = sparse.values();
        let values_what = format!("{what}'s sparse values");
        let (value_bytes, _) =
            self.view_bytes(&values.view(), values.offset(), n, elem, &values_what, file)?;
        let mut last = None;
        for k in 0..n {
            let at = k * index_size;
            let index = match index_size {
                1 => usize::from(index_bytes[at]),
                2 => usize::from(u16::from_le_bytes([index_bytes[at], index_bytes[at + 1]])),
                _ => u32::from_le_bytes([
                    index_bytes[at],
                    index_bytes[at + 1],
                    index_bytes[at + 2],
                    index_bytes[at + 3],
                ]) as usize,
            };
            if index >= count || last.is_some_and(|l| index <= l) {
                return Err(err(
                    file,
                    format!(
                        "{what}: sparse index {index} (entry {k}) is out of order or not below the count {count}"
                    ),
                ));
            }
            last = Some(index);
            dense[index * elem..(index + 1) * elem]
                .copy_from_slice(&value_bytes[k * elem..(k + 1) * elem]);
        }
        Ok(())
    }

    /// A float accessor of one of the dimensions `dims`, each element widened to 4 values
    /// (the missing ones 0).
    pub fn floats(
        &self,
        a: &gltf::Accessor,
        file: &str,
        dims: &[gltf::accessor::Dimensions],
    ) -> Result<Vec<[f32; 4]>, SceneError> {
        if a.data_type() != gltf::accessor::DataType::F32 {
            return Err(err(
                file,
                format!(
                    "accessor {} must hold 32-bit floats (found {:?})",
                    a.index(),
                    a.data_type()
                ),
            ));
        }
        if !dims.contains(&a.dimensions()) {
            return Err(err(
                file,
                format!(
                    "accessor {} has type {:?}; expected one of {dims:?}",
                    a.index(),
                    a.dimensions()
                ),
            ));
        }
        let n = a.dimensions().multiplicity();
        let (bytes, stride, count) = self.accessor(a, file)?;
        let mut out = Vec::with_capacity(count);
        for i in 0..count {
            let mut v = [0.0f32; 4];
            for (k, slot) in v.iter_mut().enumerate().take(n) {
                let at = i * stride + k * 4;
                *slot =
                    f32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]);
            }
            out.push(v);
        }
        Ok(out)
    }

    /// A SCALAR accessor of unsigned 8-, 16- or 32-bit triangle indices.
    pub fn indices(&self, a: &gltf::Accessor, file: &str) -> Result<Vec<u32>, SceneError> {
        use gltf::accessor::DataType;
        if a.dimensions() != gltf::accessor::Dimensions::Scalar {
            return Err(err(
                file,
                format!("index accessor {} must be SCALAR", a.index()),
            ));
        }
        let (bytes, stride, count) = self.accessor(a, file)?;
        let mut out = Vec::with_capacity(count);
        for i in 0..count {
            let at = i * stride;
            out.push(match a.data_type() {
                DataType::U8 => u32::from(bytes[at]),
                DataType::U16 => u32::from(u16::from_le_bytes([bytes[at], bytes[at + 1]])),
                DataType::U32 => {
                    u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
                }
                other => {
                    return Err(err(
                        file,
                        format!("index accessor {} has component type {other:?}", a.index()),
                    ));
                }
            });
        }
        Ok(out)
    }
}

/// A buffer in a file beside the scene, read up to its declared length.
fn external_buffer(
    b: &gltf::Buffer,
    folder: &Path,
    uri: &str,
    file: &str,
) -> Result<Vec<u8>, SceneError> {
    let path = external(folder, uri, file)?;
    let declared = b.length() as u64;
    if declared > crate::files::MAX_BINARY_BYTES {
        return Err(err(
            file,
            format!(
                "buffer {} declares {declared} bytes; the limit is {}",
                b.index(),
                crate::files::MAX_BINARY_BYTES
            ),
        ));
    }
    // Only the declared bytes are read: a larger file (or one that keeps growing) is never
    // read past what the accessors can use.
    crate::files::read_prefix(&path, declared).map_err(|e| {
        err(
            file,
            format!("buffer {}: cannot read {}: {e}", b.index(), path.display()),
        )
    })
}
