//! Materials and the textures they use: base colour, normal map and the painterly parameters
//! of the material's `extras`.

use super::buffers::{Buffers, data_uri, external};
use super::{MAX_TEXTURE_SIDE, SceneError, err};
use crate::scene::material::Painterly;
use crate::scene::{Material, Texture};
use std::path::Path;

/// Decodes an image file's bytes to RGBA8, checking its size from the header first.
pub(super) fn decode_image(bytes: &[u8], file: &str, what: &str) -> Result<Texture, SceneError> {
    let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| err(file, format!("{what}: {e}")))?;
    let (w, h) = reader
        .into_dimensions()
        .map_err(|e| err(file, format!("{what}: cannot read the image header: {e}")))?;
    if w == 0 || h == 0 || w > MAX_TEXTURE_SIDE || h > MAX_TEXTURE_SIDE {
        return Err(err(
            file,
            format!("{what} is {w}x{h} px; textures must be 1..={MAX_TEXTURE_SIDE} px per side"),
        ));
    }
    let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| err(file, format!("{what}: {e}")))?;
    let img = reader
        .decode()
        .map_err(|e| err(file, format!("{what}: cannot decode: {e}")))?;
    let rgba = img.to_rgba8();
    Ok(Texture {
        width: rgba.width(),
        height: rgba.height(),
        rgba8: rgba.into_raw(),
        srgb: true,
    })
}

/// Decodes each image once per colour space (a file could serve as colour and as data).
struct TextureLoader<'a> {
    buffers: &'a Buffers,
    folder: &'a Path,
    file: &'a str,
    textures: Vec<Texture>,
    /// image → [data, sRGB] → texture.
    of_image: Vec<[Option<usize>; 2]>,
}

impl TextureLoader<'_> {
    fn load(&mut self, image: gltf::image::Image, srgb: bool) -> Result<usize, SceneError> {
        if let Some(t) = self.of_image[image.index()][usize::from(srgb)] {
            return Ok(t);
        }
        let what = format!("image {}", image.index());
        let encoded = self.encoded(&image, &what)?;
        let mut texture = decode_image(&encoded, self.file, &what)?;
        texture.srgb = srgb;
        self.textures.push(texture);
        self.of_image[image.index()][usize::from(srgb)] = Some(self.textures.len() - 1);
        Ok(self.textures.len() - 1)
    }

    /// The image file's bytes: from a buffer view, a data URI or a file beside the scene.
    fn encoded(&self, image: &gltf::image::Image, what: &str) -> Result<Vec<u8>, SceneError> {
        let file = self.file;
        Ok(match image.source() {
            gltf::image::Source::View { view, .. } => {
                let buffer = self
                    .buffers
                    .data
                    .get(view.buffer().index())
                    .ok_or_else(|| err(file, format!("{what}: buffer is missing")))?;
                let end = view.offset() + view.length();
                if end > buffer.len() {
                    return Err(err(
                        file,
                        format!("{what}: buffer view {} runs past its buffer", view.index()),
                    ));
                }
                buffer[view.offset()..end].to_vec()
            }
            gltf::image::Source::Uri { uri, .. } => match data_uri(uri) {
                Some(r) => r.map_err(|e| err(file, format!("{what}: bad base64 data: {e}")))?,
                None => {
                    let path = external(self.folder, uri, file)?;
                    crate::files::read(&path, crate::files::MAX_BINARY_BYTES).map_err(|e| {
                        err(file, format!("{what}: cannot read {}: {e}", path.display()))
                    })?
                }
            },
        })
    }
}

/// Each image names where its bytes are, as the spec requires: a `uri`, or a `bufferView`
/// with its `mimeType` (the `gltf` crate unwraps these when asked for the image's source).
fn check_image_sources(doc: &gltf::Document, file: &str) -> Result<(), SceneError> {
    for (i, image) in doc.as_json().images.iter().enumerate() {
        match (&image.uri, &image.buffer_view, &image.mime_type) {
            (None, None, _) => {
                return Err(err(
                    file,
                    format!("image {i} has neither a `uri` nor a `bufferView`"),
                ));
            }
            (_, Some(_), None) => {
                return Err(err(
                    file,
                    format!("image {i} is in a `bufferView` but has no `mimeType`"),
                ));
            }
            _ => {}
        }
    }
    Ok(())
}

