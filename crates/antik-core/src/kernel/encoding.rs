//! Encodings of the free variables as digit paths (the paper's eq. 5 and Figure 1).
//!
//! Each variable spans `d` columns of digits 0–9. The ant's path through all
//! `d·n` columns is decoded to the variable vector.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// How digits map to values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EncodingKind {
    /// The paper's: one sign digit (`(−1)^digit`) then `d−1` digits `D0.D1D2…`;
    /// the grid spans ±(10 − 10^−(d−2)) whatever the joint's range.
    Paper,
    /// All `d` digits form an integer N in [0, 10^d − 1] mapped linearly onto the
    /// joint's limits: `x = lo + (hi − lo)·N/(10^d − 1)`.
    Range,
    /// As `Range`, but the d digits are a reflected decimal Gray code of N: neighbouring
    /// grid points differ in exactly one digit, by ±1, so one deviation can make any
    /// one-step move at any scale (no carries).
    Gray,
}

crate::named!(EncodingKind, "encoding", {
    Paper => "paper": "The paper's sign digit and decimals",
    Range => "range": "Digits mapped onto the joint limits",
    Gray => "gray": "As range, as a reflected decimal Gray code",
});

/// Decodes a reflected decimal Gray digit `g` given the running flip state, returning
/// the plain digit; `flip` is updated for the next (less significant) digit.
#[inline(always)]
pub fn gray_digit(g: u32, flip: &mut u32) -> u32 {
    let b = if *flip == 1 { 9 - g } else { g };
    *flip ^= g & 1;
    b
}

impl EncodingKind {
    /// The shaders' code (keep in sync with `shaders/walk.wgsl`).
    pub fn code(self) -> u32 {
        match self {
            EncodingKind::Paper => 0,
            EncodingKind::Range => 1,
            EncodingKind::Gray => 2,
        }
    }
}

/// Largest `d`: the digit integer must stay exact in f32 (10^7 < 2^24).
pub const MAX_DIGITS: usize = 7;

/// The encoding of one problem's free variables.
#[derive(Clone, Debug, PartialEq)]
pub struct Codec {
    /// Which encoding.
    pub kind: EncodingKind,
    /// Columns per variable.
    pub d: usize,
    /// Joint limits of each variable.
    pub limits: Vec<[f64; 2]>,
    /// Range of each encoded value (`Range`, `Gray`): the joint limits, or for a
    /// relative variable the range of the accumulated angle.
    pub ranges: Vec<[f64; 2]>,
    /// Per variable: 0, or ±1 when the variable is encoded relative to the previous
    /// one (`θ_k = s·(φ_k − φ_{k−1})`, for consecutive parallel revolute axes).
    pub relative: Vec<f64>,
}

/// What the kernels need to decode one variable in f32 and test its limits.
///
/// Keep in sync with `Var` in `shaders/walk.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct VarCodec32 {
    /// Joint kind code (0 revolute, 1 prismatic).
    pub kind: u32,
    /// 0, or the sign s of a relative variable.
    pub rel: f32,
    /// Range: upper end of the encoded range.
    pub hi: f32,
    /// Largest move of the joint in one local-search step.
    pub max_step: f32,
    /// Paper: 0; range: lower end of the encoded range.
    pub base: f32,
    /// Paper: 10^−(d−2); range: (hi − lo)/(10^d − 1).
    pub step: f32,
    /// Lower joint limit in f32.
    pub lim_lo: f32,
    /// Upper joint limit in f32.
    pub lim_hi: f32,
}

impl Codec {
    /// An encoding for variables with these limits.
    pub fn new(kind: EncodingKind, d: usize, limits: Vec<[f64; 2]>) -> Result<Self> {
        if !(2..=MAX_DIGITS).contains(&d) {
            return Err(Error::param(
                "d",
                d,
                format!("digits per variable must be in 2..={MAX_DIGITS}"),
            ));
        }
        let n = limits.len();
        Ok(Codec {
            kind,
            d,
            ranges: limits.clone(),
            limits,
            relative: vec![0.0; n],
        })
    }

    /// Encodes variable k relative to variable k−1 with sign `s[k]` (±1, or 0 for
    /// absolute) and widens the encoded ranges to match. Only for `Range` and `Gray`.
    pub fn with_relative(mut self, s: &[f64]) -> Self {
        if self.kind == EncodingKind::Paper {
            return self;
        }
        for k in 0..self.n() {
            let sk = if k == 0 { 0.0 } else { s[k] };
            self.relative[k] = sk;
            if sk != 0.0 {
                let [plo, phi] = self.ranges[k - 1];
                let [lo, hi] = self.limits[k];
                let (a, b) = (sk * lo, sk * hi);
                self.ranges[k] = [plo + a.min(b), phi + a.max(b)];
            }
        }
        self
    }

    /// Turns encoded values φ into joint values θ (identity for absolute variables).
    pub fn to_joint(&self, phi: &[f64]) -> Vec<f64> {
        (0..phi.len())
            .map(|k| {
                if self.relative[k] != 0.0 {
                    self.relative[k] * (phi[k] - phi[k - 1])
                } else {
                    phi[k]
                }
            })
            .collect()
    }

