//! Reachability maps: for each voxel of a grid over the workspace, which of a fixed
//! set of orientations the arm reaches at the voxel's centre (Zacharias et al.'s
//! capability maps; the `index` is the share reached).
//!
//! - The orientations are the first `O` points of a super-Fibonacci spiral
//!   ([`orientations`]), the same set at every voxel.
//! - The voxels are solved in Morton (Z-curve) order, block by block; with neighbour
//!   seeding (the default) a query whose orientation a neighbouring voxel already
//!   reached starts from that voxel's solution (its first start, and the pheromone
//!   drawn to it when it fails), so the colony carries what it learnt across
//!   neighbouring voxels.
//! - Queries that surely cannot be reached are rejected before any solve
//!   ([`ReachBound`]): beyond the chain's reach from its first joint, or, for a fully
//!   constrained orientation, with the last joint's origin beyond the reach of the
//!   joints before it. The bounds are sums of link lengths (the triangle
//!   inequality), so they never reject a reachable query.
//! - Query `(v, o)` is the pose with position `centers[v]` and rotation
//!   `orientations[o]`, solved as row `v·O + o` of one set: its answer does not depend
//!   on how the map is split, apart from the seeds its neighbours lend it.

use crate::api::{Outcome, Pose, Solver, Status};
use crate::error::{Error, Result};
use crate::math::Iso;
use crate::robot::{FreeChain, JointKind};
use crate::solve::SolveOptions;
use crate::solve::lm::{Clear, lm_clear_in_place, refine};
use rayon::prelude::*;
use std::collections::HashMap;

/// The most voxels a map may have (2²⁴, a 256³ grid).
pub const MAX_VOXELS: usize = 1 << 24;
/// The most orientations a voxel may have.
pub const MAX_ORIENTATIONS: usize = 100_000;

/// The first `n` points of the super-Fibonacci spiral on the unit quaternions
/// (Alexa, "Super-Fibonacci Spirals", CVPR 2022): for `i` in `0..n`, with
/// `s = i + ½`, `r = √(s/n)`, `R = √(1 − s/n)`, `α = 2πs/√2`, `β = 2πs/ψ`
/// (ψ = 1.533751168755204…, the real root of ψ⁴ = ψ + 4), the quaternion
/// `(w, x, y, z) = (R·cos β, r·sin α, r·cos α, R·sin β)`, negated when `w < 0` (q
/// and −q are one rotation). Deterministic and spread evenly over SO(3).
pub fn orientations(n: usize) -> Vec<[f64; 4]> {
    const PHI: f64 = std::f64::consts::SQRT_2;
    const PSI: f64 = 1.533_751_168_755_204_3;
    let tau = std::f64::consts::TAU;
    (0..n)
        .map(|i| {
            let s = i as f64 + 0.5;
            let t = s / n as f64;
            let (r, big) = (t.sqrt(), (1.0 - t).sqrt());
            let (alpha, beta) = (tau * s / PHI, tau * s / PSI);
            let q = [
                big * beta.cos(),
                r * alpha.sin(),
                r * alpha.cos(),
                big * beta.sin(),
            ];
            if q[0] < 0.0 { q.map(|v| -v) } else { q }
        })
        .collect()
}

/// A regular grid of voxels: `dims` cells of side `resolution` from `min`. Voxel
/// `v = (ix·ny + iy)·nz + iz` has its centre at `min + (i + ½)·resolution`, so
/// `centers.reshape(nx, ny, nz, 3)` in numpy gives the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// The corner of the grid (metres, base frame).
    pub min: [f64; 3],
    /// The side of a voxel.
    pub resolution: f64,
    /// Voxels along x, y, z.
    pub dims: [usize; 3],
}

impl Grid {
    /// The grid covering `bounds` (`xmin, xmax, ymin, ymax, zmin, zmax`) with voxels
    /// of side `resolution`: each axis gets ⌈(max − min)/resolution⌉ voxels (at least
    /// one), centred on the bounds.
    pub fn new(bounds: [f64; 6], resolution: f64) -> Result<Grid> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(Error::param(
                "resolution",
                resolution,
                "must be a positive number of metres",
            ));
        }
        let mut min = [0.0; 3];
        let mut dims = [0usize; 3];
        for a in 0..3 {
            let (lo, hi) = (bounds[2 * a], bounds[2 * a + 1]);
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(Error::param(
                    "bounds",
                    format!("{lo},{hi}"),
                    format!("axis {}: need finite min ≤ max", ["x", "y", "z"][a]),
                ));
            }
            let cells = ((hi - lo) / resolution - 1e-9).ceil().max(1.0);
            if cells > MAX_VOXELS as f64 {
                return Err(Error::param(
                    "resolution",
                    resolution,
                    "too fine for the bounds",
                ));
            }
            dims[a] = cells as usize;
            min[a] = 0.5 * (lo + hi) - 0.5 * cells * resolution;
        }
        let total = dims.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d));
        if total.is_none_or(|t| t > MAX_VOXELS) {
            return Err(Error::param(
                "resolution",
                resolution,
                format!(
                    "{}×{}×{} voxels: more than {MAX_VOXELS}; coarser, or smaller bounds",
                    dims[0], dims[1], dims[2]
                ),
            ));
        }
        Ok(Grid {
            min,
            resolution,
            dims,
        })
    }

    /// The grid's extent, `xmin, xmax, ymin, ymax, zmin, zmax` (the voxels' outer
    /// faces: it holds the bounds it was made for).
    pub fn extent(&self) -> [f64; 6] {
        let hi = |a: usize| self.min[a] + self.dims[a] as f64 * self.resolution;
        [self.min[0], hi(0), self.min[1], hi(1), self.min[2], hi(2)]
    }

    /// Number of voxels.
    pub fn len(&self) -> usize {
        self.dims.iter().product()
    }

    /// Whether the grid has no voxels (never: every axis has one at least).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The grid indices of voxel `v`.
    pub fn cell(&self, v: usize) -> [usize; 3] {
        let [_, ny, nz] = self.dims;
        [v / (ny * nz), (v / nz) % ny, v % nz]
    }

    /// The voxel at grid indices `c`.
    pub fn voxel(&self, c: [usize; 3]) -> usize {
        (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]
    }

    /// The centre of voxel `v`.
    pub fn center(&self, v: usize) -> [f64; 3] {
        let c = self.cell(v);
        std::array::from_fn(|a| self.min[a] + (c[a] as f64 + 0.5) * self.resolution)
    }

    /// Every voxel in Morton (Z-curve) order of its grid indices: voxels close in
    /// this order are close in space.
    pub fn morton_order(&self) -> Vec<usize> {
        let mut order: Vec<(u64, usize)> = (0..self.len())
            .map(|v| {
                let c = self.cell(v);
                (morton(c), v)
            })
            .collect();
        order.sort_unstable();
        order.into_iter().map(|(_, v)| v).collect()
    }

    /// The up to 26 voxels that share a face, an edge or a corner with `v`, faces
    /// first.
    pub fn neighbours(&self, v: usize) -> Vec<usize> {
        let c = self.cell(v);
        let mut out: Vec<(i32, usize)> = Vec::with_capacity(26);
        for dx in -1i64..=1 {
            for dy in -1i64..=1 {
                for dz in -1i64..=1 {
                    let d = [dx, dy, dz];
                    if d == [0, 0, 0] {
                        continue;
                    }
                    let n: Option<Vec<usize>> = (0..3)
                        .map(|a| {
                            let i = c[a] as i64 + d[a];
                            (0..self.dims[a] as i64).contains(&i).then_some(i as usize)
                        })
                        .collect();
                    if let Some(n) = n {
                        let order = (dx.abs() + dy.abs() + dz.abs()) as i32;
                        out.push((order, self.voxel([n[0], n[1], n[2]])));
                    }
                }
            }
        }
        out.sort_unstable();
        out.into_iter().map(|(_, v)| v).collect()
    }
}

