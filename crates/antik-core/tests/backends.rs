//! One conformance suite for every backend: the CPU backend is the reference, the GPU
//! backend must draw the same digits and agree on F.

use crate::support::{Rng, gpu, random_targets};
use antik_core::colony::{Colony, ColonyParams, StopRule};
use antik_core::kernel::{CpuBackend, Kernel, WalkOutput};
use antik_core::robot::builtin;

/// Relative tolerance on F and err between backends (f32 FK; fused multiply-adds and
/// division differ by an ulp or so between drivers).
const F_TOL: f32 = 2e-5;

fn colony_for(robot: &str, problems: usize, params: ColonyParams) -> Colony {
    let chain = builtin(robot).unwrap();
    let free = chain.reduce(&[]).unwrap();
    let (_, targets) = random_targets(&chain, problems, 42);
    Colony::new(params, free, targets, 7, StopRule::default()).unwrap()
}

/// Random positive pheromone, so the draws are not uniform.
fn random_pheromone(len: usize, seed: u64) -> Vec<f32> {
    let mut r = Rng(seed);
    (0..len)
        .map(|_| (0.01 + r.f64() * r.f64()) as f32)
        .collect()
}

fn walk(
    backend: &mut dyn Kernel,
    colony: &Colony,
    pher: &[f32],
    active: &[u32],
    it: u32,
) -> WalkOutput {
    backend.prepare(colony.spec().clone()).unwrap();
    let mut out = WalkOutput::default();
    backend.walk(pher, active, it, &mut out).unwrap();
    out
}

fn assert_same(a: &WalkOutput, b: &WalkOutput, what: &str) {
    assert_eq!(a.paths, b.paths, "{what}: digit paths differ");
    for (i, (x, y)) in a.score.iter().zip(&b.score).enumerate() {
        for (name, u, v) in [("F", x.f, y.f), ("err", x.err, y.err)] {
            assert!(
                (u - v).abs() <= F_TOL * u.abs().max(1.0),
                "{what}: {name} of ant {i}: {u} vs {v}"
            );
        }
    }
}

/// The memetic colony of `antik solve` (local search in the kernel).
fn memetic() -> ColonyParams {
    antik_core::solve::SolveOptions::new().colony
}

#[test]
fn cpu_walk_is_deterministic_and_reads_the_pheromone() {
    let c = colony_for("puma560", 5, ColonyParams::tuned());
    let len = c.spec().table_len() * 5;
    let pher = random_pheromone(len, 1);
    let active: Vec<u32> = (0..5).collect();
    let a = walk(&mut CpuBackend::new(), &c, &pher, &active, 3);
    let b = walk(&mut CpuBackend::new(), &c, &pher, &active, 3);
    assert_same(&a, &b, "cpu vs cpu");
    let other = walk(
        &mut CpuBackend::new(),
        &c,
        &random_pheromone(len, 2),
        &active,
        3,
    );
    assert_ne!(
        a.paths, other.paths,
        "different pheromone must change the draws"
    );
    let later = walk(&mut CpuBackend::new(), &c, &pher, &active, 4);
    assert_ne!(
        a.paths, later.paths,
        "a different iteration must change the draws"
    );
}

#[test]
fn gpu_matches_cpu_on_the_first_iteration() {
    let Some(mut g) = gpu() else { return };
    for robot in ["paper", "puma560", "stanford", "panda"] {
        for (problems, params) in [
            (1, ColonyParams::paper_sync()),
            (7, ColonyParams::tuned()),
            (100, ColonyParams::tuned()),
        ] {
            let c = colony_for(robot, problems, params);
            let pher = random_pheromone(c.spec().table_len() * problems, problems as u64);
            // Every other problem active, to exercise the slot mapping.
            let active: Vec<u32> = (0..problems as u32)
                .filter(|p| problems == 1 || p % 2 == 0)
                .collect();
            let cpu = walk(&mut CpuBackend::new(), &c, &pher, &active, 1);
            let gpu = walk(&mut g, &c, &pher, &active, 1);
            assert_same(&cpu, &gpu, &format!("{robot}, P = {problems}"));
        }
    }
}

#[test]
fn chunked_gpu_dispatches_match_the_cpu() {
    let Some(mut g) = gpu() else { return };
    g.set_max_chunk(3);
    let c = colony_for("puma560", 10, ColonyParams::tuned());
    let pher = random_pheromone(c.spec().table_len() * 10, 3);
    let active: Vec<u32> = vec![0, 1, 2, 4, 5, 7, 8, 9];
    let cpu = walk(&mut CpuBackend::new(), &c, &pher, &active, 2);
    let gpu = walk(&mut g, &c, &pher, &active, 2);
    assert_same(&cpu, &gpu, "chunks of 3");
}

