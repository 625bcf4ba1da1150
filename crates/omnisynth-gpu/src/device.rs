//! Everything that touches wgpu: adapter, device, pipelines, buffers,
//! dispatch and read-back.
//!
//! One [`GpuBuilder`] holds a device with the three pipelines of
//! `shaders/table.wgsl` (`goal_node`, `tangent_node`, `refine_node`) and one
//! bind group over fixed buffers sized for the largest tile. A node range is
//! split by [`tile_plan`]; each tile is one submit (uniform update, the
//! kernels, a copy into a staging buffer) followed by a blocking map of the
//! staging buffer. wgpu errors never panic: they are collected by an
//! uncaptured-error handler and turned into [`Error::Device`], and any panic
//! inside wgpu is caught at the API boundary ([`super::build_gpu`]).

use crate::error::{Error, Result};
use crate::kernels::layout::{ArcTable, AtlasTables, GpuSeed, GridParams, TanSeed};
use crate::kernels::tile::{tile_plan, TileLimits, BYTES_PER_NODE, WORKGROUP_SIZE};
use crate::kernels::{finish, TAN_SEEDS};
use omnisynth::table::grid::GridSpec;
use omnisynth::table::record::NodeRecord;
use std::borrow::Cow;
use std::ops::Range;
use std::sync::{mpsc, Arc, Mutex};
use wgpu::util::DeviceExt;

/// The WGSL source of the kernels.
pub const SHADER: &str = include_str!("../../../shaders/table.wgsl");

/// Which kernels a run dispatches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernels {
    /// `goal_node` only: the node goals (plumbing probe).
    Goals,
    /// `tangent_node`: the spin/tangent record before the generic search.
    Tangent,
    /// `tangent_node` then `refine_node`: the table records.
    Full,
}

/// The instance's backends: `WGPU_BACKEND` if set, else the primary ones
/// (Vulkan, Metal, DX12).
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

/// The adapter the builder would use, described, or why there is none.
pub fn probe_adapter() -> std::result::Result<String, String> {
    let inst = instance();
    let a = request_adapter(&inst)?;
    Ok(describe(&a.get_info()))
}

/// A device with the table kernels ready to dispatch.
pub struct GpuBuilder {
    device: wgpu::Device,
    queue: wgpu::Queue,
    name: String,
    limits: TileLimits,
    goal: wgpu::ComputePipeline,
    tangent: wgpu::ComputePipeline,
    refine: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    params: wgpu::Buffer,
    records: wgpu::Buffer,
    tan_out: wgpu::Buffer,
    staging: wgpu::Buffer,
    errors: Arc<Mutex<Vec<String>>>,
}

fn gpu_err(what: &str, e: impl std::fmt::Display) -> Error {
    Error::Device { what: what.to_string(), message: e.to_string() }
}