/// The Morton code of grid indices (21 bits an axis).
fn morton(c: [usize; 3]) -> u64 {
    let spread = |x: usize| {
        let mut x = (x as u64) & 0x1f_ffff;
        x = (x | x << 32) & 0x1f_0000_0000_ffff;
        x = (x | x << 16) & 0x1f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        (x | x << 2) & 0x1249_2492_4924_9249
    };
    spread(c[0]) << 2 | spread(c[1]) << 1 | spread(c[2])
}

/// Bounds on where a chain can put its tip, for rejecting queries before solving.
#[derive(Clone, Debug, PartialEq)]
pub struct ReachBound {
    /// The first joint's origin (base frame): every joint origin after it and the tip
    /// lie within a radius of it.
    pub origin: [f64; 3],
    /// The largest distance from `origin` to the tip: the lengths of the constant
    /// parts after the first joint, plus the largest travel of every prismatic
    /// joint (and the first joint's travel when it is prismatic).
    pub radius: f64,
    /// With a revolute last joint: the largest distance from `origin` to its origin,
    /// and that origin in the tool frame (the tool's constant part reversed), so
    /// that a target's rotation places it.
    pub wrist: Option<(f64, [f64; 3])>,
}

impl ReachBound {
    /// The bounds of `chain` (every joint free: joints held by the solver only
    /// shrink the reach).
    pub fn of(chain: &crate::robot::Chain) -> ReachBound {
        let n = chain.joints.len();
        let (inner, radius) = chain.reach();
        let wrist = (n > 0 && chain.joints[n - 1].kind == JointKind::Revolute).then(|| {
            let back = chain.fixed[n].inverse().t;
            (inner, back)
        });
        ReachBound {
            origin: chain.fixed[0].t,
            radius,
            wrist,
        }
    }

    /// The bounds box of the reach: `origin ± radius` on every axis.
    pub fn bounds(&self) -> [f64; 6] {
        let (o, r) = (self.origin, self.radius);
        [o[0] - r, o[0] + r, o[1] - r, o[1] + r, o[2] - r, o[2] + r]
    }

    /// Whether the tip surely cannot reach position `p` (within `pos_slack`) with
    /// rotation `rot` (within `rot_slack` rad; `None`: the orientation is free).
    pub fn rejects(
        &self,
        p: [f64; 3],
        rot: Option<&[[f64; 3]; 3]>,
        pos_slack: f64,
        rot_slack: f64,
    ) -> bool {
        let d = |a: [f64; 3]| {
            let e = [
                a[0] - self.origin[0],
                a[1] - self.origin[1],
                a[2] - self.origin[2],
            ];
            (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
        };
        // A relative guard against rounding in the sums.
        let guard = 1e-9 * (1.0 + self.radius);
        if d(p) > self.radius + pos_slack + guard {
            return true;
        }
        match (rot, self.wrist) {
            (Some(r), Some((inner, back))) => {
                let w = std::array::from_fn(|i| {
                    p[i] + r[i][0] * back[0] + r[i][1] * back[1] + r[i][2] * back[2]
                });
                let lever = (back[0] * back[0] + back[1] * back[1] + back[2] * back[2]).sqrt();
                d(w) > inner + pos_slack + rot_slack * lever + guard
            }
            _ => false,
        }
    }
}

/// How a reachability map is built.
#[derive(Clone, Debug, PartialEq)]
pub struct ReachOptions {
    /// Voxel side (metres).
    pub resolution: f64,
    /// Orientations per voxel ([`orientations`]).
    pub orientations: usize,
    /// `xmin, xmax, ymin, ymax, zmin, zmax`; `None`: the reach's box
    /// ([`ReachBound::bounds`]).
    pub bounds: Option<[f64; 6]>,
    /// Keep every query's solution (`q`, NaN where none).
    pub keep_solutions: bool,
    /// Seed each query from a neighbouring voxel's solution of the same orientation.
    pub neighbours: bool,
    /// Voxels solved together (one call of the solver; seeds come from earlier
    /// blocks of the same segment: [`SEGMENT`] blocks in Morton order).
    pub block: usize,
    /// Solve part `k` of `parts` only (`Some((k, parts))`): the `k`-th of `parts`
    /// runs of whole segments; the other voxels' queries stay unreached and
    /// unrejected. Segments do not lend each other seeds, so the parts of a map,
    /// [`ReachMap::merge`]d, equal the whole map (`None`).
    pub part: Option<(usize, usize)>,
    /// The most memory the build may take (bytes, [`ReachMap::memory`]'s estimate);
    /// more is refused before anything is allocated.
    pub max_memory: u64,
}

/// The default [`ReachOptions::max_memory`]: 4 GiB.
pub const DEFAULT_MAX_MEMORY: u64 = 4 << 30;

/// Blocks a segment: seeds pass between the blocks of one segment only, so that a
/// map split into runs of segments (processes, machines) equals the whole map.
pub const SEGMENT: usize = 64;

impl Default for ReachOptions {
    fn default() -> Self {
        ReachOptions {
            resolution: 0.05,
            orientations: 50,
            bounds: None,
            keep_solutions: false,
            neighbours: true,
            block: 64,
            part: None,
            max_memory: DEFAULT_MAX_MEMORY,
        }
    }
}

/// A finished reachability map.
#[derive(Clone, Debug, PartialEq)]
pub struct ReachMap {
    /// The grid.
    pub grid: Grid,
    /// Per voxel, its centre.
    pub centers: Vec<[f64; 3]>,
    /// The orientations, unit quaternions `w, x, y, z`.
    pub orientations: Vec<[f64; 4]>,
    /// Per query `v·O + o`: reached (converged: within the tolerances, inside the
    /// limits, collision-free with a collision model).
    pub reached: Vec<bool>,
    /// Per query: rejected before solving ([`ReachBound`]).
    pub rejected: Vec<bool>,
    /// Per voxel: the share of orientations reached.
    pub index: Vec<f64>,
    /// Per voxel: the largest manipulability √det(J·Jᵀ) of its reached queries' solutions
    /// (0 where none).
    pub manipulability: Vec<f64>,
    /// With [`ReachOptions::keep_solutions`]: per query all joints of the solution,
    /// NaN where none (`V·O·n`).
    pub q: Option<Vec<f64>>,
    /// Joints of the robot (the last dimension of `q`).
    pub dof: usize,
    /// Queries solved (not rejected).
    pub solved: usize,
    /// Queries seeded from a neighbour.
    pub seeded: usize,
    /// The map's fingerprint (16 hex digits of a hash): the robot's model, the
    /// collision model, the options that change answers and the map's own options
    /// ([`ReachMap::empty`]). The parts of one map share it; [`ReachMap::merge`]
    /// refuses parts whose fingerprints differ.
    pub fingerprint: String,
    /// The part of its map this holds ([`ReachOptions::part`]), `None` for a whole
    /// map.
    pub part: Option<(usize, usize)>,
}

impl ReachMap {
    /// Queries: voxels × orientations.
    pub fn queries(&self) -> usize {
        self.reached.len()
    }