    /// Turns joint values θ into encoded values φ.
    pub fn to_encoded(&self, x: &[f64]) -> Vec<f64> {
        let mut phi = x.to_vec();
        for k in 1..x.len() {
            if self.relative[k] != 0.0 {
                phi[k] = phi[k - 1] + self.relative[k] * x[k];
            }
        }
        phi
    }

    /// Number of variables.
    pub fn n(&self) -> usize {
        self.limits.len()
    }

    /// Columns of a whole path, `d·n`.
    pub fn columns(&self) -> usize {
        self.d * self.n()
    }

    /// Magnitude digits of one variable: `d−1` for the paper's encoding, `d` for range.
    fn magnitude_digits(&self) -> usize {
        match self.kind {
            EncodingKind::Paper => self.d - 1,
            EncodingKind::Range | EncodingKind::Gray => self.d,
        }
    }

    /// The largest magnitude integer.
    fn n_max(&self) -> u64 {
        10u64.pow(self.magnitude_digits() as u32) - 1
    }

    /// The grid step of variable `k`.
    pub fn step(&self, k: usize) -> f64 {
        match self.kind {
            EncodingKind::Paper => 10f64.powi(-(self.d as i32 - 2)),
            EncodingKind::Range | EncodingKind::Gray => {
                (self.ranges[k][1] - self.ranges[k][0]) / self.n_max() as f64
            }
        }
    }

    /// The magnitude integer and sign digit of variable `k` in a path.
    fn integer(&self, k: usize, digits: &[u8]) -> (u64, u8) {
        let cols = &digits[k * self.d..(k + 1) * self.d];
        match self.kind {
            EncodingKind::Paper => (
                cols[1..].iter().fold(0u64, |acc, &g| acc * 10 + g as u64),
                cols[0],
            ),
            EncodingKind::Range => (cols.iter().fold(0u64, |acc, &g| acc * 10 + g as u64), 0),
            EncodingKind::Gray => {
                let mut flip = 0;
                (
                    cols.iter().fold(0u64, |acc, &g| {
                        acc * 10 + gray_digit(g as u32, &mut flip) as u64
                    }),
                    0,
                )
            }
        }
    }

    /// Decodes the encoded value φ_k of a path in f64.
    pub fn decode_var(&self, k: usize, digits: &[u8]) -> f64 {
        let (n, sign) = self.integer(k, digits);
        match self.kind {
            EncodingKind::Paper => {
                let v = n as f64 * self.step(k);
                if sign % 2 == 1 { -v } else { v }
            }
            EncodingKind::Range | EncodingKind::Gray => {
                let [lo, hi] = self.ranges[k];
                if n == self.n_max() {
                    hi
                } else {
                    lo + (hi - lo) * (n as f64 / self.n_max() as f64)
                }
            }
        }
    }

    /// Decodes a whole path to joint values in f64.
    pub fn decode(&self, digits: &[u8]) -> Vec<f64> {
        let phi: Vec<f64> = (0..self.n()).map(|k| self.decode_var(k, digits)).collect();
        self.to_joint(&phi)
    }

    /// The grid point nearest to the encoded value `x` of variable `k` (clamped to what
    /// the grid spans), as its `d` digits.
    pub fn encode_var(&self, k: usize, x: f64) -> Vec<u8> {
        let max = self.n_max() as f64;
        let (n, sign) = match self.kind {
            EncodingKind::Paper => (
                (x.abs() / self.step(k)).round().min(max) as u64,
                if x < 0.0 { 1u8 } else { 0 },
            ),
            EncodingKind::Range | EncodingKind::Gray => {
                let [lo, hi] = self.ranges[k];
                let t = if hi > lo { (x - lo) / (hi - lo) } else { 0.0 };
                ((t.clamp(0.0, 1.0) * max).round() as u64, 0)
            }
        };
        let m = self.magnitude_digits();
        let mut out = Vec::with_capacity(self.d);
        if self.kind == EncodingKind::Paper {
            out.push(sign);
        }
        let mut flip = 0u32;
        for i in (0..m).rev() {
            let b = ((n / 10u64.pow(i as u32)) % 10) as u32;
            // Plain digit b → Gray digit g with b = flip ? 9 − g : g.
            let g = if self.kind == EncodingKind::Gray && flip == 1 {
                9 - b
            } else {
                b
            };
            if self.kind == EncodingKind::Gray {
                flip ^= g & 1;
            }
            out.push(g as u8);
        }
        out
    }

