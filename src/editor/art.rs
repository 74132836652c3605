//! Art direction of the scene inside the editor (thesis 6.1): PaintFX (painting control values
//! onto the meshes in the viewport), proxies, the selected object's material and its NoiseFX
//! settings, and material presets. Every edit becomes an [`ArtAction`] the app applies to
//! the document's [`SceneArt`] as one undoable step; the art is saved next to the scene
//! (`scene::art`).

use crate::scene::art::{CONTROL_LIMIT, Primitive, ProxyShape, SceneArt, channel_slot};
use crate::scene::material::{CHANNELS, ChannelNoise, Painterly, SpecularModel};
use crate::scene::{Camera, Scene};
use glam::{Mat4, Vec3};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// What a drag in the viewport does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tool {
    /// Zoom and pan the picture (Alt: orbit the camera); a click selects an object.
    View,
    /// Orbit, pan and zoom the camera.
    Camera,
    /// Paint control values with the brush.
    Paint,
    /// Move the selected proxy in the view plane (scroll scales it).
    MoveProxy,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Brush {
    /// Index into [`CHANNELS`].
    pub channel: usize,
    /// Paint towards −1 instead of +1.
    pub negative: bool,
    /// Radius in viewport pixels (of the rendered image).
    pub radius: f32,
    /// How much one dab adds at the brush centre.
    pub strength: f32,
}

impl Default for Brush {
    fn default() -> Self {
        Brush {
            channel: 0,
            negative: false,
            radius: 16.0,
            strength: 0.25,
        }
    }
}

/// An edit the art panel or the viewport asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum ArtAction {
    /// Set the brush channel on every vertex of the selected object to ±strength.
    Flood,
    /// Remove the brush channel's paint from the selected object (every object if none).
    Reset,
    AddProxy(Primitive),
    RemoveProxy(usize),
    /// Replace a proxy's settings (a drag: one undo step per gesture).
    EditProxy(usize, ProxyShape),
    /// Set one painterly key of a material.
    Material {
        material: String,
        key: String,
        value: Value,
    },
    SaveMaterialPreset(String),
    ApplyMaterialPreset(PathBuf),
    DeleteMaterialPreset(PathBuf),
}

pub struct ArtPanel {
    pub tool: Tool,
    pub brush: Brush,
    /// The selected object: an index into the scene's meshes.
    pub mesh: Option<usize>,
    pub proxy: Option<usize>,
    preset_name: String,
    /// Material presets keep noise settings / the specular map texture.
    pub preset_noise: bool,
    pub preset_textures: bool,
    /// The material presets on disk (file, the keys it sets), re-read at most every
    /// [`PRESET_RESCAN`] rather than every frame.
    presets: Vec<(PathBuf, String)>,
    scanned: Option<std::time::Instant>,
}

/// How often the material preset folder is read again while the panel shows it.
const PRESET_RESCAN: std::time::Duration = std::time::Duration::from_millis(700);

impl Default for ArtPanel {
    fn default() -> Self {
        ArtPanel {
            tool: Tool::View,
            brush: Brush::default(),
            mesh: None,
            proxy: None,
            preset_name: String::new(),
            preset_noise: true,
            preset_textures: false,
            presets: Vec::new(),
            scanned: None,
        }
    }
}

/// A ray through a pixel of the rendered image (`size`), in world space.
pub fn pixel_ray(camera: &Camera, size: (u32, u32), px: f32, py: f32) -> (Vec3, Vec3) {
    let (w, h) = (size.0.max(1) as f32, size.1.max(1) as f32);
    let x = px / w * 2.0 - 1.0;
    let y = 1.0 - py / h * 2.0;
    let inv = (camera.projection(w / h) * camera.view()).inverse();
    let near = inv.project_point3(Vec3::new(x, y, 0.0));
    let far = inv.project_point3(Vec3::new(x, y, 1.0));
    (near, (far - near).normalize_or_zero())
}