    /// Queries reached.
    pub fn reached_count(&self) -> usize {
        self.reached.iter().filter(|&&r| r).count()
    }

    /// Queries rejected before solving.
    pub fn rejected_count(&self) -> usize {
        self.rejected.iter().filter(|&&r| r).count()
    }

    /// Segment `k`'s results (its `voxels`) as one JSON line, the checkpoint of a
    /// resumable run: the queries rejected and reached, the voxels' manipulability,
    /// the kept solutions, the counts so far.
    pub fn segment_line(&self, k: usize, voxels: &[usize]) -> String {
        let no = self.orientations.len();
        let queries = || voxels.iter().flat_map(|&v| v * no..(v + 1) * no);
        let reached: Vec<usize> = queries().filter(|&i| self.reached[i]).collect();
        let q: Option<Vec<&[f64]>> = self.q.as_ref().map(|q| {
            reached
                .iter()
                .map(|&i| &q[i * self.dof..(i + 1) * self.dof])
                .collect()
        });
        serde_json::json!({
            "segment": k,
            "rejected": queries().filter(|&i| self.rejected[i]).collect::<Vec<_>>(),
            "reached": reached,
            "manipulability": voxels.iter().map(|&v| self.manipulability[v]).collect::<Vec<_>>(),
            "q": q,
            "solved": self.solved,
            "seeded": self.seeded,
        })
        .to_string()
    }

    /// Query `i`'s target: position `centers[i / O]`, rotation `orientations[i % O]`.
    pub fn target(&self, i: usize) -> Iso {
        let no = self.orientations.len();
        let q = self.orientations[i % no];
        Iso {
            t: self.centers[i / no],
            ..Iso::from_quat(q[0], q[1], q[2], q[3])
        }
    }

    /// Restores segment `k` (its `voxels`) from its [`ReachMap::segment_line`],
    /// checked against what this run would have written there (`check`); an error
    /// says what in the line does not fit.
    fn apply_line(
        &mut self,
        line: &str,
        k: usize,
        voxels: &[usize],
        check: &Check,
    ) -> std::result::Result<(), String> {
        #[derive(serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Line {
            segment: usize,
            rejected: Vec<usize>,
            reached: Vec<usize>,
            manipulability: Vec<f64>,
            q: Option<Vec<Vec<f64>>>,
            solved: usize,
            seeded: usize,
        }
        let l: Line =
            serde_json::from_str(line).map_err(|e| format!("not a checkpoint line: {e}"))?;
        if l.segment != k {
            return Err(format!(
                "holds segment {}, where segment {k} belongs (each line is the next segment, once)",
                l.segment
            ));
        }
        let no = self.orientations.len();
        // A query's place in the segment's order (its voxels in order, then the
        // orientations), where the line lists them.
        let place: HashMap<usize, usize> =
            voxels.iter().enumerate().map(|(p, &v)| (v, p)).collect();
        let order = |i: usize| place.get(&(i / no)).map(|p| p * no + i % no);
        let rejected: Vec<usize> = voxels
            .iter()
            .flat_map(|&v| v * no..(v + 1) * no)
            .filter(|&i| check.rejects(self, i))
            .collect();
        if l.rejected != rejected {
            return Err(format!(
                "segment {k}: its rejected queries are not the ones this map rejects ({} listed, {} rejected)",
                l.rejected.len(),
                rejected.len()
            ));
        }
        let mut last = None;
        for &i in &l.reached {
            let Some(at) = order(i).filter(|_| i < self.reached.len()) else {
                return Err(format!(
                    "segment {k}: reached query {i} is not one of its queries"
                ));
            };
            if last.is_some_and(|p| at <= p) {
                return Err(format!(
                    "segment {k}: reached query {i} out of order or repeated"
                ));
            }
            if check.rejects(self, i) {
                return Err(format!(
                    "segment {k}: query {i} is both reached and rejected"
                ));
            }
            last = Some(at);
        }
        if l.manipulability.len() != voxels.len() {
            return Err(format!(
                "segment {k}: {} manipulability values for {} voxels",
                l.manipulability.len(),
                voxels.len()
            ));
        }
        // The voxels (by place) with a reached query.
        let mut hits = vec![false; voxels.len()];
        for &i in &l.reached {
            hits[place[&(i / no)]] = true;
        }
        let mut best = vec![0.0f64; voxels.len()];
        for (p, (&v, &m)) in voxels.iter().zip(&l.manipulability).enumerate() {
            if !(m.is_finite() && m >= 0.0) || (m > 0.0 && !hits[p]) {
                return Err(format!(
                    "segment {k}: voxel {v}'s manipulability {} is not a reached voxel's (finite, ≥ 0, 0 where none is reached)",
                    crate::text::num(m)
                ));
            }
            best[p] = m;
        }
        match (&self.q, &l.q) {
            (Some(_), Some(kept)) => {
                if kept.len() != l.reached.len() {
                    return Err(format!(
                        "segment {k}: {} solutions for {} reached queries",
                        kept.len(),
                        l.reached.len()
                    ));
                }
                let mut most = vec![0.0f64; voxels.len()];
                for (&i, q) in l.reached.iter().zip(kept) {
                    let m = check
                        .solution(self, i, q)
                        .map_err(|why| format!("segment {k}: query {i}'s solution {why}"))?;
                    let p = place[&(i / no)];
                    most[p] = most[p].max(m);
                }
                if let Some(p) = (0..voxels.len()).find(|&p| most[p].to_bits() != best[p].to_bits())
                {
                    return Err(format!(
                        "segment {k}: voxel {}'s manipulability is not its solutions' best",
                        voxels[p]
                    ));
                }
            }
            (None, None) => {}
            (Some(_), None) => {
                return Err(format!(
                    "segment {k}: no solutions, and this map keeps them"
                ));
            }
            (None, Some(_)) => {
                return Err(format!("segment {k}: solutions, and this map keeps none"));
            }
        }
        let solved = self.solved + voxels.len() * no - rejected.len();
        if l.solved != solved
            || l.seeded < self.seeded
            || l.seeded > self.seeded + (solved - self.solved)
        {
            return Err(format!(
                "segment {k}: the counts (solved {}, seeded {}) do not follow the segments before (solved {solved}, seeded at least {})",
                l.solved, l.seeded, self.seeded
            ));
        }
        for &i in &l.rejected {
            self.rejected[i] = true;
        }
        for &i in &l.reached {
            self.reached[i] = true;
        }
        for (&v, &m) in voxels.iter().zip(&l.manipulability) {
            self.manipulability[v] = m;
        }
        if let (Some(q), Some(kept)) = (self.q.as_mut(), &l.q) {
            for (&i, r) in l.reached.iter().zip(kept) {
                q[i * self.dof..(i + 1) * self.dof].copy_from_slice(r);
            }
        }
        self.solved = l.solved;
        self.seeded = l.seeded;
        Ok(())
    }

