//! The pose error and the objective: the error norms of a reached pose against its
//! target (the paper's ‖A − T‖₁, position and rotation errors, per-axis errors),
//! tolerances, and the paper's objective F (eq. 4).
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

/// The six error components of the tool pose `a` against the target `t` in the
/// target's frame, for the per-axis tolerances `tol` (infinite = free): the position
/// part `R_tᵀ(p_t − p_a)`, and the rotation part `R_tᵀ·ω`, where `ω` is the rotation
/// vector of `R_t·R_aᵀ` (as TRAC-IK's twist in the target frame). When exactly one
/// rotation axis `k` is free, the rotation part is instead the swing that turns the
/// tool's axis `k` onto the target's (angle × unit axis of `a_k × t_k`, in the target
/// frame; its component `k` is 0): the rotation vector's other two components are
/// not continuous when the free rotation about `k` passes π, the swing is. At small
/// errors the two agree.
pub fn axis_errors(a: &Iso, t: &Iso, tol: &[f64; 6]) -> [f64; 6] {
    let mut e = to_target_frame(t, &residual(a, t));
    if let Some(k) = swing_axis(tol.map(|v| v.is_finite())) {
        // The tool's axis k in the target's frame.
        let u: [f64; 3] =
            std::array::from_fn(|j| (0..3).map(|i| t.r[i][j] * a.r[i][k]).sum::<f64>());
        let c = cross_unit(&u, k);
        let s = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        let f = if s > 1e-12 { s.atan2(u[k]) / s } else { 1.0 };
        for j in 0..3 {
            e[3 + j] = f * c[j];
        }
    }
    e
}

/// The free rotation axis when exactly one of the three is free (`constrained` per
/// axis x, y, z, rx, ry, rz).
#[inline]
pub fn swing_axis(constrained: [bool; 6]) -> Option<usize> {
    match (constrained[3], constrained[4], constrained[5]) {
        (false, true, true) => Some(0),
        (true, false, true) => Some(1),
        (true, true, false) => Some(2),
        _ => None,
    }
}

/// `u × e_k`.
#[inline]
fn cross_unit(u: &[f64; 3], k: usize) -> [f64; 3] {
    match k {
        0 => [0.0, u[2], -u[1]],
        1 => [-u[2], 0.0, u[0]],
        _ => [u[1], -u[0], 0.0],
    }
}

/// `(R_tᵀ·v₀..₂, R_tᵀ·v₃..₅)`: a 6-vector of the base frame (an error, or a column
/// of the geometric Jacobian) in the frame of `t`.
#[inline]
pub fn to_target_frame(t: &Iso, v: &[f64; 6]) -> [f64; 6] {
    let mut o = [0.0; 6];
    for b in 0..2 {
        for j in 0..3 {
            o[3 * b + j] =
                t.r[0][j] * v[3 * b] + t.r[1][j] * v[3 * b + 1] + t.r[2][j] * v[3 * b + 2];
        }
    }
    o
}

/// When a tool pose counts as reaching its target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tolerance {
    /// The whole pose: the position error (the distance between the origins) at most
    /// `pos`, and the rotation angle at most `rot`.
    Pose {
        /// Robot units.
        pos: f64,
        /// Radians.
        rot: f64,
    },
    /// Per-axis tolerances in the target's frame on the components of
    /// [`axis_errors`] (x, y, z in robot units, then rx, ry, rz in rad): each
    /// `|e_i| ≤ tol_i`. An infinite tolerance leaves that axis free (a partial
    /// pose); the position and rotation errors reported are the norms of the
    /// constrained components.
    Axes([f64; 6]),
}

impl Tolerance {
    /// Position-only: every position axis within `pos`, the orientation free.
    pub fn position_only(pos: f64) -> Self {
        let f = f64::INFINITY;
        Tolerance::Axes([pos, pos, pos, f, f, f])
    }

    /// Every tolerance times `f` (a free axis stays free).
    pub fn scaled(&self, f: f64) -> Self {
        match *self {
            Tolerance::Pose { pos, rot } => Tolerance::Pose {
                pos: pos * f,
                rot: rot * f,
            },
            Tolerance::Axes(t) => Tolerance::Axes(t.map(|v| v * f)),
        }
    }

    /// The per-axis tolerances, if these are.
    pub fn axes(&self) -> Option<&[f64; 6]> {
        match self {
            Tolerance::Pose { .. } => None,
            Tolerance::Axes(t) => Some(t),
        }
    }

