//! Newell's Utah teapot for the scene generator: the patch table parsed, the bicubic Bézier
//! patches tessellated with normals from their derivatives, and the scene around it.

use super::{Geometry, GltfWriter, Shape, table, tablecloth_material, tablecloth_texture};
use glam::{DVec3, Quat, Vec3};
use serde_json::{Value, json};
use std::f32::consts::PI;

/// Newell's teapot patch table (University of Utah, 1975; public domain): 32 bicubic Bézier
/// patches, Z up. Format and notice: `assets/scenes/TEAPOT-NOTICE.txt`.
pub const NEWELL_TEAPOT: &str = include_str!("../../../assets/scenes/newell_teapot.txt");

/// The 4 × 4 control points of a bicubic Bézier patch, `[row][column]`. The patch is
/// S(u, v) = Σᵢ Σⱼ Bᵢ(u) Bⱼ(v) P[i][j] with the cubic Bernstein polynomials B: u runs down
/// the rows, v along them.
pub type BezierPatch = [[DVec3; 4]; 4];

/// Why the teapot could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TeapotError {
    #[error("teapot patch table, line {line}: {what}")]
    Table { line: usize, what: String },
    #[error(
        "teapot patch {patch}: no normal at (u, v) = ({u}, {v}), the patch is degenerate there"
    )]
    NoNormal { patch: usize, u: f64, v: f64 },
}

/// Reads a patch table in Newell's format (`TEAPOT-NOTICE.txt`).
pub fn parse_patch_table(text: &str) -> Result<Vec<BezierPatch>, TeapotError> {
    let err = |line: usize, what: String| TeapotError::Table { line, what };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty());
    let end = text.lines().count() + 1;
    let mut next = |what: &str| {
        lines
            .next()
            .ok_or_else(|| err(end, format!("the table ends before {what}")))
    };
    let count = |(line, s): (usize, &str), what: &str| {
        s.parse::<usize>()
            .map_err(|_| err(line, format!("{what} `{s}` is not a whole number")))
    };
    let patch_count = count(next("the patch count")?, "the patch count")?;
    let mut rows = Vec::new();
    for k in 0..patch_count {
        let (line, s) = next(&format!("patch {}", k + 1))?;
        let indices = s
            .split(',')
            .map(|i| count((line, i.trim()), "a point index"))
            .collect::<Result<Vec<usize>, _>>()?;
        if indices.len() != 16 {
            return Err(err(
                line,
                format!(
                    "patch {} has {} point indices, not 16",
                    k + 1,
                    indices.len()
                ),
            ));
        }
        rows.push((line, indices));
    }
    let point_count = count(next("the point count")?, "the point count")?;
    let mut points = Vec::new();
    for k in 0..point_count {
        let (line, s) = next(&format!("point {}", k + 1))?;
        let xyz = s
            .split(',')
            .map(|c| c.trim().parse::<f64>().ok().filter(|c| c.is_finite()))
            .collect::<Option<Vec<f64>>>()
            .filter(|xyz| xyz.len() == 3)
            .ok_or_else(|| err(line, format!("point {} `{s}` is not three numbers", k + 1)))?;
        points.push(DVec3::new(xyz[0], xyz[1], xyz[2]));
    }
    if let Some((line, s)) = lines.next() {
        return Err(err(line, format!("`{s}` follows the last point")));
    }
    rows.into_iter()
        .enumerate()
        .map(|(k, (line, indices))| {
            let mut patch = [[DVec3::ZERO; 4]; 4];
            for (slot, index) in indices.iter().enumerate() {
                let point = index.checked_sub(1).and_then(|i| points.get(i)).ok_or_else(|| {
                    err(
                        line,
                        format!(
                            "patch {} names point {index}; the table has points 1 to {point_count}",
                            k + 1
                        ),
                    )
                })?;
                patch[slot / 4][slot % 4] = *point;
            }
            Ok(patch)
        })
        .collect()
}

/// The cubic Bernstein polynomials at t and their derivatives.
fn bernstein(t: f64) -> ([f64; 4], [f64; 4]) {
    let s = 1.0 - t;
    (
        [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t],
        [
            -3.0 * s * s,
            3.0 * s * s - 6.0 * t * s,
            6.0 * t * s - 3.0 * t * t,
            3.0 * t * t,
        ],
    )
}

/// A patch's point and its derivatives ∂S/∂u, ∂S/∂v and ∂²S/∂u∂v at (u, v).
fn patch_at(patch: &BezierPatch, u: f64, v: f64) -> [DVec3; 4] {
    let ((bu, du), (bv, dv)) = (bernstein(u), bernstein(v));
    let mut out = [DVec3::ZERO; 4];
    for (i, row) in patch.iter().enumerate() {
        for (j, p) in row.iter().enumerate() {
            out[0] += *p * (bu[i] * bv[j]);
            out[1] += *p * (du[i] * bv[j]);
            out[2] += *p * (bu[i] * dv[j]);
            out[3] += *p * (du[i] * dv[j]);
        }
    }
    out
}

