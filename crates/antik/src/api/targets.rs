//! Several targets on one robot tree: a [`Tree`] (a URDF loaded whole), the
//! [`Target`]s a row asks for, and a [`TargetSolver`] that meets them all at once.
//!
//! ```no_run
//! use antik::{Robot, Target, TargetOptions, TargetSolver};
//!
//! let tree = Robot::from_urdf_tree("baxter.urdf")?;
//! let solver = TargetSolver::new(
//!     &tree,
//!     &[Target::pose("left_gripper"), Target::pose("right_gripper")],
//!     &TargetOptions::default(),
//! )?;
//! // One row: a pose per target, in the order given above.
//! let q = vec![0.1; tree.dof()];
//! let poses = tree.fk(&q, &["left_gripper", "right_gripper"])?;
//! let out = solver.solve_targets(&[poses])?;
//! assert!(out[0].converged);
//! # Ok::<(), antik::Error>(())
//! ```

use super::Robot;
use crate::error::{Error, Result};
use crate::math::Iso;
use crate::solve::targets::{TargetKind, TargetSet, TargetSpec, TargetWork, solve_row_skipping};
use glam::DAffine3;
use rayon::prelude::*;
use std::path::Path;

pub use crate::solve::targets::{Posture, TargetOptions, TargetOutcome};

/// A URDF robot loaded whole: every movable joint (mimic joints following their
/// masters), for several targets at once.
#[derive(Clone, Debug)]
pub struct Tree {
    tree: crate::robot::Tree,
    /// The URDF's text, for the chains of one-target groups.
    text: std::sync::Arc<str>,
}

impl Robot {
    /// A URDF file loaded whole, as a [`Tree`] (two arms on a torso, a humanoid, a
    /// hand), for several targets at once.
    pub fn from_urdf_tree(path: impl AsRef<Path>) -> Result<Tree> {
        Tree::from_urdf(path)
    }
}

impl Tree {
    /// A URDF file loaded whole.
    pub fn from_urdf(path: impl AsRef<Path>) -> Result<Tree> {
        let path = path.as_ref();
        let text = crate::io::read_robot_text(path)?;
        Self::from_urdf_str(&text, &path.display().to_string())
    }

    /// URDF text loaded whole (`source` names it in messages).
    pub fn from_urdf_str(text: &str, source: &str) -> Result<Tree> {
        Ok(Tree {
            tree: crate::robot::Tree::parse(text, source)?,
            text: text.into(),
        })
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.tree.name
    }

    /// Number of free joints (movable joints that mimic none).
    pub fn dof(&self) -> usize {
        self.tree.n()
    }

    /// The free joints' names, in the URDF's order (the solutions' columns).
    pub fn joint_names(&self) -> Vec<String> {
        self.tree
            .var_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// Every joint the tree moves: name, whether it is a variable, the joint it
    /// mimics, its limits (narrowed by its mimics' for a variable; ±∞ for a
    /// continuous joint).
    pub fn joints(&self) -> Vec<(String, Option<String>, [f64; 2])> {
        let t = &self.tree;
        t.joints
            .iter()
            .map(|j| {
                let lim = if j.mimic.is_none() {
                    t.vars[j.var].limits
                } else {
                    j.limits
                };
                (j.name.clone(), j.mimic.clone(), lim)
            })
            .collect()
    }

    /// The free joints' limits, in order.
    pub fn limits(&self) -> Vec<[f64; 2]> {
        self.tree.vars.iter().map(|v| v.limits).collect()
    }

    /// The links' names, the root first.
    pub fn links(&self) -> Vec<String> {
        self.tree.links.iter().map(|l| l.name.clone()).collect()
    }

    /// The root link's name.
    pub fn root(&self) -> &str {
        &self.tree.links[0].name
    }

    /// The poses of `links` (by name) in the root's frame at the free joints `q`.
    pub fn fk(&self, q: &[f64], links: &[&str]) -> Result<Vec<DAffine3>> {
        self.fk_based(q, &DAffine3::IDENTITY, links)
    }

    /// The poses of `links` in the world with the root at `base`.
    pub fn fk_based(&self, q: &[f64], base: &DAffine3, links: &[&str]) -> Result<Vec<DAffine3>> {
        if q.len() != self.dof() {
            return Err(Error::param(
                "q",
                q.len(),
                format!("{} has {} free joints", self.tree.name, self.dof()),
            ));
        }
        if let Some(k) = q.iter().position(|v| !v.is_finite()) {
            return Err(Error::param(
                "q",
                q[k],
                format!("joint {}: not finite", k + 1),
            ));
        }
        let ids: Vec<usize> = links
            .iter()
            .map(|l| crate::solve::targets::find_link(&self.tree, l))
            .collect::<Result<_>>()?;
        let frames = self.tree.fk_all(&Iso::from(*base), q);
        Ok(ids.iter().map(|&i| frames[i].into()).collect())
    }

    /// The engine's tree.
    pub fn inner(&self) -> &crate::robot::Tree {
        &self.tree
    }
}

/// One target: a link's pose or position, in the root's frame or relative to
/// another link, with its tolerance and weight.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    link: String,
    reference: Option<String>,
    position_only: bool,
    look_at: Option<[f64; 3]>,
    tol: (f64, f64),
    axes: Option<[f64; 6]>,
    weight: f64,
    tool: Option<[f64; 7]>,
}

