//! Art direction of a scene made in the editor, kept in a sidecar file next to the scene
//! (`still_life.gltf` → `still_life.art.json`) and applied on every load, so the CLI, CI and
//! the editor render the same art-directed scene:
//! - material overrides: per material name, the same keys as a glTF material's `extras`
//!   (`docs/material.md`), noise settings included;
//! - PaintFX: control values painted per vertex, stored as offsets from the file's own values
//!   per control channel;
//! - proxies: primitives that write only the control maps (thesis 6.1, P in M_fx).
//!
//! The glTF file itself is never rewritten: it stays the DCC tool's asset, and the sidecar is
//! small, diffable text. Why not a glTF writer: `docs/art-direction.md`.

use super::material::CHANNELS;
use super::{Mesh, Proxy, Scene, Vertex};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub const FORMAT: &str = "atelier-art/1";

/// Why a sidecar cannot be read or written; `path` is the sidecar.
#[derive(Debug, thiserror::Error)]
pub enum ArtError {
    #[error("{}: cannot read: {source}", .path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    /// Not JSON of a [`SceneArt`]; `line` and `col` (1-based) are where the parser stopped.
    #[error("{}: not an art-direction file: {source}", .path.display())]
    Malformed {
        path: PathBuf,
        line: usize,
        col: usize,
        source: serde_json::Error,
    },
    #[error("{}: format `{found}` is not `{FORMAT}`", .path.display())]
    Format { path: PathBuf, found: String },
    #[error("{}: proxy `{name}`: {source}", .path.display())]
    Proxy {
        path: PathBuf,
        name: String,
        source: ProxyError,
    },
    /// A material override no shader could read (JSON has no NaN, but 1e300 is infinite as
    /// the 32-bit float the scene pass gets).
    #[error("{}: material `{material}`: key `{key}`: value {value:e} is not a finite 32-bit number", .path.display())]
    Material {
        path: PathBuf,
        material: String,
        key: String,
        value: f64,
    },
    #[error("{}: cannot remove: {source}", .path.display())]
    Remove {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{source}")]
    Serialize { source: serde_json::Error },
    #[error("{}: {source}", .path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// For front ends that still report errors as text.
impl From<ArtError> for String {
    fn from(e: ArtError) -> String {
        e.to_string()
    }
}

/// Why a proxy's settings cannot make a shape.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProxyError {
    #[error("center and size must be finite, and sizes > 0")]
    Shape,
    #[error("unknown channel `{channel}`")]
    UnknownChannel { channel: String },
    #[error("channel `{channel}` is not finite")]
    NotFinite { channel: String },
}

/// A scene's art direction (the sidecar's content).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneArt {
    pub format: String,
    /// Material name → painterly keys that replace the file's (`extras` syntax).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub materials: BTreeMap<String, serde_json::Map<String, serde_json::Value>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub paint: Vec<MeshPaint>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub proxies: Vec<ProxyShape>,
}

/// Painted offsets of one mesh (a glTF primitive, in the order the scene lists them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshPaint {
    /// Index in the scene's mesh list and the mesh's name and vertex count, checked on load
    /// so paint made for another version of the file is not smeared over the wrong vertices.
    pub mesh: usize,
    pub name: String,
    pub vertices: usize,
    /// Control channel (`pigment.density`, …) → vertex index → offset.
    pub channels: BTreeMap<String, BTreeMap<u32, f32>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Primitive {
    Sphere,
    Box,
}

/// A proxy made in the editor: a primitive placed in the world whose control values are
/// added into the control maps inside its footprint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProxyShape {
    pub name: String,
    pub primitive: Primitive,
    pub center: [f32; 3],
    /// Diameter (sphere) or edge lengths (box) along x, y, z.
    pub size: [f32; 3],
    /// See [`Proxy::feather`].
    #[serde(default)]
    pub feather: f32,
    /// Control channel → the value the proxy adds.
    #[serde(default)]
    pub controls: BTreeMap<String, f32>,
}

