//! Shows render targets in egui without copying them to the CPU: a small pass
//! (`viewer.wgsl`) draws a target into an 8-bit sRGB display texture registered with
//! egui-wgpu as a native texture. The viewport and every node thumbnail is one [`Display`].

use crate::gpu::{Context, GpuError, TargetImage, read_texture};
use crate::registry::TargetFormat;
use wgpu::util::DeviceExt;

/// Which channels the viewer shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Channel {
    #[default]
    Rgb,
    R,
    G,
    B,
    A,
}

impl Channel {
    pub const ALL: [Channel; 5] = [Channel::Rgb, Channel::R, Channel::G, Channel::B, Channel::A];
    pub fn label(self) -> &'static str {
        match self {
            Channel::Rgb => "RGB",
            Channel::R => "R",
            Channel::G => "G",
            Channel::B => "B",
            Channel::A => "A",
        }
    }
}

/// How the values of a target become colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViewMode {
    /// The channels as they are (with exposure, transfer and inversion).
    #[default]
    Values,
    /// A flow field (xy: a direction of arbitrary sign, z: anisotropy) as an orientation
    /// colour wheel: hue is the direction (opposite directions share a hue), saturation the
    /// anisotropy.
    Flow,
    /// A structure tensor (E, F, G) as an orientation colour wheel: hue is the major
    /// eigenvector's direction, saturation the anisotropy, brightness the major eigenvalue
    /// (on a log scale of 14 stops below the exposure's white).
    Tensor,
}

impl ViewMode {
    pub const ALL: [ViewMode; 3] = [ViewMode::Values, ViewMode::Flow, ViewMode::Tensor];
    pub fn label(self) -> &'static str {
        match self {
            ViewMode::Values => "values",
            ViewMode::Flow => "flow wheel",
            ViewMode::Tensor => "tensor wheel",
        }
    }

    /// What suits a socket: tensors and flow fields as colour wheels, the rest as values.
    pub fn for_socket(ty: crate::registry::SocketType, name: &str) -> ViewMode {
        match ty {
            crate::registry::SocketType::Tensor => ViewMode::Tensor,
            crate::registry::SocketType::Vector if name.contains("flow") => ViewMode::Flow,
            _ => ViewMode::Values,
        }
    }
}

/// How a target is turned into a picture (thesis 6.3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewSettings {
    pub channel: Channel,
    /// Linear colour through the sRGB transfer (on) or raw values as intensities (off).
    pub srgb: bool,
    /// Shows `-value`, so the negative half of a signed control map is visible.
    pub invert: bool,
    /// Exposure in stops (depth in scene units needs a negative one).
    pub exposure: f32,
    pub mode: ViewMode,
}

impl Default for ViewSettings {
    fn default() -> Self {
        ViewSettings {
            channel: Channel::Rgb,
            srgb: true,
            invert: false,
            exposure: 0.0,
            mode: ViewMode::Values,
        }
    }
}

