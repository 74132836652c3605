//! The runtime: headless wgpu context, texture pool, pipeline cache, the executor of a
//! [`crate::compile::Plan`], readback and per-pass timing.

mod cache;
mod context;
mod executor;
mod pipelines;
mod pool;
mod prepare;
mod readback;
mod record;

pub use context::{
    Context, GpuError, choose_adapter, choose_adapter_of, device_descriptor, texture_format,
};
pub use executor::{
    Executor, FrameInputs, FrameStats, PassTiming, ScenePass, ScenePassShape, SceneTarget, Timing,
};
pub(crate) use pipelines::scoped;
pub use readback::TargetImage;
pub(crate) use readback::{map_for_reading, read_texture};
