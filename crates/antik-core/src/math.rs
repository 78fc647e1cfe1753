//! Rigid transforms in f64 and f32, and the f32 sine/cosine shared with the shaders.

/// Largest accepted |‖q‖ − 1| of a pose's quaternion ([`Iso::from_pose7`]; it is
/// then normalised).
pub const QUAT_NORM_TOL: f64 = 1e-3;

/// A rigid transform: rotation `r` (row-major 3×3) and translation `t`.
///
/// It stands for the 4×4 homogeneous matrix `[r t; 0 0 0 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Iso {
    /// Rotation, row-major.
    pub r: [[f64; 3]; 3],
    /// Translation.
    pub t: [f64; 3],
}

impl Default for Iso {
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// Largest accepted deviation of a target's rotation matrix from orthonormal (it is
/// then re-orthonormalised): pose files and the library's targets alike.
pub const POSE_RIGID_TOL: f64 = 1e-4;

impl Iso {
    /// The identity transform.
    pub const IDENTITY: Iso = Iso {
        r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        t: [0.0; 3],
    };

    /// Rotation about x by `a` radians.
    pub fn rot_x(a: f64) -> Iso {
        let (s, c) = a.sin_cos();
        Iso {
            r: [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
            t: [0.0; 3],
        }
    }

    /// Rotation about y by `a` radians.
    pub fn rot_y(a: f64) -> Iso {
        let (s, c) = a.sin_cos();
        Iso {
            r: [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
            t: [0.0; 3],
        }
    }

    /// Rotation about z by `a` radians.
    pub fn rot_z(a: f64) -> Iso {
        let (s, c) = a.sin_cos();
        Iso {
            r: [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
            t: [0.0; 3],
        }
    }

    /// Pure translation.
    pub fn trans(x: f64, y: f64, z: f64) -> Iso {
        Iso {
            r: Self::IDENTITY.r,
            t: [x, y, z],
        }
    }

    /// The pose `x y z qw qx qy qz` (finite values), its quaternion normalised,
    /// by the one rule of pose files, world files and the bindings: the error is
    /// the quaternion's norm where it is off 1 by more than [`QUAT_NORM_TOL`].
    pub fn from_pose7(v: &[f64; 7]) -> Result<Iso, f64> {
        let n = (v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]).sqrt();
        // A norm that is not a number fails too.
        if (n - 1.0).abs() > QUAT_NORM_TOL || n.is_nan() {
            return Err(n);
        }
        let mut t = Iso::from_quat(v[3] / n, v[4] / n, v[5] / n, v[6] / n);
        t.t = [v[0], v[1], v[2]];
        Ok(t)
    }

    /// Rotation matrix from a unit quaternion `(w, x, y, z)`.
    pub fn from_quat(w: f64, x: f64, y: f64, z: f64) -> Iso {
        let q = glam::DQuat::from_xyzw(x, y, z, w);
        let m = glam::DMat3::from_quat(q);
        let c = m.to_cols_array_2d();
        Iso {
            r: [
                [c[0][0], c[1][0], c[2][0]],
                [c[0][1], c[1][1], c[2][1]],
                [c[0][2], c[1][2], c[2][2]],
            ],
            t: [0.0; 3],
        }
    }

    /// The rotation as a unit quaternion `(w, x, y, z)`.
    pub fn to_quat(self) -> [f64; 4] {
        let r = &self.r;
        let m = glam::DMat3::from_cols_array_2d(&[
            [r[0][0], r[1][0], r[2][0]],
            [r[0][1], r[1][1], r[2][1]],
            [r[0][2], r[1][2], r[2][2]],
        ]);
        let q = glam::DQuat::from_mat3(&m).normalize();
        [q.w, q.x, q.y, q.z]
    }

    /// Roll-pitch-yaw (URDF convention: `Rz(yaw)·Ry(pitch)·Rx(roll)`) and a translation.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Iso {
        let r = Iso::rot_z(rpy[2])
            .mul(&Iso::rot_y(rpy[1]))
            .mul(&Iso::rot_x(rpy[0]));
        Iso { r: r.r, t: xyz }
    }

    /// Composition `self · o`.
    pub fn mul(&self, o: &Iso) -> Iso {
        let a = &self.r;
        let b = &o.r;
        let mut r = [[0.0; 3]; 3];
        let mut t = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
            }
            t[i] = a[i][0] * o.t[0] + a[i][1] * o.t[1] + a[i][2] * o.t[2] + self.t[i];
        }
        Iso { r, t }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Iso {
        let mut r = [[0.0; 3]; 3];
        let mut t = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = self.r[j][i];
            }
        }
        for i in 0..3 {
            t[i] = -(r[i][0] * self.t[0] + r[i][1] * self.t[1] + r[i][2] * self.t[2]);
        }
        Iso { r, t }
    }

    /// The point `p` (in this frame's coordinates) in the parent frame.
    pub fn point(&self, p: [f64; 3]) -> [f64; 3] {
        let r = &self.r;
        std::array::from_fn(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2] + self.t[i])
    }

    /// The direction `v` (in this frame's coordinates) in the parent frame.
    pub fn vector(&self, v: [f64; 3]) -> [f64; 3] {
        let r = &self.r;
        std::array::from_fn(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
    }

    /// The top 3×4 of the homogeneous matrix, row-major.
    pub fn rows(&self) -> [[f64; 4]; 3] {
        let mut m = [[0.0; 4]; 3];
        for i in 0..3 {
            m[i] = [self.r[i][0], self.r[i][1], self.r[i][2], self.t[i]];
        }
        m
    }

    /// From the top 3×4 of a homogeneous matrix, row-major, without checks.
    pub fn from_rows(m: &[[f64; 4]; 3]) -> Iso {
        let mut r = [[0.0; 3]; 3];
        let mut t = [0.0; 3];
        for i in 0..3 {
            r[i] = [m[i][0], m[i][1], m[i][2]];
            t[i] = m[i][3];
        }
        Iso { r, t }
    }

    /// Why this is not a rigid transform within `tol` (see [`Iso::rigidity_defect`]),
    /// in words: a value that is not finite, a reflection or a degenerate rotation
    /// part (det ≤ 0), or how far it is off orthonormal. `None` when it is rigid.
    pub fn not_rigid(&self, tol: f64) -> Option<String> {
        let defect = self.rigidity_defect();
        if defect <= tol {
            return None;
        }
        let r = &self.r;
        Some(if !defect.is_finite() {
            if r.iter()
                .flatten()
                .chain(self.t.iter())
                .any(|v| !v.is_finite())
            {
                "a value is not finite".into()
            } else {
                let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
                    - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
                    + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
                if det < 0.0 {
                    "the rotation part is a reflection (determinant < 0), not a rotation".into()
                } else {
                    "the rotation part is degenerate (determinant 0), not a rotation".into()
                }
            }
        } else {
            format!(
                "the rotation part is not a rotation (off orthonormal by {:.2e})",
                defect
            )
        })
    }

    /// This transform as a target: refused (saying why) when it is not rigid within
    /// [`POSE_RIGID_TOL`]; re-orthonormalised where it is off by more than round-off
    /// (1e-12), else kept bit for bit (a rotation from a quaternion or an FK), so
    /// that pose files, the library and Python give the solver the same target.
    pub fn as_target(self) -> Result<Iso, String> {
        if let Some(why) = self.not_rigid(POSE_RIGID_TOL) {
            return Err(why);
        }
        Ok(if self.rigidity_defect() > 1e-12 {
            self.orthonormalized()
        } else {
            self
        })
    }

    /// How far the rotation part is from orthonormal with determinant +1:
    /// the largest entry of `|RᵀR − I|`, or infinity when det ≤ 0 or a value is not finite.
    pub fn rigidity_defect(&self) -> f64 {
        let r = &self.r;
        if r.iter()
            .flatten()
            .chain(self.t.iter())
            .any(|v| !v.is_finite())
        {
            return f64::INFINITY;
        }
        let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
            - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
            + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
        if det <= 0.0 {
            return f64::INFINITY;
        }
        let mut worst: f64 = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                let dot: f64 = (0..3).map(|k| r[k][i] * r[k][j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                worst = worst.max((dot - want).abs());
            }
        }
        worst
    }

    /// Re-orthonormalises the rotation (nearest rotation by quaternion round trip).
    pub fn orthonormalized(&self) -> Iso {
        let q = self.to_quat();
        let mut o = Iso::from_quat(q[0], q[1], q[2], q[3]);
        o.t = self.t;
        o
    }

    /// The f32 copy of this transform in the kernels' layout.
    pub fn to_f32(self) -> Iso32 {
        let mut m = [[0.0f32; 4]; 3];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] = self.r[i][j] as f32;
            }
            m[i][3] = self.t[i] as f32;
        }
        Iso32 { m }
    }
}

