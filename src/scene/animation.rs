//! glTF animation of node transforms: the node hierarchy of a scene with its rest pose, the
//! keyframe channels, and [`Rig::pose`], the world matrix of every node at a time.
//!
//! Interpolation follows the glTF 2.0 specification (§3.11): `STEP` holds the previous key,
//! `LINEAR` lerps translation and scale and slerps rotation, `CUBICSPLINE` is the cubic Hermite
//! spline over (in-tangent, value, out-tangent) triplets, with tangents scaled by the key
//! interval. Before the first key a channel holds its first value, after the last its last.

use glam::{Mat4, Quat, Vec3, Vec4};

/// One instance of a glTF node in the scene hierarchy.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// The glTF node index (channels target it).
    pub gltf_index: usize,
    /// Index into [`Rig::nodes`] of the parent instance; parents come before children.
    pub parent: Option<usize>,
    /// The node's own transform as the file gives it (a matrix or TRS).
    pub rest: Mat4,
    /// The rest transform decomposed, the base an animated node's channels override.
    pub translation: Vec3,
    pub rotation: Quat,
    pub scale: Vec3,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Property {
    Translation,
    Rotation,
    Scale,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    Step,
    Linear,
    CubicSpline,
}

/// Keyframes of one property of one glTF node.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    pub gltf_node: usize,
    pub property: Property,
    pub interpolation: Interpolation,
    /// Key times in seconds, strictly increasing.
    pub times: Vec<f32>,
    /// One value per key (xyz or a quaternion xyzw); for `CubicSpline` three per key:
    /// in-tangent, value, out-tangent.
    pub values: Vec<Vec4>,
}

/// Keyframes of the morph-target weights of one glTF node (every target at once).
#[derive(Debug, Clone, PartialEq)]
pub struct WeightChannel {
    pub gltf_node: usize,
    pub interpolation: Interpolation,
    pub times: Vec<f32>,
    /// `targets` weights per key (three groups per key for `CubicSpline`: in-tangents,
    /// values, out-tangents).
    pub values: Vec<f32>,
    pub targets: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    pub name: String,
    pub channels: Vec<Channel>,
    pub weights: Vec<WeightChannel>,
}

/// The scene's node hierarchy and animations.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rig {
    pub nodes: Vec<Node>,
    pub animations: Vec<Animation>,
    /// The animation that plays (an index into `animations`; the first by default).
    pub clip: usize,
}

impl Channel {
    fn key_value(&self, key: usize) -> Vec4 {
        match self.interpolation {
            Interpolation::CubicSpline => self.values[key * 3 + 1],
            _ => self.values[key],
        }
    }

    /// The channel's value at `time`.
    pub fn sample(&self, time: f32) -> Vec4 {
        let last = self.times.len() - 1;
        if time <= self.times[0] || last == 0 {
            return self.key_value(0);
        }
        if time >= self.times[last] {
            return self.key_value(last);
        }
        // The key interval [k, k + 1] holding `time`.
        let k = self.times.partition_point(|t| *t <= time) - 1;
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let dt = t1 - t0;
        let s = ((time - t0) / dt).clamp(0.0, 1.0);
        match self.interpolation {
            Interpolation::Step => self.values[k],
            Interpolation::Linear => {
                let (a, b) = (self.values[k], self.values[k + 1]);
                if self.property == Property::Rotation {
                    let qa = Quat::from_vec4(a).normalize();
                    let qb = Quat::from_vec4(b).normalize();
                    Vec4::from(qa.slerp(qb, s))
                } else {
                    a.lerp(b, s)
                }
            }
            Interpolation::CubicSpline => {
                let p0 = self.values[k * 3 + 1];
                let m0 = self.values[k * 3 + 2] * dt;
                let p1 = self.values[(k + 1) * 3 + 1];
                let m1 = self.values[(k + 1) * 3] * dt;
                let (s2, s3) = (s * s, s * s * s);
                let v = p0 * (2.0 * s3 - 3.0 * s2 + 1.0)
                    + m0 * (s3 - 2.0 * s2 + s)
                    + p1 * (-2.0 * s3 + 3.0 * s2)
                    + m1 * (s3 - s2);
                if self.property == Property::Rotation {
                    Vec4::from(Quat::from_vec4(v).normalize())
                } else {
                    v
                }
            }
        }
    }

    pub fn end(&self) -> f32 {
        self.times.last().copied().unwrap_or(0.0)
    }
}

impl WeightChannel {
    /// The group of `targets` values of one key (`part`: 0 in-tangent, 1 value, 2 out-tangent
    /// for `CubicSpline`).
    fn group(&self, key: usize, part: usize) -> &[f32] {
        let n = self.targets;
        let at = match self.interpolation {
            Interpolation::CubicSpline => (key * 3 + part) * n,
            _ => key * n,
        };
        &self.values[at..at + n]
    }

