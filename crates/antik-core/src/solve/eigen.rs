//! The least eigenvalue of a small symmetric positive semi-definite matrix (at most
//! 6 × 6, the Gram matrix of a Jacobian): Cholesky, inverse iteration from the
//! best basis vector, Rayleigh quotient iteration, and Sylvester's inertia as the
//! proof that the value found is the least (cyclic Jacobi sweeps where it is not).

/// A symmetric matrix of at most 6 × 6, its leading `m` × `m` block used.
pub type Mat6 = [[f64; 6]; 6];

/// The least eigenvalue of `a` (m × m, symmetric, positive semi-definite); 0 where
/// its Cholesky factorisation fails (singular to rounding).
pub fn least_eigenvalue(a: &Mat6, m: usize) -> f64 {
    // One body a size, so that every loop has a constant bound.
    match m {
        0 => 0.0,
        1 => a[0][0],
        2 => least::<2>(a),
        3 => least::<3>(a),
        4 => least::<4>(a),
        5 => least::<5>(a),
        _ => least::<6>(a),
    }
}

fn least<const M: usize>(a: &Mat6) -> f64 {
    let trace: f64 = (0..M).map(|i| a[i][i]).sum();
    let Some((l, inv)) = cholesky::<M>(a, 1e-24 * trace) else {
        return 0.0;
    };
    let mut v = [0.0f64; 6];
    v[start::<M>(&l, &inv)] = 1.0;
    // Inverse iterations point v at the least eigenvalue's vector (w = a⁻¹·v has
    // the quotient v·w / w·w, free), until that quotient settles; then Rayleigh
    // quotient iterations converge to it cubically.
    let mut mu = f64::INFINITY;
    for _ in 0..8 {
        let w = cholesky_solve::<M>(&l, &inv, &v);
        let (vw, ww) = (dot::<M>(&v, &w), dot::<M>(&w, &w));
        let next = vw / ww;
        scale::<M>(&w, 1.0 / ww.sqrt(), &mut v);
        let settled = mu - next <= 1e-6 * next;
        mu = next;
        if settled {
            break;
        }
    }
    for _ in 0..3 {
        let Some(w) = shifted_solve::<M>(a, mu, &v) else {
            break;
        };
        scale::<M>(&w, 1.0 / dot::<M>(&w, &w).sqrt(), &mut v);
        let next = quotient::<M>(a, &v);
        let settled = (mu - next).abs() <= 1e-12 * next.abs() + 1e-15 * trace;
        mu = next;
        if settled {
            break;
        }
    }
    // The Gram matrix itself is known to rounding of the trace's order, so the
    // proof allows 1e-14 of it.
    if none_below::<M>(a, mu - 1e-9 * mu.abs() - 1e-14 * trace - 1e-300) {
        mu
    } else {
        jacobi_least(*a, M)
    }
}