    /// The map of an interrupted run restored from its checkpoint lines (`text`,
    /// the content of the partial `source`): the map [`ReachMap::empty`] makes, with
    /// the segments the lines hold. Every complete line is checked against what this
    /// run would have written: the next segment, once; its rejected queries those the
    /// bound rejects; its reached queries in order, each kept solution inside the
    /// limits (held joints at their values), meeting its target within the
    /// tolerances and collision-free, the voxels' manipulability its solutions'
    /// best; counts that follow the segments before. A torn last line (no line
    /// end) is dropped. Returns the map, the segments restored and the bytes of
    /// `text` they take.
    pub fn restore(
        solver: &Solver,
        opts: &ReachOptions,
        source: &str,
        text: &str,
    ) -> Result<(ReachMap, usize, usize)> {
        let mut map = ReachMap::empty(solver, opts)?;
        let segments = map.segments(opts);
        let check = Check::of(solver);
        let (mut done, mut kept) = (0usize, 0usize);
        for (n, line) in text.split_inclusive('\n').enumerate() {
            if !line.ends_with('\n') {
                break; // a line torn by the interruption
            }
            let at = |message: String| Error::Pose {
                file: source.to_string(),
                location: format!("line {}: ", n + 1),
                message,
            };
            if done == segments.len() {
                return Err(at(format!(
                    "the map has {} segments, and this line is one more",
                    segments.len()
                )));
            }
            map.apply_line(
                line.trim_end_matches(['\n', '\r']),
                done,
                &segments[done],
                &check,
            )
            .map_err(at)?;
            done += 1;
            kept += line.len();
        }
        Ok((map, done, kept))
    }

    /// Every voxel's index from `reached`.
    fn count_index(&mut self) {
        let no = self.orientations.len().max(1);
        for (v, ix) in self.index.iter_mut().enumerate() {
            let hits = self.reached[v * no..(v + 1) * no]
                .iter()
                .filter(|&&r| r)
                .count();
            *ix = hits as f64 / no as f64;
        }
    }

    /// The map of the parts of one map ([`ReachOptions::part`]): what any part
    /// reached, rejected or kept, the best manipulability, the counts summed. The
    /// parts must be every part of one map, each once (in any order): one
    /// fingerprint, grid, orientations and robot, parts `0..parts` of one split, all
    /// keeping their solutions or none.
    pub fn merge(parts: Vec<ReachMap>) -> Result<ReachMap> {
        let bad = |message: String| Error::param("parts", "maps", message);
        let first = parts
            .first()
            .ok_or_else(|| Error::param("parts", 0, "nothing to merge"))?;
        let Some((_, count)) = first.part else {
            return Err(bad("part 1 is a whole map, not a part of one".into()));
        };
        let mut seen = vec![false; count];
        for (n, p) in parts.iter().enumerate() {
            let which = format!("part {} of the list", n + 1);
            if p.fingerprint != first.fingerprint {
                return Err(bad(format!(
                    "{which} belongs to another map (fingerprint {}, the first part's {}: another robot, collision model, grid or options)",
                    p.fingerprint, first.fingerprint
                )));
            }
            if p.grid != first.grid || p.orientations != first.orientations || p.dof != first.dof {
                return Err(bad(format!(
                    "{which}: its grid, orientations or robot differ from the first part's"
                )));
            }
            if p.q.is_some() != first.q.is_some() {
                return Err(bad(format!(
                    "{which}: some parts kept their solutions and some did not"
                )));
            }
            let sizes = p.reached.len() == first.reached.len()
                && p.rejected.len() == first.rejected.len()
                && p.manipulability.len() == first.manipulability.len()
                && p.q.as_ref().map(Vec::len) == first.q.as_ref().map(Vec::len);
            if !sizes {
                return Err(bad(format!(
                    "{which}: its arrays do not fit the map's shape"
                )));
            }
            match p.part {
                Some((k, c)) if c == count && k < c => {
                    if std::mem::replace(&mut seen[k], true) {
                        return Err(bad(format!("{which} is part {k} again: each part once")));
                    }
                }
                Some((k, c)) => {
                    return Err(bad(format!(
                        "{which} is part {k} of {c}, and the first part one of {count}"
                    )));
                }
                None => return Err(bad(format!("{which} is a whole map, not a part of one"))),
            }
        }
        if let Some(k) = seen.iter().position(|s| !s) {
            let missing = seen.iter().filter(|s| !**s).count();
            return Err(bad(format!(
                "{missing} of the {count} parts missing (part {k} the first of them)"
            )));
        }
        let mut it = parts.into_iter();
        let mut map = it.next().expect("checked: one part at least");
        for p in it {
            for (a, b) in map.reached.iter_mut().zip(&p.reached) {
                *a |= *b;
            }
            for (a, b) in map.rejected.iter_mut().zip(&p.rejected) {
                *a |= *b;
            }
            for (a, b) in map.manipulability.iter_mut().zip(&p.manipulability) {
                *a = a.max(*b);
            }
            if let (Some(a), Some(b)) = (map.q.as_mut(), &p.q) {
                for (x, y) in a.iter_mut().zip(b) {
                    if x.is_nan() {
                        *x = *y;
                    }
                }
            }
            map.solved += p.solved;
            map.seeded += p.seeded;
        }
        map.part = None;
        map.count_index();
        Ok(map)
    }

