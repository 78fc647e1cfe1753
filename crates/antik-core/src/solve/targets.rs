//! Several targets on one robot tree, solved together: each target a link's pose
//! (or position, or per-axis partial pose), in the root's frame or relative to
//! another link; one configuration meets them all.
//!
//! The targets are split into groups that share no variable (Baxter's two arms are
//! two groups; PR2's arms share the torso lift and are one); each group is solved by
//! damped least squares (Levenberg–Marquardt) on the stacked rows of its targets,
//! joint limits by an active set, from a seed and then from random starts until it
//! converges. A floating base adds six variables at the root (position, and a
//! rotation updated by the exponential map) and joins every target in one group.

use crate::error::{Error, Result};
use crate::math::{Iso, SplitMix64};
use crate::pose_error::{Tolerance, residual};
use crate::robot::{JointKind, Tree};

/// What a target asks of its link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TargetKind {
    /// The whole pose (position and rotation).
    Pose,
    /// The position only.
    Position,
    /// Look-at: the link's axis `axis` (a unit vector in the target's frame: the
    /// link's, or its tool's) points through the goal's position (a camera, a
    /// head); met when the angle between them is within the rotation tolerance.
    LookAt {
        /// The axis, in the target's frame.
        axis: [f64; 3],
    },
}

/// One target of a [`TargetSet`]: a frame on a link (the link's own, or a tool
/// frame at a fixed offset from it), to be brought to a pose given per row, in the
/// root's frame or in the frame of another link.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetSpec {
    /// `link`, or `link@reference` for a relative target.
    pub label: String,
    /// The link.
    pub link: usize,
    /// The frame on it, from the link's frame.
    pub tool: Iso,
    /// For a relative target: the link whose frame the pose is in, and the frame
    /// on it (from that link's frame).
    pub reference: Option<(usize, Iso)>,
    /// Pose or position.
    pub kind: TargetKind,
    /// When it counts as met (position only: the rotation tolerances are free).
    pub tol: Tolerance,
    /// Its weight in the objective: its rows are scaled by √weight.
    pub weight: f64,
}

impl TargetSpec {
    /// A target on link `link` of `tree` (by name) with no tool offset, unit weight
    /// and the tolerance `tol` (position only: rotation free).
    pub fn new(tree: &Tree, link: &str, kind: TargetKind, tol: (f64, f64)) -> Result<TargetSpec> {
        let l = find_link(tree, link)?;
        Ok(TargetSpec {
            label: link.to_string(),
            link: l,
            tool: Iso::IDENTITY,
            reference: None,
            kind,
            tol: match kind {
                TargetKind::Pose => Tolerance::Pose {
                    pos: tol.0,
                    rot: tol.1,
                },
                TargetKind::Position => Tolerance::position_only(tol.0),
                TargetKind::LookAt { .. } => Tolerance::Pose {
                    pos: tol.0,
                    rot: tol.1,
                },
            },
            weight: 1.0,
        })
    }

    /// The same target relative to link `reference` (by name).
    pub fn relative_to(mut self, tree: &Tree, reference: &str) -> Result<TargetSpec> {
        let r = find_link(tree, reference)?;
        self.label = format!("{}@{reference}", self.label);
        self.reference = Some((r, Iso::IDENTITY));
        Ok(self)
    }

    /// Its position and rotation errors and whether it is met, for its frame at
    /// `cur` and its goal at `goal` (look-at: the goal point's distance from the
    /// axis's ray, and the angle between the axis and the goal's direction).
    pub fn check(&self, cur: &Iso, goal: &Iso) -> (f64, f64, bool) {
        match self.kind {
            TargetKind::LookAt { axis } => {
                let (a, u, _) = look_at_vectors(cur, goal, axis);
                let c = cross(a, u);
                let sin = dot(c, c).sqrt();
                let angle = sin.atan2(dot(a, u));
                let dist = dot(sub(goal.t, cur.t), sub(goal.t, cur.t)).sqrt();
                let rot = match self.tol {
                    Tolerance::Pose { rot, .. } => rot,
                    Tolerance::Axes(t) => t[3..].iter().copied().fold(f64::INFINITY, f64::min),
                };
                let off = if angle < std::f64::consts::FRAC_PI_2 {
                    dist * sin
                } else {
                    dist
                };
                (off, angle, angle <= rot)
            }
            _ => self.tol.check(cur, goal),
        }
    }

