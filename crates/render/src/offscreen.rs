//! Rendering into a texture of our own and reading its pixels back, on every target.
//!
//! [`render_offscreen`] draws a [`Scene`] into a fresh [`OffscreenTarget`] and records a copy
//! into a staging buffer; the returned [`PendingReadback`] then yields an [`Image`]:
//! - natively with [`PendingReadback::wait`], which blocks in `Device::poll`;
//! - anywhere with the `async` [`PendingReadback::read`]. On the web a blocking poll is not
//!   possible (WebGL answers `Timeout`, WebGPU maps from the browser's event loop), so it polls
//!   once, yields to the browser with a `setTimeout` promise, and repeats until the map
//!   callback has fired. Natively it blocks like `wait`.

use std::sync::{Arc, Mutex};

use crate::error::RenderError;
use crate::renderer::Renderer;
use crate::scene::Scene;

/// The format [`OffscreenTarget`]s use by default: 8-bit RGBA, sRGB-encoded (the hardware
/// encodes), so read-back bytes compare directly with the scene's sRGB colours.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// An RGBA8 image, rows top to bottom, 4 bytes per pixel, sRGB-encoded when read from an sRGB
/// texture.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 4` bytes, `[r, g, b, a]` per pixel.
    pub rgba: Vec<u8>,
}

impl Image {
    /// The pixel at column `x`, row `y` (from the top), or `None` outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = 4 * (y as usize * self.width as usize + x as usize);
        let p = self.rgba.get(i..i + 4)?;
        Some([p[0], p[1], p[2], p[3]])
    }
}

/// A colour texture to render into and read back (`RENDER_ATTACHMENT | COPY_SRC`).
#[derive(Debug)]
pub struct OffscreenTarget {
    /// The texture.
    pub texture: wgpu::Texture,
    /// A view of the whole texture, in its own format.
    pub view: wgpu::TextureView,
}

impl OffscreenTarget {
    /// A `width × height` texture of `format` (zero sizes become 1).
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        width: u32,
        height: u32,
    ) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("render::offscreen"),
            size: wgpu::Extent3d {
                width: width.max(1),
                height: height.max(1),
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Self { texture, view }
    }
}

/// Renders `scene` at `width × height` into a new texture of the renderer's target format,
/// records the copy to a staging buffer and submits; read the pixels with
/// [`PendingReadback::wait`] (native) or [`PendingReadback::read`].
///
/// # Errors
/// [`RenderError::UnreadableFormat`] unless the renderer's format is 8-bit RGBA or BGRA.
pub fn render_offscreen(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    renderer: &mut Renderer,
    scene: &Scene,
    width: u32,
    height: u32,
) -> Result<PendingReadback, RenderError> {
    let format = renderer.target_format();
    bgra(format)?; // fail before doing any work
    let target = OffscreenTarget::new(device, format, width, height);
    let size = (target.texture.width(), target.texture.height());
    renderer.prepare(device, queue, scene, size);
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("render::offscreen"),
    });
    renderer.render(&mut encoder, &target.view)?;
    let pending = PendingReadback::record(device, &mut encoder, &target.texture)?;
    queue.submit([encoder.finish()]);
    Ok(pending)
}

/// Whether `format` is a readable BGRA (`true`) or RGBA (`false`) 8-bit format.
fn bgra(format: wgpu::TextureFormat) -> Result<bool, RenderError> {
    use wgpu::TextureFormat as F;
    match format {
        F::Rgba8Unorm | F::Rgba8UnormSrgb => Ok(false),
        F::Bgra8Unorm | F::Bgra8UnormSrgb => Ok(true),
        other => Err(RenderError::UnreadableFormat(other)),
    }
}

/// The result slot a buffer-map callback fills.
type MapSlot = Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>>;

/// A texture copy recorded into a staging buffer, waiting to be mapped.
///
/// Submit the encoder given to [`record`](Self::record) before reading.
#[derive(Debug)]
pub struct PendingReadback {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    padded_bytes_per_row: u32,
    bgra: bool,
}

