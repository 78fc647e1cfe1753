//! The memetic colony's local search, in f32: the CPU twin of `local_search` in
//! `shaders/walk.wgsl`. A few Levenberg–Marquardt steps on the 6-vector error
//! (position and rotation vector), the geometric Jacobian from the same FK pass, the
//! n×n normal equations solved by Cholesky in registers, joint limits by projection
//! with one pass of an active set, and a trust region per joint.
//!
//! Written for `L` ants side by side, every quantity an `[f32; L]` and every
//! operation a loop over the lanes, so that the compiler turns it into vector
//! instructions at the default target (SSE2 on x86-64: 4 lanes of f32) without
//! giving up a portable build; control flow that differs between ants (accept or
//! reject a step, stop once converged) is a per-lane select. The one-lane case is
//! the scalar search, and every lane is bit-identical to it.

use super::encoding::VarCodec32;
use super::spec::{AntScore, WalkSpec};
use crate::math::Iso32;
use crate::robot::JointKind;
use crate::robot::MAX_VARS;

#[inline(always)]
fn tri(i: usize, j: usize) -> usize {
    i * (i + 1) / 2 + j
}

/// A rigid transform per lane: `m[i][j][l]`.
#[derive(Clone, Copy)]
struct IsoL<const L: usize> {
    m: [[[f32; L]; 4]; 3],
}

impl<const L: usize> IsoL<L> {
    #[inline(always)]
    fn splat(t: &Iso32) -> Self {
        let mut m = [[[0.0; L]; 4]; 3];
        for i in 0..3 {
            for j in 0..4 {
                m[i][j] = [t.m[i][j]; L];
            }
        }
        IsoL { m }
    }

    /// `self · b` with `b` the same for every lane, in the operation order of
    /// [`Iso32::mul`].
    #[inline(always)]
    fn mul(&self, b: &Iso32) -> Self {
        let a = &self.m;
        let b = &b.m;
        let mut m = [[[0.0; L]; 4]; 3];
        for i in 0..3 {
            for j in 0..4 {
                for l in 0..L {
                    m[i][j][l] = a[i][0][l] * b[0][j] + a[i][1][l] * b[1][j] + a[i][2][l] * b[2][j];
                }
            }
            for l in 0..L {
                m[i][3][l] += a[i][3][l];
            }
        }
        IsoL { m }
    }

    /// Sets lane `l` to `t`.
    #[inline(always)]
    fn set_lane(&mut self, l: usize, t: &Iso32) {
        for i in 0..3 {
            for j in 0..4 {
                self.m[i][j][l] = t.m[i][j];
            }
        }
    }

    #[inline(always)]
    fn lane(&self, l: usize) -> Iso32 {
        let mut m = [[0.0f32; 4]; 3];
        for i in 0..3 {
            for j in 0..4 {
                m[i][j] = self.m[i][j][l];
            }
        }
        Iso32 { m }
    }
}

/// [`crate::math::sincos_f32`] per lane, with the quadrant chosen by selects; the
/// values are bit-identical to it.
#[inline(always)]
fn sincos_l<const L: usize>(x: &[f32; L]) -> ([f32; L], [f32; L]) {
    const TWO_OVER_PI: f32 = std::f32::consts::FRAC_2_PI;
    const P1: f32 = 1.570_312_5;
    const P2: f32 = 4.837_513e-4;
    const P3: f32 = 7.549_79e-8;
    const MAGIC: f32 = 12_582_912.0;
    let mut so = [0.0; L];
    let mut co = [0.0; L];
    for l in 0..L {
        let x = x[l];
        let k = (x * TWO_OVER_PI + MAGIC) - MAGIC;
        let r = ((x - k * P1) - k * P2) - k * P3;
        let z = r * r;
        let s = ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1) * z * r + r;
        let c =
            ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2) * z * z - 0.5 * z + 1.0;
        let q = (k as i32) & 3;
        let (a, b) = if q & 1 == 0 { (s, c) } else { (c, s) };
        so[l] = if q & 2 == 0 { a } else { -a };
        co[l] = if (q + 1) & 2 == 0 { b } else { -b };
    }
    (so, co)
}