    /// Rows of the stacked residual this target takes.
    fn rows(&self) -> usize {
        match (self.kind, &self.tol) {
            (TargetKind::Position | TargetKind::LookAt { .. }, _) => 3,
            (_, Tolerance::Pose { .. }) => 6,
            (_, Tolerance::Axes(t)) => t.iter().filter(|v| v.is_finite()).count(),
        }
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// A look-at target's axis in the world `a`, the unit direction `u` from its frame
/// to the goal's position, and their distance.
fn look_at_vectors(cur: &Iso, goal: &Iso, axis: [f64; 3]) -> ([f64; 3], [f64; 3], f64) {
    let a = cur.vector(axis);
    let d = sub(goal.t, cur.t);
    let l = dot(d, d).sqrt().max(1e-12);
    (a, [d[0] / l, d[1] / l, d[2] / l], l)
}

/// A look-at target's 3 rows: the residual `−a × u` and, per 6-row world column
/// `[v; ω]` of the target's frame, `d(a × u) = (ω × a) × u + a × du` with `du = −(I −
/// u·uᵀ)·v / |d|`; scaled by √weight.
fn look_at_rows(
    s: &TargetSpec,
    cur: &Iso,
    goal: &Iso,
    axis: [f64; 3],
    row: usize,
    e: &mut [f64],
    jac: Option<(&mut [f64], &[[f64; 6]])>,
) -> usize {
    let w = s.weight.sqrt();
    let (a, u, l) = look_at_vectors(cur, goal, axis);
    let f = cross(a, u);
    for r in 0..3 {
        e[row + r] = -w * f[r];
    }
    if let Some((jm, j6)) = jac {
        let nc = j6.len();
        for (c, col) in j6.iter().enumerate() {
            let v = [col[0], col[1], col[2]];
            let om = [col[3], col[4], col[5]];
            let da = cross(om, a);
            let vu = dot(v, u);
            let du = [
                -(v[0] - vu * u[0]) / l,
                -(v[1] - vu * u[1]) / l,
                -(v[2] - vu * u[2]) / l,
            ];
            let df = cross(da, u);
            let df2 = cross(a, du);
            for r in 0..3 {
                jm[(row + r) * nc + c] = w * (df[r] + df2[r]);
            }
        }
    }
    3
}

/// The link named `name`, or an error that lists the tree's links.
pub fn find_link(tree: &Tree, name: &str) -> Result<usize> {
    tree.link(name).ok_or_else(|| {
        let names: Vec<&str> = tree.links.iter().map(|l| l.name.as_str()).collect();
        Error::param(
            "target",
            crate::text::clip(name, 80),
            format!(
                "the robot has no link of that name (links: {})",
                crate::text::clip(&names.join(", "), 600)
            ),
        )
    })
}

/// Settings of a several-target solve.
#[derive(Clone, Debug)]
pub struct TargetOptions {
    /// Most starts a group tries (the seed first, then random configurations).
    pub starts: usize,
    /// Most LM iterations a start takes.
    pub iterations: usize,
    /// The root's pose is six more variables (a humanoid's, a quadruped's pelvis).
    pub floating_base: bool,
    /// Keys every row's random starts (with its row index).
    pub seed: u64,
    /// A group of one target whose joints form a chain from the root is solved by
    /// the chain solver (the colony with its local search), the several-target LM
    /// only where that does not converge.
    pub chains: bool,
    /// Where the chain solver's ants start ([`crate::solve::Starts::Colony`], or random multistart
    /// with the same kernel), for the ablation.
    pub chain_starts: crate::solve::Starts,
    /// The chain solver's backend (the several-target LM runs on the CPU, in f64).
    pub backend: crate::kernel::Backend,
    /// A posture goal, below the targets: once a group meets them, steps in the
    /// null space of its targets move its joints towards the posture.
    pub posture: Option<Posture>,
}

/// A posture goal: stay near `reference` (the variables; `None`: the middle of
/// every limit, which is also the joint-limit margin goal), weighted per joint by
/// `weight` (robot units and radians alike; 0 leaves a joint out). It never costs
/// a target: a step that loses one is undone.
#[derive(Clone, Debug, PartialEq)]
pub struct Posture {
    /// The posture, one value a variable, or `None` for the middle of the limits
    /// (a continuous joint's middle is 0).
    pub reference: Option<Vec<f64>>,
    /// The goal's weight per variable (empty: 1 for every one).
    pub weight: Vec<f64>,
    /// Most null-space rounds a group takes (each one step and its restoring LM).
    pub rounds: usize,
}

impl Default for TargetOptions {
    fn default() -> Self {
        TargetOptions {
            starts: 20,
            iterations: 100,
            floating_base: false,
            seed: 0,
            chains: true,
            chain_starts: crate::solve::Starts::Colony,
            backend: crate::kernel::Backend::Cpu,
            posture: None,
        }
    }
}

impl TargetOptions {
    /// Checks the values for a tree of `n` free joints, naming the option.
    pub fn check(&self, n: usize) -> Result<()> {
        if !(1..=100_000).contains(&self.starts) {
            return Err(Error::param("restarts", self.starts, "must be 1 to 100000"));
        }
        if let Some(p) = &self.posture {
            if let Some(r) = p.reference.as_ref().filter(|r| r.len() != n) {
                return Err(Error::param(
                    "posture",
                    r.len(),
                    format!("need {n} values, one a free joint"),
                ));
            }
            if !p.weight.is_empty() && p.weight.len() != n {
                return Err(Error::param(
                    "posture",
                    p.weight.len(),
                    format!("weights: need {n} values or none"),
                ));
            }
            if p.weight.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
                return Err(Error::param(
                    "posture",
                    "weight",
                    "each weight must be a number ≥ 0",
                ));
            }
            if p.reference
                .as_ref()
                .is_some_and(|r| r.iter().any(|v| !v.is_finite()))
            {
                return Err(Error::param("posture", "reference", "must be finite"));
            }
        }
        if !(1..=100_000).contains(&self.iterations) {
            return Err(Error::param(
                "start_iter",
                self.iterations,
                "must be 1 to 100000",
            ));
        }
        Ok(())
    }
}

/// A group of targets that share variables, solved together.
#[derive(Clone, Debug)]
struct Group {
    /// Its targets (indices into the set's specs).
    targets: Vec<usize>,
    /// Its variables, increasing.
    vars: Vec<usize>,
    /// Whether the floating base's six variables are in it (first).
    base: bool,
    /// The links whose frames its targets need, in order.
    order: Vec<usize>,
    /// Rows of its stacked residual.
    rows: usize,
    /// Per target (in `targets`' order): the moving links above its link, each
    /// with its joint and column, and the same above its reference (signed −1).
    paths: Vec<(Vec<Step>, Vec<Step>)>,
}

/// One joint on the way from a target's link to the root: the moving link (its
/// frame's origin and axis), its joint and the column of the joint's variable.
#[derive(Clone, Copy, Debug)]
struct Step {
    link: u32,
    joint: u32,
    col: u32,
}

/// The targets of a solve, checked against the tree, and split into groups that
/// share no variable.
#[derive(Clone, Debug)]
pub struct TargetSet {
    /// The targets, in the order the poses of a row come.
    pub specs: Vec<TargetSpec>,
    groups: Vec<Group>,
    floating: bool,
}

/// The variables that move link `l` (through the joints from the root down).
fn vars_moving(tree: &Tree, l: usize) -> Vec<usize> {
    let mut v: Vec<usize> = tree
        .moving_ancestors(l)
        .iter()
        .filter_map(|&k| tree.links[k].joint)
        .map(|j| tree.joints[j].var)
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

impl TargetSet {
    /// Checks the targets on `tree` (a link no joint moves, a relative target
    /// whose two links are one or move together, a label twice) and groups them.
    pub fn new(tree: &Tree, specs: Vec<TargetSpec>, floating_base: bool) -> Result<TargetSet> {
        if specs.is_empty() {
            return Err(Error::param("targets", "none", "give at least one target"));
        }
        let mut vars_of = Vec::new();
        for (i, s) in specs.iter().enumerate() {
            if specs[..i].iter().any(|o| o.label == s.label) {
                return Err(Error::param(
                    "target",
                    &s.label,
                    "is given twice (one target a link, or give another a different reference)",
                ));
            }
            if !(s.weight.is_finite() && s.weight > 0.0) {
                return Err(Error::param(
                    "weight",
                    format!("{}={}", s.label, s.weight),
                    "must be a positive number",
                ));
            }
            s.tol.validate()?;
            if let TargetKind::LookAt { axis } = s.kind {
                let n = dot(axis, axis).sqrt();
                if !(n.is_finite() && (n - 1.0).abs() < 1e-6) {
                    return Err(Error::param(
                        "look_at",
                        &s.label,
                        "the axis must be finite and not zero",
                    ));
                }
                if s.reference.is_some() {
                    return Err(Error::param(
                        "look_at",
                        &s.label,
                        "a look-at target is in the root's frame, not relative to a link",
                    ));
                }
            }
            let name = |l: usize| tree.links[l].name.clone();
            let mut v = vars_moving(tree, s.link);
            if let Some((r, _)) = s.reference {
                if r == s.link {
                    return Err(Error::param(
                        "target",
                        &s.label,
                        "a relative target needs two different links",
                    ));
                }
                // Variables above both links move them together: they drop out.
                let rv = vars_moving(tree, r);
                let mut d: Vec<usize> = v
                    .iter()
                    .chain(&rv)
                    .copied()
                    .filter(|x| !(v.contains(x) && rv.contains(x)))
                    .collect();
                d.sort_unstable();
                d.dedup();
                if d.is_empty() {
                    return Err(Error::param(
                        "target",
                        &s.label,
                        format!(
                            "no joint moves link `{}` relative to link `{}`",
                            name(s.link),
                            name(r)
                        ),
                    ));
                }
                v = d;
            } else if v.is_empty() && !floating_base {
                return Err(Error::param(
                    "target",
                    &s.label,
                    format!(
                        "no joint moves link `{}` (it is fixed to the root `{}`)",
                        name(s.link),
                        name(0)
                    ),
                ));
            }
            vars_of.push(v);
        }
        let groups = group(tree, &specs, &vars_of, floating_base);
        Ok(TargetSet {
            specs,
            groups,
            floating: floating_base,
        })
    }

    /// Whether the root's pose is solved for.
    pub fn floating_base(&self) -> bool {
        self.floating
    }

    /// Number of groups that share no variable.
    pub fn group_count(&self) -> usize {
        self.groups.len()
    }

    /// Each group's targets (indices into `specs`), variables, and whether the
    /// floating base is in it.
    pub fn groups(&self) -> Vec<(&[usize], &[usize], bool)> {
        self.groups
            .iter()
            .map(|g| (g.targets.as_slice(), g.vars.as_slice(), g.base))
            .collect()
    }
}

/// Splits targets into groups that share variables (union–find); with a floating
/// base every target not relative is in one group with the base.
fn group(tree: &Tree, specs: &[TargetSpec], vars_of: &[Vec<usize>], floating: bool) -> Vec<Group> {
    let n = specs.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], i: usize) -> usize {
        let mut i = i;
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let moved_by_base = |i: usize| floating && specs[i].reference.is_none();
    for a in 0..n {
        for b in a + 1..n {
            let share = vars_of[a].iter().any(|v| vars_of[b].contains(v))
                || (moved_by_base(a) && moved_by_base(b));
            if share {
                let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
                parent[ra] = rb;
            }
        }
    }
    let mut groups: Vec<Group> = Vec::new();
    let mut root_of: Vec<usize> = Vec::new();
    for i in 0..n {
        let r = find(&mut parent, i);
        let g = match root_of.iter().position(|&x| x == r) {
            Some(g) => g,
            None => {
                root_of.push(r);
                groups.push(Group {
                    targets: Vec::new(),
                    vars: Vec::new(),
                    base: false,
                    order: Vec::new(),
                    rows: 0,
                    paths: Vec::new(),
                });
                groups.len() - 1
            }
        };
        let grp = &mut groups[g];
        grp.targets.push(i);
        grp.vars.extend(&vars_of[i]);
        grp.base |= moved_by_base(i);
        grp.rows += specs[i].rows();
    }
    for g in &mut groups {
        g.vars.sort_unstable();
        g.vars.dedup();
        let mut links: Vec<usize> = Vec::new();
        for &t in &g.targets {
            links.push(specs[t].link);
            if let Some((r, _)) = specs[t].reference {
                links.push(r);
            }
        }
        g.order = tree.frame_order(&links);
        let nb = if g.base { 6 } else { 0 };
        let steps = |l: usize| -> Vec<Step> {
            tree.moving_ancestors(l)
                .into_iter()
                .filter_map(|k| {
                    let j = tree.links[k].joint?;
                    let c = g.vars.binary_search(&tree.joints[j].var).ok()?;
                    Some(Step {
                        link: k as u32,
                        joint: j as u32,
                        col: (nb + c) as u32,
                    })
                })
                .collect()
        };
        g.paths = g
            .targets
            .iter()
            .map(|&t| {
                let r = specs[t].reference.map_or_else(Vec::new, |(r, _)| steps(r));
                (steps(specs[t].link), r)
            })
            .collect();
    }
    groups
}

/// One row's answer.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetOutcome {
    /// The variables (the tree's, in order).
    pub x: Vec<f64>,
    /// The root's pose (identity unless the base floats).
    pub base: Iso,
    /// Every target met inside every limit.
    pub converged: bool,
    /// Per target: position and rotation error (as [`Tolerance::check`] reports).
    pub errors: Vec<(f64, f64)>,
    /// LM iterations over all starts and groups.
    pub iterations: usize,
    /// Starts tried, summed over the groups.
    pub starts: usize,
}

