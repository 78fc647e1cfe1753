//! A finished map: its arrays, its fingerprint, the merge of its parts, its `.npz`.

use super::grid::{Grid, orientations};
use super::{ReachBound, ReachOptions, SEGMENT, check};
use crate::api::Solver;
use crate::error::{Error, Result};
use crate::math::Iso;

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

    /// Query `i`'s target: position `centers[i / O]`, rotation `orientations[i % O]`.
    pub fn target(&self, i: usize) -> Iso {
        let no = self.orientations.len();
        let q = self.orientations[i % no];
        Iso {
            t: self.centers[i / no],
            ..Iso::from_quat(q[0], q[1], q[2], q[3])
        }
    }

    /// Every voxel's index from `reached`.
    pub(crate) fn count_index(&mut self) {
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
        format!("{:016x}", crate::text::fnv1a(key.as_bytes()))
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
