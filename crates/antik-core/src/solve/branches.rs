//! Every branch of a pose (`--solutions all` on a non-redundant arm): f64
//! Levenberg–Marquardt runs without limits from structured hops and random starts,
//! every converged run polished to the solver's floor, so that a branch is one point
//! rather than a tolerance tube; two polished points within [`SolveOptions::distinct`]
//! are one branch. Branches outside the joint limits are kept while searching (a hop
//! from one may land on an in-limit branch, and they count towards the known
//! branch count of the arm's structure, the stopping rule), and dropped from the
//! answer.
//!
//! The hops from every new branch: each revolute joint turned by π; each revolute
//! joint mirrored through zero (`q → −q`, the elbow's mirror where zero is the
//! stretched arm); a spherical wrist's flip (`q₄ + π, −q₅, q₆ + π`). Random starts
//! follow once the hops are spent, until the structure's branch count is reached
//! (8 for a 6R arm with a spherical wrist or three parallel axes, 16 for a general
//! 6R) or `patience` random starts in a row find nothing new. Without a closed
//! form, as many starts again then run while no branch inside the limits is known
//! (kept inside them) or the count is odd (a 6R pose's real branches come in pairs
//! but at a singularity).

use crate::math::Iso;
use crate::pose_error::Tolerance;
use crate::robot::{FreeChain, JointKind, MAX_VARS};
use crate::solve::analytic::{Analytic, axes_at, axis, meet, origin, parallel, through_one_point};
use crate::solve::lm::{LmOptions, LmStat, lm_in_place};
use crate::solve::options::SolveOptions;
use crate::solve::work::{Work, joint_within};
use glam::DVec3;
use std::f64::consts::PI;

/// The least merge distance of two polished branches (rad, joint space modulo 2π):
/// the scale at which branches are counted.
pub const MERGE: f64 = 1e-2;

/// A polished point whose errors exceed [`FLOOR`] lies in a tolerance tube near a
/// singularity; it joins a branch this near (rad).
pub const TUBE: f64 = 0.1;

/// Errors at or below this (robot units and rad) count as polished to the floor.
pub const FLOOR: f64 = 1e-9;

/// Whether errors count as polished to the floor ([`FLOOR`]).
fn exact_enough(pos_err: f64, rot_err: f64) -> bool {
    pos_err <= FLOOR && rot_err <= FLOOR
}

/// The merge rule: how near a known branch a polished point with these errors joins
/// it. Two points polished to the floor are one within `merge`; a point the polish
/// could not bring to the floor lies in a tolerance tube (near a singularity) and
/// joins a branch within [`TUBE`].
pub fn merge_radius(pos_err: f64, rot_err: f64, merge: f64) -> f64 {
    if exact_enough(pos_err, rot_err) {
        merge
    } else {
        TUBE.max(merge)
    }
}

/// The polish of a point that meets the pose to the floor: up to 30 f64 LM
/// iterations without limits (the result wrapped into them), to 1e-13.
pub fn exact_lm() -> LmOptions {
    LmOptions {
        max_iter: 30,
        tol: Tolerance::Pose {
            pos: 1e-13,
            rot: 1e-13,
        },
        clamp: false,
        ..LmOptions::default()
    }
}

/// A run this near a known branch after its first iterations is abandoned (rad).
const NEAR: f64 = 0.1;

/// The geometry the enumeration reads from the chain.
#[derive(Clone, Debug, PartialEq)]
pub struct Structure {
    /// Most real branches of a pose: 8 with a spherical wrist or three consecutive
    /// parallel axes, 16 for another 6R arm; `None` where not known.
    pub cap: Option<usize>,
    /// The first joint of a spherical wrist (three consecutive revolute axes through
    /// one point).
    pub wrist: Option<usize>,
    /// The first of three consecutive parallel revolute axes.
    pub parallel: Option<usize>,
    /// The arm's length scale: the farthest joint origin from the base at zero (the
    /// Jacobian's position rows are divided by it for `sigma_min`).
    pub scale: f64,
}

