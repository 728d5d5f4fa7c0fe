//! Error types.

/// What can go wrong creating a [`Renderer`](crate::Renderer), drawing with it, or reading a
/// texture back.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// The sample count is not 1, 2, 4, 8 or 16.
    #[error("sample count {0} is invalid: use 1 or the value of render::pick_sample_count")]
    InvalidSampleCount(u32),
    /// The target format is a depth, stencil or compressed format.
    #[error("cannot render colour into {0:?}: pass a colour format (preferably an *Srgb one)")]
    UnsupportedTargetFormat(wgpu::TextureFormat),
    /// [`Renderer::render`](crate::Renderer::render) before any
    /// [`Renderer::prepare`](crate::Renderer::prepare).
    #[error("Renderer::render was called before Renderer::prepare")]
    NotPrepared,
    /// The target view's texture does not have the size given to `prepare`.
    #[error("the target is {target:?} pixels but prepare() was given {prepared:?}")]
    TargetSizeMismatch {
        /// `(width, height)` given to `prepare`.
        prepared: (u32, u32),
        /// `(width, height)` of the target's texture.
        target: (u32, u32),
    },
    /// Readback supports 8-bit RGBA and BGRA formats only.
    #[error("cannot read back {0:?} textures: only Rgba8/Bgra8 (Unorm or UnormSrgb)")]
    UnreadableFormat(wgpu::TextureFormat),
    /// The texture to read back lacks `TextureUsages::COPY_SRC`.
    #[error("the texture to read back was created without TextureUsages::COPY_SRC")]
    MissingCopySrc,
    /// Mapping the staging buffer failed (the device was lost, or the buffer destroyed).
    #[error("mapping the readback buffer failed: {0}")]
    Map(#[from] wgpu::BufferAsyncError),
    /// Reading the mapped buffer failed.
    #[error("reading the mapped readback buffer failed: {0}")]
    MapRange(#[from] wgpu::MapRangeError),
    /// Waiting for the GPU failed.
    #[error("waiting for the GPU failed: {0}")]
    Poll(#[from] wgpu::PollError),
    /// The buffer-mapping callback never ran (after a blocking wait natively, or after about
    /// ten seconds of polling on the web).
    #[error("the readback buffer was not mapped in time")]
    MapTimedOut,
}

/// What can go wrong setting up a [`Headless`](crate::headless::Headless) GPU context.
#[cfg(not(target_arch = "wasm32"))]
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HeadlessError {
    /// No adapter: no GPU driver, and no software one (install Mesa's lavapipe,
    /// `apt-get install mesa-vulkan-drivers libvulkan1`, or use llvmpipe GL).
    #[error(
        "no graphics adapter found ({0}); without a GPU install Mesa's lavapipe (mesa-vulkan-drivers)"
    )]
    NoAdapter(#[from] wgpu::RequestAdapterError),
    /// The adapter refused to create a device.
    #[error("creating the device failed: {0}")]
    RequestDevice(#[from] wgpu::RequestDeviceError),
    /// Rendering or readback failed.
    #[error(transparent)]
    Render(#[from] RenderError),
}