/// Runs the same small batch on both backends to the end and compares.
fn run_both(
    robot: &str,
    params: ColonyParams,
    g: &mut dyn Kernel,
) -> (Colony, Colony, Option<usize>) {
    let mut a = colony_for(robot, 3, params.clone());
    let mut b = colony_for(robot, 3, params);
    let mut cpu = CpuBackend::new();
    a.prepare(&mut cpu).unwrap();
    b.prepare(g).unwrap();
    let mut diverged = None;
    while !a.done() {
        a.step(&mut cpu).unwrap();
        b.step(g).unwrap();
        if diverged.is_none() && a.last_walk().paths != b.last_walk().paths {
            diverged = Some(a.iteration());
        }
    }
    (a, b, diverged)
}

#[test]
fn gpu_and_cpu_reach_the_same_solutions() {
    let Some(mut g) = gpu() else { return };
    for (robot, params) in [
        ("paper", ColonyParams::paper_sync()),
        (
            "puma560",
            ColonyParams {
                relative: false,
                ..ColonyParams::tuned()
            },
        ),
    ] {
        let params = ColonyParams {
            max_iter: 300,
            ..params
        };
        let (a, b, diverged) = run_both(robot, params, &mut g);
        assert_eq!(diverged, None, "{robot}: walks diverged");
        for p in 0..3 {
            let (x, y) = (a.best(p), b.best(p));
            assert_eq!(x.digits, y.digits, "{robot} problem {p}");
            assert!((x.err - y.err).abs() < 1e-12);
        }
    }
}

#[test]
fn interleaved_lanes_equal_single_ant_walks() {
    use antik_core::kernel::rng::ant_key;
    use antik_core::kernel::walk::{walk_ant, walk_ants};
    for params in [
        ColonyParams::paper_sync(),
        ColonyParams::tuned(),
        ColonyParams {
            relative: true,
            ..ColonyParams::tuned()
        },
        memetic(),
    ] {
        let c = colony_for("panda", 2, params);
        let spec = c.spec();
        let pher = random_pheromone(spec.table_len() * 2, 9);
        let words = spec.words();
        for p in 0..2usize {
            let table = &pher[p * spec.table_len()..(p + 1) * spec.table_len()];
            let keys = [0u32, 1, 2, 3].map(|a| ant_key(spec.seed, p as u32, 5, a));
            let n = spec.n();
            let mut paths = vec![0u32; 4 * words];
            let mut xs = vec![0.0f32; 4 * n];
            let mut res = [antik_core::kernel::spec::AntScore::default(); 4];
            walk_ants::<4>(
                spec,
                table,
                &spec.targets[p],
                keys,
                &mut paths,
                &mut xs,
                &mut res,
            );
            for l in 0..4 {
                let mut one = vec![0u32; words];
                let mut x = vec![0.0f32; n];
                let r = walk_ant(spec, table, &spec.targets[p], keys[l], &mut one, &mut x);
                assert_eq!(&paths[l * words..(l + 1) * words], &one[..]);
                assert_eq!(res[l].f.to_bits(), r.f.to_bits());
                assert_eq!(res[l].err.to_bits(), r.err.to_bits());
                assert_eq!(&xs[l * n..(l + 1) * n], &x[..]);
            }
        }
    }
}