impl TargetOutcome {
    /// The largest position and rotation errors over the targets.
    pub fn worst(&self) -> (f64, f64) {
        self.errors
            .iter()
            .fold((0.0f64, 0.0f64), |(p, r), &(a, b)| (p.max(a), r.max(b)))
    }
}

/// Scratch space of one solve, reused across rows.
#[derive(Clone, Debug, Default)]
pub struct TargetWork {
    frames: Vec<Iso>,
    frames_n: Vec<Iso>,
    j6: Vec<[f64; 6]>,
    jac: Vec<f64>,
    e: Vec<f64>,
    en: Vec<f64>,
    a: Vec<f64>,
    g: Vec<f64>,
    m: Vec<f64>,
    step: Vec<f64>,
    held: Vec<bool>,
    free: Vec<usize>,
    rhs: Vec<f64>,
    scale: Vec<f64>,
    nz: Vec<usize>,
    nz_at: Vec<usize>,
    wh: Vec<f64>,
    xn: Vec<f64>,
}

impl TargetWork {
    /// The buffers sized for a group of `m` rows and `nc` unknowns, of a tree of
    /// `n` variables.
    fn size(&mut self, m: usize, nc: usize, n: usize) {
        self.jac.resize(m * nc, 0.0);
        self.e.resize(m, 0.0);
        self.en.resize(m, 0.0);
        self.a.resize(nc * nc, 0.0);
        self.g.resize(nc, 0.0);
        self.step.resize(nc, 0.0);
        self.held.resize(nc, false);
        self.rhs.resize(nc.max(m), 0.0);
        self.m.resize((nc * nc).max(m * m), 0.0);
        self.xn.resize(n, 0.0);
        self.j6.resize(nc, [0.0; 6]);
    }
}

