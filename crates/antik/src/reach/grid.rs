//! The grid of a map's voxels and the orientations tried at each.

use crate::error::{Error, Result};

/// The most voxels a map may have (2²⁴, a 256³ grid).
pub const MAX_VOXELS: usize = 1 << 24;

/// The first `n` points of the super-Fibonacci spiral on the unit quaternions
/// (Alexa, "Super-Fibonacci Spirals", CVPR 2022): for `i` in `0..n`, with
/// `s = i + ½`, `r = √(s/n)`, `R = √(1 − s/n)`, `α = 2πs/√2`, `β = 2πs/ψ`
/// (ψ = 1.533751168755204…, the real root of ψ⁴ = ψ + 4), the quaternion
/// `(w, x, y, z) = (R·cos β, r·sin α, r·cos α, R·sin β)`, negated when `w < 0` (q
/// and −q are one rotation). Deterministic and spread evenly over SO(3).
pub fn orientations(n: usize) -> Vec<[f64; 4]> {
    const PHI: f64 = std::f64::consts::SQRT_2;
    const PSI: f64 = 1.533_751_168_755_204_3;
    let tau = std::f64::consts::TAU;
    (0..n)
        .map(|i| {
            let s = i as f64 + 0.5;
            let t = s / n as f64;
            let (r, big) = (t.sqrt(), (1.0 - t).sqrt());
            let (alpha, beta) = (tau * s / PHI, tau * s / PSI);
            let q = [
                big * beta.cos(),
                r * alpha.sin(),
                r * alpha.cos(),
                big * beta.sin(),
            ];
            if q[0] < 0.0 { q.map(|v| -v) } else { q }
        })
        .collect()
}

/// A regular grid of voxels: `dims` cells of side `resolution` from `min`. Voxel
/// `v = (ix·ny + iy)·nz + iz` has its centre at `min + (i + ½)·resolution`, so
/// `centers.reshape(nx, ny, nz, 3)` in numpy gives the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// The corner of the grid (metres, base frame).
    pub min: [f64; 3],
    /// The side of a voxel.
    pub resolution: f64,
    /// Voxels along x, y, z.
    pub dims: [usize; 3],
}

impl Grid {
    /// The grid covering `bounds` (`xmin, xmax, ymin, ymax, zmin, zmax`) with voxels
    /// of side `resolution`: each axis gets ⌈(max − min)/resolution⌉ voxels (at least
    /// one), centred on the bounds.
    pub fn new(bounds: [f64; 6], resolution: f64) -> Result<Grid> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(Error::param(
                "resolution",
                resolution,
                "must be a positive number of metres",
            ));
        }
        let mut min = [0.0; 3];
        let mut dims = [0usize; 3];
        for a in 0..3 {
            let (lo, hi) = (bounds[2 * a], bounds[2 * a + 1]);
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(Error::param(
                    "bounds",
                    format!("{lo},{hi}"),
                    format!("axis {}: need finite min ≤ max", ["x", "y", "z"][a]),
                ));
            }
            let cells = ((hi - lo) / resolution - 1e-9).ceil().max(1.0);
            if cells > MAX_VOXELS as f64 {
                return Err(Error::param(
                    "resolution",
                    resolution,
                    "too fine for the bounds",
                ));
            }
            dims[a] = cells as usize;
            min[a] = 0.5 * (lo + hi) - 0.5 * cells * resolution;
        }
        let total = dims.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d));
        if total.is_none_or(|t| t > MAX_VOXELS) {
            return Err(Error::param(
                "resolution",
                resolution,
                format!(
                    "{}×{}×{} voxels: more than {MAX_VOXELS}; coarser, or smaller bounds",
                    dims[0], dims[1], dims[2]
                ),
            ));
        }
        Ok(Grid {
            min,
            resolution,
            dims,
        })
    }

    /// The grid's extent, `xmin, xmax, ymin, ymax, zmin, zmax` (the voxels' outer
    /// faces: it holds the bounds it was made for).
    pub fn extent(&self) -> [f64; 6] {
        let hi = |a: usize| self.min[a] + self.dims[a] as f64 * self.resolution;
        [self.min[0], hi(0), self.min[1], hi(1), self.min[2], hi(2)]
    }

    /// Number of voxels.
    pub fn len(&self) -> usize {
        self.dims.iter().product()
    }

    /// Whether the grid has no voxels (never: every axis has one at least).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The grid indices of voxel `v`.
    pub fn cell(&self, v: usize) -> [usize; 3] {
        let [_, ny, nz] = self.dims;
        [v / (ny * nz), (v / nz) % ny, v % nz]
    }

    /// The voxel at grid indices `c`.
    pub fn voxel(&self, c: [usize; 3]) -> usize {
        (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]
    }

    /// The centre of voxel `v`.
    pub fn center(&self, v: usize) -> [f64; 3] {
        let c = self.cell(v);
        std::array::from_fn(|a| self.min[a] + (c[a] as f64 + 0.5) * self.resolution)
    }

    /// Every voxel in Morton (Z-curve) order of its grid indices: voxels close in
    /// this order are close in space.
    pub fn morton_order(&self) -> Vec<usize> {
        let mut order: Vec<(u64, usize)> = (0..self.len())
            .map(|v| {
                let c = self.cell(v);
                (morton(c), v)
            })
            .collect();
        order.sort_unstable();
        order.into_iter().map(|(_, v)| v).collect()
    }

    /// The up to 26 voxels that share a face, an edge or a corner with `v`, faces
    /// first.
    pub fn neighbours(&self, v: usize) -> Vec<usize> {
        let c = self.cell(v);
        let mut out: Vec<(i32, usize)> = Vec::with_capacity(26);
        for dx in -1i64..=1 {
            for dy in -1i64..=1 {
                for dz in -1i64..=1 {
                    let d = [dx, dy, dz];
                    if d == [0, 0, 0] {
                        continue;
                    }
                    let n: Option<Vec<usize>> = (0..3)
                        .map(|a| {
                            let i = c[a] as i64 + d[a];
                            (0..self.dims[a] as i64).contains(&i).then_some(i as usize)
                        })
                        .collect();
                    if let Some(n) = n {
                        let order = (dx.abs() + dy.abs() + dz.abs()) as i32;
                        out.push((order, self.voxel([n[0], n[1], n[2]])));
                    }
                }
            }
        }
        out.sort_unstable();
        out.into_iter().map(|(_, v)| v).collect()
    }
}