/// Control offsets and proxy values are clamped to the range the control maps use
/// (thesis: ±1 per channel; the parameter sweep also drives ±4).
pub const CONTROL_LIMIT: f32 = 4.0;

/// The first number in a JSON value (nested objects and arrays included) that is infinite as
/// an f32, with where it is below the value (`.pigment.variation.intensity`, `[1]`; empty for
/// the value itself). Painterly keys are f32 in the scene pass.
pub(crate) fn f32_overflow(value: &serde_json::Value) -> Option<(String, f64)> {
    match value {
        serde_json::Value::Number(n) => n
            .as_f64()
            .filter(|x| !(*x as f32).is_finite())
            .map(|x| (String::new(), x)),
        serde_json::Value::Array(items) => items
            .iter()
            .enumerate()
            .find_map(|(i, v)| f32_overflow(v).map(|(inner, x)| (format!("[{i}]{inner}"), x))),
        serde_json::Value::Object(map) => map
            .iter()
            .find_map(|(k, v)| f32_overflow(v).map(|(inner, x)| (format!(".{k}{inner}"), x))),
        _ => None,
    }
}

/// The sidecar of a scene file.
pub fn path_for(scene: &Path) -> PathBuf {
    let stem = scene
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "scene".to_string());
    scene.with_file_name(format!("{stem}.art.json"))
}

/// (map, channel) of a channel name, `pigment.density` → (0, 2).
pub fn channel_slot(name: &str) -> Option<(usize, usize)> {
    CHANNELS
        .iter()
        .position(|c| *c == name)
        .map(|i| (i / 3, i % 3))
}

impl SceneArt {
    pub fn new() -> SceneArt {
        SceneArt {
            format: FORMAT.to_string(),
            ..Default::default()
        }
    }

    pub fn is_empty(&self) -> bool {
        self.materials.is_empty() && self.paint.is_empty() && self.proxies.is_empty()
    }