    /// Encodes joint values `x` (f32, as the kernels return them) into a packed path
    /// (8 digits a word) without allocating: the same digits as [`Codec::encode`].
    pub fn encode_packed32(&self, x: &[f32], out: &mut [u32]) {
        out.fill(0);
        let max = self.n_max() as f64;
        let m = self.magnitude_digits();
        let mut prev_phi = 0.0f64;
        let mut col = 0usize;
        for (k, &xk) in x.iter().enumerate() {
            let xk = xk as f64;
            let phi = if self.relative[k] != 0.0 {
                prev_phi + self.relative[k] * xk
            } else {
                xk
            };
            prev_phi = phi;
            let (n, sign) = match self.kind {
                EncodingKind::Paper => (
                    (phi.abs() / self.step(k)).round().min(max) as u64,
                    (phi < 0.0) as u32,
                ),
                EncodingKind::Range | EncodingKind::Gray => {
                    let [lo, hi] = self.ranges[k];
                    let t = if hi > lo { (phi - lo) / (hi - lo) } else { 0.0 };
                    ((t.clamp(0.0, 1.0) * max).round() as u64, 0)
                }
            };
            let mut put = |digit: u32| {
                out[col / 8] |= digit << (4 * (col % 8));
                col += 1;
            };
            if self.kind == EncodingKind::Paper {
                put(sign);
            }
            // The magnitude's decimal digits, most significant first (m ≤ 19).
            let mut digits = [0u32; 20];
            let mut rest = n;
            for j in (0..m).rev() {
                digits[j] = (rest % 10) as u32;
                rest /= 10;
            }
            let mut flip = 0u32;
            for &b in &digits[..m] {
                let g = if self.kind == EncodingKind::Gray && flip == 1 {
                    9 - b
                } else {
                    b
                };
                if self.kind == EncodingKind::Gray {
                    flip ^= g & 1;
                }
                put(g);
            }
        }
    }

    /// Encodes a vector of joint values.
    pub fn encode(&self, x: &[f64]) -> Vec<u8> {
        self.to_encoded(x)
            .iter()
            .enumerate()
            .flat_map(|(k, &v)| self.encode_var(k, v))
            .collect()
    }

    /// The f32 decode parameters of every variable, for the kernels.
    pub fn vars32(&self, kinds: &[u32]) -> Vec<VarCodec32> {
        (0..self.n())
            .map(|k| {
                let [lo, hi] = self.limits[k];
                let [rlo, rhi] = self.ranges[k];
                let (base, step) = match self.kind {
                    EncodingKind::Paper => (0.0, self.step(k) as f32),
                    EncodingKind::Range | EncodingKind::Gray => (rlo as f32, self.step(k) as f32),
                };
                VarCodec32 {
                    kind: kinds[k],
                    rel: self.relative[k] as f32,
                    hi: rhi as f32,
                    max_step: if kinds[k] == 0 {
                        0.7
                    } else {
                        (0.2 * (hi - lo)).max(1e-9) as f32
                    },
                    base,
                    step,
                    lim_lo: lo as f32,
                    lim_hi: hi as f32,
                }
            })
            .collect()
    }
}

/// Decodes one variable in f32 from its magnitude integer and sign digit, in the exact
/// operations of the shader's `decode`.
#[inline(always)]
pub fn decode32(kind: EncodingKind, v: &VarCodec32, n: u32, sign: u32) -> f32 {
    match kind {
        EncodingKind::Paper => {
            let x = n as f32 * v.step;
            if sign & 1 == 1 { -x } else { x }
        }
        EncodingKind::Range | EncodingKind::Gray => {
            (v.base + n as f32 * v.step).clamp(v.base, v.hi)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_worked_example() {
        // Figure 1: d = 5, digits 4 7 3 9 3 decode to 7.393; 1 5 9 3 3 to −5.933.
        let c = Codec::new(EncodingKind::Paper, 5, vec![[-10.0, 10.0]; 2]).unwrap();
        let x = c.decode(&[4, 7, 3, 9, 3, 1, 5, 9, 3, 3]);
        assert!(
            (x[0] - 7.393).abs() < 1e-12 && (x[1] + 5.933).abs() < 1e-12,
            "{x:?}"
        );
    }

    #[test]
    fn gray_neighbours_differ_in_one_digit_by_one() {
        let c = Codec::new(EncodingKind::Gray, 3, vec![[0.0, 999.0]]).unwrap();
        let mut prev = c.encode_var(0, 0.0);
        assert_eq!(c.decode(&prev)[0], 0.0);
        for v in 1..1000 {
            let g = c.encode_var(0, v as f64);
            assert!((c.decode(&g)[0] - v as f64).abs() < 1e-9, "{v}: {g:?}");
            let diff: Vec<i32> = g
                .iter()
                .zip(&prev)
                .map(|(a, b)| *a as i32 - *b as i32)
                .filter(|x| *x != 0)
                .collect();
            assert!(
                diff.len() == 1 && diff[0].abs() == 1,
                "{v}: {prev:?} -> {g:?}"
            );
            prev = g;
        }
    }

    #[test]
    fn range_endpoints_are_exact() {
        let c = Codec::new(EncodingKind::Range, 6, vec![[-1.5, 0.25]]).unwrap();
        assert_eq!(c.decode(&[0; 6])[0], -1.5);
        assert_eq!(c.decode(&[9; 6])[0], 0.25);
    }
}