/// The nearest surface (not proxy) a ray hits: (mesh index, world point).
pub fn pick(scene: &Scene, worlds: &[Mat4], origin: Vec3, dir: Vec3) -> Option<(usize, Vec3)> {
    let mut best: Option<(f32, usize)> = None;
    for (i, mesh) in scene.meshes.iter().enumerate() {
        if mesh.proxy.is_some() {
            continue;
        }
        let world = worlds.get(i).copied().unwrap_or(mesh.world_from_mesh);
        let p: Vec<Vec3> = mesh
            .vertices
            .iter()
            .map(|v| world.transform_point3(Vec3::from(v.position)))
            .collect();
        for tri in mesh.indices.chunks_exact(3) {
            let (Some(a), Some(b), Some(c)) = (
                p.get(tri[0] as usize),
                p.get(tri[1] as usize),
                p.get(tri[2] as usize),
            ) else {
                continue;
            };
            if let Some(t) = ray_triangle(origin, dir, *a, *b, *c)
                && best.is_none_or(|(bt, _)| t < bt)
            {
                best = Some((t, i));
            }
        }
    }
    best.map(|(t, i)| (i, origin + dir * t))
}

/// Möller–Trumbore, both faces; the distance along the ray.
fn ray_triangle(o: Vec3, d: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    let e1 = b - a;
    let e2 = c - a;
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 1e-6).then_some(t)
}

/// One brush dab at `center` (world) of radius `radius` (world): every vertex facing the eye
/// within the radius moves towards ±1 by strength × (1 − (d/r)²)², the value staying in
/// [−1, 1]. `base` is the scene as the file gives it (the offsets are relative to it).
pub fn dab(
    art: &mut SceneArt,
    base: &Scene,
    worlds: &[Mat4],
    eye: Vec3,
    center: Vec3,
    radius: f32,
    brush: &Brush,
) -> usize {
    let channel = CHANNELS[brush.channel.min(CHANNELS.len() - 1)];
    let Some((map, c)) = channel_slot(channel) else {
        return 0;
    };
    let sign = if brush.negative { -1.0 } else { 1.0 };
    let mut touched = 0;
    for (i, mesh) in base.meshes.iter().enumerate() {
        if mesh.proxy.is_some() {
            continue;
        }
        let world = worlds.get(i).copied().unwrap_or(mesh.world_from_mesh);
        let normal_world = world.inverse().transpose();
        let mut changes = Vec::new();
        for (v, vertex) in mesh.vertices.iter().enumerate() {
            let p = world.transform_point3(Vec3::from(vertex.position));
            let d = p.distance(center);
            if d >= radius {
                continue;
            }
            let n = normal_world.transform_vector3(Vec3::from(vertex.normal));
            if n.dot(eye - p) <= 0.0 {
                continue;
            }
            let k = 1.0 - (d / radius).powi(2);
            let falloff = k * k;
            changes.push((v as u32, vertex.control[map][c], falloff));
        }
        if changes.is_empty() {
            continue;
        }
        let paint = art.paint_of(i, &mesh.name, mesh.vertices.len());
        let values = paint.channels.entry(channel.to_string()).or_default();
        for (v, base_value, falloff) in changes {
            let offset = values.get(&v).copied().unwrap_or(0.0);
            let now = base_value + offset;
            let next = (now + sign * brush.strength * falloff).clamp(-1.0, 1.0);
            values.insert(v, (next - base_value).clamp(-CONTROL_LIMIT, CONTROL_LIMIT));
            touched += 1;
        }
    }
    touched
}

/// Flood: the channel of every vertex of a mesh set to `value`.
pub fn flood(art: &mut SceneArt, base: &Scene, mesh: usize, channel: usize, value: f32) {
    let name = CHANNELS[channel.min(CHANNELS.len() - 1)];
    let (Some(m), Some((map, c))) = (base.meshes.get(mesh), channel_slot(name)) else {
        return;
    };
    let paint = art.paint_of(mesh, &m.name, m.vertices.len());
    let values = paint.channels.entry(name.to_string()).or_default();
    for (v, vertex) in m.vertices.iter().enumerate() {
        values.insert(v as u32, value.clamp(-1.0, 1.0) - vertex.control[map][c]);
    }
}