    /// Reads a sidecar; a missing file is no art direction.
    pub fn read(path: &Path) -> Result<SceneArt, ArtError> {
        let text = match crate::files::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(SceneArt::new()),
            Err(source) => {
                return Err(ArtError::Read {
                    path: path.to_path_buf(),
                    source,
                });
            }
        };
        let art: SceneArt = serde_json::from_str(&text).map_err(|source| ArtError::Malformed {
            path: path.to_path_buf(),
            line: source.line(),
            col: source.column(),
            source,
        })?;
        if art.format != FORMAT {
            return Err(ArtError::Format {
                path: path.to_path_buf(),
                found: art.format,
            });
        }
        for (material, keys) in &art.materials {
            for (key, value) in keys {
                if let Some((inner, value)) = f32_overflow(value) {
                    return Err(ArtError::Material {
                        path: path.to_path_buf(),
                        material: material.clone(),
                        key: format!("{key}{inner}"),
                        value,
                    });
                }
            }
        }
        for proxy in &art.proxies {
            proxy.check().map_err(|source| ArtError::Proxy {
                path: path.to_path_buf(),
                name: proxy.name.clone(),
                source,
            })?;
        }
        Ok(art)
    }

    /// The art direction of the scene file at `scene` (its sidecar; none: empty).
    pub fn of_scene(scene: &Path) -> Result<SceneArt, super::SceneError> {
        let sidecar = path_for(scene);
        SceneArt::read(&sidecar).map_err(|e| {
            // Every `ArtError` starts with the sidecar's path, which `SceneError` prints
            // itself: the message named the path twice.
            let file = sidecar.display().to_string();
            let message = e.to_string();
            let what = message
                .strip_prefix(&format!("{file}: "))
                .unwrap_or(&message)
                .to_string();
            super::SceneError { file, what }
        })
    }

    /// Writes atomically; an empty art direction removes the file.
    pub fn write(&self, path: &Path) -> Result<(), ArtError> {
        if self.is_empty() {
            return match std::fs::remove_file(path) {
                Ok(()) => Ok(()),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
                Err(source) => Err(ArtError::Remove {
                    path: path.to_path_buf(),
                    source,
                }),
            };
        }
        self.write_always(path)
    }

    /// Writes atomically, even when empty (an autosave records that everything was reset).
    pub fn write_always(&self, path: &Path) -> Result<(), ArtError> {
        let mut text =
            serde_json::to_string_pretty(self).map_err(|source| ArtError::Serialize { source })?;
        text.push('\n');
        crate::files::write_atomically(path, text.as_bytes()).map_err(|source| ArtError::Write {
            path: path.to_path_buf(),
            source,
        })
    }

    /// The painted offset of one channel of one vertex.
    pub fn offset(&self, mesh: usize, channel: &str, vertex: u32) -> f32 {
        self.paint
            .iter()
            .find(|p| p.mesh == mesh)
            .and_then(|p| p.channels.get(channel))
            .and_then(|c| c.get(&vertex))
            .copied()
            .unwrap_or(0.0)
    }

    /// The paint record of a mesh, created empty when missing.
    pub fn paint_of(&mut self, mesh: usize, name: &str, vertices: usize) -> &mut MeshPaint {
        let at = match self.paint.iter().position(|p| p.mesh == mesh) {
            Some(i) => i,
            None => {
                self.paint.push(MeshPaint {
                    mesh,
                    name: name.to_string(),
                    vertices,
                    channels: BTreeMap::new(),
                });
                self.paint.sort_by_key(|p| p.mesh);
                self.paint.iter().position(|p| p.mesh == mesh).unwrap_or(0)
            }
        };
        &mut self.paint[at]
    }

    /// Drops empty channels and meshes (after a reset), so an untouched scene writes no file.
    pub fn tidy(&mut self) {
        for p in &mut self.paint {
            for c in p.channels.values_mut() {
                c.retain(|_, v| *v != 0.0);
            }
            p.channels.retain(|_, c| !c.is_empty());
        }
        self.paint.retain(|p| !p.channels.is_empty());
        self.materials.retain(|_, m| !m.is_empty());
    }

    /// Applies the art direction to a freshly imported scene. What no longer fits the file
    /// (a renamed material, a mesh whose vertex count changed) is skipped with a warning.
    pub fn apply(&self, scene: &mut Scene, file: &str) -> Vec<String> {
        let mut warnings = Vec::new();
        for (name, keys) in &self.materials {
            let Some(m) = scene.materials.iter_mut().find(|m| &m.name == name) else {
                warnings.push(format!(
                    "{file}: material `{name}` is not in the scene; its overrides are ignored"
                ));
                continue;
            };
            let value = serde_json::Value::Object(keys.clone());
            warnings.extend(
                m.painterly
                    .apply_extras(&value, name)
                    .into_iter()
                    .map(|w| format!("{file}: {w}")),
            );
        }
        for p in &self.paint {
            let fits = scene
                .meshes
                .get(p.mesh)
                .is_some_and(|m| m.name == p.name && m.vertices.len() == p.vertices);
            if !fits {
                warnings.push(format!(
                    "{file}: paint for mesh {} `{}` ({} vertices) does not fit the scene any more; ignored",
                    p.mesh, p.name, p.vertices
                ));
                continue;
            }
            let mesh = &mut scene.meshes[p.mesh];
            for (channel, values) in &p.channels {
                let Some((map, c)) = channel_slot(channel) else {
                    warnings.push(format!(
                        "{file}: paint of mesh `{}`: unknown channel `{channel}` ignored",
                        p.name
                    ));
                    continue;
                };
                for (v, offset) in values {
                    if let Some(vertex) = mesh.vertices.get_mut(*v as usize)
                        && offset.is_finite()
                    {
                        vertex.control[map][c] += offset.clamp(-CONTROL_LIMIT, CONTROL_LIMIT);
                    }
                }
            }
        }
        for proxy in &self.proxies {
            match proxy.mesh() {
                Ok(mesh) => scene.meshes.push(mesh),
                Err(why) => {
                    warnings.push(format!("{file}: proxy `{}`: {why}; ignored", proxy.name))
                }
            }
        }
        warnings
    }
}