impl GpuBuilder {
    /// Open the adapter, create the device, compile the kernels and upload
    /// the shared tables. `max_nodes_per_dispatch` caps a tile (watchdogs);
    /// `None` keeps [`TileLimits::default`]'s.
    pub fn new(max_nodes_per_dispatch: Option<u32>) -> Result<GpuBuilder> {
        let inst = instance();
        let adapter = request_adapter(&inst).map_err(|reason| Error::NoAdapter { reason })?;
        let info = adapter.get_info();
        let name = describe(&info);
        let al = adapter.limits();
        let defaults = wgpu::Limits::default();
        let mut required = if al.max_storage_buffers_per_shader_stage >= 8
            && al.max_compute_workgroup_size_x >= WORKGROUP_SIZE
            && al.max_compute_invocations_per_workgroup >= WORKGROUP_SIZE
        {
            wgpu::Limits { max_storage_buffers_per_shader_stage: 8, ..defaults.clone() }
        } else {
            return Err(Error::Unsupported {
                adapter: name,
                needs: format!("8 storage buffers per stage, workgroups of {WORKGROUP_SIZE}"),
            });
        };
        // Take the adapter's larger buffers and dispatch grids where it has them.
        required.max_buffer_size = al.max_buffer_size;
        required.max_storage_buffer_binding_size = al.max_storage_buffer_binding_size;
        required.max_compute_workgroups_per_dimension = al.max_compute_workgroups_per_dimension;
        // Anything else the adapter cannot meet falls back to its own value.
        let required = required.or_worse_values_from(&al);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("omnisynth table builder"),
            required_features: wgpu::Features::empty(),
            required_limits: required.clone(),
            ..Default::default()
        }))
        .map_err(|e| gpu_err(&format!("requesting a device on {name}"), e))?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        {
            let errors = errors.clone();
            device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
                if let Ok(mut v) = errors.lock() {
                    v.push(e.to_string());
                }
            }));
        }
        let dl = device.limits();
        let mut limits = TileLimits {
            max_buffer_size: dl.max_buffer_size,
            max_storage_binding: dl.max_storage_buffer_binding_size,
            max_workgroups_per_dim: dl.max_compute_workgroups_per_dimension,
            workgroup_size: WORKGROUP_SIZE,
            bytes_per_node: BYTES_PER_NODE,
            ..TileLimits::default()
        };
        if let Some(n) = max_nodes_per_dispatch {
            limits.max_nodes_per_dispatch = n.max(1);
        }
        let tile_nodes = limits.max_tile_nodes();

        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("table.wgsl"),
            source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(SHADER)),
        });
        let entry = |binding: u32, ty: wgpu::BufferBindingType| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
            count: None,
        };
        let ro = wgpu::BufferBindingType::Storage { read_only: true };
        let rw = wgpu::BufferBindingType::Storage { read_only: false };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("table bindings"),
            entries: &[
                entry(0, wgpu::BufferBindingType::Uniform),
                entry(1, wgpu::BufferBindingType::Uniform),
                entry(2, ro),
                entry(3, ro),
                entry(4, ro),
                entry(5, rw),
                entry(6, rw),
                entry(7, rw),
            ],
        });
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("table pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = |ep: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(ep),
                layout: Some(&pl),
                module: &module,
                entry_point: Some(ep),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let goal = pipeline("goal_node");
        let tangent = pipeline("tangent_node");
        let refine = pipeline("refine_node");

        let atlas = AtlasTables::global();
        let init = |label: &str, contents: &[u8], usage: wgpu::BufferUsages| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("grid params"),
            size: std::mem::size_of::<GridParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let arcs =
            init("arc table", bytemuck::bytes_of(ArcTable::global()), wgpu::BufferUsages::UNIFORM);
        let keys =
            init("atlas keys", bytemuck::cast_slice(&atlas.keys), wgpu::BufferUsages::STORAGE);
        let starts =
            init("atlas starts", bytemuck::cast_slice(&atlas.starts), wgpu::BufferUsages::STORAGE);
        let seeds = init(
            "atlas seeds",
            bytemuck::cast_slice::<GpuSeed, u8>(&atlas.seeds),
            wgpu::BufferUsages::STORAGE,
        );
        let rec_bytes = tile_nodes * NodeRecord::SIZE as u64;
        let storage = |label: &str, size: u64, extra: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::STORAGE | extra,
                mapped_at_creation: false,
            })
        };
        let tan_out = storage("tangent records", rec_bytes, wgpu::BufferUsages::COPY_SRC);
        let tan_seeds = storage(
            "tangent seeds",
            tile_nodes * TAN_SEEDS as u64 * std::mem::size_of::<TanSeed>() as u64,
            wgpu::BufferUsages::empty(),
        );
        let records = storage("records", rec_bytes, wgpu::BufferUsages::COPY_SRC);
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("read-back"),
            size: rec_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("table bind group"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: arcs.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: keys.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: starts.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 4, resource: seeds.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 5, resource: tan_out.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 6, resource: tan_seeds.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 7, resource: records.as_entire_binding() },
            ],
        });
        let b = GpuBuilder {
            device,
            queue,
            name,
            limits,
            goal,
            tangent,
            refine,
            bind,
            params,
            records,
            tan_out,
            staging,
            errors,
        };
        b.check("creating the pipelines")?;
        Ok(b)
    }

    /// The adapter's description.
    pub fn name(&self) -> &str {
        &self.name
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
        spec.validate()?;
        spec.check_range(&range)?;
        if spec.slice_len() > u32::MAX as u64 - crate::kernels::tile::MAX_TILE_NODES {
            return Err(Error::Unsupported {
                adapter: self.name.clone(),
                needs: format!(
                    "grid heading slices of at most {} nodes (this grid has {})",
                    u32::MAX as u64 - crate::kernels::tile::MAX_TILE_NODES,
                    spec.slice_len()
                ),
            });
        }
        let mut out = Vec::with_capacity((range.end - range.start) as usize);
        for tile in tile_plan(spec, range, &self.limits) {
            let p = tile.params(spec);
            self.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
            let mut enc = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("tile") });
            let passes: &[&wgpu::ComputePipeline] = match kernels {
                Kernels::Goals => &[&self.goal],
                Kernels::Tangent => &[&self.tangent],
                Kernels::Full => &[&self.tangent, &self.refine],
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
            let bytes = tile.len() * NodeRecord::SIZE as u64;
            let src = if kernels == Kernels::Tangent { &self.tan_out } else { &self.records };
            enc.copy_buffer_to_buffer(src, 0, &self.staging, 0, bytes);
            let idx = self.queue.submit([enc.finish()]);
            let (tx, rx) = mpsc::channel();
            self.staging.map_async(wgpu::MapMode::Read, 0..bytes, move |r| {
                let _ = tx.send(r);
            });
            self.device
                .poll(wgpu::PollType::Wait { submission_index: Some(idx), timeout: None })
                .map_err(|e| {
                gpu_err(&format!("waiting for tile {:?} on {}", tile.range, self.name), e)
            })?;
            self.check("running the kernels")?;
            match rx.recv() {
                Ok(Ok(())) => {}
                Ok(Err(e)) => return Err(gpu_err("mapping the read-back buffer", e)),
                Err(e) => return Err(gpu_err("mapping the read-back buffer", e)),
            }
            {
                let view = self
                    .staging
                    .get_mapped_range(0..bytes)
                    .map_err(|e| gpu_err("reading back", e))?;
                let recs: &[NodeRecord] = bytemuck::cast_slice(&view);
                match kernels {
                    Kernels::Full => out.extend(recs.iter().map(|r| finish(*r))),
                    _ => out.extend_from_slice(recs),
                }
            }
            self.staging.unmap();
            progress(tile.len());
        }
        Ok(out)
    }
}