/// The world pose each target of a group is to reach, and where its frame is.
#[inline]
fn goal_and_current(tree: &Tree, s: &TargetSpec, pose: &Iso, frames: &[Iso]) -> (Iso, Iso) {
    let cur = tree.link_frame(s.link, frames).mul(&s.tool);
    let goal = match s.reference {
        None => *pose,
        Some((r, off)) => tree.link_frame(r, frames).mul(&off).mul(pose),
    };
    (goal, cur)
}

/// Adds to `jac` (6-row columns) the columns of the joints on `steps`, for the
/// world point `p`, with sign `sign`.
#[inline]
fn add_columns(
    tree: &Tree,
    steps: &[Step],
    p: [f64; 3],
    frames: &[Iso],
    sign: f64,
    jac: &mut [[f64; 6]],
) {
    for st in steps {
        let t = &tree.joints[st.joint as usize];
        let f = &frames[st.link as usize];
        let a = f.vector(t.axis);
        let w = sign * t.multiplier;
        let c = &mut jac[st.col as usize];
        match t.kind {
            JointKind::Revolute => {
                let d = [p[0] - f.t[0], p[1] - f.t[1], p[2] - f.t[2]];
                c[0] += w * (a[1] * d[2] - a[2] * d[1]);
                c[1] += w * (a[2] * d[0] - a[0] * d[2]);
                c[2] += w * (a[0] * d[1] - a[1] * d[0]);
                c[3] += w * a[0];
                c[4] += w * a[1];
                c[5] += w * a[2];
            }
            JointKind::Prismatic => {
                c[0] += w * a[0];
                c[1] += w * a[1];
                c[2] += w * a[2];
            }
        }
    }
}

/// A target's rows of the residual: `e6` (world frame) reduced to the rows its kind
/// and tolerance constrain (per axis: in the goal's frame), scaled by √weight, at
/// `row` of `e`; returns how many.
fn target_residual(s: &TargetSpec, goal: &Iso, e6: &[f64; 6], row: usize, e: &mut [f64]) -> usize {
    let w = s.weight.sqrt();
    match (s.kind, &s.tol) {
        (TargetKind::Position, _) | (_, Tolerance::Pose { .. }) => {
            let k = s.rows();
            for r in 0..k {
                e[row + r] = w * e6[r];
            }
            k
        }
        (_, Tolerance::Axes(tol)) => {
            let et = crate::pose_error::to_target_frame(goal, e6);
            let kept = (0..6).filter(|&r| tol[r].is_finite());
            let mut k = 0;
            for (i, r) in kept.enumerate() {
                e[row + i] = w * et[r];
                k = i + 1;
            }
            k
        }
    }
}

/// The same rows of the Jacobian: the 6-row world columns `j6`, reduced and scaled
/// as [`target_residual`] does, at `row` of the row-major `jac` (`j6.len()` columns).
fn target_jacobian(s: &TargetSpec, goal: &Iso, j6: &mut [[f64; 6]], row: usize, jac: &mut [f64]) {
    let w = s.weight.sqrt();
    let nc = j6.len();
    let keep: [bool; 6] = match (s.kind, &s.tol) {
        (TargetKind::Position, _) => [true, true, true, false, false, false],
        (_, Tolerance::Pose { .. }) => [true; 6],
        (_, Tolerance::Axes(tol)) => {
            for c in j6.iter_mut() {
                *c = crate::pose_error::to_target_frame(goal, c);
            }
            tol.map(|t| t.is_finite())
        }
    };
    for (k, r) in (0..6).filter(|&r| keep[r]).enumerate() {
        for (c, col) in j6.iter().enumerate() {
            jac[(row + k) * nc + c] = w * col[r];
        }
    }
}

/// The stacked residual of a group (into `e`) and, when `jac` is given, its
/// Jacobian (row-major, `nc` columns: the base's six first when it floats, then the
/// group's variables); returns the cost Σe² and whether every target is met.
#[allow(clippy::too_many_arguments)]
fn group_rows(
    tree: &Tree,
    set: &TargetSet,
    g: &Group,
    poses: &[Iso],
    base: &Iso,
    frames: &[Iso],
    e: &mut [f64],
    jac: Option<(&mut [f64], &mut [[f64; 6]])>,
) -> (f64, bool) {
    let mut row = 0;
    let mut met = true;
    let mut jac = jac;
    for (k, &t) in g.targets.iter().enumerate() {
        let s = &set.specs[t];
        let (goal, cur) = goal_and_current(tree, s, &poses[t], frames);
        met &= s.check(&cur, &goal).2;
        if let TargetKind::LookAt { axis } = s.kind {
            let j = match jac.as_mut() {
                Some((jm, j6)) => {
                    for c in j6.iter_mut() {
                        *c = [0.0; 6];
                    }
                    add_columns(tree, &g.paths[k].0, cur.t, frames, 1.0, j6);
                    if g.base {
                        base_columns(base, &cur, j6);
                    }
                    Some((&mut **jm, &**j6))
                }
                None => None,
            };
            row += look_at_rows(s, &cur, &goal, axis, row, e, j);
            continue;
        }
        let e6 = residual(&cur, &goal);
        let rows = target_residual(s, &goal, &e6, row, e);
        if let Some((jm, j6)) = jac.as_mut() {
            for c in j6.iter_mut() {
                *c = [0.0; 6];
            }
            let (up, down) = &g.paths[k];
            add_columns(tree, up, cur.t, frames, 1.0, j6);
            if s.reference.is_some() {
                add_columns(tree, down, goal.t, frames, -1.0, j6);
            } else if g.base {
                base_columns(base, &cur, j6);
            }
            target_jacobian(s, &goal, j6, row, jm);
        }
        row += rows;
    }
    let cost = e[..row].iter().map(|v| v * v).sum();
    (cost, met)
}