impl ProxyShape {
    /// Checks the settings; returns the control values every vertex carries.
    pub fn check(&self) -> Result<[[f32; 4]; 4], ProxyError> {
        let finite = self.center.iter().chain(&self.size).all(|v| v.is_finite());
        if !finite || self.size.iter().any(|s| *s <= 0.0) {
            return Err(ProxyError::Shape);
        }
        let mut control = [[0.0f32; 4]; 4];
        for (channel, value) in &self.controls {
            let (map, c) = channel_slot(channel).ok_or_else(|| ProxyError::UnknownChannel {
                channel: channel.clone(),
            })?;
            if !value.is_finite() {
                return Err(ProxyError::NotFinite {
                    channel: channel.clone(),
                });
            }
            control[map][c] = value.clamp(-CONTROL_LIMIT, CONTROL_LIMIT);
        }
        Ok(control)
    }

    /// The proxy as a scene mesh: unit geometry scaled and moved into place, every vertex
    /// carrying the proxy's control values.
    pub fn mesh(&self) -> Result<Mesh, ProxyError> {
        let control = self.check()?;
        let (positions, normals, uvs, indices) = match self.primitive {
            Primitive::Sphere => super::generate::uv_sphere(0.5, 16, 24),
            Primitive::Box => super::generate::cuboid(glam::Vec3::ONE),
        };
        let vertices = positions
            .iter()
            .zip(&normals)
            .zip(&uvs)
            .map(|((p, n), t)| Vertex {
                position: *p,
                normal: *n,
                uv: *t,
                control,
            })
            .collect();
        Ok(Mesh {
            name: self.name.clone(),
            proxy: Some(Proxy {
                feather: self.feather.clamp(0.0, 1.0),
            }),
            vertices,
            indices,
            material: None,
            world_from_mesh: glam::Mat4::from_scale_rotation_translation(
                glam::Vec3::from(self.size),
                glam::Quat::IDENTITY,
                glam::Vec3::from(self.center),
            ),
            node: None,
            morph: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_malformed_sidecar_is_refused_at_its_line_and_column() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("still_life.art.json");
        // The second line ends after `"format": `: the value is missing at line 2.
        std::fs::write(&path, "{\n  \"format\": }\n").expect("write");
        match SceneArt::read(&path) {
            Err(ArtError::Malformed {
                path: p, line, col, ..
            }) => {
                assert_eq!(p, path);
                assert_eq!((line, col), (2, 13));
            }
            other => panic!("{other:?}"),
        }
        let e = SceneArt::read(&path).expect_err("malformed");
        assert!(
            e.to_string()
                .starts_with(&format!("{}: not an art-direction file: ", path.display())),
            "{e}"
        );
    }

    #[test]
    fn a_bad_proxy_names_itself_and_the_channel() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("s.art.json");
        let mut art = SceneArt::new();
        art.proxies.push(ProxyShape {
            name: "glow".to_string(),
            primitive: Primitive::Sphere,
            center: [0.0; 3],
            size: [1.0; 3],
            feather: 0.0,
            controls: BTreeMap::from([("pigment.nope".to_string(), 1.0)]),
        });
        art.write(&path).expect("written");
        let e = SceneArt::read(&path).expect_err("unknown channel");
        assert!(
            matches!(&e, ArtError::Proxy { name, source: ProxyError::UnknownChannel { channel }, .. }
                if name == "glow" && channel == "pigment.nope"),
            "{e:?}"
        );
        assert_eq!(
            e.to_string(),
            format!(
                "{}: proxy `glow`: unknown channel `pigment.nope`",
                path.display()
            )
        );
    }
}
