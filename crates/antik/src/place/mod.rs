//! Where to put the robot: base placement for a set of task poses from a
//! reachability map, confirmed by IK.
//!
//! - The candidates are a grid of planar bases `(x, y, yaw)` at one or more heights
//!   `z` ([`BaseGrid`]); the arm's base stands at `Trans(x, y, z) · Rz(yaw) · mount`
//!   in the world frame (`mount`: the fixed transform from a mobile base to the
//!   arm's base).
//! - The vote ([`vote`]): for each candidate and task, the task in the arm's base
//!   frame is looked up in the map. Its position is interpolated trilinearly
//!   between the eight voxels around it (a voxel outside the map counts as
//!   unreached), its orientation by a Gaussian kernel over the map's orientations
//!   (σ half the spiral's cell radius, the weights normalised). The result `r` is
//!   the map's estimate that the task is reached there. A candidate's `estimate` is
//!   the mean of `r` over the tasks; its `score` adds the mean of `r` times the
//!   voxels' manipulability (normalised by the map's largest) to the sum of `r`:
//!   the manipulability weighs in, worth less than one task.
//! - The look-up of the map at each candidate is the inverse map (Vahrenkamp et
//!   al. 2013) sliced at that base, with the exact base rotation rather than the
//!   sampled orientations' inverses ([`InverseMap`] stores the inverse itself).
//! - A candidate whose fixed links (the base, what is rigid on it) reach into the
//!   world's obstacles is blocked.
//! - The top `confirm` candidates by score are solved by IK for every task
//!   ([`confirm`]): collision-aware with a world, the world fixed and the robot
//!   moved ([`Solver::placed_at`]). Then the climb (`climb` steps at most): the
//!   best confirmed candidate's grid neighbours are confirmed, and the best of them
//!   taken while it reaches more tasks. Every confirmed candidate is ranked by the
//!   share confirmed, then by score.

mod inverse;

pub use inverse::InverseMap;

use crate::api::Solver;
use crate::error::{Error, Result};
use crate::math::Iso;
use crate::reach::ReachMap;
use glam::DAffine3;
use rayon::prelude::*;

/// The most candidate bases a placement may have.
pub const MAX_CANDIDATES: usize = 10_000_000;

/// How a base placement is searched.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaceOptions {
    /// `x0, x1, y0, y1`: the region of the planar base (world frame).
    pub region: [f64; 4],
    /// The grid's step in x and y; `None`: the map's voxel side.
    pub step: Option<f64>,
    /// The heights of the planar base (world frame).
    pub heights: Vec<f64>,
    /// Yaw angles: `2π·k/K` for `k` in `0..K`.
    pub yaw_steps: usize,
    /// The arm's base in the planar base's frame (rigid).
    pub mount: DAffine3,
    /// Candidates confirmed by IK.
    pub confirm: usize,
    /// Steps of the climb after the confirmation (0: none): from the best
    /// confirmed candidate to the best of its grid neighbours, confirmed by IK,
    /// while that reaches more tasks.
    pub climb: usize,
}

impl Default for PlaceOptions {
    fn default() -> Self {
        PlaceOptions {
            region: [-1.0, 1.0, -1.0, 1.0],
            step: None,
            heights: vec![0.0],
            yaw_steps: 8,
            mount: DAffine3::IDENTITY,
            confirm: 10,
            climb: 8,
        }
    }
}

/// The candidate bases: every `(x, y, yaw, z)` of the axes, candidate
/// `((ix·ny + iy)·nyaw + iyaw)·nz + iz`.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseGrid {
    /// x values (world frame).
    pub x: Vec<f64>,
    /// y values.
    pub y: Vec<f64>,
    /// Yaw angles (rad).
    pub yaw: Vec<f64>,
    /// Heights.
    pub z: Vec<f64>,
}

/// The most heights a z range ([`heights`]) gives.
pub const MAX_HEIGHTS: usize = 10_000;

