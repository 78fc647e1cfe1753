//! The IK problem: a target pose, the error norms, and the paper's objective F (eq. 4).
//!
//! The colony only sees "F of these joint values"; everything about robots lives here
//! and in [`crate::robot`].

use crate::math::{Iso, Iso32};

/// `‖A − T‖₁`: the induced matrix 1-norm of the 4×4 difference (largest absolute
/// column sum, MATLAB's `norm(X, 1)`). The bottom rows of both are `[0 0 0 1]`.
pub fn norm1(a: &Iso, t: &Iso) -> f64 {
    let mut worst: f64 = 0.0;
    for j in 0..4 {
        let mut s = 0.0;
        for i in 0..3 {
            let (x, y) = if j < 3 {
                (a.r[i][j], t.r[i][j])
            } else {
                (a.t[i], t.t[i])
            };
            s += (x - y).abs();
        }
        worst = worst.max(s);
    }
    worst
}

/// `‖A − T‖₁` in f32, in the exact operation order of the shader's `norm1`.
#[inline(always)]
pub fn norm1_f32(a: &Iso32, t: &Iso32) -> f32 {
    let mut worst = 0.0f32;
    for j in 0..4 {
        let s = (a.m[0][j] - t.m[0][j]).abs()
            + (a.m[1][j] - t.m[1][j]).abs()
            + (a.m[2][j] - t.m[2][j]).abs();
        worst = worst.max(s);
    }
    worst
}

/// Position error: the distance between the two origins (robot units).
pub fn pos_err(a: &Iso, t: &Iso) -> f64 {
    let d = [a.t[0] - t.t[0], a.t[1] - t.t[1], a.t[2] - t.t[2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// Rotation error: the angle of `R_aᵀ·R_t` (radians, in [0, π]).
pub fn rot_err(a: &Iso, t: &Iso) -> f64 {
    // trace(R_aᵀ R_t) = Σ_ij a_ij t_ij; use atan2 of |axis| and trace for accuracy near 0.
    let mut tr = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            tr += a.r[i][j] * t.r[i][j];
        }
    }
    // skew part of R = R_aᵀ R_t
    let r = |i: usize, j: usize| (0..3).map(|k| a.r[k][i] * t.r[k][j]).sum::<f64>();
    let v = [r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1)];
    let s = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    s.atan2(tr - 1.0)
}

/// The paper's objective, eq. (4): `F = 1/(1 + ‖A − T‖₁) + Σ C_i`, where `in_limits`
/// is the number of free variables inside their joint limits (each `C_i = 1`).
pub fn objective(err: f64, in_limits: usize) -> f64 {
    1.0 / (1.0 + err) + in_limits as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norm1_is_induced_not_entrywise() {
        let a = Iso::IDENTITY;
        let mut t = Iso::IDENTITY;
        t.t = [1.0, 2.0, 0.0];
        t.r[0][0] = 0.5;
        // column sums: 0.5, 0, 0, 3 -> 3 (entrywise would be 3.5)
        assert!((norm1(&a, &t) - 3.0).abs() < 1e-15);
        assert!((norm1_f32(&a.to_f32(), &t.to_f32()) - 3.0).abs() < 1e-7);
    }

    #[test]
    fn rotation_error_of_a_known_rotation() {
        let a = Iso::rot_x(0.0);
        let t = Iso::rot_x(0.3).mul(&Iso::rot_y(0.0));
        assert!((rot_err(&a, &t) - 0.3).abs() < 1e-14);
        assert!((rot_err(&a, &Iso::rot_z(3.0)) - 3.0).abs() < 1e-12);
        assert!(rot_err(&t, &t) < 1e-15);
    }
}
