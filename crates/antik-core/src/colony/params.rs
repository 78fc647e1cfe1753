//! Colony parameters, the paper's defaults (§3.2) and the named presets.

use super::fuzzy::FuzzyParams;
use crate::error::{Error, Result};
use crate::kernel::encoding::{EncodingKind, MAX_DIGITS};
pub use crate::kernel::spec::PheromoneModel;
use serde::Serialize;

/// How the ants of one group walk.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Walk {
    /// One after another; each ant's local updates are seen by the ants after it (§2.3).
    Sequential,
    /// All ants of a group walk on the same pheromone, then all local updates are
    /// applied: what a one-thread-per-ant kernel does.
    Synchronous,
}

crate::named!(Walk, "walk", {
    Sequential => "sequential": "Ants walk one after another (the paper)",
    Synchronous => "synchronous": "All ants of a group walk on the same pheromone",
});

/// Which path the global update (eq. 8) reinforces each iteration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reinforce {
    /// The group's best path (the paper).
    GroupBest,
    /// The best-so-far path (elitist).
    BestSoFar,
}

/// All parameters of one colony.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ColonyParams {
    /// Preset name, for reports.
    pub preset: String,
    /// Global evaporation α (eq. 8), in (0, 1].
    pub alpha: f64,
    /// Local evaporation ρ (eq. 7), in (0, 1].
    pub rho: f64,
    /// Digits per variable, 2..=7.
    pub d: usize,
    /// Ants per group, m ≥ 1.
    pub ants: usize,
    /// Local pheromone amount Tau (eq. 7), > 0.
    pub tau: f64,
    /// Initial pheromone τ0 (not given by the paper), > 0.
    pub tau0: f64,
    /// Max_Iter, ≥ 1.
    pub max_iter: usize,
    /// Walk semantics.
    pub walk: Walk,
    /// Encoding of the variables.
    pub encoding: EncodingKind,
    /// Pheromone placement.
    pub pheromone: PheromoneModel,
    /// What the global update reinforces.
    pub reinforce: Reinforce,
    /// Ants of each group that deposit pheromone, best first (1 = only the group's
    /// best, as the paper; k > 1 = rank-based ant system).
    pub rank: usize,
    /// Whether the local update (eq. 7) is applied.
    pub local_update: bool,
    /// Encode each revolute joint whose axis is parallel to the previous free joint's
    /// relative to it (accumulated angle), with `Range`/`Gray` encodings.
    pub relative: bool,
    /// Whether the global update also evaporates the rest of each reinforced row
    /// (the paper evaporates only the path's own edges).
    pub evaporate_rows: bool,
    /// Bounds `[τmin, τmax]` enforced after every update (MAX–MIN ant system), if any.
    pub bounds: Option<[f64; 2]>,
    /// With bounds: τmin of a variable's most significant digit is `taper·τmin`, of its
    /// least significant `τmin`, geometric in between (1 = the same for all columns).
    pub taper: f64,
    /// Fuzzy controller widths and resolution.
    pub fuzzy: FuzzyParams,
    /// Local-search (Levenberg–Marquardt, f32) steps each ant takes after its walk,
    /// in the kernel: 0 = the paper's pure colony; > 0 = the memetic colony.
    pub local_steps: usize,
    /// Initial damping λ of the local search.
    pub lambda: f64,
    /// The local search of an ant stops once its squared 6-vector error (robot
    /// units², rad²) is below this.
    pub ls_done: f64,
    /// The local search of an ant stops as stalled when, after two or more steps, its
    /// squared error is above `ls_stall` times that of two steps before (while above
    /// 10⁶·`ls_done`): a basin it does not leave. 0 = never.
    pub ls_stall: f64,
    /// With local search: deposit pheromone on the refined point's digits (Lamarckian)
    /// rather than on the walked path.
    pub lamarck: bool,
    /// Lazy ants (with local search): a problem's step uses its ants only up to the
    /// first whose local search converged, so a backend may skip the rest.
    pub lazy: bool,
    /// Learn at all: false keeps the pheromone uniform at τ0 every iteration, which
    /// makes the colony plain random multistart (the ablation's baseline).
    pub learn: bool,
}

