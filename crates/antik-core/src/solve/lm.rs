//! Local refinement in f64: damped least squares (Levenberg–Marquardt) on position and
//! orientation, with joint limits enforced by projection after every step.

use crate::math::Iso;
use crate::pose_error::{Tolerance, axis_errors, residual, to_target_frame};
use crate::robot::MAX_VARS;
use crate::robot::{FreeChain, JointKind};

/// Settings of one refinement.
#[derive(Clone, Copy, Debug)]
pub struct LmOptions {
    /// Most iterations.
    pub max_iter: usize,
    /// When the target counts as met; per-axis tolerances make the iteration
    /// minimise only the constrained components, in the target's frame.
    pub tol: Tolerance,
    /// Initial damping λ.
    pub lambda: f64,
    /// Project every iterate onto the joint limits (otherwise only the result is
    /// wrapped by ±2π into the limits where that is possible).
    pub clamp: bool,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions {
            max_iter: 60,
            tol: Tolerance::Pose {
                pos: 1e-5,
                rot: 1e-4,
            },
            lambda: 1e-3,
            clamp: true,
        }
    }
}

/// The result of one refinement.
#[derive(Clone, Debug)]
pub struct Refined {
    /// Free variables.
    pub x: Vec<f64>,
    /// Position error.
    pub pos_err: f64,
    /// Rotation error.
    pub rot_err: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Whether both tolerances were met.
    pub converged: bool,
}

/// Solves the n×n symmetric positive definite system `a·x = b` in place (Cholesky);
/// false when `a` is not positive definite.
pub(crate) fn cholesky_solve(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k * n + i] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    true
}

/// The error the LM minimises for one target: the 6-vector [`residual`] for a whole
/// pose; with per-axis tolerances the components in the target's frame, the free ones
/// dropped (and the Jacobian's columns alike).
struct Objective<'a> {
    target: &'a Iso,
    tol: &'a Tolerance,
    mask: Option<[f64; 6]>,
}

impl<'a> Objective<'a> {
    fn new(target: &'a Iso, tol: &'a Tolerance) -> Self {
        Objective {
            target,
            tol,
            mask: tol.mask(),
        }
    }

    fn err(&self, t: &Iso) -> [f64; 6] {
        match (self.tol.axes(), self.mask) {
            (Some(tol), Some(m)) => {
                let mut e = axis_errors(t, self.target, tol);
                for (e, m) in e.iter_mut().zip(m) {
                    *e *= m;
                }
                e
            }
            _ => residual(t, self.target),
        }
    }

    fn mask_columns(&self, jac: &mut [[f64; 6]]) {
        let Some(m) = self.mask else { return };
        for c in jac.iter_mut() {
            let mut o = to_target_frame(self.target, c);
            for (o, m) in o.iter_mut().zip(m) {
                *o *= m;
            }
            *c = o;
        }
    }

    /// Whether the tolerances are met at tool pose `t` with error `e` (with per-axis
    /// tolerances the masked error already holds the constrained components: the
    /// test reads them rather than computing them again).
    fn done(&self, t: &Iso, e: &[f64; 6]) -> bool {
        match self.tol.axes() {
            Some(tol) => e
                .iter()
                .zip(tol)
                .all(|(e, t)| !t.is_finite() || e.abs() <= *t),
            None => self.tol.check(t, self.target).2,
        }
    }
}

/// What one refinement in place reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LmStat {
    /// Position error.
    pub pos_err: f64,
    /// Rotation error.
    pub rot_err: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Whether both tolerances were met with every joint inside its limits (and,
    /// with a collision model, collision-free).
    pub converged: bool,
    /// With a collision model: the pose is met inside the limits, but the
    /// configuration collides.
    pub collides: bool,
}

const NV: usize = MAX_VARS;

/// Refines `x0` towards `target` by Levenberg–Marquardt; every iterate stays within
/// the joint limits (with `opt.clamp`).
pub fn refine_lm(chain: &FreeChain, target: &Iso, x0: &[f64], opt: &LmOptions) -> Refined {
    let mut x = x0.to_vec();
    let st = lm_in_place(chain, target, &mut x, opt);
    Refined {
        x,
        pos_err: st.pos_err,
        rot_err: st.rot_err,
        iterations: st.iterations,
        converged: st.converged,
    }
}