impl Target {
    /// The whole pose of link `link`.
    pub fn pose(link: &str) -> Target {
        Target {
            link: link.to_string(),
            reference: None,
            position_only: false,
            look_at: None,
            tol: (1e-5, 1e-4),
            axes: None,
            weight: 1.0,
            tool: None,
        }
    }

    /// The position of link `link` (its orientation free).
    pub fn position(link: &str) -> Target {
        Target {
            position_only: true,
            ..Target::pose(link)
        }
    }

    /// Look-at: the axis `axis` of link `link` (in its frame, or its tool's; made a
    /// unit vector) points through the goal's position (the rows' translations); met
    /// when the angle is within the rotation tolerance.
    pub fn look_at(link: &str, axis: [f64; 3]) -> Target {
        let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        Target {
            look_at: Some(axis.map(|v| v / n)),
            ..Target::pose(link)
        }
    }

    /// The pose is in the frame of link `reference` (the pose of one gripper in the
    /// other's frame).
    pub fn relative_to(mut self, reference: &str) -> Target {
        self.reference = Some(reference.to_string());
        self
    }

    /// Position and rotation tolerances (robot units, rad; default 1e-5 and 1e-4).
    pub fn tol(mut self, pos: f64, rot: f64) -> Target {
        self.tol = (pos, rot);
        self
    }

    /// Per-axis tolerances in the goal's frame (`x, y, z` in robot units, then `rx,
    /// ry, rz` in rad; `f64::INFINITY` leaves an axis free: a partial pose), instead
    /// of [`Target::tol`].
    pub fn axis_tol(mut self, tol: [f64; 6]) -> Target {
        self.axes = Some(tol);
        self
    }

    /// Weight in the objective (default 1).
    pub fn weight(mut self, w: f64) -> Target {
        self.weight = w;
        self
    }

    /// A tool frame at `x y z qw qx qy qz` from the link's frame (a gripper's TCP).
    pub fn tool(mut self, pose: [f64; 7]) -> Target {
        self.tool = Some(pose);
        self
    }

    /// `link`, or `link@reference`.
    pub fn label(&self) -> String {
        match &self.reference {
            None => self.link.clone(),
            Some(r) => format!("{}@{r}", self.link),
        }
    }

    fn spec(&self, tree: &crate::robot::Tree) -> Result<TargetSpec> {
        let kind = match (self.look_at, self.position_only) {
            (Some(axis), _) => TargetKind::LookAt { axis },
            (None, true) => TargetKind::Position,
            (None, false) => TargetKind::Pose,
        };
        let mut s = TargetSpec::new(tree, &self.link, kind, self.tol)?;
        if let Some(r) = &self.reference {
            s = s.relative_to(tree, r)?;
        }
        s.weight = self.weight;
        if let Some(mut t) = self.axes {
            if self.position_only {
                t[3..].fill(f64::INFINITY);
            }
            s.tol = crate::pose_error::Tolerance::Axes(t);
        }
        if let Some(p) = self.tool {
            s.tool = super::robot::tool_offset(&self.link, &p)?;
        }
        Ok(s)
    }
}

/// Solves rows of several targets on a [`Tree`], in parallel (rayon); the answer
/// of a row depends on its row index, never on batching or threads.
#[derive(Clone, Debug)]
pub struct TargetSolver {
    tree: crate::robot::Tree,
    set: TargetSet,
    opts: TargetOptions,
    labels: Vec<String>,
    chains: Vec<ChainGroup>,
}

/// A group of one target whose joints form a chain from the root, solved by the
/// chain solver.
#[derive(Clone, Debug)]
struct ChainGroup {
    /// The group (an index into the set's groups).
    group: usize,
    /// Its target.
    target: usize,
    /// The chain's solver.
    solver: std::sync::Arc<super::Solver>,
    /// The tree variable of each joint of the chain.
    vars: Vec<usize>,
}

