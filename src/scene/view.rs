//! The scene as the camera sees it: the eye depths of the surfaces in view, from which the
//! scene-relative parameters (distances in scene units such as the NPR preparation's depth
//! and atmosphere ranges, `compile::scene_relative`) take their automatic values.

use super::{Camera, Scene};
use glam::{Mat4, Vec4};

pub use crate::compile::VisibleDepth;

/// The camera of `scene` at `time`: the file's camera, moved by the animation when the file
/// animates it (what the scene pass renders without an editor camera).
pub fn camera_at(scene: &Scene, time: f32) -> Camera {
    if !scene.rig.is_animated() {
        return scene.camera;
    }
    match scene
        .camera_node
        .and_then(|n| scene.rig.pose(time).get(n).copied())
    {
        Some(world_from_camera) => Camera {
            world_from_camera,
            ..scene.camera
        },
        None => scene.camera,
    }
}

/// The eye-depth range of the scene's surfaces inside the camera's view frustum: every
/// triangle of every object (proxies excluded: they draw no colour or depth) is clipped to the
/// frustum, so a table that reaches far out of the picture counts only where it is seen.
/// Occlusion is ignored: a hidden surface in the frustum still counts. `worlds` holds the
/// world matrix of each mesh (`Rig::mesh_worlds`). `None` when nothing is in view.
pub fn visible_depth(
    scene: &Scene,
    worlds: &[Mat4],
    camera: &Camera,
    aspect: f32,
) -> Option<VisibleDepth> {
    let clip_from_world = camera.projection(aspect) * camera.view();
    let mut near = f32::INFINITY;
    let mut far = f32::NEG_INFINITY;
    let mut clipped: Vec<Vec4> = Vec::with_capacity(9);
    let mut scratch: Vec<Vec4> = Vec::with_capacity(9);
    for (mesh, world) in scene.meshes.iter().zip(worlds) {
        if mesh.proxy.is_some() {
            continue;
        }
        let m = clip_from_world * *world;
        let clip: Vec<Vec4> = mesh
            .vertices
            .iter()
            .map(|v| m * Vec4::new(v.position[0], v.position[1], v.position[2], 1.0))
            .collect();
        let codes: Vec<u8> = clip.iter().map(|c| outside(*c)).collect();
        for t in mesh.indices.chunks_exact(3) {
            let (Some(&a), Some(&b), Some(&c)) = (
                clip.get(t[0] as usize),
                clip.get(t[1] as usize),
                clip.get(t[2] as usize),
            ) else {
                continue;
            };
            let (ca, cb, cc) = (
                codes[t[0] as usize],
                codes[t[1] as usize],
                codes[t[2] as usize],
            );
            if ca & cb & cc != 0 {
                // All three corners beyond the same plane: out of view.
                continue;
            }
            if ca | cb | cc == 0 {
                for p in [a, b, c] {
                    near = near.min(p.w);
                    far = far.max(p.w);
                }
                continue;
            }
            clipped.clear();
            clipped.extend([a, b, c]);
            for plane in 0..6 {
                clip_polygon(&clipped, plane, &mut scratch);
                std::mem::swap(&mut clipped, &mut scratch);
                if clipped.is_empty() {
                    break;
                }
            }
            for p in &clipped {
                near = near.min(p.w);
                far = far.max(p.w);
            }
        }
    }
    // Clip-space w is the eye depth for a perspective projection.
    (near.is_finite() && far.is_finite() && near <= far).then_some(VisibleDepth { near, far })
}

/// Signed distance of a clip-space point to a frustum plane (inside: ≥ 0): left, right,
/// bottom, top, near (wgpu's depth starts at 0), far.
fn plane_distance(p: Vec4, plane: usize) -> f32 {
    match plane {
        0 => p.w + p.x,
        1 => p.w - p.x,
        2 => p.w + p.y,
        3 => p.w - p.y,
        4 => p.z,
        _ => p.w - p.z,
    }
}