impl Structure {
    /// Reads the structure at the zero configuration (consecutive axes keep their
    /// relative placement whatever the joints).
    pub fn of(chain: &FreeChain) -> Structure {
        let n = chain.n();
        let rev = |k: usize| chain.joint(k).kind == JointKind::Revolute;
        let (o, h) = axes_at(chain, &[0.0; MAX_VARS]);
        // The arm's scale: the farthest joint origin from the base.
        let scale = o.iter().map(|p| p.length()).fold(1e-3, f64::max);
        let tol = 1e-9 * scale;
        let spherical = |j: usize| {
            j + 2 < n
                && (j..j + 3).all(rev)
                && through_one_point(&o[j..j + 3], &h[j..j + 3], tol).is_some()
        };
        let parallel = |j: usize| {
            j + 2 < n && (j..j + 3).all(rev) && (j + 1..j + 3).all(|k| parallel(h[j], h[k]))
        };
        let wrist = (0..n).rev().find(|&j| spherical(j));
        let parallel = (0..n).find(|&j| parallel(j));
        let cap = (n == 6).then(|| {
            if wrist.is_some() || parallel.is_some() {
                8
            } else {
                16
            }
        });
        Structure {
            cap,
            wrist,
            parallel,
            scale,
        }
    }
}

/// One branch found: its free joints (wrapped into the limits where a turn by 2π
/// can), its errors, and whether it lies inside the limits.
#[derive(Clone, Copy, Debug)]
pub struct Found {
    /// The free joints.
    pub x: [f64; MAX_VARS],
    /// Its errors and whether it converged.
    pub st: LmStat,
    /// Whether every joint lies inside its limits.
    pub inside: bool,
}

/// What one pose's enumeration found: its branches, in the order found, and the
/// best run that met no tolerance (for a pose without a branch).
#[derive(Clone, Debug, Default)]
pub struct Branches {
    /// The branches, in the order found.
    pub found: Vec<Found>,
    /// The best run that met no tolerance.
    pub best: Option<Found>,
}

/// The settings of one pose's enumeration.
pub struct Enumerate<'a> {
    /// The reduced chain.
    pub chain: &'a FreeChain,
    /// Its branch structure (the branch count, the hops that apply).
    pub structure: &'a Structure,
    /// A run from a start: up to 40 iterations, to the solve's tolerances.
    pub lm: LmOptions,
    /// The same kept inside the limits: the random starts of a search that found no
    /// branch inside the limits (an in-limit branch's basin without limits may be
    /// small).
    pub lm_inside: LmOptions,
    /// The polish of a converged run to the floor.
    pub exact: LmOptions,
    /// The solve's tolerances.
    pub tol: Tolerance,
    /// Two polished points this close (joint space, modulo 2π) are one branch.
    pub merge: f64,
    /// Random starts in a row without a new branch that end the search.
    pub patience: usize,
    /// Most random starts.
    pub starts: usize,
    /// The arm's closed form, where it has one ([`Analytic`]): its candidates, each
    /// polished, are the branches, and neither hops nor random starts run (unless
    /// none meets the pose: then the search looks for the best attempt).
    pub analytic: Option<Analytic>,
    /// The hops in the order tried: the wrist flip, the
    /// turns and mirrors of the first three joints, then the rest.
    pub order: Vec<usize>,
}

impl<'a> Enumerate<'a> {
    /// The enumeration of `chain`'s poses with the tolerances of `opts`.
    pub fn new(chain: &'a FreeChain, structure: &'a Structure, opts: &SolveOptions) -> Self {
        let tol = opts.tolerance();
        let lm = LmOptions {
            max_iter: 40,
            tol,
            clamp: false,
            ..LmOptions::default()
        };
        Enumerate {
            chain,
            structure,
            lm,
            lm_inside: LmOptions { clamp: true, ..lm },
            exact: exact_lm(),
            tol,
            merge: opts.distinct.max(MERGE),
            patience: opts.patience.max(1),
            starts: 4 * opts.patience.max(1),
            analytic: Analytic::of(chain),
            order: {
                let n = chain.n();
                let mut o = vec![2 * n];
                o.extend((0..n.min(3)).flat_map(|k| [k, n + k]));
                o.extend((3..n).flat_map(|k| [k, n + k]));
                o
            },
        }
    }