/// The chain solver of a one-target group, where its joints form a chain the chain
/// reader takes (no mimic joint on it, at most 16 joints); `None` otherwise; an
/// error when its solver cannot be built (no GPU for the GPU backend).
fn chain_group(
    tree: &Tree,
    set: &TargetSet,
    group: usize,
    targets: &[usize],
    base: bool,
    opts: &TargetOptions,
) -> Result<Option<ChainGroup>> {
    let &[t] = targets else { return Ok(None) };
    let spec = &set.specs[t];
    if base || spec.reference.is_some() || matches!(spec.kind, TargetKind::LookAt { .. }) {
        return Ok(None);
    }
    let link = &tree.tree.links[spec.link].name;
    let Ok(mut robot) =
        Robot::from_urdf_str(&tree.text, Some(tree.root()), Some(link), &tree.tree.source)
    else {
        return Ok(None);
    };
    if spec.tool != Iso::IDENTITY {
        let [qw, qx, qy, qz] = spec.tool.to_quat();
        let p = spec.tool.t;
        let Ok(r) = robot.with_tool(link, &[p[0], p[1], p[2], qw, qx, qy, qz]) else {
            return Ok(None);
        };
        robot = r;
    }
    let vars = robot
        .chain()
        .joints
        .iter()
        .map(|j| {
            tree.tree
                .vars
                .iter()
                .position(|v| tree.tree.joints[v.joint].name == j.name)
        })
        .collect::<Option<Vec<usize>>>();
    let Some(vars) = vars else { return Ok(None) };
    let b = super::Solver::builder(&robot)
        .backend(opts.backend)
        .seed(opts.seed)
        .starts(opts.chain_starts);
    let b = match (spec.kind, spec.tol) {
        (TargetKind::Position, crate::pose_error::Tolerance::Axes(a)) => b.axis_tol([
            a[0],
            a[1],
            a[2],
            f64::INFINITY,
            f64::INFINITY,
            f64::INFINITY,
        ]),
        (_, crate::pose_error::Tolerance::Pose { pos, rot }) => b.pos_tol(pos).rot_tol(rot),
        (_, crate::pose_error::Tolerance::Axes(a)) => b.axis_tol(a),
    };
    // A solver that cannot be built (no GPU for `Backend::Gpu`) is an error.
    Ok(Some(ChainGroup {
        group,
        target: t,
        solver: std::sync::Arc::new(b.build()?),
        vars,
    }))
}

impl TargetSolver {
    /// A solver of `targets` on `tree`: an error names a link the tree lacks, a
    /// relative target whose two links are one, a link no joint moves, a label
    /// given twice, a bad tolerance or weight, or a bad option.
    pub fn new(tree: &Tree, targets: &[Target], opts: &TargetOptions) -> Result<TargetSolver> {
        opts.check(tree.dof())?;
        let specs = targets
            .iter()
            .map(|t| t.spec(&tree.tree))
            .collect::<Result<Vec<_>>>()?;
        let labels = targets.iter().map(Target::label).collect();
        let set = TargetSet::new(&tree.tree, specs, opts.floating_base)?;
        let chains = if opts.chains {
            set.groups()
                .iter()
                .enumerate()
                .filter_map(|(g, (t, _, base))| {
                    chain_group(tree, &set, g, t, *base, opts).transpose()
                })
                .collect::<Result<Vec<_>>>()?
        } else {
            Vec::new()
        };
        Ok(TargetSolver {
            set,
            tree: tree.tree.clone(),
            opts: opts.clone(),
            labels,
            chains,
        })
    }

    /// The targets' labels (`link` or `link@ref`), in order.
    pub fn labels(&self) -> &[String] {
        &self.labels
    }

    /// Groups of targets that share no joint (each solved on its own).
    pub fn groups(&self) -> usize {
        self.set.group_count()
    }

    /// Of those, the groups of one target on a chain from the root, which the
    /// chain solver solves.
    pub fn chain_groups(&self) -> usize {
        self.chains.len()
    }

    /// The options.
    pub fn options(&self) -> &TargetOptions {
        &self.opts
    }

    /// Solves rows 0, 1, …: each row one pose per target (the order of the
    /// targets; a position target reads only the translation).
    pub fn solve_targets(&self, rows: &[Vec<DAffine3>]) -> Result<Vec<TargetOutcome>> {
        self.solve_targets_at(0, rows, None)
    }

