//! Pheromone bookkeeping on the host: the local update (eq. 7) and the global update
//! (eq. 8) on one problem's table. Shared by every backend.

use super::params::PheromoneModel;
use crate::kernel::spec::{edge_index, path_digit};

/// Constants of the updates in f32.
#[derive(Clone, Debug)]
pub struct UpdateRule {
    /// Placement of pheromone.
    pub model: PheromoneModel,
    /// Columns of a path.
    pub columns: usize,
    /// `1 − ρ`.
    pub local_keep: f32,
    /// `ρ · Tau`.
    pub local_add: f32,
    /// `1 − α`.
    pub global_keep: f32,
    /// Evaporate the whole row of each reinforced edge, not just the edge.
    pub evaporate_rows: bool,
    /// `τmax` and `τmin` of every column, if bounded.
    pub bounds: Option<(Vec<f32>, f32)>,
}

impl UpdateRule {
    #[inline(always)]
    fn clamp(&self, c: usize, v: f32) -> f32 {
        match &self.bounds {
            Some((lo, hi)) => v.clamp(lo[c], *hi),
            None => v,
        }
    }

    /// Eq. (7) on every edge of one packed path: `τ ← (1−ρ)·τ + ρ·Tau`.
    #[inline]
    pub fn local_update(&self, table: &mut [f32], path: &[u32]) {
        let mut prev = 0u32;
        for c in 0..self.columns {
            let r = path_digit(path, c);
            let i = edge_index(self.model, c, prev, r);
            table[i] = self.clamp(c, self.local_keep * table[i] + self.local_add);
            prev = r;
        }
    }

    /// Adds `q` to every edge of a path (no evaporation), within the bounds.
    #[inline]
    pub fn deposit(&self, table: &mut [f32], path: &[u32], q: f32) {
        let mut prev = 0u32;
        for c in 0..self.columns {
            let r = path_digit(path, c);
            let i = edge_index(self.model, c, prev, r);
            table[i] = self.clamp(c, table[i] + q);
            prev = r;
        }
    }

    /// Multiplies every edge of a path by `factor` (within the bounds): the colony
    /// steering away from a region (used to repel solutions already found).
    #[inline]
    pub fn scale(&self, table: &mut [f32], path: &[u32], factor: f32) {
        let mut prev = 0u32;
        for c in 0..self.columns {
            let r = path_digit(path, c);
            let i = edge_index(self.model, c, prev, r);
            table[i] = self.clamp(c, table[i] * factor);
            prev = r;
        }
    }

    /// Multiplies every value of each row the path uses, except the path's own edge,
    /// by `factor` (within the bounds): the colony drawn towards a point (a seed).
    #[inline]
    pub fn focus(&self, table: &mut [f32], path: &[u32], factor: f32) {
        let mut prev = 0u32;
        for c in 0..self.columns {
            let r = path_digit(path, c);
            let i = edge_index(self.model, c, prev, r);
            let row = edge_index(self.model, c, prev, 0);
            for j in row..row + 10 {
                if j != i {
                    table[j] = self.clamp(c, table[j] * factor);
                }
            }
            prev = r;
        }
    }

    /// Eq. (8) on every edge of one packed path: `τ ← (1−α)·τ + Q`. With
    /// `evaporate_rows`, the other values of each row used are multiplied by `1−α` too.
    #[inline]
    pub fn global_update(&self, table: &mut [f32], path: &[u32], q: f32) {
        let mut prev = 0u32;
        for c in 0..self.columns {
            let r = path_digit(path, c);
            let i = edge_index(self.model, c, prev, r);
            if self.evaporate_rows {
                let row = edge_index(self.model, c, prev, 0);
                for j in row..row + 10 {
                    if j != i {
                        table[j] = self.clamp(c, self.global_keep * table[j]);
                    }
                }
            }
            table[i] = self.clamp(c, self.global_keep * table[i] + q);
            prev = r;
        }
    }
}

/// The pheromone updates of `params` over `columns` columns: eq. (7)'s local and
/// eq. (8)'s global rates, row evaporation, and the bounds, τmin of digit i (0 =
/// most significant) of each variable being `lo · taper^((d−1−i)/(d−1))`.
pub(super) fn update_rule(params: &super::params::ColonyParams, columns: usize) -> UpdateRule {
    UpdateRule {
        model: params.pheromone,
        columns,
        local_keep: (1.0 - params.rho) as f32,
        local_add: (params.rho * params.tau) as f32,
        global_keep: (1.0 - params.alpha) as f32,
        evaporate_rows: params.evaporate_rows,
        bounds: params.bounds.map(|[lo, hi]| {
            let d = params.d;
            let lower = (0..columns)
                .map(|c| (lo * params.taper.powf((d - 1 - c % d) as f64 / (d - 1) as f64)) as f32)
                .collect();
            (lower, hi as f32)
        }),
    }
}