/// [`super::objective::residual32`] per lane, each lane against its own target.
#[inline(always)]
fn residual_l<const L: usize>(t: &IsoL<L>, target: &IsoL<L>) -> [[f32; L]; 6] {
    let (a, b) = (&t.m, &target.m);
    let mut e = [[0.0; L]; 6];
    for l in 0..L {
        let mut w = [0.0f32; 3];
        let mut tr = 0.0f32;
        for c in 0..3 {
            w[0] += a[1][c][l] * b[2][c][l] - a[2][c][l] * b[1][c][l];
            w[1] += a[2][c][l] * b[0][c][l] - a[0][c][l] * b[2][c][l];
            w[2] += a[0][c][l] * b[1][c][l] - a[1][c][l] * b[0][c][l];
            tr += a[0][c][l] * b[0][c][l] + a[1][c][l] * b[1][c][l] + a[2][c][l] * b[2][c][l];
        }
        let sin = 0.5 * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        let angle = super::objective::atan2_pos32(sin, 0.5 * (tr - 1.0));
        let k = if sin > 1e-7 { 0.5 * angle / sin } else { 0.5 };
        e[0][l] = b[0][3][l] - a[0][3][l];
        e[1][l] = b[1][3][l] - a[1][3][l];
        e[2][l] = b[2][3][l] - a[2][3][l];
        e[3][l] = k * w[0];
        e[4][l] = k * w[1];
        e[5][l] = k * w[2];
    }
    e
}

/// [`super::objective::masked32`] per lane, in place.
#[inline(always)]
fn masked_l<const L: usize>(target: &IsoL<L>, v: &mut [[f32; L]; 6], mask: &[f32; 6]) {
    let r = &target.m;
    for l in 0..L {
        let mut o = [0.0f32; 6];
        for b in 0..2 {
            for j in 0..3 {
                o[3 * b + j] = (r[0][j][l] * v[3 * b][l]
                    + r[1][j][l] * v[3 * b + 1][l]
                    + r[2][j][l] * v[3 * b + 2][l])
                    * mask[3 * b + j];
            }
        }
        for i in 0..6 {
            v[i][l] = o[i];
        }
    }
}