/// The heights `lo, lo + step, …` up to `hi` of a z range (`antik place
/// --z-range`, Python's `z_range`); why not, where `lo ≤ hi` are not finite, the
/// step is not positive or there would be more than [`MAX_HEIGHTS`]. The caller
/// names the option.
pub fn heights(lo: f64, hi: f64, step: f64) -> std::result::Result<Vec<f64>, String> {
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return Err("need finite a ≤ b".into());
    }
    if !(step.is_finite() && step > 0.0) {
        return Err("the step must be positive".into());
    }
    let n = ((hi - lo) / step + 1e-9).floor() as usize + 1;
    if n > MAX_HEIGHTS {
        return Err(format!("{n} heights, more than {MAX_HEIGHTS}"));
    }
    Ok(axis(lo, hi, step))
}

/// The values `lo, lo + step, …` up to `hi` (both ends when the step fits).
fn axis(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let n = ((hi - lo) / step + 1e-9).floor() as usize + 1;
    (0..n).map(|k| lo + k as f64 * step).collect()
}

impl BaseGrid {
    /// The grid of `opts` (`step` when `opts.step` is `None`); an error naming the
    /// option for an empty or non-finite region, a step that is not positive, no
    /// yaw steps, no heights or too many candidates.
    pub fn new(opts: &PlaceOptions, step: f64) -> Result<BaseGrid> {
        let [x0, x1, y0, y1] = opts.region;
        let region = format!("{x0},{x1},{y0},{y1}");
        if opts.region.iter().any(|v| !v.is_finite()) {
            return Err(Error::param(
                "region",
                region,
                "need four finite numbers x0,x1,y0,y1",
            ));
        }
        if x1 < x0 || y1 < y0 {
            return Err(Error::param(
                "region",
                region,
                "empty: need x0 ≤ x1 and y0 ≤ y1",
            ));
        }
        let step = opts.step.unwrap_or(step);
        if !(step.is_finite() && step > 0.0) {
            return Err(Error::param(
                "step",
                step,
                "must be a positive number of metres",
            ));
        }
        if opts.yaw_steps == 0 {
            return Err(Error::param("yaw-steps", 0, "need at least 1 yaw angle"));
        }
        if opts.heights.is_empty() {
            return Err(Error::param("z", "none", "need at least one height"));
        }
        if let Some(z) = opts.heights.iter().find(|z| !z.is_finite()) {
            return Err(Error::param("z", z, "heights must be finite"));
        }
        let cells = ((x1 - x0) / step + 1.0) * ((y1 - y0) / step + 1.0);
        let total = cells * opts.yaw_steps as f64 * opts.heights.len() as f64;
        if total > MAX_CANDIDATES as f64 {
            return Err(Error::param(
                "step",
                step,
                format!(
                    "{total:.0} candidate bases: more than {MAX_CANDIDATES}; a coarser step, fewer yaw steps or heights, or a smaller region"
                ),
            ));
        }
        let tau = std::f64::consts::TAU;
        Ok(BaseGrid {
            x: axis(x0, x1, step),
            y: axis(y0, y1, step),
            yaw: (0..opts.yaw_steps)
                .map(|k| tau * k as f64 / opts.yaw_steps as f64)
                .collect(),
            z: opts.heights.clone(),
        })
    }

    /// `[nx, ny, nyaw, nz]`.
    pub fn shape(&self) -> [usize; 4] {
        [self.x.len(), self.y.len(), self.yaw.len(), self.z.len()]
    }

    /// Number of candidates.
    pub fn len(&self) -> usize {
        self.shape().iter().product()
    }

    /// Whether there are none (never, for a grid [`BaseGrid::new`] made).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Candidate `i`'s grid indices `[ix, iy, iyaw, iz]`.
    pub fn cell(&self, i: usize) -> [usize; 4] {
        let [_, ny, nw, nz] = self.shape();
        [
            i / (ny * nw * nz),
            (i / (nw * nz)) % ny,
            (i / nz) % nw,
            i % nz,
        ]
    }

