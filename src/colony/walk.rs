//! One ant's walk: the CPU twin of `shaders/walk.wgsl` (same names, same order of
//! operations). Draws a digit per column from the pheromone (eq. 6), decodes the
//! path (eq. 5), optionally improves the point by a few damped Gauss–Newton
//! (Levenberg–Marquardt) steps in f32 (the memetic colony's local search, see
//! [`super::local`]), and evaluates FK and the objective F (eq. 4) in f32.

use super::encoding::{EncodingKind, VarCodec32, decode32, gray_digit};
use super::params::PheromoneModel;
use super::rng::{column_bits, unit_f32};
use crate::math::Iso32;
use crate::problem::norm1_f32;
use crate::robot::JointKind;
use crate::robot::chain::apply_motion32;

/// Pheromone values of one column with edge pheromone: a 10×10 matrix (row = the
/// previous digit). With positional pheromone a column has one row of 10.
pub const fn block(model: PheromoneModel) -> usize {
    match model {
        PheromoneModel::Edges => 100,
        PheromoneModel::Positional => 10,
    }
}

/// Everything about a batch that stays fixed over its iterations.
#[derive(Clone, Debug)]
pub struct WalkSpec {
    /// Kinds of the free joints.
    pub kinds: Vec<JointKind>,
    /// `F0 … Fn` of the reduced chain in f32.
    pub fixed32: Vec<Iso32>,
    /// Decode parameters of each variable.
    pub vars: Vec<VarCodec32>,
    /// Encoding.
    pub encoding: EncodingKind,
    /// Pheromone placement.
    pub pheromone: PheromoneModel,
    /// Digits per variable.
    pub d: usize,
    /// Ants per group.
    pub ants: usize,
    /// 32-bit seed.
    pub seed: u32,
    /// Target pose of every problem.
    pub targets: Vec<Iso32>,
    /// Random-stream key of every problem ([`super::rng::row_key`] of its global row).
    pub keys: Vec<u32>,
    /// Local-search steps per ant after the walk (0 = the paper's pure colony).
    pub local_steps: u32,
    /// Initial damping λ of the local search.
    pub lambda: f32,
    /// The local search stops once the squared error is below this.
    pub ls_done: f32,
    /// The local search stops when, after two or more steps, the squared error is
    /// above this times that of two steps before (and above 10⁶·`ls_done`); 0 = never.
    pub ls_stall: f32,
    /// Partial poses: 1 for every constrained axis of the target's frame (x, y, z,
    /// rx, ry, rz), 0 for a free one. The local search then minimises the masked
    /// error in the target's frame, and F's error is that error's 1-norm
    /// ([`pose_err32`]); `None` is the whole pose, with the paper's ‖A − T‖₁.
    pub mask: Option<[f32; 6]>,
    /// Lazy ants: a problem's step needs its ants only up to the first whose local
    /// search converged ([`hit`]); a backend may skip the ants after it.
    pub lazy: bool,
}

/// Whether an ant's local search converged: its squared 6-vector error, from its
/// reported position and rotation errors, is below `ls_done`. The host and every
/// backend decide it by this one formula on the same numbers.
#[inline(always)]
pub fn hit(s: &AntScore, ls_done: f32) -> bool {
    s.pos * s.pos + s.rot * s.rot < ls_done
}

/// The score of an ant a lazy backend skipped (never ranked above a walked one).
pub const SKIPPED: AntScore = AntScore {
    f: f32::NEG_INFINITY,
    err: f32::INFINITY,
    pos: f32::INFINITY,
    rot: f32::INFINITY,
};

impl WalkSpec {
    /// The ants of a problem's step that count: all `m`, or with lazy ants those up
    /// to and including the first that converged.
    pub fn valid_ants(&self, scores: &[AntScore]) -> usize {
        if self.lazy && self.local_steps > 0 {
            scores
                .iter()
                .position(|s| hit(s, self.ls_done))
                .map_or(scores.len(), |a| a + 1)
        } else {
            scores.len()
        }
    }
}

/// What one ant's step yields besides its path: F and ‖A − T‖₁ (eq. 4) at the ant's
/// final point, and with local search that point's position error and rotation
/// angle (−1 without: the pure colony does not compute them), all in f32.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AntScore {
    /// Objective F.
    pub f: f32,
    /// `‖A − T‖₁`.
    pub err: f32,
    /// Position error (robot units).
    pub pos: f32,
    /// Rotation error (rad).
    pub rot: f32,
}