/// The Gauss–Newton system at `x` (`x[k][l]`): squared error, `JᵀJ` (packed lower
/// triangle) and `Jᵀe`, with the geometric Jacobian from the same FK pass; returns
/// the tool poses (the shader's `lm_system`).
#[inline(always)]
fn lm_system<const N: usize, const T: usize, const L: usize>(
    spec: &WalkSpec,
    target: &IsoL<L>,
    x: &[[f32; L]; N],
    a: &mut [[f32; L]; T],
    g: &mut [[f32; L]; N],
) -> ([f32; L], IsoL<L>) {
    let kinds: &[JointKind; N] = spec.kinds[..N].try_into().expect("N joints");
    let fixed = &spec.fixed32[..=N];
    let mut z = [[[0.0f32; L]; 3]; N];
    let mut p = [[[0.0f32; L]; 3]; N];
    let mut t = IsoL::<L>::splat(&fixed[0]);
    // With a world in the kernel: the penalty's rows, per lane.
    let world = spec.world.as_deref();
    let mut pen = world.map(|_| [super::world::PenaltyRows::ZERO; L]);
    // With self pairs: the frame after every variable's motion.
    let mut frames = world.filter(|w| !w.links.is_empty()).map(|_| [t; N]);
    for k in 0..N {
        for i in 0..3 {
            z[k][i] = t.m[i][2];
            p[k][i] = t.m[i][3];
        }
        match kinds[k] {
            JointKind::Revolute => {
                let (s, c) = sincos_l(&x[k]);
                for i in 0..3 {
                    for l in 0..L {
                        let u = t.m[i][0][l];
                        let v = t.m[i][1][l];
                        t.m[i][0][l] = c[l] * u + s[l] * v;
                        t.m[i][1][l] = c[l] * v - s[l] * u;
                    }
                }
            }
            JointKind::Prismatic => {
                for i in 0..3 {
                    for l in 0..L {
                        t.m[i][3][l] += x[k][l] * t.m[i][2][l];
                    }
                }
            }
        }
        if let (Some(w), Some(pen)) = (world, pen.as_mut()) {
            world_rows_l(w, k, kinds, &t, &z, &p, pen);
        }
        if let Some(f) = frames.as_mut() {
            f[k] = t;
        }
        t = t.mul(&fixed[k + 1]);
    }
    if let (Some(w), Some(pen), Some(f)) = (world, pen.as_mut(), frames.as_ref()) {
        pair_rows_l(w, kinds, f, &z, &p, pen);
    }
    let mut e = residual_l(&t, target);
    let mut jac = jacobian_l(kinds, &t, &z, &p);
    if let Some(m) = &spec.mask {
        // A partial pose: the error and every column in the target's frame, the
        // free components zeroed (`masked32` per lane).
        masked_l(target, &mut e, m);
        for c in jac.iter_mut() {
            masked_l(target, c, m);
        }
        if let Some(k) = super::objective::swing_axis32(m) {
            for l in 0..L {
                let w = super::objective::swing32(&t.lane(l), &target.lane(l), k);
                for j in 0..3 {
                    e[3 + j][l] = w[j] * m[3 + j];
                }
            }
        }
    }
    let dot = |u: &[[f32; L]; 6], v: &[[f32; L]; 6]| {
        let mut s = [0.0f32; L];
        for l in 0..L {
            s[l] = u[0][l] * v[0][l]
                + u[1][l] * v[1][l]
                + u[2][l] * v[2][l]
                + u[3][l] * v[3][l]
                + u[4][l] * v[4][l]
                + u[5][l] * v[5][l];
        }
        s
    };
    for i in 0..N {
        g[i] = dot(&jac[i], &e);
        for j in 0..=i {
            a[tri(i, j)] = dot(&jac[i], &jac[j]);
        }
    }
    let mut cost = dot(&e, &e);
    if let Some(pen) = &pen {
        add_penalty(pen, a, g, &mut cost);
    }
    (cost, t)
}

/// The geometric Jacobian per lane from the joints' axes `z` and origins `p` and the
/// tool pose `t` (the shader's columns in `lm_system`).
#[inline(always)]
fn jacobian_l<const N: usize, const L: usize>(
    kinds: &[JointKind; N],
    t: &IsoL<L>,
    z: &[[[f32; L]; 3]; N],
    p: &[[[f32; L]; 3]; N],
) -> [[[f32; L]; 6]; N] {
    let mut jac = [[[0.0f32; L]; 6]; N];
    for k in 0..N {
        let zk = &z[k];
        match kinds[k] {
            JointKind::Revolute => {
                for l in 0..L {
                    let d = [
                        t.m[0][3][l] - p[k][0][l],
                        t.m[1][3][l] - p[k][1][l],
                        t.m[2][3][l] - p[k][2][l],
                    ];
                    jac[k][0][l] = zk[1][l] * d[2] - zk[2][l] * d[1];
                    jac[k][1][l] = zk[2][l] * d[0] - zk[0][l] * d[2];
                    jac[k][2][l] = zk[0][l] * d[1] - zk[1][l] * d[0];
                    jac[k][3][l] = zk[0][l];
                    jac[k][4][l] = zk[1][l];
                    jac[k][5][l] = zk[2][l];
                }
            }
            JointKind::Prismatic => {
                jac[k][..3].copy_from_slice(zk);
            }
        }
    }
    jac
}

/// The world's rows of variable `k` (frame `t` after its motion) for every lane.
#[inline(always)]
fn world_rows_l<const N: usize, const L: usize>(
    w: &super::spec::KernelWorld,
    k: usize,
    kinds: &[JointKind; N],
    t: &IsoL<L>,
    z: &[[[f32; L]; 3]; N],
    p: &[[[f32; L]; 3]; N],
    pen: &mut [super::world::PenaltyRows; L],
) {
    for (l, r) in pen.iter_mut().enumerate() {
        r.add(
            w,
            k,
            &t.lane(l),
            |v| [z[v][0][l], z[v][1][l], z[v][2][l]],
            |v| [p[v][0][l], p[v][1][l], p[v][2][l]],
            |v| kinds[v] == JointKind::Revolute,
        );
    }
}

