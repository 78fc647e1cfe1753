//! The objective in f32, as the kernel evaluates it: FK's error against the target
//! (the paper's `‖A − T‖₁`, or the masked error of a partial pose), the 6-vector
//! residual of the local search and F (eq. 4). The CPU twin of the evaluation half
//! of `shaders/walk.wgsl` (same names, same order of operations).

use super::spec::AntScore;
use super::spec::WalkSpec;
use crate::math::Iso32;
use crate::pose_error::norm1_f32;
use crate::robot::chain::apply_motion32;

/// `‖FK(x) − T‖₁` in f32 (the shader's `fk` then `norm1`).
#[inline]
pub fn fk_err32(spec: &WalkSpec, x: &[f32], target: &Iso32) -> f32 {
    let mut t = spec.fixed32[0];
    for k in 0..x.len() {
        apply_motion32(&mut t, spec.kinds[k], x[k]);
        t = t.mul(&spec.fixed32[k + 1]);
    }
    pose_err32(&t, target, spec.mask.as_ref())
}

/// The error in F (eq. 4): the paper's `‖A − T‖₁` for a whole pose; with a
/// partial-pose mask, the 1-norm of the masked error in the target's frame
/// ([`masked32`]), which is 0 exactly when every constrained component is.
#[inline(always)]
pub fn pose_err32(t: &Iso32, target: &Iso32, mask: Option<&[f32; 6]>) -> f32 {
    match mask {
        None => norm1_f32(t, target),
        Some(m) => partial_residual32(t, target, m)
            .iter()
            .map(|v| v.abs())
            .sum(),
    }
}

/// The masked error of a partial pose in the target's frame, in f32: the twin of
/// [`crate::pose_error::axis_errors`] (the swing of the tool axis when exactly one
/// rotation axis is free), the free components zeroed (the shader's
/// `partial_residual`).
#[inline(always)]
pub fn partial_residual32(t: &Iso32, target: &Iso32, mask: &[f32; 6]) -> [f32; 6] {
    let mut e = masked32(target, &residual32(t, target), mask);
    if let Some(k) = swing_axis32(mask) {
        let w = swing32(t, target, k);
        for j in 0..3 {
            e[3 + j] = w[j] * mask[3 + j];
        }
    }
    e
}

/// The free rotation axis of a mask when exactly one is free.
#[inline(always)]
pub fn swing_axis32(mask: &[f32; 6]) -> Option<usize> {
    crate::pose_error::swing_axis(mask.map(|m| m != 0.0))
}

/// The swing that turns the tool's axis `k` onto the target's, in the target's
/// frame: angle × unit axis of `u × e_k`, `u` the tool's axis in the target frame.
#[inline(always)]
pub fn swing32(t: &Iso32, target: &Iso32, k: usize) -> [f32; 3] {
    let (a, b) = (&t.m, &target.m);
    let mut u = [0.0f32; 3];
    for (j, u) in u.iter_mut().enumerate() {
        *u = b[0][j] * a[0][k] + b[1][j] * a[1][k] + b[2][j] * a[2][k];
    }
    let c = match k {
        0 => [0.0, u[2], -u[1]],
        1 => [-u[2], 0.0, u[0]],
        _ => [u[1], -u[0], 0.0],
    };
    let s = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    let f = if s > 1e-7 { s.atan2(u[k]) / s } else { 1.0 };
    [f * c[0], f * c[1], f * c[2]]
}

/// A base-frame 6-vector (an error, or a Jacobian column) in the frame of `target`
/// (`R_Tᵀ` on each half), with the free components of `mask` zeroed (the shader's
/// `masked`).
#[inline(always)]
pub fn masked32(target: &Iso32, v: &[f32; 6], mask: &[f32; 6]) -> [f32; 6] {
    let r = &target.m;
    let mut o = [0.0f32; 6];
    for b in 0..2 {
        for j in 0..3 {
            o[3 * b + j] = (r[0][j] * v[3 * b] + r[1][j] * v[3 * b + 1] + r[2][j] * v[3 * b + 2])
                * mask[3 * b + j];
        }
    }
    o
}

/// F, its error ([`pose_err32`]), position error and rotation angle of the tool pose
/// `t` (the shader's `score`); with a partial-pose mask the errors are the norms of
/// the constrained components in the target's frame.
#[inline(always)]
pub fn score(t: &Iso32, target: &Iso32, in_limits: u32, mask: Option<&[f32; 6]>) -> AntScore {
    let (err, e) = match mask {
        None => (norm1_f32(t, target), residual32(t, target)),
        Some(m) => {
            let e = partial_residual32(t, target, m);
            (e.iter().map(|v| v.abs()).sum(), e)
        }
    };
    let pos = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
    let rot = (e[3] * e[3] + e[4] * e[4] + e[5] * e[5]).sqrt();
    AntScore {
        f: 1.0 / (1.0 + err) + in_limits as f32,
        err,
        pos,
        rot,
    }
}

/// atan2(y, x) for y ≥ 0 without a libm call, so that the lane pool's loops
/// vectorise: Cephes' atanf (within 3 ulp of the true value, a test), the
/// range reduced by selects (the shader's `atan2_pos`).
#[inline(always)]
pub fn atan2_pos32(y: f32, x: f32) -> f32 {
    const PI: f32 = std::f32::consts::PI;
    let ax = x.abs();
    let q = y / ax;
    let big = q > 2.414_213_6;
    let mid = q > 0.414_213_57;
    let (base, t) = if big {
        (0.5 * PI, -1.0 / q)
    } else if mid {
        (0.25 * PI, (q - 1.0) / (q + 1.0))
    } else {
        (0.0, q)
    };
    let z = t * t;
    let r = base
        + (((8.053_744_5e-2 * z - 1.387_768_6e-1) * z + 1.997_771_1e-1) * z - 3.333_295e-1) * z * t
        + t;
    let r = if y == 0.0 { 0.0 } else { r };
    if x < 0.0 { PI - r } else { r }
}

/// The 6-vector error of the tool pose `t` against `target`: the position difference
/// `p_T − p` and the rotation vector θ·u of the rotation from `t` to the target, from
/// `w = ½ Σ_c r_c × t_c = sin θ · u` and `cos θ = (tr(RᵀT) − 1)/2` (the shader's
/// `residual`).
#[inline(always)]
pub fn residual32(t: &Iso32, target: &Iso32) -> [f32; 6] {
    let (a, b) = (&t.m, &target.m);
    let mut w = [0.0f32; 3];
    let mut tr = 0.0f32;
    for c in 0..3 {
        w[0] += a[1][c] * b[2][c] - a[2][c] * b[1][c];
        w[1] += a[2][c] * b[0][c] - a[0][c] * b[2][c];
        w[2] += a[0][c] * b[1][c] - a[1][c] * b[0][c];
        tr += a[0][c] * b[0][c] + a[1][c] * b[1][c] + a[2][c] * b[2][c];
    }
    let sin = 0.5 * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    let angle = atan2_pos32(sin, 0.5 * (tr - 1.0));
    // θ/sin θ, → 1 for small angles; near π the axis from w is poor but finite.
    let k = if sin > 1e-7 { 0.5 * angle / sin } else { 0.5 };
    [
        b[0][3] - a[0][3],
        b[1][3] - a[1][3],
        b[2][3] - a[2][3],
        k * w[0],
        k * w[1],
        k * w[2],
    ]
}