    /// The up to 80 candidates next to `i`: one step or none along each of x, y,
    /// yaw (which wraps round) and z, in index order.
    pub fn neighbours(&self, i: usize) -> Vec<usize> {
        let shape = self.shape();
        let c = self.cell(i);
        let mut out = Vec::with_capacity(80);
        for d in 0..81usize {
            let step = [d % 3, d / 3 % 3, d / 9 % 3, d / 27].map(|s| s as i64 - 1);
            if step == [0; 4] {
                continue;
            }
            let mut n = [0usize; 4];
            let mut inside = true;
            for a in 0..4 {
                let k = c[a] as i64 + step[a];
                let len = shape[a] as i64;
                n[a] = if a == 2 {
                    k.rem_euclid(len) as usize
                } else if (0..len).contains(&k) {
                    k as usize
                } else {
                    inside = false;
                    0
                };
            }
            if inside {
                out.push(self.index(n));
            }
        }
        out.sort_unstable();
        out.dedup();
        out.retain(|&n| n != i);
        out
    }

    /// The candidate at grid indices `[ix, iy, iyaw, iz]` (the inverse of
    /// [`BaseGrid::cell`]).
    pub fn index(&self, c: [usize; 4]) -> usize {
        let [_, ny, nw, nz] = self.shape();
        ((c[0] * ny + c[1]) * nw + c[2]) * nz + c[3]
    }

    /// Candidate `i`: `[x, y, yaw, z]`.
    pub fn base(&self, i: usize) -> [f64; 4] {
        let [a, b, c, d] = self.cell(i);
        [self.x[a], self.y[b], self.yaw[c], self.z[d]]
    }

    /// The arm's base in the world frame at candidate `i`:
    /// `Trans(x, y, z) · Rz(yaw) · mount`.
    pub fn pose(&self, i: usize, mount: &DAffine3) -> DAffine3 {
        base_pose(self.base(i), mount)
    }
}

/// `Trans(x, y, z) · Rz(yaw) · mount` of `[x, y, yaw, z]`.
pub fn base_pose(b: [f64; 4], mount: &DAffine3) -> DAffine3 {
    base_iso(b, &Iso::from(*mount)).into()
}

/// [`base_pose`] of a mount given as an [`Iso`].
fn base_iso(b: [f64; 4], mount: &Iso) -> Iso {
    Iso::trans(b[0], b[1], b[3])
        .mul(&Iso::rot_z(b[2]))
        .mul(mount)
}

/// The vote over a grid of candidate bases.
#[derive(Clone, Debug, PartialEq)]
pub struct Vote {
    /// The candidates.
    pub grid: BaseGrid,
    /// Per candidate: the expected tasks reached plus the manipulability term
    /// (module docs); 0 where blocked.
    pub score: Vec<f64>,
    /// Per candidate: the share of tasks the map expects reached there.
    pub estimate: Vec<f64>,
    /// Per candidate: its fixed links reach into the world.
    pub blocked: Vec<bool>,
}

impl Vote {
    /// The `k` best candidates that are not blocked, by score (ties: the lower
    /// index first).
    pub fn top(&self, k: usize) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.score.len())
            .filter(|&i| !self.blocked[i])
            .collect();
        let by = |a: &usize, b: &usize| self.score[*b].total_cmp(&self.score[*a]).then(a.cmp(b));
        if k < order.len() {
            order.select_nth_unstable_by(k, by);
            order.truncate(k);
        }
        order.sort_unstable_by(by);
        order
    }
}

/// Per map orientation, its weight for a rotation `q` (w, x, y, z): a Gaussian of
/// the angle between them, σ half the spiral's cell radius, those beyond two cell
/// radii left out (the nearest always kept), normalised to sum 1.
fn orientation_weights(map: &ReachMap, q: [f64; 4]) -> Vec<(u32, f64)> {
    let n = map.orientations.len() as f64;
    let cell = (6.0 * std::f64::consts::PI / n)
        .cbrt()
        .min(std::f64::consts::PI);
    let sigma = 0.5 * cell;
    let angles: Vec<f64> = map
        .orientations
        .iter()
        .map(|o| {
            let d = (o[0] * q[0] + o[1] * q[1] + o[2] * q[2] + o[3] * q[3]).abs();
            2.0 * d.min(1.0).acos()
        })
        .collect();
    let nearest = angles
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(k, _)| k);
    let mut w: Vec<(u32, f64)> = angles
        .iter()
        .enumerate()
        .filter(|&(k, &a)| a <= 2.0 * cell || k == nearest)
        .map(|(k, &a)| (k as u32, (-0.5 * (a / sigma).powi(2)).exp()))
        .collect();
    let sum: f64 = w.iter().map(|x| x.1).sum();
    if sum > 0.0 {
        w.iter_mut().for_each(|x| x.1 /= sum);
    } else {
        w = vec![(nearest as u32, 1.0)];
    }
    w
}

