//! Options shared by the subcommands.

use antik::{Backend, Refine, Robot, SolverBuilder, Starts};
use antik_cli::bench::Device;
use antik_cli::experiment::{ColonyParams, EncodingKind, PheromoneModel, Reinforce, Walk};
use antik_core::text::Named;
use clap::Args;

/// A value parser for a library enum: its names as the option's values, with their
/// help, parsed by its `FromStr` (one list of names for the CLI, Python and Rust).
pub fn named<T>() -> impl clap::builder::TypedValueParser<Value = T>
where
    T: Named + std::str::FromStr<Err = antik::Error> + Clone + Send + Sync + 'static,
{
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    PossibleValuesParser::new(
        T::NAMES
            .iter()
            .map(|(n, h)| PossibleValue::new(*n).help(*h)),
    )
    .try_map(|s| s.parse::<T>())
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
    #[arg(long, value_parser = named::<Walk>())]
    pub walk: Option<Walk>,
    /// Encoding.
    #[arg(long, value_parser = named::<EncodingKind>())]
    pub encoding: Option<EncodingKind>,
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
        set!(walk, self.walk);
        set!(encoding, self.encoding);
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
pub fn make_device(choice: Backend, quiet: bool) -> anyhow::Result<Device> {
    let d = Device::new(choice)?;
    if !quiet {
        warn!("antik: using {}", d.info());
    }
    Ok(d)
}

/// `--fix J=V` values (1-based joints).
pub fn parse_fixes(fix: &[String]) -> anyhow::Result<Vec<(usize, f64)>> {
    fix.iter().map(|s| parse_fix(s)).collect()
}

fn parse_fix(s: &str) -> anyhow::Result<(usize, f64)> {
    let shown = antik::io::clip(s, 40);
    let (j, v) = s.split_once('=').ok_or_else(|| {
        crate::usage(format!(
            "--fix `{shown}`: expected J=V, for example 6=1.5708"
        ))
    })?;
    let j: usize = j
        .trim()
        .parse()
        .map_err(|_| crate::usage(format!("--fix `{shown}`: joint is not a number")))?;
    let v: f64 = v
        .trim()
        .parse()
        .map_err(|_| crate::usage(format!("--fix `{shown}`: value is not a number")))?;
    Ok((j, v))
}

/// `--tool LINK=x,y,z,qw,qx,qy,qz`: the tool frame at a fixed offset from a link
/// (`antik::Robot::with_tool`).
#[derive(clap::Args, Debug, Clone)]
pub struct ToolArg {
    /// A tool frame (a torch's tip, a gripper's TCP) at a fixed pose in the frame of
    /// a link that moves with the last joint: what is solved and reported is that
    /// frame's pose, with no edited robot file. With several targets on a tree
    /// (`antik solve`), repeatable: each target on LINK is that frame's.
    #[arg(long, value_name = "LINK=X,Y,Z,QW,QX,QY,QZ", value_parser = parse_tool, allow_hyphen_values = true)]
    pub tool: Vec<(String, [f64; 7])>,
}

impl ToolArg {
    /// `robot` with the tool frame, if one is given (a chain has one).
    pub fn apply(&self, robot: antik::Robot) -> anyhow::Result<antik::Robot> {
        match self.tool.as_slice() {
            [] => Ok(robot),
            [(link, pose)] => robot.with_tool(link, pose).map_err(crate::flag_error),
            more => Err(crate::usage(format!(
                "--tool is given {} times: a chain has one tool frame (several tool frames \
                 are for several targets on a URDF tree, in `antik solve`)",
                more.len()
            ))),
        }
    }
}

/// `LINK=x,y,z,qw,qx,qy,qz` (the link's name may hold `=`: the pose follows the
/// last one).
fn parse_tool(s: &str) -> Result<(String, [f64; 7]), String> {
    let (link, pose) = s
        .rsplit_once('=')
        .ok_or_else(|| format!("`{s}`: expected LINK=X,Y,Z,QW,QX,QY,QZ"))?;
    let v: Result<Vec<f64>, _> = pose.split(',').map(|t| t.trim().parse::<f64>()).collect();
    match (link.trim(), v.as_deref()) {
        ("", _) => Err(format!("`{s}`: no link named before `=`")),
        (l, Ok(&[x, y, z, qw, qx, qy, qz])) => Ok((l.to_string(), [x, y, z, qw, qx, qy, qz])),
        _ => Err(format!(
            "`{s}`: expected seven numbers x,y,z,qw,qx,qy,qz after `=`"
        )),
    }
}

/// `LABEL=V1,V2,…` (`--tol`, `--weight`, `--look-at` of several targets): the label
/// (which may hold `=`) and the numbers after the last `=`.
pub fn labelled<'s>(s: &'s str, flag: &str) -> anyhow::Result<(&'s str, Vec<f64>)> {
    let Some((label, vals)) = s.rsplit_once('=') else {
        usage_bail!("--{flag} `{}`: expected LINK=…", antik::io::clip(s, 80));
    };
    let v: Result<Vec<f64>, _> = vals.split(',').map(|t| t.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if !label.trim().is_empty() => Ok((label.trim(), v)),
        _ => usage_bail!(
            "--{flag} `{}`: expected LINK= and numbers after it",
            antik::io::clip(s, 80)
        ),
    }
}