#[test]
fn gpu_local_search_matches_cpu() {
    let Some(mut g) = gpu() else { return };
    for robot in ["puma560", "panda", "stanford", "paper"] {
        let problems = 40;
        let c = colony_for(robot, problems, memetic());
        let pher = random_pheromone(c.spec().table_len() * problems, 11);
        let active: Vec<u32> = (0..problems as u32).collect();
        let cpu = walk(&mut CpuBackend::new(), &c, &pher, &active, 1);
        let gpu = walk(&mut g, &c, &pher, &active, 1);
        // The walks are the same digits; the local search then runs in each
        // backend's f32 and may part where an accept/reject decision is a near tie.
        assert_eq!(cpu.paths, gpu.paths, "{robot}: walked digits differ");
        let n = c.spec().n();
        let ls_done = c.spec().ls_done.max(1e-10);
        let (mut both, mut same_hit, mut close) = (0, 0, 0);
        for (a, (s, t)) in cpu.score.iter().zip(&gpu.score).enumerate() {
            let (hs, ht) = (
                s.pos * s.pos + s.rot * s.rot < ls_done,
                t.pos * t.pos + t.rot * t.rot < ls_done,
            );
            same_hit += (hs == ht) as usize;
            if hs && ht {
                both += 1;
                let dx = (0..n)
                    .map(|k| (cpu.x[a * n + k] - gpu.x[a * n + k]).abs())
                    .fold(0.0f32, f32::max);
                close += (dx < 1e-3) as usize;
            }
        }
        let ants = cpu.score.len();
        assert!(
            same_hit * 100 >= ants * 95,
            "{robot}: converged flags agree for {same_hit}/{ants} ants"
        );
        assert!(both > 0, "{robot}: some ants converge on both");
        // A redundant arm's solutions form a continuum (and the paper's arm, with
        // joints 2–4 parallel and θ1, θ6 free, has continua too): two runs that part
        // by an ulp may converge to different points of it, so there only the flags
        // are compared.
        if robot == "puma560" || robot == "stanford" {
            assert!(
                close * 100 >= both * 95,
                "{robot}: refined joints within f32 tolerance for {close}/{both}"
            );
        }
    }
}

#[test]
fn lazy_ants_equal_full_walks_on_the_ants_that_count() {
    let mut params = memetic();
    params.ls_done = 1e-12;
    let full = colony_for("ur5", 12, params.clone());
    params.lazy = true;
    let lazy = colony_for("ur5", 12, params);
    let pher = random_pheromone(full.spec().table_len() * 12, 5);
    let active: Vec<u32> = (0..12).collect();
    let a = walk(&mut CpuBackend::new(), &full, &pher, &active, 1);
    let b = walk(&mut CpuBackend::new(), &lazy, &pher, &active, 1);
    let (m, n, w) = (full.spec().ants, full.spec().n(), full.spec().words());
    let mut skipped = 0;
    for s in 0..12 {
        let v = lazy.spec().valid_ants(&b.score[s * m..(s + 1) * m]);
        assert_eq!(v, lazy.spec().valid_ants(&a.score[s * m..(s + 1) * m]));
        assert_eq!(a.score[s * m..s * m + v], b.score[s * m..s * m + v]);
        assert_eq!(
            a.x[s * m * n..(s * m + v) * n],
            b.x[s * m * n..(s * m + v) * n]
        );
        assert_eq!(
            a.paths[s * m * w..(s * m + v) * w],
            b.paths[s * m * w..(s * m + v) * w]
        );
        skipped += m - v;
    }
    assert!(skipped > 0, "some ants were skipped");
}

#[test]
fn gpu_and_cpu_solve_the_same_poses() {
    let Some(mut g) = gpu() else { return };
    use antik_core::solve::{SolveOptions, solve_batch};
    for robot in ["puma560", "panda"] {
        let chain = builtin(robot).unwrap();
        let free = chain.reduce(&[]).unwrap();
        let (_, targets) = random_targets(&chain, 30, 8);
        let opts = SolveOptions::new();
        let a = solve_batch(&free, &targets, &opts, &mut CpuBackend::new()).unwrap();
        let b = solve_batch(&free, &targets, &opts, &mut g).unwrap();
        for (p, (x, y)) in a.iter().zip(&b).enumerate() {
            assert_eq!(x.converged(), y.converged(), "{robot} pose {p}");
            assert!(x.converged(), "{robot} pose {p}");
        }
    }
}