/// Adds the floating base's six columns (first) for the frame `cur`: `δv` moves
/// every point, `δω` turns it about the base's origin.
fn base_columns(base: &Iso, cur: &Iso, j6: &mut [[f64; 6]]) {
    let d = [
        cur.t[0] - base.t[0],
        cur.t[1] - base.t[1],
        cur.t[2] - base.t[2],
    ];
    // e_k × d, for k = x, y, z.
    let cross = [[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]];
    for k in 0..3 {
        j6[k][k] += 1.0;
        for r in 0..3 {
            j6[3 + k][r] += cross[k][r];
        }
        j6[3 + k][3 + k] += 1.0;
    }
}

/// The rotation `exp(w)` (Rodrigues) as a transform.
fn exp_rot(w: [f64; 3]) -> Iso {
    let th = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    if th < 1e-300 {
        return Iso::IDENTITY;
    }
    crate::robot::tree::motion(JointKind::Revolute, [w[0] / th, w[1] / th, w[2] / th], th)
}

/// Group `g`'s LM from the variables `x` and base `base` (updated in place):
/// returns the iterations used and whether every target of the group is met.
#[allow(clippy::too_many_arguments)]
fn lm_group(
    tree: &Tree,
    set: &TargetSet,
    g: &Group,
    poses: &[Iso],
    x: &mut [f64],
    base: &mut Iso,
    max_iter: usize,
    w: &mut TargetWork,
) -> (usize, bool, f64) {
    let nb = if g.base { 6 } else { 0 };
    let nc = nb + g.vars.len();
    let m = g.rows;
    w.size(m, nc, x.len());
    tree.frames_into(base, x, &g.order, &mut w.frames);
    let (mut cost, mut met) = group_rows(tree, set, g, poses, base, &w.frames, &mut w.e, None);
    let mut lambda = 1e-3;
    let mut it = 0;
    // Once met, a few more steps take the error towards the floor (as the chain's
    // polish does); a start whose cost has not halved in ten steps is stalled.
    let mut polish = 0;
    let mut earlier = cost;
    while it < max_iter && polish < POLISH_STEPS {
        if met {
            polish += 1;
        } else if it > 0 && it % STALL_WINDOW == 0 {
            if cost > STALL_RATIO * earlier {
                break;
            }
            earlier = cost;
        }
        it += 1;
        group_rows(
            tree,
            set,
            g,
            poses,
            base,
            &w.frames,
            &mut w.e,
            Some((&mut w.jac, &mut w.j6)),
        );
        let rows_form = m < nc;
        if rows_form {
            row_equations(m, nc, w);
        } else {
            normal_equations(&w.jac, &w.e, m, nc, &mut w.a, &mut w.g);
        }
        let step = Trial {
            tree,
            set,
            g,
            poses,
            rows_form,
        };
        match step.take(x, base, cost, &mut lambda, w) {
            Some((cn, mn)) => {
                cost = cn;
                // Polishing keeps only what still meets the targets.
                met |= mn;
            }
            None => break,
        }
    }
    (it, met, cost)
}

/// The posture's reference value and weight of variable `v`.
fn posture_of(tree: &Tree, p: &Posture, v: usize) -> (f64, f64) {
    let [lo, hi] = tree.vars[v].limits;
    let r = match &p.reference {
        Some(r) => r[v],
        None if lo.is_finite() && hi.is_finite() => 0.5 * (lo + hi),
        None => 0.0,
    };
    (r, p.weight.get(v).copied().unwrap_or(1.0))
}

/// The posture's cost of group `g`'s variables.
fn posture_cost(tree: &Tree, g: &Group, p: &Posture, x: &[f64]) -> f64 {
    g.vars
        .iter()
        .map(|&v| {
            let (r, w) = posture_of(tree, p, v);
            w * (x[v] - r) * (x[v] - r)
        })
        .sum()
}

/// Null-space rounds towards the posture on a group that meets its targets: the
/// posture's gradient step projected off the targets' rows (`d = v − Jᵀ(JJᵀ +
/// εI)⁻¹Jv`), the joints clamped, then the LM restores the targets; a round that
/// loses a target or does not lower the posture's cost is undone and ends the pass.
/// Returns the LM iterations spent.
#[allow(clippy::too_many_arguments)]
fn posture_pass(
    tree: &Tree,
    set: &TargetSet,
    g: &Group,
    poses: &[Iso],
    x: &mut [f64],
    base: &mut Iso,
    p: &Posture,
    w: &mut TargetWork,
) -> usize {
    let nb = if g.base { 6 } else { 0 };
    let (m, nc) = (g.rows, nb + g.vars.len());
    let mut spent = 0;
    let mut cost = posture_cost(tree, g, p, x);
    // The group may come from the chain solver: no LM has sized the buffers yet.
    w.size(m, nc, x.len());
    for _ in 0..p.rounds {
        tree.frames_into(base, x, &g.order, &mut w.frames);
        group_rows(
            tree,
            set,
            g,
            poses,
            base,
            &w.frames,
            &mut w.e,
            Some((&mut w.jac, &mut w.j6)),
        );
        // The posture's step, all columns (the base's 0).
        let mut v = vec![0.0; nc];
        for (c, &var) in g.vars.iter().enumerate() {
            let (r, wt) = posture_of(tree, p, var);
            v[nb + c] = 0.5 * wt.min(1.0) * (r - x[var]);
        }
        // y = (JJᵀ + εI)⁻¹ J v; d = v − Jᵀ y.
        let mut jj = vec![0.0; m * m];
        let mut y: Vec<f64> = (0..m)
            .map(|r| (0..nc).map(|c| w.jac[r * nc + c] * v[c]).sum())
            .collect();
        for i in 0..m {
            for k in 0..m {
                jj[i * m + k] = (0..nc).map(|c| w.jac[i * nc + c] * w.jac[k * nc + c]).sum();
            }
            jj[i * m + i] += 1e-9;
        }
        if !super::lm::cholesky_solve(&mut jj, &mut y, m) {
            break;
        }
        let (x0, b0) = (x.to_vec(), *base);
        for (c, &var) in g.vars.iter().enumerate() {
            let d = v[nb + c] - (0..m).map(|r| w.jac[r * nc + nb + c] * y[r]).sum::<f64>();
            let [lo, hi] = tree.vars[var].limits;
            x[var] = (x[var] + d).clamp(lo, hi);
        }
        let (it, ok, _) = lm_group(tree, set, g, poses, x, base, 10, w);
        spent += it;
        let c = posture_cost(tree, g, p, x);
        if !ok || c >= cost * (1.0 - 1e-9) {
            x.copy_from_slice(&x0);
            *base = b0;
            break;
        }
        cost = c;
    }
    spent
}