    /// Hop `k` from `x` into `out`: k < n turns revolute joint k by π, n ≤ k < 2n
    /// mirrors joint k − n through zero, k = 2n flips the spherical wrist; false where
    /// the hop does not apply.
    fn hop(&self, x: &[f64; MAX_VARS], k: usize, out: &mut [f64; MAX_VARS]) -> bool {
        let n = self.chain.n();
        let rev = |k: usize| self.chain.joint(k).kind == JointKind::Revolute;
        *out = *x;
        if k < n {
            if !rev(k) {
                return false;
            }
            out[k] += PI;
        } else if k < 2 * n {
            let j = k - n;
            if !rev(j) || x[j].abs() < 1e-3 {
                return false;
            }
            out[j] = -x[j];
        } else {
            let Some(j) = self.structure.wrist else {
                return false;
            };
            out[j] += PI;
            out[j + 1] = -x[j + 1];
            out[j + 2] += PI;
        }
        true
    }

    /// Whether the point `x` an LM run ended at, with errors `st`, meets the solve's
    /// tolerances: read from the run's errors where the whole pose is constrained
    /// (they are the pose's), else checked by FK.
    fn meets(&self, st: &LmStat, x: &[f64], target: &Iso) -> bool {
        match self.tol {
            Tolerance::Pose { pos, rot } => st.pos_err <= pos && st.rot_err <= rot,
            Tolerance::Axes(_) => self.tol.check(&self.chain.fk(x), target).2,
        }
    }

    /// Runs from `x`; the branch it reaches, polished, when it is new. A run that
    /// after a few iterations lies near a known branch is abandoned (it is heading
    /// there).
    fn run(
        &self,
        target: &Iso,
        lm: &LmOptions,
        x: &mut [f64; MAX_VARS],
        out: &mut Branches,
    ) -> (bool, usize) {
        let n = self.chain.n();
        let head = LmOptions { max_iter: 3, ..*lm };
        let mut st = lm_in_place(self.chain, target, &mut x[..n], &head);
        let mut iters = st.iterations;
        let mut met = self.meets(&st, &x[..n], target);
        if !met {
            if out
                .found
                .iter()
                .any(|f| joint_within(self.chain, &f.x[..n], &x[..n], NEAR))
            {
                return (false, iters);
            }
            st = lm_in_place(self.chain, target, &mut x[..n], lm);
            iters += st.iterations;
            met = self.meets(&st, &x[..n], target);
        }
        if !met {
            let e = st.pos_err * st.pos_err + st.rot_err * st.rot_err;
            if out
                .best
                .is_none_or(|b| e < b.st.pos_err.powi(2) + b.st.rot_err.powi(2))
            {
                out.best = Some(Found {
                    x: *x,
                    st,
                    inside: false,
                });
            }
            return (false, iters);
        }
        let (new, it) = self.polish(target, x, out);
        (new, iters + it)
    }

    /// Polishes `x`, which meets the pose, to the floor; kept when it is a new branch.
    fn polish(&self, target: &Iso, x: &mut [f64; MAX_VARS], out: &mut Branches) -> (bool, usize) {
        let n = self.chain.n();
        let mut iters = 0;
        let found = &mut out.found;
        let mut y = *x;
        let ex = lm_in_place(self.chain, target, &mut y[..n], &self.exact);
        iters += ex.iterations;
        let (pos_err, rot_err) = if self.meets(&ex, &y[..n], target) {
            *x = y;
            (ex.pos_err, ex.rot_err)
        } else {
            // The polish may stall short of a tolerance that the start met.
            let (pe, re, met) = self.tol.check(&self.chain.fk(&x[..n]), target);
            if !met {
                return (false, iters);
            }
            (pe, re)
        };
        let reach = merge_radius(pos_err, rot_err, self.merge);
        if found
            .iter()
            .any(|f| joint_within(self.chain, &f.x[..n], &x[..n], reach))
        {
            return (false, iters);
        }
        let inside = self.chain.within_limits(&x[..n]);
        found.push(Found {
            x: *x,
            st: LmStat {
                pos_err,
                rot_err,
                iterations: iters,
                converged: inside,
                collides: false,
            },
            inside,
        });
        (true, iters)
    }

