//! Everything that touches wgpu: adapter, device, pipelines, buffers,
//! dispatch and read-back.
//!
//! One [`GpuBuilder`] holds a device with the five pipelines of its
//! precision path's kernel source ([`crate::shader::source`]: `goal_node`,
//! `tangent_node`, `refine_node`, `words_node`, `sweep_node`) and one bind
//! group over fixed buffers sized for the largest tile. The path is f64
//! when the adapter has `SHADER_F64` (and the caller did not ask for f32),
//! else f32. A node range is split by [`tile_plan`]; each tile is one
//! submit (uniform update, the kernels, a copy into a staging buffer)
//! followed by a blocking map of the staging buffer. wgpu errors never
//! panic: they are collected by an uncaptured-error handler and turned into
//! [`Error::Device`], and any panic inside wgpu is caught at the API
//! boundary (`crate::guarded`).

use crate::error::{Error, Result};
use crate::kernels::host::{finish, sweep_windows};
use crate::kernels::tile::{tile_plan, TileLimits, WORKGROUP_SIZE};
use crate::{kernels, kernels64, shader, Precision};
use omnisynth::internal::table::build::SweepStats;
use omnisynth::internal::table::grid::GridSpec;
use omnisynth::internal::table::record::NodeRecord;
use std::borrow::Cow;
use std::ops::Range;
use std::sync::{mpsc, Arc, Mutex};
use wgpu::util::DeviceExt;

/// Which kernels a run dispatches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernels {
    /// `goal_node` only: the node goals (plumbing probe).
    Goals,
    /// `tangent_node`: the spin/tangent record before the generic search.
    Tangent,
    /// `tangent_node` and `refine_node`: the record before the words.
    Refine,
    /// `tangent_node`, `refine_node` and `words_node`: the table records.
    Full,
}

/// A private, empty `XDG_RUNTIME_DIR` while wgpu initialises, where the
/// environment has none.
///
/// Vulkan layers (Mesa's device-select) connect to a Wayland display while
/// the instance is created and the adapters are enumerated; without a valid
/// `XDG_RUNTIME_DIR` (unset, empty or relative) libwayland prints
/// `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` on
/// stderr, once per instance, which reads as the CLI's own error line and
/// breaks `build --quiet`. With a private directory (mode 0700, empty) the
/// connection fails quietly, as it does on any machine without a display.
/// The variable's previous value (or its absence) is restored and the
/// directory removed when the guard drops, so nothing of it outlives the
/// initialisation. Process-wide: the guards
/// of concurrent initialisations are serialised by one lock (the
/// environment is shared by every thread; C code reading it during that
/// moment sees the private directory).
struct RuntimeDir {
    /// The directory made for this initialisation, if the environment had
    /// no valid one, and the variable's value before.
    made: Option<(std::path::PathBuf, Option<std::ffi::OsString>)>,
    _serial: std::sync::MutexGuard<'static, ()>,
}

/// The environment variable libwayland reads.
const RUNTIME_DIR_VAR: &str = "XDG_RUNTIME_DIR";

impl RuntimeDir {
    /// Set a private `XDG_RUNTIME_DIR` unless the environment has a valid one.
    fn enter() -> RuntimeDir {
        static SERIAL: Mutex<()> = Mutex::new(());
        let serial = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
        let before = std::env::var_os(RUNTIME_DIR_VAR);
        let valid = before.as_ref().is_some_and(|v| std::path::Path::new(v).is_absolute());
        let made = if valid { None } else { Self::make_private() };
        if let Some(d) = &made {
            std::env::set_var(RUNTIME_DIR_VAR, d);
        }
        RuntimeDir { made: made.map(|d| (d, before)), _serial: serial }
    }

    /// A new empty directory only this user can enter (`None` if none can be made).
    #[cfg(unix)]
    fn make_private() -> Option<std::path::PathBuf> {
        use std::os::unix::fs::DirBuilderExt;
        static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let base = std::env::temp_dir();
        (0..16).find_map(|_| {
            let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let d = base.join(format!("omnisynth-runtime-{}-{n}", std::process::id()));
            std::fs::DirBuilder::new().mode(0o700).create(&d).ok().map(|_| d)
        })
    }