/// Every material of the file, in index order, and the textures they use.
pub(super) fn read(
    doc: &gltf::Document,
    buffers: &Buffers,
    folder: &Path,
    file: &str,
    warnings: &mut Vec<String>,
) -> Result<(Vec<Material>, Vec<Texture>), SceneError> {
    check_image_sources(doc, file)?;
    let mut loader = TextureLoader {
        buffers,
        folder,
        file,
        textures: Vec::new(),
        of_image: vec![[None, None]; doc.images().len()],
    };
    let mut materials = Vec::new();
    for m in doc.materials() {
        materials.push(material(doc, &m, &mut loader, warnings)?);
    }
    Ok((materials, loader.textures))
}

fn material(
    doc: &gltf::Document,
    m: &gltf::Material,
    loader: &mut TextureLoader,
    warnings: &mut Vec<String>,
) -> Result<Material, SceneError> {
    let pbr = m.pbr_metallic_roughness();
    let base_color_texture = match pbr.base_color_texture() {
        Some(info) => Some(loader.load(info.texture().source(), true)?),
        None => None,
    };
    let (normal_texture, normal_scale) = match m.normal_texture() {
        Some(info) => (
            Some(loader.load(info.texture().source(), false)?),
            info.scale(),
        ),
        None => (None, 1.0),
    };
    let alpha_cutoff = match m.alpha_mode() {
        gltf::material::AlphaMode::Opaque => None,
        gltf::material::AlphaMode::Mask => Some(m.alpha_cutoff().unwrap_or(0.5)),
        gltf::material::AlphaMode::Blend => Some(0.5),
    };
    let name = m.name().unwrap_or("material").to_string();
    let finite = |x: f32| x.is_finite();
    if !pbr.base_color_factor().into_iter().all(finite) || !alpha_cutoff.is_none_or(finite) {
        return Err(err(
            loader.file,
            format!(
                "material `{name}`: baseColorFactor {:?} and alphaCutoff must be finite 32-bit numbers",
                pbr.base_color_factor()
            ),
        ));
    }
    let mut painterly = Painterly::from_pbr(pbr.roughness_factor(), pbr.metallic_factor());
    if let Some(raw) = m.extras() {
        match serde_json::from_str::<serde_json::Value>(raw.get()) {
            Ok(v) => {
                // JSON has no NaN, but 1e300 is infinite as the f32 the scene pass reads.
                if let Some(map) = v.as_object()
                    && let Some((key, inner, x)) = map.iter().find_map(|(k, v)| {
                        crate::scene::art::f32_overflow(v).map(|(inner, x)| (k, inner, x))
                    })
                {
                    return Err(err(
                        loader.file,
                        format!(
                            "material `{name}`: extras key `{key}{inner}`: value {x:e} is not a finite 32-bit number"
                        ),
                    ));
                }
                warnings.extend(painterly.apply_extras(&v, &name));
            }
            Err(e) => warnings.push(format!(
                "material `{name}`: extras are not JSON ({e}); ignored"
            )),
        }
    }
    let specular_texture = match painterly.specular_map {
        Some(i) => match doc.textures().nth(i) {
            Some(t) => Some(loader.load(t.source(), false)?),
            None => {
                warnings.push(format!(
                    "material `{name}`: extras key `specular_map` names texture {i}, but the file has {} texture(s); ignored",
                    doc.textures().len()
                ));
                None
            }
        },
        None => None,
    };
    Ok(Material {
        name,
        base_color: pbr.base_color_factor(),
        base_color_texture,
        normal_texture,
        specular_texture,
        normal_scale: if normal_scale.is_finite() {
            normal_scale
        } else {
            1.0
        },
        alpha_cutoff,
        painterly,
    })
}
