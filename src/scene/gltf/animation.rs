//! Animations: node-transform channels as keyframes, morph-weight channels of meshes with
//! control morph targets; every key time and value checked.

use super::buffers::Buffers;
use super::{SceneError, err};
use crate::scene::animation::{Animation, Channel, Interpolation, Property, WeightChannel};

/// The node-transform channels of every animation; morph-target weights are skipped with a
/// warning (the scene pass has no morph targets).
pub(super) fn read_animations(
    doc: &gltf::Document,
    buffers: &Buffers,
    file: &str,
    warnings: &mut Vec<String>,
) -> Result<Vec<Animation>, SceneError> {
    let mut animations = Vec::new();
    for anim in doc.animations() {
        let name = anim
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("animation {}", anim.index()));
        let mut channels = Vec::new();
        let mut weights = Vec::new();
        // The `gltf` crate validates a channel's sampler index but not its target node, and
        // `Target::node` unwraps: the index is checked against the document's JSON first.
        let node_count = doc.as_json().nodes.len();
        let raw_channels = doc
            .as_json()
            .animations
            .get(anim.index())
            .map(|a| a.channels.as_slice())
            .unwrap_or_default();
        for (c, channel) in anim.channels().enumerate() {
            let at = |what: &str| format!("animation `{name}` channel {c}: {what}");
            if let Some(raw) = raw_channels.get(c)
                && raw.target.node.value() >= node_count
            {
                return Err(err(
                    file,
                    at(&format!(
                        "target node {} does not exist (the file has {node_count} node(s))",
                        raw.target.node.value()
                    )),
                ));
            }
            if let Some(raw) = raw_channels.get(c)
                && raw.target.path == gltf::json::validation::Checked::Invalid
            {
                return Err(err(
                    file,
                    at("the target `path` is not translation, rotation, scale or weights"),
                ));
            }
            let property = match channel.target().property() {
                gltf::animation::Property::Translation => Property::Translation,
                gltf::animation::Property::Rotation => Property::Rotation,
                gltf::animation::Property::Scale => Property::Scale,
                gltf::animation::Property::MorphTargetWeights => {
                    if let Some(w) = read_weight_channel(&channel, buffers, file, &at)? {
                        weights.push(w);
                    } else {
                        warnings.push(at("the node's mesh has no morph targets; ignored"));
                    }
                    continue;
                }
            };
            if let Some(ch) = read_channel(&channel, property, buffers, file, &at, warnings)? {
                channels.push(ch);
            }
        }
        animations.push(Animation {
            name,
            channels,
            weights,
        });
    }
    Ok(animations)
}

/// A translation, rotation or scale channel; `None` (with a warning) for rotations stored as
/// normalized integers.
fn read_channel(
    channel: &gltf::animation::Channel,
    property: Property,
    buffers: &Buffers,
    file: &str,
    at: &dyn Fn(&str) -> String,
    warnings: &mut Vec<String>,
) -> Result<Option<Channel>, SceneError> {
    use gltf::accessor::Dimensions;
    let sampler = channel.sampler();
    let interpolation = interpolation_of(&sampler);
    let times = key_times(&sampler, buffers, file, at)?;
    let dims: &[Dimensions] = match property {
        Property::Rotation => &[Dimensions::Vec4],
        _ => &[Dimensions::Vec3],
    };
    let output = sampler.output();
    if property == Property::Rotation && output.data_type() != gltf::accessor::DataType::F32 {
        warnings.push(at(
            "rotations stored as normalized integers are not supported; ignored",
        ));
        return Ok(None);
    }
    let values: Vec<glam::Vec4> = buffers
        .floats(&output, file, dims)
        .map_err(|e| err(file, at(&e.what)))?
        .into_iter()
        .map(glam::Vec4::from)
        .collect();
    let per_key = if interpolation == Interpolation::CubicSpline {
        3
    } else {
        1
    };
    if values.len() != times.len() * per_key {
        return Err(err(
            file,
            at(&format!(
                "{} key(s) need {} value(s), the output accessor holds {}",
                times.len(),
                times.len() * per_key,
                values.len()
            )),
        ));
    }
    if values.iter().any(|v| !v.is_finite()) {
        return Err(err(file, at("keyframe values must be finite")));
    }
    Ok(Some(Channel {
        gltf_node: channel.target().node().index(),
        property,
        interpolation,
        times,
        values,
    }))
}

/// The key times of a sampler: finite, ≥ 0 and increasing.
fn key_times(
    sampler: &gltf::animation::Sampler,
    buffers: &Buffers,
    file: &str,
    at: &dyn Fn(&str) -> String,
) -> Result<Vec<f32>, SceneError> {
    let times = scalars(buffers, &sampler.input(), file, at)?;
    if times.is_empty() {
        return Err(err(file, at("the sampler has no keys")));
    }
    if let Some(k) = times.iter().position(|t| !t.is_finite() || *t < 0.0) {
        return Err(err(
            file,
            at(&format!(
                "key {k} has time {}; times must be finite and ≥ 0",
                times[k]
            )),
        ));
    }
    if let Some(k) = times.windows(2).position(|w| w[1] <= w[0]) {
        return Err(err(
            file,
            at(&format!(
                "key times must increase (key {} at {} s follows {} s)",
                k + 1,
                times[k + 1],
                times[k]
            )),
        ));
    }
    Ok(times)
}

/// A morph-target weights channel; `None` when the node's mesh has no morph targets.
fn read_weight_channel(
    channel: &gltf::animation::Channel,
    buffers: &Buffers,
    file: &str,
    at: &dyn Fn(&str) -> String,
) -> Result<Option<WeightChannel>, SceneError> {
    let node = channel.target().node();
    let targets = node
        .mesh()
        .and_then(|m| m.primitives().map(|p| p.morph_targets().len()).max())
        .unwrap_or(0);
    if targets == 0 {
        return Ok(None);
    }
    let sampler = channel.sampler();
    let interpolation = interpolation_of(&sampler);
    let times = key_times(&sampler, buffers, file, at)?;
    let values = scalars(buffers, &sampler.output(), file, at)?;
    let per_key = if interpolation == Interpolation::CubicSpline {
        3
    } else {
        1
    };
    let expected = times.len() * targets * per_key;
    if values.len() != expected {
        return Err(err(
            file,
            at(&format!(
                "{} key(s) of {targets} morph weight(s) need {expected} value(s), the output accessor holds {}",
                times.len(),
                values.len()
            )),
        ));
    }
    if values.iter().any(|v| !v.is_finite()) {
        return Err(err(file, at("morph weights must be finite")));
    }
    Ok(Some(WeightChannel {
        gltf_node: node.index(),
        interpolation,
        times,
        values,
        targets,
    }))
}

fn interpolation_of(sampler: &gltf::animation::Sampler) -> Interpolation {
    match sampler.interpolation() {
        gltf::animation::Interpolation::Step => Interpolation::Step,
        gltf::animation::Interpolation::Linear => Interpolation::Linear,
        gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
    }
}

/// The values of a SCALAR float accessor of an animation channel.
fn scalars(
    buffers: &Buffers,
    accessor: &gltf::Accessor,
    file: &str,
    at: &dyn Fn(&str) -> String,
) -> Result<Vec<f32>, SceneError> {
    Ok(buffers
        .floats(accessor, file, &[gltf::accessor::Dimensions::Scalar])
        .map_err(|e| err(file, at(&e.what)))?
        .into_iter()
        .map(|v| v[0])
        .collect())
}
