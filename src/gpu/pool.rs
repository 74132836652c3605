//! Textures for a plan's pooled slots, kept across frames while the descriptions match.

use super::context::texture_format;
use crate::compile::{Plan, Slot};
use crate::registry::TargetFormat;

/// A pooled texture wgpu could not create (out of memory, or a limit), with wgpu's words.
#[derive(Debug)]
pub struct SlotFailure {
    pub slot: usize,
    pub why: String,
}

/// What a user can act on when slot `failure.slot` of `plan` cannot be created: the targets
/// that live in it, its size and format, and what the whole plan asks for. wgpu's own message
/// names only the texture's label (`atelier slot N`), which means nothing outside the pool.
pub fn describe_slot_failure(plan: &Plan, failure: &SlotFailure) -> String {
    let residents: Vec<String> = plan
        .resources
        .iter()
        .filter(|r| r.slot == failure.slot)
        .map(|r| format!("`{}`", r.name))
        .collect();
    let holding = if residents.is_empty() {
        "no named target".to_string()
    } else {
        residents.join(", ")
    };
    let (size, format, bytes) = match plan.slots.get(failure.slot) {
        Some(s) => (
            format!("{}x{}", s.width, s.height),
            format!("{:?}", s.format),
            s.bytes,
        ),
        None => ("unknown size".to_string(), "unknown format".to_string(), 0),
    };
    format!(
        "cannot create the texture of {holding} ({size} {format}, {bytes} bytes; pooled slot {}): \
         the plan's targets need {} bytes in all at {}x{}; render smaller (--size) or with less \
         precision (--quality draft) ({})",
        failure.slot,
        plan.memory_bytes,
        plan.width,
        plan.height,
        failure.why.trim()
    )
}

pub struct PooledTexture {
    /// Unique per texture created by the pool: what the pass cache knows a texture by.
    pub id: u64,
    pub desc: Slot,
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

#[derive(Default)]
pub struct TexturePool {
    textures: Vec<PooledTexture>,
    /// 1×1 zero textures per format for optional inputs left unconnected.
    zeros: Vec<(TargetFormat, wgpu::Texture, wgpu::TextureView)>,
    /// Counts texture creations: bind groups made at another generation are stale.
    generation: u64,
}

pub fn create_texture(device: &wgpu::Device, desc: &Slot, label: &str) -> PooledTexture {
    let format = texture_format(desc.format);
    let usage = if desc.format == TargetFormat::Depth32Float {
        wgpu::TextureUsages::RENDER_ATTACHMENT
    } else {
        wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST
    };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: desc.width,
            height: desc.height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    PooledTexture {
        id: 0,
        desc: desc.clone(),
        texture,
        view,
    }
}

impl TexturePool {
    /// Makes slot `i` of the plan available as texture `i`, reusing what matches. Each texture
    /// is created in its own error scopes, so a failure names its slot (an out-of-memory error
    /// otherwise surfaces later as "label is invalid" from the first view or bind group).
    pub fn prepare(&mut self, device: &wgpu::Device, slots: &[Slot]) -> Result<(), SlotFailure> {
        self.textures.truncate(slots.len());
        for (i, slot) in slots.iter().enumerate() {
            if self.textures.get(i).is_some_and(|t| t.desc == *slot) {
                continue;
            }
            let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
            let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
            let texture = create_texture(device, slot, &format!("atelier slot {i}"));
            let invalid = pollster::block_on(validation.pop());
            let out_of_memory = pollster::block_on(oom.pop());
            if let Some(e) = out_of_memory.or(invalid) {
                // A half-made pool must not be reused: the slots from here on are rebuilt.
                self.textures.truncate(i);
                self.generation += 1;
                return Err(SlotFailure {
                    slot: i,
                    why: e.to_string(),
                });
            }
            self.generation += 1;
            let texture = PooledTexture {
                id: self.generation,
                ..texture
            };
            if i < self.textures.len() {
                self.textures[i] = texture;
            } else {
                self.textures.push(texture);
            }
        }
        Ok(())
    }

    pub fn get(&self, slot: usize) -> Option<&PooledTexture> {
        self.textures.get(slot)
    }

    pub fn zero_view(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: TargetFormat,
    ) -> &wgpu::TextureView {
        if let Some(pos) = self.zeros.iter().position(|(f, _, _)| *f == format) {
            return &self.zeros[pos].2;
        }
        let t = create_texture(
            device,
            &Slot {
                format,
                width: 1,
                height: 1,
                bytes: format.bytes_per_pixel(),
            },
            "atelier zero input",
        );
        let zeros = vec![0u8; format.bytes_per_pixel() as usize];
        queue.write_texture(
            t.texture.as_image_copy(),
            &zeros,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(format.bytes_per_pixel() as u32),
                rows_per_image: None,
            },
            wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: 1,
            },
        );
        self.zeros.push((format, t.texture, t.view));
        self.generation += 1;
        let last = self.zeros.len() - 1;
        &self.zeros[last].2
    }

    /// The zero texture of a format, if [`TexturePool::zero_view`] created it.
    pub fn zero_view_cached(&self, format: TargetFormat) -> Option<&wgpu::TextureView> {
        self.zeros
            .iter()
            .find(|(f, _, _)| *f == format)
            .map(|(_, _, v)| v)
    }

    /// Bytes currently held by pooled textures.
    /// Changes whenever a texture of the pool is created or replaced.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    pub fn bytes(&self) -> u64 {
        self.textures.iter().map(|t| t.desc.bytes).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::Resource;
    use crate::registry::SocketType;

    fn resource(name: &str, slot: usize, width: u32, height: u32) -> Resource {
        Resource {
            name: name.to_string(),
            socket_type: SocketType::Color,
            format: TargetFormat::Rgba32Float,
            width,
            height,
            slot,
            first_pass: 0,
            last_pass: 1,
        }
    }

    #[test]
    fn a_failed_slot_is_described_by_its_targets_and_size() {
        let slot = |width: u32, height: u32| Slot {
            format: TargetFormat::Rgba32Float,
            width,
            height,
            bytes: u64::from(width) * u64::from(height) * 16,
        };
        let plan = Plan {
            width: 4096,
            height: 2048,
            resources: vec![
                resource("scene.color", 0, 4096, 2048),
                resource("blur.horizontal#internal", 1, 4096, 2048),
                resource("glow.color", 1, 4096, 2048),
            ],
            slots: vec![slot(4096, 2048), slot(4096, 2048)],
            memory_bytes: 2 * 4096 * 2048 * 16,
            ..Plan::default()
        };
        let failure = SlotFailure {
            slot: 1,
            why: "Not enough memory left.".to_string(),
        };
        let message = describe_slot_failure(&plan, &failure);
        for expected in [
            "`blur.horizontal#internal`, `glow.color`",
            "4096x2048 Rgba32Float, 134217728 bytes",
            "pooled slot 1",
            "268435456 bytes in all",
            "Not enough memory left.",
        ] {
            assert!(message.contains(expected), "{expected:?} in {message}");
        }
        assert!(!message.contains("scene.color"), "{message}");
    }
}
