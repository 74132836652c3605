//! The node hierarchy: how far it expands (instancing limits, checked before anything is
//! expanded), then one walk that places meshes, lights and the camera and builds the rig.

use super::buffers::Buffers;
use super::primitives::{read_control_morph, read_primitive};
use super::{MAX_ELEMENTS, SceneError, err};
use crate::scene::animation;
use crate::scene::{Light, LightKind, Mesh, Proxy};
use glam::{Mat4, Vec3};

/// More instances than this (node visits, a child listed twice counting twice) is refused.
const MAX_INSTANCES: u64 = 100_000;
/// Deepest node hierarchy accepted.
const MAX_DEPTH: usize = 256;

/// What expanding a node costs: its instances and the vertices they read.
#[derive(Clone, Copy, Default)]
struct Expansion {
    instances: u64,
    vertices: u64,
}

/// Counts the instances and vertices the scene expands to before anything is expanded: a node
/// that lists the same child twice doubles its subtree, so a few dozen nodes can describe
/// billions of instances. Each node is counted once (memoized), so counting is linear in the
/// file.
pub(super) fn count_instances(
    doc: &gltf::Document,
    scene: &gltf::Scene,
    file: &str,
) -> Result<(), SceneError> {
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    let mut memo: Vec<Option<Expansion>> = vec![None; nodes.len()];
    let mut on_path = vec![false; nodes.len()];
    let mut total = Expansion::default();
    for root in scene.nodes() {
        let e = expansion(&nodes, root.index(), 0, &mut memo, &mut on_path, file)?;
        total.instances = total.instances.saturating_add(e.instances);
        total.vertices = total.vertices.saturating_add(e.vertices);
    }
    check_expansion(total, &format!("scene {}", scene.index()), file)
}

fn check_expansion(e: Expansion, what: &str, file: &str) -> Result<(), SceneError> {
    if e.instances > MAX_INSTANCES {
        return Err(err(
            file,
            format!(
                "{what} expands to {} node instances (a child listed n times is instanced n \
                 times); the limit is {MAX_INSTANCES}",
                e.instances
            ),
        ));
    }
    if e.vertices > MAX_ELEMENTS as u64 {
        return Err(err(
            file,
            format!(
                "{what} expands to {} vertices over its instances; the limit is {MAX_ELEMENTS}",
                e.vertices
            ),
        ));
    }
    Ok(())
}

fn expansion(
    nodes: &[gltf::Node],
    index: usize,
    depth: usize,
    memo: &mut [Option<Expansion>],
    on_path: &mut [bool],
    file: &str,
) -> Result<Expansion, SceneError> {
    if let Some(e) = memo[index] {
        return Ok(e);
    }
    let node = &nodes[index];
    let shown = match node.name() {
        Some(name) => format!("node {index} `{name}`"),
        None => format!("node {index}"),
    };
    if on_path[index] {
        return Err(err(
            file,
            format!("the node hierarchy is cyclic ({shown} is its own descendant)"),
        ));
    }
    if depth > MAX_DEPTH {
        return Err(err(
            file,
            format!("the node hierarchy is too deep ({shown} is below {MAX_DEPTH} levels)"),
        ));
    }
    on_path[index] = true;
    let own_vertices: u64 = node.mesh().map_or(0, |mesh| {
        mesh.primitives()
            .filter_map(|p| p.get(&gltf::Semantic::Positions))
            // An absurd count is refused with its accessor named when the primitive is read.
            .map(|a| a.count())
            .filter(|count| *count <= MAX_ELEMENTS)
            .map(|count| count as u64)
            .sum()
    });
    let mut e = Expansion {
        instances: 1,
        vertices: own_vertices,
    };
    for child in node.children() {
        let c = expansion(nodes, child.index(), depth + 1, memo, on_path, file)?;
        e.instances = e.instances.saturating_add(c.instances);
        e.vertices = e.vertices.saturating_add(c.vertices);
        // Named at the first (deepest) node over the limit: that is where the doubling shows.
        check_expansion(e, &shown, file)?;
    }
    on_path[index] = false;
    memo[index] = Some(e);
    Ok(e)
}

/// The file's camera as placed: (world from camera, yfov, znear, zfar).
pub(super) type PlacedCamera = (Mat4, f32, f32, Option<f32>);

/// What the walk over the hierarchy found.
#[derive(Default)]
pub(super) struct Placed {
    pub meshes: Vec<Mesh>,
    pub lights: Vec<Light>,
    /// The first perspective camera met.
    pub camera: Option<PlacedCamera>,
    /// The rig instance of the camera's node.
    pub camera_node: Option<usize>,
    /// One per node visit, in visiting order.
    pub rig_nodes: Vec<animation::Node>,
}

/// What a walk needs besides the scene.
pub(super) struct Walk<'a> {
    pub doc: &'a gltf::Document,
    pub buffers: &'a Buffers,
    /// The file's JSON where morph targets need it (`primitives::raw_json`).
    pub raw: &'a serde_json::Value,
    pub file: &'a str,
}