/// With a seed, the first restarts: the seed moved this fraction of the way to a
/// uniform random configuration.
const NEAR_SEED: [f64; 3] = [0.05, 0.15, 0.35];

/// One LM iteration's trials of a group: what they need besides the state.
struct Trial<'a> {
    tree: &'a Tree,
    set: &'a TargetSet,
    g: &'a Group,
    poses: &'a [Iso],
    rows_form: bool,
}

impl Trial<'_> {
    /// Up to eight damped steps from the equations in `w`, λ raised after each
    /// that does not lower `cost`; the first that does is taken (`x`, `base` and
    /// the frames updated, λ lowered): its cost and whether the targets are met.
    /// `None` when none does.
    fn take(
        &self,
        x: &mut [f64],
        base: &mut Iso,
        cost: f64,
        lambda: &mut f64,
        w: &mut TargetWork,
    ) -> Option<(f64, bool)> {
        let (tree, g) = (self.tree, self.g);
        let nb = if g.base { 6 } else { 0 };
        let (m, nc) = (g.rows, nb + g.vars.len());
        for _ in 0..8 {
            let solved = if self.rows_form {
                damped_row_step(tree, g, x, nb, m, nc, *lambda, w)
            } else {
                damped_step(tree, g, x, nb, nc, *lambda, w)
            };
            if !solved {
                *lambda *= 10.0;
                continue;
            }
            w.xn.copy_from_slice(x);
            for (c, &v) in g.vars.iter().enumerate() {
                let lim = tree.vars[v].limits;
                w.xn[v] = (x[v] + w.step[nb + c]).clamp(lim[0], lim[1]);
            }
            let bn = if g.base {
                stepped_base(base, &w.step)
            } else {
                *base
            };
            std::mem::swap(&mut w.frames, &mut w.frames_n);
            tree.frames_into(&bn, &w.xn, &g.order, &mut w.frames);
            let (cn, mn) = group_rows(
                tree, self.set, g, self.poses, &bn, &w.frames, &mut w.en, None,
            );
            if cn < cost {
                x.copy_from_slice(&w.xn);
                *base = bn;
                *lambda = (*lambda / 5.0).max(1e-12);
                return Some((cn, mn));
            }
            std::mem::swap(&mut w.frames, &mut w.frames_n);
            *lambda *= 8.0;
        }
        None
    }
}

/// Steps of the polish once a group meets its targets.
const POLISH_STEPS: usize = 2;
/// A start is stalled when its cost is above `STALL_RATIO` times the cost
/// `STALL_WINDOW` steps before.
const STALL_WINDOW: usize = 10;
const STALL_RATIO: f64 = 0.5;

/// The Gauss–Newton normal equations `a = JᵀJ`, `g = Jᵀe` of the row-major `jac`
/// (`m` × `nc`).
#[inline]
fn normal_equations(jac: &[f64], e: &[f64], m: usize, nc: usize, a: &mut [f64], g: &mut [f64]) {
    a[..nc * nc].fill(0.0);
    g[..nc].fill(0.0);
    for r in 0..m {
        let row = &jac[r * nc..(r + 1) * nc];
        let er = e[r];
        for i in 0..nc {
            let ji = row[i];
            if ji == 0.0 {
                continue;
            }
            g[i] += ji * er;
            let ai = &mut a[i * nc..i * nc + i + 1];
            for (j, aij) in ai.iter_mut().enumerate() {
                *aij += ji * row[j];
            }
        }
    }
    for i in 0..nc {
        for j in 0..i {
            a[j * nc + i] = a[i * nc + j];
        }
    }
}

/// For the row form (fewer rows than unknowns): the gradient `g = Jᵀe`, each
/// column's Marquardt scale `1/(1 + ‖J_c‖²)`, its nonzero rows, and
/// `W = Σ_c J_c·J_cᵀ / (1 + ‖J_c‖²)` (m × m) into `w.a`.
fn row_equations(m: usize, nc: usize, w: &mut TargetWork) {
    let (jac, e) = (&w.jac, &w.e);
    w.g[..nc].fill(0.0);
    w.scale.resize(nc, 0.0);
    w.nz.clear();
    w.nz_at.clear();
    for c in 0..nc {
        w.nz_at.push(w.nz.len());
        let mut d = 0.0;
        for r in 0..m {
            let v = jac[r * nc + c];
            if v != 0.0 {
                w.nz.push(r);
                d += v * v;
                w.g[c] += v * e[r];
            }
        }
        w.scale[c] = 1.0 / (1.0 + d);
    }
    w.nz_at.push(w.nz.len());
    w.a.resize(m * m, 0.0);
    w.a[..m * m].fill(0.0);
    for c in 0..nc {
        add_outer(
            &w.jac,
            &w.nz[w.nz_at[c]..w.nz_at[c + 1]],
            c,
            nc,
            w.scale[c],
            m,
            &mut w.a,
        );
    }
}

/// `a += s · J_c·J_cᵀ` over the column's nonzero rows `rows`.
#[inline]
fn add_outer(jac: &[f64], rows: &[usize], c: usize, nc: usize, s: f64, m: usize, a: &mut [f64]) {
    for &i in rows {
        let vi = s * jac[i * nc + c];
        for &j in rows {
            a[i * m + j] += vi * jac[j * nc + c];
        }
    }
}