/// `--look-at LINK=AX,AY,AZ`: the link and its axis (the library checks the axis).
pub fn parse_look_at(s: &str) -> anyhow::Result<(&str, [f64; 3])> {
    match labelled(s, "look-at")? {
        (link, v) if v.len() == 3 => Ok((link, [v[0], v[1], v[2]])),
        _ => usage_bail!(
            "--look-at `{}`: expected LINK=AX,AY,AZ",
            antik::io::clip(s, 80)
        ),
    }
}

/// `--robot`, `--base` and `--tip`: the robot a command works on.
#[derive(clap::Args)]
pub struct RobotArgs {
    /// Robot: built-in name, `.toml` or `.urdf` file.
    #[arg(long)]
    pub robot: String,
    /// URDF: the chain's base link.
    #[arg(long)]
    pub base: Option<String>,
    /// URDF: the chain's tip link.
    #[arg(long)]
    pub tip: Option<String>,
    #[command(flatten)]
    pub tool: ToolArg,
}

impl RobotArgs {
    /// The robot they name, with its tool frame.
    pub fn load(&self) -> anyhow::Result<antik::Robot> {
        self.tool.apply(antik::Robot::load(
            &self.robot,
            self.base.as_deref(),
            self.tip.as_deref(),
        )?)
    }
}

/// Collision-aware IK on the command line.
#[derive(Args, Debug, Clone)]
pub struct CollisionArgs {
    /// The robot's collision spheres (cuRobo's robot-config schema, YAML): `solve`
    /// then returns collision-free solutions only, `sample` samples collision-free
    /// configurations only.
    #[arg(long, value_name = "FILE.yml")]
    pub spheres: Option<std::path::PathBuf>,
    /// The world's obstacles (cuRobo's world schema, YAML). Without --spheres, the
    /// robot's spheres are made from its URDF's geometry: <collision> primitives
    /// covered within 0.02 m, meshes fitted within 0.01 m (`antik spheres` writes
    /// them for review).
    #[arg(long, value_name = "FILE.yml")]
    pub world: Option<std::path::PathBuf>,
    /// Where `package://NAME/…` mesh names point (repeatable), before
    /// ROS_PACKAGE_PATH and a folder NAME above the URDF's.
    #[arg(long, value_name = "NAME=DIR", value_parser = parse_package)]
    pub package_path: Vec<(String, std::path::PathBuf)>,
    /// MoveIt's SRDF: its <disable_collisions> link pairs are not checked for
    /// self-collision (with a model made from the URDF, instead of the sampled
    /// pairs; with --spheres, besides the file's).
    #[arg(long, value_name = "FILE.srdf")]
    pub srdf: Option<std::path::PathBuf>,
    /// Hold a joint beside the chain (a finger below the tip) at a value instead
    /// of 0 (or the nearest limit when 0 lies outside its limits), repeatable: its
    /// links' geometry is checked there.
    #[arg(long, value_name = "JOINT=VALUE", value_parser = parse_hold)]
    pub hold: Vec<(String, f64)>,
    /// Do not check the robot against itself (the world only).
    #[arg(long)]
    pub no_self_collision: bool,
    /// Where spheres are made from the URDF's geometry (no --spheres): how far they
    /// may reach beyond it, metres [default: 0.02 for primitives, 0.01 for meshes]
    /// (a larger error takes fewer spheres; `antik spheres` writes them for review).
    #[arg(long, value_name = "METRES", allow_hyphen_values = true)]
    pub max_error: Option<f64>,
}

