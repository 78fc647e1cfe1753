//! The wgpu/WGSL backend: one invocation per ant (`shaders/walk.wgsl`).
//!
//! One device context, built once ([`GpuBackend::new`]); per batch the chain,
//! encoding and targets go up once ([`Kernel::prepare`]); per iteration only the
//! active problems' pheromone, the active list and a small uniform go up, and the
//! paths and (F, err) come back.

pub mod layout;

use super::{BackendInfo, Kernel, WalkOutput, WalkTiming};
use crate::error::{Error, Result};
use crate::kernel::spec::WalkSpec;
use layout::Params;
use std::sync::{Arc, Mutex};
use std::time::Instant;
use wgpu::util::DeviceExt;

/// The WGSL source of the walk kernel.
pub const WALK_WGSL: &str = include_str!("../../../shaders/walk.wgsl");

const WORKGROUP: u32 = 64;

/// Buffers of one prepared batch.
struct Batch {
    spec: Arc<WalkSpec>,
    /// The pipeline the bind group was made for (see `GpuBackend::pipelines`).
    which: usize,
    /// Slots per dispatch (bounded by the device's buffer limits).
    chunk: usize,
    params: wgpu::Buffer,
    pheromone: wgpu::Buffer,
    active: wgpu::Buffer,
    paths: wgpu::Buffer,
    scores: wgpu::Buffer,
    xs: wgpu::Buffer,
    paths_read: wgpu::Buffer,
    scores_read: wgpu::Buffer,
    xs_read: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

/// The GPU backend: device, queue and pipeline, plus the current batch's buffers.
pub struct GpuBackend {
    device: wgpu::Device,
    queue: wgpu::Queue,
    /// The kernel without (0) and with (1) the local search.
    pipelines: [wgpu::ComputePipeline; 2],
    info: wgpu::AdapterInfo,
    limits: wgpu::Limits,
    errors: Arc<Mutex<Vec<String>>>,
    batch: Option<Batch>,
    max_chunk: usize,
}

/// Finds a GPU adapter, if any (honours `WGPU_BACKEND` and friends).
pub fn find_adapter() -> Result<wgpu::Adapter> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        ..Default::default()
    }))
    .map_err(|e| Error::Gpu(format!("no GPU adapter found ({e}); use the cpu backend")))
}

impl GpuBackend {
    /// The problems a dispatch takes for `spec`: as many as the largest buffer
    /// binding holds (at most `max_chunk`).
    fn chunk_for(&self, spec: &WalkSpec) -> Result<usize> {
        let (m, words, e, n) = (
            spec.ants as u64,
            spec.words() as u64,
            spec.table_len() as u64,
            spec.n() as u64,
        );
        let max_binding = self
            .limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size);
        let per_slot = (e * 4).max(m * words * 4).max(m * 16).max(m * n * 4);
        let chunk = ((max_binding / per_slot) as usize)
            .clamp(1, spec.problems())
            .min(self.max_chunk);
        if (chunk as u64) * m > (u32::MAX as u64) / 2 {
            return Err(Error::Gpu("batch too large for one dispatch".into()));
        }
        Ok(chunk)
    }

    /// The walk's bind group over `buffers`, binding k the k-th, for pipeline
    /// `which`.
    fn bind_group(&self, which: usize, buffers: &[&wgpu::Buffer]) -> wgpu::BindGroup {
        let layout = self.pipelines[which].get_bind_group_layout(0);
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_entire_binding(),
            })
            .collect();
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("walk"),
            layout: &layout,
            entries: &entries,
        })
    }
}