impl WalkSpec {
    /// Number of free variables.
    pub fn n(&self) -> usize {
        self.kinds.len()
    }
    /// Columns of a path.
    pub fn columns(&self) -> usize {
        self.d * self.n()
    }
    /// u32 words of a packed path (8 digits a word).
    pub fn words(&self) -> usize {
        self.columns().div_ceil(8)
    }
    /// Pheromone values per problem.
    pub fn table_len(&self) -> usize {
        self.columns() * block(self.pheromone)
    }
    /// Number of problems.
    pub fn problems(&self) -> usize {
        self.targets.len()
    }
}

/// Index of the pheromone on the move into column `c` from digit `prev`, to digit `r`.
#[inline(always)]
pub fn edge_index(model: PheromoneModel, c: usize, prev: u32, r: u32) -> usize {
    match model {
        PheromoneModel::Edges => c * 100 + prev as usize * 10 + r as usize,
        PheromoneModel::Positional => c * 10 + r as usize,
    }
}

/// Cumulative sums of a row of 10 pheromone values, by a fixed shallow tree (depth 4
/// instead of a 9-add chain) that the shader's `draw_digit` repeats operation for
/// operation. `c[9]` is the total.
#[inline(always)]
pub fn row_cumsum(r: &[f32]) -> [f32; 10] {
    let p01 = r[0] + r[1];
    let p23 = r[2] + r[3];
    let p45 = r[4] + r[5];
    let p67 = r[6] + r[7];
    let p89 = r[8] + r[9];
    let c3 = p01 + p23;
    let c5 = c3 + p45;
    let c7 = c3 + (p45 + p67);
    [
        r[0],
        p01,
        p01 + r[2],
        c3,
        c3 + r[4],
        c5,
        c5 + r[6],
        c7,
        c7 + r[8],
        c7 + p89,
    ]
}

/// Draws one digit from a row of 10 pheromone values with probability ∝ τ (eq. 6):
/// `u = U[0,1)·Σ`, digit = how many of the first nine cumulative sums are ≤ u
/// (branch-free; the shader's `draw_digit`).
#[inline(always)]
pub fn draw_digit(row: &[f32], bits: u32) -> u32 {
    let c = row_cumsum(row);
    let u = unit_f32(bits) * c[9];
    let mut digit = 0u32;
    for r in 0..9 {
        digit += (c[r] <= u) as u32;
    }
    digit
}

/// Walks one ant over `table` (this problem's pheromone): the one-lane case of
/// [`walk_ants`]. Writes its packed path and its final joint values into `x`.
#[inline]
pub fn walk_ant(
    spec: &WalkSpec,
    table: &[f32],
    target: &Iso32,
    key: u32,
    path: &mut [u32],
    x: &mut [f32],
) -> AntScore {
    let mut out = [AntScore::default()];
    walk_ants::<1>(spec, table, target, [key], path, x, &mut out);
    out[0]
}

/// Most free variables a chain may have.
pub const MAX_VARS: usize = 16;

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
/// [`crate::problem::axis_errors`] (the swing of the tool axis when exactly one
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
    crate::problem::swing_axis(mask.map(|m| m != 0.0))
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

/// Unpacks digit `c` of a packed path.
#[inline(always)]
pub fn path_digit(path: &[u32], c: usize) -> u32 {
    (path[c / 8] >> (4 * (c % 8))) & 0xF
}

/// Unpacks a whole path.
pub fn unpack_path(path: &[u32], columns: usize) -> Vec<u8> {
    (0..columns).map(|c| path_digit(path, c) as u8).collect()
}

/// Calls `f::<L, ENC, POS>(args)` monomorphised for the spec's encoding (ENC: 0
/// paper, 1 range, 2 Gray) and pheromone model (POS: positional).
macro_rules! by_model {
    ($spec:expr, $f:ident::<$l:tt>($($arg:expr),*)) => {
        match ($spec.encoding, $spec.pheromone) {
            (EncodingKind::Gray, PheromoneModel::Positional) => $f::<$l, 2, true>($($arg),*),
            (EncodingKind::Gray, PheromoneModel::Edges) => $f::<$l, 2, false>($($arg),*),
            (EncodingKind::Range, PheromoneModel::Positional) => $f::<$l, 1, true>($($arg),*),
            (EncodingKind::Range, PheromoneModel::Edges) => $f::<$l, 1, false>($($arg),*),
            (EncodingKind::Paper, PheromoneModel::Positional) => $f::<$l, 0, true>($($arg),*),
            (EncodingKind::Paper, PheromoneModel::Edges) => $f::<$l, 0, false>($($arg),*),
        }
    };
}

/// Walks `L` ants of one problem side by side (keys `keys`, packed paths into
/// `paths`, `L·words` long, final joint values into `xs`, `L·n` long), the same
/// operations in each lane, so every lane is bit-identical to a one-lane walk;
/// interleaving the lanes' dependency chains lets the CPU overlap them.
#[inline]
pub fn walk_ants<const L: usize>(
    spec: &WalkSpec,
    table: &[f32],
    target: &Iso32,
    keys: [u32; L],
    paths: &mut [u32],
    xs: &mut [f32],
    out: &mut [AntScore],
) {
    by_model!(spec, lanes::<L>(spec, table, target, keys, paths, xs, out))
}