/// `--hold JOINT=VALUE`.
pub fn parse_hold(s: &str) -> Result<(String, f64), String> {
    let (j, v) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}`: expected JOINT=VALUE"))?;
    let v: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("`{s}`: the value is not a number"))?;
    if j.trim().is_empty() || !v.is_finite() {
        return Err(format!("`{s}`: expected a joint name and a finite value"));
    }
    Ok((j.trim().to_string(), v))
}

impl ClearArgs {
    /// The options on `b` (the builder refuses them without a collision model).
    pub fn apply<'a>(&self, mut b: SolverBuilder<'a>) -> SolverBuilder<'a> {
        if let Some(m) = self.margin {
            b = b.margin(m);
        }
        if self.kernel_collision {
            b = b.kernel_collision(true);
        }
        b
    }
}

/// How a solve keeps clear of collisions (`solve`, `bench`).
#[derive(Args, Debug, Clone)]
pub struct ClearArgs {
    /// With a collision model: clearances below this are penalised by the polish,
    /// which pushes solutions away from contact (robot units, at most the arm's
    /// reach; 0 penalises contact only) [default: 0.01].
    #[arg(long)]
    pub margin: Option<f64>,
    /// With a collision model: the colony's kernel sees the obstacles too (an
    /// ant's penetration counts in F, its error and its local search); off by
    /// default, since measured it does not raise success (docs/BENCHMARKS.md).
    #[arg(long)]
    pub kernel_collision: bool,
}

impl CollisionArgs {
    /// The sphere and world files: inputs no output may replace.
    pub fn inputs(&self) -> impl Iterator<Item = &std::path::Path> {
        self.spheres
            .iter()
            .chain(&self.world)
            .chain(&self.srdf)
            .map(|p| p.as_path())
    }

    /// Whether a collision model is asked for (a sphere file, a world, or an SRDF
    /// for self-collision alone).
    pub fn given(&self) -> bool {
        self.spheres.is_some() || self.world.is_some() || self.srdf.is_some()
    }

    /// The options against one another and the robot: no joint held and no
    /// package named twice, a package's folder that exists, no hold or package
    /// path for a robot that has none to use, a positive --max-error.
    fn check(&self, robot: &Robot) -> anyhow::Result<()> {
        for (k, (j, _)) in self.hold.iter().enumerate() {
            if self.hold[..k].iter().any(|(o, _)| o == j) {
                usage_bail!("--hold {j}: given twice");
            }
        }
        for (k, (name, dir)) in self.package_path.iter().enumerate() {
            if self.package_path[..k].iter().any(|(o, _)| o == name) {
                usage_bail!("--package-path {name}: given twice");
            }
            if !dir.is_dir() {
                usage_bail!("--package-path {name}={}: no such folder", dir.display());
            }
        }
        let chain = robot.chain();
        if !self.hold.is_empty() && chain.held_joints().is_empty() {
            usage_bail!(
                "--hold: {} has no joints beside its chain to hold (a URDF's fingers below the tip, say)",
                robot.name()
            );
        }
        let urdf = std::path::Path::new(&chain.source)
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("urdf") || e.eq_ignore_ascii_case("xml"));
        if !self.package_path.is_empty() && !urdf {
            usage_bail!(
                "--package-path: {} is not a URDF robot: it has no meshes to find",
                robot.name()
            );
        }
        if let Some(e) = self.max_error
            && !(e.is_finite() && e > 0.0)
        {
            usage_bail!("--max-error {e}: must be a positive distance (metres)");
        }
        Ok(())
    }

    /// The collision model asked for, if any.
    /// With `--hold`, `robot` becomes the robot with those joints held.
    pub fn load(&self, robot: &mut Robot) -> anyhow::Result<Option<antik::Collision>> {
        use antik::CollisionSource as Source;
        use anyhow::Context as _;
        self.check(robot)?;
        if !self.given() && self.no_self_collision {
            usage_bail!("--no-self-collision needs --spheres or --world");
        }
        if !self.hold.is_empty() {
            *robot = robot.with_holds(&self.hold)?;
        }
        let robot: &Robot = robot;
        let srdf = self.srdf.as_deref();
        let srdf = srdf
            .map(|p| antik::Collision::srdf_pairs(robot, p))
            .transpose()?;
        let mut opts = geometry_options(robot, &self.package_path, self.max_error);
        opts.ignore = srdf.clone();
        if self.spheres.is_none() && self.world.is_none() {
            if self.srdf.is_none() {
                return Ok(None);
            }
            // --srdf alone: self-collision of the model made from the URDF.
            let (c, notes) = antik::Collision::from_geometry(robot, &opts, None)
                .context("--srdf without --spheres: spheres from the robot's geometry")?;
            for n in notes {
                warn!("warning: {n}");
            }
            return Ok(Some(c));
        }
        let spheres = self.spheres.as_deref().map(Source::File);
        let world = self.world.as_deref().map(Source::File);
        let loaded = antik::Collision::from_sources_with(robot, spheres, world, &opts);
        let loaded = if self.spheres.is_none() {
            loaded.context("--world without --spheres: spheres from the robot's geometry")?
        } else {
            loaded?
        };
        let Some((c, notes)) = loaded else {
            return Ok(None);
        };
        for n in notes {
            warn!("warning: {n}");
        }
        let c = match (&srdf, self.spheres.is_some()) {
            (Some(pairs), true) => c.ignoring(pairs),
            _ => c,
        };
        Ok(Some(if self.no_self_collision {
            c.without_self_collision()
        } else {
            c
        }))
    }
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
    /// then report the constrained components. With several targets on a tree
    /// (`antik solve`), repeatable as `LINK=POS,ROT` (a target's own position and
    /// rotation tolerances; `LINK@REF=…` for a relative one) or
    /// `LINK=X,Y,Z,RX,RY,RZ` (its per-axis tolerances).
    #[arg(long, value_name = "X,Y,Z,RX,RY,RZ", allow_hyphen_values = true)]
    pub tol: Vec<String>,
    /// Position only: the orientation is free (`--tol P,P,P,inf,inf,inf` with P =
    /// --pos-tol).
    #[arg(long, conflicts_with = "tol")]
    pub position_only: bool,
    /// Most colony iterations per pose [default: 64; `reach`: 6].
    #[arg(long)]
    pub max_iter: Option<usize>,
    /// Ants per pose and iteration.
    #[arg(long, default_value_t = 8)]
    pub ants: usize,
    /// Distinct solutions per pose: a number, or `all` (every distinct solution found
    /// within the budget, up to 64).
    #[arg(long, default_value = "1", value_parser = parse_solutions)]
    pub solutions: usize,
    /// Local refinement after the colony.
    #[arg(long, value_parser = named::<Refine>(), default_value = "lm")]
    pub refine: Refine,
    /// Joint-space distance below which two solutions count as one (rad, revolute
    /// joints compared modulo 2π; robot units for prismatic joints).
    #[arg(long, default_value_t = 1e-3)]
    pub distinct: f64,
    /// Every 2π copy of a solution inside the limits as a solution of its own (a
    /// revolute joint whose range spans more than 2π reaches a pose at several
    /// values). Without it, one copy a solution: nearest the seed (`--prefer
    /// closest`: the seed or --reference; `margin`: the middle of the range), else
    /// nearest 0.
    #[arg(long)]
    pub copies: bool,
    /// Seed of the colony.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Where the ants start: `colony` (the pheromone learns from the refined ants) or
    /// `random` (the same kernel with uniform pheromone every iteration: random
    /// multistart with the same local search).
    #[arg(long, value_parser = named::<Starts>(), default_value = "colony")]
    pub starts: Starts,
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
    /// With `--solutions all` on a chain of at most six free joints (whole pose, no
    /// collision model): the branch search (a closed form for spherical-wrist and
    /// three-parallel 6R arms, else hops and random f64 starts; every branch
    /// polished to the floor, labelled, and counted once). `false`: the colony
    /// collects the solutions instead.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub branch_search: bool,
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
    #[command(flatten)]
    pub tool: ToolArg,
}