/// [`refine_lm`] on `x` in place, without allocating: the hot path of `solve`.
pub fn lm_in_place(chain: &FreeChain, target: &Iso, x: &mut [f64], opt: &LmOptions) -> LmStat {
    lm_loop(chain, target, x, opt, &PoseOnly)
}

/// What a Levenberg–Marquardt loop minimises besides the pose error (its 6 rows,
/// masked by the tolerance): nothing ([`PoseOnly`]), or one row per collision
/// check closer than a margin ([`Clear`]).
trait Rows {
    /// The extra rows' state at an iterate (for [`Clear`], the spheres' centres
    /// and the checks closer than the margin).
    type At;
    /// Whether a start that already meets the tolerances is the answer, with no
    /// system solved (the usual case for a refined ant).
    const MET_IS_ANSWER: bool;
    /// The state at the free joints `x` and its rows' summed squares.
    fn at(&self, chain: &FreeChain, x: &[f64]) -> (Self::At, f64);
    /// Adds the rows of `at` (at `x`) to the normal equations `a`, `g`.
    fn add(
        &self,
        chain: &FreeChain,
        x: &[f64],
        at: &Self::At,
        a: &mut [f64; NV * NV],
        g: &mut [f64; NV],
    );
    /// Whether `at` is clear: with the tolerances met, the loop is done.
    fn clear(&self, at: &Self::At) -> bool;
}

/// The pose error alone.
struct PoseOnly;

impl Rows for PoseOnly {
    type At = ();
    const MET_IS_ANSWER: bool = true;

    #[inline]
    fn at(&self, _: &FreeChain, _: &[f64]) -> ((), f64) {
        ((), 0.0)
    }

    #[inline]
    fn add(&self, _: &FreeChain, _: &[f64], _: &(), _: &mut [f64; NV * NV], _: &mut [f64; NV]) {}

    #[inline]
    fn clear(&self, _: &()) -> bool {
        true
    }
}

/// The one Levenberg–Marquardt loop: the pose error's rows and `rows`' extra ones,
/// every iterate within the limits with `opt.clamp` (else wrapped into them at the
/// end). `converged` means the pose is met, every joint inside its limits and the
/// extra rows clear.
fn lm_loop<R: Rows>(
    chain: &FreeChain,
    target: &Iso,
    x: &mut [f64],
    opt: &LmOptions,
    rows: &R,
) -> LmStat {
    let n = x.len();
    if opt.clamp {
        chain.clamp_to_limits(x);
    }
    let mut lambda = opt.lambda;
    let mut fr = [Iso::IDENTITY; NV];
    let mut tool = chain.frames_into(x, &mut fr);
    if R::MET_IS_ANSWER {
        let (pe, re, met) = opt.tol.check(&tool, target);
        if met {
            if !opt.clamp {
                chain.wrap_into_limits(x);
            }
            return LmStat {
                collides: false,
                converged: chain.within_limits(x),
                pos_err: pe,
                rot_err: re,
                iterations: 0,
            };
        }
    }
    let obj = Objective::new(target, &opt.tol);
    let mut e = obj.err(&tool);
    let (mut at, extra) = rows.at(chain, x);
    let mut cost: f64 = e.iter().map(|v| v * v).sum::<f64>() + extra;
    let mut jac = [[0.0f64; 6]; NV];
    let mut a = [0.0f64; NV * NV];
    let mut g = [0.0f64; NV];
    let mut m = [0.0f64; NV * NV];
    let mut step = [0.0f64; NV];
    let mut xn = [0.0f64; NV];
    let mut frn = [Iso::IDENTITY; NV];
    let mut iterations = 0;
    while iterations < opt.max_iter && !(obj.done(&tool, &e) && rows.clear(&at)) {
        iterations += 1;
        geometric_jacobian(chain, &fr[..n], &tool, &mut jac);
        obj.mask_columns(&mut jac[..n]);
        normal_equations(&jac[..n], &e, &mut a, &mut g);
        rows.add(chain, x, &at, &mut a, &mut g);
        let mut improved = false;
        for _ in 0..8 {
            let solved = damped_step(chain, x, &a, &g, lambda, opt.clamp, &mut m, &mut step);
            if !solved {
                lambda *= 10.0;
                continue;
            }
            for i in 0..n {
                xn[i] = x[i] + step[i];
            }
            if opt.clamp {
                chain.clamp_to_limits(&mut xn[..n]);
            }
            let tooln = chain.frames_into(&xn[..n], &mut frn);
            let en = obj.err(&tooln);
            let (atn, extran) = rows.at(chain, &xn[..n]);
            let costn: f64 = en.iter().map(|v| v * v).sum::<f64>() + extran;
            if costn < cost {
                x.copy_from_slice(&xn[..n]);
                fr = frn;
                tool = tooln;
                e = en;
                at = atn;
                cost = costn;
                lambda = (lambda / 5.0).max(1e-12);
                improved = true;
                break;
            }
            lambda *= 8.0;
        }
        if !improved {
            break;
        }
    }
    if !opt.clamp {
        chain.wrap_into_limits(x);
    }
    let inside = chain.within_limits(x);
    let (pe, re, met) = opt.tol.check(&tool, target);
    LmStat {
        collides: false,
        converged: inside && met && rows.clear(&at),
        pos_err: pe,
        rot_err: re,
        iterations,
    }
}