    /// Solves rows numbered from `first_row`, each from `seeds[k]` when given (the
    /// free joints; a seed outside a limit is clamped into it).
    pub fn solve_targets_at(
        &self,
        first_row: u64,
        rows: &[Vec<DAffine3>],
        seeds: Option<&[Vec<f64>]>,
    ) -> Result<Vec<TargetOutcome>> {
        let ids: Vec<u64> = (0..rows.len() as u64).map(|k| first_row + k).collect();
        self.solve_targets_indexed(&ids, rows, seeds)
    }

    /// Each row's poses as rigid transforms, one a target; an error names the row
    /// and target of one that is not.
    fn checked_rows(&self, ids: &[u64], rows: &[Vec<DAffine3>]) -> Result<Vec<Vec<Iso>>> {
        let n = self.set.specs.len();
        if ids.len() != rows.len() {
            return Err(Error::param("rows", ids.len(), "need one row index a row"));
        }
        let mut poses = Vec::with_capacity(rows.len());
        for (r, &row) in rows.iter().zip(ids) {
            if r.len() != n {
                return Err(Error::param(
                    "targets",
                    r.len(),
                    format!("row {row}: need {n} poses, one a target"),
                ));
            }
            let mut p = Vec::with_capacity(n);
            for (t, pose) in r.iter().enumerate() {
                let iso = Iso::from(*pose).as_target().map_err(|m| {
                    Error::param("targets", &self.labels[t], format!("row {row}: {m}"))
                })?;
                p.push(iso);
            }
            poses.push(p);
        }
        Ok(poses)
    }

    /// Solves `rows[k]` as row `ids[k]` (which keys its random starts), from
    /// `seeds[k]` when given.
    pub fn solve_targets_indexed(
        &self,
        ids: &[u64],
        rows: &[Vec<DAffine3>],
        seeds: Option<&[Vec<f64>]>,
    ) -> Result<Vec<TargetOutcome>> {
        let poses = self.checked_rows(ids, rows)?;
        if let Some(s) = seeds {
            if s.len() != rows.len() {
                return Err(Error::param("seeds", s.len(), "need one seed a row"));
            }
            let bad = |q: &Vec<f64>| q.len() != self.tree.n() || q.iter().any(|v| !v.is_finite());
            if let Some(k) = s.iter().position(bad) {
                return Err(Error::param(
                    "seeds",
                    ids[k],
                    format!("row {}: need {} finite values", ids[k], self.tree.n()),
                ));
            }
        }
        // Every row's start: its seed, else the tree's defaults; the chain groups
        // are solved first, and a row's converged ones are left as they are.
        let mut starts: Vec<Vec<f64>> = match seeds {
            Some(s) => s.to_vec(),
            None => vec![self.tree.default_vars(); rows.len()],
        };
        let mut skip = vec![vec![false; self.set.group_count()]; rows.len()];
        let mut chain_iters = vec![0usize; rows.len()];
        for c in &self.chains {
            let ps: Vec<super::Pose> = poses
                .iter()
                .zip(ids)
                .enumerate()
                .map(|(k, (p, &row))| {
                    let pose = super::Pose::new(p[c.target].into(), row);
                    match seeds {
                        Some(_) => pose.seeded(c.solver.clamped_seed(
                            &c.vars.iter().map(|&v| starts[k][v]).collect::<Vec<_>>(),
                        )),
                        None => pose,
                    }
                })
                .collect();
            let outs = c.solver.solve_poses(&ps)?;
            for (k, o) in outs.iter().enumerate() {
                let Some(best) = o.solutions.first() else {
                    continue;
                };
                for (&v, &q) in c.vars.iter().zip(&best.q) {
                    starts[k][v] = q;
                }
                skip[k][c.group] = o.converged();
                chain_iters[k] += o.iterations;
            }
        }
        Ok(poses
            .par_iter()
            .zip(ids)
            .enumerate()
            .map_init(TargetWork::default, |w, (k, (p, &row))| {
                let mut o = solve_row_skipping(
                    &self.tree,
                    &self.set,
                    p,
                    Some(&starts[k]),
                    None,
                    row,
                    &self.opts,
                    w,
                    &skip[k],
                );
                o.iterations += chain_iters[k];
                o
            })
            .collect())
    }
}