    /// With per-axis tolerances, 1 for a constrained axis and 0 for a free one.
    pub fn mask(&self) -> Option<[f64; 6]> {
        match self {
            Tolerance::Pose { .. } => None,
            Tolerance::Axes(t) => Some(t.map(|v| if v.is_finite() { 1.0 } else { 0.0 })),
        }
    }

    /// The smallest finite tolerance of the position part and of the rotation part
    /// (`None` where all of that part is free).
    pub fn scales(&self) -> (Option<f64>, Option<f64>) {
        match *self {
            Tolerance::Pose { pos, rot } => (Some(pos), Some(rot)),
            Tolerance::Axes(t) => {
                let min = |s: &[f64]| s.iter().copied().filter(|v| v.is_finite()).reduce(f64::min);
                (min(&t[..3]), min(&t[3..]))
            }
        }
    }

    /// The position error, the rotation error and whether the target is met.
    pub fn check(&self, a: &Iso, t: &Iso) -> (f64, f64, bool) {
        match self {
            Tolerance::Pose { pos, rot } => {
                let (pe, re) = (pos_err(a, t), rot_err(a, t));
                (pe, re, pe <= *pos && re <= *rot)
            }
            Tolerance::Axes(tol) => {
                let e = axis_errors(a, t, tol);
                let mut sq = [0.0f64; 2];
                let mut met = true;
                for i in 0..6 {
                    if tol[i].is_finite() {
                        sq[i / 3] += e[i] * e[i];
                        met &= e[i].abs() <= tol[i];
                    }
                }
                (sq[0].sqrt(), sq[1].sqrt(), met)
            }
        }
    }

    /// Checks the values: no NaN, none negative, and per axis at least one axis
    /// constrained.
    pub fn validate(&self) -> crate::Result<()> {
        use crate::Error;
        match *self {
            Tolerance::Pose { pos, rot } => {
                for (name, v) in [("pos-tol", pos), ("rot-tol", rot)] {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(Error::param(name, v, "must be a positive number"));
                    }
                }
            }
            Tolerance::Axes(t) => {
                const AXES: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];
                for (k, v) in t.iter().enumerate() {
                    if v.is_nan() || *v <= 0.0 {
                        return Err(Error::param(
                            "tol",
                            v,
                            format!(
                                "axis {}: a tolerance must be a positive number or inf (free)",
                                AXES[k]
                            ),
                        ));
                    }
                }
                if t.iter().all(|v| v.is_infinite()) {
                    return Err(Error::param(
                        "tol",
                        "inf,inf,inf,inf,inf,inf",
                        "all six axes are free: nothing to solve for",
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The paper's objective, eq. (4): `F = 1/(1 + ‖A − T‖₁) + Σ C_i`, where `in_limits`
/// is the number of free variables inside their joint limits (each `C_i = 1`).
pub fn objective(err: f64, in_limits: usize) -> f64 {
    1.0 / (1.0 + err) + in_limits as f64
}

/// The 6-vector error: position difference and the rotation vector of `R_t·R_aᵀ`.
pub fn residual(a: &Iso, t: &Iso) -> [f64; 6] {
    let p = [t.t[0] - a.t[0], t.t[1] - a.t[1], t.t[2] - a.t[2]];
    // R = R_t · R_aᵀ
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| t.r[i][k] * a.r[j][k]).sum();
        }
    }
    let v = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    let s = 0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let c = 0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0);
    let angle = s.atan2(c);
    let w = if s > 1e-9 {
        let k = angle / (2.0 * s);
        [v[0] * k, v[1] * k, v[2] * k]
    } else if c > 0.0 {
        [0.5 * v[0], 0.5 * v[1], 0.5 * v[2]]
    } else {
        // angle ≈ π: axis from the diagonal
        let d = [r[0][0], r[1][1], r[2][2]];
        let i = (0..3).max_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap_or(0);
        let mut axis = [0.0; 3];
        axis[i] = ((d[i] + 1.0) * 0.5).max(0.0).sqrt();
        for j in 0..3 {
            if j != i {
                axis[j] = (r[i][j] + r[j][i]) / (4.0 * axis[i].max(1e-12));
            }
        }
        let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
            .sqrt()
            .max(1e-12);
        [
            axis[0] / n * angle,
            axis[1] / n * angle,
            axis[2] / n * angle,
        ]
    };
    [p[0], p[1], p[2], w[0], w[1], w[2]]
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
