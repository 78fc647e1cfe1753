//! Options shared by the subcommands.

use antik::colony::{ColonyParams, EncodingKind, PheromoneModel, Reinforce, Walk};
use antik::kernel::{self, Backend, BackendChoice};
use clap::{Args, ValueEnum};

/// Backend on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// The rayon CPU backend.
    Cpu,
    /// The wgpu/WGSL backend; an error when no adapter exists.
    Gpu,
    /// A hardware GPU adapter if wgpu finds one, else the CPU.
    Auto,
}

impl From<BackendArg> for BackendChoice {
    fn from(b: BackendArg) -> Self {
        match b {
            BackendArg::Cpu => BackendChoice::Cpu,
            BackendArg::Gpu => BackendChoice::Gpu,
            BackendArg::Auto => BackendChoice::Auto,
        }
    }
}

/// Refinement on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RefineArg {
    /// The colony alone (its ants' own points, f32).
    None,
    /// Levenberg–Marquardt in f64 from the colony's best ants.
    Lm,
}

/// Where the ants start, on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum StartsArg {
    /// The colony: the pheromone learns from the refined ants across iterations.
    Colony,
    /// Random multistart: the same kernel with the pheromone uniform every iteration.
    Random,
}

/// Walk semantics on the command line.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum WalkArg {
    /// Ants walk one after another (the paper).
    Sequential,
    /// All ants of a group walk on the same pheromone.
    Synchronous,
}

/// Encoding on the command line.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum EncodingArg {
    /// The paper's sign digit + decimals.
    Paper,
    /// Digits mapped onto the joint limits.
    Range,
    /// As range, as a reflected decimal Gray code.
    Gray,
}

/// Colony parameters: a preset and overrides.
#[derive(Args, Debug, Clone)]
pub struct ColonyArgs {
    /// Preset: `paper` (the paper's method literally), `paper-sync` (the same with
    /// synchronous walks) or `tuned` (our best ant-colony-only variant). Default:
    /// `paper` for `antik paper`, `tuned` for `antik bench`.
    #[arg(long)]
    pub preset: Option<String>,
    /// Max_Iter.
    #[arg(long)]
    pub iterations: Option<usize>,
    /// Ants per group (m).
    #[arg(long)]
    pub ants: Option<usize>,
    /// Digits per variable (d).
    #[arg(long)]
    pub digits: Option<usize>,
    /// Global evaporation α.
    #[arg(long)]
    pub alpha: Option<f64>,
    /// Local evaporation ρ.
    #[arg(long)]
    pub rho: Option<f64>,
    /// Local pheromone amount Tau.
    #[arg(long)]
    pub tau: Option<f64>,
    /// Initial pheromone τ0.
    #[arg(long)]
    pub tau0: Option<f64>,
    /// Walk semantics.
    #[arg(long, value_enum)]
    pub walk: Option<WalkArg>,
    /// Encoding.
    #[arg(long, value_enum)]
    pub encoding: Option<EncodingArg>,
    /// Positional pheromone (one value per column and digit) instead of edges.
    #[arg(long)]
    pub positional: Option<bool>,
    /// Reinforce the best-so-far path instead of the group's best.
    #[arg(long)]
    pub elitist: Option<bool>,
    /// Ants per group that deposit pheromone (rank-based; 1 = the paper).
    #[arg(long)]
    pub rank: Option<usize>,
    /// Apply the local update (eq. 7).
    #[arg(long)]
    pub local_update: Option<bool>,
    /// Encode parallel revolute joints relative to the previous one.
    #[arg(long)]
    pub relative: Option<bool>,
    /// Evaporate whole rows in the global update.
    #[arg(long)]
    pub evaporate_rows: Option<bool>,
    /// Pheromone bounds `MIN,MAX`, or `none`.
    #[arg(long)]
    pub bounds: Option<String>,
    /// τmin of a variable's most significant digit relative to its least significant.
    #[arg(long)]
    pub taper: Option<f64>,
    /// Local-search (f32 LM) steps of every ant in the kernel (0 = the pure colony).
    #[arg(long)]
    pub local_steps: Option<usize>,
    /// σ of the fuzzy NC terms, as a fraction of Max_Iter.
    #[arg(long)]
    pub nc_sigma: Option<f64>,
    /// σ of the fuzzy F terms, as a fraction of n+1.
    #[arg(long)]
    pub f_sigma: Option<f64>,
    /// σ of the fuzzy Q terms.
    #[arg(long)]
    pub q_sigma: Option<f64>,
}

