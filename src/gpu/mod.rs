//! The Vulkan layer: instance, device, buffers, compute kernels, descriptor sets,
//! submissions, timestamp queries and presenting to a window, on raw ash; and, for the
//! driver-rt benchmark peer only, the driver's ray tracing (`ray_tracing.rs`). Nothing here
//! knows light transport; `render` describes its dispatches through these types and never touches ash.

mod commands;
mod context;
mod present;
mod ray_tracing;
mod resources;
mod stats;

pub use commands::{Recorder, Timings};
pub use context::{Context, DeviceInfo, GpuOptions};
pub use present::{PresentOutcome, Presenter, WindowHandles};
pub use ray_tracing::{
    RayTracingBindGroup, RayTracingKernel, RayTracingLimits, RayTracingShaders, RayTracingSupport,
    TriangleAccel,
};
pub use resources::{texel_buffer, uniform_block, BindGroup, Buffer, Kernel, Readback};
pub use stats::KernelExecutable;

use ash::vk;

/// Errors of the GPU layer.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "cannot load the Vulkan loader ({0}); install it and a driver, e.g. on Debian: \
         apt-get install libvulkan1 mesa-vulkan-drivers (lavapipe, a CPU Vulkan device)"
    )]
    Loader(String),
    #[error(
        "no Vulkan device found; on a machine without a GPU install lavapipe \
         (Debian: apt-get install mesa-vulkan-drivers)"
    )]
    NoDevice,
    #[error("no Vulkan device matches '{requested}'; available: {available}")]
    DeviceNotFound {
        requested: String,
        available: String,
    },
    #[error("Vulkan device '{device}' lacks {feature}, which pathregen needs")]
    MissingFeature { device: String, feature: String },
    #[error("{call} failed: {result}")]
    Vulkan {
        call: &'static str,
        result: vk::Result,
    },
    #[error("the GPU device was lost (VK_ERROR_DEVICE_LOST); the GPU had reached {last_dispatch}")]
    DeviceLost {
        /// The dispatch the GPU had started, from the crash marker (with its place in
        /// the submission), else the last one recorded.
        last_dispatch: String,
    },
    #[error(
        "the GPU did not finish a submission within {seconds} s (the watchdog); it had \
         reached {reached}"
    )]
    Timeout { seconds: f64, reached: String },
    #[error(
        "a submission recorded more than {max} timed scopes ({scopes} at least); its timings \
         would be partial, so it was not run"
    )]
    TimestampsExhausted { scopes: usize, max: u32 },
    #[error("out of GPU memory allocating '{name}' ({bytes} bytes)")]
    OutOfMemory { name: String, bytes: u64 },
    #[error("kernel '{kernel}' was bound without buffers for bindings {missing:?}")]
    UnboundBindings { kernel: String, missing: Vec<u32> },
    #[error(
        "buffer '{buffer}' holds {texels} texels, more than this device's \
         maxTexelBufferElements ({max}); open the device with texel reads off \
         (PATHREGEN_TEXEL_READS=0)"
    )]
    TooManyTexels {
        buffer: String,
        texels: u64,
        max: u64,
    },
    #[error("cannot reach the window: {0}")]
    Window(String),
    #[error("a {width}x{height} frame needs {width}*{height}*4 RGBA bytes, got {got}")]
    FrameSize { width: u32, height: u32, got: u64 },
    #[error("invalid SPIR-V for kernel '{0}'")]
    InvalidSpirv(String),
}

pub type GpuResult<T> = Result<T, GpuError>;

/// Maps a `vk::Result` error to `GpuError::Vulkan` naming the call.
pub(crate) trait VkCall<T> {
    fn call(self, call: &'static str) -> GpuResult<T>;
}

impl<T> VkCall<T> for Result<T, vk::Result> {
    fn call(self, call: &'static str) -> GpuResult<T> {
        self.map_err(|result| GpuError::Vulkan { call, result })
    }
}