/// The Gauss–Newton normal equations of the columns `jac` and the error `e`:
/// `a = JᵀJ` (n × n, row-major) and `g = Jᵀe`.
#[inline]
fn normal_equations(jac: &[[f64; 6]], e: &[f64; 6], a: &mut [f64; NV * NV], g: &mut [f64; NV]) {
    let n = jac.len();
    for i in 0..n {
        g[i] = (0..6).map(|r| jac[i][r] * e[r]).sum();
        for j in 0..n {
            a[i * n + j] = (0..6).map(|r| jac[i][r] * jac[j][r]).sum();
        }
    }
}

/// The damped step `(a + λ·(I + diag a))·step = g` into `step`, with an active set
/// when `clamp`: joints at a limit that the step would push past are taken out of
/// the system, and the rest is solved again (up to n times). False when the
/// system could not be solved (then a larger λ is tried). `m` is scratch.
#[inline]
#[allow(clippy::too_many_arguments)]
fn damped_step(
    chain: &FreeChain,
    x: &[f64],
    a: &[f64; NV * NV],
    g: &[f64; NV],
    lambda: f64,
    clamp: bool,
    m: &mut [f64; NV * NV],
    step: &mut [f64; NV],
) -> bool {
    let n = x.len();
    let mut held = [false; NV];
    let mut solved = false;
    for _ in 0..=n {
        m[..n * n].copy_from_slice(&a[..n * n]);
        step[..n].copy_from_slice(&g[..n]);
        for i in 0..n {
            m[i * n + i] += lambda * (1.0 + a[i * n + i]);
            if held[i] {
                for j in 0..n {
                    m[i * n + j] = 0.0;
                    m[j * n + i] = 0.0;
                }
                m[i * n + i] = 1.0;
                step[i] = 0.0;
            }
        }
        if !cholesky_solve(&mut m[..n * n], &mut step[..n], n) {
            break;
        }
        solved = true;
        if !clamp {
            break;
        }
        let mut changed = false;
        for i in 0..n {
            let [lo, hi] = chain.joint(i).limits;
            if !held[i] && ((x[i] <= lo && step[i] < 0.0) || (x[i] >= hi && step[i] > 0.0)) {
                held[i] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    solved
}

/// The geometric Jacobian in the base frame, a 6-row column per free joint
/// (`jac[k]`), from the joints' frames before their motions and the tool pose.
pub fn geometric_jacobian(chain: &FreeChain, frames: &[Iso], tool: &Iso, jac: &mut [[f64; 6]]) {
    for (k, f) in frames.iter().enumerate() {
        let z = [f.r[0][2], f.r[1][2], f.r[2][2]];
        jac[k] = match chain.joint(k).kind {
            JointKind::Revolute => {
                let d = [tool.t[0] - f.t[0], tool.t[1] - f.t[1], tool.t[2] - f.t[2]];
                [
                    z[1] * d[2] - z[2] * d[1],
                    z[2] * d[0] - z[0] * d[2],
                    z[0] * d[1] - z[1] * d[0],
                    z[0],
                    z[1],
                    z[2],
                ]
            }
            JointKind::Prismatic => [z[0], z[1], z[2], 0.0, 0.0, 0.0],
        };
    }
}

/// The Euclidean distance between two joint vectors (no wrapping modulo 2π).
pub fn euclidean(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Refines from `x0` without limits first (wrapping the result into them), and
/// falls back to the projected iteration when that ends outside the limits.
pub fn refine(chain: &FreeChain, target: &Iso, x0: &[f64], opt: &LmOptions) -> Refined {
    let free = refine_lm(
        chain,
        target,
        x0,
        &LmOptions {
            clamp: false,
            ..*opt
        },
    );
    if free.converged {
        return free;
    }
    let clamped = refine_lm(
        chain,
        target,
        x0,
        &LmOptions {
            clamp: true,
            ..*opt
        },
    );
    // The unconstrained result may end outside the limits where no multiple of 2π
    // brings it in: it is then never returned, not even as a best attempt.
    let free_inside = chain.within_limits(&free.x);
    let mut r = if clamped.converged
        || !free_inside
        || clamped.pos_err + clamped.rot_err <= free.pos_err + free.rot_err
    {
        clamped
    } else {
        free.clone()
    };
    r.iterations += free.iterations;
    r
}

/// Moves a solution `x` towards `goal` while it keeps meeting `opt.tol`: each round
/// takes the step δ minimising ‖J·δ − e‖² + μ‖x + δ − goal‖² (Levenberg–Marquardt
/// damped towards the goal rather than towards no step: the whole null-space part of
/// `goal − x` and a share μ/(σ² + μ) of each range direction of singular value σ),
/// projects it onto the limits and meets half the tolerances again (least-norm
/// Gauss–Newton steps, else up to `opt.max_iter` LM iterations). A round is kept
/// when the result meets half the tolerances nearer the goal (Euclidean joint
/// distance); otherwise μ (from 0.01) is quartered and the step halved. A kept
/// round whose gain falls short of a quarter of what its null-space part promised
/// halves the next step (the self-motion set is curved), one that keeps its promise
/// doubles it again (up to the whole step), and ends the rounds if it gained less
/// than 1e-12 rad² of squared distance. `rounds` bounds the rounds; `x` is left as
/// it was when no round is kept, and the result is the last kept round's errors.
///
/// For a redundant arm this walks the self-motion set to the solution nearest the
/// goal; for a non-redundant one it uses the slack the tolerances leave (largest
/// near a singularity, where the range direction of a small σ is nearly free).
pub fn toward_in_place(
    chain: &FreeChain,
    target: &Iso,
    x: &mut [f64],
    goal: &[f64],
    opt: &LmOptions,
    rounds: usize,
) -> Option<LmStat> {
    let n = x.len();
    let dist = |x: &[f64]| euclidean(x, goal);
    // Within half the tolerances: the slack used leaves a margin to the bounds.
    let opt = &LmOptions {
        tol: opt.tol.scaled(0.5),
        ..*opt
    };
    let obj = Objective::new(target, &opt.tol);
    let mut d = dist(x);
    let mut mu = 0.01f64;
    let mut t = 1.0f64;
    let mut kept = None;
    let mut fr = [Iso::IDENTITY; NV];
    let mut jac = [[0.0f64; 6]; NV];
    let mut m = [0.0f64; NV * NV];
    let mut step = [0.0f64; NV];
    let mut xn = [0.0f64; NV];
    for _ in 0..rounds {
        if d < 1e-12 {
            break;
        }
        let tool = chain.frames_into(x, &mut fr);
        let e = obj.err(&tool);
        geometric_jacobian(chain, &fr[..n], &tool, &mut jac);
        obj.mask_columns(&mut jac[..n]);
        for i in 0..n {
            step[i] = (0..6).map(|r| jac[i][r] * e[r]).sum::<f64>() + mu * (goal[i] - x[i]);
            for j in 0..n {
                m[i * n + j] = (0..6).map(|r| jac[i][r] * jac[j][r]).sum();
            }
            m[i * n + i] += mu;
        }
        if !cholesky_solve(&mut m[..n * n], &mut step[..n], n) {
            break;
        }
        // The distance the linear model promises, and the one reached once the
        // tolerances are met again: a step whose promise the curvature breaks is
        // shortened (the null-space move is not damped by μ).
        let mut along = step;
        null_part(&jac[..n], &mut along[..n]);
        let mut promised = 0.0;
        for i in 0..n {
            xn[i] = x[i] + t * step[i];
            let v = x[i] + t * along[i] - goal[i];
            promised += v * v;
        }
        chain.clamp_to_limits(&mut xn[..n]);
        let st = match restore(chain, &obj, &mut xn[..n], opt.max_iter.min(8)) {
            Some(st) => st,
            None => lm_in_place(chain, target, &mut xn[..n], opt),
        };
        let dn = dist(&xn[..n]);
        let (gain, pred) = (d * d - dn * dn, d * d - promised);
        if st.converged && dn < d - 1e-9 {
            x.copy_from_slice(&xn[..n]);
            d = dn;
            kept = Some(st);
            if gain < 0.25 * pred {
                t *= 0.5;
            } else {
                if gain < 1e-12 {
                    break;
                }
                t = (2.0 * t).min(1.0);
            }
        } else {
            mu *= 0.25;
            t *= 0.5;
        }
    }
    kept
}

/// `y ← (J·Jᵀ + εI)⁻¹·y` for the 6×n Jacobian `jac` (columns per joint), ε = 1e-8:
/// the 6×6 system behind least-norm steps; false when it is not positive definite.
fn row_space_solve(jac: &[[f64; 6]], y: &mut [f64; 6]) -> bool {
    let mut a = [0.0f64; 36];
    for i in 0..6 {
        for j in 0..6 {
            a[i * 6 + j] = jac.iter().map(|c| c[i] * c[j]).sum();
        }
        a[i * 6 + i] += 1e-8;
    }
    cholesky_solve(&mut a, y, 6)
}

/// `v` less its part in the row space of the 6×n Jacobian `jac` (columns per joint):
/// `v − Jᵀ(J·Jᵀ + εI)⁻¹J·v`, its part along the null space.
fn null_part(jac: &[[f64; 6]], v: &mut [f64]) {
    let mut y = [0.0f64; 6];
    for (i, y) in y.iter_mut().enumerate() {
        *y = jac.iter().zip(v.iter()).map(|(c, v)| c[i] * v).sum();
    }
    if !row_space_solve(jac, &mut y) {
        v.fill(0.0);
        return;
    }
    for (c, v) in jac.iter().zip(v.iter_mut()) {
        *v -= (0..6).map(|r| c[r] * y[r]).sum::<f64>();
    }
}

/// Brings `x` back within the tolerances by Gauss–Newton steps of least Euclidean
/// norm, `Jᵀ(J·Jᵀ + εI)⁻¹e` (none along the null space, unlike the LM's scaled
/// damping, so that [`toward_in_place`]'s move along it is kept), projected onto the
/// limits; `None` when `iters` steps do not meet them.
fn restore(chain: &FreeChain, obj: &Objective, x: &mut [f64], iters: usize) -> Option<LmStat> {
    let n = x.len();
    let mut fr = [Iso::IDENTITY; NV];
    let mut jac = [[0.0f64; 6]; NV];
    for it in 0..=iters {
        let tool = chain.frames_into(x, &mut fr);
        let e = obj.err(&tool);
        if obj.done(&tool, &e) {
            let (pe, re, met) = obj.tol.check(&tool, obj.target);
            return (met && chain.within_limits(x)).then_some(LmStat {
                collides: false,
                pos_err: pe,
                rot_err: re,
                iterations: it,
                converged: true,
            });
        }
        if it == iters {
            break;
        }
        geometric_jacobian(chain, &fr[..n], &tool, &mut jac);
        obj.mask_columns(&mut jac[..n]);
        let mut y = e;
        if !row_space_solve(&jac[..n], &mut y) {
            return None;
        }
        for (k, v) in x.iter_mut().enumerate() {
            *v += (0..6).map(|r| jac[k][r] * y[r]).sum::<f64>();
        }
        chain.clamp_to_limits(x);
    }
    None
}

/// The reference multistarts' f64 LM: 100 iterations to the solve's tolerances.
pub fn reference_lm(opts: &crate::solve::SolveOptions) -> LmOptions {
    LmOptions {
        max_iter: 100,
        tol: opts.tolerance(),
        ..LmOptions::default()
    }
}

/// `starts` uniformly random free-joint vectors inside the limits, drawn from `seed`.
pub fn random_starts(
    chain: &FreeChain,
    starts: usize,
    seed: u64,
) -> impl Iterator<Item = Vec<f64>> + '_ {
    let mut rng = crate::math::SplitMix64(seed);
    (0..starts).map(move |_| {
        (0..chain.n())
            .map(|k| {
                let [lo, hi] = chain.joint(k).limits;
                rng.range(lo, hi)
            })
            .collect()
    })
}

/// The collision model a polish keeps clear of: the model, its activation margin,
/// and where the time of its calls is summed (a profiled solve's clock).
#[derive(Clone, Copy, Debug)]
pub struct Clear<'a> {
    /// The robot's spheres and the world.
    pub model: &'a crate::collision::Model,
    /// Distances below this are penalised (robot units).
    pub margin: f64,
    /// Nanoseconds spent in the model's calls, summed over threads (`None`: not
    /// timed): [`crate::solve::SolveTime::collision`].
    pub clock: Option<&'a std::sync::atomic::AtomicU64>,
}

impl Clear<'_> {
    /// Whether the free joints `x` of `chain` are collision-free.
    pub fn free(&self, chain: &FreeChain, x: &[f64]) -> bool {
        self.timed(|| {
            let q = chain.full_q(x);
            self.model.free(&self.model.centers(&chain.chain, &q))
        })
    }

    /// `f()`, its time added to the clock when there is one.
    #[inline]
    pub fn timed<T>(&self, f: impl FnOnce() -> T) -> T {
        match self.clock {
            None => f(),
            Some(c) => {
                let t0 = std::time::Instant::now();
                let v = f();
                c.fetch_add(
                    t0.elapsed().as_nanos() as u64,
                    std::sync::atomic::Ordering::Relaxed,
                );
                v
            }
        }
    }
}

/// [`lm_in_place`] that also keeps clear of collisions: the least squares of the
/// pose error (6 rows, masked as [`lm_in_place`]'s) and of one row per collision
/// check closer than the margin (`margin − distance`, its gradient from the
/// positional Jacobian of the sphere's centre), so that a redundant arm slides
/// along its self-motion out of collision and a 6R arm's start moves to a clear
/// neighbour. `converged` means the pose is met, every joint is inside its limits
/// and the configuration is collision-free (every distance ≥ 0).
pub fn lm_clear_in_place(
    chain: &FreeChain,
    target: &Iso,
    x: &mut [f64],
    opt: &LmOptions,
    clear: &Clear,
) -> LmStat {
    lm_loop(chain, target, x, opt, clear)
}

/// A collision model's rows: one per check closer than the margin, its residual
/// `margin − distance`.
impl Rows for Clear<'_> {
    /// The spheres' centres and the checks closer than the margin.
    type At = (Vec<[f64; 3]>, Vec<crate::collision::Term>);
    const MET_IS_ANSWER: bool = false;

    fn at(&self, chain: &FreeChain, x: &[f64]) -> (Self::At, f64) {
        self.timed(|| {
            let q = chain.full_q(x);
            let c = self.model.centers(&chain.chain, &q);
            let mut terms = Vec::new();
            self.model.terms(&c, self.margin, &mut terms);
            let cost = terms.iter().map(|t| t.depth * t.depth).sum::<f64>();
            ((c, terms), cost)
        })
    }

    fn add(
        &self,
        chain: &FreeChain,
        x: &[f64],
        at: &Self::At,
        a: &mut [f64; NV * NV],
        g: &mut [f64; NV],
    ) {
        self.timed(|| collision_rows(chain, x, &at.0, &at.1, self.model, a, g));
    }

    fn clear(&self, at: &Self::At) -> bool {
        self.timed(|| self.model.free(&at.0))
    }
}

