//! The wgpu device: opened headless (tests, CLI) on whatever adapter the machine has.

use std::sync::{Arc, Mutex};

#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "no GPU adapter found ({0}); on Debian install `mesa-vulkan-drivers` for lavapipe, Mesa's Vulkan CPU driver"
    )]
    NoAdapter(String),
    /// wgpu found no adapter of this platform's native backends (Vulkan on Linux, Metal on
    /// macOS, DX12 or Vulkan on Windows), only GL (which Atelier uses only when asked for with
    /// `WGPU_BACKEND=gl`) or nothing at all.
    #[error("{}", no_native_adapter(.found))]
    NoVulkan { found: String },
    /// `WGPU_ADAPTER_NAME` names no adapter of this machine.
    #[error(
        "WGPU_ADAPTER_NAME=`{wanted}` matches no adapter (it is matched against a part of the name, ignoring case); available: {available}"
    )]
    NoMatchingAdapter { wanted: String, available: String },
    #[error("cannot open the GPU device on {adapter}: {why}")]
    Device { adapter: String, why: String },
    #[error("{kind}: {file}: cannot build the pipeline for pass `{pass}`: {why}")]
    Pipeline {
        kind: String,
        file: String,
        pass: String,
        why: String,
    },
    #[error(
        "size {width}x{height} exceeds this adapter's limit of {limit} pixels per side ({adapter})"
    )]
    TooLarge {
        width: u32,
        height: u32,
        limit: u32,
        adapter: String,
    },
    #[error("GPU error while rendering: {0}")]
    Validation(String),
    #[error("reading back a target failed: {0}")]
    Readback(String),
    #[error("{0}")]
    Other(String),
}

/// Adapter, device and queue, plus the errors wgpu reports outside error scopes. A clone
/// shares the device (several renderers on one GPU, e.g. one per quality tier in a benchmark).
#[derive(Clone)]
pub struct Context {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// Whether per-pass GPU timestamps are available.
    pub timestamps: bool,
    uncaptured: Arc<Mutex<Vec<String>>>,
    /// Set by wgpu's device-lost callback: why the device went away.
    lost: Arc<Mutex<Option<String>>>,
}

impl std::fmt::Debug for Context {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Context")
            .field("adapter", &self.adapter_name())
            .finish()
    }
}

/// What to install when no native adapter is found, for this platform.
fn no_native_adapter(found: &str) -> String {
    if cfg!(target_os = "macos") {
        format!("no Metal adapter: this Mac's GPU should offer one; wgpu found {found}")
    } else if cfg!(windows) {
        format!("no DX12 or Vulkan adapter: install your GPU's driver; wgpu found {found}")
    } else {
        format!(
            "no Vulkan adapter: install mesa-vulkan-drivers (lavapipe, Mesa's Vulkan CPU driver) and libvulkan1 (the Vulkan loader), or your GPU's Vulkan driver; wgpu found {found}"
        )
    }
}

/// Backends Atelier renders on by default. GL is left out: its float render targets depend on
/// extensions (EXT_color_buffer_float) that the native backends always have; it is used only
/// when `WGPU_BACKEND` asks for it.
fn native(backend: wgpu::Backend) -> bool {
    matches!(
        backend,
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12
    )
}

/// `llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu)`.
fn describe(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
}

fn describe_all(adapters: &[wgpu::AdapterInfo]) -> String {
    if adapters.is_empty() {
        "none".to_string()
    } else {
        adapters.iter().map(describe).collect::<Vec<_>>().join(", ")
    }
}

/// Which adapter Atelier renders on: one of a native backend (Vulkan, Metal, DX12; see
/// [`choose_adapter_of`] for GL), the one whose name contains `wanted` (`WGPU_ADAPTER_NAME`, ignoring case) when
/// given, else by device type in the order `power` prefers. Returns its index in `adapters`.
pub fn choose_adapter(
    adapters: &[wgpu::AdapterInfo],
    wanted: Option<&str>,
    power: wgpu::PowerPreference,
) -> Result<usize, GpuError> {
    choose_adapter_of(adapters, wanted, power, native)
}

/// [`choose_adapter`] among the adapters whose backend `usable` accepts.
pub fn choose_adapter_of(
    adapters: &[wgpu::AdapterInfo],
    wanted: Option<&str>,
    power: wgpu::PowerPreference,
    usable: fn(wgpu::Backend) -> bool,
) -> Result<usize, GpuError> {
    let matching: Vec<usize> = match wanted {
        Some(w) => {
            let w = w.to_lowercase();
            let m: Vec<usize> = (0..adapters.len())
                .filter(|&i| adapters[i].name.to_lowercase().contains(&w))
                .collect();
            if m.is_empty() {
                return Err(GpuError::NoMatchingAdapter {
                    wanted: wanted.unwrap_or_default().to_string(),
                    available: describe_all(adapters),
                });
            }
            m
        }
        None => (0..adapters.len()).collect(),
    };
    let rank = |t: wgpu::DeviceType| {
        use wgpu::DeviceType::*;
        let order: [wgpu::DeviceType; 5] = match power {
            wgpu::PowerPreference::LowPower => [IntegratedGpu, DiscreteGpu, VirtualGpu, Other, Cpu],
            _ => [DiscreteGpu, IntegratedGpu, VirtualGpu, Other, Cpu],
        };
        order.iter().position(|o| *o == t).unwrap_or(order.len())
    };
    matching
        .iter()
        .copied()
        .filter(|&i| usable(adapters[i].backend))
        .min_by_key(|&i| rank(adapters[i].device_type))
        .ok_or_else(|| {
            let found: Vec<wgpu::AdapterInfo> =
                matching.iter().map(|&i| adapters[i].clone()).collect();
            GpuError::NoVulkan {
                found: if found.is_empty() {
                    "no adapter at all".to_string()
                } else {
                    format!("only {}", describe_all(&found))
                },
            }
        })
}

