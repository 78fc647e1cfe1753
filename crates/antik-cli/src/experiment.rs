//! The paper's experiment (§3): the Table 2 arm, θ1 = 0 and θ6 = π/2 fixed, the
//! target `T = FK(0, 0, −π/2, 0, π/2, π/2)` (SPEC §1), run over several seeds.

pub use crate::colony::{
    ColonyParams, EncodingKind, FuzzyParams, FuzzyQ, PheromoneModel, Reinforce, Walk,
};

use crate::bench::Device;
use crate::colony::{Colony, StopRule};
use crate::error::Result;
use crate::math::Iso;
use crate::robot::{FreeChain, builtin};
use serde::Serialize;
use std::f64::consts::FRAC_PI_2;
use std::time::Instant;

/// Table 4 of the paper: (iterations, seconds, best error).
pub const PAPER_TABLE4: [(usize, f64, f64); 4] = [
    (100, 0.38, 0.0977),
    (400, 0.82, 0.0921),
    (700, 1.77, 0.0890),
    (1000, 2.42, 0.0890),
];
/// Table 3 of the paper: θ2..θ5 and the error.
pub const PAPER_TABLE3: ([f64; 4], f64) = ([0.0034, -1.5700, 0.0021, 1.5701], 0.0890);

/// The paper's arm with θ1 = 0 and θ6 = π/2 fixed.
pub fn paper_chain() -> Result<FreeChain> {
    builtin("paper")?.reduce(&[(1, 0.0), (6, FRAC_PI_2)])
}

/// The paper's target pose: grasp at P = (3, 0, 47.5).
pub fn paper_target() -> Result<Iso> {
    Ok(builtin("paper")?.fk(&[0.0, 0.0, -FRAC_PI_2, 0.0, FRAC_PI_2, FRAC_PI_2]))
}

/// Statistics over seeds at one iteration.
#[derive(Clone, Debug, Serialize)]
pub struct Checkpoint {
    /// Iteration (1-based).
    pub iteration: usize,
    /// Median over seeds of the best-so-far error.
    pub median: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
    /// Median wall time from the start to this iteration, seconds.
    pub seconds: f64,
}

/// The best run over all seeds.
#[derive(Clone, Debug, Serialize)]
pub struct BestRun {
    /// Its seed.
    pub seed: u64,
    /// θ2..θ5.
    pub theta: Vec<f64>,
    /// Its error `‖A − T‖₁`.
    pub error: f64,
}

/// What `antik paper` reports (SPEC §5).
#[derive(Clone, Debug, Serialize)]
pub struct PaperReport {
    /// Preset name.
    pub preset: String,
    /// Walk semantics.
    pub walk: String,
    /// Backend description.
    pub backend: String,
    /// Number of seeds.
    pub seeds: usize,
    /// Iterations per run.
    pub iterations: usize,
    /// Statistics at the checkpoints.
    pub checkpoints: Vec<Checkpoint>,
    /// The best run.
    pub best: BestRun,
    /// Every run's best-so-far error after every iteration (not in the JSON).
    #[serde(skip)]
    pub curves: Vec<Vec<f64>>,
}

/// Median of a slice (NaN-free).
pub fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// Checkpoint iterations for a run of `max_iter`.
pub fn checkpoint_iterations(max_iter: usize) -> Vec<usize> {
    let mut v: Vec<usize> = [1, 10, 50, 100, 200, 300, 400, 500, 600, 700, 800, 900, 1000]
        .into_iter()
        .filter(|&i| i <= max_iter)
        .collect();
    if v.last() != Some(&max_iter) {
        v.push(max_iter);
    }
    v
}

/// Runs the experiment over `seeds` seeds starting at `first_seed`, one after another
/// (so the times are single-run times).
pub fn run_paper(
    params: &ColonyParams,
    seeds: usize,
    first_seed: u64,
    device: &mut Device,
) -> Result<PaperReport> {
    let info = device.info().to_string();
    let backend = device.backend();
    if seeds == 0 {
        return Err(antik::Error::param("seeds", 0, "need at least one seed"));
    }
    let chain = paper_chain()?;
    let target = paper_target()?;
    let iters = params.max_iter;
    let cps = checkpoint_iterations(iters);
    let mut curves = Vec::new();
    let mut times: Vec<Vec<f64>> = Vec::new();
    let mut best: Option<BestRun> = None;
    for s in 0..seeds {
        let seed = first_seed + s as u64;
        let mut colony = Colony::new(
            params.clone(),
            chain.clone(),
            vec![target],
            seed,
            StopRule::default(),
        )?;
        let mut curve = Vec::with_capacity(iters);
        let mut tcp = Vec::new();
        let mut last_err = f64::INFINITY;
        let start = Instant::now();
        colony.run(backend, |c| {
            let st = &c.states()[0];
            if st.best_iter == c.iteration() {
                last_err = c.best(0).err;
            }
            curve.push(last_err);
            if cps.contains(&c.iteration()) {
                tcp.push(start.elapsed().as_secs_f64());
            }
        })?;
        let b = colony.best(0);
        if best.as_ref().is_none_or(|x| b.err < x.error) {
            best = Some(BestRun {
                seed,
                theta: b.x.clone(),
                error: b.err,
            });
        }
        curves.push(curve);
        times.push(tcp);
    }
    let checkpoints = cps
        .iter()
        .enumerate()
        .map(|(k, &it)| {
            let errs: Vec<f64> = curves.iter().map(|c| c[it - 1]).collect();
            let secs: Vec<f64> = times.iter().map(|t| t[k]).collect();
            Checkpoint {
                iteration: it,
                median: median(&errs),
                min: errs.iter().cloned().fold(f64::INFINITY, f64::min),
                max: errs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
                seconds: median(&secs),
            }
        })
        .collect();
    Ok(PaperReport {
        preset: params.preset.clone(),
        walk: format!("{:?}", params.walk).to_lowercase(),
        backend: info,
        seeds,
        iterations: iters,
        checkpoints,
        best: best.expect("at least one seed"),
        curves,
    })
}