/// Adds the collision terms' rows to the normal equations `a`, `g` of the free
/// joints `x`: a term's residual is its depth, and its row the derivative of the
/// depth (minus that of the distance) by each free joint: the joint's motion of
/// the sphere's centre along the term's normal (for a self pair, of both spheres).
fn collision_rows(
    chain: &FreeChain,
    x: &[f64],
    centers: &[[f64; 3]],
    terms: &[crate::collision::Term],
    model: &crate::collision::Model,
    a: &mut [f64; NV * NV],
    g: &mut [f64; NV],
) {
    if terms.is_empty() {
        return;
    }
    let n = x.len();
    let q = chain.full_q(x);
    let (_, before) = chain.chain.joint_frames(&q);
    // The motion of point `c` on link `link` by free joint `k`.
    let motion = |k: usize, link: usize, c: [f64; 3]| -> [f64; 3] {
        let full = chain.free[k];
        if full + 1 > chain.chain.links[link].joint {
            return [0.0; 3];
        }
        let b = &before[full];
        let z = [b.r[0][2], b.r[1][2], b.r[2][2]];
        match chain.joint(k).kind {
            JointKind::Prismatic => z,
            JointKind::Revolute => {
                let d = [c[0] - b.t[0], c[1] - b.t[1], c[2] - b.t[2]];
                [
                    z[1] * d[2] - z[2] * d[1],
                    z[2] * d[0] - z[0] * d[2],
                    z[0] * d[1] - z[1] * d[0],
                ]
            }
        }
    };
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let mut row = [0.0f64; NV];
    for t in terms {
        let sa = &model.spheres[t.a as usize];
        for k in 0..n {
            // d(depth)/dq = −d(distance)/dq.
            let mut v = -dot(t.normal, motion(k, sa.link, centers[t.a as usize]));
            if let Some(b) = t.b {
                let sb = &model.spheres[b as usize];
                v += dot(t.normal, motion(k, sb.link, centers[b as usize]));
            }
            row[k] = v;
        }
        // The step solves (a + λ…)·step = g for the residual's decrease: g = −Jᵀr
        // in lm_in_place's sign convention (g = Jᵀe with e = target − current).
        for i in 0..n {
            g[i] -= row[i] * t.depth;
            for j in 0..n {
                a[i * n + j] += row[i] * row[j];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::builtin;

    fn puma() -> FreeChain {
        builtin("puma560").unwrap().reduce(&[]).unwrap()
    }

    fn lm(iters: usize) -> LmOptions {
        LmOptions {
            max_iter: iters,
            tol: Tolerance::Pose {
                pos: 1e-10,
                rot: 1e-10,
            },
            clamp: true,
            ..LmOptions::default()
        }
    }

    #[test]
    fn the_lm_converges_quadratically_from_a_near_start() {
        let chain = puma();
        let q = [0.3, -0.5, 0.2, 0.1, 0.4, -0.2];
        let target = chain.fk(&q);
        let mut x: Vec<f64> = q.iter().map(|v| v + 0.05).collect();
        let st = lm_in_place(&chain, &target, &mut x, &lm(20));
        assert!(st.converged, "{st:?}");
        assert!(st.iterations <= 8, "{st:?}");
        assert!(st.pos_err < 1e-10 && st.rot_err < 1e-10);
    }

    #[test]
    fn every_iterate_stays_inside_the_limits() {
        let chain = puma();
        // A target only reachable with joint 2 beyond its upper limit: the LM holds
        // it there and returns its best attempt inside the limits.
        let hi = chain.joint(1).limits[1];
        let full = builtin("puma560").unwrap();
        let mut q = vec![0.2, hi + 0.3, -0.4, 0.1, 0.3, 0.2];
        let target = full.fk(&q);
        q[1] = hi - 0.1;
        let st = lm_in_place(&chain, &target, &mut q, &lm(50));
        assert!(chain.within_limits(&q), "{q:?}");
        assert!(!st.converged);
    }

    #[test]
    fn toward_moves_a_redundant_solution_nearer_the_reference() {
        let chain = builtin("panda").unwrap().reduce(&[]).unwrap();
        let q = [0.2, 0.3, -0.1, -1.5, 0.2, 1.4, 0.5];
        let target = chain.fk(&q);
        let r: Vec<f64> = q
            .iter()
            .enumerate()
            .map(|(k, v)| v + 0.15 * (k as f64 - 3.0) / 3.0)
            .collect();
        let mut x = q.to_vec();
        let opt = LmOptions {
            max_iter: 20,
            tol: Tolerance::Pose {
                pos: 1e-5,
                rot: 1e-4,
            },
            clamp: true,
            ..LmOptions::default()
        };
        let st = toward_in_place(&chain, &target, &mut x, &r, &opt, 16).unwrap();
        assert!(st.converged);
        assert!(euclidean(&x, &r) < euclidean(&q, &r) - 1e-3);
    }
}