impl GpuBackend {
    /// Finds an adapter and creates the device and pipeline.
    pub fn new() -> Result<Self> {
        let adapter = find_adapter()?;
        let info = adapter.get_info();
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("antik"),
            required_features: wgpu::Features::empty(),
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| Error::Gpu(format!("{}: cannot create device: {e}", info.name)))?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            sink.lock().expect("error sink").push(e.to_string());
        }));
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("walk.wgsl"),
            source: wgpu::ShaderSource::Wgsl(WALK_WGSL.into()),
        });
        // Two pipelines of the one kernel: with the local search compiled out (the
        // pure colony, lighter on registers) and with it.
        let pipeline_for = |local: bool| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(if local { "walk+local" } else { "walk" }),
                layout: None,
                module: &module,
                entry_point: Some("walk"),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &[("LOCAL_SEARCH", if local { 1.0 } else { 0.0 })],
                    ..Default::default()
                },
                cache: None,
            })
        };
        let pipelines = [pipeline_for(false), pipeline_for(true)];
        let me = GpuBackend {
            device,
            queue,
            pipelines,
            info,
            limits,
            errors,
            batch: None,
            max_chunk: usize::MAX,
        };
        me.check("creating the walk pipeline")?;
        Ok(me)
    }

    /// Caps the problems per dispatch below what the device's buffer limits allow
    /// (for memory-limited devices, and to test the chunked path).
    pub fn set_max_chunk(&mut self, problems: usize) {
        self.max_chunk = problems.max(1);
    }

    fn check(&self, what: &str) -> Result<()> {
        let mut errs = self.errors.lock().expect("error sink");
        if errs.is_empty() {
            Ok(())
        } else {
            let all = errs.join("; ");
            errs.clear();
            Err(Error::Gpu(format!(
                "{} ({}): {what}: {all}",
                self.info.name, self.info.backend
            )))
        }
    }

    fn wait(&self) -> Result<()> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| Error::Gpu(format!("{}: {e}", self.info.name)))
    }

    fn storage(&self, label: &str, size: u64, extra: wgpu::BufferUsages) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: size.max(16),
            usage: wgpu::BufferUsages::STORAGE | extra,
            mapped_at_creation: false,
        })
    }

    fn read_back(&self, buf: &wgpu::Buffer, bytes: u64) -> Result<Vec<u8>> {
        let slice = buf.slice(..bytes);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv()
            .map_err(|e| Error::Gpu(e.to_string()))?
            .map_err(|e| Error::Gpu(format!("{}: map failed: {e}", self.info.name)))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| Error::Gpu(e.to_string()))?
            .to_vec();
        buf.unmap();
        Ok(data)
    }
}