    /// No Wayland off Unix: nothing to stand in for.
    #[cfg(not(unix))]
    fn make_private() -> Option<std::path::PathBuf> {
        None
    }
}

impl Drop for RuntimeDir {
    fn drop(&mut self) {
        if let Some((d, before)) = self.made.take() {
            match before {
                Some(v) => std::env::set_var(RUNTIME_DIR_VAR, v),
                None => std::env::remove_var(RUNTIME_DIR_VAR),
            }
            let _ = std::fs::remove_dir_all(d);
        }
    }
}

/// The instance's backends: `WGPU_BACKEND` if set, else the primary ones
/// (Vulkan, Metal, DX12). Callers hold a [`RuntimeDir`] while it and its
/// adapters are created.
fn instance() -> wgpu::Instance {
    let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY);
    wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    })
}

fn request_adapter(inst: &wgpu::Instance) -> std::result::Result<wgpu::Adapter, String> {
    let opts = wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: None,
        ..Default::default()
    };
    pollster::block_on(inst.request_adapter(&opts)).map_err(|e| e.to_string())
}

/// A human-readable adapter description: name, backend, device type.
fn describe(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
}

/// The adapter the builder would use, described, and whether it has f64
/// kernels; or why there is none.
pub fn probe_adapter() -> std::result::Result<(String, bool), String> {
    let _runtime = RuntimeDir::enter();
    let inst = instance();
    let a = request_adapter(&inst)?;
    Ok((describe(&a.get_info()), a.features().contains(wgpu::Features::SHADER_F64)))
}

/// A device with the table kernels of one precision path ready to dispatch.
pub struct GpuBuilder {
    device: wgpu::Device,
    queue: wgpu::Queue,
    name: String,
    precision: Precision,
    limits: TileLimits,
    goal: wgpu::ComputePipeline,
    tangent: wgpu::ComputePipeline,
    refine: wgpu::ComputePipeline,
    words: wgpu::ComputePipeline,
    sweep: wgpu::ComputePipeline,
    sweep_layout: wgpu::BindGroupLayout,
    bind: wgpu::BindGroup,
    params: wgpu::Buffer,
    arcs: wgpu::Buffer,
    records: wgpu::Buffer,
    alts: wgpu::Buffer,
    tan_out: wgpu::Buffer,
    staging: wgpu::Buffer,
    errors: Arc<Mutex<Vec<String>>>,
}

fn gpu_err(what: &str, e: impl std::fmt::Display) -> Error {
    Error::Device { what: what.to_string(), message: e.to_string() }
}

/// The storage-buffer count the first-pass pipelines bind per stage.
const STORAGE_BUFFERS: u32 = 7;

/// The limits to request: the defaults with [`STORAGE_BUFFERS`] storage
/// buffers per stage and the adapter's largest buffers and dispatch grids,
/// or why the adapter cannot run the kernels.
fn required_limits(al: &wgpu::Limits, name: &str) -> Result<wgpu::Limits> {
    if al.max_storage_buffers_per_shader_stage < STORAGE_BUFFERS
        || al.max_compute_workgroup_size_x < WORKGROUP_SIZE
        || al.max_compute_invocations_per_workgroup < WORKGROUP_SIZE
    {
        return Err(Error::Unsupported {
            adapter: name.to_string(),
            needs: format!(
                "{STORAGE_BUFFERS} storage buffers per stage, workgroups of {WORKGROUP_SIZE}"
            ),
        });
    }
    let required = wgpu::Limits {
        max_storage_buffers_per_shader_stage: STORAGE_BUFFERS,
        // Take the adapter's larger buffers and dispatch grids where it has them.
        max_buffer_size: al.max_buffer_size,
        max_storage_buffer_binding_size: al.max_storage_buffer_binding_size,
        max_compute_workgroups_per_dimension: al.max_compute_workgroups_per_dimension,
        ..wgpu::Limits::default()
    };
    // Anything else the adapter cannot meet falls back to its own value.
    Ok(required.or_worse_values_from(al))
}