impl PendingReadback {
    /// Records a copy of mip 0 of `texture` (8-bit RGBA/BGRA, with `COPY_SRC`) into a new
    /// staging buffer, rows padded to [`wgpu::COPY_BYTES_PER_ROW_ALIGNMENT`] (256 bytes).
    ///
    /// # Errors
    /// [`RenderError::UnreadableFormat`], [`RenderError::MissingCopySrc`].
    pub fn record(
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
    ) -> Result<Self, RenderError> {
        let bgra = bgra(texture.format())?;
        if !texture.usage().contains(wgpu::TextureUsages::COPY_SRC) {
            return Err(RenderError::MissingCopySrc);
        }
        let (width, height) = (texture.width(), texture.height());
        let padded_bytes_per_row = (4 * width).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("render::readback"),
            size: u64::from(padded_bytes_per_row) * u64::from(height),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_bytes_per_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        Ok(Self {
            buffer,
            width,
            height,
            padded_bytes_per_row,
            bgra,
        })
    }

    /// Blocks until the copy has finished and returns the pixels (native only).
    ///
    /// # Errors
    /// [`RenderError::Poll`], [`RenderError::Map`], [`RenderError::MapRange`],
    /// [`RenderError::MapTimedOut`].
    #[cfg(not(target_arch = "wasm32"))]
    pub fn wait(self, device: &wgpu::Device) -> Result<Image, RenderError> {
        let slot = self.start_map();
        device.poll(wgpu::PollType::wait_indefinitely())?;
        match take(&slot) {
            Some(result) => result?,
            None => return Err(RenderError::MapTimedOut),
        }
        self.finish()
    }

    /// Waits for the copy without blocking the browser and returns the pixels; natively this
    /// blocks in `Device::poll` like [`wait`](Self::wait).
    ///
    /// # Errors
    /// [`RenderError::Poll`], [`RenderError::Map`], [`RenderError::MapRange`],
    /// [`RenderError::MapTimedOut`] (on the web after about ten seconds).
    pub async fn read(self, device: &wgpu::Device) -> Result<Image, RenderError> {
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.wait(device)
        }
        #[cfg(target_arch = "wasm32")]
        {
            /// Pause between polls; browsers clamp short timeouts to about 4 ms anyway.
            const PAUSE_MS: i32 = 4;
            /// About ten seconds of polling.
            const MAX_POLLS: u32 = 2500;
            let slot = self.start_map();
            for _ in 0..MAX_POLLS {
                // WebGL: maps complete inside poll. WebGPU: poll is a no-op, the browser
                // completes the map while we yield.
                device.poll(wgpu::PollType::Poll)?;
                if let Some(result) = take(&slot) {
                    result?;
                    return self.finish();
                }
                crate::web::sleep_ms(PAUSE_MS).await;
            }
            Err(RenderError::MapTimedOut)
        }
    }

    fn start_map(&self) -> MapSlot {
        let slot: MapSlot = Arc::new(Mutex::new(None));
        let filled = Arc::clone(&slot);
        self.buffer
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |result| {
                if let Ok(mut guard) = filled.lock() {
                    *guard = Some(result);
                }
            });
        slot
    }

    /// Copies the mapped rows into a tight RGBA image and unmaps.
    fn finish(self) -> Result<Image, RenderError> {
        let row = 4 * self.width as usize;
        let mut rgba = Vec::with_capacity(row * self.height as usize);
        {
            let mapped = self.buffer.slice(..).get_mapped_range()?;
            for padded in mapped.chunks(self.padded_bytes_per_row as usize) {
                rgba.extend_from_slice(&padded[..row]);
            }
        }
        self.buffer.unmap();
        if self.bgra {
            for pixel in rgba.chunks_exact_mut(4) {
                pixel.swap(0, 2);
            }
        }
        Ok(Image {
            width: self.width,
            height: self.height,
            rgba,
        })
    }
}

fn take(slot: &MapSlot) -> Option<Result<(), wgpu::BufferAsyncError>> {
    slot.lock().ok().and_then(|mut guard| guard.take())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_pixel_bounds() {
        let image = Image {
            width: 2,
            height: 1,
            rgba: vec![1, 2, 3, 4, 5, 6, 7, 8],
        };
        assert_eq!(image.pixel(1, 0), Some([5, 6, 7, 8]));
        assert_eq!(image.pixel(2, 0), None);
        assert_eq!(image.pixel(0, 1), None);
    }

    #[test]
    fn readable_formats() {
        assert_eq!(bgra(OFFSCREEN_FORMAT).ok(), Some(false));
        assert_eq!(bgra(wgpu::TextureFormat::Bgra8UnormSrgb).ok(), Some(true));
        assert!(bgra(wgpu::TextureFormat::Rgba16Float).is_err());
    }
}