impl Walk<'_> {
    /// Depth-first in file order (the stack holds siblings reversed). Every visit is one
    /// instance in the rig, so a node reached twice is animated in both places.
    pub fn scene(
        &self,
        scene: &gltf::Scene,
        warnings: &mut Vec<String>,
    ) -> Result<Placed, SceneError> {
        let mut placed = Placed::default();
        let mut stack: Vec<(gltf::Node, Mat4, usize, Option<usize>)> = scene
            .nodes()
            .map(|n| (n, Mat4::IDENTITY, 0, None))
            .collect();
        stack.reverse();
        let mut visited = 0usize;
        while let Some((node, parent, depth, parent_instance)) = stack.pop() {
            visited += 1;
            if depth > MAX_DEPTH || visited > 1_000_000 {
                return Err(err(self.file, "the node hierarchy is too deep or cyclic"));
            }
            let (world, instance) =
                self.visit(&node, parent, parent_instance, &mut placed, warnings)?;
            let children: Vec<gltf::Node> = node.children().collect();
            for child in children.into_iter().rev() {
                stack.push((child, world, depth + 1, Some(instance)));
            }
        }
        Ok(placed)
    }

    /// One node visit: its rig instance, camera, light and meshes. Returns its world matrix
    /// and rig instance.
    fn visit(
        &self,
        node: &gltf::Node,
        parent: Mat4,
        parent_instance: Option<usize>,
        placed: &mut Placed,
        warnings: &mut Vec<String>,
    ) -> Result<(Mat4, usize), SceneError> {
        let (local, (translation, rotation, scale)) = local_transform(node, self.file)?;
        let world = parent * local;
        if !world.is_finite() {
            return Err(err(
                self.file,
                format!(
                    "{}: its world matrix overflows 32-bit floats (the product of its and its \
                     ancestors' transforms is not finite)",
                    node_shown(node)
                ),
            ));
        }
        let instance = placed.rig_nodes.len();
        placed.rig_nodes.push(animation::Node {
            gltf_index: node.index(),
            parent: parent_instance,
            rest: local,
            translation: Vec3::from(translation),
            rotation: glam::Quat::from_array(rotation),
            scale: Vec3::from(scale),
        });
        if placed.camera.is_none()
            && let Some(found) = camera(node, world, self.file)?
        {
            placed.camera = Some(found);
            placed.camera_node = Some(instance);
        }
        if let Some(light) = node.light() {
            let mut light = light_at(&light, world, self.file, warnings)?;
            light.node = Some(instance);
            placed.lights.push(light);
        }
        let proxy = proxy(node, warnings);
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                let mut m = read_primitive(self.buffers, &mesh, &prim, world, self.file)?;
                m.proxy = proxy;
                m.node = Some(instance);
                m.morph = self.morph(node, &mesh, &prim, &m, warnings)?;
                placed.meshes.push(m);
            }
        }
        Ok((world, instance))
    }

    /// The control morph targets of a primitive read as `mesh`.
    fn morph(
        &self,
        node: &gltf::Node,
        gltf_mesh: &gltf::Mesh,
        prim: &gltf::Primitive,
        mesh: &Mesh,
        warnings: &mut Vec<String>,
    ) -> Result<Option<crate::scene::ControlMorph>, SceneError> {
        let targets = &self.raw["meshes"][gltf_mesh.index()]["primitives"][prim.index()]["targets"];
        let weights = node.weights().or(gltf_mesh.weights()).unwrap_or(&[]);
        read_control_morph(
            self.doc,
            self.buffers,
            targets,
            weights,
            mesh.vertices.len(),
            self.file,
            &format!(
                "mesh {} `{}` primitive {}",
                gltf_mesh.index(),
                mesh.name,
                prim.index()
            ),
            warnings,
        )
    }
}

/// `node 3 `name``, or `node 3` for a node without a name.
fn node_shown(node: &gltf::Node) -> String {
    match node.name() {
        Some(name) => format!("node {} `{name}`", node.index()),
        None => format!("node {}", node.index()),
    }
}

/// A node's translation, rotation (quaternion xyzw) and scale.
type Trs = ([f32; 3], [f32; 4], [f32; 3]);

/// A node's local matrix and its translation, rotation and scale, every number finite. JSON
/// has no NaN, but numbers beyond f32 (1e39) become infinities when read, and a zero
/// quaternion is no rotation at all; either would reach the vertices as NaN.
fn local_transform(node: &gltf::Node, file: &str) -> Result<(Mat4, Trs), SceneError> {
    let bad = |what: String| err(file, format!("{}: {what}", node_shown(node)));
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            if let Some(k) = matrix.as_flattened().iter().position(|v| !v.is_finite()) {
                return Err(bad(format!(
                    "matrix element {k} is {} (beyond 32-bit floats); every element must be finite",
                    matrix.as_flattened()[k]
                )));
            }
        }
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());
            for (name, values) in [
                ("translation", &translation[..]),
                ("rotation", &rotation[..]),
                ("scale", &scale[..]),
            ] {
                if !finite(values) {
                    return Err(bad(format!(
                        "{name} {values:?} is not finite (beyond 32-bit floats)"
                    )));
                }
            }
            let length = glam::Vec4::from_array(rotation).length();
            if length < 1e-3 {
                return Err(bad(format!(
                    "rotation {rotation:?} is not a unit quaternion (length {length})"
                )));
            }
        }
    }
    let local = Mat4::from_cols_array_2d(&node.transform().matrix());
    let decomposed = node.transform().decomposed();
    Ok((local, decomposed))
}