    /// The weights at `time` (glTF: weights interpolate linearly, or by the cubic spline).
    pub fn sample(&self, time: f32) -> Vec<f32> {
        let last = self.times.len() - 1;
        if time <= self.times[0] || last == 0 {
            return self.group(0, 1).to_vec();
        }
        if time >= self.times[last] {
            return self.group(last, 1).to_vec();
        }
        let k = self.times.partition_point(|t| *t <= time) - 1;
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let dt = t1 - t0;
        let s = ((time - t0) / dt).clamp(0.0, 1.0);
        match self.interpolation {
            Interpolation::Step => self.group(k, 1).to_vec(),
            Interpolation::Linear => self
                .group(k, 1)
                .iter()
                .zip(self.group(k + 1, 1))
                .map(|(a, b)| a + (b - a) * s)
                .collect(),
            Interpolation::CubicSpline => {
                let (s2, s3) = (s * s, s * s * s);
                (0..self.targets)
                    .map(|i| {
                        let p0 = self.group(k, 1)[i];
                        let m0 = self.group(k, 2)[i] * dt;
                        let p1 = self.group(k + 1, 1)[i];
                        let m1 = self.group(k + 1, 0)[i] * dt;
                        p0 * (2.0 * s3 - 3.0 * s2 + 1.0)
                            + m0 * (s3 - 2.0 * s2 + s)
                            + p1 * (-2.0 * s3 + 3.0 * s2)
                            + m1 * (s3 - s2)
                    })
                    .collect()
            }
        }
    }
}

impl Rig {
    /// The animation that plays: the chosen clip (none when the file has no animation).
    fn playing(&self) -> impl Iterator<Item = &Animation> {
        self.animations.get(self.clip).into_iter()
    }

    /// The clip `choice` names: an index (`0`, `1`, …) or an animation's name; the error lists
    /// the clips there are.
    pub fn find_clip(&self, choice: &str) -> Result<usize, String> {
        let choice = choice.trim();
        let by_name = self.animations.iter().position(|a| a.name == choice);
        let by_index = choice
            .parse::<usize>()
            .ok()
            .filter(|i| *i < self.animations.len());
        by_name.or(by_index).ok_or_else(|| {
            let clips: Vec<String> = self
                .animations
                .iter()
                .enumerate()
                .map(|(i, a)| {
                    if a.name.is_empty() {
                        format!("{i} (unnamed)")
                    } else {
                        format!("{i} `{}`", a.name)
                    }
                })
                .collect();
            if clips.is_empty() {
                format!("no animation `{choice}`: the scene has none")
            } else {
                format!(
                    "no animation `{choice}`; the scene has {}",
                    clips.join(", ")
                )
            }
        })
    }

    pub fn is_animated(&self) -> bool {
        self.playing()
            .any(|a| !a.channels.is_empty() || !a.weights.is_empty())
    }

    /// The time of the playing clip's last key (seconds).
    pub fn duration(&self) -> f32 {
        self.playing()
            .flat_map(|a| {
                a.channels.iter().map(Channel::end).chain(
                    a.weights
                        .iter()
                        .map(|w| w.times.last().copied().unwrap_or(0.0)),
                )
            })
            .fold(0.0, f32::max)
    }

    /// The world matrix of each mesh at `time`: its node's pose, or its fixed placement.
    pub fn mesh_worlds(&self, meshes: &[super::Mesh], time: f32) -> Vec<Mat4> {
        if !self.is_animated() {
            return meshes.iter().map(|m| m.world_from_mesh).collect();
        }
        let pose = self.pose(time);
        meshes
            .iter()
            .map(|m| {
                m.node
                    .and_then(|n| pose.get(n))
                    .copied()
                    .unwrap_or(m.world_from_mesh)
            })
            .collect()
    }

    /// The animated morph-target weights at `time`, by glTF node (nodes without a weights
    /// channel keep their mesh's default weights).
    pub fn weights(&self, time: f32) -> std::collections::HashMap<usize, Vec<f32>> {
        let time = if time.is_finite() { time } else { 0.0 };
        self.playing()
            .flat_map(|a| &a.weights)
            .map(|w| (w.gltf_node, w.sample(time)))
            .collect()
    }

    /// The world matrix of every node instance at `time` (seconds) in the playing clip (a
    /// later channel on the same property wins).
    pub fn pose(&self, time: f32) -> Vec<Mat4> {
        let time = if time.is_finite() { time } else { 0.0 };
        let mut trs: Vec<Option<(Vec3, Quat, Vec3)>> = vec![None; self.nodes.len()];
        for channel in self.playing().flat_map(|a| &a.channels) {
            let value = channel.sample(time);
            for (i, node) in self.nodes.iter().enumerate() {
                if node.gltf_index != channel.gltf_node {
                    continue;
                }
                let entry = trs[i].get_or_insert((node.translation, node.rotation, node.scale));
                match channel.property {
                    Property::Translation => entry.0 = value.truncate(),
                    Property::Rotation => entry.1 = Quat::from_vec4(value).normalize(),
                    Property::Scale => entry.2 = value.truncate(),
                }
            }
        }
        let mut world: Vec<Mat4> = Vec::with_capacity(self.nodes.len());
        for (i, node) in self.nodes.iter().enumerate() {
            let local = match trs[i] {
                Some((t, r, s)) => Mat4::from_scale_rotation_translation(s, r, t),
                None => node.rest,
            };
            let parent = node
                .parent
                .and_then(|p| world.get(p).copied())
                .unwrap_or(Mat4::IDENTITY);
            world.push(parent * local);
        }
        world
    }
}
