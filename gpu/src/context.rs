//! The headless device: adapter choice, features, error capture, readback.

use crate::capabilities::Capabilities;
use crate::error::GpuError;
use std::sync::{Arc, Mutex};

/// An adapter's name and backend, as every command prints it.
fn describe(info: &wgpu::AdapterInfo) -> String {
    format!("{}, {}", info.name, info.backend.to_str())
}

/// Features used when the adapter has them. Without them:
/// - `DEPTH_CLIP_CONTROL`: infinite shadow volumes need a far plane at infinity instead of
///   depth clamping;
/// - `TIMESTAMP_QUERY` with `TIMESTAMP_QUERY_INSIDE_ENCODERS`: per-pass GPU times (timestamps
///   around each pass's commands); without them only CPU wall-clock times are reported;
/// - `DEPTH32FLOAT_STENCIL8`: stencil passes use `Depth24PlusStencil8`;
/// - `FLOAT32_FILTERABLE`: variance shadow maps store their moments in `Rgba16Float`
///   instead of `Rg32Float`.
pub const OPTIONAL_FEATURES: wgpu::Features = wgpu::Features::DEPTH_CLIP_CONTROL
    .union(wgpu::Features::TIMESTAMP_QUERY)
    .union(wgpu::Features::TIMESTAMP_QUERY_INSIDE_PASSES)
    .union(wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS)
    .union(wgpu::Features::DEPTH32FLOAT_STENCIL8)
    .union(wgpu::Features::FLOAT32_FILTERABLE);

/// A headless wgpu device with its queue, the adapter it came from, its capabilities, and
/// error tracking.
#[derive(Debug)]
pub struct GpuContext {
    adapter: wgpu::Adapter,
    device: wgpu::Device,
    queue: wgpu::Queue,
    capabilities: Capabilities,
    uncaptured: Arc<Mutex<Vec<String>>>,
    lost: Arc<Mutex<Option<String>>>,
}

/// Preference order: hardware before software; then Vulkan, then Metal and DX12, then GL
/// (the downlevel backend, with fewer formats); then discrete, integrated, virtual, CPU.
fn rank(info: &wgpu::AdapterInfo) -> (bool, u8, u8) {
    let software = info.device_type == wgpu::DeviceType::Cpu;
    let backend = match info.backend {
        wgpu::Backend::Vulkan => 0,
        wgpu::Backend::Metal | wgpu::Backend::Dx12 => 1,
        wgpu::Backend::Gl => 3,
        _ => 2,
    };
    let device = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    };
    (software, backend, device)
}

impl GpuContext {
    /// Creates a device without a window.
    ///
    /// Backends come from `WGPU_BACKEND` (default: all, without probing any window system).
    /// When `WGPU_ADAPTER_NAME` is set, the first adapter whose name contains it
    /// (case-insensitive) is used; otherwise hardware comes before software, Vulkan before
    /// Metal/DX12 before GL, and discrete before integrated, virtual and CPU adapters. On a
    /// machine with Mesa's GL drivers and lavapipe, that is lavapipe; with GL drivers alone,
    /// llvmpipe through GL. The features in [`OPTIONAL_FEATURES`] that the adapter has are
    /// enabled, and its [`Capabilities`] are read.
    ///
    /// # Errors
    /// [`GpuError::NoAdapter`] (with what to install), [`GpuError::NoMatchingAdapter`],
    /// [`GpuError::RequestDevice`], or [`GpuError::Unsupported`] for an adapter that cannot
    /// render any visibility format.
    pub fn new_headless() -> Result<Self, GpuError> {
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        Self::from_instance(desc)
    }

