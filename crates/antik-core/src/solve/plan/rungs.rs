//! A waypoint's rung: its distinct solutions with their 2π copies, kept compact
//! until the plan is walked back.

use crate::robot::{Chain, JointKind};
use crate::solve::largest_step;

/// A solution found for a waypoint: its joints and the sampled free-axis angle.
pub(super) type Found = (Vec<f64>, Option<f64>);

/// One distinct solution a waypoint's IK found, before its 2π copies: its joints,
/// the sampled angle about the free axis, and the values of its copies per joint.
pub(super) struct Base {
    pub(super) angle: Option<f64>,
    pub(super) values: Vec<Vec<f64>>,
}

impl Base {
    /// How many copies it has.
    pub(super) fn copies(&self) -> usize {
        crate::solve::ladder::copies(&self.values)
    }

    /// Its `c`-th copy (the last joint varies fastest).
    pub(super) fn copy(&self, c: usize) -> Vec<f64> {
        crate::solve::ladder::copy_of(&self.values, c)
    }
}

/// A waypoint's rung kept until the plan is walked back: every base's copy values
/// in one block (a few allocations a waypoint rather than one a joint and base), so
/// that a long path's memory is mostly its back-pointers.
pub(super) struct Kept {
    /// Every base's values, joint by joint, base by base.
    values: Box<[f64]>,
    /// How many values each joint of each base has (bases × joints).
    lens: Box<[u16]>,
    angles: Box<[Option<f64>]>,
    /// Where each base's copies start in the rung, and the rung's size last.
    offsets: Box<[u32]>,
}

impl Kept {
    pub(super) fn of(bases: Vec<Base>) -> Kept {
        let mut offsets = vec![0u32];
        let (mut values, mut lens, mut angles) = (Vec::new(), Vec::new(), Vec::new());
        for b in bases {
            offsets.push(offsets[offsets.len() - 1] + b.copies() as u32);
            angles.push(b.angle);
            for v in b.values {
                lens.push(v.len() as u16);
                values.extend(v);
            }
        }
        Kept {
            values: values.into(),
            lens: lens.into(),
            angles: angles.into(),
            offsets: offsets.into(),
        }
    }

    pub(super) fn len(&self) -> usize {
        self.offsets[self.offsets.len() - 1] as usize
    }

    /// The rung's distinct solutions again, as [`Kept::of`] took them.
    pub(super) fn bases(&self) -> Vec<Base> {
        let n = self.lens.len() / self.angles.len().max(1);
        let mut at = 0;
        self.angles
            .iter()
            .enumerate()
            .map(|(i, &angle)| {
                let values = self.lens[i * n..(i + 1) * n]
                    .iter()
                    .map(|&l| {
                        let v = self.values[at..at + l as usize].to_vec();
                        at += l as usize;
                        v
                    })
                    .collect();
                Base { angle, values }
            })
            .collect()
    }

    /// Entry `c` of the rung: its joints and its base's angle.
    pub(super) fn entry(&self, c: usize) -> (Vec<f64>, Option<f64>) {
        // The base whose copies hold c: the last offset at or below it.
        let i = self.offsets.partition_point(|&o| o as usize <= c) - 1;
        let n = self.lens.len() / self.angles.len();
        let lens = &self.lens[i * n..(i + 1) * n];
        let start: usize = self.lens[..i * n].iter().map(|&l| l as usize).sum();
        let mut base = Vec::with_capacity(n);
        let mut at = start;
        for &l in lens {
            base.push(self.values[at..at + l as usize].to_vec());
            at += l as usize;
        }
        let copy = c - self.offsets[i] as usize;
        (crate::solve::ladder::copy_of(&base, copy), self.angles[i])
    }
}

