//! One ant's walk: the CPU twin of `shaders/walk.wgsl` (same names, same order of
//! operations). Draws a digit per column from the pheromone (eq. 6), decodes the
//! path (eq. 5), evaluates FK and the objective F (eq. 4) in f32.

use super::encoding::{EncodingKind, VarCodec32, decode32, gray_digit};
use super::params::PheromoneModel;
use super::rng::{column_bits, unit_f32};
use crate::math::Iso32;
use crate::problem::norm1_f32;
use crate::robot::JointKind;
use crate::robot::chain::apply_motion32;

/// Pheromone values per column block: a 10×10 matrix (row = previous digit).
pub const BLOCK: usize = 100;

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
        self.columns() * BLOCK
    }
    /// Number of problems.
    pub fn problems(&self) -> usize {
        self.targets.len()
    }
}

/// Index of the pheromone on the move into column `c` from digit `prev`, to digit `r`.
#[inline(always)]
pub fn edge_index(model: PheromoneModel, c: usize, prev: u32, r: u32) -> usize {
    let row = match model {
        PheromoneModel::Edges => prev as usize,
        PheromoneModel::Positional => 0,
    };
    c * BLOCK + row * 10 + r as usize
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

/// Walks one ant over `table` (this problem's pheromone), writes its packed path
/// and returns `(F, ‖A − T‖₁)`.
#[inline]
pub fn walk_ant(
    spec: &WalkSpec,
    table: &[f32],
    target: &Iso32,
    key: u32,
    path: &mut [u32],
) -> (f32, f32) {
    let n = spec.n();
    let d = spec.d;
    let mut prev = 0u32;
    let mut col = 0usize;
    let mut x = [0.0f32; MAX_VARS];
    let mut in_limits = 0u32;
    path.fill(0);
    for k in 0..n {
        let mut mag = 0u32;
        let mut sign = 0u32;
        let mut flip = 0u32;
        for i in 0..d {
            let base = edge_index(spec.pheromone, col, prev, 0);
            let digit = draw_digit(&table[base..base + 10], column_bits(key, col as u32));
            path[col / 8] |= digit << (4 * (col % 8));
            match spec.encoding {
                EncodingKind::Paper if i == 0 => sign = digit,
                EncodingKind::Gray => mag = mag * 10 + gray_digit(digit, &mut flip),
                _ => mag = mag * 10 + digit,
            }
            prev = digit;
            col += 1;
        }
        x[k] = decode32(spec.encoding, &spec.vars[k], mag, sign);
    }
    // Relative variables: θ_k = s·(φ_k − φ_{k−1}), from the last one back.
    for k in (1..n).rev() {
        let v = &spec.vars[k];
        if v.rel != 0.0 {
            x[k] = v.rel * (x[k] - x[k - 1]);
        }
    }
    for k in 0..n {
        let v = &spec.vars[k];
        in_limits += (x[k] >= v.lim_lo && x[k] <= v.lim_hi) as u32;
    }
    let err = fk_err32(spec, &x[..n], target);
    (1.0 / (1.0 + err) + in_limits as f32, err)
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
    norm1_f32(&t, target)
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