    /// As [`new_headless`](Self::new_headless), on `backends` only whatever `WGPU_BACKEND`
    /// says (to compare backends in one process).
    ///
    /// # Errors
    /// As [`new_headless`](Self::new_headless).
    pub fn new_headless_on(backends: wgpu::Backends) -> Result<Self, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = backends;
        Self::from_instance(desc)
    }

    fn from_instance(desc: wgpu::InstanceDescriptor) -> Result<Self, GpuError> {
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let mut adapters = pollster::block_on(instance.enumerate_adapters(backends));
        if adapters.is_empty() {
            return Err(GpuError::NoAdapter {
                backends: format!("{backends:?}"),
            });
        }
        adapters.sort_by_key(|a| rank(&a.get_info()));
        let adapter = match std::env::var("WGPU_ADAPTER_NAME") {
            Ok(wanted) if !wanted.is_empty() => {
                let needle = wanted.to_lowercase();
                let found: Vec<String> = adapters.iter().map(|a| describe(&a.get_info())).collect();
                adapters
                    .into_iter()
                    .find(|a| a.get_info().name.to_lowercase().contains(&needle))
                    .ok_or(GpuError::NoMatchingAdapter { wanted, found })?
            }
            _ => adapters.remove(0),
        };
        let features = adapter.features() & OPTIONAL_FEATURES;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("gnomon device"),
            required_features: features,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::RequestDevice(e.to_string()))?;
        let capabilities = Capabilities::new(&adapter, &device)?;
        let uncaptured = Arc::new(Mutex::new(Vec::new()));
        let sink = Arc::clone(&uncaptured);
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut v) = sink.lock() {
                v.push(e.to_string());
            }
        }));
        let lost = Arc::new(Mutex::new(None));
        let lost_sink = Arc::clone(&lost);
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut l) = lost_sink.lock() {
                *l = Some(format!("{reason:?}: {message}"));
            }
        });
        Ok(Self {
            adapter,
            device,
            queue,
            capabilities,
            uncaptured,
            lost,
        })
    }

    /// What the adapter can do; every pass and technique asks it.
    #[must_use]
    pub fn capabilities(&self) -> &Capabilities {
        &self.capabilities
    }

    /// The adapter and backend in one line, for example `llvmpipe (LLVM 15.0.6, 256 bits),
    /// gl`.
    #[must_use]
    pub fn describe(&self) -> String {
        describe(&self.adapter.get_info())
    }

    /// The device.
    #[must_use]
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue.
    #[must_use]
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// What the adapter is (name, backend, device type, driver).
    #[must_use]
    pub fn adapter_info(&self) -> wgpu::AdapterInfo {
        self.adapter.get_info()
    }

    /// The GPU objects the device holds now (after waiting for it to be idle, so that
    /// objects dropped are counted as gone).
    ///
    /// # Errors
    /// A device loss while waiting.
    pub fn objects(&self) -> Result<GpuObjects, GpuError> {
        self.wait_idle()?;
        let c = self.device.get_internal_counters().hal;
        Ok(GpuObjects {
            buffers: c.buffers.read(),
            textures: c.textures.read(),
            texture_views: c.texture_views.read(),
            bind_groups: c.bind_groups.read(),
            bind_group_layouts: c.bind_group_layouts.read(),
            render_pipelines: c.render_pipelines.read(),
            compute_pipelines: c.compute_pipelines.read(),
            samplers: c.samplers.read(),
            shader_modules: c.shader_modules.read(),
            query_sets: c.query_sets.read(),
            pipeline_layouts: c.pipeline_layouts.read(),
            memory_bytes: c.buffer_memory.read() + c.texture_memory.read(),
        })
    }

    /// The features the device was created with.
    #[must_use]
    pub fn features(&self) -> wgpu::Features {
        self.device.features()
    }

    /// Whether the device runs on the CPU (lavapipe, llvmpipe, WARP): timings are then CPU
    /// times and must be labelled so.
    #[must_use]
    pub fn is_software(&self) -> bool {
        self.adapter.get_info().device_type == wgpu::DeviceType::Cpu
    }

    /// Runs `f` inside validation, out-of-memory and internal error scopes, and returns the
    /// first error raised, or a device loss, as an `Err`.
    ///
    /// # Errors
    /// [`GpuError::Validation`], [`GpuError::OutOfMemory`], [`GpuError::Internal`] or
    /// [`GpuError::DeviceLost`].
    pub fn scoped<T>(&self, f: impl FnOnce(&wgpu::Device) -> T) -> Result<T, GpuError> {
        let internal = self.device.push_error_scope(wgpu::ErrorFilter::Internal);
        let memory = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = f(&self.device);
        let errors = [
            pollster::block_on(validation.pop()),
            pollster::block_on(memory.pop()),
            pollster::block_on(internal.pop()),
        ];
        if let Some(e) = errors.into_iter().flatten().next() {
            return Err(e.into());
        }
        self.check_health()?;
        Ok(value)
    }

    /// Reads a single-channel texture (such as a visibility target) back as `f32`, row by
    /// row from the top-left: `R32Float` as it is, `R16Float` widened, `R8Unorm` as
    /// `value / 255`.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for any other format; as
    /// [`read_texture`](Self::read_texture).
    pub fn read_f32_texture(&self, texture: &wgpu::Texture) -> Result<Vec<f32>, GpuError> {
        let format = texture.format();
        let decode: fn(&[u8]) -> f32 = match format {
            wgpu::TextureFormat::R32Float => |b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            wgpu::TextureFormat::R16Float => |b| half::f16::from_le_bytes([b[0], b[1]]).to_f32(),
            wgpu::TextureFormat::R8Unorm => |b| f32::from(b[0]) / 255.0,
            _ => {
                return Err(GpuError::InvalidArgument(format!(
                    "{format:?} is not a single-channel float or unorm format"
                )));
            }
        };
        let texel = format.block_copy_size(None).unwrap_or(4) as usize;
        Ok(self
            .read_texture(texture)?
            .chunks_exact(texel)
            .map(decode)
            .collect())
    }

    /// Reads a whole buffer that has `MAP_READ` usage.
    ///
    /// # Errors
    /// [`GpuError::Map`] when mapping fails.
    pub fn read_buffer(&self, buffer: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
        read_buffer_on(&self.device, buffer)
    }

    /// Blocks until every submitted command has finished (what per-pass CPU wall-clock
    /// timing waits on).
    ///
    /// # Errors
    /// [`GpuError::DeviceLost`] when the wait fails.
    pub fn wait_idle(&self) -> Result<(), GpuError> {
        wait_for_submissions(&self.device).map_err(|e| GpuError::DeviceLost(e.to_string()))
    }

    /// Errors raised outside any scope since the last call, and device loss.
    ///
    /// # Errors
    /// The first uncaptured error as [`GpuError::Validation`], or [`GpuError::DeviceLost`].
    pub fn check_health(&self) -> Result<(), GpuError> {
        if let Some(reason) = self.lost.lock().ok().and_then(|l| l.clone()) {
            return Err(GpuError::DeviceLost(reason));
        }
        let pending: Vec<String> = self
            .uncaptured
            .lock()
            .map(|mut v| std::mem::take(&mut *v))
            .unwrap_or_default();
        match pending.into_iter().next() {
            Some(e) => Err(GpuError::Validation(e)),
            None => Ok(()),
        }
    }

    /// Copies a whole 2-D texture to the CPU, one tightly packed row after another (the row
    /// padding that buffer copies need is removed). Works for every format with a block
    /// size of one texel, colour or `Depth32Float`.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for block-compressed or depth-stencil formats whose
    /// aspect cannot be copied; [`GpuError::Unsupported`] for a depth texture on an adapter
    /// without depth copies (GL); any validation error, and mapping failures.
    pub fn read_texture(&self, texture: &wgpu::Texture) -> Result<Vec<u8>, GpuError> {
        let format = texture.format();
        if format.is_depth_stencil_format() && !self.capabilities.depth_readback {
            return Err(GpuError::Unsupported {
                technique: "depth readback".into(),
                needs: "depth-to-buffer copies (downlevel DEPTH_TEXTURE_AND_BUFFER_COPIES)".into(),
            });
        }
        let aspect = if format.is_depth_stencil_format() {
            wgpu::TextureAspect::DepthOnly
        } else {
            wgpu::TextureAspect::All
        };
        let texel = format
            .block_copy_size(Some(aspect))
            .filter(|_| format.block_dimensions() == (1, 1))
            .ok_or_else(|| GpuError::InvalidArgument(format!("{format:?} cannot be read back")))?;
        let (width, height) = (texture.width(), texture.height());
        let row = width * texel;
        let padded =
            row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = self.scoped(|device| {
            let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("gnomon readback"),
                size: u64::from(padded) * u64::from(height),
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("gnomon readback copy"),
            });
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &buffer,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(padded),
                        rows_per_image: Some(height),
                    },
                },
                wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
            );
            self.queue.submit([encoder.finish()]);
            buffer
        })?;
        let bytes = self.read_buffer(&buffer)?;
        let mut out = Vec::with_capacity((row * height) as usize);
        for y in 0..height as usize {
            let start = y * padded as usize;
            out.extend_from_slice(&bytes[start..start + row as usize]);
        }
        self.check_health()?;
        Ok(out)
    }
}