/// The map's estimate that a task at `p` (arm base frame) with orientation weights
/// `w` is reached, and the manipulability there (normalised): trilinear in the
/// voxels, voxels outside the map unreached.
fn look_up(map: &ReachMap, p: [f64; 3], w: &[(u32, f64)], m_max: f64) -> (f64, f64) {
    let g = &map.grid;
    let no = map.orientations.len();
    let mut i0 = [0i64; 3];
    let mut f = [0.0; 3];
    for a in 0..3 {
        let u = (p[a] - g.min[a]) / g.resolution - 0.5;
        if !u.is_finite() || u < -1.0 || u > g.dims[a] as f64 {
            return (0.0, 0.0);
        }
        let fl = u.floor();
        i0[a] = fl as i64;
        f[a] = u - fl;
    }
    let (mut r, mut m) = (0.0, 0.0);
    for corner in 0..8 {
        let mut weight = 1.0;
        let mut c = [0usize; 3];
        let mut inside = true;
        for a in 0..3 {
            let up = corner >> a & 1 == 1;
            let i = i0[a] + up as i64;
            weight *= if up { f[a] } else { 1.0 - f[a] };
            inside &= (0..g.dims[a] as i64).contains(&i);
            c[a] = i.max(0) as usize;
        }
        if !inside || weight == 0.0 {
            continue;
        }
        let v = g.voxel(c);
        let row = &map.reached[v * no..(v + 1) * no];
        let hit: f64 = w
            .iter()
            .filter(|(o, _)| row[*o as usize])
            .map(|x| x.1)
            .sum();
        r += weight * hit;
        m += weight * hit * map.manipulability[v] / m_max;
    }
    (r, m)
}

/// The vote of `map` over `grid` for `tasks` (world frame), the arm's base at
/// `Trans(x, y, z) · Rz(yaw) · mount`; `blocked` says which arm bases (world
/// frame) are out (their score and estimate 0).
pub fn vote(
    map: &ReachMap,
    tasks: &[DAffine3],
    grid: BaseGrid,
    mount: &DAffine3,
    blocked: &(dyn Fn(&DAffine3) -> bool + Sync),
) -> Vote {
    let tasks: Vec<Iso> = tasks.iter().map(|&t| Iso::from(t)).collect();
    let mount = &Iso::from(*mount);
    let nt = tasks.len().max(1) as f64;
    let m_max = map
        .manipulability
        .iter()
        .fold(0.0f64, |a, &b| a.max(b))
        .max(f64::MIN_POSITIVE);
    // Per yaw: the world-to-arm rotation part (mount⁻¹ · Rz(−yaw)), and per (yaw,
    // task) the orientation weights of the task in the arm's frame.
    let into: Vec<Iso> = grid
        .yaw
        .iter()
        .map(|&y| mount.inverse().mul(&Iso::rot_z(-y)))
        .collect();
    let weights: Vec<Vec<Vec<(u32, f64)>>> = into
        .par_iter()
        .map(|a| {
            let r = Iso { t: [0.0; 3], ..*a };
            tasks
                .iter()
                .map(|t| orientation_weights(map, r.mul(t).to_quat()))
                .collect()
        })
        .collect();
    let n = grid.len();
    let per: Vec<(f64, f64, bool)> = (0..n)
        .into_par_iter()
        .map(|i| {
            let [_, _, k, _] = grid.cell(i);
            let b = grid.base(i);
            let [x, y, _, z] = b;
            if blocked(&base_iso(b, mount).into()) {
                return (0.0, 0.0, true);
            }
            let (mut sum, mut manip) = (0.0, 0.0);
            for (t, task) in tasks.iter().enumerate() {
                let d = [task.t[0] - x, task.t[1] - y, task.t[2] - z];
                let (r, m) = look_up(map, into[k].point(d), &weights[k][t], m_max);
                sum += r;
                manip += m;
            }
            (sum + manip / nt, sum / nt, false)
        })
        .collect();
    Vote {
        grid,
        score: per.iter().map(|p| p.0).collect(),
        estimate: per.iter().map(|p| p.1).collect(),
        blocked: per.iter().map(|p| p.2).collect(),
    }
}