/// The damped step in the row form: `(W_free + λI)·y = e`, then `step_c = J_cᵀy /
/// (1 + ‖J_c‖²)` for the free columns, which is the Marquardt step of
/// [`damped_step`]; the same active set (a held column's outer product taken out
/// of `W`).
#[allow(clippy::too_many_arguments)]
fn damped_row_step(
    tree: &Tree,
    g: &Group,
    x: &[f64],
    nb: usize,
    m: usize,
    nc: usize,
    lambda: f64,
    w: &mut TargetWork,
) -> bool {
    let outward = |c: usize, s: f64| {
        let v = g.vars[c];
        let [lo, hi] = tree.vars[v].limits;
        (x[v] <= lo && s < 0.0) || (x[v] >= hi && s > 0.0)
    };
    for i in 0..nc {
        w.held[i] = i >= nb && outward(i - nb, w.g[i]);
    }
    w.wh.resize(m * m, 0.0);
    w.wh.copy_from_slice(&w.a[..m * m]);
    for c in (0..nc).filter(|&c| w.held[c]) {
        let rows = &w.nz[w.nz_at[c]..w.nz_at[c + 1]];
        add_outer(&w.jac, rows, c, nc, -w.scale[c], m, &mut w.wh);
    }
    for _ in 0..=nc {
        w.m[..m * m].copy_from_slice(&w.wh);
        for i in 0..m {
            w.m[i * m + i] += lambda;
        }
        w.rhs[..m].copy_from_slice(&w.e[..m]);
        if !super::lm::cholesky_solve(&mut w.m[..m * m], &mut w.rhs[..m], m) {
            return false;
        }
        let mut changed = false;
        for c in 0..nc {
            if w.held[c] {
                w.step[c] = 0.0;
                continue;
            }
            let rows = &w.nz[w.nz_at[c]..w.nz_at[c + 1]];
            let v: f64 = rows.iter().map(|&r| w.jac[r * nc + c] * w.rhs[r]).sum();
            w.step[c] = v * w.scale[c];
        }
        for c in nb..nc {
            if !w.held[c] && outward(c - nb, w.step[c]) {
                w.held[c] = true;
                changed = true;
                let rows = &w.nz[w.nz_at[c]..w.nz_at[c + 1]];
                add_outer(&w.jac, rows, c, nc, -w.scale[c], m, &mut w.wh);
            }
        }
        if !changed {
            break;
        }
    }
    true
}

/// The base moved by the step's first six values: `δv`, then the rotation `δω`
/// applied on the left.
fn stepped_base(base: &Iso, s: &[f64]) -> Iso {
    let r = exp_rot([s[3], s[4], s[5]]).mul(&Iso {
        r: base.r,
        t: [0.0; 3],
    });
    Iso {
        r: r.r,
        t: [base.t[0] + s[0], base.t[1] + s[1], base.t[2] + s[2]],
    }
}