/// The longest gnomon waits for the GPU's submitted work before it calls the device lost.
pub const MAX_GPU_WAIT: std::time::Duration = std::time::Duration::from_secs(600);

/// Blocks until every submission on `device` has finished. wgpu's GL backend bounds one
/// wait to `i32::MAX` nanoseconds (`glClientWaitSync` through glow), about 2.1 s, even when
/// asked to wait indefinitely; a software rasteriser can take longer than that for one
/// submission (a backprojection frame on llvmpipe), so a timed-out wait is retried until
/// [`MAX_GPU_WAIT`] has passed.
///
/// # Errors
/// The poll's error, or its timeout after [`MAX_GPU_WAIT`].
/// Maps a `MAP_READ` buffer of `device` and copies it out, after the work submitted so far.
pub(crate) fn read_buffer_on(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
) -> Result<Vec<u8>, GpuError> {
    let (tx, rx) = std::sync::mpsc::channel();
    buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    wait_for_submissions(device).map_err(|e| GpuError::Map(e.to_string()))?;
    rx.recv()
        .map_err(|e| GpuError::Map(e.to_string()))?
        .map_err(|e| GpuError::Map(e.to_string()))?;
    let bytes = buffer
        .get_mapped_range(..)
        .map_err(|e| GpuError::Map(e.to_string()))?
        .to_vec();
    buffer.unmap();
    Ok(bytes)
}