/// Reset: the channel's paint removed from one mesh (or all).
pub fn reset(art: &mut SceneArt, mesh: Option<usize>, channel: usize) {
    let name = CHANNELS[channel.min(CHANNELS.len() - 1)];
    for p in art
        .paint
        .iter_mut()
        .filter(|p| mesh.is_none_or(|m| m == p.mesh))
    {
        p.channels.remove(name);
    }
}

/// A new proxy in the middle of the scene, a quarter of its size, adding to the brush channel.
pub fn new_proxy(
    art: &SceneArt,
    primitive: Primitive,
    bounds: (Vec3, Vec3),
    channel: usize,
) -> ProxyShape {
    let center = (bounds.0 + bounds.1) * 0.5;
    let extent = (bounds.1 - bounds.0).max_element().max(1e-3) * 0.25;
    let name = format!(
        "{}_proxy_{}",
        match primitive {
            Primitive::Sphere => "sphere",
            Primitive::Box => "box",
        },
        art.proxies.len() + 1
    );
    ProxyShape {
        name,
        primitive,
        center: center.to_array(),
        size: [extent; 3],
        feather: 0.0,
        controls: [(CHANNELS[channel.min(CHANNELS.len() - 1)].to_string(), 0.8)]
            .into_iter()
            .collect(),
    }
}

/// Material presets of a project: `assets/materials/*.json`, each the painterly keys of a
/// material (`extras` syntax).
pub fn material_presets(root: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    crate::files::collect_files(&root.join("assets").join("materials"), "json", &mut files);
    files.sort();
    files
}