impl ViewSettings {
    /// The settings a socket's thumbnail and first view start with: colour as a picture,
    /// tensors and flow as colour wheels, other data raw.
    pub fn for_socket(ty: crate::registry::SocketType, name: &str) -> ViewSettings {
        let mode = ViewMode::for_socket(ty, name);
        ViewSettings {
            srgb: matches!(ty, crate::registry::SocketType::Color),
            mode,
            ..ViewSettings::default()
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ViewUniform {
    channel: u32,
    srgb: u32,
    invert: u32,
    channels: u32,
    display: [f32; 2],
    gain: f32,
    mode: u32,
    /// The part of the source shown (texture coordinates: min x, min y, width, height).
    window: [f32; 4],
}

/// A picture egui can show: a display texture and its egui id.
pub struct Display {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    pub id: egui::TextureId,
    pub size: (u32, u32),
}

pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// The format egui reads display textures in: the same bytes, not decoded.
const EGUI_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

pub struct ViewerGpu {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

impl ViewerGpu {
    pub fn new(device: &wgpu::Device) -> ViewerGpu {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("editor viewer"),
            source: wgpu::ShaderSource::Wgsl(include_str!("viewer.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("editor viewer"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("editor viewer"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("editor viewer"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: DISPLAY_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            multiview_mask: None,
            cache: None,
        });
        ViewerGpu { pipeline, layout }
    }

    /// Records the drawing of `source` into `display` (made or resized to `size` first, and
    /// registered with egui under the same id).
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &self,
        device: &wgpu::Device,
        egui_renderer: &mut egui_wgpu::Renderer,
        encoder: &mut wgpu::CommandEncoder,
        source: &wgpu::TextureView,
        format: TargetFormat,
        display: &mut Option<Display>,
        size: (u32, u32),
        settings: &ViewSettings,
    ) {
        let whole = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1.0, 1.0));
        self.draw_window(
            device,
            egui_renderer,
            encoder,
            source,
            format,
            display,
            size,
            settings,
            whole,
        );
    }

    /// Like [`ViewerGpu::draw`], of the part `window` (texture coordinates) of `source`: the
    /// viewer's 2D zoom, drawn at screen resolution with nearest-neighbour texels (egui's own
    /// sampling would blend them).
    #[allow(clippy::too_many_arguments)]
    pub fn draw_window(
        &self,
        device: &wgpu::Device,
        egui_renderer: &mut egui_wgpu::Renderer,
        encoder: &mut wgpu::CommandEncoder,
        source: &wgpu::TextureView,
        format: TargetFormat,
        display: &mut Option<Display>,
        size: (u32, u32),
        settings: &ViewSettings,
        window: egui::Rect,
    ) {
        let size = (size.0.max(1), size.1.max(1));
        if display.as_ref().map(|d| d.size) != Some(size) {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("editor display"),
                size: wgpu::Extent3d {
                    width: size.0,
                    height: size.1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DISPLAY_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[EGUI_FORMAT],
            });
            let view = texture.create_view(&Default::default());
            // egui reads native textures as sRGB-encoded bytes (Rgba8Unorm): through an sRGB
            // view its sampler would decode them once more and the picture would show darker.
            let egui_view = texture.create_view(&wgpu::TextureViewDescriptor {
                format: Some(EGUI_FORMAT),
                ..Default::default()
            });
            let id = match display.take() {
                Some(old) => {
                    egui_renderer.update_egui_texture_from_wgpu_texture(
                        device,
                        &egui_view,
                        wgpu::FilterMode::Nearest,
                        old.id,
                    );
                    old.id
                }
                None => egui_renderer.register_native_texture(
                    device,
                    &egui_view,
                    wgpu::FilterMode::Nearest,
                ),
            };
            *display = Some(Display {
                texture,
                view,
                id,
                size,
            });
        }
        let Some(target) = display.as_ref() else {
            return;
        };
        let uniform = ViewUniform {
            channel: settings.channel as u32,
            srgb: u32::from(settings.srgb),
            invert: u32::from(settings.invert),
            channels: format.channels(),
            display: [size.0 as f32, size.1 as f32],
            gain: 2f32.powf(settings.exposure.clamp(-20.0, 20.0)),
            mode: settings.mode as u32,
            window: [window.min.x, window.min.y, window.width(), window.height()],
        };
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("editor viewer"),
            contents: bytemuck::bytes_of(&uniform),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("editor viewer"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(source),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: buffer.as_entire_binding(),
                },
            ],
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("editor viewer"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// One texel of a target, for the pixel readout under the cursor (a 1x1 copy, not the image).
pub fn read_texel(
    ctx: &Context,
    texture: &wgpu::Texture,
    format: TargetFormat,
    x: u32,
    y: u32,
) -> Result<[f32; 4], GpuError> {
    let size = texture.size();
    if x >= size.width || y >= size.height {
        return Err(GpuError::Readback(format!(
            "texel ({x}, {y}) is outside the {}x{} target",
            size.width, size.height
        )));
    }
    let one = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("editor texel"),
        size: wgpu::Extent3d {
            width: 1,
            height: 1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: texture.format(),
        usage: wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_texture(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d { x, y, z: 0 },
            aspect: wgpu::TextureAspect::All,
        },
        one.as_image_copy(),
        wgpu::Extent3d {
            width: 1,
            height: 1,
            depth_or_array_layers: 1,
        },
    );
    ctx.queue.submit([encoder.finish()]);
    let image: TargetImage = read_texture(ctx, &one, format)?;
    let p = image.pixel(0, 0);
    Ok(if format.channels() == 1 {
        [p[0], 0.0, 0.0, 0.0]
    } else {
        p
    })
}

/// Reads a display texture back (tests and screenshots): RGBA8, sRGB-encoded.
pub fn read_display(ctx: &Context, display: &Display) -> Result<image::RgbaImage, GpuError> {
    let (w, h) = display.size;
    let row = (w * 4).div_ceil(256) * 256;
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("editor display readback"),
        size: u64::from(row * h),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        display.texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(h),
            },
        },
        display.texture.size(),
    );
    ctx.queue.submit([encoder.finish()]);
    let data = crate::gpu::map_for_reading(ctx, &buffer)?;
    let mut out = image::RgbaImage::new(w, h);
    for y in 0..h {
        let start = (y * row) as usize;
        let src = &data[start..start + (w * 4) as usize];
        for x in 0..w {
            let i = (x * 4) as usize;
            out.put_pixel(
                x,
                y,
                image::Rgba([src[i], src[i + 1], src[i + 2], src[i + 3]]),
            );
        }
    }
    drop(data);
    buffer.unmap();
    Ok(out)
}