#[test]
fn cpu_lane_pool_equals_one_ant_at_a_time() {
    // The CPU backend's memetic walk hands the ants of many problems to a pool of
    // lanes that refill as searches end; every ant must come out exactly as when it
    // is walked and searched alone.
    use antik_core::kernel::rng::ant_key;
    use antik_core::kernel::walk::walk_ant;
    // Whole poses, and a partial pose (the local search's masked system and swing).
    let partial =
        antik_core::pose_error::Tolerance::Axes([1e-5, 1e-5, 1e-5, 1e-4, 1e-4, f64::INFINITY]);
    for (robot, tol) in [
        ("puma560", None),
        ("panda", None),
        ("stanford", None),
        ("ur5", Some(partial)),
    ] {
        let problems = 37;
        let mut c = colony_for(robot, problems, memetic());
        if let Some(t) = &tol {
            c = c.with_tolerance(t);
        }
        let spec = c.spec();
        let pher = random_pheromone(spec.table_len() * problems, 3);
        let active: Vec<u32> = (0..problems as u32).filter(|p| p % 5 != 2).collect();
        // 8 AVX2 lanes where the processor has them, and 4 at the default target.
        for (lanes, mut cpu) in [
            ("wide", CpuBackend::new()),
            ("narrow", CpuBackend::narrow()),
        ] {
            let out = walk(&mut cpu, &c, &pher, &active, 4);
            check(robot, lanes, spec, &pher, &active, &out);
        }
    }
    fn check(
        robot: &str,
        lanes: &str,
        spec: &antik_core::kernel::spec::WalkSpec,
        pher: &[f32],
        active: &[u32],
        out: &antik_core::kernel::WalkOutput,
    ) {
        let (m, n, w, e) = (spec.ants, spec.n(), spec.words(), spec.table_len());
        for (s, &p) in active.iter().enumerate() {
            let table = &pher[p as usize * e..(p as usize + 1) * e];
            for a in 0..m {
                let i = s * m + a;
                let key = ant_key(spec.seed, spec.keys[p as usize], 4, a as u32);
                let (mut path, mut x) = (vec![0u32; w], vec![0.0f32; n]);
                let r = walk_ant(
                    spec,
                    table,
                    &spec.targets[p as usize],
                    key,
                    &mut path,
                    &mut x,
                );
                assert_eq!(
                    out.paths[i * w..(i + 1) * w],
                    path[..],
                    "{robot} {lanes} slot {s} ant {a}"
                );
                assert_eq!(
                    out.x[i * n..(i + 1) * n],
                    x[..],
                    "{robot} {lanes} slot {s} ant {a}"
                );
                assert_eq!(out.score[i], r, "{robot} {lanes} slot {s} ant {a}");
            }
        }
    }
}

/// A colony over `robot` whose kernel sees the world of the bundled sphere and
/// world files (`world` empty: self-collision only).
fn colony_in_world(
    robot: &str,
    world: &str,
    problems: usize,
    params: ColonyParams,
) -> (Colony, antik_core::collision::Model) {
    let chain = builtin(robot).unwrap();
    let text = std::fs::read_to_string(crate::support::repo(&format!(
        "data/robots/{robot}_spheres.yml"
    )))
    .unwrap();
    let mut model = antik_core::collision::parse_spheres(&text, "s.yml", &chain).unwrap();
    if !world.is_empty() {
        model.world = antik_core::collision::parse_world(
            &std::fs::read_to_string(crate::support::repo(&format!("data/worlds/{world}.yml")))
                .unwrap(),
            "w.yml",
        )
        .unwrap();
    }
    let free = chain.reduce(&[]).unwrap();
    let (_, targets) = random_targets(&chain, problems, 42);
    let colony = Colony::new(params, free, targets, 7, StopRule::default())
        .unwrap()
        .with_world(Some(&model), 0.01);
    (colony, model)
}

#[test]
fn the_kernels_world_penalty_is_the_f64_penetration() {
    use antik_core::kernel::world::penalty32;
    for (robot, world) in [("ur5", "ten_boxes"), ("panda", "cubby")] {
        let (colony, model) = colony_in_world(robot, world, 1, memetic());
        let spec = colony.spec();
        let w = spec.world.as_deref().expect("a world in the kernel");
        let chain = builtin(robot).unwrap();
        let mut rng = Rng(3);
        let (mut deep, mut clear) = (0, 0);
        for _ in 0..400 {
            let q = antik_core::robot::chain::random_q(&chain, &mut rng);
            let x: Vec<f32> = q.iter().map(|&v| v as f32).collect();
            // By the f64 model: Σ over moving spheres and obstacles of max(0, r − d).
            let c = model.centers(&chain, &q);
            let mut want = 0.0;
            for (s, p) in model.spheres.iter().zip(&c) {
                if !model.fixed[s.link] {
                    for (_, o) in &model.world {
                        want += (s.radius - o.distance(*p)).max(0.0);
                    }
                }
            }
            // ... and the self pairs whose distance a joint changes.
            for &(i, j) in &model.pairs {
                let (a, b) = (&model.spheres[i as usize], &model.spheres[j as usize]);
                if chain.links[a.link].joint != chain.links[b.link].joint {
                    let (ci, cj) = (c[i as usize], c[j as usize]);
                    let d = ((ci[0] - cj[0]).powi(2)
                        + (ci[1] - cj[1]).powi(2)
                        + (ci[2] - cj[2]).powi(2))
                    .sqrt();
                    let reach = a.radius + b.radius + model.buffers[a.link] + model.buffers[b.link];
                    want += (reach - d).max(0.0);
                }
            }
            let got = penalty32(spec, w, &x) as f64;
            assert!(
                (got - want).abs() <= 1e-4 * (1.0 + want),
                "{robot}: {got} vs {want} at {q:?}"
            );
            if want > 0.0 { deep += 1 } else { clear += 1 }
        }
        assert!(
            deep > 20 && clear > 20,
            "{robot}: {deep} colliding, {clear} clear"
        );
    }
}

