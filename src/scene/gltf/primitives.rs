//! Triangle primitives: positions, normals, UVs and the control attributes as vertices, their
//! indices, and the morph targets of the control attributes, positions and normals.

use super::buffers::Buffers;
use super::{SceneError, err};
use crate::scene::{CONTROL_ATTRIBUTES, ControlMorph, Mesh, Vertex};
use glam::{Mat4, Vec3};

/// The JSON as written: the `gltf` crate models only POSITION, NORMAL and TANGENT in morph
/// targets, and the control attributes' targets are read from here. Parsed a second time only
/// when some primitive has morph targets; `Null` otherwise.
pub(super) fn raw_json(doc: &gltf::Document, bytes: &[u8]) -> serde_json::Value {
    let has_targets = doc
        .meshes()
        .any(|m| m.primitives().any(|p| p.morph_targets().len() > 0));
    if !has_targets {
        return serde_json::Value::Null;
    }
    let json: std::borrow::Cow<[u8]> = if bytes.starts_with(b"glTF") {
        gltf::Glb::from_slice(bytes)
            .map(|g| g.json)
            .unwrap_or(std::borrow::Cow::Borrowed(bytes))
    } else {
        std::borrow::Cow::Borrowed(bytes)
    };
    serde_json::from_slice(&json).unwrap_or(serde_json::Value::Null)
}

/// The vertex attributes of a primitive, each as long as POSITION.
struct Attributes {
    positions: Vec<[f32; 4]>,
    normals: Option<Vec<[f32; 4]>>,
    uvs: Option<Vec<[f32; 4]>>,
    /// Per control attribute of [`CONTROL_ATTRIBUTES`].
    controls: Vec<Option<Vec<[f32; 4]>>>,
}

/// A triangle primitive as a mesh placed at `world` (`proxy`, `node` and `morph` unset).
pub(super) fn read_primitive(
    buffers: &Buffers,
    mesh: &gltf::Mesh,
    prim: &gltf::Primitive,
    world: Mat4,
    file: &str,
) -> Result<Mesh, SceneError> {
    let name = mesh.name().unwrap_or("mesh").to_string();
    let at = |what: &str| {
        format!(
            "mesh {} `{name}` primitive {}: {what}",
            mesh.index(),
            prim.index()
        )
    };
    if prim.mode() != gltf::mesh::Mode::Triangles {
        return Err(err(
            file,
            at(&format!(
                "mode {:?} is not supported; use triangles",
                prim.mode()
            )),
        ));
    }
    let attributes = read_attributes(buffers, prim, file, &at)?;
    let n = attributes.positions.len();
    let indices = match prim.indices() {
        Some(a) => buffers.indices(&a, file)?,
        None => (0..n as u32).collect(),
    };
    if indices.len() % 3 != 0 {
        return Err(err(
            file,
            at(&format!(
                "{} indices is not a whole number of triangles",
                indices.len()
            )),
        ));
    }
    if let Some(bad) = indices.iter().find(|&&i| i as usize >= n) {
        return Err(err(
            file,
            at(&format!("index {bad} is out of range ({n} vertices)")),
        ));
    }
    Ok(Mesh {
        name,
        proxy: None,
        vertices: vertices(attributes, &indices),
        indices,
        material: prim.material().index(),
        world_from_mesh: world,
        node: None,
        morph: None,
    })
}

fn read_attributes(
    buffers: &Buffers,
    prim: &gltf::Primitive,
    file: &str,
    at: &dyn Fn(&str) -> String,
) -> Result<Attributes, SceneError> {
    use gltf::accessor::Dimensions::{Vec2, Vec3 as D3, Vec4};
    let positions = prim
        .get(&gltf::Semantic::Positions)
        .ok_or_else(|| err(file, at("has no POSITION attribute")))?;
    let positions = buffers.floats(&positions, file, &[D3])?;
    let n = positions.len();
    let check_len = |v: &Vec<[f32; 4]>, what: &str| {
        if v.len() == n {
            Ok(())
        } else {
            Err(err(
                file,
                at(&format!(
                    "{what} has {} elements but POSITION has {n}",
                    v.len()
                )),
            ))
        }
    };
    let normals = match prim.get(&gltf::Semantic::Normals) {
        Some(a) => {
            let v = buffers.floats(&a, file, &[D3])?;
            check_len(&v, "NORMAL")?;
            Some(v)
        }
        None => None,
    };
    let uvs = match prim.get(&gltf::Semantic::TexCoords(0)) {
        Some(a) => {
            let v = buffers.floats(&a, file, &[Vec2])?;
            check_len(&v, "TEXCOORD_0")?;
            Some(v)
        }
        None => None,
    };
    let mut controls: Vec<Option<Vec<[f32; 4]>>> = Vec::new();
    for attr in CONTROL_ATTRIBUTES {
        let semantic = gltf::Semantic::Extras(attr.trim_start_matches('_').to_string());
        controls.push(match prim.get(&semantic) {
            Some(a) => {
                let v = buffers.floats(&a, file, &[D3, Vec4])?;
                check_len(&v, attr)?;
                Some(v)
            }
            None => None,
        });
    }
    Ok(Attributes {
        positions,
        normals,
        uvs,
        controls,
    })
}

