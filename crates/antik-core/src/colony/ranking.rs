//! The order of a group's ants: inside the limits first, then by F, then by error
//! (with a preference's secondary order among the converged).

use super::state::SecondaryFn;
use crate::kernel::spec::{AntScore, WalkSpec};
use crate::robot::MAX_VARS;

/// The ant index bits of a rank key (at most 4096 ants a group).
pub(super) const ANT_MASK: u64 = 0xFFF;

/// The number of joints inside their limits, `Σ C_i`, recovered from F and the error
/// (F = 1/(1 + err) + Σ C_i).
#[inline]
pub fn in_limits(f: f32, err: f32) -> i32 {
    (f - 1.0 / (1.0 + err)).round() as i32
}

/// Whether ant a is better than ant b: higher F, compared as (Σ C_i, then smaller
/// error). That orders exactly as F does in real arithmetic, without f32's rounding of
/// F near n + 1, where the bonus leaves the error few bits.
#[inline]
pub fn better(fa: f32, ea: f32, fb: f32, eb: f32) -> bool {
    rank_order(fa, ea, fb, eb) == std::cmp::Ordering::Less
}

/// Ordering of ants, best first (see [`better`]).
#[inline]
pub fn rank_order(fa: f32, ea: f32, fb: f32, eb: f32) -> std::cmp::Ordering {
    in_limits(fb, eb)
        .cmp(&in_limits(fa, ea))
        .then(ea.total_cmp(&eb))
}

/// Ranks the ants of one problem's group best first into `ranked` (ant indices, one
/// per ant that counts): by (Σ C_i, then error), lowest index on ties (see
/// [`better`]), sorted as one integer key each: (MAX_VARS − Σ C_i, the error's bits,
/// which order as the error for non-negative f32, ant). With a secondary cost (of
/// problem p), converged ants come first within their Σ C_i (bit 43 clear) and are
/// ordered by the cost instead of the error.
#[inline]
pub(super) fn rank_ants(
    spec: &WalkSpec,
    sc: &[AntScore],
    xs: &[f32],
    secondary: Option<(&SecondaryFn, usize)>,
    ranked: &mut [u64],
) {
    let n = spec.n();
    for (a, r) in ranked.iter_mut().enumerate() {
        let k = in_limits(sc[a].f, sc[a].err).clamp(0, MAX_VARS as i32);
        let (late, v) = match secondary {
            Some((cost, p)) if crate::kernel::spec::hit(&sc[a], spec.ls_done) => {
                (0u64, cost(p, &xs[a * n..(a + 1) * n]))
            }
            Some(_) => (1u64, sc[a].err),
            None => (0u64, sc[a].err),
        };
        let v = if v.is_nan() {
            f32::INFINITY
        } else {
            v.max(0.0)
        };
        *r = ((MAX_VARS as u64 - k as u64) << 44)
            | (late << 43)
            | ((v.to_bits() as u64) << 12)
            | a as u64;
    }
    ranked.sort_unstable();
    for r in ranked.iter_mut() {
        *r &= ANT_MASK;
    }
}
