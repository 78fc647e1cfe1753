//! One ant's walk: the CPU twin of `shaders/walk.wgsl` (same names, same order of
//! operations). Draws a digit per column from the pheromone (eq. 6), decodes the
//! path (eq. 5), optionally improves the point by a few damped Gauss–Newton
//! (Levenberg–Marquardt) steps in f32 (the memetic colony's local search, see
//! [`super::local`]), and evaluates FK and the objective F (eq. 4) in f32.

use super::encoding::{EncodingKind, decode32, gray_digit};
use super::objective::pose_err32;
use super::rng::{column_bits, unit_f32};
use super::spec::{AntScore, PheromoneModel, WalkSpec};
use crate::math::Iso32;
use crate::robot::MAX_VARS;
use crate::robot::chain::apply_motion32;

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
        let score = AntScore {
            f: 1.0 / (1.0 + err) + in_limits[l] as f32,
            err,
            pos: -1.0,
            rot: -1.0,
        };
        out[l] = super::world::with_world(spec, &x[l][..n], in_limits[l], score);
        xs[l * n..(l + 1) * n].copy_from_slice(&x[l][..n]);
    }
}