/// The outward unit normal of a teapot patch at (u, v). Every patch of Newell's table is
/// oriented so that ∂S/∂v × ∂S/∂u points out of the pot. Where a row collapses to a point
/// (the lid's apex, the bottom's centre: four equal control points), ∂S/∂v vanishes there,
/// and near the row u₀ it is (u − u₀) ∂²S/∂u∂v, so the normal is the limit
/// ±∂²S/∂u∂v × ∂S/∂u (the same for a collapsed column with u and v swapped).
fn patch_normal(patch: &BezierPatch, u: f64, v: f64) -> Option<DVec3> {
    let [_, su, sv, suv] = patch_at(patch, u, v);
    let n = sv.cross(su);
    let scale = su.length_squared() + sv.length_squared();
    let n = if n.length_squared() > 1e-18 * scale * scale {
        n
    } else if sv.length_squared() < su.length_squared() {
        suv.cross(su) * if u < 0.5 { 1.0 } else { -1.0 }
    } else {
        sv.cross(suv) * if v < 0.5 { 1.0 } else { -1.0 }
    };
    n.try_normalize()
}

/// Quads per patch side: 64 segments around the body keep its silhouette smooth at 1080p.
pub const TEAPOT_SEGMENTS: u32 = 16;

/// The teapot's parts, one mesh each so that the editor selects and paints them apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TeapotPart {
    Body,
    Lid,
    Handle,
    Spout,
}

impl TeapotPart {
    const ALL: [TeapotPart; 4] = [
        TeapotPart::Body,
        TeapotPart::Lid,
        TeapotPart::Handle,
        TeapotPart::Spout,
    ];

    fn name(self) -> &'static str {
        match self {
            TeapotPart::Body => "teapot_body",
            TeapotPart::Lid => "teapot_lid",
            TeapotPart::Handle => "teapot_handle",
            TeapotPart::Spout => "teapot_spout",
        }
    }
}

/// Where patch `i` of Newell's table lies: its part, and its place in the part's UV chart as
/// (offset, direction, count) along U (around the part: the patch's v) and V (along the
/// part, from the top of the pot or the handle's or spout's root: the patch's u).
struct Chart {
    part: TeapotPart,
    around: (f64, f64, f64),
    along: (f64, f64, f64),
}

impl Chart {
    fn of(i: usize) -> Option<Chart> {
        let chart = |part, around, along| {
            Some(Chart {
                part,
                around,
                along,
            })
        };
        let f = |k: usize| k as f64;
        match i {
            // Rim, upper and lower body: four quadrants per ring, rows running down.
            0..=11 => chart(TeapotPart::Body, (f(i % 4), 1.0, 4.0), (f(i / 4), 1.0, 4.0)),
            // Handle and spout: two halves around the tube, two sections along it.
            12..=15 => chart(
                TeapotPart::Handle,
                (f((i - 12) % 2), 1.0, 2.0),
                (f((i - 12) / 2), 1.0, 2.0),
            ),
            16..=19 => chart(
                TeapotPart::Spout,
                (f((i - 16) % 2), 1.0, 2.0),
                (f((i - 16) / 2), 1.0, 2.0),
            ),
            20..=27 => chart(
                TeapotPart::Lid,
                (f((i - 20) % 4), 1.0, 4.0),
                (f((i - 20) / 4), 1.0, 2.0),
            ),
            // The bottom's patches run from the centre outwards and turn the other way round:
            // the body's fourth ring, mirrored in both directions.
            28..=31 => chart(
                TeapotPart::Body,
                (f(4 - (i - 28) % 4), -1.0, 4.0),
                (4.0, -1.0, 4.0),
            ),
            _ => None,
        }
    }

    fn uv(&self, u: f64, v: f64) -> [f32; 2] {
        let (a, b) = (self.around, self.along);
        [
            ((a.0 + a.1 * v) / a.2) as f32,
            ((b.0 + b.1 * u) / b.2) as f32,
        ]
    }
}

/// Normals closer than this (radians, about) are one smooth surface across a patch seam.
const WELD_NORMALS: f64 = 1e-6;