/// The Morton code of grid indices (21 bits an axis).
fn morton(c: [usize; 3]) -> u64 {
    let spread = |x: usize| {
        let mut x = (x as u64) & 0x1f_ffff;
        x = (x | x << 32) & 0x1f_0000_0000_ffff;
        x = (x | x << 16) & 0x1f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        (x | x << 2) & 0x1249_2492_4924_9249
    };
    spread(c[0]) << 2 | spread(c[1]) << 1 | spread(c[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientations_are_unit_and_spread_over_so3() {
        let q = orientations(50);
        assert_eq!(q.len(), 50);
        let angle = |a: &[f64; 4], b: &[f64; 4]| {
            let d = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3])
                .abs()
                .min(1.0);
            2.0 * d.acos()
        };
        for a in &q {
            assert!((a.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-12);
            assert!(a[0] >= 0.0);
        }
        let mut closest = f64::INFINITY;
        for i in 0..q.len() {
            for j in 0..i {
                closest = closest.min(angle(&q[i], &q[j]));
            }
        }
        assert!(closest > 0.3, "two orientations {closest} rad apart");
        // Every rotation lies near one of them: random unit quaternions.
        let mut s = 7u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut worst = 0.0f64;
        for _ in 0..3000 {
            let r = loop {
                let v = [next(), next(), next(), next()];
                let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                if n > 0.1 && n < 1.0 {
                    break v.map(|x| x / n);
                }
            };
            let near = q.iter().map(|a| angle(a, &r)).fold(f64::INFINITY, f64::min);
            worst = worst.max(near);
        }
        assert!(worst < 1.1, "a rotation {worst} rad from every orientation");
    }

    #[test]
    fn grid_indices_centres_and_neighbours() {
        let g = Grid::new([0.0, 1.0, -0.5, 0.5, 0.0, 0.25], 0.25).unwrap();
        assert_eq!(g.dims, [4, 4, 1]);
        assert_eq!(g.len(), 16);
        for v in 0..g.len() {
            assert_eq!(g.voxel(g.cell(v)), v);
        }
        assert_eq!(g.center(0), [0.125, -0.375, 0.125]);
        assert_eq!(g.center(g.voxel([3, 3, 0])), [0.875, 0.375, 0.125]);
        // A corner voxel of a flat grid has 3 neighbours, an inner one 8.
        assert_eq!(g.neighbours(0).len(), 3);
        assert_eq!(g.neighbours(g.voxel([1, 1, 0])).len(), 8);
        let mut order = g.morton_order();
        assert_eq!(
            order[..4],
            [0, 1, 4, 5].map(|c| g.voxel([c / 4, c % 4, 0]))[..]
        );
        order.sort_unstable();
        assert_eq!(order, (0..16).collect::<Vec<_>>());
        assert!(Grid::new([0.0, 1.0, 0.0, 1.0, 0.0, 1.0], 0.0).is_err());
        assert!(Grid::new([1.0, 0.0, 0.0, 1.0, 0.0, 1.0], 0.1).is_err());
        assert!(Grid::new([0.0, 1.0, 0.0, 1.0, 0.0, 1.0], 1e-4).is_err());
    }
}