/// Create the device (with `SHADER_F64` on the f64 path), with wgpu's
/// uncaptured errors collected into `errors`.
fn open_device(
    adapter: &wgpu::Adapter,
    name: &str,
    required: wgpu::Limits,
    precision: Precision,
    errors: &Arc<Mutex<Vec<String>>>,
) -> Result<(wgpu::Device, wgpu::Queue)> {
    let features = match precision {
        Precision::F32 => wgpu::Features::empty(),
        Precision::F64 => wgpu::Features::SHADER_F64,
    };
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("omnisynth table builder"),
        required_features: features,
        required_limits: required,
        ..Default::default()
    }))
    .map_err(|e| gpu_err(&format!("requesting a device on {name}"), e))?;
    let errors = errors.clone();
    device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
        if let Ok(mut v) = errors.lock() {
            v.push(e.to_string());
        }
    }));
    Ok((device, queue))
}

/// The per-node bytes of the largest first-pass buffer (the tangent seeds)
/// on `precision`.
fn bytes_per_node(precision: Precision) -> u64 {
    match precision {
        Precision::F32 => kernels::tile::BYTES_PER_NODE,
        Precision::F64 => kernels64::tile::BYTES_PER_NODE,
    }
}

/// The tile limits of a device, `max_nodes_per_dispatch` capping a tile.
fn device_tile_limits(
    device: &wgpu::Device,
    precision: Precision,
    max_nodes_per_dispatch: Option<u32>,
) -> TileLimits {
    let dl = device.limits();
    let mut limits = TileLimits {
        max_buffer_size: dl.max_buffer_size,
        max_storage_binding: dl.max_storage_buffer_binding_size,
        max_workgroups_per_dim: dl.max_compute_workgroups_per_dimension,
        workgroup_size: WORKGROUP_SIZE,
        bytes_per_node: bytes_per_node(precision),
        ..TileLimits::default()
    };
    if let Some(n) = max_nodes_per_dispatch {
        limits.max_nodes_per_dispatch = n.max(1);
    }
    limits
}

/// A compute-stage buffer binding of a bind group layout.
fn layout_entry(binding: u32, ty: wgpu::BufferBindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    }
}

/// A read-only (`false`) or read-write storage binding type.
fn storage(writable: bool) -> wgpu::BufferBindingType {
    wgpu::BufferBindingType::Storage { read_only: !writable }
}

/// A bind group layout over `entries` and a pipeline layout of it alone.
fn layouts(
    device: &wgpu::Device,
    label: &str,
    entries: &[wgpu::BindGroupLayoutEntry],
) -> (wgpu::BindGroupLayout, wgpu::PipelineLayout) {
    let bgl = device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries });
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(&bgl)],
        immediate_size: 0,
    });
    (bgl, pl)
}

/// The compute pipeline of entry point `ep` of `module` under `layout`.
fn pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    ep: &str,
) -> wgpu::ComputePipeline {
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(ep),
        layout: Some(layout),
        module,
        entry_point: Some(ep),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// A buffer of `size` bytes with `usage`.
fn buffer(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(16),
        usage,
        mapped_at_creation: false,
    })
}

/// The uniform grid parameters of a dispatch on `precision`, as bytes:
/// the nodes `range` of `spec`, rows of `row_stride`, `n_active` sweep
/// invocations.
fn params_bytes(
    precision: Precision,
    spec: &GridSpec,
    range: Range<u64>,
    row_stride: u32,
    n_active: u32,
) -> Vec<u8> {
    match precision {
        Precision::F32 => {
            let mut p = kernels::layout::GridParams::for_range(spec, range, row_stride);
            p.n_active = n_active;
            bytemuck::bytes_of(&p).to_vec()
        }
        Precision::F64 => {
            let mut p = kernels64::layout::GridParams::for_range(spec, range, row_stride);
            p.n_active = n_active;
            bytemuck::bytes_of(&p).to_vec()
        }
    }
}

/// The arc table of `precision`, as bytes.
fn arc_bytes(precision: Precision) -> &'static [u8] {
    match precision {
        Precision::F32 => bytemuck::bytes_of(kernels::layout::ArcTable::global()),
        Precision::F64 => bytemuck::bytes_of(kernels64::layout::ArcTable::global()),
    }
}