    /// Writes the map as `.npz` (through `PATH.partial`, renamed when complete):
    /// `centers` (V, 3), `orientations` (O, 4) as `w, x, y, z`, `reached` and
    /// `rejected` (V, O), `index` and `manipulability` (V,), `q` (V, O, n) when
    /// kept, `shape` (3,) the grid's voxels along x, y, z, `bounds` (6,) the grid's
    /// extent, `resolution` (), and `meta` () a JSON text (`meta`, given, describes
    /// the robot and the options).
    pub fn write_npz(&self, path: &std::path::Path, meta: &str) -> Result<()> {
        let mut out = crate::io::output::Output::create(path)?;
        self.write_npz_into(&mut out, meta)?;
        out.finish()
    }

    /// [`ReachMap::write_npz`] into an output being written (what it holds so far is
    /// replaced); the caller finishes it.
    pub fn write_npz_into(&self, out: &mut crate::io::output::Output, meta: &str) -> Result<()> {
        use crate::io::npz::{Array, NpzWriter};
        use std::io::Seek;
        let partial = out.partial().to_path_buf();
        out.file()
            .set_len(0)
            .and_then(|()| out.file().rewind())
            .map_err(|e| Error::write(&partial, e))?;
        let (nv, no) = (self.centers.len(), self.orientations.len());
        let flat = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<f64>>();
        let quats: Vec<f64> = self.orientations.iter().flatten().copied().collect();
        let g = &self.grid;
        let bounds = g.extent();
        let shape = g.dims.map(|d| d as i64);
        let write = |w: &mut NpzWriter<&mut std::fs::File>| -> std::io::Result<()> {
            w.add("centers", &[nv, 3], Array::F64(&flat(&self.centers)))?;
            w.add("orientations", &[no, 4], Array::F64(&quats))?;
            w.add("reached", &[nv, no], Array::Bool(&self.reached))?;
            w.add("rejected", &[nv, no], Array::Bool(&self.rejected))?;
            w.add("index", &[nv], Array::F64(&self.index))?;
            w.add("manipulability", &[nv], Array::F64(&self.manipulability))?;
            if let Some(q) = &self.q {
                w.add("q", &[nv, no, self.dof], Array::F64(q))?;
            }
            w.add("shape", &[3], Array::I64(&shape))?;
            w.add("bounds", &[6], Array::F64(&bounds))?;
            w.add("resolution", &[], Array::F64(&[g.resolution]))?;
            w.add("meta", &[], Array::Text(meta))
        };
        let mut w = NpzWriter::new(out.file());
        write(&mut w)
            .and_then(|()| w.finish().map(|_| ()))
            .map_err(|e| Error::write(&partial, e))
    }
}

/// Where a map's build stands, for a progress bar: queries done of all.
pub type Progress<'a> = &'a mut dyn FnMut(usize, usize) -> bool;

/// Builds the reachability map of `solver`'s robot with `opts`. `progress(done,
/// total)` is called after every block of voxels (queries done, including the
/// rejected); returning `false` stops the build with [`Error::Interrupted`].
pub fn reach_map(solver: &Solver, opts: &ReachOptions, progress: Progress) -> Result<ReachMap> {
    let map = ReachMap::empty(solver, opts)?;
    reach_map_from(solver, opts, map, 0, &mut |_, _| Ok(()), progress)
}

impl ReachMap {
    /// The map `reach_map(solver, opts)` fills, before any query is solved: the
    /// grid, the orientations, nothing reached.
    pub fn empty(solver: &Solver, opts: &ReachOptions) -> Result<ReachMap> {
        let grid = Self::grid_of(solver, opts)?;
        let need = Self::memory(solver, opts)?;
        if need > opts.max_memory {
            return Err(Error::param(
                "max_memory",
                format!("{} MiB", opts.max_memory >> 20),
                format!(
                    "{} voxels × {} orientations{} need about {} MiB; a coarser resolution, fewer orientations, smaller bounds{}, or more memory allowed",
                    grid.len(),
                    opts.orientations,
                    if opts.keep_solutions {
                        " with their solutions kept"
                    } else {
                        ""
                    },
                    need.div_ceil(1 << 20),
                    if opts.keep_solutions {
                        ", no kept solutions"
                    } else {
                        ""
                    },
                ),
            ));
        }
        let rots = orientations(opts.orientations);
        let (nv, no, dof) = (grid.len(), rots.len(), solver.dof());
        let queries = nv * no;
        Ok(ReachMap {
            fingerprint: Self::fingerprint_of(solver, opts, &grid),
            part: opts.part,
            centers: (0..nv).map(|v| grid.center(v)).collect(),
            orientations: rots,
            reached: vec![false; queries],
            rejected: vec![false; queries],
            index: vec![0.0; nv],
            manipulability: vec![0.0; nv],
            q: opts.keep_solutions.then(|| vec![f64::NAN; queries * dof]),
            dof,
            solved: 0,
            seeded: 0,
            grid,
        })
    }

    /// The fingerprint of the map (or part) that `solver` builds with `opts`
    /// ([`ReachMap::fingerprint`]), without building anything.
    pub fn fingerprint_for(solver: &Solver, opts: &ReachOptions) -> Result<String> {
        Ok(Self::fingerprint_of(
            solver,
            opts,
            &Self::grid_of(solver, opts)?,
        ))
    }

    fn fingerprint_of(solver: &Solver, opts: &ReachOptions, grid: &Grid) -> String {
        let key = format!(
            "{} grid={grid:?} orientations={} neighbours={} block={} keep_solutions={}",
            solver.answers_key(),
            opts.orientations,
            opts.neighbours,
            opts.block,
            opts.keep_solutions
        );
        format!("{:016x}", crate::io::output::fnv1a(&key))
    }

    /// The grid `opts` asks for (its bounds, or the reach's box).
    fn grid_of(solver: &Solver, opts: &ReachOptions) -> Result<Grid> {
        check(opts)?;
        let bound = ReachBound::of(&solver.free_chain().chain);
        let grid = Grid::new(
            opts.bounds.unwrap_or_else(|| bound.bounds()),
            opts.resolution,
        )?;
        let (nv, no) = (grid.len(), opts.orientations);
        if nv.checked_mul(no).is_none_or(|q| q > u32::MAX as usize) {
            return Err(Error::param(
                "orientations",
                no,
                format!("{nv} voxels × {no} orientations: too many queries"),
            ));
        }
        Ok(grid)
    }

