//! What a map's queries are checked by: the early rejection (bounds on where a chain
//! can put its tip) and what a reached query's solution must meet.

use super::ReachMap;
use crate::api::Solver;
use crate::robot::{FreeChain, JointKind};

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
    pub(crate) fn rejects_at(&self, p: [f64; 3], r: &[[f64; 3]; 3]) -> bool {
        self.slack.rejects(&self.bound, p, r)
    }

    /// Whether `map`'s query `i` is rejected before solving.
    pub(crate) fn rejects(&self, map: &ReachMap, i: usize) -> bool {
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

#[cfg(test)]
mod tests {
    use super::*;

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