/// Bytes of one kernel record (`Rec`) and one tangent seed on `precision`.
fn record_sizes(precision: Precision) -> (u64, u64) {
    use std::mem::size_of;
    match precision {
        Precision::F32 => {
            (size_of::<kernels::layout::Rec>() as u64, size_of::<kernels::layout::TanSeed>() as u64)
        }
        Precision::F64 => (
            size_of::<kernels64::layout::Rec>() as u64,
            size_of::<kernels64::layout::TanSeed>() as u64,
        ),
    }
}

/// Kernel records (`Rec`, as read back) as table records.
fn recs_as_records(precision: Precision, bytes: &[u8]) -> Vec<NodeRecord> {
    match precision {
        Precision::F32 => bytemuck::pod_collect_to_vec::<u8, kernels::layout::Rec>(bytes)
            .into_iter()
            .map(kernels::words::finish_rec)
            .collect(),
        Precision::F64 => bytemuck::pod_collect_to_vec::<u8, kernels64::layout::Rec>(bytes)
            .into_iter()
            .map(kernels64::words::finish_rec)
            .collect(),
    }
}

/// The first pass's buffers and bind group (bindings 0..8 of `shaders/layout.wgsl`)
/// for tiles of at most `tile_nodes` nodes.
struct FirstPass {
    bind: wgpu::BindGroup,
    arcs: wgpu::Buffer,
    records: wgpu::Buffer,
    alts: wgpu::Buffer,
    tan_out: wgpu::Buffer,
    staging: wgpu::Buffer,
}

fn first_pass_buffers(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    params: &wgpu::Buffer,
    precision: Precision,
    tile_nodes: u64,
) -> FirstPass {
    use wgpu::BufferUsages as U;
    let atlas = kernels::layout::AtlasTables::global();
    let init = |label: &str, contents: &[u8], usage: U| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage,
        })
    };
    let arcs = init("arc table", arc_bytes(precision), U::UNIFORM);
    let keys = init("atlas keys", bytemuck::cast_slice(&atlas.keys), U::STORAGE);
    let starts = init("atlas starts", bytemuck::cast_slice(&atlas.starts), U::STORAGE);
    let seeds = init(
        "atlas seeds",
        bytemuck::cast_slice::<kernels::layout::GpuSeed, u8>(&atlas.seeds),
        U::STORAGE,
    );
    let (rec_size, seed_size) = record_sizes(precision);
    let tan_out = buffer(device, "kernel records", tile_nodes * rec_size, U::STORAGE | U::COPY_SRC);
    let per_node = (kernels::TAN_SEEDS + kernels::WORD_SEEDS) as u64;
    let tan_seeds = buffer(device, "tangent seeds", tile_nodes * per_node * seed_size, U::STORAGE);
    let rec_bytes = tile_nodes * NodeRecord::SIZE as u64;
    let records = buffer(device, "records", rec_bytes, U::STORAGE | U::COPY_SRC);
    let alts = buffer(device, "tying candidates", rec_bytes, U::STORAGE | U::COPY_SRC);
    let staging =
        buffer(device, "read-back", tile_nodes * rec_size.max(32), U::MAP_READ | U::COPY_DST);
    let resources = [
        (0, params),
        (1, &arcs),
        (2, &keys),
        (3, &starts),
        (4, &seeds),
        (5, &tan_out),
        (6, &tan_seeds),
        (7, &records),
        (11, &alts),
    ];
    let entries: Vec<wgpu::BindGroupEntry> = resources
        .iter()
        .map(|&(b, buf)| wgpu::BindGroupEntry { binding: b, resource: buf.as_entire_binding() })
        .collect();
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("table bind group"),
        layout,
        entries: &entries,
    });
    FirstPass { bind, arcs, records, alts, tan_out, staging }
}

