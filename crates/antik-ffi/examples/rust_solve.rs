//! The Rust side of scripts/ffi_tables.sh: the batch solve of a pose file through
//! `antik::Solver` with the C ABI's default options (CPU backend), the median of
//! REPEATS runs, in poses/s, as `tests/c/bench.c solve` times `antik_solve`.
//! Usage: cargo run --release -p antik-ffi --example rust_solve -- POSES.csv REPEATS

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (path, repeats) = (&args[1], args[2].parse::<usize>().unwrap());
    let records = antik::io::poses::read_poses(path.as_ref()).unwrap();
    let targets: Vec<glam::DAffine3> = records.iter().map(|r| r.pose.clone().unwrap()).collect();
    let robot = antik::Robot::builtin("puma560").unwrap();
    let solver = antik::Solver::builder(&robot)
        .backend(antik::Backend::Cpu)
        .build()
        .unwrap();
    let mut times = Vec::new();
    let mut ok = 0;
    for _ in 0..repeats {
        let t0 = std::time::Instant::now();
        let out = solver.solve(&targets).unwrap();
        times.push(t0.elapsed().as_secs_f64());
        ok = out.iter().filter(|o| o.converged()).count();
    }
    times.sort_by(f64::total_cmp);
    let t = times[repeats / 2];
    println!(
        "rust solve: {} poses, {ok} converged, median {t:.4} s, {:.0} poses/s",
        targets.len(),
        targets.len() as f64 / t
    );
}