/// The self pairs' rows for every lane, from the frames `f[k]` after each motion.
#[inline(always)]
fn pair_rows_l<const N: usize, const L: usize>(
    w: &super::spec::KernelWorld,
    kinds: &[JointKind; N],
    f: &[IsoL<L>; N],
    z: &[[[f32; L]; 3]; N],
    p: &[[[f32; L]; 3]; N],
    pen: &mut [super::world::PenaltyRows; L],
) {
    for (l, r) in pen.iter_mut().enumerate() {
        r.add_pairs(
            w,
            |k| f[k].lane(l),
            |v| [z[v][0][l], z[v][1][l], z[v][2][l]],
            |v| [p[v][0][l], p[v][1][l], p[v][2][l]],
            |v| kinds[v] == JointKind::Revolute,
        );
    }
}

/// Adds each lane's penalty rows to its system and cost.
#[inline(always)]
fn add_penalty<const N: usize, const T: usize, const L: usize>(
    pen: &[super::world::PenaltyRows; L],
    a: &mut [[f32; L]; T],
    g: &mut [[f32; L]; N],
    cost: &mut [f32; L],
) {
    for (l, r) in pen.iter().enumerate() {
        for i in 0..N {
            g[i][l] += r.g[i];
            for j in 0..=i {
                a[tri(i, j)][l] += r.a[tri(i, j)];
            }
        }
        cost[l] += r.cost;
    }
}

/// Solves `(A + λ·(I + diag A))·δ = g` per lane by Cholesky on the packed lower
/// triangle (the shader's `lm_solve`).
#[inline(always)]
fn lm_solve<const N: usize, const T: usize, const L: usize>(
    a: &[[f32; L]; T],
    g: &[[f32; L]; N],
    lambda: &[f32; L],
) -> [[f32; L]; N] {
    let mut c = [[0.0f32; L]; T];
    for i in 0..N {
        for j in 0..=i {
            let mut s = a[tri(i, j)];
            for k in 0..j {
                for l in 0..L {
                    s[l] -= c[tri(i, k)][l] * c[tri(j, k)][l];
                }
            }
            if i == j {
                for l in 0..L {
                    s[l] += lambda[l] * (1.0 + a[tri(i, i)][l]);
                    c[tri(i, i)][l] = s[l].max(1e-20).sqrt();
                }
            } else {
                for l in 0..L {
                    c[tri(i, j)][l] = s[l] / c[tri(j, j)][l];
                }
            }
        }
    }
    let mut y = [[0.0f32; L]; N];
    for i in 0..N {
        let mut s = g[i];
        for k in 0..i {
            for l in 0..L {
                s[l] -= c[tri(i, k)][l] * y[k][l];
            }
        }
        for l in 0..L {
            y[i][l] = s[l] / c[tri(i, i)][l];
        }
    }
    for i in (0..N).rev() {
        let mut s = y[i];
        for k in i + 1..N {
            for l in 0..L {
                s[l] -= c[tri(k, i)][l] * y[k][l];
            }
        }
        for l in 0..L {
            y[i][l] = s[l] / c[tri(i, i)][l];
        }
    }
    y
}

/// Where a lane pool gets its ants and reports them: ants are handed out one at a
/// time (`next`: an id, the start point and the target), and every ant's final point
/// and score come back through `done`, in the order the ants finish.
pub trait Ants {
    /// The next ant to search from, or `None` when there is none left.
    fn next(&mut self) -> Option<(u32, [f32; MAX_VARS], Iso32)>;
    /// Ant `id` finished at `x` (the free joints) with score `score`.
    fn done(&mut self, id: u32, x: &[f32], score: AntScore);
}