    /// Every branch of `target` found, from `seed` first where given, then hops and
    /// random starts drawn from `rng`; LM iterations spent.
    pub fn all(
        &self,
        target: &Iso,
        seed: Option<&[f64; MAX_VARS]>,
        rng: &mut crate::math::SplitMix64,
        out: &mut Branches,
    ) -> usize {
        let n = self.chain.n();
        let cap = self.structure.cap.unwrap_or(usize::MAX);
        let mut iters = 0;
        if let Some(a) = &self.analytic {
            let mut cands = [[0.0; MAX_VARS]; 8];
            let m = a.candidates(target, &mut cands);
            for x in &mut cands[..m] {
                for v in &mut x[..n] {
                    *v -= std::f64::consts::TAU * (*v / std::f64::consts::TAU).round();
                }
                iters += self.polish(target, x, out).1;
            }
            if !out.found.is_empty() {
                return iters;
            }
        }
        if let Some(s) = seed {
            let mut x = *s;
            iters += self.run(target, &self.lm, &mut x, out).1;
        }
        let (mut next, mut barren, mut drawn, mut rescue) = (0, 0, 0, 0);
        while out.found.len() < cap {
            if next < out.found.len() {
                let base = out.found[next].x;
                next += 1;
                for &k in &self.order {
                    let mut x = [0.0; MAX_VARS];
                    if self.hop(&base, k, &mut x) {
                        iters += self.run(target, &self.lm, &mut x, out).1;
                        if out.found.len() >= cap {
                            break;
                        }
                    }
                }
                continue;
            }
            // Spent: the search ends, unless it found no branch inside the
            // limits (then up to as many starts again, kept inside the limits: an
            // in-limit branch's basin without limits may be small), or the count
            // is odd where the structure's is even (the real roots of a pose come
            // in pairs but at a singularity, so one is missing). Neither applies
            // where a closed form found nothing: the pose is out of reach.
            let spent = barren >= self.patience || drawn >= self.starts;
            let inside = out.found.iter().any(|f| f.inside);
            let odd = self.structure.cap.is_some_and(|c| c % 2 == 0) && out.found.len() % 2 == 1;
            let more = self.analytic.is_none() && (!inside || odd);
            if spent && (rescue >= self.starts || !more) {
                break;
            }
            let mut x = [0.0; MAX_VARS];
            for (k, v) in x[..n].iter_mut().enumerate() {
                let [lo, hi] = self.chain.joint(k).limits;
                let (lo, hi) = match self.chain.joint(k).kind {
                    JointKind::Revolute => (lo.max(-PI), hi.min(PI)),
                    JointKind::Prismatic => (lo, hi),
                };
                *v = rng.range(lo, hi);
            }
            let lm = if spent {
                rescue += 1;
                if inside { &self.lm } else { &self.lm_inside }
            } else {
                drawn += 1;
                &self.lm
            };
            let (new, it) = self.run(target, lm, &mut x, out);
            iters += it;
            barren = if new { 0 } else { barren + 1 };
        }
        iters
    }
}

/// Whether a solve takes the enumeration: every solution wanted of a chain with at
/// most six free joints, the whole pose constrained, no collision model, LM refinement.
pub fn applies(chain: &FreeChain, opts: &SolveOptions) -> bool {
    opts.solutions == crate::solve::ALL
        && opts.branch_search
        && chain.n() <= 6
        && opts.axes.is_none()
        && opts.collision.is_none()
        && opts.refine == crate::solve::Refine::Lm
}