/// L with L·Lᵀ = a, and the reciprocals of its diagonal; `None` where a pivot falls
/// to `floor` or below.
fn cholesky<const M: usize>(a: &Mat6, floor: f64) -> Option<(Mat6, [f64; 6])> {
    let mut l = [[0.0f64; 6]; 6];
    let mut inv = [0.0f64; 6];
    for j in 0..M {
        let d = a[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        if d <= floor {
            return None;
        }
        l[j][j] = d.sqrt();
        inv[j] = 1.0 / l[j][j];
        for i in j + 1..M {
            l[i][j] = (a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) * inv[j];
        }
    }
    Some((l, inv))
}

/// The basis vector of the largest diagonal entry of a⁻¹ = L⁻ᵀL⁻¹: the least
/// eigenvector's component along it is at least 1/√m of the way.
fn start<const M: usize>(l: &Mat6, inv: &[f64; 6]) -> usize {
    let mut linv = [[0.0f64; 6]; 6];
    for i in 0..M {
        linv[i][i] = inv[i];
        for j in 0..i {
            linv[i][j] = -(j..i).map(|k| l[i][k] * linv[k][j]).sum::<f64>() * inv[i];
        }
    }
    let diag = |c: usize| (c..M).map(|k| linv[k][c] * linv[k][c]).sum::<f64>();
    let (mut best, mut top) = (0, diag(0));
    for c in 1..M {
        let d = diag(c);
        if d > top {
            (best, top) = (c, d);
        }
    }
    best
}

/// a⁻¹·v from the Cholesky factor: forward, then back substitution.
fn cholesky_solve<const M: usize>(l: &Mat6, inv: &[f64; 6], v: &[f64; 6]) -> [f64; 6] {
    let mut w = [0.0f64; 6];
    for i in 0..M {
        w[i] = (v[i] - (0..i).map(|k| l[i][k] * w[k]).sum::<f64>()) * inv[i];
    }
    for i in (0..M).rev() {
        w[i] = (w[i] - (i + 1..M).map(|k| l[k][i] * w[k]).sum::<f64>()) * inv[i];
    }
    w
}

/// (a − μ)⁻¹·v by Gaussian elimination with partial pivoting; `None` where μ is an
/// eigenvalue to rounding (the quotient is then exact) or the result not finite.
fn shifted_solve<const M: usize>(a: &Mat6, mu: f64, v: &[f64; 6]) -> Option<[f64; 6]> {
    let (mut b, mut w) = (*a, *v);
    for (i, row) in b.iter_mut().enumerate().take(M) {
        row[i] -= mu;
    }
    for c in 0..M {
        let mut p = c;
        for r in c + 1..M {
            if b[r][c].abs() > b[p][c].abs() {
                p = r;
            }
        }
        if b[p][c].abs() <= 1e-300 {
            return None;
        }
        b.swap(c, p);
        w.swap(c, p);
        let inv = 1.0 / b[c][c];
        for r in c + 1..M {
            let f = b[r][c] * inv;
            for k in c..M {
                b[r][k] -= f * b[c][k];
            }
            w[r] -= f * w[c];
        }
    }
    for i in (0..M).rev() {
        w[i] = (w[i] - (i + 1..M).map(|k| b[i][k] * w[k]).sum::<f64>()) / b[i][i];
    }
    w[..M].iter().all(|x| x.is_finite()).then_some(w)
}

fn dot<const M: usize>(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    (0..M).map(|i| a[i] * b[i]).sum()
}

fn scale<const M: usize>(w: &[f64; 6], f: f64, v: &mut [f64; 6]) {
    for i in 0..M {
        v[i] = w[i] * f;
    }
}

/// vᵀ·a·v.
fn quotient<const M: usize>(a: &Mat6, v: &[f64; 6]) -> f64 {
    (0..M)
        .map(|i| v[i] * (0..M).map(|j| a[i][j] * v[j]).sum::<f64>())
        .sum()
}

/// Sylvester's inertia: whether a − μ·I has an LDLᵀ without a non-positive pivot,
/// that is no eigenvalue of `a` at or below μ.
fn none_below<const M: usize>(a: &Mat6, mu: f64) -> bool {
    let mut d = [0.0f64; 6];
    let mut lo = [[0.0f64; 6]; 6];
    for j in 0..M {
        d[j] = a[j][j] - mu - (0..j).map(|k| lo[j][k] * lo[j][k] * d[k]).sum::<f64>();
        if d[j] <= 0.0 {
            return false;
        }
        for i in j + 1..M {
            lo[i][j] = (a[i][j] - (0..j).map(|k| lo[i][k] * lo[j][k] * d[k]).sum::<f64>()) / d[j];
        }
    }
    true
}

/// The least eigenvalue of `a` (m × m) by cyclic Jacobi sweeps: the fallback, and the
/// tests' reference.
pub fn jacobi_least(mut a: Mat6, m: usize) -> f64 {
    for _ in 0..50 {
        let mut rotated = false;
        for p in 0..m {
            for q in p + 1..m {
                // Negligible beside its diagonal (the relative criterion that keeps
                // small eigenvalues accurate): zero.
                if a[p][q].abs() <= 1e-18 * (a[p][p] * a[q][q]).abs().sqrt() + 1e-300 {
                    a[p][q] = 0.0;
                    a[q][p] = 0.0;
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
            assert!(
                (fast - slow).abs() <= 1e-9 * slow + 1e-14 * scale,
                "{m}: {fast} against {slow}"
            );
        }
    }
}