/// The damped step `(a + λ(I + diag a))·step = g` into `w.step`, with an active
/// set: a joint at a limit that the step would push past is held (its step 0) and
/// the rest solved again. The first guess holds those that the gradient pushes
/// past. False when the system could not be solved (a larger λ is then tried).
fn damped_step(
    tree: &Tree,
    g: &Group,
    x: &[f64],
    nb: usize,
    nc: usize,
    lambda: f64,
    w: &mut TargetWork,
) -> bool {
    let outward = |c: usize, s: f64| {
        let v = g.vars[c];
        let [lo, hi] = tree.vars[v].limits;
        (x[v] <= lo && s < 0.0) || (x[v] >= hi && s > 0.0)
    };
    for i in 0..nc {
        w.held[i] = i >= nb && outward(i - nb, w.g[i]);
    }
    for _ in 0..=nc {
        // The free unknowns' system, packed.
        w.free.clear();
        w.free.extend((0..nc).filter(|&i| !w.held[i]));
        let k = w.free.len();
        for (r, &i) in w.free.iter().enumerate() {
            for (c, &j) in w.free.iter().enumerate() {
                w.m[r * k + c] = w.a[i * nc + j];
            }
            w.m[r * k + r] += lambda * (1.0 + w.a[i * nc + i]);
            w.rhs[r] = w.g[i];
        }
        if !super::lm::cholesky_solve(&mut w.m[..k * k], &mut w.rhs[..k], k) {
            return false;
        }
        w.step[..nc].fill(0.0);
        for (r, &i) in w.free.iter().enumerate() {
            w.step[i] = w.rhs[r];
        }
        let mut changed = false;
        for i in nb..nc {
            if !w.held[i] && outward(i - nb, w.step[i]) {
                w.held[i] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    true
}

/// A random value of variable `v`: uniform inside its limits (a continuous joint's
/// in [−π, π]).
fn random_value(tree: &Tree, v: usize, rng: &mut SplitMix64) -> f64 {
    let [lo, hi] = tree.vars[v].limits;
    let pi = std::f64::consts::PI;
    rng.range(lo.max(-pi).min(hi), hi.min(pi).max(lo))
}

/// Solves one row: `poses` (one a target of `set`, in its order; position-only
/// targets read only the translation), from `seed` (the variables, or the tree's
/// defaults) and `base_seed` (the root's pose when it floats). `row` keys the random
/// starts: the answer depends on the row, never on batching or threads.
#[allow(clippy::too_many_arguments)]
pub fn solve_row(
    tree: &Tree,
    set: &TargetSet,
    poses: &[Iso],
    seed: Option<&[f64]>,
    base_seed: Option<&Iso>,
    row: u64,
    opts: &TargetOptions,
    w: &mut TargetWork,
) -> TargetOutcome {
    solve_row_skipping(tree, set, poses, seed, base_seed, row, opts, w, &[])
}

/// [`solve_row`], leaving the groups marked in `skip` (solved elsewhere: their
/// variables are the seed's) as they are.
#[allow(clippy::too_many_arguments)]
pub fn solve_row_skipping(
    tree: &Tree,
    set: &TargetSet,
    poses: &[Iso],
    seed: Option<&[f64]>,
    base_seed: Option<&Iso>,
    row: u64,
    opts: &TargetOptions,
    w: &mut TargetWork,
    skip: &[bool],
) -> TargetOutcome {
    w.frames.resize(tree.links.len(), Iso::IDENTITY);
    w.frames_n.resize(tree.links.len(), Iso::IDENTITY);
    let mut x: Vec<f64> = match seed {
        Some(s) => s.to_vec(),
        None => tree.default_vars(),
    };
    for (v, q) in x.iter_mut().enumerate() {
        let [lo, hi] = tree.vars[v].limits;
        *q = q.clamp(lo, hi);
    }
    let base0 = base_seed.copied().unwrap_or(Iso::IDENTITY);
    let mut base = base0;
    let mut iterations = 0;
    let mut starts = 0;
    for (gi, g) in set.groups.iter().enumerate() {
        if skip.get(gi).copied().unwrap_or(false) {
            // Solved elsewhere (the chain solver): only the posture is left to it.
            if let Some(p) = &opts.posture {
                iterations += posture_pass(tree, set, g, poses, &mut x, &mut base, p, w);
            }
            continue;
        }
        // Each group's own stream: what one group draws never moves another's.
        let mut rng = SplitMix64(
            opts.seed
                ^ row.wrapping_mul(0x9E37_79B9_7F4A_7C15)
                ^ (gi as u64 + 1).wrapping_mul(0xC2B2_AE3D_27D4_EB4F),
        );
        let (best, it, st) = solve_group(
            tree,
            set,
            g,
            poses,
            &x,
            base,
            base_seed,
            seed.is_some(),
            opts,
            w,
            &mut rng,
        );
        iterations += it;
        starts += st;
        if let Some((_, vals, b)) = best {
            for (&v, q) in g.vars.iter().zip(vals) {
                x[v] = q;
            }
            if g.base {
                base = b;
            }
        }
    }
    // Continuous joints back into (−π, π].
    for (v, q) in x.iter_mut().enumerate() {
        if tree.vars[v].limits[0].is_infinite() && tree.vars[v].limits[1].is_infinite() {
            *q = wrap_pi(*q);
        }
    }
    let (errors, met) = evaluate(tree, set, poses, &x, &base);
    TargetOutcome {
        converged: met && tree.within_limits(&x),
        x,
        base,
        errors,
        iterations,
        starts,
    }
}

/// The root's pose that puts the `start`-th (cyclically) absolute target of group
/// `g` exactly on its goal at the variables `x` (for a position target, the root's
/// translation alone); `None` when the group has none.
fn base_from_target(
    tree: &Tree,
    set: &TargetSet,
    g: &Group,
    poses: &[Iso],
    x: &[f64],
    start: usize,
    w: &mut TargetWork,
) -> Option<Iso> {
    let abs: Vec<usize> = g
        .targets
        .iter()
        .copied()
        .filter(|&t| {
            let s = &set.specs[t];
            s.reference.is_none() && !matches!(s.kind, TargetKind::LookAt { .. })
        })
        .collect();
    let &t = abs.get(start % abs.len().max(1))?;
    let s = &set.specs[t];
    tree.frames_into(&Iso::IDENTITY, x, &g.order, &mut w.frames);
    let local = tree.link_frame(s.link, &w.frames).mul(&s.tool);
    let goal = poses[t];
    Some(match s.kind {
        TargetKind::Pose => goal.mul(&local.inverse()),
        TargetKind::Position => Iso::trans(
            goal.t[0] - local.t[0],
            goal.t[1] - local.t[1],
            goal.t[2] - local.t[2],
        ),
        TargetKind::LookAt { .. } => return None,
    })
}

/// One group's starts (the seed, near it when `seeded`, then uniform) until one
/// meets its targets (then the posture pass): the best attempt's cost, its values
/// of the group's variables and the base; the LM iterations and starts spent.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn solve_group(
    tree: &Tree,
    set: &TargetSet,
    g: &Group,
    poses: &[Iso],
    x: &[f64],
    base: Iso,
    base_seed: Option<&Iso>,
    seeded: bool,
    opts: &TargetOptions,
    w: &mut TargetWork,
    rng: &mut SplitMix64,
) -> (Option<(f64, Vec<f64>, Iso)>, usize, usize) {
    let base0 = base_seed.copied().unwrap_or(Iso::IDENTITY);
    let mut xs = x.to_vec();
    let (mut iterations, mut starts) = (0, 0);
    let mut best: Option<(f64, Vec<f64>, Iso)> = None;
    for start in 0..opts.starts {
        starts += 1;
        xs.copy_from_slice(x);
        let mut b = base;
        if start > 0 {
            // With a seed, the first restarts stay near it (a trajectory keeps
            // its branch where it can), then they are uniform.
            let near = seeded && start <= NEAR_SEED.len();
            for &v in &g.vars {
                let r = random_value(tree, v, rng);
                xs[v] = if near {
                    let [lo, hi] = tree.vars[v].limits;
                    let f = NEAR_SEED[start - 1];
                    (x[v] + f * (r - x[v])).clamp(lo, hi)
                } else {
                    r
                };
            }
        }
        // A floating base starts where it puts one of the group's absolute
        // targets exactly (the targets in turn), unless the row gives it.
        if g.base && (start > 0 || base_seed.is_none()) {
            b = base_from_target(tree, set, g, poses, &xs, start, w).unwrap_or(base0);
        }
        let (it, ok, cost) = lm_group(tree, set, g, poses, &mut xs, &mut b, opts.iterations, w);
        iterations += it;
        if best.as_ref().is_none_or(|(c, _, _)| cost < *c) || ok {
            best = Some((cost, g.vars.iter().map(|&v| xs[v]).collect(), b));
        }
        if ok {
            if let Some(p) = &opts.posture {
                iterations += posture_pass(tree, set, g, poses, &mut xs, &mut b, p, w);
                best = Some((0.0, g.vars.iter().map(|&v| xs[v]).collect(), b));
            }
            break;
        }
    }
    (best, iterations, starts)
}

/// Every target's errors at the variables `x` and base `base`, and whether all are
/// met.
pub fn evaluate(
    tree: &Tree,
    set: &TargetSet,
    poses: &[Iso],
    x: &[f64],
    base: &Iso,
) -> (Vec<(f64, f64)>, bool) {
    let frames = tree.fk_all(base, x);
    let mut met = true;
    let errors = set
        .specs
        .iter()
        .zip(poses)
        .map(|(s, pose)| {
            let (goal, cur) = goal_and_current(tree, s, pose, &frames);
            let (pe, re, ok) = s.check(&cur, &goal);
            met &= ok;
            (pe, re)
        })
        .collect();
    (errors, met)
}

/// `q` moved by a whole number of turns into (−π, π].
fn wrap_pi(q: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let r = q - (2.0 * pi) * ((q + pi) / (2.0 * pi)).floor();
    if r <= -pi { r + 2.0 * pi } else { r }
}