/// `--solutions K` or `all`, by the library's rule.
fn parse_solutions(s: &str) -> Result<usize, String> {
    s.parse::<antik::Solutions>().map(antik::Solutions::most)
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
    /// The one `--tol` a chain takes (`X,Y,Z,RX,RY,RZ`), if given; per-target
    /// tolerances and a second `--tol` are errors for a chain.
    pub fn chain_tol(&self) -> anyhow::Result<Option<&str>> {
        match self.tol.as_slice() {
            [] => Ok(None),
            [t] if !t.contains('=') => Ok(Some(t)),
            [t] => Err(crate::usage(format!(
                "--tol {t:?}: a per-target tolerance (LINK=…) is for several targets on a URDF \
                 tree; a chain takes --tol X,Y,Z,RX,RY,RZ"
            ))),
            more => Err(crate::usage(format!(
                "--tol is given {} times: a chain takes one (several are per target, on a tree)",
                more.len()
            ))),
        }
    }

    /// A solver builder over `robot` with these options (checked by its `build`).
    pub fn builder<'a>(&self, robot: &'a Robot) -> anyhow::Result<SolverBuilder<'a>> {
        let mut b = antik::Solver::builder(robot)
            .pos_tol(self.pos_tol)
            .rot_tol(self.rot_tol);
        if let Some(t) = self.chain_tol()? {
            b = b.axis_tol(parse_tol(t)?);
        } else if self.position_only {
            b = b.position_only();
        }
        b = b
            .max_iter(self.max_iter.unwrap_or(64))
            .ants(self.ants)
            .rank(self.rank.min(self.ants.max(1)))
            .alpha(self.alpha)
            .solutions(self.solutions)
            .refine(self.refine)
            .distinct(self.distinct)
            .copies(self.copies)
            .seed(self.seed)
            .local_steps(self.local_steps)
            .lamarck(self.lamarck)
            .ls_stall(self.ls_stall)
            .digits(self.digits)
            .polish(self.polish)
            .lm_iter(self.lm_iter);
        if self.solutions == antik::MAX_SOLUTIONS {
            b = b.all_solutions();
        }
        if let Some(p) = self.patience {
            b = b.patience(p);
        }
        Ok(b.hops(self.hops)
            .branch_search(self.branch_search)
            .toward(self.toward)
            .repel(self.repel)
            .starts(self.starts))
    }
}