impl TargetSolver {
    /// Solves rows in order as one trajectory (retargeting, teleoperation): each row
    /// starts from the previous row's answer (the first from `start`: the free
    /// joints and the root's pose, else the tree's defaults), by the several-target
    /// LM for every group (the chain solver would not stay on the branch), random
    /// starts only where that fails. Returns each row's outcome and its largest
    /// joint step from the previous row (`None` for the first without `start`).
    /// `ids` key the rows' random starts.
    #[allow(clippy::type_complexity)]
    pub fn solve_trajectory(
        &self,
        ids: &[u64],
        rows: &[Vec<DAffine3>],
        start: Option<(Vec<f64>, DAffine3)>,
    ) -> Result<(Vec<TargetOutcome>, Vec<Option<f64>>)> {
        let poses = self.checked_rows(ids, rows)?;
        let mut prev: Option<(Vec<f64>, Iso)> = match start {
            Some((q, b)) => {
                if q.len() != self.tree.n() || q.iter().any(|v| !v.is_finite()) {
                    return Err(Error::param(
                        "seed",
                        q.len(),
                        format!("need {} finite joint values", self.tree.n()),
                    ));
                }
                Some((q, Iso::from(b)))
            }
            None => None,
        };
        let mut w = TargetWork::default();
        let mut outs = Vec::with_capacity(rows.len());
        let mut steps = Vec::with_capacity(rows.len());
        for (p, &row) in poses.iter().zip(ids) {
            let (seed, base) = match &prev {
                Some((q, b)) => (Some(q.as_slice()), Some(b)),
                None => (None, None),
            };
            let o = solve_row_skipping(
                &self.tree,
                &self.set,
                p,
                seed,
                base,
                row,
                &self.opts,
                &mut w,
                &[],
            );
            steps.push(
                prev.as_ref()
                    .map(|(q, _)| crate::solve::largest_step(q, &o.x)),
            );
            prev = Some((o.x.clone(), o.base));
            outs.push(o);
        }
        Ok((outs, steps))
    }
}

/// One sampled row of several targets: the free joints it came from, the root's
/// pose, and each target's pose (position targets: their positions).
#[derive(Clone, Debug)]
pub struct TargetSample {
    /// The free joints, inside their limits.
    pub q: Vec<f64>,
    /// The root's pose in the world (identity unless the base floats).
    pub base: DAffine3,
    /// Per target, `x y z qw qx qy qz` (a relative target's in its reference's
    /// frame).
    pub poses: Vec<[f64; 7]>,
}

impl TargetSolver {
    /// Targets reachable by construction: the poses of random configurations inside
    /// every limit (continuous joints in [−π, π]), row `k` from `seed` and `k`; with
    /// a floating base, the root at a random pose (within 1 of the origin, any
    /// rotation).
    pub fn sample(&self, rows: usize, seed: u64) -> Vec<TargetSample> {
        use crate::math::SplitMix64;
        let t = &self.tree;
        (0..rows as u64)
            .into_par_iter()
            .map(|k| {
                let mut rng = SplitMix64(seed ^ k.wrapping_mul(0xD1B5_4A32_D192_ED03) ^ 0x7A26);
                let pi = std::f64::consts::PI;
                let q: Vec<f64> = t
                    .vars
                    .iter()
                    .map(|v| rng.range(v.limits[0].max(-pi), v.limits[1].min(pi)))
                    .collect();
                let base = if self.opts.floating_base {
                    let u: [f64; 4] = std::array::from_fn(|_| rng.range(-1.0, 1.0));
                    let rot = glam::DQuat::from_xyzw(u[1], u[2], u[3], u[0] + 1e-3).normalize();
                    let p = glam::DVec3::new(
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                    );
                    DAffine3::from_rotation_translation(rot, p)
                } else {
                    DAffine3::IDENTITY
                };
                let frames = t.fk_all(&Iso::from(base), &q);
                let poses = self
                    .set
                    .specs
                    .iter()
                    .map(|s| {
                        let cur = frames[s.link].mul(&s.tool);
                        let p = match (s.reference, s.kind) {
                            (_, TargetKind::LookAt { axis }) => {
                                let a = cur.vector(axis);
                                Iso::trans(cur.t[0] + a[0], cur.t[1] + a[1], cur.t[2] + a[2])
                            }
                            (None, _) => cur,
                            (Some((r, off)), _) => frames[r].mul(&off).inverse().mul(&cur),
                        };
                        let [qw, qx, qy, qz] = p.to_quat();
                        [p.t[0], p.t[1], p.t[2], qw, qx, qy, qz]
                    })
                    .collect();
                TargetSample { q, base, poses }
            })
            .collect()
    }

    /// Whether each target is a whole pose (else a position).
    pub fn whole_poses(&self) -> Vec<bool> {
        self.set
            .specs
            .iter()
            .map(|s| s.kind == TargetKind::Pose)
            .collect()
    }
}
