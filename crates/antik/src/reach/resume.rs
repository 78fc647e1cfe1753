//! A map's checkpoint lines (one a finished segment, for `antik reach --resume`)
//! and their restore, every line checked against what the run would have written.

use super::ReachOptions;
use super::bound::Check;
use super::map::ReachMap;
use crate::api::Solver;
use crate::error::{Error, Result};
use std::collections::HashMap;

impl ReachMap {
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
        let l: Line =
            serde_json::from_str(line).map_err(|e| format!("not a checkpoint line: {e}"))?;
        if l.segment != k {
            return Err(format!(
                "holds segment {}, where segment {k} belongs (each line is the next segment, once)",
                l.segment
            ));
        }
        let seg = Segment::new(self, voxels);
        let rejected = seg.rejected(self, &l, check)?;
        seg.reached(self, &l, check)?;
        let best = seg.manipulability(&l)?;
        seg.solutions(self, &l, check, &best)?;
        let solved = self.solved + voxels.len() * seg.no - rejected;
        if l.solved != solved
            || l.seeded < self.seeded
            || l.seeded > self.seeded + (solved - self.solved)
        {
            return Err(format!(
                "segment {k}: the counts (solved {}, seeded {}) do not follow the segments before (solved {solved}, seeded at least {})",
                l.solved, l.seeded, self.seeded
            ));
        }
        self.take(&l, voxels);
        Ok(())
    }

    /// A checked line's segment into the map.
    fn take(&mut self, l: &Line, voxels: &[usize]) {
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
}

/// One checkpoint line, as [`ReachMap::segment_line`] writes it.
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

/// A segment being checked: its voxels, each voxel's place in it (where the line
/// lists its queries) and the orientations a voxel.
struct Segment<'a> {
    voxels: &'a [usize],
    place: HashMap<usize, usize>,
    no: usize,
}

impl<'a> Segment<'a> {
    fn new(map: &ReachMap, voxels: &'a [usize]) -> Segment<'a> {
        Segment {
            voxels,
            place: voxels.iter().enumerate().map(|(p, &v)| (v, p)).collect(),
            no: map.orientations.len(),
        }
    }

    /// Query `i`'s place in the segment's order (its voxels in order, then the
    /// orientations), `None` when it is not one of the segment's queries.
    fn order(&self, i: usize) -> Option<usize> {
        self.place
            .get(&(i / self.no))
            .map(|p| p * self.no + i % self.no)
    }

    /// Checks the line's rejected queries are exactly those the bound rejects, in
    /// order; returns how many.
    fn rejected(&self, map: &ReachMap, l: &Line, check: &Check) -> Result<usize, String> {
        let no = self.no;
        let rejected: Vec<usize> = self
            .voxels
            .iter()
            .flat_map(|&v| v * no..(v + 1) * no)
            .filter(|&i| check.rejects(map, i))
            .collect();
        if l.rejected != rejected {
            return Err(format!(
                "segment {}: its rejected queries are not the ones this map rejects ({} listed, {} rejected)",
                l.segment,
                l.rejected.len(),
                rejected.len()
            ));
        }
        Ok(rejected.len())
    }

    /// Checks the line's reached queries: the segment's, in order, once, none
    /// rejected.
    fn reached(&self, map: &ReachMap, l: &Line, check: &Check) -> Result<(), String> {
        let k = l.segment;
        let mut last = None;
        for &i in &l.reached {
            let Some(at) = self.order(i).filter(|_| i < map.reached.len()) else {
                return Err(format!(
                    "segment {k}: reached query {i} is not one of its queries"
                ));
            };
            if last.is_some_and(|p| at <= p) {
                return Err(format!(
                    "segment {k}: reached query {i} out of order or repeated"
                ));
            }
            if check.rejects(map, i) {
                return Err(format!(
                    "segment {k}: query {i} is both reached and rejected"
                ));
            }
            last = Some(at);
        }
        Ok(())
    }

    /// Checks the voxels' manipulability (one a voxel, finite, ≥ 0, 0 where none is
    /// reached); returns it by place.
    fn manipulability(&self, l: &Line) -> Result<Vec<f64>, String> {
        let k = l.segment;
        if l.manipulability.len() != self.voxels.len() {
            return Err(format!(
                "segment {k}: {} manipulability values for {} voxels",
                l.manipulability.len(),
                self.voxels.len()
            ));
        }
        let mut hits = vec![false; self.voxels.len()];
        for &i in &l.reached {
            hits[self.place[&(i / self.no)]] = true;
        }
        for (p, (&v, &m)) in self.voxels.iter().zip(&l.manipulability).enumerate() {
            if !(m.is_finite() && m >= 0.0) || (m > 0.0 && !hits[p]) {
                return Err(format!(
                    "segment {k}: voxel {v}'s manipulability {} is not a reached voxel's (finite, ≥ 0, 0 where none is reached)",
                    crate::text::num(m)
                ));
            }
        }
        Ok(l.manipulability.clone())
    }

    /// Checks the kept solutions (one a reached query where the map keeps them, each
    /// meeting its query, the voxels' manipulability their best) or their absence.
    fn solutions(
        &self,
        map: &ReachMap,
        l: &Line,
        check: &Check,
        best: &[f64],
    ) -> Result<(), String> {
        let k = l.segment;
        let kept = match (&map.q, &l.q) {
            (Some(_), Some(kept)) => kept,
            (None, None) => return Ok(()),
            (Some(_), None) => {
                return Err(format!(
                    "segment {k}: no solutions, and this map keeps them"
                ));
            }
            (None, Some(_)) => {
                return Err(format!("segment {k}: solutions, and this map keeps none"));
            }
        };
        if kept.len() != l.reached.len() {
            return Err(format!(
                "segment {k}: {} solutions for {} reached queries",
                kept.len(),
                l.reached.len()
            ));
        }
        let mut most = vec![0.0f64; self.voxels.len()];
        for (&i, q) in l.reached.iter().zip(kept) {
            let m = check
                .solution(map, i, q)
                .map_err(|why| format!("segment {k}: query {i}'s solution {why}"))?;
            let p = self.place[&(i / self.no)];
            most[p] = most[p].max(m);
        }
        match (0..self.voxels.len()).find(|&p| most[p].to_bits() != best[p].to_bits()) {
            Some(p) => Err(format!(
                "segment {k}: voxel {}'s manipulability is not its solutions' best",
                self.voxels[p]
            )),
            None => Ok(()),
        }
    }
}