/// Pose `p`'s work from its enumeration.
pub fn work(
    e: &Enumerate,
    target: &Iso,
    seed: Option<&[f64; MAX_VARS]>,
    row: u64,
    opts: &SolveOptions,
) -> Work {
    let mut rng = crate::math::SplitMix64(
        opts.seed ^ (row.wrapping_add(1)).wrapping_mul(0x9E37_79B9_7F4A_7C15),
    );
    let mut out = Branches::default();
    let iters = e.all(target, seed, &mut rng, &mut out);
    let mut w = Work::new();
    w.lm_iterations = iters;
    w.done = true;
    for f in &out.found {
        if f.inside {
            w.sols.push((f.x, f.st));
        }
    }
    if w.sols.is_empty() {
        // The best attempt (clamped into the limits by the choice, and polished
        // there by the final polish): an out-of-limit branch, else the best run.
        w.best = out.found.first().or(out.best.as_ref()).map(|f| {
            let mut x = f.x;
            let n = e.chain.n();
            e.chain.clamp_to_limits(&mut x[..n]);
            let (pos_err, rot_err, _) = e.tol.check(&e.chain.fk(&x[..n]), target);
            let st = LmStat {
                pos_err,
                rot_err,
                converged: false,
                ..f.st
            };
            (x, st)
        });
    }
    w
}

/// [`sigma_at`] at `x` (the tests' entry).
#[cfg(test)]
pub fn sigma_min(chain: &FreeChain, structure: &Structure, x: &[f64]) -> f64 {
    let mut fr = [Iso::IDENTITY; MAX_VARS];
    let tool = chain.frames_into(&x[..chain.n()], &mut fr);
    sigma_at(chain, structure, &fr, &tool)
}

/// A returned solution's [`crate::solve::BranchInfo`]: its label and `sigma_min`,
/// from one pass of FK.
pub fn info(chain: &FreeChain, structure: &Structure, x: &[f64]) -> crate::solve::BranchInfo {
    let mut fr = [Iso::IDENTITY; MAX_VARS];
    let tool = chain.frames_into(&x[..chain.n()], &mut fr);
    crate::solve::BranchInfo {
        label: label_at(chain, structure, &fr),
        sigma_min: sigma_at(chain, structure, &fr, &tool),
    }
}

/// The smallest singular value of the geometric Jacobian, from the joints' frames
/// (before their motions) and the tool pose, its position rows divided by the arm's
/// scale (so it is unitless): 0 at a singularity.
fn sigma_at(chain: &FreeChain, structure: &Structure, fr: &[Iso; MAX_VARS], tool: &Iso) -> f64 {
    let n = chain.n();
    let mut jac = [[0.0f64; 6]; MAX_VARS];
    crate::solve::lm::geometric_jacobian(chain, &fr[..n], tool, &mut jac[..n]);
    for c in &mut jac[..n] {
        for v in &mut c[..3] {
            *v /= structure.scale;
        }
    }
    // The least eigenvalue of the smaller Gram matrix (JᵀJ or JJᵀ).
    let m = n.min(6);
    let mut a = [[0.0f64; 6]; 6];
    for i in 0..m {
        for j in 0..=i {
            let v = if n <= 6 {
                (0..6).map(|r| jac[i][r] * jac[j][r]).sum()
            } else {
                (0..n).map(|k| jac[k][i] * jac[k][j]).sum()
            };
            a[i][j] = v;
            a[j][i] = v;
        }
    }
    crate::solve::eigen::least_eigenvalue(&a, m).max(0.0).sqrt()
}

/// [`label_at`] at `x` (the tests' entry).
#[cfg(test)]
pub fn label(chain: &FreeChain, structure: &Structure, x: &[f64]) -> crate::solve::Label {
    let mut fr = [Iso::IDENTITY; MAX_VARS];
    chain.frames_into(&x[..chain.n()], &mut fr);
    label_at(chain, structure, &fr)
}

