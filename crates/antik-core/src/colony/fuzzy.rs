//! The fuzzy controller of the global pheromone amount Q (§2.2, Table 1, Figure 2).
//!
//! Inputs: NC, the iteration, on [0, Max_Iter], and F of the group's best ant on
//! (0, n+1]. Output: Q on [0, 1]. Three Gaussian terms each (Small, Middle, Big)
//! centred at the ends and the middle of each universe. Mamdani inference: min for
//! AND and implication, max aggregation, centroid defuzzification over a sampled
//! output universe. The paper gives neither widths nor resolution; ours are the
//! named fields of [`FuzzyParams`].

use crate::error::{Error, Result};

/// Term indices.
const S: usize = 0;
const M: usize = 1;
const B: usize = 2;

/// Table 1: rows NC (S, M, B), columns F (S, M, B) → output term of Q.
pub const RULES: [[usize; 3]; 3] = [[S, S, M], [S, S, M], [S, S, B]];

/// Widths and resolution of the controller.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FuzzyParams {
    /// σ of the NC terms as a fraction of Max_Iter (default 1/4).
    pub nc_sigma: f64,
    /// σ of the F terms as a fraction of n+1 (default 1/4).
    pub f_sigma: f64,
    /// σ of the Q terms on [0, 1] (default 1/4).
    pub q_sigma: f64,
    /// Samples of the output universe for the centroid (default 101).
    pub resolution: usize,
}

impl Default for FuzzyParams {
    fn default() -> Self {
        FuzzyParams {
            nc_sigma: 0.25,
            f_sigma: 0.25,
            q_sigma: 0.25,
            resolution: 101,
        }
    }
}

impl FuzzyParams {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("fuzzy.nc_sigma", self.nc_sigma),
            ("fuzzy.f_sigma", self.f_sigma),
            ("fuzzy.q_sigma", self.q_sigma),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::param(name, v, "must be a positive width"));
            }
        }
        if self.resolution < 3 {
            return Err(Error::param(
                "fuzzy.resolution",
                self.resolution,
                "needs at least 3 samples",
            ));
        }
        Ok(())
    }
}

fn gauss(x: f64, c: f64, sigma: f64) -> f64 {
    let z = (x - c) / sigma;
    (-0.5 * z * z).exp()
}

/// The controller for one problem size, with the output universe sampled once.
#[derive(Clone, Debug)]
pub struct FuzzyQ {
    params: FuzzyParams,
    max_iter: f64,
    f_max: f64,
    q: Vec<f64>,
    mu_q: [Vec<f64>; 3],
}

impl FuzzyQ {
    /// A controller for NC on [0, `max_iter`] and F on (0, `f_max`] (`f_max = n + 1`).
    pub fn new(params: FuzzyParams, max_iter: usize, f_max: f64) -> Result<Self> {
        params.validate()?;
        let r = params.resolution;
        let q: Vec<f64> = (0..r).map(|i| i as f64 / (r - 1) as f64).collect();
        let centres = [0.0, 0.5, 1.0];
        let mu_q = centres.map(|c| q.iter().map(|&x| gauss(x, c, params.q_sigma)).collect());
        Ok(FuzzyQ {
            params,
            max_iter: max_iter.max(1) as f64,
            f_max,
            q,
            mu_q,
        })
    }

    /// Memberships of a value in S, M, B over [0, top].
    fn memberships(x: f64, top: f64, sigma_frac: f64) -> [f64; 3] {
        let s = sigma_frac * top;
        [gauss(x, 0.0, s), gauss(x, 0.5 * top, s), gauss(x, top, s)]
    }

    /// The activation of each output term (S, M, B) after min-AND and max aggregation.
    pub fn activations(&self, nc: f64, f: f64) -> [f64; 3] {
        let mn = Self::memberships(
            nc.clamp(0.0, self.max_iter),
            self.max_iter,
            self.params.nc_sigma,
        );
        let mf = Self::memberships(f.clamp(0.0, self.f_max), self.f_max, self.params.f_sigma);
        let mut act = [0.0f64; 3];
        for (i, row) in RULES.iter().enumerate() {
            for (j, &out) in row.iter().enumerate() {
                act[out] = act[out].max(mn[i].min(mf[j]));
            }
        }
        act
    }

    /// Q for iteration `nc` and group-best objective `f`: the centroid of
    /// `max_k min(act_k, μ_k(q))`.
    pub fn q(&self, nc: f64, f: f64) -> f64 {
        let act = self.activations(nc, f);
        let (mut num, mut den) = (0.0, 0.0);
        for (i, &x) in self.q.iter().enumerate() {
            let mu = act[0]
                .min(self.mu_q[0][i])
                .max(act[1].min(self.mu_q[1][i]))
                .max(act[2].min(self.mu_q[2][i]));
            num += x * mu;
            den += mu;
        }
        if den > 0.0 { num / den } else { 0.0 }
    }

    /// Upper end of the F universe.
    pub fn f_max(&self) -> f64 {
        self.f_max
    }

    /// Upper end of the NC universe.
    pub fn max_iter(&self) -> f64 {
        self.max_iter
    }
}