impl Kernel for GpuBackend {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            kind: "gpu".into(),
            name: self.info.name.clone(),
            api: format!("{:?}", self.info.backend),
            device_type: format!("{:?}", self.info.device_type),
        }
    }

    fn prepare(&mut self, spec: Arc<WalkSpec>) -> Result<()> {
        self.batch = None;
        let (m, words, e) = (
            spec.ants as u64,
            spec.words() as u64,
            spec.table_len() as u64,
        );
        let n = spec.n() as u64;
        let chunk = self.chunk_for(&spec)?;
        let d = &self.device;
        let init = |label: &str, bytes: &[u8]| {
            d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        let fixed = init("fixed", bytemuck::cast_slice(&spec.fixed32));
        let vars = init("vars", bytemuck::cast_slice(&spec.vars));
        let targets = init("targets", bytemuck::cast_slice(&spec.targets));
        let keys = init("keys", bytemuck::cast_slice(&spec.keys));
        let [spheres, sphere_joint, shapes, pairs] = world_buffers(d, &spec);
        let c = chunk as u64;
        let params = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("params"),
            size: std::mem::size_of::<Params>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let pheromone = self.storage("pheromone", c * e * 4, wgpu::BufferUsages::COPY_DST);
        let active = self.storage("active", c * 4, wgpu::BufferUsages::COPY_DST);
        let paths = self.storage("paths", c * m * words * 4, wgpu::BufferUsages::COPY_SRC);
        let scores = self.storage("scores", c * m * 16, wgpu::BufferUsages::COPY_SRC);
        let xs = self.storage("xs", c * m * n * 4, wgpu::BufferUsages::COPY_SRC);
        let read = |label: &str, size: u64| {
            d.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(16),
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let paths_read = read("paths_read", c * m * words * 4);
        let scores_read = read("scores_read", c * m * 16);
        let xs_read = read("xs_read", c * m * n * 4);
        let which = (spec.local_steps > 0) as usize;
        // Keep in sync with the bindings of shaders/walk.wgsl.
        let bind = self.bind_group(
            which,
            &[
                &params,
                &fixed,
                &vars,
                &targets,
                &pheromone,
                &active,
                &paths,
                &scores,
                &keys,
                &xs,
                &spheres,
                &sphere_joint,
                &shapes,
                &pairs,
            ],
        );
        self.check("creating the batch's buffers")?;
        self.batch = Some(Batch {
            spec,
            which,
            chunk,
            params,
            pheromone,
            active,
            paths,
            scores,
            xs,
            paths_read,
            scores_read,
            xs_read,
            bind,
        });
        Ok(())
    }

    fn walk(
        &mut self,
        pheromone: &[f32],
        active: &[u32],
        iteration: u32,
        out: &mut WalkOutput,
    ) -> Result<WalkTiming> {
        let b = self
            .batch
            .as_ref()
            .ok_or_else(|| Error::param("backend", "gpu", "walk before prepare"))?;
        let spec = b.spec.clone();
        out.resize(active.len(), spec.ants, spec.words(), spec.n());
        let mut timing = WalkTiming::default();
        for (ci, slots) in active.chunks(b.chunk).enumerate() {
            let b = self.batch.as_ref().expect("prepared");
            let t0 = Instant::now();
            let (gx, gy) = self.groups((slots.len() * spec.ants) as u32);
            let p = params(&spec, slots.len(), iteration, gx * WORKGROUP);
            self.upload(b, &p, slots, pheromone)?;
            let t1 = Instant::now();
            timing.upload += t1 - t0;
            self.dispatch(b, gx, gy)?;
            let t2 = Instant::now();
            timing.kernel += t2 - t1;
            self.read(b, &spec, slots.len(), ci * b.chunk, out)?;
            timing.readback += t2.elapsed();
        }
        Ok(timing)
    }
}

/// The world's buffers of a batch: the spheres then the links' bounds, their
/// joints, the obstacles, and the self pairs (the link pairs, their bounds'
/// indices into the spheres and their ranges into this buffer, then the sphere
/// pairs with their reach's bits); one unused element where there is none:
/// bindings are not empty.
fn world_buffers(d: &wgpu::Device, spec: &WalkSpec) -> [wgpu::Buffer; 4] {
    let init = |label: &str, bytes: &[u8]| {
        d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytes,
            usage: wgpu::BufferUsages::STORAGE,
        })
    };
    let world = spec.world.as_deref().cloned().unwrap_or_default();
    let (ns, nl) = (world.spheres.len() as u32, world.links.len() as u32);
    let mut spheres = world.spheres;
    spheres.extend(&world.bounds);
    if spheres.is_empty() {
        spheres.push([0.0; 4]);
    }
    let mut joint = world.joint;
    joint.extend(&world.bound_joint);
    joint.resize(joint.len().max(1), u32::MAX);
    let mut shapes: Vec<[f32; 4]> = world
        .shapes
        .iter()
        .flat_map(|s| s.chunks(4).map(|c| [c[0], c[1], c[2], c[3]]))
        .collect();
    if shapes.is_empty() {
        shapes.push([0.0; 4]);
    }
    let mut pairs: Vec<[u32; 4]> = world
        .links
        .iter()
        .map(|l| [l[0] + ns, l[1] + ns, l[2] + nl, l[3] + nl])
        .chain(world.pairs.iter().map(|&(i, j, r)| [i, j, r.to_bits(), 0]))
        .collect();
    if pairs.is_empty() {
        pairs.push([0; 4]);
    }
    [
        init("spheres", bytemuck::cast_slice(&spheres)),
        init("sphere_joint", bytemuck::cast_slice(&joint)),
        init("shapes", bytemuck::cast_slice(&shapes)),
        init("pairs", bytemuck::cast_slice(&pairs)),
    ]
}

/// The kernel's uniform for a chunk of `problems` problems at `iteration`, the rows
/// of the dispatch `row_stride` threads wide (keep in sync with `shaders/walk.wgsl`).
fn params(spec: &WalkSpec, problems: usize, iteration: u32, row_stride: u32) -> Params {
    Params {
        problems: problems as u32,
        ants: spec.ants as u32,
        vars: spec.n() as u32,
        digits: spec.d as u32,
        columns: spec.columns() as u32,
        words: spec.words() as u32,
        iteration,
        seed: spec.seed,
        encoding: spec.encoding.code(),
        model: spec.pheromone.code(),
        table_len: spec.table_len() as u32,
        row_stride,
        local_steps: spec.local_steps,
        lambda: spec.lambda,
        ls_done: spec.ls_done,
        ls_stall: spec.ls_stall,
        mask_p: spec.mask.map_or([0.0; 4], |m| [m[0], m[1], m[2], 1.0]),
        mask_r: spec.mask.map_or([0.0; 4], |m| {
            let swing = crate::kernel::objective::swing_axis32(&m).map_or(0.0, |k| k as f32 + 1.0);
            [m[3], m[4], m[5], swing]
        }),
        spheres: spec.world.as_ref().map_or(0, |w| w.spheres.len() as u32),
        shapes: spec.world.as_ref().map_or(0, |w| w.shapes.len() as u32),
        links: spec.world.as_ref().map_or(0, |w| w.links.len() as u32),
        margin: spec.world.as_ref().map_or(0.0, |w| w.margin),
    }
}