/// One part of the teapot, `segments` quads per patch side, in the table's coordinates.
/// Vertices that patches share (same position, normal and UV) are welded; where the surface
/// has a crease or the chart a seam, each side keeps its own vertex at the same position, so
/// the mesh has no cracks. Triangles of collapsed rows (zero area) are left out.
fn teapot_part(
    patches: &[BezierPatch],
    part: TeapotPart,
    segments: u32,
) -> Result<Geometry, TeapotError> {
    use std::collections::HashMap;
    let n = segments.max(1) as usize;
    let (mut p, mut nrm, mut t, mut idx) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    // Quantised position → (the position, the vertices there).
    let mut welded: HashMap<[i64; 3], (DVec3, Vec<u32>)> = HashMap::new();
    let mut exact_normals: Vec<DVec3> = Vec::new();
    for (k, patch) in patches.iter().enumerate() {
        let Some(chart) = Chart::of(k).filter(|c| c.part == part) else {
            continue;
        };
        let mut grid = Vec::with_capacity((n + 1) * (n + 1));
        for i in 0..=n {
            for j in 0..=n {
                let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                let position = patch_at(patch, u, v)[0];
                let normal = patch_normal(patch, u, v).ok_or(TeapotError::NoNormal {
                    patch: k + 1,
                    u,
                    v,
                })?;
                let uv = chart.uv(u, v);
                let key = (position * 1e6).round().as_i64vec3().to_array();
                let (at, list) = welded.entry(key).or_insert((position, Vec::new()));
                let same = list.iter().copied().find(|&w| {
                    let w = w as usize;
                    (exact_normals[w] - normal).length() < WELD_NORMALS && t[w] == uv
                });
                let vertex = match same {
                    Some(w) => w,
                    None => {
                        let w = p.len() as u32;
                        p.push(at.as_vec3().to_array());
                        nrm.push(normal.as_vec3().to_array());
                        exact_normals.push(normal);
                        t.push(uv);
                        list.push(w);
                        w
                    }
                };
                grid.push(vertex);
            }
        }
        let corner = |i: usize, j: usize| grid[i * (n + 1) + j];
        let area = |a: u32, b: u32, c: u32| {
            let [a, b, c] = [a, b, c].map(|q| Vec3::from(p[q as usize]));
            (b - a).cross(c - a).length()
        };
        for i in 0..n {
            for j in 0..n {
                let (a, b) = (corner(i, j), corner(i, j + 1));
                let (c, d) = (corner(i + 1, j), corner(i + 1, j + 1));
                // Counter-clockwise seen from outside: (b − a) × (c − a) runs along ∂S/∂v ×
                // ∂S/∂u, the outward normal.
                for tri in [[a, b, c], [b, d, c]] {
                    if area(tri[0], tri[1], tri[2]) > 1e-9 {
                        idx.extend(tri);
                    }
                }
            }
        }
    }
    Ok((p, nrm, t, idx))
}

/// What the scene generator makes of the teapot's surface: its parts' meshes in the table's
/// coordinates (Z up), `segments` quads per patch side.
pub fn teapot_meshes(segments: u32) -> Result<Vec<(&'static str, Geometry)>, TeapotError> {
    let patches = parse_patch_table(NEWELL_TEAPOT)?;
    TeapotPart::ALL
        .iter()
        .map(|part| Ok((part.name(), teapot_part(&patches, *part, segments)?)))
        .collect()
}

/// The teapot's camera: a three-quarter view from the spout's side, a little above.
const TEAPOT_EYE: Vec3 = Vec3::new(4.9, 6.3, 12.7);
const TEAPOT_TARGET: Vec3 = Vec3::new(0.5, 1.2, -0.3);
/// How far the teapot stands above the table top: the bottom's centre touches it, and the
/// gap keeps the two surfaces from fighting over depth there.
const TEAPOT_LIFT: f32 = 0.005;