/// The local search of ants on `L` lanes: every lane runs one ant's search at a
/// time and takes the next ant from `ants` as soon as its own is finished, so the
/// lanes stay busy whatever the ants' step counts. An ant's search: its start point
/// clamped into the limits, then up to `spec.local_steps` Levenberg–Marquardt steps
/// in f32; a trial point is projected onto the limits and kept only when it lowers
/// the squared error (then λ ÷ 5, else λ × 5). It ends once the squared error is
/// below `spec.ls_done` (a hit), after `local_steps` steps, or when it stalls: after
/// s ≥ 2 steps its squared error is above `spec.ls_stall` times that of two steps
/// before while still above 10⁶·`ls_done` (a basin the search does not leave).
/// Every lane computes exactly what a one-lane pool computes for the same ant.
pub fn search_pool<const L: usize>(spec: &WalkSpec, ants: &mut impl Ants) {
    // Monomorphised per joint count N (with T = N(N+1)/2 entries of the packed
    // matrices), so that the loops unroll and the arrays have their exact sizes.
    macro_rules! by_n {
        ($($n:literal $t:literal),*) => {
            match spec.n() {
                $($n => pool::<$n, $t, L, _>(spec, ants),)*
                n => panic!("local search over {n} joints (at most {MAX_VARS})"),
            }
        };
    }
    by_n!(1 1, 2 3, 3 6, 4 10, 5 15, 6 21, 7 28, 8 36, 9 45, 10 55, 11 66, 12 78, 13 91, 14 105,
        15 120, 16 136)
}

/// The local search of the `L` ants of `xs` against one target (a pool of exactly
/// these ants): leaves each ant's final point in `xs[l][..n]` and returns its score.
pub fn local_search<const L: usize>(
    spec: &WalkSpec,
    target: &Iso32,
    xs: &mut [[f32; MAX_VARS]; L],
) -> [AntScore; L] {
    struct Fixed<'a, const L: usize> {
        xs: &'a mut [[f32; MAX_VARS]; L],
        target: Iso32,
        next: usize,
        out: [AntScore; L],
    }
    impl<const L: usize> Ants for Fixed<'_, L> {
        fn next(&mut self) -> Option<(u32, [f32; MAX_VARS], Iso32)> {
            let a = self.next;
            (a < L).then(|| {
                self.next += 1;
                (a as u32, self.xs[a], self.target)
            })
        }
        fn done(&mut self, id: u32, x: &[f32], score: AntScore) {
            self.xs[id as usize][..x.len()].copy_from_slice(x);
            self.out[id as usize] = score;
        }
    }
    let mut f = Fixed {
        xs,
        target: *target,
        next: 0,
        out: [AntScore::default(); L],
    };
    search_pool::<L>(spec, &mut f);
    f.out
}

#[inline(never)]
fn pool<const N: usize, const T: usize, const L: usize, A: Ants>(spec: &WalkSpec, ants: &mut A) {
    pool_body::<N, T, L, A>(spec, ants)
}

/// [`search_pool`] on 8 lanes compiled for AVX2 (one 256-bit register a lane
/// vector) where `wide` and [`wide_lanes`] allow it, else on 4 lanes at the default
/// target (SSE2 on x86-64). AVX2 without FMA: the same IEEE operations in the same
/// order, so the results are bit-identical to the 4-lane pool's (an ant's search
/// does not depend on the lanes beside it, nor, with lazy ants, on which ants are in
/// flight).
pub fn search_pool_wide(spec: &WalkSpec, ants: &mut impl Ants, wide: bool) {
    #[cfg(target_arch = "x86_64")]
    if wide && wide_lanes() {
        // SAFETY: `wide_lanes` found AVX2 on this processor at run time, which is
        // all `search_pool_avx2` is compiled to assume.
        #[allow(unsafe_code)]
        unsafe {
            search_pool_avx2(spec, ants)
        };
        return;
    }
    let _ = wide;
    search_pool::<4>(spec, ants)
}