pub fn write_material_preset(
    root: &Path,
    name: &str,
    keys: &serde_json::Map<String, Value>,
) -> Result<PathBuf, String> {
    let stem = crate::editor::presets::file_stem(name);
    if stem.is_empty() {
        return Err("name the material preset".to_string());
    }
    let folder = root.join("assets").join("materials");
    std::fs::create_dir_all(&folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    let path = folder.join(format!("{stem}.json"));
    let mut text =
        serde_json::to_string_pretty(&Value::Object(keys.clone())).map_err(|e| e.to_string())?;
    text.push('\n');
    crate::files::write_atomically(&path, text.as_bytes())
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

pub fn read_material_preset(path: &Path) -> Result<serde_json::Map<String, Value>, String> {
    let text =
        crate::files::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    match serde_json::from_str::<Value>(&text) {
        Ok(Value::Object(m)) => Ok(m),
        Ok(_) => Err(format!(
            "{}: a material preset is a JSON object of painterly keys",
            path.display()
        )),
        Err(e) => Err(format!("{}: not JSON: {e}", path.display())),
    }
}

/// What the panel needs to show.
pub struct ArtView<'a> {
    /// The scene as rendered (file + art).
    pub scene: Option<&'a Scene>,
    pub art: &'a SceneArt,
    pub project_root: &'a Path,
    /// Why art cannot be edited (no scene, unreadable sidecar), if so.
    pub disabled: Option<String>,
    /// The file the art direction is saved in (the scene's sidecar).
    pub sidecar: Option<&'a Path>,
    /// Each channel of [`CHANNELS`] with its control map and the graphs that read it
    /// (`super::art_scope::channel_label`).
    pub channel_labels: Vec<String>,
    /// What the open graph does with each channel (`super::art_scope::open_graph_use`).
    pub channel_use: Vec<String>,
}

impl ArtPanel {
    pub fn show(&mut self, ui: &mut egui::Ui, view: &ArtView) -> Vec<ArtAction> {
        let mut actions = Vec::new();
        if let Some(why) = &view.disabled {
            ui.label(egui::RichText::new(why).italics());
            return actions;
        }
        let Some(scene) = view.scene else {
            ui.label("the scene loads with the first render");
            return actions;
        };
        if let Some(sidecar) = view.sidecar {
            // The folder resolved (the file may not exist until the first save).
            let sidecar = match (sidecar.parent(), sidecar.file_name()) {
                (Some(dir), Some(name)) => std::fs::canonicalize(dir)
                    .map(|d| d.join(name))
                    .unwrap_or_else(|_| sidecar.to_path_buf()),
                _ => sidecar.to_path_buf(),
            };
            let root = std::fs::canonicalize(view.project_root)
                .unwrap_or_else(|_| view.project_root.to_path_buf());
            let file = sidecar.strip_prefix(&root).unwrap_or(&sidecar).display();
            ui.label(
                egui::RichText::new(format!(
                    "Paint, proxies and materials belong to the scene, saved in {file}: every graph that renders this scene sees them."
                ))
                .small(),
            );
        }
        ui.horizontal_wrapped(|ui| {
            ui.label("viewport drag:");
            ui.selectable_value(&mut self.tool, Tool::View, "view")
                .on_hover_text("zoom and pan the picture; Alt+drag orbits the camera");
            ui.selectable_value(&mut self.tool, Tool::Camera, "camera");
            ui.selectable_value(&mut self.tool, Tool::Paint, "paint");
            ui.selectable_value(&mut self.tool, Tool::MoveProxy, "move proxy");
        });
        let shown = self
            .mesh
            .and_then(|m| scene.meshes.get(m).map(|x| format!("{m}: {}", x.name)))
            .unwrap_or_else(|| "none (click one in the viewport)".to_string());
        egui::ComboBox::from_label("object")
            .selected_text(shown)
            .show_ui(ui, |ui| {
                for (i, m) in scene.meshes.iter().enumerate() {
                    if m.proxy.is_none() {
                        ui.selectable_value(&mut self.mesh, Some(i), format!("{i}: {}", m.name));
                    }
                }
            });
        egui::CollapsingHeader::new("PaintFX")
            .default_open(true)
            .show(ui, |ui| self.paint_ui(ui, view, &mut actions));
        egui::CollapsingHeader::new("Proxies")
            .default_open(false)
            .show(ui, |ui| self.proxy_ui(ui, view.art, &mut actions));
        let material = self
            .mesh
            .and_then(|m| scene.meshes.get(m))
            .and_then(|m| m.material)
            .and_then(|i| scene.materials.get(i));
        egui::CollapsingHeader::new("Material")
            .default_open(false)
            .show(ui, |ui| match material {
                Some(m) => {
                    material_ui(ui, &m.name, &m.painterly, &mut actions);
                    ui.separator();
                    self.preset_ui(ui, view.project_root, &mut actions);
                }
                None => {
                    ui.label("select an object with a material");
                }
            });
        egui::CollapsingHeader::new("NoiseFX")
            .default_open(false)
            .show(ui, |ui| match material {
                Some(m) => noise_ui(ui, &m.name, &m.painterly, &mut actions),
                None => {
                    ui.label("select an object with a material");
                }
            });
        actions
    }

    fn paint_ui(&mut self, ui: &mut egui::Ui, view: &ArtView, actions: &mut Vec<ArtAction>) {
        let channel = self.brush.channel.min(CHANNELS.len() - 1);
        let label = |i: usize| {
            view.channel_labels
                .get(i)
                .cloned()
                .unwrap_or_else(|| CHANNELS[i].to_string())
        };
        egui::ComboBox::from_label("channel")
            .selected_text(CHANNELS[channel])
            .show_ui(ui, |ui| {
                for i in 0..CHANNELS.len() {
                    ui.selectable_value(&mut self.brush.channel, i, label(i));
                }
            })
            .response
            .on_hover_text(label(channel));
        ui.label(egui::RichText::new(label(channel)).small());
        if let Some(use_here) = view.channel_use.get(channel) {
            ui.label(egui::RichText::new(use_here).small().italics());
        }
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.brush.negative, false, "positive");
            ui.selectable_value(&mut self.brush.negative, true, "negative");
        });
        ui.add(egui::Slider::new(&mut self.brush.radius, 1.0..=200.0).text("radius (px)"));
        ui.add(egui::Slider::new(&mut self.brush.strength, 0.01..=1.0).text("strength"));
        ui.horizontal(|ui| {
            if ui
                .add_enabled(self.mesh.is_some(), egui::Button::new("Flood"))
                .on_hover_text("set the channel on the whole object to ±strength")
                .clicked()
            {
                actions.push(ArtAction::Flood);
            }
            if ui
                .button("Reset")
                .on_hover_text("remove the channel's paint from the object (all objects when none is selected)")
                .clicked()
            {
                actions.push(ArtAction::Reset);
            }
        });
    }

    fn proxy_ui(&mut self, ui: &mut egui::Ui, art: &SceneArt, actions: &mut Vec<ArtAction>) {
        ui.horizontal(|ui| {
            if ui.button("Add sphere proxy").clicked() {
                actions.push(ArtAction::AddProxy(Primitive::Sphere));
            }
            if ui.button("Add box proxy").clicked() {
                actions.push(ArtAction::AddProxy(Primitive::Box));
            }
        });
        for (i, p) in art.proxies.iter().enumerate() {
            ui.selectable_value(&mut self.proxy, Some(i), &p.name);
        }
        let Some((i, p)) = self.proxy.and_then(|i| art.proxies.get(i).map(|p| (i, p))) else {
            return;
        };
        let mut edited = p.clone();
        if ui.button("Remove proxy").clicked() {
            actions.push(ArtAction::RemoveProxy(i));
            self.proxy = None;
            return;
        }
        ui.horizontal(|ui| {
            ui.label("centre");
            for c in &mut edited.center {
                ui.add(egui::DragValue::new(c).speed(0.02));
            }
        });
        ui.horizontal(|ui| {
            ui.label("size");
            for c in &mut edited.size {
                ui.add(egui::DragValue::new(c).speed(0.02).range(0.01..=1000.0));
            }
        });
        ui.add(egui::Slider::new(&mut edited.feather, 0.0..=1.0).text("feather"));
        for name in CHANNELS {
            let mut v = edited.controls.get(name).copied().unwrap_or(0.0);
            if ui
                .add(egui::Slider::new(&mut v, -1.0..=1.0).text(name))
                .changed()
            {
                if v == 0.0 {
                    edited.controls.remove(name);
                } else {
                    edited.controls.insert(name.to_string(), v);
                }
            }
        }
        if edited != *p {
            actions.push(ArtAction::EditProxy(i, edited));
        }
    }

    /// Reads the material preset folder again on the next frame (after a save or delete).
    pub fn rescan_presets(&mut self) {
        self.scanned = None;
    }

    fn preset_ui(&mut self, ui: &mut egui::Ui, root: &Path, actions: &mut Vec<ArtAction>) {
        ui.label("Material presets");
        if self.scanned.is_none_or(|t| t.elapsed() >= PRESET_RESCAN) {
            self.presets = material_presets(root)
                .into_iter()
                .map(|path| {
                    let keys = read_material_preset(&path)
                        .map(|m| m.keys().cloned().collect::<Vec<_>>().join(", "))
                        .unwrap_or_else(|e| e);
                    (path, keys)
                })
                .collect();
            self.scanned = Some(std::time::Instant::now());
        }
        for (path, keys) in &self.presets {
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default();
            ui.horizontal(|ui| {
                if ui
                    .button(&name)
                    .on_hover_text(format!("sets {keys}"))
                    .clicked()
                {
                    actions.push(ArtAction::ApplyMaterialPreset(path.clone()));
                }
                if ui.small_button("delete").clicked() {
                    actions.push(ArtAction::DeleteMaterialPreset(path.clone()));
                }
            });
        }
        ui.horizontal(|ui| {
            let label = ui.label("new");
            ui.add(
                egui::TextEdit::singleline(&mut self.preset_name)
                    .hint_text("material preset name")
                    .desired_width(110.0),
            )
            .labelled_by(label.id);
            if ui.button("Save material preset").clicked() {
                actions.push(ArtAction::SaveMaterialPreset(self.preset_name.clone()));
            }
        });
        ui.checkbox(&mut self.preset_noise, "with noise settings");
        ui.checkbox(&mut self.preset_textures, "with the specular map texture");
    }
}