pub(crate) fn wait_for_submissions(device: &wgpu::Device) -> Result<(), wgpu::PollError> {
    let started = std::time::Instant::now();
    loop {
        match device.poll(wgpu::PollType::wait_indefinitely()) {
            Err(wgpu::PollError::Timeout) if started.elapsed() < MAX_GPU_WAIT => {}
            other => return other.map(|_| ()),
        }
    }
}

/// The GPU objects a device holds, by kind (wgpu's `counters`): a technique that moves
/// must hold as many after its hundredth frame as after its first.
///
/// What wgpu-hal 30 counts differs by backend: its Vulkan device counts a texture when it
/// is destroyed but not when it is made (so the count only falls, and reads below 0 once
/// a technique is dropped), and only Vulkan counts memory. The counts still change where an
/// object is made or destroyed after the first frame, views with every texture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GpuObjects {
    /// Buffers.
    pub buffers: isize,
    /// Textures.
    pub textures: isize,
    /// Texture views.
    pub texture_views: isize,
    /// Bind groups.
    pub bind_groups: isize,
    /// Bind group layouts.
    pub bind_group_layouts: isize,
    /// Render pipelines.
    pub render_pipelines: isize,
    /// Compute pipelines.
    pub compute_pipelines: isize,
    /// Samplers.
    pub samplers: isize,
    /// Shader modules.
    pub shader_modules: isize,
    /// Query sets (GPU timers).
    pub query_sets: isize,
    /// Pipeline layouts.
    pub pipeline_layouts: isize,
    /// Bytes of buffer and texture memory (Vulkan; 0 on GL, which does not count them).
    pub memory_bytes: isize,
}

impl GpuObjects {
    /// Every object, of every kind (not the memory).
    #[must_use]
    pub fn total(&self) -> isize {
        self.buffers
            + self.textures
            + self.texture_views
            + self.bind_groups
            + self.bind_group_layouts
            + self.render_pipelines
            + self.compute_pipelines
            + self.samplers
            + self.shader_modules
            + self.query_sets
            + self.pipeline_layouts
    }
}

impl std::fmt::Display for GpuObjects {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} buffers, {} textures, {} views, {} bind groups, {} bind group and {} pipeline \
             layouts, {} render and {} compute pipelines, {} samplers, {} shaders, {} query \
             sets; {:.2} MiB of memory",
            self.buffers,
            self.textures,
            self.texture_views,
            self.bind_groups,
            self.bind_group_layouts,
            self.pipeline_layouts,
            self.render_pipelines,
            self.compute_pipelines,
            self.samplers,
            self.shader_modules,
            self.query_sets,
            self.memory_bytes as f64 / 1048576.0
        )
    }
}