#[test]
fn gpu_world_penalty_matches_cpu() {
    let Some(mut g) = gpu() else { return };
    // The pure colony's ants end where they walked (the same point on both); the
    // memetic colony's after a local search that may part by an ulp (a redundant
    // arm's more often), so there only the ants that end together are compared.
    // Ants near a collision take every step (the margin's penalty keeps their cost
    // above the goal) and part more often the more steps they take: 8 steps here.
    let mut short = memetic();
    short.local_steps = 8;
    for (robot, world, params) in [
        ("ur5", "ten_boxes", short),
        ("ur5", "table_boxes", ColonyParams::tuned()),
        ("panda", "cubby", ColonyParams::tuned()),
        ("panda", "", ColonyParams::tuned()),
    ] {
        let problems = 30;
        let (c, _) = colony_in_world(robot, world, problems, params);
        let pher = random_pheromone(c.spec().table_len() * problems, 4);
        let active: Vec<u32> = (0..problems as u32).collect();
        let cpu = walk(&mut CpuBackend::new(), &c, &pher, &active, 1);
        let gpu = walk(&mut g, &c, &pher, &active, 1);
        assert_eq!(cpu.paths, gpu.paths, "{robot}: walked digits differ");
        // Where both backends' ants end at the same point, their penalties (in F and
        // the position error) agree; and some ants collide.
        let n = c.spec().n();
        let (mut same, mut paid) = (0, 0);
        for (a, (s, t)) in cpu.score.iter().zip(&gpu.score).enumerate() {
            let dx = (0..n)
                .map(|k| (cpu.x[a * n + k] - gpu.x[a * n + k]).abs())
                .fold(0.0f32, f32::max);
            if dx < 1e-5 {
                same += 1;
                assert!(
                    (s.f - t.f).abs() <= 1e-4 * s.f.abs().max(1.0),
                    "{robot} ant {a}: F {} vs {}",
                    s.f,
                    t.f
                );
                assert!(
                    (s.pos - t.pos).abs() <= 1e-4 * s.pos.abs().max(1.0),
                    "{robot} ant {a}: pos {} vs {}",
                    s.pos,
                    t.pos
                );
                let w = c.spec().world.as_deref().unwrap();
                paid +=
                    (antik_core::kernel::world::penalty32(c.spec(), w, &cpu.x[a * n..(a + 1) * n])
                        > 0.0) as usize;
            }
        }
        assert!(
            same * 2 >= cpu.score.len(),
            "{robot}: {same} of {} ants at the same point",
            cpu.score.len()
        );
        assert!(paid > 0, "{robot}: no ant paid a penalty");
    }
}

/// The self-collision pairs in the kernel (`antik_core::kernel::world`).
mod self_pairs {
    use super::random_targets;
    use antik_core::collision::Model;
    use antik_core::colony::{Colony, ColonyParams, StopRule};
    use antik_core::kernel::spec::{KernelWorld, WalkSpec};
    use antik_core::kernel::world::{PenaltyRows, penalty32};
    use antik_core::robot::chain::apply_motion32;
    use antik_core::robot::{JointKind, MAX_VARS, builtin};

    /// A joint vector uniform within `chain`'s limits from the state `s` (a small
    /// linear congruential generator).
    fn random_q(chain: &antik_core::robot::Chain, s: &mut u64) -> Vec<f64> {
        chain
            .joints
            .iter()
            .map(|j| {
                *s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (*s >> 11) as f64 / (1u64 << 53) as f64;
                j.limits[0] + (j.limits[1] - j.limits[0]) * u
            })
            .collect()
    }

