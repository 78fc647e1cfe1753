//! Closed-form branches for the two 6R families most industrial arms belong to,
//! from the Paden–Kahan subproblems on the chain's product of exponentials (joint
//! axes `hₖ` through points `oₖ` at zero, tool pose `T₀` at zero; every revolute):
//!
//! - [`Family::SphericalWrist`]: axes 2 ∥ 3 and axes 4, 5, 6 through one point (the
//!   PUMA 560, the IRB 140, the KR 5): ≤ 2 shoulders (subproblem 4) × 2 elbows
//!   (subproblem 3) × 2 wrists (subproblem 2);
//! - [`Family::ThreeParallel`]: axes 2 ∥ 3 ∥ 4 and axes 5, 6 meeting (the UR
//!   arms): ≤ 2 shoulders (4) × 2 wrists (4) × 2 elbows (3).
//!
//! Each candidate is only a start: the enumeration polishes it in f64 and keeps it
//! only if it meets the pose, so a tangent case (a discriminant that rounding pushed
//! below zero is taken as zero) is harmless.

use crate::math::Iso;
use crate::robot::{FreeChain, JointKind, MAX_VARS};
use glam::{DMat3, DVec3};

/// A closed-form family of 6R arms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// Axes 2 ∥ 3, a spherical wrist at 4, 5, 6.
    SphericalWrist,
    /// Axes 2 ∥ 3 ∥ 4, axes 5 and 6 meeting.
    ThreeParallel,
}

/// The chain at zero as the subproblems read it.
#[derive(Clone, Debug, PartialEq)]
pub struct Analytic {
    /// Which family of 6R arms the closed form is for.
    pub family: Family,
    h: [DVec3; 6],
    o: [DVec3; 6],
    /// Tool rotation and position at zero.
    r0: DMat3,
    t0: DVec3,
    /// The wrist centre, or the point where axes 5 and 6 meet.
    c: DVec3,
}

fn v3(a: [f64; 3]) -> DVec3 {
    DVec3::from_array(a)
}

fn m3(r: &[[f64; 3]; 3]) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(r[0][0], r[1][0], r[2][0]),
        DVec3::new(r[0][1], r[1][1], r[2][1]),
        DVec3::new(r[0][2], r[1][2], r[2][2]),
    )
}

fn rot(k: DVec3, q: f64) -> DMat3 {
    DMat3::from_axis_angle(k, q)
}

/// The point nearest to both lines, `None` when they are parallel or miss by more
/// than `tol`.
pub fn meet(o1: DVec3, h1: DVec3, o2: DVec3, h2: DVec3, tol: f64) -> Option<DVec3> {
    let w = o1 - o2;
    let (b, d, e) = (h1.dot(h2), h1.dot(w), h2.dot(w));
    let den = 1.0 - b * b;
    if den < 1e-12 {
        return None;
    }
    let p1 = o1 + h1 * ((b * e - d) / den);
    let p2 = o2 + h2 * ((e - b * d) / den);
    (p1.distance(p2) <= tol).then_some(0.5 * (p1 + p2))
}

/// Whether unit vectors `a` and `b` are parallel (or opposite).
pub fn parallel(a: DVec3, b: DVec3) -> bool {
    a.dot(b).abs() > 1.0 - 1e-12
}

/// The distance of point `p` from the line through `o` along unit `h`.
pub fn line_distance(p: DVec3, o: DVec3, h: DVec3) -> f64 {
    (p - o).cross(h).length()
}

/// The point the lines through `o[k]` along unit `h[k]` all pass within `tol` of,
/// where there is one (a spherical wrist's centre for three revolute axes).
pub fn through_one_point(o: &[DVec3], h: &[DVec3], tol: f64) -> Option<DVec3> {
    let c = meet(o[0], h[0], o[1], h[1], tol)?;
    o.iter()
        .zip(h)
        .all(|(&o, &h)| line_distance(c, o, h) <= tol)
        .then_some(c)
}

/// Subproblem 1: the angle about unit `k` that turns `p` onto `q`.
fn sp1(p: DVec3, q: DVec3, k: DVec3) -> f64 {
    let pp = p - k * k.dot(p);
    let qq = q - k * k.dot(q);
    k.dot(pp.cross(qq)).atan2(pp.dot(qq))
}

/// Subproblem 4: the angles θ with `h · rot(k, θ) p = d` (none, one or two).
fn sp4(h: DVec3, p: DVec3, k: DVec3, d: f64) -> ([f64; 2], usize) {
    let kp = k.dot(p);
    let a = h.dot(p - k * kp);
    let b = h.dot(k.cross(p));
    let c = d - kp * h.dot(k);
    let r = a.hypot(b);
    if r < 1e-12 {
        return ([0.0; 2], 0);
    }
    let x = c / r;
    if x.abs() > 1.0 + 1e-9 {
        return ([0.0; 2], 0);
    }
    let phi = b.atan2(a);
    let g = x.clamp(-1.0, 1.0).acos();
    if g < 1e-12 {
        ([phi, phi], 1)
    } else {
        ([phi + g, phi - g], 2)
    }
}