/// The planes a clip-space point is outside of, one bit each.
fn outside(p: Vec4) -> u8 {
    (0..6).fold(0, |code, plane| {
        if plane_distance(p, plane) < 0.0 {
            code | 1 << plane
        } else {
            code
        }
    })
}

/// Sutherland–Hodgman: the part of a convex polygon on the inside of one plane.
fn clip_polygon(polygon: &[Vec4], plane: usize, out: &mut Vec<Vec4>) {
    out.clear();
    for (i, &a) in polygon.iter().enumerate() {
        let b = polygon[(i + 1) % polygon.len()];
        let (da, db) = (plane_distance(a, plane), plane_distance(b, plane));
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            out.push(a + (b - a) * t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// One quad mesh, in the plane y = 0, from (-size, -size) to (size, size) in x and z.
    fn floor(size: f32) -> Scene {
        let vertex = |x: f32, z: f32| super::super::Vertex {
            position: [x, 0.0, z],
            normal: [0.0, 1.0, 0.0],
            uv: [0.0, 0.0],
            control: [[0.0; 4]; 4],
        };
        let mesh = super::super::Mesh {
            name: "floor".to_string(),
            proxy: None,
            vertices: vec![
                vertex(-size, -size),
                vertex(size, -size),
                vertex(size, size),
                vertex(-size, size),
            ],
            indices: vec![0, 1, 2, 0, 2, 3],
            material: None,
            world_from_mesh: Mat4::IDENTITY,
            node: None,
            morph: None,
        };
        let bounds = (Vec3::new(-size, 0.0, -size), Vec3::new(size, 0.0, size));
        Scene {
            meshes: vec![mesh],
            materials: Vec::new(),
            textures: Vec::new(),
            camera: Camera::framing(bounds.0, bounds.1),
            camera_from_file: false,
            bounds,
            lights: Vec::new(),
            rig: Default::default(),
            camera_node: None,
            warnings: Vec::new(),
        }
    }

    /// A camera at `eye` looking along -z, 90° vertical field of view.
    fn camera(eye: Vec3, znear: f32, zfar: f32) -> Camera {
        Camera {
            world_from_camera: Mat4::from_translation(eye),
            yfov: std::f32::consts::FRAC_PI_2,
            znear,
            zfar,
        }
    }

    #[test]
    fn a_floor_larger_than_the_view_counts_only_where_it_is_seen() {
        // Camera 1 above a huge floor looking along it (horizontally): the floor is seen from
        // the bottom edge of the picture (45° down: eye depth 1) to the far plane.
        let scene = floor(1000.0);
        let cam = camera(Vec3::new(0.0, 1.0, 0.0), 0.1, 50.0);
        let d = visible_depth(&scene, &[Mat4::IDENTITY], &cam, 1.0).unwrap();
        assert!((d.near - 1.0).abs() < 1e-3, "{d:?}");
        assert!((d.far - 50.0).abs() < 1e-2, "{d:?}");
    }

    #[test]
    fn a_scene_behind_the_camera_or_a_proxy_is_not_in_view() {
        let mut scene = floor(1.0);
        let behind = camera(Vec3::new(0.0, 0.0, -10.0), 0.1, 100.0);
        let world = [Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2)];
        assert_eq!(visible_depth(&scene, &world, &behind, 1.0), None);
        let front = camera(Vec3::new(0.0, 0.0, 10.0), 0.1, 100.0);
        // Rotated to face the camera: a square at eye depth 10.
        let d = visible_depth(&scene, &world, &front, 1.0).unwrap();
        assert!(
            (d.near - 10.0).abs() < 1e-3 && (d.far - 10.0).abs() < 1e-3,
            "{d:?}"
        );
        scene.meshes[0].proxy = Some(super::super::Proxy { feather: 0.0 });
        assert_eq!(visible_depth(&scene, &world, &front, 1.0), None);
    }
}