/// A branch's label, from the joints' frames (before their motions): the signs of
/// its shoulder, elbow and wrist where the geometry defines them (a 6R arm; see the
/// README): the shoulder `+` when the
/// wrist centre (or, without a spherical wrist, the point where axes 5 and 6
/// meet) lies on the +(z₁ × z₂) side of the base axis; the elbow `+` (up) when, in
/// the plane perpendicular to axes 2 ∥ 3, the elbow lies above the line from the
/// shoulder to the wrist centre (or axis 4) along the base axis; the wrist `+`
/// when (z₄ × z₆) · z₅ > 0.
fn label_at(chain: &FreeChain, structure: &Structure, fr: &[Iso; MAX_VARS]) -> crate::solve::Label {
    let n = chain.n();
    let mut l = crate::solve::Label::default();
    if n != 6 || (0..6).any(|k| chain.joint(k).kind != JointKind::Revolute) {
        return l;
    }
    let o: [DVec3; 6] = std::array::from_fn(|k| origin(&fr[k]));
    let z: [DVec3; 6] = std::array::from_fn(|k| axis(&fr[k]));
    let sign = |v: f64| if v >= 0.0 { 1i8 } else { -1 };
    // The elbow's end: the wrist centre, else a point on axis 4; the shoulder's
    // point: one the target fixes (the wrist centre, or where axes 5 and 6 meet).
    let centre = meet(o[3], z[3], o[4], z[4], f64::INFINITY);
    let (wp, sp) = match (structure.wrist, centre) {
        (Some(3), Some(c)) => (c, c),
        _ => (
            o[3],
            meet(o[4], z[4], o[5], z[5], f64::INFINITY).unwrap_or(o[3]),
        ),
    };
    if z[0].dot(z[1]).abs() < 1.0 - 1e-9 {
        l.shoulder = Some(sign((sp - o[0]).dot(z[0].cross(z[1]))));
    }
    if z[1].dot(z[2]).abs() > 1.0 - 1e-9 {
        // In the arm's plane (perpendicular to the shoulder and elbow axes).
        let flat = |v: DVec3| v - z[1] * v.dot(z[1]);
        let line = flat(wp - o[1]);
        let len2 = line.dot(line).max(1e-300);
        let e = flat(o[2] - o[1]);
        let off = e - line * (e.dot(line) / len2);
        l.elbow = Some(sign(off.dot(z[0])));
    }
    l.wrist = Some(sign(z[3].cross(z[5]).dot(z[4])));
    l
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::SplitMix64;

    use crate::robot::builtin;
    use crate::robot::chain::random_q;

    fn setup(name: &str) -> (FreeChain, Structure, SolveOptions) {
        let chain = builtin(name).unwrap().reduce(&[]).unwrap();
        let s = Structure::of(&chain);
        (chain, s, SolveOptions::new().all_solutions())
    }

    #[test]
    fn the_numeric_search_ends_with_an_even_count_of_branches() {
        // The real branches of a general 6R pose come in pairs (but at a
        // singularity): an odd count means one is missing. Without the parity rule
        // 37 of these 1600 poses ended odd (10 with it).
        let held = builtin("panda").unwrap().reduce(&[(2, 0.3)]).unwrap();
        let s = Structure::of(&held);
        let e = Enumerate::new(&held, &s, &SolveOptions::new().all_solutions());
        let mut rng = SplitMix64(11);
        let mut odd = 0;
        for p in 0..1600 {
            let mut q = random_q(&held.chain, &mut rng);
            q[2] = 0.3;
            let t = held.fk(&held.free_of(&q));
            let mut out = Branches::default();
            e.all(&t, None, &mut SplitMix64(p), &mut out);
            assert!(
                out.found.iter().any(|f| f.inside),
                "pose {p}: no branch inside the limits"
            );
            odd += out.found.len() % 2;
        }
        assert!(odd <= 20, "{odd} of 1600 poses with an odd count");
    }

    #[test]
    fn the_structure_gives_the_known_branch_counts() {
        for (name, cap) in [
            ("puma560", Some(8)),
            ("ur5", Some(8)),
            ("irb140", Some(8)),
            ("panda", None),
        ] {
            assert_eq!(
                Structure::of(&builtin(name).unwrap().reduce(&[]).unwrap()).cap,
                cap,
                "{name}"
            );
        }
        let held = builtin("panda").unwrap().reduce(&[(2, 0.3)]).unwrap();
        let s = Structure::of(&held);
        assert_eq!(
            (s.cap, s.wrist),
            (Some(16), None),
            "the Panda with joint 3 held: a general 6R"
        );
    }

    #[test]
    fn the_branches_of_a_generic_pose_have_distinct_labels_and_are_exact() {
        for name in ["puma560", "irb140", "ur5", "kr5"] {
            let (chain, s, o) = setup(name);
            let e = Enumerate::new(&chain, &s, &o);
            let mut rng = SplitMix64(5);
            let mut full = 0;
            for p in 0..100 {
                let q = random_q(&chain.chain, &mut rng);
                let t = chain.fk(&q);
                let mut out = Branches::default();
                e.all(&t, None, &mut SplitMix64(p), &mut out);
                for f in &out.found {
                    assert!(
                        f.st.pos_err < 1e-10 && f.st.rot_err < 1e-10,
                        "{name}: {:?}",
                        f.st
                    );
                }
                if out.found.len() < 8
                    || out.found.iter().any(|f| sigma_min(&chain, &s, &f.x) < 0.05)
                {
                    continue;
                }
                full += 1;
                let mut labels: Vec<u8> = out
                    .found
                    .iter()
                    .map(|f| label(&chain, &s, &f.x[..6]).code().unwrap())
                    .collect();
                labels.sort_unstable();
                labels.dedup();
                assert_eq!(labels.len(), 8, "{name}, pose {p}: {labels:?}");
            }
            assert!(
                full > 30,
                "{name}: {full} poses with 8 branches away from singularities"
            );
        }
    }

    /// The least singular value by cyclic Jacobi on JᵀJ (the fallback alone): the
    /// reference of the fast path.
    fn sigma_jacobi(chain: &FreeChain, s: &Structure, x: &[f64]) -> f64 {
        let n = chain.n();
        let mut fr = [Iso::IDENTITY; MAX_VARS];
        let tool = chain.frames_into(&x[..n], &mut fr);
        let mut jac = [[0.0f64; 6]; MAX_VARS];
        crate::solve::lm::geometric_jacobian(chain, &fr[..n], &tool, &mut jac[..n]);
        let mut a = [[0.0f64; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                a[i][j] = (0..6)
                    .map(|r| {
                        let k = |c: &[f64; 6]| if r < 3 { c[r] / s.scale } else { c[r] };
                        k(&jac[i]) * k(&jac[j])
                    })
                    .sum();
            }
        }
        crate::solve::eigen::jacobi_least(a, 6).max(0.0).sqrt()
    }

    #[test]
    fn sigma_min_agrees_with_a_jacobi_eigensolve() {
        let held = builtin("panda").unwrap().reduce(&[(2, 0.3)]).unwrap();
        for chain in [setup("puma560").0, setup("ur5").0, held] {
            let s = Structure::of(&chain);
            let mut rng = SplitMix64(9);
            for _ in 0..300 {
                let q = random_q(&chain.chain, &mut rng);
                let x = chain.free_of(&q);
                let (a, b) = (sigma_min(&chain, &s, &x), sigma_jacobi(&chain, &s, &x));
                assert!((a - b).abs() <= 1e-6 * b + 1e-9, "{a} against {b}");
            }
        }
    }

    #[test]
    fn sigma_min_vanishes_at_a_wrist_singularity() {
        let (chain, s, _) = setup("puma560");
        let bent = sigma_min(&chain, &s, &[0.3, -0.5, 0.2, 0.1, 0.6, -0.2]);
        let straight = sigma_min(&chain, &s, &[0.3, -0.5, 0.2, 0.1, 0.0, -0.2]);
        assert!(bent > 1e-2 && straight < 1e-6, "{bent} {straight}");
    }
}