/// Subproblem 3: the angles θ with `|rot(k, θ) p − q| = d`.
fn sp3(p: DVec3, q: DVec3, k: DVec3, d: f64) -> ([f64; 2], usize) {
    sp4(
        q,
        p,
        k,
        0.5 * (p.length_squared() + q.length_squared() - d * d),
    )
}

/// Subproblem 2: the angle pairs (θ₁, θ₂) with `rot(k1, θ₁) p1 = rot(k2, θ₂) p2`.
fn sp2(p1: DVec3, p2: DVec3, k1: DVec3, k2: DVec3) -> ([(f64, f64); 2], usize) {
    let c12 = k1.dot(k2);
    let den = 1.0 - c12 * c12;
    let n = k1.cross(k2);
    if den < 1e-12 {
        return ([(0.0, 0.0); 2], 0);
    }
    let (a1, a2) = (k1.dot(p1), k2.dot(p2));
    let alpha = (a1 - c12 * a2) / den;
    let beta = (a2 - c12 * a1) / den;
    let base = k1 * alpha + k2 * beta;
    let g2 = (p1.length_squared() - base.length_squared()) / n.length_squared();
    if g2 < -1e-9 {
        return ([(0.0, 0.0); 2], 0);
    }
    let g = g2.max(0.0).sqrt();
    let pair = |v: DVec3| (sp1(p1, v, k1), sp1(p2, v, k2));
    let out = [pair(base + n * g), pair(base - n * g)];
    (out, if g < 1e-12 { 1 } else { 2 })
}

impl Analytic {
    /// The closed form of `chain`, where it belongs to a family.
    pub fn of(chain: &FreeChain) -> Option<Analytic> {
        if chain.n() != 6 || (0..6).any(|k| chain.joint(k).kind != JointKind::Revolute) {
            return None;
        }
        let (o, h) = axes_at(chain, &[0.0; MAX_VARS]);
        let h: [DVec3; 6] = std::array::from_fn(|k| h[k].normalize());
        let o: [DVec3; 6] = std::array::from_fn(|k| o[k]);
        let scale = o.iter().map(|p| p.length()).fold(1e-3, f64::max);
        let tol = 1e-9 * scale;
        let tool = chain.fk(&[0.0; 6]);
        let (r0, t0) = (m3(&tool.r), v3(tool.t));
        let (family, c) = if parallel(h[1], h[2])
            && let Some(c) = through_one_point(&o[3..6], &h[3..6], tol)
        {
            (Family::SphericalWrist, c)
        } else if parallel(h[1], h[2])
            && parallel(h[1], h[3])
            && let Some(c) = meet(o[4], h[4], o[5], h[5], tol)
        {
            (Family::ThreeParallel, c)
        } else {
            return None;
        };
        Some(Analytic {
            family,
            h,
            o,
            r0,
            t0,
            c,
        })
    }

    /// Every candidate branch of `target` (up to 8), into `out`; how many.
    pub fn candidates(&self, target: &Iso, out: &mut [[f64; MAX_VARS]; 8]) -> usize {
        let (rt, pt) = (m3(&target.r), v3(target.t));
        // T·T₀⁻¹ = G₁⋯G₆: its rotation and translation.
        let rtot = rt * self.r0.transpose();
        let ptot = pt - rtot * self.t0;
        match self.family {
            Family::SphericalWrist => self.spherical(rtot, ptot, out),
            Family::ThreeParallel => self.three_parallel(rtot, ptot, out),
        }
    }

    fn spherical(&self, rtot: DMat3, ptot: DVec3, out: &mut [[f64; MAX_VARS]; 8]) -> usize {
        let (h, o, c) = (&self.h, &self.o, self.c);
        let pc = rtot * c + ptot;
        let mut m = 0;
        let (q1s, n1) = sp4(
            h[1],
            pc - o[0],
            h[0],
            h[1].dot(c - o[1]) - h[1].dot(o[0] - o[1]),
        );
        for &t1 in &q1s[..n1] {
            let q1 = -t1;
            let w = o[0] + rot(h[0], -q1) * (pc - o[0]);
            let (q3s, n3) = sp3(c - o[2], o[1] - o[2], h[2], (w - o[1]).length());
            for &q3 in &q3s[..n3] {
                let g3c = o[2] + rot(h[2], q3) * (c - o[2]);
                let q2 = sp1(g3c - o[1], w - o[1], h[1]);
                let r123 = rot(h[0], q1) * rot(h[1], q2) * rot(h[2], q3);
                let rw = r123.transpose() * rtot;
                let (pairs, n45) = sp2(rw * h[5], h[5], h[3], h[4]);
                for &(t4, q5) in &pairs[..n45] {
                    let q4 = -t4;
                    let r45 = rot(h[3], q4) * rot(h[4], q5);
                    let x = any_perpendicular(h[5]);
                    let q6 = sp1(x, r45.transpose() * rw * x, h[5]);
                    out[m][..6].copy_from_slice(&[q1, q2, q3, q4, q5, q6]);
                    m += 1;
                }
            }
        }
        m
    }