    /// The memory (bytes, estimated before anything is allocated) that building the
    /// map of `opts` with `solver` takes at its peak: the map's arrays (with the kept
    /// solutions), the grid's order, the seeds a segment lends, one block's solve,
    /// and the `.npz` written from it.
    pub fn memory(solver: &Solver, opts: &ReachOptions) -> Result<u64> {
        let grid = Self::grid_of(solver, opts)?;
        let (nv, no, dof) = (
            grid.len() as u64,
            opts.orientations as u64,
            solver.dof() as u64,
        );
        let queries = nv * no;
        let kept = if opts.keep_solutions {
            queries * dof * 8
        } else {
            0
        };
        // reached and rejected; centres, index, manipulability; Morton order and
        // the segments; the orientations and their frames.
        let map = 2 * queries + kept + nv * 40 + nv * 32 + no * 128;
        let block = (opts.block.max(1) as u64).min(nv);
        let segment = (SEGMENT as u64 * block).min(nv);
        // Every query of a segment may lend a seed (an Option<Vec<f64>>).
        let lent = segment * no * (24 + dof * 8) + segment * 64;
        let poses = block * no;
        let solve = solver.batch_bytes(poses as usize) + poses * (256 + 2 * dof * 8);
        // The .npz: the flat copies of the centres and orientations beside the map.
        let write = nv * 24 + no * 32;
        Ok(map
            .saturating_add(lent)
            .saturating_add(solve)
            .saturating_add(write))
    }

    /// The voxels of each segment ([`SEGMENT`] blocks of `opts.block` voxels in
    /// Morton order) that `opts` solves (all, or its part's).
    pub fn segments(&self, opts: &ReachOptions) -> Vec<Vec<usize>> {
        let order = self.grid.morton_order();
        let all: Vec<&[usize]> = order.chunks(SEGMENT * opts.block.max(1)).collect();
        let (first, last) = match opts.part {
            Some((k, parts)) => (k * all.len() / parts, (k + 1) * all.len() / parts),
            None => (0, all.len()),
        };
        all[first..last].iter().map(|s| s.to_vec()).collect()
    }
}

/// [`reach_map`] continued: `map` (from [`ReachMap::empty`]) holds the first `done`
/// segments of [`ReachMap::segments`] already (a resumed run), and after each
/// further segment `segment_done(map, voxels)` is called with the map and that
/// segment's voxels (a run's checkpoint; an error stops the build). Segments lend
/// no seeds to each other, so a resumed map equals an uninterrupted one.
pub fn reach_map_from(
    solver: &Solver,
    opts: &ReachOptions,
    mut map: ReachMap,
    done_segments: usize,
    segment_done: &mut dyn FnMut(&ReachMap, &[usize]) -> Result<()>,
    progress: Progress,
) -> Result<ReachMap> {
    let check_queries = Check::of(solver);
    check(opts)?;
    let no = map.orientations.len();
    let frames: Vec<Iso> = map
        .orientations
        .iter()
        .map(|q| Iso::from_quat(q[0], q[1], q[2], q[3]))
        .collect();
    // Seeds lent by the solved voxels of the segment.
    let mut lent: HashMap<usize, Vec<Option<Vec<f64>>>> = HashMap::new();
    let block_len = opts.block.max(1);
    let segments = map.segments(opts);
    let total: usize = segments.iter().map(|s| s.len() * no).sum();
    let mut done: usize = segments
        .iter()
        .take(done_segments)
        .map(|s| s.len() * no)
        .sum();
    for segment in segments.iter().skip(done_segments) {
        lent.clear();
        for block in segment.chunks(block_len) {
            let mut poses = Vec::new();
            let mut which = Vec::new();
            for &v in block {
                let c = map.centers[v];
                // The solved neighbours that may lend this voxel's queries a seed.
                let lenders: Vec<&Vec<Option<Vec<f64>>>> = if opts.neighbours {
                    map.grid
                        .neighbours(v)
                        .iter()
                        .filter_map(|u| lent.get(u))
                        .collect()
                } else {
                    Vec::new()
                };
                for (o, f) in frames.iter().enumerate() {
                    let i = v * no + o;
                    if check_queries.rejects_at(c, &f.r) {
                        map.rejected[i] = true;
                        continue;
                    }
                    let t = Iso { r: f.r, t: c };
                    let mut pose = Pose::new(glam::DAffine3::from(t), i as u64);
                    if let Some(q) = lenders.iter().find_map(|l| l[o].as_deref()) {
                        pose = pose.seeded(q.to_vec());
                        map.seeded += 1;
                    }
                    poses.push(pose);
                    which.push(i);
                }
            }
            let outcomes = solver.solve_poses(&poses)?;
            map.solved += poses.len();
            for &v in block {
                lent.insert(v, vec![None; no]);
            }
            for (i, out) in which.iter().zip(&outcomes) {
                record(&mut map, &check_queries.free, &mut lent, *i, out);
            }
            done += block.len() * no;
            if !progress(done, total) {
                return Err(Error::Interrupted);
            }
        }
        segment_done(&map, segment)?;
    }
    map.count_index();
    Ok(map)
}

/// The options' own checks (the grid checks its bounds and resolution).
fn check(opts: &ReachOptions) -> Result<()> {
    if let Some((k, parts)) = opts.part
        && (parts == 0 || k >= parts)
    {
        return Err(Error::param(
            "part",
            format!("{k} of {parts}"),
            "need part k < parts (counted from 0)",
        ));
    }
    if opts.orientations == 0 || opts.orientations > MAX_ORIENTATIONS {
        return Err(Error::param(
            "orientations",
            opts.orientations,
            format!("need 1 to {MAX_ORIENTATIONS}"),
        ));
    }
    Ok(())
}

/// A query's outcome into the map: reached, the best manipulability, the solution
/// kept and lent to the neighbours.
fn record(
    map: &mut ReachMap,
    free: &FreeChain,
    lent: &mut HashMap<usize, Vec<Option<Vec<f64>>>>,
    i: usize,
    out: &Outcome,
) {
    let no = map.orientations.len();
    let (v, o) = (i / no, i % no);
    let Some(s) = out
        .solutions
        .first()
        .filter(|_| out.status == Status::Converged)
    else {
        return;
    };
    map.reached[i] = true;
    let x: Vec<f64> = free.free.iter().map(|&f| s.q[f]).collect();
    let m = crate::solve::manipulability(free, &x);
    map.manipulability[v] = map.manipulability[v].max(m);
    if let Some(q) = map.q.as_mut() {
        q[i * map.dof..(i + 1) * map.dof].copy_from_slice(&s.q);
    }
    if let Some(l) = lent.get_mut(&v) {
        l[o] = Some(s.q.clone());
    }
}