/// `smoothstep` from `a` to `b` (either order).
fn ramp(a: f32, b: f32, x: f32) -> f32 {
    let s = ((x - a) / (b - a)).clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// The Utah teapot (`assets/scenes/teapot.gltf`): Newell's 32 patches tessellated
/// ([`TEAPOT_SEGMENTS`] quads a side, normals from the patch derivatives) into four meshes
/// (body with rim and bottom, lid, handle, spout) under one node that stands the table's Z-up
/// data up in glTF's Y-up world, on the still life's cloth-covered table, with a camera and
/// the scene pass's default key light (no KHR lights), which casts the pot's shadow onto the
/// table.
///
/// Material: a glazed ceramic with a cool shade colour, cangiante and dilution towards the
/// light, a soft Blinn highlight and NoiseFX on pigment density. Painted controls: pigment
/// density rises on the side turned from the key light, the brightest part is dry-brushed,
/// handle and spout have wider edges, and the lid's edges open into gaps. The proxy
/// lives in the sidecar ([`teapot_art`]).
pub fn teapot_gltf() -> Result<String, TeapotError> {
    let meshes = teapot_meshes(TEAPOT_SEGMENTS)?;
    // Newell's table is Z up, glTF Y up: −90° about X takes (x, y, z) to (x, z, −y).
    let stand = Quat::from_rotation_x(-PI / 2.0);
    // The default key light comes from above and to the left of the camera
    // (`scene::gpu`: (−0.45, 0.75, 0.5) in view space); in the table's coordinates, for
    // painting the side it does not reach.
    let world_from_view = glam::Mat4::look_at_rh(TEAPOT_EYE, TEAPOT_TARGET, Vec3::Y).inverse();
    let towards_light = world_from_view.transform_vector3(Vec3::new(-0.45, 0.75, 0.5).normalize());
    let towards_light = stand.inverse() * towards_light;
    let mut gltf = GltfWriter::default();
    let table = gltf.shape(&table(
        Vec3::new(14.0, 0.2, 11.0),
        Vec3::new(0.6, 0.0, -2.0),
    ));
    let mut parts = Vec::new();
    for (name, (p, n, t, i)) in meshes {
        let pigment = n
            .iter()
            .map(|q| {
                let lit = Vec3::from(*q).dot(towards_light);
                let density = 0.3 * ramp(0.5, -0.3, lit);
                let dry = if name == "teapot_body" || name == "teapot_lid" {
                    -0.5 * ramp(0.75, 0.97, lit)
                } else {
                    0.0
                };
                [0.0, dry, density, 0.0]
            })
            .collect();
        let edge = match name {
            // Wider edges only: a tube is all edge at this size, and a raised edge intensity
            // (x5 when positive, MNPR) turned the glaze black where watercolour pigment stays
            // transparent, and made charcoal soften the contours away.
            "teapot_handle" | "teapot_spout" => Some(vec![[0.0, 0.3, 0.0, 0.0]; p.len()]),
            "teapot_lid" => Some(vec![[0.0, 0.0, -0.6, 0.0]; p.len()]),
            _ => None,
        };
        parts.push(gltf.shape(&Shape {
            name,
            positions: p,
            normals: n,
            uvs: t,
            indices: i,
            controls: [Some(pigment), None, edge, None],
            material: 1,
            translation: Vec3::ZERO,
            rotation: Quat::IDENTITY,
            proxy: None,
        }));
    }
    gltf.nodes.push(json!({
        "name": "teapot",
        "children": parts,
        "translation": [0.0, TEAPOT_LIFT, 0.0],
        "rotation": stand.to_array(),
    }));
    let teapot = gltf.nodes.len() - 1;
    let camera = gltf.camera(TEAPOT_EYE, TEAPOT_TARGET);
    let mut rest = json!({
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.5, "zfar": 60.0, "aspectRatio": 1.7778}}],
        "materials": [
            tablecloth_material(),
            {"name": "glaze", "pbrMetallicRoughness": {"baseColorFactor": [0.16, 0.45, 0.66, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.25},
             "extras": {"diffuse_factor": 0.5, "cangiante": 0.2, "cangiante_wrap": 1.0, "dilute": 0.55, "dilute_wrap": 1.0,
                        "shade_wrap": 0.35, "shade_color": [0.14, 0.12, 0.36], "specular_model": "blinn",
                        "specular_roll_off": 0.18, "specular_diffusion": 0.5, "specular_transparency": 0.35,
                        "noise": {"pigment.density": {"intensity": 20.0, "scale": 2.0, "mode": "3d"}}}}
        ],
    });
    if let (Some(rest), Value::Object(texture)) = (rest.as_object_mut(), tablecloth_texture()) {
        rest.extend(texture);
    }
    Ok(gltf.finish("teapot", vec![table, teapot, camera], rest))
}

/// The teapot's art direction (`assets/scenes/teapot.art.json`): a proxy, a flat ellipsoid
/// on the table over the far end of the pot's cast shadow (the spout's and the body's
/// rim), that blends colours (watercolour bleeding, longer oil strokes, charcoal mixing) and
/// softens edges there: a painter lets a cast shadow dissolve into the ground away from its
/// object. It lies clear of the pot in the camera's view, so the pot keeps its edges.
pub fn teapot_art() -> crate::scene::art::SceneArt {
    use crate::scene::art::{Primitive, ProxyShape, SceneArt};
    let mut art = SceneArt::new();
    art.proxies.push(ProxyShape {
        name: "shadow_bleed".to_string(),
        primitive: Primitive::Sphere,
        center: [3.6, 0.0, -1.3],
        size: [2.4, 0.3, 2.0],
        feather: 0.0,
        controls: [
            ("abstraction.blending".to_string(), 0.9),
            ("edge.intensity".to_string(), -0.3),
        ]
        .into_iter()
        .collect(),
    });
    art
}

/// The sidecar's text as the editor writes it (`SceneArt::write`).
pub fn teapot_art_json() -> String {
    let mut text = serde_json::to_string_pretty(&teapot_art()).unwrap_or_default();
    text.push('\n');
    text
}