/// Each task's first solution with the arm's base at each of `bases` (world
/// frame): `None` where IK reaches no solution (within the tolerances and limits,
/// collision-free with a collision model). Task `t` is solved as row `t` at every
/// base, so its answer at a base does not depend on the other bases. With a world
/// the robot is moved among its obstacles ([`Solver::placed_at`]); a base whose
/// fixed links reach into them reaches nothing.
pub fn confirm(solver: &Solver, tasks: &[DAffine3], bases: &[DAffine3]) -> Result<Solved> {
    let rows: Vec<u64> = (0..tasks.len() as u64).collect();
    let world = solver
        .options()
        .collision
        .as_ref()
        .is_some_and(|m| !m.world.is_empty());
    let blocked = solver.base_check();
    let mut out = Vec::with_capacity(bases.len());
    for b in bases {
        if world && blocked(b) {
            out.push(vec![None; tasks.len()]);
            continue;
        }
        let into = Iso::from(*b).inverse();
        let targets: Vec<DAffine3> = tasks
            .iter()
            .map(|t| into.mul(&Iso::from(*t)).into())
            .collect();
        let moved;
        let s = if world {
            moved = solver.placed_at(b)?;
            &moved
        } else {
            solver
        };
        let outcomes = s.solve_at(&rows, &targets)?;
        out.push(
            outcomes
                .into_iter()
                .map(|o| {
                    o.converged()
                        .then(|| o.solutions.first().map(|s| s.q.clone()))
                        .flatten()
                })
                .collect(),
        );
    }
    Ok(out)
}

/// Per base, per task, its first solution (`None`: not reached): what
/// [`confirm`] returns.
pub type Solved = Vec<Vec<Option<Vec<f64>>>>;

/// A confirmed candidate.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// Its index in the grid.
    pub index: usize,
    /// `[x, y, yaw, z]`.
    pub base: [f64; 4],
    /// The vote's score.
    pub score: f64,
    /// The vote's estimate of the share of tasks reached.
    pub estimate: f64,
    /// The share of tasks IK reached.
    pub confirmed: f64,
    /// Per task, its solution (`None`: not reached).
    pub q: Vec<Option<Vec<f64>>>,
}

/// A base placement: the vote and its confirmed candidates, best first.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    /// The vote over every candidate.
    pub vote: Vote,
    /// The top candidates by score, confirmed, ranked by the share confirmed, then
    /// by score.
    pub candidates: Vec<Candidate>,
    /// Seconds the vote took (its ranking included).
    pub vote_seconds: f64,
    /// Seconds the confirmation by IK took.
    pub confirm_seconds: f64,
}

/// A forward map for placements with `solver` when none is given: `antik reach`'s
/// defaults (6 colony iterations a query, neighbour seeds) at `resolution` and
/// `orientations`, without a collision model, and its `meta`.
pub fn default_map(
    solver: &Solver,
    resolution: f64,
    orientations: usize,
) -> Result<(ReachMap, String)> {
    let map_solver = solver.map_solver(6)?;
    let opts = crate::reach::ReachOptions {
        resolution,
        orientations,
        ..crate::reach::ReachOptions::default()
    };
    let map = crate::reach::reach_map(&map_solver, &opts, &mut |_, _| true)?;
    Ok((map, crate::reach::meta_text(&map_solver)))
}

/// The confirmed candidates of a vote: `top` (vote order) with each one's
/// solutions (`solved`, as [`confirm`] returns them), ranked by the share
/// confirmed, then by score (a stable sort: ties keep the vote's order).
pub fn rank(v: &Vote, top: &[usize], solved: Solved) -> Vec<Candidate> {
    let mut candidates: Vec<Candidate> = top
        .iter()
        .zip(solved)
        .map(|(&i, q)| Candidate {
            index: i,
            base: v.grid.base(i),
            score: v.score[i],
            estimate: v.estimate[i],
            confirmed: share(&q),
            q,
        })
        .collect();
    candidates.sort_by(|a, b| {
        b.confirmed
            .total_cmp(&a.confirmed)
            .then(b.score.total_cmp(&a.score))
    });
    candidates
}

