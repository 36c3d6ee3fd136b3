//! Why GPU work failed: the one error type of the crate.

use std::fmt;

/// What to install for a software adapter, for the messages that find none.
pub const INSTALL_HINT: &str = "for a software adapter install Mesa's Vulkan driver \
    (Debian: apt-get install mesa-vulkan-drivers) or its GL drivers (Debian: apt-get install \
    libegl-mesa0 libgl1-mesa-dri), or pick a backend with WGPU_BACKEND=vulkan|gl";

/// Why GPU work failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GpuError {
    /// No adapter at all on the enabled backends.
    NoAdapter {
        /// The backends that were searched.
        backends: String,
    },
    /// `WGPU_ADAPTER_NAME` matched none of the adapters found.
    NoMatchingAdapter {
        /// The requested name.
        wanted: String,
        /// The adapters that exist.
        found: Vec<String>,
    },
    /// The adapter refused to create a device.
    RequestDevice(String),
    /// A validation error was raised.
    Validation(String),
    /// The GPU ran out of memory.
    OutOfMemory(String),
    /// An internal wgpu error.
    Internal(String),
    /// The device was lost.
    DeviceLost(String),
    /// Mapping a buffer for readback failed.
    Map(String),
    /// Invalid arguments to a helper of this crate.
    InvalidArgument(String),
    /// The adapter lacks a capability that a technique needs (see [`crate::Capabilities`]).
    Unsupported {
        /// What cannot run.
        technique: String,
        /// The capability it needs, as the adapter reports it.
        needs: String,
    },
}

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoAdapter { backends } => write!(
                f,
                "no GPU adapter found on backends {backends}; {INSTALL_HINT}"
            ),
            Self::NoMatchingAdapter { wanted, found } => write!(
                f,
                "WGPU_ADAPTER_NAME={wanted:?} matches none of the adapters: {}",
                found.join(", ")
            ),
            Self::RequestDevice(e) => write!(f, "device request failed: {e}"),
            Self::Validation(e) => write!(f, "wgpu validation error: {e}"),
            Self::OutOfMemory(e) => write!(f, "GPU out of memory: {e}"),
            Self::Internal(e) => write!(f, "internal wgpu error: {e}"),
            Self::DeviceLost(e) => write!(f, "GPU device lost: {e}"),
            Self::Map(e) => write!(f, "buffer mapping failed: {e}"),
            Self::InvalidArgument(e) => write!(f, "invalid argument: {e}"),
            Self::Unsupported { technique, needs } => write!(
                f,
                "{technique} is not supported on this adapter: it needs {needs}"
            ),
        }
    }
}

impl std::error::Error for GpuError {}

impl From<wgpu::Error> for GpuError {
    fn from(e: wgpu::Error) -> Self {
        match e {
            wgpu::Error::OutOfMemory { .. } => Self::OutOfMemory(e.to_string()),
            wgpu::Error::Validation { .. } => Self::Validation(e.to_string()),
            wgpu::Error::Internal { .. } => Self::Internal(e.to_string()),
        }
    }
}
