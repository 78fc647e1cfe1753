//! The least eigenvalue of a small symmetric positive semi-definite matrix (at most
//! 6 × 6, the Gram matrix of a Jacobian): Cholesky, inverse iteration from the
//! best basis vector, Rayleigh quotient iteration, and Sylvester's inertia as the
//! proof that the value found is the least (cyclic Jacobi sweeps where it is not).

/// A symmetric matrix of at most 6 × 6, its leading `m` × `m` block used.
pub(crate) type Mat6 = [[f64; 6]; 6];

/// The least eigenvalue of `a` (m × m, symmetric, positive semi-definite); 0 where
/// its Cholesky factorisation fails (singular to rounding).
pub(crate) fn least_eigenvalue(a: &Mat6, m: usize) -> f64 {
    let trace: f64 = (0..m).map(|i| a[i][i]).sum();
    let Some(l) = cholesky(a, m, 1e-24 * trace) else {
        return 0.0;
    };
    let mut v = [0.0f64; 6];
    v[start(&l, m)] = 1.0;
    // Eight inverse iterations point v at the least eigenvalue's vector; then
    // Rayleigh quotient iterations converge to it cubically.
    for _ in 0..8 {
        let w = cholesky_solve(&l, m, &v);
        normalise(&w, m, &mut v);
    }
    let mut mu = quotient(a, m, &v);
    for _ in 0..3 {
        let Some(w) = shifted_solve(a, m, mu, &v) else {
            break;
        };
        normalise(&w, m, &mut v);
        mu = quotient(a, m, &v);
    }
    if none_below(a, m, mu - 1e-9 * mu.abs() - 1e-300) {
        mu
    } else {
        jacobi_least(*a, m)
    }
}