    /// The Panda's bundled sphere model (self pairs only) in a colony's kernel with
    /// the margin `margin`.
    fn panda_kernel(margin: f64) -> (std::sync::Arc<WalkSpec>, antik_core::robot::Chain, Model) {
        let chain = builtin("panda").unwrap();
        let text =
            std::fs::read_to_string(crate::support::repo("data/robots/panda_spheres.yml")).unwrap();
        let model = antik_core::collision::parse_spheres(&text, "s.yml", &chain).unwrap();
        let free = chain.reduce(&[]).unwrap();
        let (_, targets) = random_targets(&chain, 1, 42);
        let c = Colony::new(ColonyParams::tuned(), free, targets, 1, StopRule::default())
            .unwrap()
            .with_world(Some(&model), margin);
        (c.spec().clone(), chain, model)
    }

    /// The self pairs' rows at `x` (the FK pass of the local search).
    fn pair_rows(spec: &WalkSpec, w: &KernelWorld, x: &[f32]) -> PenaltyRows {
        let mut t = spec.fixed32[0];
        let (mut z, mut p, mut frames) = (
            [[0.0f32; 3]; MAX_VARS],
            [[0.0f32; 3]; MAX_VARS],
            [t; MAX_VARS],
        );
        for k in 0..spec.n() {
            z[k] = [t.m[0][2], t.m[1][2], t.m[2][2]];
            p[k] = [t.m[0][3], t.m[1][3], t.m[2][3]];
            apply_motion32(&mut t, spec.kinds[k], x[k]);
            frames[k] = t;
            t = t.mul(&spec.fixed32[k + 1]);
        }
        let mut r = PenaltyRows::ZERO;
        r.add_pairs(
            w,
            |k| frames[k],
            |v| z[v],
            |v| p[v],
            |v| spec.kinds[v] == JointKind::Revolute,
        );
        r
    }

    #[test]
    fn self_pairs_penalty_is_the_f64_penetration_and_the_bounds_skip_none() {
        let (spec, chain, model) = panda_kernel(0.01);
        let w = spec.world.as_deref().expect("self pairs in the kernel");
        assert!(w.shapes.is_empty() && !w.links.is_empty());
        let mut rng = 5u64;
        let mut deep = 0;
        for _ in 0..2000 {
            let q = random_q(&chain, &mut rng);
            let x: Vec<f32> = q.iter().map(|&v| v as f32).collect();
            // By the f64 model: every checked pair whose distance a joint changes.
            let c = model.centers(&chain, &q);
            let mut want = 0.0;
            for &(i, j) in &model.pairs {
                let (a, b) = (&model.spheres[i as usize], &model.spheres[j as usize]);
                if chain.links[a.link].joint == chain.links[b.link].joint {
                    continue;
                }
                let (ci, cj) = (c[i as usize], c[j as usize]);
                let d =
                    ((ci[0] - cj[0]).powi(2) + (ci[1] - cj[1]).powi(2) + (ci[2] - cj[2]).powi(2))
                        .sqrt();
                want += (a.radius + b.radius + model.buffers[a.link] + model.buffers[b.link] - d)
                    .max(0.0);
            }
            let got = penalty32(&spec, w, &x) as f64;
            assert!(
                (got - want).abs() <= 1e-4 * (1.0 + want),
                "{got} vs {want} at {q:?}"
            );
            deep += (want > 0.0) as usize;
        }
        assert!(deep > 20, "only {deep} of 2000 configurations self-collide");
    }

    #[test]
    fn self_pairs_rows_are_the_gradient_of_their_cost() {
        // Σ depth² over the pairs inside the margin: its gradient is −2·Jᵀe.
        let (spec, chain, _) = panda_kernel(0.05);
        let w = spec.world.as_deref().unwrap();
        let mut rng = 9u64;
        let mut checked = 0;
        for _ in 0..1000 {
            let x: Vec<f32> = random_q(&chain, &mut rng)
                .iter()
                .map(|&v| v as f32)
                .collect();
            let r = pair_rows(&spec, w, &x);
            if r.cost < 1e-5 {
                continue;
            }
            for v in 0..spec.n() {
                let h = 1e-3f32;
                let (mut a, mut b) = (x.clone(), x.clone());
                a[v] += h;
                b[v] -= h;
                let fd = (pair_rows(&spec, w, &a).cost - pair_rows(&spec, w, &b).cost) / (2.0 * h);
                let g = -2.0 * r.g[v];
                assert!(
                    (fd - g).abs() <= 0.05 * g.abs().max(fd.abs()) + 2e-3,
                    "variable {v}: {fd} by differences, {g} by the rows, at {x:?}"
                );
            }
            checked += 1;
        }
        assert!(
            checked > 10,
            "only {checked} configurations inside the margin"
        );
    }
}
