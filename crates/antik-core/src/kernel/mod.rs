//! What runs per ant, beside `shaders/`: the walk spec ([`spec`]), the backends'
//! trait, and the CPU twins of `shaders/walk.wgsl`: the walk ([`walk`]), the
//! objective ([`objective`]) and the local search ([`local`]), with the encoding and
//! the counter-based random numbers they share with the shader.
//!
//! Backends run the data-parallel step only: for each active problem of a batch and
//! each of its m ants, walk the d·n columns, decode, evaluate FK and F. They write
//! no pheromone and know nothing of the fuzzy controller.

pub mod cpu;
pub mod encoding;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod local;
pub mod objective;
pub mod rng;
pub mod spec;
pub mod walk;
pub mod world;

pub use cpu::CpuBackend;

use crate::error::Result;
use spec::WalkSpec;
use std::sync::Arc;
use std::time::Duration;

/// What a walk step returns: for active slot s and ant a, the packed path at
/// `paths[(s·m + a)·words ..]`, the ant's final joint values at `x[(s·m + a)·n ..]`
/// (after its local search, if any) and its scores at `score[s·m + a]`.
#[derive(Clone, Debug, Default)]
pub struct WalkOutput {
    /// Packed digit paths as walked, 8 digits (4 bits each) a word.
    pub paths: Vec<u32>,
    /// Final joint values of every ant (f32).
    pub x: Vec<f32>,
    /// F, ‖A − T‖₁, position and rotation error of every ant.
    pub score: Vec<spec::AntScore>,
}

impl WalkOutput {
    /// Sizes the buffers for `slots` problems of `m` ants over `n` variables.
    pub fn resize(&mut self, slots: usize, m: usize, words: usize, n: usize) {
        self.paths.resize(slots * m * words, 0);
        self.x.resize(slots * m * n, 0.0);
        self.score.resize(slots * m, Default::default());
    }
}

/// Time spent in one walk step.
#[derive(Clone, Copy, Debug, Default)]
pub struct WalkTiming {
    /// The walk itself (GPU: kernel submission to completion).
    pub kernel: Duration,
    /// Uploads (GPU only).
    pub upload: Duration,
    /// Read-back (GPU only).
    pub readback: Duration,
}

/// Which backend and device.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BackendInfo {
    /// `cpu` or `gpu`.
    pub kind: String,
    /// Adapter name, or the CPU thread count.
    pub name: String,
    /// Graphics API (GPU) or `rayon`.
    pub api: String,
    /// Device type (GPU) or `cpu`.
    pub device_type: String,
}

impl std::fmt::Display for BackendInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} backend: {} ({}, {})",
            self.kind, self.name, self.api, self.device_type
        )
    }
}

/// The parallel step of the colony.
pub trait Kernel {
    /// Which backend and device this is.
    fn info(&self) -> BackendInfo;
    /// Sets up a batch: chain, encoding, targets, ants and seed, fixed over its iterations.
    fn prepare(&mut self, spec: Arc<WalkSpec>) -> Result<()>;
    /// Walks every ant of the `active` problems on `pheromone` (all problems' tables,
    /// `spec.table_len()` values each) at `iteration`.
    fn walk(
        &mut self,
        pheromone: &[f32],
        active: &[u32],
        iteration: u32,
        out: &mut WalkOutput,
    ) -> Result<WalkTiming>;
}

/// Which backend the user asked for (the façade's `antik::Backend`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Backend {
    /// The rayon CPU backend.
    Cpu,
    /// The wgpu/WGSL backend; an error when no adapter exists.
    Gpu,
    /// A hardware GPU adapter if wgpu finds one, else the CPU.
    #[default]
    Auto,
}

crate::named!(Backend, "backend", {
    Cpu => "cpu": "The rayon CPU backend",
    Gpu => "gpu": "The wgpu/WGSL backend; an error when no adapter exists",
    Auto => "auto": "A hardware GPU adapter if wgpu finds one, else the CPU",
});

/// Creates the backend asked for. `auto` takes a hardware GPU adapter and falls back
/// to the CPU when there is none (or only a software one); the returned info says
/// which was taken.
pub fn create(choice: Backend) -> Result<Box<dyn Kernel + Send>> {
    match choice {
        Backend::Cpu => Ok(Box::new(CpuBackend::new())),
        #[cfg(feature = "gpu")]
        Backend::Gpu => Ok(Box::new(gpu::GpuBackend::new()?)),
        #[cfg(not(feature = "gpu"))]
        Backend::Gpu => Err(crate::Error::Gpu(
            "antik was built without the `gpu` feature; use the cpu backend".into(),
        )),
        #[cfg(not(feature = "gpu"))]
        Backend::Auto => Ok(Box::new(CpuBackend::new())),
        // Without a GPU device node there is no hardware adapter to find: take the CPU
        // without loading a graphics driver (which costs time, memory and, for a
        // software Vulkan driver, noise on stderr).
        #[cfg(feature = "gpu")]
        Backend::Auto if !gpu_may_exist() => Ok(Box::new(CpuBackend::new())),
        // A software adapter (device type Cpu, such as Mesa's lavapipe) runs the kernel
        // on the same cores as the CPU backend, only slower: auto takes the CPU then.
        #[cfg(feature = "gpu")]
        Backend::Auto => match gpu::GpuBackend::new() {
            Ok(g) if g.info().device_type != "Cpu" => Ok(Box::new(g)),
            _ => Ok(Box::new(CpuBackend::new())),
        },
    }
}

/// Whether a hardware GPU may be present, decided without loading a graphics
/// driver. On Linux: a DRM render node (`/dev/dri/renderD*`, which every Mesa,
/// AMD, Intel and open NVIDIA driver creates), an NVIDIA device node
/// (`/dev/nvidia0`) or WSL's GPU node (`/dev/dxg`). Elsewhere (macOS, Windows) the
/// driver is asked. `ANTIK_PROBE_GPU=1` asks the driver in every case.
#[cfg(feature = "gpu")]
pub fn gpu_may_exist() -> bool {
    if std::env::var_os("ANTIK_PROBE_GPU").is_some_and(|v| v == "1") {
        return true;
    }
    if cfg!(target_os = "linux") {
        let render = std::fs::read_dir("/dev/dri").is_ok_and(|d| {
            d.flatten()
                .any(|e| e.file_name().to_string_lossy().starts_with("renderD"))
        });
        render
            || std::path::Path::new("/dev/nvidia0").exists()
            || std::path::Path::new("/dev/dxg").exists()
    } else {
        true
    }
}