/// L with L·Lᵀ = a; `None` where a pivot falls to `floor` or below.
fn cholesky(a: &Mat6, m: usize, floor: f64) -> Option<Mat6> {
    let mut l = [[0.0f64; 6]; 6];
    for j in 0..m {
        let d = a[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        if d <= floor {
            return None;
        }
        l[j][j] = d.sqrt();
        for i in j + 1..m {
            l[i][j] = (a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / l[j][j];
        }
    }
    Some(l)
}

/// The basis vector of the largest diagonal entry of a⁻¹ = L⁻ᵀL⁻¹: the least
/// eigenvector's component along it is at least 1/√m of the way.
fn start(l: &Mat6, m: usize) -> usize {
    let mut linv = [[0.0f64; 6]; 6];
    for i in 0..m {
        linv[i][i] = 1.0 / l[i][i];
        for j in 0..i {
            linv[i][j] = -(j..i).map(|k| l[i][k] * linv[k][j]).sum::<f64>() / l[i][i];
        }
    }
    let diag = |c: usize| (c..m).map(|k| linv[k][c] * linv[k][c]).sum::<f64>();
    (0..m)
        .max_by(|&i, &j| diag(i).total_cmp(&diag(j)))
        .unwrap_or(0)
}

/// a⁻¹·v from the Cholesky factor: forward, then back substitution.
fn cholesky_solve(l: &Mat6, m: usize, v: &[f64; 6]) -> [f64; 6] {
    let mut w = [0.0f64; 6];
    for i in 0..m {
        w[i] = (v[i] - (0..i).map(|k| l[i][k] * w[k]).sum::<f64>()) / l[i][i];
    }
    for i in (0..m).rev() {
        w[i] = (w[i] - (i + 1..m).map(|k| l[k][i] * w[k]).sum::<f64>()) / l[i][i];
    }
    w
}

/// (a − μ)⁻¹·v by Gaussian elimination with partial pivoting; `None` where μ is an
/// eigenvalue to rounding (the quotient is then exact) or the result not finite.
fn shifted_solve(a: &Mat6, m: usize, mu: f64, v: &[f64; 6]) -> Option<[f64; 6]> {
    let (mut b, mut w) = (*a, *v);
    for (i, row) in b.iter_mut().enumerate().take(m) {
        row[i] -= mu;
    }
    for c in 0..m {
        let p = (c..m)
            .max_by(|&i, &j| b[i][c].abs().total_cmp(&b[j][c].abs()))
            .unwrap_or(c);
        if b[p][c].abs() <= 1e-300 {
            return None;
        }
        b.swap(c, p);
        w.swap(c, p);
        for r in c + 1..m {
            let f = b[r][c] / b[c][c];
            for k in c..m {
                b[r][k] -= f * b[c][k];
            }
            w[r] -= f * w[c];
        }
    }
    for i in (0..m).rev() {
        w[i] = (w[i] - (i + 1..m).map(|k| b[i][k] * w[k]).sum::<f64>()) / b[i][i];
    }
    w[..m].iter().all(|x| x.is_finite()).then_some(w)
}

fn normalise(w: &[f64; 6], m: usize, v: &mut [f64; 6]) {
    let norm = w[..m].iter().map(|x| x * x).sum::<f64>().sqrt();
    for i in 0..m {
        v[i] = w[i] / norm;
    }
}

/// vᵀ·a·v.
fn quotient(a: &Mat6, m: usize, v: &[f64; 6]) -> f64 {
    (0..m)
        .map(|i| v[i] * (0..m).map(|j| a[i][j] * v[j]).sum::<f64>())
        .sum()
}

/// Sylvester's inertia: whether a − μ·I has an LDLᵀ without a non-positive pivot,
/// that is no eigenvalue of `a` at or below μ.
fn none_below(a: &Mat6, m: usize, mu: f64) -> bool {
    let mut d = [0.0f64; 6];
    let mut lo = [[0.0f64; 6]; 6];
    for j in 0..m {
        d[j] = a[j][j] - mu - (0..j).map(|k| lo[j][k] * lo[j][k] * d[k]).sum::<f64>();
        if d[j] <= 0.0 {
            return false;
        }
        for i in j + 1..m {
            lo[i][j] = (a[i][j] - (0..j).map(|k| lo[i][k] * lo[j][k] * d[k]).sum::<f64>()) / d[j];
        }
    }
    true
}

/// The least eigenvalue of `a` (m × m) by cyclic Jacobi sweeps: the fallback, and the
/// tests' reference.
pub(crate) fn jacobi_least(mut a: Mat6, m: usize) -> f64 {
    for _ in 0..50 {
        let mut rotated = false;
        for p in 0..m {
            for q in p + 1..m {
                if a[p][q].abs() <= 1e-300 {
                    continue;
                }
                rotated = true;
                let theta = 0.5 * (a[q][q] - a[p][p]) / a[p][q];
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let sn = t * c;
                for row in a.iter_mut().take(m) {
                    let (kp, kq) = (row[p], row[q]);
                    row[p] = c * kp - sn * kq;
                    row[q] = sn * kp + c * kq;
                }
                let (rp, rq) = (a[p], a[q]);
                for k in 0..m {
                    a[p][k] = c * rp[k] - sn * rq[k];
                    a[q][k] = sn * rp[k] + c * rq[k];
                }
            }
        }
        if !rotated {
            break;
        }
    }
    (0..m).map(|i| a[i][i]).fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::SplitMix64;

    #[test]
    fn the_least_eigenvalue_matches_jacobi_on_random_gram_matrices() {
        let mut rng = SplitMix64(4);
        for trial in 0..2000 {
            let m = 1 + trial % 6;
            // B·Bᵀ with B's columns scaled apart, some nearly dependent.
            let mut b = [[0.0f64; 6]; 6];
            for i in 0..m {
                for j in 0..m {
                    let small = if j == 0 && trial % 3 == 0 { 1e-3 } else { 1.0 };
                    b[i][j] = rng.range(-1.0, 1.0) * small;
                    if i == 1 && trial % 5 == 0 {
                        b[i][j] = b[0][j] * 0.999 + 1e-4 * rng.range(-1.0, 1.0);
                    }
                }
            }
            let mut a = [[0.0f64; 6]; 6];
            for i in 0..m {
                for j in 0..m {
                    a[i][j] = (0..m).map(|k| b[i][k] * b[j][k]).sum();
                }
            }
            let (fast, slow) = (least_eigenvalue(&a, m), jacobi_least(a, m).max(0.0));
            let scale: f64 = (0..m).map(|i| a[i][i]).sum();
            assert!((fast - slow).abs() <= 1e-9 * slow + 1e-14 * scale, "{m}: {fast} against {slow}");
        }
    }
}