/// `tasks` as rigid poses: an error naming the first that is not (a value not
/// finite, a rotation not orthonormal).
pub fn task_poses(tasks: &[DAffine3]) -> Result<Vec<DAffine3>> {
    tasks
        .iter()
        .enumerate()
        .map(|(k, t)| {
            Iso::from(*t)
                .as_target()
                .map(DAffine3::from)
                .map_err(|why| Error::Pose {
                    file: "tasks".into(),
                    location: format!("task {}: ", k + 1),
                    message: why,
                })
        })
        .collect()
}

/// The base placement for `tasks` (world frame) with `solver` (its world, if any,
/// in the world frame) and the forward `map` of its robot, whose `meta` must
/// match the solver ([`crate::reach::check_meta`]: the caller checks it).
pub fn place(
    solver: &Solver,
    map: &ReachMap,
    tasks: &[DAffine3],
    opts: &PlaceOptions,
) -> Result<Placement> {
    place_from(solver, map, tasks, opts, None)
}

/// [`place`], the solutions of the vote's top candidates (in the order of
/// [`Vote::top`], as [`confirm`] returns them) given when `top_solved` is `Some`
/// (solved elsewhere: on other machines) instead of solved here; the climb runs
/// here. The same answer as [`place`] when they are [`confirm`]'s.
pub fn place_from(
    solver: &Solver,
    map: &ReachMap,
    tasks: &[DAffine3],
    opts: &PlaceOptions,
    top_solved: Option<Solved>,
) -> Result<Placement> {
    let t0 = std::time::Instant::now();
    let (poses, v, mut top) = checked_vote(solver, map, tasks, opts)?;
    let vote_seconds = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let solve = |at: &[usize]| {
        let bases: Vec<DAffine3> = at.iter().map(|&i| v.grid.pose(i, &opts.mount)).collect();
        confirm(solver, &poses, &bases)
    };
    let mut solved = match top_solved {
        Some(s) if s.len() == top.len() && s.iter().all(|t| t.len() == poses.len()) => s,
        Some(s) => {
            return Err(Error::param(
                "top_solved",
                s.len(),
                format!(
                    "need the solutions of the {} top candidates, each of {} tasks",
                    top.len(),
                    poses.len()
                ),
            ));
        }
        None => solve(&top)?,
    };
    climb(&v, opts.climb, &mut top, &mut solved, &solve)?;
    let confirm_seconds = t1.elapsed().as_secs_f64();
    let candidates = rank(&v, &top, solved);
    Ok(Placement {
        vote: v,
        candidates,
        vote_seconds,
        confirm_seconds,
    })
}

/// The vote of a placement and its `confirm` best candidates ([`Vote::top`]),
/// with [`place`]'s checks: what [`place_from`] is given the solutions of.
pub fn vote_top(
    solver: &Solver,
    map: &ReachMap,
    tasks: &[DAffine3],
    opts: &PlaceOptions,
) -> Result<(Vote, Vec<usize>)> {
    checked_vote(solver, map, tasks, opts).map(|(_, v, top)| (v, top))
}