    fn three_parallel(&self, rtot: DMat3, ptot: DVec3, out: &mut [[f64; MAX_VARS]; 8]) -> usize {
        let (h, o, c) = (&self.h, &self.o, self.c);
        let xc = rtot * c + ptot;
        let mut m = 0;
        let (q1s, n1) = sp4(h[1], xc - o[0], h[0], h[1].dot(c) - h[1].dot(o[0]));
        for &t1 in &q1s[..n1] {
            let q1 = -t1;
            let r1 = rot(h[0], q1);
            let (q5s, n5) = sp4(h[1], h[5], h[4], h[1].dot(r1.transpose() * rtot * h[5]));
            for &q5 in &q5s[..n5] {
                let r5 = rot(h[4], q5);
                let u = r5.transpose() * h[1];
                let v = rtot.transpose() * r1 * h[1];
                let q6 = if u.cross(h[5]).length() < 1e-9 {
                    0.0
                } else {
                    -sp1(u, v, h[5])
                };
                // N = G₁⁻¹·(T·T₀⁻¹)·(G₅G₆)⁻¹ = G₂G₃G₄, applied to o₄.
                let r56 = r5 * rot(h[5], q6);
                // (G₅G₆)⁻¹ o₄: invert the two rotations about their lines.
                let inv56 = |p: DVec3| {
                    let p4 = o[4] + r5.transpose() * (p - o[4]);
                    o[5] + rot(h[5], -q6) * (p4 - o[5])
                };
                let g1inv = |p: DVec3| o[0] + r1.transpose() * (p - o[0]);
                let no4 = g1inv(rtot * inv56(o[3]) + ptot);
                let nrot = r1.transpose() * rtot * r56.transpose();
                let (q3s, n3) = sp3(o[3] - o[2], o[1] - o[2], h[2], (no4 - o[1]).length());
                for &q3 in &q3s[..n3] {
                    let g3o4 = o[2] + rot(h[2], q3) * (o[3] - o[2]);
                    let q2 = sp1(g3o4 - o[1], no4 - o[1], h[1]);
                    let r23 = rot(h[1], q2) * rot(h[2], q3);
                    let x = any_perpendicular(h[3]);
                    let q4 = sp1(x, r23.transpose() * nrot * x, h[3]);
                    out[m][..6].copy_from_slice(&[q1, q2, q3, q4, q5, q6]);
                    m += 1;
                }
            }
        }
        m
    }
}

/// The joint frames' origins and axes (before their motions) at `x`.
pub fn axes_at(chain: &FreeChain, x: &[f64]) -> (Vec<DVec3>, Vec<DVec3>) {
    let n = chain.n();
    let mut fr = [Iso::IDENTITY; MAX_VARS];
    chain.frames_into(&x[..n], &mut fr);
    fr[..n].iter().map(|f| (v3(f.t), axis(f))).unzip()
}

/// A joint frame's axis (its z column).
pub fn axis(f: &Iso) -> DVec3 {
    DVec3::new(f.r[0][2], f.r[1][2], f.r[2][2])
}

/// A joint frame's origin.
pub fn origin(f: &Iso) -> DVec3 {
    v3(f.t)
}

/// A unit vector perpendicular to unit `k`.
fn any_perpendicular(k: DVec3) -> DVec3 {
    let a = if k.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    k.cross(a).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::SplitMix64;

    use crate::robot::builtin;
    use crate::robot::chain::random_q;

    #[test]
    fn the_closed_forms_meet_random_poses_and_return_their_joints() {
        for (name, family) in [
            ("puma560", Family::SphericalWrist),
            ("irb140", Family::SphericalWrist),
            ("kr5", Family::SphericalWrist),
            ("ur5", Family::ThreeParallel),
        ] {
            let chain = builtin(name).unwrap().reduce(&[]).unwrap();
            let a = Analytic::of(&chain).unwrap_or_else(|| panic!("{name}"));
            assert_eq!(a.family, family, "{name}");
            let mut rng = SplitMix64(3);
            for _ in 0..200 {
                let q = random_q(&chain.chain, &mut rng);
                let t = chain.fk(&q);
                let mut out = [[0.0; MAX_VARS]; 8];
                let m = a.candidates(&t, &mut out);
                assert!(m >= 2, "{name}: {m}");
                let mut hit = false;
                for x in &out[..m] {
                    let (pe, re, _) = crate::pose_error::Tolerance::Pose {
                        pos: 1e-9,
                        rot: 1e-9,
                    }
                    .check(&chain.fk(&x[..6]), &t);
                    assert!(pe < 1e-7 && re < 1e-7, "{name}: {pe} {re} {x:?}");
                    hit |= crate::solve::joint_distance(&chain, &x[..6], &q) < 1e-6;
                }
                assert!(hit, "{name}: the pose's own joints are among the branches");
            }
        }
    }

    #[test]
    fn arms_outside_the_families_have_no_closed_form() {
        for name in ["panda", "lwr4", "stanford", "paper"] {
            let chain = builtin(name).unwrap().reduce(&[]).unwrap();
            assert!(Analytic::of(&chain).is_none(), "{name}");
        }
    }
}