impl GpuBackend {
    /// The dispatch of `threads` threads: workgroups in x, and in y when x runs past
    /// the device's limit.
    fn groups(&self, threads: u32) -> (u32, u32) {
        let groups = threads.div_ceil(WORKGROUP);
        let max_x = self.limits.max_compute_workgroups_per_dimension.max(1);
        if groups <= max_x {
            (groups, 1)
        } else {
            (max_x, groups.div_ceil(max_x))
        }
    }

    /// Uploads a chunk's uniform, active list and pheromone (runs of consecutive
    /// problems in one write each), and waits for it.
    fn upload(&self, b: &Batch, p: &Params, slots: &[u32], pheromone: &[f32]) -> Result<()> {
        let e = b.spec.table_len();
        self.queue.write_buffer(&b.params, 0, bytemuck::bytes_of(p));
        self.queue
            .write_buffer(&b.active, 0, bytemuck::cast_slice(slots));
        let mut s = 0;
        while s < slots.len() {
            let mut t = s + 1;
            while t < slots.len() && slots[t] == slots[t - 1] + 1 {
                t += 1;
            }
            let p0 = slots[s] as usize;
            let src = &pheromone[p0 * e..(p0 + t - s) * e];
            self.queue
                .write_buffer(&b.pheromone, (s * e * 4) as u64, bytemuck::cast_slice(src));
            s = t;
        }
        self.queue.submit([]);
        self.wait()
    }

    /// Runs the walk kernel over `gx × gy` workgroups and waits for it.
    fn dispatch(&self, b: &Batch, gx: u32, gy: u32) -> Result<()> {
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("walk"),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("walk"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipelines[b.which]);
            pass.set_bind_group(0, &b.bind, &[]);
            pass.dispatch_workgroups(gx, gy, 1);
        }
        self.queue.submit([enc.finish()]);
        self.wait()
    }

    /// Reads a chunk of `slots` problems back into `out` from slot `base` on: the
    /// paths, the joint values and the scores.
    fn read(
        &self,
        b: &Batch,
        spec: &WalkSpec,
        slots: usize,
        base: usize,
        out: &mut WalkOutput,
    ) -> Result<()> {
        let (m, words, n) = (spec.ants, spec.words(), spec.n());
        let path_bytes = (slots * m * words * 4) as u64;
        let score_bytes = (slots * m * 16) as u64;
        let x_bytes = (slots * m * n * 4) as u64;
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("read"),
            });
        enc.copy_buffer_to_buffer(&b.paths, 0, &b.paths_read, 0, path_bytes);
        enc.copy_buffer_to_buffer(&b.scores, 0, &b.scores_read, 0, score_bytes);
        enc.copy_buffer_to_buffer(&b.xs, 0, &b.xs_read, 0, x_bytes);
        self.queue.submit([enc.finish()]);
        let paths = self.read_back(&b.paths_read, path_bytes)?;
        let scores = self.read_back(&b.scores_read, score_bytes)?;
        let xs = self.read_back(&b.xs_read, x_bytes)?;
        self.check("running the walk kernel")?;
        out.paths[base * m * words..(base + slots) * m * words]
            .copy_from_slice(bytemuck::cast_slice(&paths));
        out.x[base * m * n..(base + slots) * m * n].copy_from_slice(bytemuck::cast_slice(&xs));
        let sc: &[[f32; 4]] = bytemuck::cast_slice(&scores);
        for (k, s) in sc.iter().enumerate() {
            out.score[base * m + k] = crate::kernel::spec::AntScore {
                f: s[0],
                err: s[1],
                pos: s[2],
                rot: s[3],
            };
        }
        Ok(())
    }
}