/// [`place`]'s checks (tasks, the map's joints, the mount, the counts), then the
/// tasks as rigid poses, the vote and its top candidates.
fn checked_vote(
    solver: &Solver,
    map: &ReachMap,
    tasks: &[DAffine3],
    opts: &PlaceOptions,
) -> Result<(Vec<DAffine3>, Vote, Vec<usize>)> {
    if tasks.is_empty() {
        return Err(Error::param("tasks", 0, "no task poses"));
    }
    if map.dof != 0 && map.dof != solver.dof() {
        return Err(Error::param(
            "map",
            map.dof,
            format!(
                "a map of a robot with {} joints, this one has {}",
                map.dof,
                solver.dof()
            ),
        ));
    }
    let poses = task_poses(tasks)?;
    if let Some(why) = Iso::from(opts.mount).not_rigid(1e-6) {
        return Err(Error::param("mount", "", why));
    }
    if opts.confirm == 0 {
        return Err(Error::param("confirm", 0, "confirm at least 1 candidate"));
    }
    let grid = BaseGrid::new(opts, map.grid.resolution)?;
    // The confirmed candidates' solutions are kept: refuse more than 4 GiB of them.
    // The climb confirms at most 80 neighbours a step, each candidate once.
    let climbed = 80u64.saturating_mul(opts.climb as u64);
    let kept = (opts.confirm as u64)
        .saturating_add(climbed)
        .min(grid.len() as u64);
    let need = kept.saturating_mul(poses.len() as u64 * (solver.dof() as u64 * 8 + 48));
    if need > 4 << 30 {
        let (name, value, fewer) = if climbed > opts.confirm as u64 {
            ("climb", opts.climb, "climb fewer steps")
        } else {
            ("confirm", opts.confirm, "confirm fewer")
        };
        return Err(Error::param(
            name,
            value,
            format!(
                "up to {kept} candidates × {} tasks of solutions need about {} MiB, more than 4096; {fewer}",
                poses.len(),
                need >> 20
            ),
        ));
    }
    let v = vote(map, &poses, grid, &opts.mount, &solver.base_check());
    let top = v.top(opts.confirm);
    Ok((poses, v, top))
}

/// The share of tasks a candidate's solutions reach.
fn share(q: &[Option<Vec<f64>>]) -> f64 {
    q.iter().filter(|s| s.is_some()).count() as f64 / q.len().max(1) as f64
}

