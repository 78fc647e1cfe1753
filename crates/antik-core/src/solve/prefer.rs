//! The preferences' objectives ([`margin`], [`manipulability`], the distance of
//! `closest`), the colony's secondary order of converged ants, and the 2π choice of
//! a revolute joint whose range spans more than a turn.

use super::options::{Prefer, SolveOptions};
use crate::math::Iso;
use crate::robot::{FreeChain, JointKind, MAX_VARS};
use std::sync::Arc;

/// The preference as the colony's secondary order of converged ants (see
/// [`SolveOptions::prefer_in_f`]): a non-negative cost, smaller first — the joint
/// distance to the pose's seed or the reference (`closest`), 1 − the margin, or
/// 1/(1 + manipulability).
pub fn secondary<'a>(
    chain: &FreeChain,
    poses: usize,
    seed_of: &dyn Fn(usize) -> Option<&'a [f64]>,
    opts: &SolveOptions,
) -> Option<crate::colony::Secondary> {
    if !opts.prefer_in_f || opts.prefer == Prefer::First {
        return None;
    }
    let n = chain.n();
    let f64s = move |x: &[f32]| -> [f64; MAX_VARS] {
        let mut v = [0.0; MAX_VARS];
        for (a, b) in v.iter_mut().zip(x) {
            *a = *b as f64;
        }
        v
    };
    let chain = chain.clone();
    Some(match opts.prefer {
        // The colony's F has no collision term: clearance is not its secondary.
        Prefer::First | Prefer::Clearance => return None,
        Prefer::Closest => {
            let refs: Vec<Vec<f64>> = (0..poses)
                .map(|p| {
                    seed_of(p)
                        .or(opts.reference.as_deref())
                        .map_or_else(|| vec![0.0; n], <[f64]>::to_vec)
                })
                .collect();
            Arc::new(move |p, x| {
                x.iter()
                    .zip(&refs[p])
                    .map(|(a, b)| (*a as f64 - b) * (*a as f64 - b))
                    .sum::<f64>()
                    .sqrt() as f32
            })
        }
        Prefer::Margin => Arc::new(move |_, x| (1.0 - margin(&chain, &f64s(x)[..n])) as f32),
        Prefer::Manipulability => {
            Arc::new(move |_, x| (1.0 / (1.0 + manipulability(&chain, &f64s(x)[..n]))) as f32)
        }
    })
}

/// Moves every revolute joint of `x` by the multiple of 2π, within its limits, that
/// brings it nearest its goal: `goal(lo, hi)` where that gives one, else `r[k]`. The
/// pose is the same.
pub fn wrap_toward(
    chain: &FreeChain,
    x: &mut [f64],
    goal: impl Fn(f64, f64) -> Option<f64>,
    r: &[f64],
) {
    let tau = std::f64::consts::TAU;
    for (k, v) in x.iter_mut().enumerate() {
        let j = chain.joint(k);
        if j.kind != JointKind::Revolute {
            continue;
        }
        let [lo, hi] = j.limits;
        let g = goal(lo, hi).unwrap_or_else(|| r[k]);
        let m = ((g - *v) / tau).round();
        let best = [m - 1.0, m, m + 1.0]
            .into_iter()
            .map(|m| *v + m * tau)
            .filter(|u| *u >= lo && *u <= hi)
            .min_by(|a, b| (a - g).abs().total_cmp(&(b - g).abs()));
        if let Some(u) = best {
            *v = u;
        }
    }
}

/// The margin of `x` (free joints) to the limits: the smallest distance of a joint to
/// one of its limits, as a fraction of its range (0 at a limit, ½ at every centre).
pub fn margin(chain: &FreeChain, x: &[f64]) -> f64 {
    x.iter()
        .enumerate()
        .map(|(k, &v)| {
            let [lo, hi] = chain.joint(k).limits;
            if hi > lo {
                ((v - lo).min(hi - v) / (hi - lo)).max(0.0)
            } else {
                0.5
            }
        })
        .fold(0.5, f64::min)
}

/// Yoshikawa's manipulability of `x` (free joints): √det(J·Jᵀ) for the 6×n geometric
/// Jacobian J with n ≥ 6, √det(Jᵀ·J) with fewer joints (0 at a singularity).
pub fn manipulability(chain: &FreeChain, x: &[f64]) -> f64 {
    let n = x.len();
    let mut frames = [Iso::IDENTITY; MAX_VARS];
    let tool = chain.frames_into(x, &mut frames);
    let mut jac = [[0.0f64; 6]; MAX_VARS];
    crate::solve::lm::geometric_jacobian(chain, &frames[..n], &tool, &mut jac);
    // The Gram matrix of the smaller side, and its determinant by Cholesky.
    let m = n.min(6);
    let mut g = [[0.0f64; MAX_VARS]; MAX_VARS];
    for i in 0..m {
        for j in 0..m {
            g[i][j] = if n >= 6 {
                (0..n).map(|k| jac[k][i] * jac[k][j]).sum()
            } else {
                (0..6).map(|r| jac[i][r] * jac[j][r]).sum()
            };
        }
    }
    let mut det = 1.0;
    for i in 0..m {
        for j in 0..=i {
            let mut v = g[i][j];
            for k in 0..j {
                v -= g[i][k] * g[j][k];
            }
            if i == j {
                if v <= 0.0 {
                    return 0.0;
                }
                g[i][i] = v.sqrt();
                det *= v;
            } else {
                g[i][j] = v / g[j][j];
            }
        }
    }
    det.sqrt()
}