impl ColonyArgs {
    /// The preset (or `default` when none is given) with the overrides applied, validated.
    pub fn params(&self, default: &str) -> anyhow::Result<ColonyParams> {
        let mut p = ColonyParams::preset(self.preset.as_deref().unwrap_or(default))?;
        let mut changed = false;
        macro_rules! set {
            ($field:ident, $val:expr) => {
                if let Some(v) = $val {
                    p.$field = v;
                    changed = true;
                }
            };
        }
        set!(max_iter, self.iterations);
        set!(ants, self.ants);
        set!(d, self.digits);
        set!(alpha, self.alpha);
        set!(rho, self.rho);
        set!(tau, self.tau);
        set!(tau0, self.tau0);
        set!(
            walk,
            self.walk.map(|w| match w {
                WalkArg::Sequential => Walk::Sequential,
                WalkArg::Synchronous => Walk::Synchronous,
            })
        );
        set!(
            encoding,
            self.encoding.map(|e| match e {
                EncodingArg::Paper => EncodingKind::Paper,
                EncodingArg::Range => EncodingKind::Range,
                EncodingArg::Gray => EncodingKind::Gray,
            })
        );
        set!(
            pheromone,
            self.positional.map(|b| if b {
                PheromoneModel::Positional
            } else {
                PheromoneModel::Edges
            })
        );
        set!(
            reinforce,
            self.elitist.map(|b| if b {
                Reinforce::BestSoFar
            } else {
                Reinforce::GroupBest
            })
        );
        set!(local_update, self.local_update);
        set!(rank, self.rank);
        set!(evaporate_rows, self.evaporate_rows);
        set!(relative, self.relative);
        set!(taper, self.taper);
        set!(local_steps, self.local_steps);
        if let Some(b) = &self.bounds {
            p.bounds = if b == "none" {
                None
            } else {
                let parts: Vec<&str> = b.split(',').collect();
                let parse = |s: &str| {
                    s.trim()
                        .parse::<f64>()
                        .map_err(|_| antik::Error::param("bounds", b, "expected MIN,MAX or none"))
                };
                if parts.len() != 2 {
                    return Err(antik::Error::param("bounds", b, "expected MIN,MAX or none").into());
                }
                Some([parse(parts[0])?, parse(parts[1])?])
            };
            changed = true;
        }
        if let Some(v) = self.nc_sigma {
            p.fuzzy.nc_sigma = v;
            changed = true;
        }
        if let Some(v) = self.f_sigma {
            p.fuzzy.f_sigma = v;
            changed = true;
        }
        if let Some(v) = self.q_sigma {
            p.fuzzy.q_sigma = v;
            changed = true;
        }
        if changed {
            p.preset = format!("{}+overrides", p.preset);
        }
        p.validate()?;
        Ok(p)
    }
}

/// Creates the backend and says on stderr which one it is.
pub fn make_backend(choice: BackendArg, quiet: bool) -> anyhow::Result<Box<dyn Backend>> {
    let b = kernel::create(choice.into())?;
    if !quiet {
        eprintln!("antik: using {}", b.info());
    }
    Ok(b)
}

/// Options of every command that solves poses.
#[derive(Args, Debug, Clone)]
pub struct SolveArgs {
    /// Position tolerance (robot units).
    #[arg(long, default_value_t = 1e-5)]
    pub pos_tol: f64,
    /// Rotation tolerance (rad).
    #[arg(long, default_value_t = 1e-4)]
    pub rot_tol: f64,
    /// Per-axis tolerances in the target's frame instead of --pos-tol/--rot-tol:
    /// `x,y,z,rx,ry,rz` (robot units, then rad), each |error| within its own; `inf`
    /// leaves an axis free (a partial pose, as TRAC-IK's bounds). pos_err/rot_err
    /// then report the constrained components.
    #[arg(long, value_name = "X,Y,Z,RX,RY,RZ", allow_hyphen_values = true)]
    pub tol: Option<String>,
    /// Position only: the orientation is free (`--tol P,P,P,inf,inf,inf` with P =
    /// --pos-tol).
    #[arg(long, conflicts_with = "tol")]
    pub position_only: bool,
    /// Most colony iterations per pose.
    #[arg(long, default_value_t = 64)]
    pub max_iter: usize,
    /// Ants per pose and iteration.
    #[arg(long, default_value_t = 8)]
    pub ants: usize,
    /// Distinct solutions per pose: a number, or `all` (every distinct solution found
    /// within the budget, up to 64).
    #[arg(long, default_value = "1", value_parser = parse_solutions)]
    pub solutions: usize,
    /// Local refinement after the colony.
    #[arg(long, value_enum, default_value = "lm")]
    pub refine: RefineArg,
    /// Joint-space distance below which two solutions count as one (rad; units for prismatic joints).
    #[arg(long, default_value_t = 1e-3)]
    pub distinct: f64,
    /// Seed of the colony.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Where the ants start: `colony` (the pheromone learns from the refined ants) or
    /// `random` (the same kernel with uniform pheromone every iteration: random
    /// multistart with the same local search).
    #[arg(long, value_enum, default_value = "colony")]
    pub starts: StartsArg,
    /// f32 Levenberg–Marquardt steps of every ant in the kernel (0 = the pure colony).
    #[arg(long, default_value_t = 16)]
    pub local_steps: usize,
    /// An ant's local search stops as stalled when, after two steps or more, its
    /// squared error is above this times that of two steps before (0 = never).
    #[arg(long, default_value_t = 0.9)]
    pub ls_stall: f64,
    /// Deposit pheromone on the refined points' digits (Lamarckian) rather than on
    /// the walked paths.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub lamarck: bool,
    /// Digits per joint of the colony's encoding.
    #[arg(long, default_value_t = 4)]
    pub digits: usize,
    /// Candidates polished in f64 per pose and iteration (per wanted solution).
    #[arg(long, default_value_t = 2)]
    pub polish: usize,
    /// With `--solutions K > 1`: stop a pose that has a solution after this many
    /// colony iterations in a row without a new one [default: 3, or 8 with
    /// `--solutions all`].
    #[arg(long)]
    pub patience: Option<usize>,
    /// With `--solutions K > 1` (and `--prefer closest` where the seed fails): branch
    /// hops (every new solution seeds an f64 LM run per revolute joint turned by π,
    /// and per three consecutive revolute joints flipped as a wrist flips).
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub hops: bool,
    /// With `--prefer closest`: rounds that move the chosen solution towards the seed
    /// while it keeps meeting the tolerances (the nearest point of a redundant arm's
    /// self-motion set), and a second start mirrored through the seed (0 = neither).
    #[arg(long, default_value_t = 16)]
    pub toward: usize,
    /// With `--solutions K > 1`: factor on the pheromone of each branch found, every
    /// iteration (1 = no repulsion), so that the colony looks for the others.
    #[arg(long, default_value_t = 1.0)]
    pub repel: f64,
    /// f64 LM iterations of each polish.
    #[arg(long, default_value_t = 3)]
    pub lm_iter: usize,
    /// Global evaporation α of the solve colony (its learning rate).
    #[arg(long, default_value_t = 0.1)]
    pub alpha: f64,
    /// Ants of each group that deposit pheromone (rank-based).
    #[arg(long, default_value_t = 2)]
    pub rank: usize,
    /// URDF: the chain's base link.
    #[arg(long)]
    pub base: Option<String>,
    /// URDF: the chain's tip link.
    #[arg(long)]
    pub tip: Option<String>,
}