impl ColonyParams {
    /// The paper's method, literally: §3.2's parameters, sequential walks, the paper's
    /// encoding and edge pheromone, group-best global update, no bounds; τ0 = 0.01
    /// (= Tau; the paper gives no τ0).
    pub fn paper() -> Self {
        ColonyParams {
            preset: "paper".into(),
            alpha: 0.8,
            rho: 0.8,
            d: 6,
            ants: 20,
            tau: 0.01,
            tau0: 0.01,
            max_iter: 1000,
            walk: Walk::Sequential,
            encoding: EncodingKind::Paper,
            pheromone: PheromoneModel::Edges,
            reinforce: Reinforce::GroupBest,
            rank: 1,
            local_update: true,
            evaporate_rows: false,
            relative: false,
            bounds: None,
            taper: 1.0,
            fuzzy: FuzzyParams::default(),
            local_steps: 0,
            lambda: 1e-3,
            ls_done: 1e-14,
            ls_stall: 0.0,
            lamarck: true,
            lazy: false,
            learn: true,
        }
    }

    /// The paper's method with synchronous walks (what one thread per ant does).
    pub fn paper_sync() -> Self {
        ColonyParams {
            preset: "paper-sync".into(),
            walk: Walk::Synchronous,
            ..Self::paper()
        }
    }

    /// Our best ant-colony-only variant (every departure is listed in the README with
    /// its measured effect).
    pub fn tuned() -> Self {
        ColonyParams {
            preset: "tuned".into(),
            walk: Walk::Synchronous,
            encoding: EncodingKind::Gray,
            pheromone: PheromoneModel::Positional,
            reinforce: Reinforce::GroupBest,
            local_update: false,
            evaporate_rows: true,
            relative: false,
            bounds: Some([0.02, 1.0]),
            taper: 1.0,
            tau0: 1.0,
            ants: 200,
            rank: 10,
            ..Self::paper()
        }
    }

    /// A preset by name: `paper`, `paper-sync` or `tuned`.
    pub fn preset(name: &str) -> Result<Self> {
        match name {
            "paper" => Ok(Self::paper()),
            "paper-sync" => Ok(Self::paper_sync()),
            "tuned" => Ok(Self::tuned()),
            other => Err(Error::param(
                "preset",
                other,
                "expected paper, paper-sync or tuned",
            )),
        }
    }

    /// Checks every parameter's range.
    pub fn validate(&self) -> Result<()> {
        let unit = |name: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 && v <= 1.0 {
                Ok(())
            } else {
                Err(Error::param(name, v, "must be in (0, 1]"))
            }
        };
        unit("alpha", self.alpha)?;
        unit("rho", self.rho)?;
        if !(2..=MAX_DIGITS).contains(&self.d) {
            return Err(Error::param(
                "d",
                self.d,
                format!("digits per variable must be in 2..={MAX_DIGITS}"),
            ));
        }
        if self.ants == 0 || self.ants > 4096 {
            return Err(Error::param(
                "ants",
                self.ants,
                "ants per group (m) must be in 1..=4096",
            ));
        }
        for (name, v) in [("tau", self.tau), ("tau0", self.tau0)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::param(name, v, "must be a positive number"));
            }
        }
        if self.rank == 0 || self.rank > self.ants {
            return Err(Error::param("rank", self.rank, "must be in 1..=ants"));
        }
        if self.max_iter == 0 {
            return Err(Error::param(
                "max-iter",
                self.max_iter,
                "must be at least 1",
            ));
        }
        if let Some([lo, hi]) = self.bounds
            && !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi)
        {
            return Err(Error::param(
                "bounds",
                format!("[{lo}, {hi}]"),
                "need 0 < τmin < τmax",
            ));
        }
        if self.local_steps > 64 {
            return Err(Error::param(
                "local-steps",
                self.local_steps,
                "must be in 0..=64",
            ));
        }
        if !(self.lambda.is_finite() && self.lambda > 0.0 && self.lambda < 1e6) {
            return Err(Error::param("lambda", self.lambda, "must be in (0, 1e6)"));
        }
        if !(self.ls_stall.is_finite() && (0.0..1.0).contains(&self.ls_stall)) {
            return Err(Error::param("ls-stall", self.ls_stall, "must be in [0, 1)"));
        }
        if !(self.taper.is_finite() && self.taper > 0.0 && self.taper <= 1.0) {
            return Err(Error::param("taper", self.taper, "must be in (0, 1]"));
        }
        self.fuzzy.validate()
    }
}