/// A rigid transform in f32: the top 3×4 of the homogeneous matrix, row-major.
///
/// Keep in sync with `Iso` in `shaders/walk.wgsl` (three `vec4<f32>` rows).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Iso32 {
    /// Rows `[r00 r01 r02 t0]`, `[r10 …]`, `[r20 …]`.
    pub m: [[f32; 4]; 3],
}

impl Iso32 {
    /// `self · o`, in the exact operation order of the shader's `iso_mul`.
    #[inline(always)]
    pub fn mul(&self, o: &Iso32) -> Iso32 {
        let a = &self.m;
        let b = &o.m;
        let mut m = [[0.0f32; 4]; 3];
        for i in 0..3 {
            for j in 0..4 {
                m[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
            }
            m[i][3] += a[i][3];
        }
        Iso32 { m }
    }

    /// `self · Rz(θ)` given `(sin θ, cos θ)`, as the shader's `post_rot_z`.
    #[inline(always)]
    pub fn post_rot_z(&mut self, s: f32, c: f32) {
        for i in 0..3 {
            let x = self.m[i][0];
            let y = self.m[i][1];
            self.m[i][0] = c * x + s * y;
            self.m[i][1] = c * y - s * x;
        }
    }

    /// `self · Tz(q)`, as the shader's `post_trans_z`.
    #[inline(always)]
    pub fn post_trans_z(&mut self, q: f32) {
        for i in 0..3 {
            self.m[i][3] += q * self.m[i][2];
        }
    }
}

/// Sine and cosine in f32 by Cody–Waite range reduction and Cephes' minimax
/// polynomials on [−π/4, π/4], accurate to a few ulp for |x| < 10⁴.
///
/// WGSL's built-in `sin`/`cos` may be as coarse as 2⁻¹¹ absolute error under
/// Vulkan, which is above the paper's grid step, so both backends use this one
/// (its twin is `sincos` in `shaders/walk.wgsl`).
#[inline(always)]
pub fn sincos_f32(x: f32) -> (f32, f32) {
    const TWO_OVER_PI: f32 = std::f32::consts::FRAC_2_PI;
    const P1: f32 = 1.570_312_5;
    const P2: f32 = 4.837_513e-4;
    const P3: f32 = 7.549_79e-8;
    // Round half to even, as WGSL's `round`; the 1.5·2²³ trick stays inline on x86-64
    // without SSE4.1 (exact for |x·2/π| < 2²²).
    const MAGIC: f32 = 12_582_912.0;
    let k = (x * TWO_OVER_PI + MAGIC) - MAGIC;
    let r = ((x - k * P1) - k * P2) - k * P3;
    let z = r * r;
    let s = ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1) * z * r + r;
    let c = ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2) * z * z - 0.5 * z + 1.0;
    match (k as i32) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sincos_is_accurate() {
        let mut worst: f64 = 0.0;
        let mut x = -20.0f32;
        while x < 20.0 {
            let (s, c) = sincos_f32(x);
            let (s64, c64) = (x as f64).sin_cos();
            worst = worst
                .max((s as f64 - s64).abs())
                .max((c as f64 - c64).abs());
            x += 0.000_37;
        }
        assert!(worst < 3e-7, "worst abs error {worst}");
    }

    #[test]
    fn inverse_and_rigidity() {
        let a = Iso::rot_x(0.3)
            .mul(&Iso::trans(1.0, 2.0, 3.0))
            .mul(&Iso::rot_z(-1.1));
        let i = a.mul(&a.inverse());
        for r in 0..3 {
            for c in 0..3 {
                assert!((i.r[r][c] - if r == c { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
            assert!(i.t[r].abs() < 1e-12);
        }
        assert!(a.rigidity_defect() < 1e-12);
        let mut bad = a;
        bad.r[0][0] *= 2.0;
        assert!(bad.rigidity_defect() > 0.1);
    }

    #[test]
    fn quaternion_round_trip() {
        let a = Iso::rot_x(0.3).mul(&Iso::rot_y(1.2)).mul(&Iso::rot_z(-2.5));
        let q = a.to_quat();
        let b = Iso::from_quat(q[0], q[1], q[2], q[3]);
        for r in 0..3 {
            for c in 0..3 {
                assert!((a.r[r][c] - b.r[r][c]).abs() < 1e-12);
            }
        }
    }
}

/// SplitMix64: a small deterministic generator for synthetic inputs (poses of
/// `bench` and `eval`, test data) and the branch search's random starts. Not the
/// colony's generator (that is `colony::rng`).
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) (53 bits).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi].
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
}

/// glam's `DAffine3` (the façade's poses) from a rigid transform.
impl From<Iso> for glam::DAffine3 {
    fn from(t: Iso) -> Self {
        let r = &t.r;
        glam::DAffine3 {
            matrix3: glam::DMat3::from_cols(
                glam::DVec3::new(r[0][0], r[1][0], r[2][0]),
                glam::DVec3::new(r[0][1], r[1][1], r[2][1]),
                glam::DVec3::new(r[0][2], r[1][2], r[2][2]),
            ),
            translation: glam::DVec3::from_array(t.t),
        }
    }
}

/// A rigid transform from glam's `DAffine3` (its rotation taken as given).
impl From<glam::DAffine3> for Iso {
    fn from(a: glam::DAffine3) -> Self {
        let (c0, c1, c2) = (a.matrix3.x_axis, a.matrix3.y_axis, a.matrix3.z_axis);
        Iso {
            r: [[c0.x, c1.x, c2.x], [c0.y, c1.y, c2.y], [c0.z, c1.z, c2.z]],
            t: a.translation.to_array(),
        }
    }
}
