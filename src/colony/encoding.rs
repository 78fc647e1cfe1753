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
}

impl EncodingKind {
    /// The shaders' code (keep in sync with `shaders/walk.wgsl`).
    pub fn code(self) -> u32 {
        match self {
            EncodingKind::Paper => 0,
            EncodingKind::Range => 1,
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
    /// Joint limits of each variable (used by `Range`).
    pub limits: Vec<[f64; 2]>,
}

/// What the kernels need to decode one variable in f32 and test its limits.
///
/// Keep in sync with `Var` in `shaders/walk.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct VarCodec32 {
    /// Joint kind code (0 revolute, 1 prismatic).
    pub kind: u32,
    /// Padding.
    pub _pad: [u32; 3],
    /// Paper: 0; range: lower limit.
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
            return Err(Error::param("d", d, format!("digits per variable must be in 2..={MAX_DIGITS}")));
        }
        Ok(Codec { kind, d, limits })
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
            EncodingKind::Range => self.d,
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
            EncodingKind::Range => (self.limits[k][1] - self.limits[k][0]) / self.n_max() as f64,
        }
    }

    /// The magnitude integer and sign digit of variable `k` in a path.
    fn integer(&self, k: usize, digits: &[u8]) -> (u64, u8) {
        let cols = &digits[k * self.d..(k + 1) * self.d];
        let (sign, mag) = match self.kind {
            EncodingKind::Paper => (cols[0], &cols[1..]),
            EncodingKind::Range => (0, cols),
        };
        (mag.iter().fold(0u64, |acc, &g| acc * 10 + g as u64), sign)
    }

    /// Decodes variable `k` of a path in f64.
    pub fn decode_var(&self, k: usize, digits: &[u8]) -> f64 {
        let (n, sign) = self.integer(k, digits);
        match self.kind {
            EncodingKind::Paper => {
                let v = n as f64 * self.step(k);
                if sign % 2 == 1 { -v } else { v }
            }
            EncodingKind::Range => {
                let [lo, hi] = self.limits[k];
                if n == self.n_max() { hi } else { lo + (hi - lo) * (n as f64 / self.n_max() as f64) }
            }
        }
    }

    /// Decodes a whole path in f64.
    pub fn decode(&self, digits: &[u8]) -> Vec<f64> {
        (0..self.n()).map(|k| self.decode_var(k, digits)).collect()
    }

    /// The grid point nearest to `x` for variable `k` (clamped to what the grid spans),
    /// as its `d` digits.
    pub fn encode_var(&self, k: usize, x: f64) -> Vec<u8> {
        let max = self.n_max() as f64;
        let (n, sign) = match self.kind {
            EncodingKind::Paper => ((x.abs() / self.step(k)).round().min(max) as u64, if x < 0.0 { 1u8 } else { 0 }),
            EncodingKind::Range => {
                let [lo, hi] = self.limits[k];
                let t = if hi > lo { (x - lo) / (hi - lo) } else { 0.0 };
                ((t.clamp(0.0, 1.0) * max).round() as u64, 0)
            }
        };
        let m = self.magnitude_digits();
        let mut out = Vec::with_capacity(self.d);
        if self.kind == EncodingKind::Paper {
            out.push(sign);
        }
        for i in (0..m).rev() {
            out.push(((n / 10u64.pow(i as u32)) % 10) as u8);
        }
        out
    }

    /// Encodes a whole vector.
    pub fn encode(&self, x: &[f64]) -> Vec<u8> {
        x.iter().enumerate().flat_map(|(k, &v)| self.encode_var(k, v)).collect()
    }

    /// The f32 decode parameters of every variable, for the kernels.
    pub fn vars32(&self, kinds: &[u32]) -> Vec<VarCodec32> {
        (0..self.n())
            .map(|k| {
                let [lo, hi] = self.limits[k];
                let (base, step) = match self.kind {
                    EncodingKind::Paper => (0.0, self.step(k) as f32),
                    EncodingKind::Range => (lo as f32, self.step(k) as f32),
                };
                VarCodec32 { kind: kinds[k], _pad: [0; 3], base, step, lim_lo: lo as f32, lim_hi: hi as f32 }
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
        EncodingKind::Range => (v.base + n as f32 * v.step).clamp(v.lim_lo, v.lim_hi),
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
        assert!((x[0] - 7.393).abs() < 1e-12 && (x[1] + 5.933).abs() < 1e-12, "{x:?}");
    }

    #[test]
    fn range_endpoints_are_exact() {
        let c = Codec::new(EncodingKind::Range, 6, vec![[-1.5, 0.25]]).unwrap();
        assert_eq!(c.decode(&[0; 6])[0], -1.5);
        assert_eq!(c.decode(&[9; 6])[0], 0.25);
    }
}
