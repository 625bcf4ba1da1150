//! The GPU builder's error type.

use thiserror::Error;

/// Everything that can go wrong when building a table on the GPU.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// No GPU adapter could be opened (no driver, no device, or the backends
    /// selected by `WGPU_BACKEND` have none).
    #[error("no GPU adapter found ({reason})")]
    NoAdapter {
        /// What wgpu said.
        reason: String,
    },
    /// The adapter exists but cannot run the kernels (too few storage
    /// buffers per stage, too small workgroups).
    #[error("GPU adapter {adapter} lacks compute limits: {needs}")]
    Unsupported {
        /// The adapter, described.
        adapter: String,
        /// What the kernels need.
        needs: String,
    },
    /// A wgpu call failed (device creation, validation, dispatch, read-back)
    /// or panicked.
    #[error("gpu: {what}: {message}")]
    Device {
        /// The step that failed.
        what: String,
        /// wgpu's message.
        message: String,
    },
    /// The grid, range or exact re-solve failed in the library.
    #[error(transparent)]
    Library(#[from] omnisynth::Error),
}

/// Result alias of the GPU crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
