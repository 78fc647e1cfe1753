//! Branch hops (see [`SolveOptions::hops`]): from each new solution of a pose, f64
//! LM runs from the solution with one revolute joint turned by π, and with three
//! consecutive revolute joints flipped as a spherical wrist flips; every run that
//! converges to a new solution hops again.

use crate::robot::{FreeChain, JointKind, MAX_VARS};
use crate::solve::lm::LmStat;
use crate::solve::options::SolveOptions;
use crate::solve::work::Work;

/// `v` turned by π into `[lo, hi]` (+π, else −π); `None` where neither fits.
fn turned(v: f64, [lo, hi]: [f64; 2]) -> Option<f64> {
    let pi = std::f64::consts::PI;
    [v + pi, v - pi].into_iter().find(|u| *u >= lo && *u <= hi)
}

/// Branch hops from the solutions `w.sols[from..]` (see [`SolveOptions::hops`]): from
/// each, one start per revolute joint turned by π, and one per three consecutive
/// revolute joints flipped as a spherical wrist flips (`q_k ± π, −q_{k+1}, q_{k+2} ±
/// π`, exact where the three axes meet at right angles), each polished by f64 LM.
pub fn hop(
    chain: &FreeChain,
    w: &mut Work,
    from: (usize, usize),
    want: usize,
    refine: &dyn Fn(&mut [f64]) -> LmStat,
    opts: &SolveOptions,
) {
    let n = chain.n();
    // From the new solutions, then (with a collision model) from the new points
    // that meet the pose but collide: another branch may be clear.
    let (mut i, mut j) = from;
    while w.sols.len() < want && (i < w.sols.len() || j < w.colliding.len()) {
        let base = if i < w.sols.len() {
            i += 1;
            w.sols[i - 1].0
        } else {
            j += 1;
            w.colliding[j - 1]
        };
        for k in 0..2 * n {
            if w.sols.len() >= want {
                break;
            }
            let Some(mut x) = hop_start(chain, &base, k) else {
                continue;
            };
            let st = refine(&mut x[..n]);
            w.consider(chain, &x, st, opts);
        }
    }
}

/// Hop `k` from `base`: for k < n joint k turned by π, else the wrist flip of joints
/// j = k − n, j + 1, j + 2; `None` where the joints are not revolute or a turn does
/// not fit the limits.
pub fn hop_start(chain: &FreeChain, base: &[f64; MAX_VARS], k: usize) -> Option<[f64; MAX_VARS]> {
    let n = chain.n();
    let revolute = |k: usize| chain.joint(k).kind == JointKind::Revolute;
    let mut x = *base;
    if k < n {
        if !revolute(k) {
            return None;
        }
        x[k] = turned(base[k], chain.joint(k).limits)?;
    } else {
        let j = k - n;
        if j + 2 >= n || !(j..j + 3).all(revolute) {
            return None;
        }
        x[j] = turned(base[j], chain.joint(j).limits)?;
        x[j + 2] = turned(base[j + 2], chain.joint(j + 2).limits)?;
        let [lo, hi] = chain.joint(j + 1).limits;
        x[j + 1] = (-base[j + 1]).clamp(lo, hi);
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::stages::testing::{opts, puma};

    fn point(q: &[f64]) -> [f64; MAX_VARS] {
        let mut x = [0.0; MAX_VARS];
        x[..q.len()].copy_from_slice(q);
        x
    }

    #[test]
    fn a_hop_turns_one_joint_or_flips_a_wrist_inside_the_limits() {
        let chain = puma();
        let base = point(&[1.0, 0.8, -0.5, 1.5, 0.6, 0.4]);
        let turned = hop_start(&chain, &base, 0).unwrap();
        assert!(
            (turned[0] - (1.0 - std::f64::consts::PI)).abs() < 1e-12,
            "−π: +π is out"
        );
        assert_eq!(turned[1..6], base[1..6]);
        // The wrist flip of joints 4, 5, 6.
        let flip = hop_start(&chain, &base, 6 + 3).unwrap();
        assert!((flip[4] + 0.6).abs() < 1e-12, "q5 → −q5");
        assert!((flip[3] - base[3]).abs() > 3.0 && (flip[5] - base[5]).abs() > 3.0);
        // No wrist flip starts at joint 5 of 6 (it needs three joints); joint 2
        // cannot turn by π inside its limits.
        assert!(hop_start(&chain, &base, 6 + 4).is_none());
        assert!(hop_start(&chain, &base, 1).is_none());
    }

    #[test]
    fn hops_find_other_branches_of_a_6r_pose() {
        let chain = puma();
        let q = [1.0, 0.8, -0.5, 1.5, 0.6, 0.4];
        let target = chain.fk(&q);
        let mut o = opts();
        o.solutions = 8;
        let ctx_lm = crate::solve::lm::LmOptions {
            max_iter: 20,
            tol: o.tolerance(),
            clamp: true,
            ..crate::solve::lm::LmOptions::default()
        };
        let mut w = Work::new();
        let exact = LmStat {
            collides: false,
            converged: true,
            pos_err: 0.0,
            rot_err: 0.0,
            iterations: 0,
        };
        w.sols.push((point(&q), exact));
        let refine = |x: &mut [f64]| crate::solve::lm::lm_in_place(&chain, &target, x, &ctx_lm);
        hop(&chain, &mut w, (0, 0), 8, &refine, &o);
        assert!(
            w.sols.len() >= 2,
            "the wrist flip at least: {}",
            w.sols.len()
        );
        for (x, st) in &w.sols {
            assert!(st.converged);
            let (_, _, met) = o.tolerance().check(&chain.fk(&x[..6]), &target);
            assert!(met);
        }
    }
}