impl GpuBuilder {
    /// Open the adapter, create the device, compile the kernels and upload
    /// the shared tables. `max_nodes_per_dispatch` caps a tile (watchdogs);
    /// `None` keeps [`TileLimits::default`]'s. `precision` picks the path:
    /// `None` is f64 where the adapter has `SHADER_F64`, f32 otherwise;
    /// `Some(F64)` on an adapter without it is [`Error::Unsupported`].
    pub fn new(
        max_nodes_per_dispatch: Option<u32>,
        precision: Option<Precision>,
    ) -> Result<GpuBuilder> {
        let runtime = RuntimeDir::enter();
        let inst = instance();
        let adapter = request_adapter(&inst).map_err(|reason| Error::NoAdapter { reason })?;
        let name = describe(&adapter.get_info());
        let has_f64 = adapter.features().contains(wgpu::Features::SHADER_F64);
        let precision = match precision {
            None if has_f64 => Precision::F64,
            None => Precision::F32,
            Some(Precision::F64) if !has_f64 => {
                return Err(Error::Unsupported {
                    adapter: name,
                    needs: "f64 kernels (SHADER_F64); use the f32 path".to_string(),
                })
            }
            Some(p) => p,
        };
        let required = required_limits(&adapter.limits(), &name)?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        let (device, queue) = open_device(&adapter, &name, required, precision, &errors)?;
        drop(runtime);
        let limits = device_tile_limits(&device, precision, max_nodes_per_dispatch);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("omnisynth table kernels"),
            source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(shader::source(precision))),
        });
        let uniform = wgpu::BufferBindingType::Uniform;
        let (layout, pl) = layouts(
            &device,
            "table bindings",
            &[
                layout_entry(0, uniform),
                layout_entry(1, uniform),
                layout_entry(2, storage(false)),
                layout_entry(3, storage(false)),
                layout_entry(4, storage(false)),
                layout_entry(5, storage(true)),
                layout_entry(6, storage(true)),
                layout_entry(7, storage(true)),
                layout_entry(11, storage(true)),
            ],
        );
        let (sweep_layout, sweep_pl) = layouts(
            &device,
            "sweep bindings",
            &[
                layout_entry(0, uniform),
                layout_entry(1, uniform),
                layout_entry(8, storage(false)),
                layout_entry(9, storage(false)),
                layout_entry(10, storage(true)),
            ],
        );
        let params = buffer(
            &device,
            "grid params",
            match precision {
                Precision::F32 => std::mem::size_of::<kernels::layout::GridParams>(),
                Precision::F64 => std::mem::size_of::<kernels64::layout::GridParams>(),
            } as u64,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let first =
            first_pass_buffers(&device, &layout, &params, precision, limits.max_tile_nodes());
        let b = GpuBuilder {
            goal: pipeline(&device, &module, &pl, "goal_node"),
            tangent: pipeline(&device, &module, &pl, "tangent_node"),
            refine: pipeline(&device, &module, &pl, "refine_node"),
            words: pipeline(&device, &module, &pl, "words_node"),
            sweep: pipeline(&device, &module, &sweep_pl, "sweep_node"),
            sweep_layout,
            device,
            queue,
            name,
            precision,
            limits,
            bind: first.bind,
            params,
            arcs: first.arcs,
            records: first.records,
            alts: first.alts,
            tan_out: first.tan_out,
            staging: first.staging,
            errors,
        };
        b.check("creating the pipelines")?;
        Ok(b)
    }

    /// The adapter's description.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The precision path of the kernels.
    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// The limits tiles are planned with.
    pub fn limits(&self) -> &TileLimits {
        &self.limits
    }

    /// Errors wgpu reported since the last check, as one [`Error::Device`].
    fn check(&self, what: &str) -> Result<()> {
        let mut v = self.errors.lock().map_err(|_| gpu_err("reading the error log", "poisoned"))?;
        if v.is_empty() {
            return Ok(());
        }
        let msg = v.join("; ");
        v.clear();
        Err(gpu_err(&format!("{what} on {}", self.name), msg))
    }

    /// Evaluate the nodes `range` of `spec` with `kernels`, tile by tile;
    /// `progress` gets the node count of each finished tile.
    pub fn run(
        &self,
        spec: &GridSpec,
        range: Range<u64>,
        kernels: Kernels,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<NodeRecord>> {
        Ok(self.run_full(spec, range, kernels, progress)?.0)
    }

    /// [`GpuBuilder::run`] with, for `Kernels::Full`, the tying candidates
    /// the kernels wrote beside the records flagged `TIE` (empty otherwise).
    pub fn run_full(
        &self,
        spec: &GridSpec,
        range: Range<u64>,
        kernels: Kernels,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<(Vec<NodeRecord>, Vec<NodeRecord>)> {
        spec.validate()?;
        spec.check_range(&range)?;
        if spec.slice_len() > u32::MAX as u64 - kernels::tile::MAX_TILE_NODES {
            return Err(Error::Unsupported {
                adapter: self.name.clone(),
                needs: format!(
                    "grid heading slices of at most {} nodes (this grid has {})",
                    u32::MAX as u64 - kernels::tile::MAX_TILE_NODES,
                    spec.slice_len()
                ),
            });
        }
        let mut out = Vec::with_capacity((range.end - range.start) as usize);
        let mut alts = Vec::new();
        for tile in tile_plan(spec, range, &self.limits) {
            let p = params_bytes(self.precision, spec, tile.range.clone(), tile.row_stride, 0);
            self.queue.write_buffer(&self.params, 0, &p);
            let mut enc = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("tile") });
            let passes: &[&wgpu::ComputePipeline] = match kernels {
                Kernels::Goals => &[&self.goal],
                Kernels::Tangent => &[&self.tangent],
                Kernels::Refine => &[&self.tangent, &self.refine],
                Kernels::Full => &[&self.tangent, &self.refine, &self.words],
            };
            for pipeline in passes {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: None,
                    timestamp_writes: None,
                });
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &self.bind, &[]);
                pass.dispatch_workgroups(tile.groups[0], tile.groups[1], 1);
            }
            let what = format!("tile {:?}", tile.range);
            let rec_bytes = tile.len() * NodeRecord::SIZE as u64;
            match kernels {
                Kernels::Tangent | Kernels::Refine => {
                    let size = record_sizes(self.precision).0;
                    let src = [(&self.tan_out, tile.len() * size)];
                    let bytes = self.submit_and_read(enc, &src, &self.staging, &what)?;
                    out.extend(recs_as_records(self.precision, &bytes).into_iter().map(finish));
                }
                Kernels::Goals => {
                    let src = [(&self.records, rec_bytes)];
                    let bytes = self.submit_and_read(enc, &src, &self.staging, &what)?;
                    out.extend(bytemuck::pod_collect_to_vec::<u8, NodeRecord>(&bytes));
                }
                Kernels::Full => {
                    let src = [(&self.records, rec_bytes), (&self.alts, rec_bytes)];
                    let bytes = self.submit_and_read(enc, &src, &self.staging, &what)?;
                    let recs = bytemuck::pod_collect_to_vec::<u8, NodeRecord>(&bytes);
                    let (r, a) = recs.split_at(tile.len() as usize);
                    out.extend(r.iter().map(|r| finish(*r)));
                    alts.extend(a.iter().map(|r| finish(*r)));
                }
            }
            progress(tile.len());
        }
        Ok((out, alts))
    }

    /// Copy the first bytes of each of `src` (buffer, byte count) into
    /// `staging`, one after the other, at the end of `enc`; submit, wait,
    /// and read them back.
    fn submit_and_read(
        &self,
        mut enc: wgpu::CommandEncoder,
        src: &[(&wgpu::Buffer, u64)],
        staging: &wgpu::Buffer,
        what: &str,
    ) -> Result<Vec<u8>> {
        let mut bytes = 0;
        for &(buf, n) in src {
            enc.copy_buffer_to_buffer(buf, 0, staging, bytes, n);
            bytes += n;
        }
        let idx = self.queue.submit([enc.finish()]);
        let (tx, rx) = mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, 0..bytes, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::Wait { submission_index: Some(idx), timeout: None })
            .map_err(|e| gpu_err(&format!("waiting for {what} on {}", self.name), e))?;
        self.check("running the kernels")?;
        match rx.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(gpu_err("mapping the read-back buffer", e)),
            Err(e) => return Err(gpu_err("mapping the read-back buffer", e)),
        }
        let out = {
            let view =
                staging.get_mapped_range(0..bytes).map_err(|e| gpu_err("reading back", e))?;
            view.to_vec()
        };
        staging.unmap();
        Ok(out)
    }

    /// The neighbour sweeps of [`crate::kernels::sweep`] on the device: the
    /// `sweep_node` kernel over the active nodes of each window, repeated as
    /// the host's sweep loop plans (`kernels::host::run_sweeps`; `records`
    /// hold nodes `first..` of `spec`, as stored). The twin is
    /// [`crate::kernels::sweep_twin`] (or [`crate::kernels64::sweep_twin`]).
    pub fn sweep(
        &self,
        spec: &GridSpec,
        first: u64,
        records: &mut [NodeRecord],
    ) -> Result<SweepStats> {
        use wgpu::BufferUsages as U;
        let max_input = (self.limits.max_storage_binding.min(self.limits.max_buffer_size)
            / NodeRecord::SIZE as u64)
            .max(1);
        let range = first..first + records.len() as u64;
        let input_cap =
            sweep_windows(spec, range, max_input).iter().map(|w| w.input.end - w.input.start).max();
        let Some(input_cap) = input_cap else {
            return Ok(SweepStats::default());
        };
        let chunk = self.limits.max_tile_nodes();
        let rec = NodeRecord::SIZE as u64;
        let input = buffer(&self.device, "sweep input", input_cap * rec, U::STORAGE | U::COPY_DST);
        let active = buffer(&self.device, "sweep active", chunk * 4, U::STORAGE | U::COPY_DST);
        let out = buffer(&self.device, "sweep output", chunk * rec, U::STORAGE | U::COPY_SRC);
        let staging =
            buffer(&self.device, "sweep read-back", chunk * rec, U::MAP_READ | U::COPY_DST);
        let resources = [(0, &self.params), (1, &self.arcs), (8, &active), (9, &input), (10, &out)];
        let entries: Vec<wgpu::BindGroupEntry> = resources
            .iter()
            .map(|&(b, buf)| wgpu::BindGroupEntry { binding: b, resource: buf.as_entire_binding() })
            .collect();
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sweep bind group"),
            layout: &self.sweep_layout,
            entries: &entries,
        });
        self.check("creating the sweep buffers")?;
        // One window's sweep on the device: `p_range` the window's nodes.
        let eval = |p_range: Range<u64>, window: &[NodeRecord], act: &[u32]| {
            self.queue.write_buffer(&input, 0, bytemuck::cast_slice(window));
            let mut got = Vec::with_capacity(act.len());
            for part in act.chunks(chunk as usize) {
                let plan = tile_plan(spec, 0..part.len() as u64, &self.limits);
                let groups = plan.first().map_or([1, 1], |t| t.groups);
                let row_stride = plan.first().map_or(WORKGROUP_SIZE, |t| t.row_stride);
                let q = params_bytes(
                    self.precision,
                    spec,
                    p_range.clone(),
                    row_stride,
                    part.len() as u32,
                );
                self.queue.write_buffer(&self.params, 0, &q);
                self.queue.write_buffer(&active, 0, bytemuck::cast_slice(part));
                let mut enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("sweep"),
                });
                {
                    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some("sweep_node"),
                        timestamp_writes: None,
                    });
                    pass.set_pipeline(&self.sweep);
                    pass.set_bind_group(0, &bind, &[]);
                    pass.dispatch_workgroups(groups[0], groups[1], 1);
                }
                let bytes = self.submit_and_read(
                    enc,
                    &[(&out, part.len() as u64 * rec)],
                    &staging,
                    "a sweep",
                )?;
                got.extend(bytemuck::pod_collect_to_vec::<u8, NodeRecord>(&bytes));
            }
            Ok(got)
        };
        match self.precision {
            Precision::F32 => {
                kernels::host::run_sweeps(spec, first, records, max_input, |p, w, a| {
                    eval(window_range(p), w, a)
                })
            }
            Precision::F64 => {
                kernels64::host::run_sweeps(spec, first, records, max_input, |p, w, a| {
                    eval(window_range64(p), w, a)
                })
            }
        }
    }
}

/// The global node range of a sweep window's parameters (f32 path).
fn window_range(p: &kernels::layout::GridParams) -> Range<u64> {
    let start = (p.first_hi as u64) << 32 | p.first_lo as u64;
    start..start + p.count as u64
}

/// The global node range of a sweep window's parameters (f64 path).
fn window_range64(p: &kernels64::layout::GridParams) -> Range<u64> {
    let start = (p.first_hi as u64) << 32 | p.first_lo as u64;
    start..start + p.count as u64
}