/// The vertices of checked attributes; smooth normals where the file ships none.
fn vertices(attributes: Attributes, indices: &[u32]) -> Vec<Vertex> {
    let Attributes {
        positions,
        normals,
        uvs,
        controls,
    } = attributes;
    let normals = match normals {
        Some(v) => v.into_iter().map(|p| [p[0], p[1], p[2]]).collect(),
        None => smooth_normals(&positions, indices),
    };
    (0..positions.len())
        .map(|i| {
            let mut control = [[0.0f32; 4]; 4];
            for (k, c) in controls.iter().enumerate() {
                if let Some(values) = c {
                    control[k] = values[i];
                }
            }
            Vertex {
                position: [positions[i][0], positions[i][1], positions[i][2]],
                normal: normals[i],
                uv: uvs
                    .as_ref()
                    .map(|u| [u[i][0], u[i][1]])
                    .unwrap_or([0.0, 0.0]),
                control,
            }
        })
        .collect()
}

/// The morph targets of a primitive: its control attributes (keyframed control values), its
/// positions and its normals. TANGENT targets are ignored with a warning (the scene pass
/// uses no tangents).
#[allow(clippy::too_many_arguments)]
pub(super) fn read_control_morph(
    doc: &gltf::Document,
    buffers: &Buffers,
    targets: &serde_json::Value,
    weights: &[f32],
    vertices: usize,
    file: &str,
    what: &str,
    warnings: &mut Vec<String>,
) -> Result<Option<ControlMorph>, SceneError> {
    let Some(list) = targets.as_array() else {
        return Ok(None);
    };
    let mut out = Vec::new();
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut any = false;
    let mut tangents = false;
    for (t, target) in list.iter().enumerate() {
        let mut maps: [Option<Vec<[f32; 4]>>; 4] = Default::default();
        for (k, attr) in CONTROL_ATTRIBUTES.iter().enumerate() {
            let Some(index) = target.get(*attr) else {
                continue;
            };
            let at = |e: &str| format!("{what}: morph target {t}: {attr}{e}");
            maps[k] = Some(morph_values(doc, buffers, index, vertices, file, &at)?);
            any = true;
        }
        let mut geometry = |attr: &str| -> Result<Option<Vec<[f32; 4]>>, SceneError> {
            let Some(index) = target.get(attr) else {
                return Ok(None);
            };
            let at = |e: &str| format!("{what}: morph target {t}: {attr}{e}");
            any = true;
            morph_values(doc, buffers, index, vertices, file, &at).map(Some)
        };
        positions.push(geometry("POSITION")?);
        normals.push(geometry("NORMAL")?);
        tangents |= target.get("TANGENT").is_some();
        out.push(maps);
    }
    if tangents {
        warnings.push(format!(
            "{what}: morph targets of TANGENT are ignored (the scene pass uses no tangents)"
        ));
    }
    if !any {
        return Ok(None);
    }
    let mut default_weights: Vec<f32> = weights
        .iter()
        .map(|w| if w.is_finite() { *w } else { 0.0 })
        .collect();
    default_weights.resize(out.len(), 0.0);
    Ok(Some(ControlMorph {
        targets: out,
        positions,
        normals,
        default_weights,
    }))
}

/// The values of one control attribute of a morph target (`index`: its accessor in the JSON),
/// one per vertex and finite. `at` words an error after the attribute's name.
fn morph_values(
    doc: &gltf::Document,
    buffers: &Buffers,
    index: &serde_json::Value,
    vertices: usize,
    file: &str,
    at: &dyn Fn(&str) -> String,
) -> Result<Vec<[f32; 4]>, SceneError> {
    use gltf::accessor::Dimensions::{Vec3, Vec4};
    let accessor = index
        .as_u64()
        .and_then(|i| doc.accessors().nth(i as usize))
        .ok_or_else(|| {
            err(
                file,
                at(&format!(" names accessor {index}, which does not exist")),
            )
        })?;
    let values = buffers
        .floats(&accessor, file, &[Vec3, Vec4])
        .map_err(|e| err(file, at(&format!(": {}", e.what))))?;
    if values.len() != vertices {
        return Err(err(
            file,
            at(&format!(
                " has {} elements but POSITION has {vertices}",
                values.len()
            )),
        ));
    }
    if values.iter().flatten().any(|v| !v.is_finite()) {
        return Err(err(file, at(" values must be finite")));
    }
    Ok(values)
}

/// Area-weighted vertex normals for meshes that ship none.
fn smooth_normals(positions: &[[f32; 4]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut acc = vec![Vec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let p = |i: u32| {
            Vec3::new(
                positions[i as usize][0],
                positions[i as usize][1],
                positions[i as usize][2],
            )
        };
        let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
        for &i in t {
            acc[i as usize] += n;
        }
    }
    acc.into_iter()
        .map(|n| n.try_normalize().unwrap_or(Vec3::Y).to_array())
        .collect()
}