impl Context {
    /// Opens an adapter of a native backend (see [`choose_adapter`]); honours `WGPU_BACKEND`,
    /// `WGPU_POWER_PREF` and `WGPU_ADAPTER_NAME`, and refuses a name that matches nothing
    /// instead of rendering somewhere else.
    pub fn new_headless() -> Result<Context, GpuError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
        let infos: Vec<wgpu::AdapterInfo> = adapters.iter().map(|a| a.get_info()).collect();
        let wanted = std::env::var("WGPU_ADAPTER_NAME")
            .ok()
            .filter(|w| !w.trim().is_empty());
        let power =
            wgpu::PowerPreference::from_env().unwrap_or(wgpu::PowerPreference::HighPerformance);
        // `WGPU_BACKEND=gl` (or a list naming GL) is the one way to render on GL.
        let gl_asked = wgpu::Backends::from_env().is_some_and(|b| b.contains(wgpu::Backends::GL));
        let usable: fn(wgpu::Backend) -> bool = if gl_asked {
            |b| native(b) || b == wgpu::Backend::Gl
        } else {
            native
        };
        let index = choose_adapter_of(&infos, wanted.as_deref(), power, usable)?;
        let adapter = adapters
            .into_iter()
            .nth(index)
            .ok_or_else(|| GpuError::NoAdapter("the chosen adapter went away".to_string()))?;
        Self::from_adapter(instance, adapter)
    }

    pub fn from_adapter(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
    ) -> Result<Context, GpuError> {
        let (device, queue) = pollster::block_on(
            adapter.request_device(&device_descriptor(&adapter)),
        )
        .map_err(|e| GpuError::Device {
            adapter: adapter.get_info().name,
            why: e.to_string(),
        })?;
        Ok(Self::from_parts(instance, adapter, device, queue))
    }

    /// Wraps a device someone else opened (the editor's window, opened by eframe with
    /// [`device_descriptor`]), so the renderer and the UI share textures.
    pub fn from_parts(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
        device: wgpu::Device,
        queue: wgpu::Queue,
    ) -> Context {
        let info = adapter.get_info();
        let timestamps = device.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let uncaptured = Arc::new(Mutex::new(Vec::new()));
        let sink = uncaptured.clone();
        // wgpu's default handler panics; errors become values instead.
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut v) = sink.lock() {
                v.push(e.to_string());
            }
        }));
        let lost = Arc::new(Mutex::new(None));
        let lost_sink = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut l) = lost_sink.lock() {
                *l = Some(format!("{reason:?}: {message}"));
            }
        });
        Context {
            instance,
            adapter,
            device,
            queue,
            info,
            timestamps,
            uncaptured,
            lost,
        }
    }

    /// `llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu)`.
    pub fn adapter_name(&self) -> String {
        describe(&self.info)
    }

    pub fn max_texture_side(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }

    /// Why the device was lost, if it was (driver reset, GPU removed, `destroy`).
    pub fn lost(&self) -> Option<String> {
        self.lost.lock().ok().and_then(|l| l.clone())
    }

    /// Errors reported outside any error scope since the last call.
    pub fn take_uncaptured(&self) -> Vec<String> {
        self.uncaptured
            .lock()
            .map(|mut v| std::mem::take(&mut *v))
            .unwrap_or_default()
    }

    /// Blocks until the GPU has finished all submitted work.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| GpuError::Other(format!("waiting for the GPU failed: {e}")))
    }
}

/// The device Atelier asks for: timestamps where the adapter has them, and the adapter's own
/// limits (large renders up to 16384 px, the scene's many targets).
pub fn device_descriptor(adapter: &wgpu::Adapter) -> wgpu::DeviceDescriptor<'static> {
    let mut features = wgpu::Features::empty();
    if adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
        features |= wgpu::Features::TIMESTAMP_QUERY;
    }
    wgpu::DeviceDescriptor {
        label: Some("atelier"),
        required_features: features,
        required_limits: adapter.limits(),
        experimental_features: wgpu::ExperimentalFeatures::disabled(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    }
}

pub fn texture_format(f: crate::registry::TargetFormat) -> wgpu::TextureFormat {
    use crate::registry::TargetFormat::*;
    match f {
        Rgba16Float => wgpu::TextureFormat::Rgba16Float,
        Rgba32Float => wgpu::TextureFormat::Rgba32Float,
        R16Float => wgpu::TextureFormat::R16Float,
        R32Float => wgpu::TextureFormat::R32Float,
        Depth32Float => wgpu::TextureFormat::Depth32Float,
    }
}