fn material_ui(ui: &mut egui::Ui, material: &str, p: &Painterly, actions: &mut Vec<ArtAction>) {
    ui.strong(format!("material `{material}`"));
    let mut set = |key: &str, value: Value| {
        actions.push(ArtAction::Material {
            material: material.to_string(),
            key: key.to_string(),
            value,
        })
    };
    let sliders: [(&str, f32, std::ops::RangeInclusive<f32>, &str); 12] = [
        (
            "diffuse_factor",
            p.diffuse_factor,
            0.0..=1.0,
            "d_f, eq. 4.1: 0 flat, 1 fully diffuse",
        ),
        ("shade_wrap", p.shade_wrap, 0.0..=1.0, "s_w, eq. 4.3"),
        (
            "cangiante",
            p.cangiante,
            0.0..=1.0,
            "c, eq. 4.7: hue shift in the light",
        ),
        (
            "cangiante_wrap",
            p.cangiante_wrap,
            0.0..=1.0,
            "c_w, eq. 4.5",
        ),
        (
            "dilute",
            p.dilute,
            0.0..=1.0,
            "d, eq. 4.8: towards the paper colour in the light",
        ),
        ("dilute_wrap", p.dilute_wrap, 0.0..=1.0, "d_w, eq. 4.6"),
        (
            "specular_roll_off",
            p.specular_roll_off,
            0.0..=1.0,
            "size of the highlight",
        ),
        (
            "roll_off_u",
            p.roll_off_u,
            0.0..=1.0,
            "Ward roll-off along the tangent",
        ),
        (
            "roll_off_v",
            p.roll_off_v,
            0.0..=1.0,
            "Ward roll-off along the bitangent",
        ),
        (
            "specular_diffusion",
            p.specular_diffusion,
            0.0..=1.0,
            "0 hard edge, 1 the model's falloff",
        ),
        (
            "specular_transparency",
            p.specular_transparency,
            0.0..=1.0,
            "0 full highlight, 1 none",
        ),
        (
            "bump_depth",
            p.bump_depth,
            -5.0..=5.0,
            "strength of the normal map",
        ),
    ];
    for (key, value, range, doc) in sliders {
        let mut v = value;
        if ui
            .add(egui::Slider::new(&mut v, range).text(key))
            .on_hover_text(doc)
            .changed()
        {
            set(key, json!(v));
        }
    }
    for (key, color) in [
        ("shade_color", p.shade_color),
        ("paper_color", p.paper_color),
    ] {
        ui.horizontal(|ui| {
            let mut c = color;
            if ui.color_edit_button_rgb(&mut c).changed() {
                set(key, json!(c));
            }
            ui.label(key);
        });
    }
    let mut over = p.shade_override;
    if ui.checkbox(&mut over, "shade_override (eq. 4.2)").changed() {
        set("shade_override", json!(over));
    }
    let mut model = p.specular_model;
    ui.horizontal(|ui| {
        ui.label("specular");
        ui.selectable_value(&mut model, SpecularModel::None, "none");
        ui.selectable_value(&mut model, SpecularModel::Blinn, "Blinn");
        ui.selectable_value(&mut model, SpecularModel::Ward, "Ward");
    });
    if model != p.specular_model {
        let name = match model {
            SpecularModel::None => "none",
            SpecularModel::Blinn => "blinn",
            SpecularModel::Ward => "ward",
        };
        set("specular_model", json!(name));
    }
}

fn noise_ui(ui: &mut egui::Ui, material: &str, p: &Painterly, actions: &mut Vec<ArtAction>) {
    ui.strong(format!("material `{material}`"));
    for (name, n) in CHANNELS.iter().zip(&p.noise) {
        let mut e = *n;
        ui.horizontal_wrapped(|ui| {
            ui.checkbox(&mut e.enabled, *name);
            ui.selectable_value(&mut e.three_d, false, "2D");
            ui.selectable_value(&mut e.three_d, true, "3D");
            ui.add(
                egui::DragValue::new(&mut e.intensity)
                    .range(0.0..=100.0)
                    .prefix("intensity "),
            );
            ui.add(
                egui::DragValue::new(&mut e.scale)
                    .speed(0.05)
                    .range(0.01..=100.0)
                    .prefix("scale "),
            );
            ui.add(
                egui::DragValue::new(&mut e.offset)
                    .speed(0.01)
                    .range(-1.0..=1.0)
                    .prefix("offset "),
            );
            if ui.small_button("reset").clicked() {
                e = ChannelNoise::default();
            }
        });
        if e != *n {
            actions.push(ArtAction::Material {
                material: material.to_string(),
                key: format!("noise.{name}"),
                value: e.to_json(),
            });
        }
    }
}