/// `NAME=DIR` of `--package-path`.
pub fn parse_package(s: &str) -> Result<(String, std::path::PathBuf), String> {
    match s.split_once('=') {
        Some((name, dir)) if !name.is_empty() && !dir.is_empty() && !name.contains('/') => {
            Ok((name.to_string(), dir.into()))
        }
        _ => Err(format!(
            "`{s}`: need NAME=DIR (a package name, then its folder)"
        )),
    }
}

/// The geometry options of `robot` with the `--package-path` pairs and, where
/// given, one `--max-error` for primitives and meshes alike.
pub fn geometry_options(
    robot: &Robot,
    packages: &[(String, std::path::PathBuf)],
    max_error: Option<f64>,
) -> antik::GeometryOptions {
    let mut opts = antik::Collision::geometry_options(robot);
    opts.paths.packages = packages.to_vec();
    if let Some(e) = max_error {
        opts.primitive_error = e;
        opts.mesh_error = e;
    }
    opts
}

/// Says so when a link no free joint moves (the base, say) is inside an obstacle:
/// every configuration collides then, and every pose's answer is `collision`.
pub fn warn_fixed_collision(solver: &antik::Solver) {
    if let Some(why) = fixed_collision(solver) {
        warn!("antik: warning: {why}");
    }
}