/// The chosen solution and free-axis angle of every waypoint (`None` where it has
/// none).
pub(super) fn chosen(
    choice: &[Option<usize>],
    kept: &[Kept],
) -> (Vec<Option<Vec<f64>>>, Vec<Option<f64>>) {
    choice
        .iter()
        .zip(kept)
        .map(|(c, k)| {
            let entry = c.map(|c| k.entry(c));
            let angle = entry.as_ref().and_then(|e| e.1);
            (entry.map(|e| e.0), angle)
        })
        .unzip()
}

/// The chosen joints as slices.
pub(super) fn as_path(q: &[Option<Vec<f64>>]) -> Vec<Option<&[f64]>> {
    q.iter().map(|q| q.as_deref()).collect()
}

/// The values of joint `k` of `chain` at `v` and its whole-turn copies inside the
/// limits (just `v` for a fixed or prismatic joint, or one whose range is shorter).
pub(super) fn turn_values(chain: &Chain, free: &[usize], k: usize, v: f64) -> Vec<f64> {
    use std::f64::consts::TAU;
    let j = &chain.joints[k];
    let [lo, hi] = j.limits;
    if j.kind != JointKind::Revolute || !free.contains(&k) {
        return vec![v];
    }
    let first = v - TAU * ((v - lo) / TAU).floor();
    let values: Vec<f64> = (0..)
        .map(|i| first + i as f64 * TAU)
        .take_while(|x| *x <= hi + 1e-12)
        .map(|x| x.clamp(lo, hi))
        .collect();
    if values.is_empty() { vec![v] } else { values }
}

/// A waypoint's rung: its distinct solutions (the same to 1e-9 up to whole turns
/// count once) and every copy of each, in order.
pub(super) fn rung_of(chain: &Chain, free: &[usize], found: Vec<Found>) -> Vec<Base> {
    let mut seen = std::collections::HashSet::new();
    let mut bases = Vec::new();
    for (q, angle) in found {
        let values: Vec<Vec<f64>> = (0..q.len())
            .map(|k| turn_values(chain, free, k, q[k]))
            .collect();
        let key: Vec<i64> = values.iter().map(|v| (v[0] * 1e9).round() as i64).collect();
        if seen.insert(key) {
            bases.push(Base { angle, values });
        }
    }
    bases
}

/// Whether the joints between `p` and `q` (linearly, every `step` of the largest
/// joint change) are collision-free with `model`.
pub(super) fn edge_free(
    model: &crate::collision::Model,
    chain: &Chain,
    p: &[f64],
    q: &[f64],
    step: f64,
) -> bool {
    let big = largest_step(p, q);
    let n = (big / step).ceil().max(1.0) as usize;
    (1..n).all(|k| {
        let s = k as f64 / n as f64;
        let x: Vec<f64> = p.iter().zip(q).map(|(a, b)| a + (b - a) * s).collect();
        model.free(&model.centers(chain, &x))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_base_s_copies_are_every_combination_of_its_joints_turns() {
        // (ladder::flatten orders a rung's copies the same way.)
        let b = Base {
            angle: None,
            values: vec![vec![1.0, 2.0], vec![3.0], vec![4.0, 5.0, 6.0]],
        };
        let all: Vec<Vec<f64>> = (0..b.copies()).map(|c| b.copy(c)).collect();
        assert_eq!(all.len(), 6);
        assert_eq!(all[0], vec![1.0, 3.0, 4.0]);
        assert_eq!(all[1], vec![1.0, 3.0, 5.0]);
        assert_eq!(all[5], vec![2.0, 3.0, 6.0]);
        // Kept holds the same entries, base after base.
        let c = Base {
            angle: Some(0.5),
            values: vec![vec![7.0], vec![8.0, 9.0], vec![10.0]],
        };
        let k = Kept::of(vec![b, c]);
        assert_eq!(k.len(), 8);
        assert_eq!(k.entry(5), (vec![2.0, 3.0, 6.0], None));
        assert_eq!(k.entry(6), (vec![7.0, 8.0, 10.0], Some(0.5)));
        assert_eq!(k.entry(7), (vec![7.0, 9.0, 10.0], Some(0.5)));
    }
}