/// What a map's queries are checked by, from its solver: the early rejection, and
/// what a reached query's solution must meet.
pub(crate) struct Check {
    pub(crate) free: FreeChain,
    bound: ReachBound,
    slack: Slack,
    tol: crate::pose_error::Tolerance,
    collision: Option<std::sync::Arc<crate::collision::Model>>,
}

impl Check {
    pub(crate) fn of(solver: &Solver) -> Check {
        let free = solver.free_chain().clone();
        Check {
            bound: ReachBound::of(&free.chain),
            slack: Slack::of(solver),
            tol: solver.options().tolerance(),
            collision: solver.options().collision.clone(),
            free,
        }
    }

    /// Whether a query at position `p` with rotation `r` is rejected before solving.
    fn rejects_at(&self, p: [f64; 3], r: &[[f64; 3]; 3]) -> bool {
        self.slack.rejects(&self.bound, p, r)
    }

    /// Whether `map`'s query `i` is rejected before solving.
    fn rejects(&self, map: &ReachMap, i: usize) -> bool {
        let t = map.target(i);
        self.rejects_at(t.t, &t.r)
    }

    /// The manipulability of `q`, all joints, as `map`'s query `i`'s solution; or
    /// why it is none: a joint outside its limits (a held joint off its value), the
    /// target missed, a collision.
    pub(crate) fn solution(
        &self,
        map: &ReachMap,
        i: usize,
        q: &[f64],
    ) -> std::result::Result<f64, String> {
        let free = &self.free;
        if q.len() != free.chain.dof() {
            return Err(format!(
                "has {} joints, the robot {}",
                q.len(),
                free.chain.dof()
            ));
        }
        for (k, (v, j)) in q.iter().zip(&free.chain.joints).enumerate() {
            let held = free.fixed_values[k];
            let ok = match held {
                Some(h) => v.to_bits() == h.to_bits(),
                None => v.is_finite() && *v >= j.limits[0] && *v <= j.limits[1],
            };
            if !ok {
                return Err(match held {
                    Some(h) => format!(
                        "holds joint {} at {}, not at its value {}",
                        k + 1,
                        crate::text::num(*v),
                        crate::text::num(h)
                    ),
                    None => format!(
                        "puts joint {} at {}, outside its limits [{}, {}]",
                        k + 1,
                        crate::text::num(*v),
                        crate::text::num(j.limits[0]),
                        crate::text::num(j.limits[1])
                    ),
                });
            }
        }
        let x = free.free_of(q);
        if !self.tol.check(&free.fk(&x), &map.target(i)).2 {
            return Err("does not meet its target within the tolerances".into());
        }
        if let Some(m) = &self.collision
            && !m.free(&m.centers(&free.chain, q))
        {
            return Err("collides".into());
        }
        Ok(crate::solve::manipulability(free, &x))
    }
}

/// The tolerances as slack for [`ReachBound::rejects`]: the position slack, and the
/// rotation slack when the whole orientation is constrained (`None`: free axes, no
/// wrist test); no rejection at all when a position axis is free.
struct Slack {
    pos: Option<f64>,
    rot: Option<f64>,
}

impl Slack {
    fn of(solver: &Solver) -> Slack {
        match solver.options().tolerance() {
            crate::pose_error::Tolerance::Pose { pos, rot } => Slack {
                pos: Some(pos),
                rot: Some(rot),
            },
            crate::pose_error::Tolerance::Axes(t) => {
                let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
                let all = |v: &[f64]| v.iter().all(|x| x.is_finite());
                Slack {
                    pos: all(&t[..3]).then(|| norm(&t[..3])),
                    rot: all(&t[3..]).then(|| norm(&t[3..])),
                }
            }
        }
    }

    fn rejects(&self, bound: &ReachBound, p: [f64; 3], r: &[[f64; 3]; 3]) -> bool {
        let Some(pos) = self.pos else { return false };
        match self.rot {
            Some(rot) => bound.rejects(p, Some(r), pos, rot),
            None => bound.rejects(p, None, pos, 0.0),
        }
    }
}

/// What [`reach_check`] found: a map checked against computations outside the colony.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ReachCheck {
    /// Reached queries whose kept solution was checked (needs the map's `q`).
    pub reached_checked: usize,
    /// Of those, confirmed: FK of the solution within the tolerances of the query's
    /// pose, every joint inside its limits, collision-free with a collision model.
    pub reached_confirmed: usize,
    /// Whether the map keeps its solutions (without them no reached query is
    /// checked).
    pub solutions_kept: bool,
    /// Unreached, not rejected queries in boundary voxels (0 < index < 1) checked.
    pub boundary_checked: usize,
    /// Of those, solved by the dense multistart: the map's misses.
    pub boundary_solved: usize,
    /// Rejected queries checked (any voxel).
    pub rejected_checked: usize,
    /// Of those, solved by the dense multistart (must be 0: rejection is sound).
    pub rejected_solved: usize,
    /// Random f64 LM starts a query of the multistart.
    pub starts: usize,
    /// Whether the multistart kept clear of the solver's collision model.
    pub collision: bool,
}

/// Checks a reachability map against computations outside the colony, with the
/// map's own tolerances, limits and collision model (the solver's): up to
/// `samples` reached queries (their kept solution inside the limits, meeting the
/// target, collision-free; none are checked when the map keeps no solutions), up
/// to `samples` unreached queries of boundary voxels and up to `samples` rejected
/// queries (a dense multistart of `starts` random f64 LM runs each, which with a
/// collision model slides a colliding solution out of collision), chosen at random
/// by `seed`.
pub fn reach_check(
    solver: &Solver,
    map: &ReachMap,
    samples: usize,
    starts: usize,
    seed: u64,
) -> ReachCheck {
    let check = Check::of(solver);
    let opts = solver.options();
    let free = &check.free;
    let mut rng = crate::math::SplitMix64(seed);
    let mut pick = |pred: &dyn Fn(usize) -> bool| -> Vec<usize> {
        let mut all: Vec<usize> = (0..map.queries()).filter(|&i| pred(i)).collect();
        // A partial Fisher–Yates shuffle: the first `samples` at random.
        let k = samples.min(all.len());
        for j in 0..k {
            let last = all.len() - 1;
            let r = j + (rng.f64() * (all.len() - j) as f64) as usize;
            all.swap(j, r.min(last));
        }
        all.truncate(k);
        all
    };
    let no = map.orientations.len();
    let reached = match &map.q {
        Some(_) => pick(&|i| map.reached[i]),
        None => Vec::new(),
    };
    let boundary = pick(&|i| {
        let ix = map.index[i / no];
        !map.reached[i] && !map.rejected[i] && ix > 0.0 && ix < 1.0
    });
    let rejected = pick(&|i| map.rejected[i]);
    let confirmed = reached
        .iter()
        .filter(|&&i| {
            let q = &map.q.as_ref().expect("picked with q")[i * map.dof..(i + 1) * map.dof];
            check.solution(map, i, q).is_ok()
        })
        .count();
    let clear = opts.collision.as_deref().map(|model| Clear {
        model,
        margin: opts.margin,
    });
    let solved = |set: &[usize]| {
        set.par_iter()
            .filter(|&&i| {
                solvable(
                    free,
                    &map.target(i),
                    starts,
                    seed ^ (i as u64 + 1),
                    opts,
                    clear.as_ref(),
                )
            })
            .count()
    };
    ReachCheck {
        reached_checked: reached.len(),
        reached_confirmed: confirmed,
        solutions_kept: map.q.is_some(),
        boundary_checked: boundary.len(),
        boundary_solved: solved(&boundary),
        rejected_checked: rejected.len(),
        rejected_solved: solved(&rejected),
        starts,
        collision: clear.is_some(),
    }
}