/// `--solutions K` or `all`.
fn parse_solutions(s: &str) -> Result<usize, String> {
    if s.eq_ignore_ascii_case("all") {
        return Ok(antik::solve::ALL);
    }
    s.parse::<usize>()
        .map_err(|_| format!("{s:?}: expected a number of solutions or `all`"))
}

/// `--tol x,y,z,rx,ry,rz`: six numbers or `inf`.
fn parse_tol(s: &str) -> anyhow::Result<[f64; 6]> {
    const AXES: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];
    let f: Vec<&str> = s.split(',').map(str::trim).collect();
    if f.len() != 6 {
        usage_bail!(
            "--tol {s:?}: need six comma-separated values x,y,z,rx,ry,rz (a number or inf), got {}",
            f.len()
        );
    }
    let mut t = [0.0; 6];
    for (k, v) in f.iter().enumerate() {
        t[k] = v.parse::<f64>().map_err(|_| {
            crate::usage(format!(
                "--tol {s:?}: axis {} ({v:?}) is not a number or inf",
                AXES[k]
            ))
        })?;
    }
    Ok(t)
}

impl SolveArgs {
    /// The solver options, validated.
    pub fn options(&self) -> anyhow::Result<antik::solve::SolveOptions> {
        let mut o = antik::solve::SolveOptions::new();
        o.pos_tol = self.pos_tol;
        o.rot_tol = self.rot_tol;
        if let Some(t) = &self.tol {
            o.axes = Some(parse_tol(t)?);
        } else if self.position_only {
            let (p, free) = (self.pos_tol, f64::INFINITY);
            o.axes = Some([p, p, p, free, free, free]);
        }
        o.colony.max_iter = self.max_iter;
        o.colony.ants = self.ants;
        o.colony.rank = self.rank.min(self.ants.max(1));
        o.colony.alpha = self.alpha;
        o.solutions = self.solutions;
        o.refine = match self.refine {
            RefineArg::None => antik::solve::Refine::None,
            RefineArg::Lm => antik::solve::Refine::Lm,
        };
        o.distinct = self.distinct;
        o.seed = self.seed;
        o.colony.local_steps = self.local_steps;
        o.colony.lamarck = self.lamarck;
        o.colony.ls_stall = self.ls_stall;
        o.colony.d = self.digits;
        o.polish = self.polish;
        o.lm_iter = self.lm_iter;
        if self.solutions == antik::solve::ALL {
            o = o.all_solutions();
        }
        if let Some(p) = self.patience {
            o.patience = p;
        }
        o.hops = self.hops;
        o.toward = self.toward;
        o.repel = self.repel;
        o = o.with_starts(match self.starts {
            StartsArg::Colony => antik::solve::Starts::Colony,
            StartsArg::Random => antik::solve::Starts::Random,
        });
        o.validate()?;
        Ok(o)
    }
}
