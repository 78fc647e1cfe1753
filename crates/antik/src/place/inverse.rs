//! The inverse reachability map, and a placement's `.npz`.

use super::Placement;
use crate::error::{Error, Result};
use crate::io::npz::{Array, NpzWriter};
use crate::reach::ReachMap;

/// The inverse of a forward map (Vahrenkamp et al. 2013): for each reached query
/// `(v, o)` (the tool at `centers[v]` with rotation `orientations[o]` in the base
/// frame), the arm's base pose in the tool's frame, its inverse.
#[derive(Clone, Debug, PartialEq)]
pub struct InverseMap {
    /// Per entry: the base in the tool's frame, `x, y, z, qw, qx, qy, qz`.
    pub base: Vec<[f64; 7]>,
    /// Per entry: its voxel of the forward map.
    pub voxel: Vec<u32>,
    /// Per entry: its orientation of the forward map.
    pub orientation: Vec<u32>,
    /// Per entry: its voxel's manipulability.
    pub manipulability: Vec<f64>,
}

impl ReachMap {
    /// The inverse map of this forward map: every reached query's base pose in the
    /// tool frame, in query order.
    pub fn inverse(&self) -> InverseMap {
        let no = self.orientations.len().max(1);
        let mut inv = InverseMap {
            base: Vec::new(),
            voxel: Vec::new(),
            orientation: Vec::new(),
            manipulability: Vec::new(),
        };
        for (i, _) in self.reached.iter().enumerate().filter(|r| *r.1) {
            let (v, o) = (i / no, i % no);
            let [w, x, y, z] = self.orientations[o];
            let into = self.target(i).inverse();
            inv.base
                .push([into.t[0], into.t[1], into.t[2], w, -x, -y, -z]);
            inv.voxel.push(v as u32);
            inv.orientation.push(o as u32);
            inv.manipulability.push(self.manipulability[v]);
        }
        inv
    }
}

impl InverseMap {
    /// Writes it as `.npz` (through `PATH.partial`, renamed when complete): `base`
    /// (N, 7), `voxel` and `orientation` (N,) int64, `manipulability` (N,), and
    /// `meta` () the forward map's.
    pub fn write_npz(&self, path: &std::path::Path, meta: &str) -> Result<()> {
        let mut out = crate::io::output::Output::create(path)?;
        let partial = out.partial().to_path_buf();
        let n = self.base.len();
        let flat: Vec<f64> = self.base.iter().flatten().copied().collect();
        let ints = |v: &[u32]| v.iter().map(|&x| x as i64).collect::<Vec<i64>>();
        let mut w = NpzWriter::new(out.file());
        let written = (|| -> std::io::Result<()> {
            w.add("base", &[n, 7], Array::F64(&flat))?;
            w.add("voxel", &[n], Array::I64(&ints(&self.voxel)))?;
            w.add("orientation", &[n], Array::I64(&ints(&self.orientation)))?;
            w.add("manipulability", &[n], Array::F64(&self.manipulability))?;
            w.add("meta", &[], Array::Text(meta))
        })()
        .and_then(|()| w.finish().map(|_| ()));
        written.map_err(|e| Error::write(&partial, e))?;
        out.finish()
    }
}

impl Placement {
    /// Every confirmed candidate's solutions, flat: `q` (K·T·`dof`, NaN where a
    /// task is not reached) and `reached` (K·T), best candidate first.
    pub fn flat_solutions(&self, dof: usize) -> (Vec<f64>, Vec<bool>) {
        let all = || self.candidates.iter().flat_map(|c| c.q.iter());
        let q = all()
            .flat_map(|s| s.clone().unwrap_or_else(|| vec![f64::NAN; dof]))
            .collect();
        (q, all().map(Option::is_some).collect())
    }

    /// Writes it as `.npz` (through `PATH.partial`, renamed when complete): `score`
    /// and `estimate` (nx, ny, nyaw) or, with several heights, (nx, ny, nyaw, nz);
    /// `blocked` likewise; the axes `x`, `y`, `yaw`, `z`; `candidates` (K, 3) `x, y,
    /// yaw` (K, 4 with `z` when there are several heights), best first;
    /// `candidate_score`, `candidate_estimate` and `confirmed` (K,); `q` (T, n) at
    /// the best candidate, NaN where none, and `reached` (T,); `candidate_q` (K, T,
    /// n) and `candidate_reached` (K, T) at every confirmed candidate; `meta` () the
    /// given JSON text.
    pub fn write_npz(&self, path: &std::path::Path, dof: usize, meta: &str) -> Result<()> {
        let mut out = crate::io::output::Output::create(path)?;
        let partial = out.partial().to_path_buf();
        let g = &self.vote.grid;
        let [nx, ny, nw, nz] = g.shape();
        let grid_shape: Vec<usize> = if nz == 1 {
            vec![nx, ny, nw]
        } else {
            vec![nx, ny, nw, nz]
        };
        let cols = if nz == 1 { 3 } else { 4 };
        let k = self.candidates.len();
        let cands: Vec<f64> = self
            .candidates
            .iter()
            .flat_map(|c| c.base[..cols].to_vec())
            .collect();
        let col = |f: &dyn Fn(&super::Candidate) -> f64| -> Vec<f64> {
            self.candidates.iter().map(f).collect()
        };
        let t = self.candidates.first().map_or(0, |c| c.q.len());
        let (all_q, all_reached) = self.flat_solutions(dof);
        // The best candidate's are the first rows of everyone's.
        let (q, reached) = (&all_q[..t * dof], &all_reached[..t]);
        let mut w = NpzWriter::new(out.file());
        let written = (|| -> std::io::Result<()> {
            w.add("score", &grid_shape, Array::F64(&self.vote.score))?;
            w.add("estimate", &grid_shape, Array::F64(&self.vote.estimate))?;
            w.add("blocked", &grid_shape, Array::Bool(&self.vote.blocked))?;
            w.add("x", &[nx], Array::F64(&g.x))?;
            w.add("y", &[ny], Array::F64(&g.y))?;
            w.add("yaw", &[nw], Array::F64(&g.yaw))?;
            w.add("z", &[nz], Array::F64(&g.z))?;
            w.add("candidates", &[k, cols], Array::F64(&cands))?;
            w.add("candidate_score", &[k], Array::F64(&col(&|c| c.score)))?;
            w.add(
                "candidate_estimate",
                &[k],
                Array::F64(&col(&|c| c.estimate)),
            )?;
            w.add("confirmed", &[k], Array::F64(&col(&|c| c.confirmed)))?;
            w.add("q", &[t, dof], Array::F64(q))?;
            w.add("reached", &[t], Array::Bool(reached))?;
            w.add("candidate_q", &[k, t, dof], Array::F64(&all_q))?;
            w.add("candidate_reached", &[k, t], Array::Bool(&all_reached))?;
            w.add("meta", &[], Array::Text(meta))
        })()
        .and_then(|()| w.finish().map(|_| ()));
        written.map_err(|e| Error::write(&partial, e))?;
        out.finish()
    }
}
