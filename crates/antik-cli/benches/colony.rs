//! Criterion benches: the paper's run on one core, each backend's walk step and the
//! host bookkeeping at batch sizes 1, 100 and 10 000, and `solve` end to end per
//! backend (fixed-seed inputs).

use antik_cli::bench::random_targets;
use antik_cli::experiment::run_paper;
use antik_core::colony::{Colony, ColonyParams, StopRule};
use antik_core::kernel::spec::WalkSpec;
use antik_core::kernel::{
    BackendInfo, CpuBackend, Kernel, WalkOutput, WalkTiming, gpu::GpuBackend,
};
use antik_core::robot::builtin;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::sync::Arc;

fn paper_run(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("paper_1000x20_one_core");
    g.sample_size(20);
    for preset in ["paper", "tuned"] {
        let p = ColonyParams::preset(preset).unwrap();
        let mut device = antik_cli::bench::Device::new(antik::Backend::Cpu).unwrap();
        g.bench_function(preset, |b| {
            b.iter(|| pool.install(|| run_paper(&p, 1, 1, &mut device).unwrap()))
        });
    }
    g.finish();
}

/// A PUMA 560 batch with `tuned` at the paper's 20 ants a group.
fn colony(p: usize) -> Colony {
    let chain = builtin("puma560").unwrap();
    let targets = random_targets(&chain, p, 3);
    Colony::new(
        ColonyParams {
            max_iter: 1_000_000_000,
            ants: 20,
            rank: 3,
            ..ColonyParams::tuned()
        },
        chain.reduce(&[]).unwrap(),
        targets,
        1,
        StopRule::default(),
    )
    .unwrap()
}

fn walk_step(c: &mut Criterion) {
    let mut backends: Vec<(&str, Box<dyn Kernel>)> = vec![("cpu", Box::new(CpuBackend::new()))];
    match GpuBackend::new() {
        Ok(g) => backends.push(("gpu", Box::new(g))),
        Err(e) => eprintln!("skipping gpu benches: {e}"),
    }
    let mut g = c.benchmark_group("walk_step");
    g.sample_size(10);
    for (name, backend) in backends.iter_mut() {
        for p in [1usize, 100, 10_000] {
            let col = colony(p);
            backend.prepare(col.spec().clone()).unwrap();
            let pher: Vec<f32> = (0..p).flat_map(|i| col.pheromone(i).to_vec()).collect();
            let active: Vec<u32> = (0..p as u32).collect();
            let mut out = WalkOutput::default();
            g.throughput(Throughput::Elements((p * col.spec().ants) as u64));
            g.bench_with_input(BenchmarkId::new(*name, p), &p, |b, _| {
                b.iter(|| backend.walk(&pher, &active, 1, &mut out).unwrap())
            });
        }
    }
    g.finish();
}

/// Returns a recorded walk at once, so that a step measures the host alone.
struct Replay {
    out: WalkOutput,
    out_slots: usize,
}

impl Kernel for Replay {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            kind: "replay".into(),
            name: "replay".into(),
            api: "-".into(),
            device_type: "-".into(),
        }
    }
    fn prepare(&mut self, _spec: Arc<WalkSpec>) -> antik::Result<()> {
        Ok(())
    }
    fn walk(
        &mut self,
        _p: &[f32],
        active: &[u32],
        _i: u32,
        out: &mut WalkOutput,
    ) -> antik::Result<WalkTiming> {
        let ants = self.out.score.len() / self.out_slots.max(1);
        let words = self.out.paths.len() / self.out.score.len().max(1);
        let n = self.out.x.len() / self.out.score.len().max(1);
        let k = active.len() * ants;
        out.paths.clear();
        out.paths.extend_from_slice(&self.out.paths[..k * words]);
        out.x.clear();
        out.x.extend_from_slice(&self.out.x[..k * n]);
        out.score.clear();
        out.score.extend_from_slice(&self.out.score[..k]);
        Ok(WalkTiming::default())
    }
}

fn host_bookkeeping(c: &mut Criterion) {
    let mut g = c.benchmark_group("host_bookkeeping");
    g.sample_size(10);
    for p in [1usize, 100, 10_000] {
        let mut col = colony(p);
        let mut cpu = CpuBackend::new();
        col.prepare(&mut cpu).unwrap();
        col.step(&mut cpu).unwrap();
        let mut replay = Replay {
            out: col.last_walk().clone(),
            out_slots: p,
        };
        g.throughput(Throughput::Elements(p as u64));
        g.bench_with_input(BenchmarkId::from_parameter(p), &p, |b, _| {
            b.iter(|| col.step(&mut replay).unwrap())
        });
    }
    g.finish();
}

/// `solve` end to end (colony with local search in the kernel, host polish) on
/// random reachable PUMA 560 poses: poses per second per backend and batch size.
fn solve(c: &mut Criterion) {
    use antik_core::solve::{SolveOptions, solve_batch};
    let mut backends: Vec<(&str, Box<dyn Kernel>, Vec<usize>)> =
        vec![("cpu", Box::new(CpuBackend::new()), vec![1, 100, 10_000])];
    match GpuBackend::new() {
        Ok(g) => backends.push(("gpu", Box::new(g), vec![1, 100])),
        Err(e) => eprintln!("skipping gpu benches: {e}"),
    }
    let chain = builtin("puma560").unwrap();
    let free = chain.reduce(&[]).unwrap();
    let opts = SolveOptions::new();
    let mut g = c.benchmark_group("solve");
    g.sample_size(10);
    for (name, backend, sizes) in backends.iter_mut() {
        for &n in sizes.iter() {
            let targets = random_targets(&chain, n, 5);
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::new(*name, n), &n, |b, _| {
                b.iter(|| solve_batch(&free, &targets, &opts, backend.as_mut()).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, paper_run, walk_step, host_bookkeeping, solve);
criterion_main!(benches);