/// A node's perspective camera, checked; `None` for no camera or an orthographic one.
fn camera(node: &gltf::Node, world: Mat4, file: &str) -> Result<Option<PlacedCamera>, SceneError> {
    let Some(cam) = node.camera() else {
        return Ok(None);
    };
    let gltf::camera::Projection::Perspective(p) = cam.projection() else {
        return Ok(None);
    };
    let yfov = p.yfov();
    let znear = p.znear();
    let zfar = p.zfar();
    let far_ok = zfar.is_none_or(|far| far.is_finite() && far > znear);
    if !(yfov.is_finite()
        && yfov > 0.0
        && yfov < std::f32::consts::PI
        && znear.is_finite()
        && znear > 0.0
        && far_ok)
    {
        let far = zfar.map_or("none".to_string(), |f| f.to_string());
        return Err(err(
            file,
            format!(
                "camera {} (on {}): invalid perspective (yfov {yfov}, znear {znear}, zfar {far}); \
                 it needs 0 < yfov < π, 0 < znear and, when zfar is given, znear < zfar (finite)",
                cam.index(),
                node_shown(node)
            ),
        ));
    }
    Ok(Some((world, yfov, znear, p.zfar())))
}

/// Largest colour × intensity of a light: the largest half float, the format of the targets
/// the scene pass writes (a brighter light would store infinities there, and 3e38 × 10
/// overflows even f32 and gives NaN where it meets a zero).
pub(crate) const MAX_LIGHT_RGB: f32 = 65504.0;

/// A KHR_lights_punctual light placed at `world`; cone angles are clamped to what the scene
/// pass can evaluate, colour × intensity to [`MAX_LIGHT_RGB`] (with a warning).
fn light_at(
    light: &gltf::khr_lights_punctual::Light,
    world: Mat4,
    file: &str,
    warnings: &mut Vec<String>,
) -> Result<Light, SceneError> {
    use gltf::khr_lights_punctual::Kind;
    let kind = match light.kind() {
        Kind::Directional => LightKind::Directional,
        Kind::Point => LightKind::Point,
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let outer = outer_cone_angle.clamp(1e-3, std::f32::consts::FRAC_PI_2);
            let inner = inner_cone_angle.clamp(0.0, outer - 1e-4);
            LightKind::Spot {
                inner_cos: inner.cos(),
                outer_cos: outer.cos(),
            }
        }
    };
    let c = light.color();
    let intensity = light.intensity();
    if !(intensity.is_finite() && c.iter().all(|v| v.is_finite())) {
        return Err(err(
            file,
            format!(
                "light {}: colour and intensity must be finite",
                light.index()
            ),
        ));
    }
    // The product in f64: 3e38 × 10 is finite there, and the clamp brings it back.
    let product = c.map(|v| f64::from(v) * f64::from(intensity));
    let color = product.map(|v| v.clamp(0.0, f64::from(MAX_LIGHT_RGB)) as f32);
    if product
        .iter()
        .any(|v| *v > f64::from(MAX_LIGHT_RGB) || *v < 0.0)
    {
        warnings.push(format!(
            "light {}: colour × intensity ({:.3e}, {:.3e}, {:.3e}) clamped to [0, {MAX_LIGHT_RGB}] per channel",
            light.index(),
            product[0],
            product[1],
            product[2]
        ));
    }
    let position = world.transform_point3(Vec3::ZERO);
    let direction = world
        .transform_vector3(Vec3::NEG_Z)
        .try_normalize()
        .unwrap_or(Vec3::NEG_Z);
    Ok(Light {
        kind,
        color,
        range: light.range().filter(|r| r.is_finite() && *r > 0.0),
        position,
        direction,
        node: None,
    })
}

/// A node marked `"proxy": true` in its extras draws only into the control maps.
fn proxy(node: &gltf::Node, warnings: &mut Vec<String>) -> Option<Proxy> {
    let raw = node.extras().as_ref()?;
    match serde_json::from_str::<serde_json::Value>(raw.get()) {
        Ok(v) => {
            if v.get("proxy").and_then(serde_json::Value::as_bool) != Some(true) {
                return None;
            }
            let feather = v
                .get("feather")
                .and_then(serde_json::Value::as_f64)
                .filter(|f| f.is_finite())
                .unwrap_or(0.0);
            Some(Proxy {
                feather: (feather as f32).clamp(0.0, 1.0),
            })
        }
        Err(e) => {
            warnings.push(format!(
                "node {}: extras are not JSON ({e}); ignored",
                node.index()
            ));
            None
        }
    }
}
