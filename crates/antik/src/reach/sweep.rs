//! The build of a map: voxels in Morton order, block by block, each block's queries
//! one solve, seeds lent by the voxels solved before in the segment.

use super::bound::Check;
use super::{ReachMap, ReachOptions, check};
use crate::api::{Outcome, Pose, Solver, Status};
use crate::error::{Error, Result};
use crate::math::Iso;
use crate::robot::FreeChain;
use std::collections::HashMap;

/// Where a map's build stands, for a progress bar: queries done of all.
pub type Progress<'a> = &'a mut dyn FnMut(usize, usize) -> bool;

/// Builds the reachability map of `solver`'s robot with `opts`. `progress(done,
/// total)` is called after every block of voxels (queries done, including the
/// rejected); returning `false` stops the build with [`Error::Interrupted`].
pub fn reach_map(solver: &Solver, opts: &ReachOptions, progress: Progress) -> Result<ReachMap> {
    let map = ReachMap::empty(solver, opts)?;
    reach_map_from(solver, opts, map, 0, &mut |_, _| Ok(()), progress)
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