/// Whether [`search_pool_wide`] can take the AVX2 pool: an x86-64 processor with
/// AVX2, and `ANTIK_NO_AVX2` not set (a switch for measuring one against the other).
pub fn wide_lanes() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        *ON.get_or_init(|| {
            std::arch::is_x86_feature_detected!("avx2")
                && std::env::var_os("ANTIK_NO_AVX2").is_none()
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn search_pool_avx2(spec: &WalkSpec, ants: &mut impl Ants) {
    macro_rules! by_n {
        ($($n:literal $t:literal),*) => {
            match spec.n() {
                $($n => pool_avx2::<$n, $t, _>(spec, ants),)*
                n => panic!("local search over {n} joints (at most {MAX_VARS})"),
            }
        };
    }
    by_n!(1 1, 2 3, 3 6, 4 10, 5 15, 6 21, 7 28, 8 36, 9 45, 10 55, 11 66, 12 78, 13 91, 14 105,
        15 120, 16 136)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn pool_avx2<const N: usize, const T: usize, A: Ants>(spec: &WalkSpec, ants: &mut A) {
    pool_body::<N, T, 8, A>(spec, ants)
}

/// The lane pool's state: per lane the current point, its normal equations and tool
/// pose, the trial's, and the bookkeeping of the lane's ant.
struct Pool<const N: usize, const T: usize, const L: usize> {
    x: [[f32; L]; N],
    a: [[f32; L]; T],
    g: [[f32; L]; N],
    cost: [f32; L],
    tool: IsoL<L>,
    target: IsoL<L>,
    at: [[f32; L]; T],
    gt: [[f32; L]; N],
    xt: [[f32; L]; N],
    lambda: [f32; L],
    /// The lane's ant, whether its point is fresh (`xt` holds its start, not yet
    /// evaluated), its steps, and its squared error one and two steps before.
    id: [u32; L],
    live: [bool; L],
    fresh: [bool; L],
    steps: [u32; L],
    h1: [f32; L],
    h2: [f32; L],
}

impl<const N: usize, const T: usize, const L: usize> Pool<N, T, L> {
    #[inline(always)]
    fn new(spec: &WalkSpec) -> Self {
        let tool = IsoL::<L> {
            m: [[[0.0; L]; 4]; 3],
        };
        Pool {
            x: [[0.0f32; L]; N],
            a: [[0.0f32; L]; T],
            g: [[0.0f32; L]; N],
            cost: [0.0f32; L],
            tool,
            target: tool,
            at: [[0.0f32; L]; T],
            gt: [[0.0f32; L]; N],
            xt: [[0.0f32; L]; N],
            lambda: [spec.lambda; L],
            id: [0u32; L],
            live: [false; L],
            fresh: [false; L],
            steps: [0u32; L],
            h1: [f32::MAX; L],
            h2: [f32::MAX; L],
        }
    }

    /// Hands lane `l` the next ant (its start clamped into the limits), or retires
    /// the lane when there is none.
    #[inline(always)]
    fn load<A: Ants>(&mut self, vars: &[VarCodec32], ants: &mut A, l: usize) {
        match ants.next() {
            Some((i, x0, t)) => {
                for k in 0..N {
                    self.xt[k][l] = x0[k].max(vars[k].lim_lo).min(vars[k].lim_hi);
                }
                self.target.set_lane(l, &t);
                self.id[l] = i;
                self.live[l] = true;
                self.fresh[l] = true;
            }
            None => self.live[l] = false,
        }
    }

    /// The trial point `xt` of every lane whose point has been evaluated: the damped
    /// Gauss–Newton step, with the joints at a limit that it pushes outward held (one
    /// pass of an active set), shortened to the trust region, clamped into the limits.
    #[inline(always)]
    fn trial(&mut self, vars: &[VarCodec32]) {
        let stepping: [bool; L] = std::array::from_fn(|l| self.live[l] && !self.fresh[l]);
        if !stepping.contains(&true) {
            return;
        }
        let (x, a, g) = (&self.x, &self.a, &self.g);
        let mut step = lm_solve(a, g, &self.lambda);
        let mut blocked = [[false; L]; N];
        let mut any = [false; L];
        for k in 0..N {
            for l in 0..L {
                let d = step[k][l];
                blocked[k][l] = (x[k][l] <= vars[k].lim_lo && d < 0.0)
                    || (x[k][l] >= vars[k].lim_hi && d > 0.0);
                any[l] |= blocked[k][l] && stepping[l];
            }
        }
        if any.contains(&true) {
            let (mut ah, mut gh) = (*a, *g);
            for k in 0..N {
                for l in 0..L {
                    if blocked[k][l] {
                        for j in 0..N {
                            ah[if j <= k { tri(k, j) } else { tri(j, k) }][l] = 0.0;
                        }
                        ah[tri(k, k)][l] = 1.0;
                        gh[k][l] = 0.0;
                    }
                }
            }
            let held = lm_solve(&ah, &gh, &self.lambda);
            for k in 0..N {
                for l in 0..L {
                    if any[l] {
                        step[k][l] = held[k][l];
                    }
                }
            }
        }
        // A trust region: the whole step is shortened so that no joint moves more
        // than its `max_step` (0.7 rad, or a fifth of a prismatic joint's range).
        let mut over = [1.0f32; L];
        for k in 0..N {
            for l in 0..L {
                over[l] = over[l].max(step[k][l].abs() / vars[k].max_step);
            }
        }
        for k in 0..N {
            for l in 0..L {
                if stepping[l] {
                    let shrink = 1.0 / over[l];
                    // max then min, as WGSL's clamp (no panic on a NaN bound).
                    self.xt[k][l] = (x[k][l] + step[k][l] * shrink)
                        .max(vars[k].lim_lo)
                        .min(vars[k].lim_hi);
                }
            }
        }
    }

    /// Lane `l` after its trial was evaluated (cost `ct`, tool pose `tt`): a fresh
    /// point is taken as it is, a trial only when it is better (the damping adapts);
    /// returns whether the lane's search is over (a hit, its steps spent, or stalled:
    /// after two steps or more its squared error above `ls_stall` times that of two
    /// steps before while far from the goal, above `floor`).
    #[inline(always)]
    fn settle(&mut self, spec: &WalkSpec, l: usize, ct: f32, tt: &IsoL<L>, floor: f32) -> bool {
        let accept = self.fresh[l] || ct < self.cost[l];
        if self.fresh[l] {
            self.lambda[l] = spec.lambda;
            self.steps[l] = 0;
            self.h1[l] = f32::MAX;
            self.h2[l] = f32::MAX;
            self.fresh[l] = false;
        } else {
            self.steps[l] += 1;
            self.lambda[l] = if accept {
                (self.lambda[l] * 0.2).max(1e-7)
            } else {
                (self.lambda[l] * 5.0).min(1e7)
            };
        }
        if accept {
            self.cost[l] = ct;
            for k in 0..N {
                self.x[k][l] = self.xt[k][l];
                self.g[k][l] = self.gt[k][l];
            }
            for i in 0..T {
                self.a[i][l] = self.at[i][l];
            }
            for i in 0..3 {
                for j in 0..4 {
                    self.tool.m[i][j][l] = tt.m[i][j][l];
                }
            }
        }
        let c = self.cost[l];
        let stalled = spec.ls_stall > 0.0
            && self.steps[l] >= 2
            && c > spec.ls_stall * self.h2[l]
            && c > floor;
        self.h2[l] = self.h1[l];
        self.h1[l] = c;
        c < spec.ls_done || self.steps[l] >= spec.local_steps || stalled
    }
}

#[inline(always)]
fn pool_body<const N: usize, const T: usize, const L: usize, A: Ants>(
    spec: &WalkSpec,
    ants: &mut A,
) {
    let vars = &spec.vars[..N];
    let n = N as u32;
    let floor = 1e6f32 * spec.ls_done;
    let mut p = Pool::<N, T, L>::new(spec);
    for l in 0..L {
        p.load(vars, ants, l);
    }
    let mut out = [0.0f32; MAX_VARS];
    while p.live.contains(&true) {
        p.trial(vars);
        let (ct, tt) = lm_system(spec, &p.target, &p.xt, &mut p.at, &mut p.gt);
        for l in 0..L {
            if !p.live[l] || !p.settle(spec, l, ct[l], &tt, floor) {
                continue;
            }
            for k in 0..N {
                out[k] = p.x[k][l];
            }
            let score =
                super::objective::score(&p.tool.lane(l), &p.target.lane(l), n, spec.mask.as_ref());
            let score = super::world::with_world(spec, &out[..N], n, score);
            ants.done(p.id[l], &out[..N], score);
            p.load(vars, ants, l);
        }
    }
}