/// Whether one of `starts` f64 Levenberg–Marquardt runs from random joints inside
/// the limits meets `target` within the tolerances of `opts`, inside the limits,
/// and with a collision model (`clear`) collision-free: a run that met the target
/// in collision continues with the collision rows ([`lm_clear_in_place`]).
fn solvable(
    chain: &FreeChain,
    target: &Iso,
    starts: usize,
    seed: u64,
    opts: &SolveOptions,
    clear: Option<&Clear>,
) -> bool {
    let lm = crate::solve::lm::reference_lm(opts);
    crate::solve::lm::random_starts(chain, starts, seed).any(|x0| {
        let r = refine(chain, target, &x0, &lm);
        let inside = |x: &[f64]| lm.tol.check(&chain.fk(x), target).2 && chain.within_limits(x);
        match clear {
            None => r.converged && inside(&r.x),
            Some(c) => {
                if r.converged && inside(&r.x) && c.free(chain, &r.x) {
                    return true;
                }
                let mut x = if r.converged { r.x } else { x0 };
                let st = lm_clear_in_place(chain, target, &mut x, &lm, c);
                st.converged && inside(&x) && c.free(chain, &x)
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientations_are_unit_and_spread_over_so3() {
        let q = orientations(50);
        assert_eq!(q.len(), 50);
        let angle = |a: &[f64; 4], b: &[f64; 4]| {
            let d = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3])
                .abs()
                .min(1.0);
            2.0 * d.acos()
        };
        for a in &q {
            assert!((a.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-12);
            assert!(a[0] >= 0.0);
        }
        let mut closest = f64::INFINITY;
        for i in 0..q.len() {
            for j in 0..i {
                closest = closest.min(angle(&q[i], &q[j]));
            }
        }
        assert!(closest > 0.3, "two orientations {closest} rad apart");
        // Every rotation lies near one of them: random unit quaternions.
        let mut s = 7u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut worst = 0.0f64;
        for _ in 0..3000 {
            let r = loop {
                let v = [next(), next(), next(), next()];
                let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                if n > 0.1 && n < 1.0 {
                    break v.map(|x| x / n);
                }
            };
            let near = q.iter().map(|a| angle(a, &r)).fold(f64::INFINITY, f64::min);
            worst = worst.max(near);
        }
        assert!(worst < 1.1, "a rotation {worst} rad from every orientation");
    }

    #[test]
    fn grid_indices_centres_and_neighbours() {
        let g = Grid::new([0.0, 1.0, -0.5, 0.5, 0.0, 0.25], 0.25).unwrap();
        assert_eq!(g.dims, [4, 4, 1]);
        assert_eq!(g.len(), 16);
        for v in 0..g.len() {
            assert_eq!(g.voxel(g.cell(v)), v);
        }
        assert_eq!(g.center(0), [0.125, -0.375, 0.125]);
        assert_eq!(g.center(g.voxel([3, 3, 0])), [0.875, 0.375, 0.125]);
        // A corner voxel of a flat grid has 3 neighbours, an inner one 8.
        assert_eq!(g.neighbours(0).len(), 3);
        assert_eq!(g.neighbours(g.voxel([1, 1, 0])).len(), 8);
        let mut order = g.morton_order();
        assert_eq!(
            order[..4],
            [0, 1, 4, 5].map(|c| g.voxel([c / 4, c % 4, 0]))[..]
        );
        order.sort_unstable();
        assert_eq!(order, (0..16).collect::<Vec<_>>());
        assert!(Grid::new([0.0, 1.0, 0.0, 1.0, 0.0, 1.0], 0.0).is_err());
        assert!(Grid::new([1.0, 0.0, 0.0, 1.0, 0.0, 1.0], 0.1).is_err());
        assert!(Grid::new([0.0, 1.0, 0.0, 1.0, 0.0, 1.0], 1e-4).is_err());
    }

    #[test]
    fn the_reach_bound_of_a_planar_arm_by_hand() {
        // The PUMA 560's DH table: the reach from the shoulder is the sum of the
        // lengths after it; no sampled tip lies beyond it, and the wrist bound holds
        // at every sample too.
        let chain = crate::robot::builtin("puma560").unwrap();
        let b = ReachBound::of(&chain);
        let mut s = 3u64;
        for _ in 0..2000 {
            let q: Vec<f64> = chain
                .joints
                .iter()
                .map(|j| {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let u = (s >> 11) as f64 / (1u64 << 53) as f64;
                    j.limits[0] + (j.limits[1] - j.limits[0]) * u
                })
                .collect();
            let t = chain.fk(&q);
            assert!(
                !b.rejects(t.t, Some(&t.r), 0.0, 0.0),
                "rejected a reached pose at {q:?}"
            );
        }
        // Far away, or the wrist out of reach: rejected.
        assert!(b.rejects([5.0, 0.0, 0.0], None, 1e-5, 0.0));
        let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let p = [b.origin[0] + b.radius - 1e-3, b.origin[1], b.origin[2]];
        assert!(!b.rejects(p, None, 0.0, 0.0));
        let (_, back) = b.wrist.unwrap();
        // The tool pointing so that the wrist sits farther out than the tip.
        let far = [
            b.origin[0] + b.wrist.unwrap().0 + 0.01 - back[0],
            b.origin[1] - back[1],
            b.origin[2] - back[2],
        ];
        assert!(b.rejects(far, Some(&id), 1e-5, 1e-4));
    }
}