/// Walks one ant over `table` and decodes its point into `x[..n]` without any local
/// search or evaluation (what a lane pool takes as a start); writes its packed path.
#[inline]
pub fn walk_point(
    spec: &WalkSpec,
    table: &[f32],
    key: u32,
    path: &mut [u32],
    x: &mut [f32; MAX_VARS],
) {
    let mut xs = [[0.0f32; MAX_VARS]; 1];
    by_model!(spec, walk_digits::<1>(spec, table, [key], path, &mut xs));
    *x = xs[0];
}

/// The walk of `L` ants side by side: a digit per column from the pheromone, the
/// packed paths into `paths`, the decoded points (relative variables resolved) into
/// `x`; returns how many joints of each are inside their limits.
#[inline(always)]
fn walk_digits<const L: usize, const ENC: u8, const POS: bool>(
    spec: &WalkSpec,
    table: &[f32],
    keys: [u32; L],
    paths: &mut [u32],
    x: &mut [[f32; MAX_VARS]; L],
) -> [u32; L] {
    let (n, d, words) = (spec.n(), spec.d, spec.words());
    let mut prev = [0u32; L];
    let mut word = [0u32; L];
    let mut col = 0usize;
    for k in 0..n {
        let mut mag = [0u32; L];
        let mut sign = [0u32; L];
        let mut flip = [0u32; L];
        for i in 0..d {
            for l in 0..L {
                let base = if POS {
                    col * 10
                } else {
                    col * 100 + prev[l] as usize * 10
                };
                let row: &[f32; 10] = table[base..base + 10].try_into().expect("row of 10");
                let digit = draw_digit(row, column_bits(keys[l], col as u32));
                word[l] |= digit << (4 * (col % 8));
                match ENC {
                    0 if i == 0 => sign[l] = digit,
                    2 => mag[l] = mag[l] * 10 + gray_digit(digit, &mut flip[l]),
                    _ => mag[l] = mag[l] * 10 + digit,
                }
                prev[l] = digit;
            }
            if col % 8 == 7 {
                for l in 0..L {
                    paths[l * words + col / 8] = word[l];
                    word[l] = 0;
                }
            }
            col += 1;
        }
        for l in 0..L {
            x[l][k] = decode32(spec.encoding, &spec.vars[k], mag[l], sign[l]);
        }
    }
    if !col.is_multiple_of(8) {
        for l in 0..L {
            paths[l * words + col / 8] = word[l];
        }
    }
    let mut in_limits = [0u32; L];
    for l in 0..L {
        for k in (1..n).rev() {
            let v = &spec.vars[k];
            if v.rel != 0.0 {
                x[l][k] = v.rel * (x[l][k] - x[l][k - 1]);
            }
        }
        for k in 0..n {
            let v = &spec.vars[k];
            in_limits[l] += (x[l][k] >= v.lim_lo && x[l][k] <= v.lim_hi) as u32;
        }
    }
    in_limits
}

#[inline(always)]
fn lanes<const L: usize, const ENC: u8, const POS: bool>(
    spec: &WalkSpec,
    table: &[f32],
    target: &Iso32,
    keys: [u32; L],
    paths: &mut [u32],
    xs: &mut [f32],
    out: &mut [AntScore],
) {
    let n = spec.n();
    let mut x = [[0.0f32; MAX_VARS]; L];
    let in_limits = walk_digits::<L, ENC, POS>(spec, table, keys, paths, &mut x);
    if spec.local_steps > 0 {
        let scores = super::local::local_search::<L>(spec, target, &mut x);
        for l in 0..L {
            out[l] = scores[l];
            xs[l * n..(l + 1) * n].copy_from_slice(&x[l][..n]);
        }
        return;
    }
    let mut t = [spec.fixed32[0]; L];
    for k in 0..n {
        for l in 0..L {
            apply_motion32(&mut t[l], spec.kinds[k], x[l][k]);
            t[l] = t[l].mul(&spec.fixed32[k + 1]);
        }
    }
    for l in 0..L {
        // The pure colony needs F and the error only (the paper's eq. 4).
        let err = pose_err32(&t[l], target, spec.mask.as_ref());
        out[l] = AntScore {
            f: 1.0 / (1.0 + err) + in_limits[l] as f32,
            err,
            pos: -1.0,
            rot: -1.0,
        };
        xs[l * n..(l + 1) * n].copy_from_slice(&x[l][..n]);
    }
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