/// The climb from the best confirmed candidate: at most `steps` times, its grid
/// neighbours not yet confirmed (and not blocked) are confirmed, and the best of
/// them becomes the best when it reaches more tasks; it stops when none does or
/// every task is reached. The confirmed candidates and their solutions are
/// appended to `top` and `solved`.
fn climb(
    v: &Vote,
    steps: usize,
    top: &mut Vec<usize>,
    solved: &mut Solved,
    solve: &dyn Fn(&[usize]) -> Result<Solved>,
) -> Result<()> {
    let mut seen: std::collections::HashSet<usize> = top.iter().copied().collect();
    // The best of candidates `ks` (positions in `top`): by share, then score.
    let best_of = |ks: std::ops::Range<usize>, solved: &Solved, top: &[usize]| {
        ks.max_by(|&a, &b| {
            share(&solved[a])
                .total_cmp(&share(&solved[b]))
                .then(v.score[top[a]].total_cmp(&v.score[top[b]]))
        })
    };
    let Some(mut best) = best_of(0..top.len(), solved, top) else {
        return Ok(());
    };
    for _ in 0..steps {
        if share(&solved[best]) >= 1.0 {
            break;
        }
        let next: Vec<usize> = v
            .grid
            .neighbours(top[best])
            .into_iter()
            .filter(|&n| !v.blocked[n] && seen.insert(n))
            .collect();
        if next.is_empty() {
            break;
        }
        let first = top.len();
        solved.extend(solve(&next)?);
        top.extend(next);
        let found = best_of(first..top.len(), solved, top).expect("one neighbour at least");
        if share(&solved[found]) > share(&solved[best]) {
            best = found;
        } else {
            break;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_z_range_gives_both_ends_when_the_step_fits() {
        assert_eq!(heights(0.0, 0.2, 0.1).unwrap().len(), 3);
        assert_eq!(heights(0.5, 0.5, 1.0).unwrap(), vec![0.5]);
        assert_eq!(heights(0.0, 0.25, 0.1).unwrap().len(), 3);
        assert!(heights(1.0, 0.0, 0.1).unwrap_err().contains("a ≤ b"));
        assert!(heights(0.0, f64::NAN, 0.1).is_err());
        assert!(heights(0.0, 1.0, 0.0).unwrap_err().contains("step"));
        assert!(heights(0.0, 1.0, -0.1).is_err());
        let e = heights(0.0, 1.0, 1e-6).unwrap_err();
        assert!(e.contains("more than 10000"), "{e}");
    }

    #[test]
    fn the_climb_goes_uphill_to_the_peak_and_stops_there() {
        // A grid whose share of tasks reached rises towards one base (a peak at
        // x = 7, y = 2, yaw 5 of 8); the vote's top candidate sits far from it.
        let opts = PlaceOptions {
            region: [0.0, 0.9, 0.0, 0.9],
            yaw_steps: 8,
            ..PlaceOptions::default()
        };
        let grid = BaseGrid::new(&opts, 0.1).unwrap();
        let n = grid.len();
        let peak = [7i64, 2, 5];
        let tasks = 20usize;
        let reached = |i: usize| {
            let c = grid.cell(i);
            let dy = (c[2] as i64 - peak[2])
                .rem_euclid(8)
                .min((peak[2] - c[2] as i64).rem_euclid(8));
            let d = (c[0] as i64 - peak[0]).abs() + (c[1] as i64 - peak[1]).abs() + dy;
            tasks.saturating_sub(d as usize)
        };
        let solved_at = |i: usize| -> Vec<Option<Vec<f64>>> {
            (0..tasks)
                .map(|t| (t < reached(i)).then(|| vec![0.0]))
                .collect()
        };
        let start = grid.index([1, 8, 1, 0]);
        let mut score = vec![0.0; n];
        score[start] = 1.0;
        let v = Vote {
            grid: grid.clone(),
            score,
            estimate: vec![0.0; n],
            blocked: vec![false; n],
        };
        let calls = std::cell::Cell::new(0);
        let solve = |at: &[usize]| -> Result<Solved> {
            calls.set(calls.get() + at.len());
            Ok(at.iter().map(|&i| solved_at(i)).collect())
        };
        let (mut top, mut solved) = (vec![start], vec![solved_at(start)]);
        climb(&v, 50, &mut top, &mut solved, &solve).unwrap();
        let best = (0..top.len()).max_by_key(|&k| reached(top[k])).unwrap();
        assert_eq!(grid.cell(top[best])[..3], [7, 2, 5]);
        assert_eq!(share(&solved[best]), 1.0);
        // Each base confirmed once, and far fewer than the grid.
        let mut seen = top.clone();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), top.len());
        assert!(calls.get() < n / 2, "{} of {n}", calls.get());
        // Two steps only: it stops on the way, below the peak.
        let (mut top, mut solved) = (vec![start], vec![solved_at(start)]);
        climb(&v, 2, &mut top, &mut solved, &solve).unwrap();
        assert!(solved.iter().all(|s| share(s) < 1.0));
        assert!(solved.iter().any(|s| share(s) > share(&solved[0])));
    }

    #[test]
    fn grid_neighbours_step_once_along_each_axis_and_wrap_the_yaw() {
        let opts = PlaceOptions {
            region: [0.0, 0.4, 0.0, 0.4],
            heights: vec![0.0, 0.1, 0.2],
            yaw_steps: 6,
            ..PlaceOptions::default()
        };
        let g = BaseGrid::new(&opts, 0.1).unwrap();
        assert_eq!(g.shape(), [5, 5, 6, 3]);
        let at = |c: [usize; 4]| ((c[0] * 5 + c[1]) * 6 + c[2]) * 3 + c[3];
        for i in 0..g.len() {
            assert_eq!(at(g.cell(i)), i);
        }
        // Inside: 3⁴ − 1; at a corner of x, y and z: 2·2·3·2 − 1 (the yaw wraps).
        assert_eq!(g.neighbours(at([2, 2, 3, 1])).len(), 80);
        let corner = g.neighbours(at([0, 0, 0, 0]));
        assert_eq!(corner.len(), 23);
        assert!(corner.contains(&at([1, 1, 5, 1])));
        assert!(!corner.contains(&at([0, 0, 0, 0])));
        // One yaw angle: no yaw neighbours, and no duplicates.
        let flat = BaseGrid::new(
            &PlaceOptions {
                yaw_steps: 1,
                heights: vec![0.0],
                ..opts
            },
            0.1,
        )
        .unwrap();
        assert_eq!(flat.neighbours(12).len(), 8);
    }
}
