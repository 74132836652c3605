//! Textures for a plan's pooled slots, kept across frames while the descriptions match.

use super::context::texture_format;
use crate::compile::Slot;
use crate::registry::TargetFormat;

pub struct PooledTexture {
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
        desc: desc.clone(),
        texture,
        view,
    }
}

impl TexturePool {
    /// Makes slot `i` of the plan available as texture `i`, reusing what matches.
    pub fn prepare(&mut self, device: &wgpu::Device, slots: &[Slot]) {
        self.textures.truncate(slots.len());
        for (i, slot) in slots.iter().enumerate() {
            let label = format!("atelier slot {i}");
            match self.textures.get(i) {
                Some(t) if t.desc == *slot => {}
                Some(_) => {
                    self.textures[i] = create_texture(device, slot, &label);
                    self.generation += 1;
                }
                None => {
                    self.textures.push(create_texture(device, slot, &label));
                    self.generation += 1;
                }
            }
        }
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