/// Which link no free joint moves is inside which obstacle, in words, when one is.
pub fn fixed_collision(solver: &antik::Solver) -> Option<String> {
    let k = solver.fixed_clearance().filter(|k| k.distance < 0.0)?;
    Some(format!(
        "link `{}` is inside obstacle `{}` by {:.4} m whatever the joints: every configuration collides",
        k.link, k.other, -k.distance
    ))
}

/// Whether `--out` names standard output (`-`).
pub fn is_stdout(out: &std::path::Path) -> bool {
    out.as_os_str() == "-"
}

/// [`antik::io::output::check_output`], passed over for standard output.
pub fn check_out(out: &std::path::Path, inputs: &[&std::path::Path]) -> anyhow::Result<()> {
    if !is_stdout(out) {
        antik::io::output::check_output(out, inputs)?;
    }
    Ok(())
}

/// Writes an output whole: to standard output for `-`, else through `OUT.partial`
/// renamed when `write` has written all of it.
pub fn write_out(
    out: &std::path::Path,
    write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    use std::io::Write as _;
    if is_stdout(out) {
        let mut w = std::io::BufWriter::new(std::io::stdout().lock());
        write(&mut w)
            .and_then(|()| w.flush())
            .map_err(|e| anyhow::anyhow!("standard output: {e}"))?;
        return Ok(());
    }
    let mut output = antik::io::output::Output::create(out)?;
    let partial = output.partial().to_path_buf();
    let mut w = std::io::BufWriter::new(output.file());
    write(&mut w)
        .and_then(|()| w.flush())
        .map_err(|e| antik::Error::write(&partial, e))?;
    drop(w);
    output.finish()?;
    Ok(())
}

/// Refuses `--out -` for a binary archive.
pub fn no_stdout_npz(out: &std::path::Path, command: &str) -> anyhow::Result<()> {
    if is_stdout(out) {
        usage_bail!(
            "--out -: antik {command} writes a binary .npz archive, not to standard output; name a file"
        );
    }
    Ok(())
}

/// Parses `Q1,..,QN` (all joints of `dof`) for option `name`.
pub fn parse_q(s: &str, name: &str, dof: usize) -> anyhow::Result<Vec<f64>> {
    let q: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            crate::usage(format!(
                "--{name} `{}`: expected {dof} comma-separated numbers",
                antik::io::clip(s, 80)
            ))
        })?;
    if q.len() != dof {
        usage_bail!("--{name}: {} values, the robot has {dof} joints", q.len());
    }
    if let Some(k) = q.iter().position(|v| !v.is_finite()) {
        usage_bail!("--{name}: joint {} is not finite", k + 1);
    }
    Ok(q)
}
