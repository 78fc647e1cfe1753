//! The world in the kernel: each ant's final point pays for how deep its collision
//! spheres sit inside the world's obstacles and inside each other (the CPU twin of
//! the shader's `world_penalty`, same order of operations). The penalty enters F
//! (eq. 4 with the penetration added to the error) and the reported position
//! error, so that a colliding ant is never a hit: the colony ranks and learns from
//! the clear ants, lazy ants do not stop at a colliding one, and the pheromone can
//! learn where the collision-free solutions are. The local search pays for every
//! check closer than the activation margin, so it keeps some clearance where it
//! can. Self pairs go link pair by link pair: a sphere about each link's spheres
//! skips the pairs of two links that are surely apart (a broad phase); pairs whose
//! distance no free joint changes are left to the host.

use super::spec::{AntScore, KernelWorld, NONE, WalkSpec};
use crate::collision::{Model, Shape};
use crate::math::Iso32;
use crate::robot::chain::apply_motion32;
use crate::robot::{FreeChain, MAX_VARS};
use std::collections::BTreeMap;

/// Shape codes of [`KernelWorld::shapes`]' first value.
const CUBOID: f32 = 0.0;
const SPHERE: f32 = 1.0;
const CAPSULE: f32 = 2.0;
const CYLINDER: f32 = 3.0;
const HALF_SPACE: f32 = 4.0;

impl KernelWorld {
    /// The world of `model` for the free chain `chain`, with the local search's
    /// activation margin `margin`: every sphere (those that no free joint moves,
    /// rigid on the base or behind held joints only, keep a constant clearance to
    /// the world, which is left to the host), every obstacle, and the self pairs
    /// whose distance a free joint changes. `None` when the model has neither
    /// obstacles nor such pairs.
    pub fn new(model: &Model, chain: &FreeChain, margin: f64) -> Option<KernelWorld> {
        let full = &chain.chain;
        // Any free values: the frames between a free joint and the links after it
        // up to the next free joint do not depend on them.
        let x: Vec<f64> = (0..chain.n())
            .map(|k| {
                let [lo, hi] = chain.joint(k).limits;
                0.5 * (lo + hi)
            })
            .collect();
        let q = chain.full_q(&x);
        let (after, _) = full.joint_frames(&q);
        let links = full.link_frames(&q);
        // The free variable that moves a link, and a point of it in that frame.
        let joint_of = |link: usize| {
            let at = full.links[link].joint; // 1-based; 0 is the base
            chain.free.iter().rposition(|&f| f < at)
        };
        let local = |link: usize, c: [f64; 3]| match joint_of(link) {
            Some(k) => after[chain.free[k]].inverse().point(links[link].point(c)),
            None => links[link].point(c),
        };
        let mut w = KernelWorld {
            margin: margin as f32,
            ..KernelWorld::default()
        };
        for s in &model.spheres {
            let c = local(s.link, s.center);
            w.joint.push(joint_of(s.link).map_or(NONE, |k| k as u32));
            w.spheres
                .push([c[0] as f32, c[1] as f32, c[2] as f32, s.radius as f32]);
        }
        for (_, shape) in &model.world {
            w.shapes.push(encode(shape));
        }
        // The self pairs a free joint changes, by link pair.
        let mut by_links: BTreeMap<(usize, usize), Vec<(u32, u32)>> = BTreeMap::new();
        for &(i, j) in &model.pairs {
            if w.joint[i as usize] != w.joint[j as usize] {
                let (a, b) = (
                    model.spheres[i as usize].link,
                    model.spheres[j as usize].link,
                );
                by_links
                    .entry((a.min(b), a.max(b)))
                    .or_default()
                    .push((i, j));
            }
        }
        let mut bound_of: BTreeMap<usize, u32> = BTreeMap::new();
        for (&(la, lb), pairs) in &by_links {
            let mut ends = [0u32; 2];
            for (e, link) in ends.iter_mut().zip([la, lb]) {
                *e = *bound_of.entry(link).or_insert_with(|| {
                    w.bounds.push(bound(model, link, &local));
                    w.bound_joint
                        .push(joint_of(link).map_or(NONE, |k| k as u32));
                    (w.bounds.len() - 1) as u32
                });
            }
            let start = w.pairs.len() as u32;
            for &(i, j) in pairs {
                let (a, b) = (&model.spheres[i as usize], &model.spheres[j as usize]);
                let reach = a.radius + b.radius + model.buffers[a.link] + model.buffers[b.link];
                w.pairs.push((i, j, reach as f32));
            }
            w.links
                .push([ends[0], ends[1], start, w.pairs.len() as u32]);
        }
        (!w.shapes.is_empty() || !w.pairs.is_empty()).then_some(w)
    }
}

/// A sphere about every sphere of `link` (centres by `local`, in the frame of the
/// link's free variable), its radius grown by the link's buffer and by 1 mm for
/// f32 rounding, so that two links whose bounds are apart have no pair closer.
fn bound(model: &Model, link: usize, local: &impl Fn(usize, [f64; 3]) -> [f64; 3]) -> [f32; 4] {
    let own: Vec<([f64; 3], f64)> = model
        .spheres
        .iter()
        .filter(|s| s.link == link)
        .map(|s| (local(link, s.center), s.radius))
        .collect();
    let mut o = [0.0; 3];
    for (c, _) in &own {
        for i in 0..3 {
            o[i] += c[i] / own.len() as f64;
        }
    }
    let r = own
        .iter()
        .map(|(c, r)| {
            ((c[0] - o[0]).powi(2) + (c[1] - o[1]).powi(2) + (c[2] - o[2]).powi(2)).sqrt() + r
        })
        .fold(0.0, f64::max);
    let r = r + model.buffers[link] + 1e-3;
    [o[0] as f32, o[1] as f32, o[2] as f32, r as f32]
}

/// One obstacle as 16 f32 values.
fn encode(shape: &Shape) -> [f32; 16] {
    let mut v = [0.0f32; 16];
    let mut put = |at: usize, xs: &[f64]| {
        for (i, x) in xs.iter().enumerate() {
            v[at + i] = *x as f32;
        }
    };
    match shape {
        Shape::Cuboid { half, pose } => {
            put(0, &[CUBOID as f64]);
            put(1, &pose.r.concat());
            put(10, &pose.t);
            put(13, half);
        }
        Shape::Sphere { center, radius } => {
            put(0, &[SPHERE as f64]);
            put(1, center);
            put(4, &[*radius]);
        }
        Shape::Capsule { a, b, radius } => {
            put(0, &[CAPSULE as f64]);
            put(1, a);
            put(4, b);
            put(7, &[*radius]);
        }
        Shape::Cylinder {
            radius,
            half_height,
            pose,
        } => {
            put(0, &[CYLINDER as f64]);
            put(1, &pose.r.concat());
            put(10, &pose.t);
            put(13, &[*radius, *half_height]);
        }
        Shape::HalfSpace { normal, point } => {
            put(0, &[HALF_SPACE as f64]);
            put(1, normal);
            put(4, point);
        }
    }
    v
}

#[inline(always)]
fn dot3(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `p` in the frame of the rotation rows at `s[1..10]` and origin `s[10..13]`.
#[inline(always)]
fn local(s: &[f32; 16], p: [f32; 3]) -> [f32; 3] {
    let d = [p[0] - s[10], p[1] - s[11], p[2] - s[12]];
    [
        s[1] * d[0] + s[4] * d[1] + s[7] * d[2],
        s[2] * d[0] + s[5] * d[1] + s[8] * d[2],
        s[3] * d[0] + s[6] * d[1] + s[9] * d[2],
    ]
}

/// The signed distance from `p` to an encoded obstacle, in f32 (the shader's
/// `sdf`).
#[inline(always)]
pub fn sdf32(s: &[f32; 16], p: [f32; 3]) -> f32 {
    let kind = s[0];
    if kind == CUBOID {
        let l = local(s, p);
        let q = [l[0].abs() - s[13], l[1].abs() - s[14], l[2].abs() - s[15]];
        let o = [q[0].max(0.0), q[1].max(0.0), q[2].max(0.0)];
        dot3(o, o).sqrt() + q[0].max(q[1].max(q[2])).min(0.0)
    } else if kind == SPHERE {
        let d = [p[0] - s[1], p[1] - s[2], p[2] - s[3]];
        dot3(d, d).sqrt() - s[4]
    } else if kind == CAPSULE {
        let ab = [s[4] - s[1], s[5] - s[2], s[6] - s[3]];
        let ap = [p[0] - s[1], p[1] - s[2], p[2] - s[3]];
        let len2 = dot3(ab, ab);
        let t = if len2 > 0.0 {
            (dot3(ap, ab) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = [ap[0] - ab[0] * t, ap[1] - ab[1] * t, ap[2] - ab[2] * t];
        dot3(d, d).sqrt() - s[7]
    } else if kind == CYLINDER {
        let l = local(s, p);
        let dr = (l[0] * l[0] + l[1] * l[1]).sqrt() - s[13];
        let dz = l[2].abs() - s[14];
        let (a, b) = (dr.max(0.0), dz.max(0.0));
        (a * a + b * b).sqrt() + dr.max(dz).min(0.0)
    } else {
        s[1] * (p[0] - s[4]) + s[2] * (p[1] - s[5]) + s[3] * (p[2] - s[6])
    }
}

/// The centre of a sphere (`s`: centre in the frame `t`, radius) in the base frame
/// (the shader's `sphere_center`).
#[inline(always)]
fn sphere_center32(t: &Iso32, s: &[f32; 4]) -> [f32; 3] {
    let m = &t.m;
    [
        m[0][0] * s[0] + m[0][1] * s[1] + m[0][2] * s[2] + m[0][3],
        m[1][0] * s[0] + m[1][1] * s[1] + m[1][2] * s[2] + m[1][3],
        m[2][0] * s[0] + m[2][1] * s[1] + m[2][2] * s[2] + m[2][3],
    ]
}

/// The sum over the moving spheres and the obstacles of how deep each sphere sits
/// inside each obstacle, and over the self pairs of how deep the two spheres sit
/// in each other (0 when clear), at the free variables `x` (the shader's
/// `world_penalty`).
pub fn penalty32(spec: &WalkSpec, w: &KernelWorld, x: &[f32]) -> f32 {
    let mut t: Iso32 = spec.fixed32[0];
    let mut frames = [t; MAX_VARS];
    let mut pen = 0.0f32;
    for k in 0..spec.n() {
        apply_motion32(&mut t, spec.kinds[k], x[k]);
        frames[k] = t;
        for (j, s) in w.spheres.iter().enumerate() {
            if w.joint[j] != k as u32 {
                continue;
            }
            let c = sphere_center32(&t, s);
            for o in &w.shapes {
                pen += (s[3] - sdf32(o, c)).max(0.0);
            }
        }
        t = t.mul(&spec.fixed32[k + 1]);
    }
    let mut own = 0.0f32;
    each_pair(w, &|k| frames[k], 0.0, |_, _, depth, _, _, _| own += depth);
    pen + own
}

/// The centre of sphere `s` moving after variable `k` ([`NONE`]: `s` is in the
/// base frame), the frame after variable `k`'s motion by `frame`.
#[inline(always)]
fn placed(s: &[f32; 4], k: u32, frame: &impl Fn(usize) -> Iso32) -> [f32; 3] {
    if k == NONE {
        [s[0], s[1], s[2]]
    } else {
        sphere_center32(&frame(k as usize), s)
    }
}

#[inline(always)]
fn dist32(a: [f32; 3], b: [f32; 3]) -> f32 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    dot3(d, d).sqrt()
}

/// Calls `f(i, j, depth, cᵢ, cⱼ, ‖cᵢ − cⱼ‖)` for every self pair closer than
/// `margin` (`depth` = reach + margin − distance > 0), link pair by link pair,
/// skipping those whose bounds are `margin` apart (the shader's loops in
/// `self_penalty` and `self_rows`).
#[inline(always)]
fn each_pair(
    w: &KernelWorld,
    frame: &impl Fn(usize) -> Iso32,
    margin: f32,
    mut f: impl FnMut(usize, usize, f32, [f32; 3], [f32; 3], f32),
) {
    for l in &w.links {
        let (a, b) = (l[0] as usize, l[1] as usize);
        let ca = placed(&w.bounds[a], w.bound_joint[a], frame);
        let cb = placed(&w.bounds[b], w.bound_joint[b], frame);
        if dist32(ca, cb) - (w.bounds[a][3] + w.bounds[b][3]) >= margin {
            continue;
        }
        for &(i, j, reach) in &w.pairs[l[2] as usize..l[3] as usize] {
            let (i, j) = (i as usize, j as usize);
            let ci = placed(&w.spheres[i], w.joint[i], frame);
            let cj = placed(&w.spheres[j], w.joint[j], frame);
            let d = dist32(ci, cj);
            let depth = reach + margin - d;
            if depth > 0.0 {
                f(i, j, depth, ci, cj, d);
            }
        }
    }
}

/// An ant's score `s` with the world's penalty at its point `x` (unchanged without a
/// world or when clear): F = 1/(1 + err + penalty) + `in_limits` (the in-limit
/// joints `s.f` was made with), and the penalty added to the position error the
/// host tests convergence by.
#[inline]
pub fn with_world(spec: &WalkSpec, x: &[f32], in_limits: u32, s: AntScore) -> AntScore {
    let Some(w) = spec.world.as_deref() else {
        return s;
    };
    let pen = penalty32(spec, w, x);
    if pen <= 0.0 {
        return s;
    }
    AntScore {
        f: 1.0 / (1.0 + (s.err + pen)) + in_limits as f32,
        err: s.err,
        pos: if s.pos >= 0.0 { s.pos + pen } else { s.pos },
        rot: s.rot,
    }
}

/// The gradient of [`sdf32`] at `p`, by central differences of 1 mm (the shader's
/// `sdf_grad`).
#[inline(always)]
pub fn sdf_grad32(s: &[f32; 16], p: [f32; 3]) -> [f32; 3] {
    let h = 1e-3f32;
    let mut g = [0.0f32; 3];
    for (i, gi) in g.iter_mut().enumerate() {
        let (mut a, mut b) = (p, p);
        a[i] += h;
        b[i] -= h;
        *gi = (sdf32(s, a) - sdf32(s, b)) / (2.0 * h);
    }
    g
}

/// The penalty's part of one ant's local-search system, accumulated: cost (the sum
/// of squared depths), `Jᵀe` and `JᵀJ` (packed lower triangle, `i(i+1)/2 + j`).
#[derive(Clone, Copy)]
pub struct PenaltyRows {
    /// Σ depth².
    pub cost: f32,
    /// Per variable: Σ row·depth.
    pub g: [f32; MAX_VARS],
    /// Σ rowᵢ·rowⱼ.
    pub a: [f32; MAX_VARS * (MAX_VARS + 1) / 2],
}

impl PenaltyRows {
    /// Nothing yet.
    pub const ZERO: PenaltyRows = PenaltyRows {
        cost: 0.0,
        g: [0.0; MAX_VARS],
        a: [0.0; MAX_VARS * (MAX_VARS + 1) / 2],
    };

    /// Adds `row` (its first `top + 1` entries) of a check `depth` inside the
    /// margin: depth² to the cost, `row·depth` to `Jᵀe`, `rowᵢ·rowⱼ` to `JᵀJ`.
    #[inline(always)]
    fn accumulate(&mut self, row: &[f32; MAX_VARS], top: usize, depth: f32) {
        self.cost += depth * depth;
        for i in 0..=top {
            self.g[i] += row[i] * depth;
            for jj in 0..=i {
                self.a[i * (i + 1) / 2 + jj] += row[i] * row[jj];
            }
        }
    }

    /// Adds the rows of the spheres moving with free variable `k` (its frame after
    /// the motion `t`; the axes `z[j]` and origins `p[j]` of variables `j ≤ k`, the
    /// kinds `kinds`): a sphere closer to an obstacle than the margin by `depth`
    /// adds depth² to the cost, `row·depth` to `Jᵀe` and `rowᵢ·rowⱼ` to `JᵀJ`,
    /// `row_j = ∇d · ∂c/∂x_j` (`z_j × (c − p_j)` for a revolute variable, `z_j` for
    /// a prismatic one), so the step moves the sphere out along the distance's
    /// gradient (the shader's `world_rows`).
    #[inline]
    pub fn add(
        &mut self,
        w: &KernelWorld,
        k: usize,
        t: &Iso32,
        z: impl Fn(usize) -> [f32; 3],
        p: impl Fn(usize) -> [f32; 3],
        revolute: impl Fn(usize) -> bool,
    ) {
        for (j, s) in w.spheres.iter().enumerate() {
            if w.joint[j] != k as u32 {
                continue;
            }
            let c = sphere_center32(t, s);
            for o in &w.shapes {
                let depth = s[3] + w.margin - sdf32(o, c);
                if depth <= 0.0 {
                    continue;
                }
                let n = sdf_grad32(o, c);
                let mut row = [0.0f32; MAX_VARS];
                for (v, r) in row.iter_mut().enumerate().take(k + 1) {
                    *r = moved(n, c, z(v), p(v), revolute(v));
                }
                self.accumulate(&row, k, depth);
            }
        }
    }

    /// Adds the rows of the self pairs closer than the margin, after the whole FK
    /// pass (`frame(k)`: the frame after variable `k`'s motion; `z`, `p`,
    /// `revolute` as for [`PenaltyRows::add`]): `row_v = n · (∂cᵢ/∂x_v − ∂cⱼ/∂x_v)`
    /// with `n` the unit vector from `cⱼ` to `cᵢ`, so that the step moves the two
    /// apart (the shader's `self_rows`).
    #[inline]
    pub fn add_pairs(
        &mut self,
        w: &KernelWorld,
        frame: impl Fn(usize) -> Iso32,
        z: impl Fn(usize) -> [f32; 3],
        p: impl Fn(usize) -> [f32; 3],
        revolute: impl Fn(usize) -> bool,
    ) {
        each_pair(w, &frame, w.margin, |i, j, depth, ci, cj, d| {
            let n = if d > 1e-12 {
                [
                    (ci[0] - cj[0]) / d,
                    (ci[1] - cj[1]) / d,
                    (ci[2] - cj[2]) / d,
                ]
            } else {
                [0.0, 0.0, 1.0]
            };
            let (ki, kj) = (w.joint[i], w.joint[j]);
            // The later of the two variables that move them (NONE moves neither).
            let top = if ki == NONE {
                kj
            } else if kj == NONE {
                ki
            } else {
                ki.max(kj)
            } as usize;
            let mut row = [0.0f32; MAX_VARS];
            for (v, r) in row.iter_mut().enumerate().take(top + 1) {
                let (zv, pv, rv) = (z(v), p(v), revolute(v));
                let mut s = 0.0f32;
                if ki != NONE && v <= ki as usize {
                    s += moved(n, ci, zv, pv, rv);
                }
                if kj != NONE && v <= kj as usize {
                    s -= moved(n, cj, zv, pv, rv);
                }
                *r = s;
            }
            self.accumulate(&row, top, depth);
        });
    }
}

/// `n · ∂c/∂x` for a point `c` moved by a variable of axis `zv` through `pv`:
/// `n · (zv × (c − pv))` when it is revolute, `n · zv` when prismatic.
#[inline(always)]
fn moved(n: [f32; 3], c: [f32; 3], zv: [f32; 3], pv: [f32; 3], revolute: bool) -> f32 {
    if revolute {
        let d = [c[0] - pv[0], c[1] - pv[1], c[2] - pv[2]];
        n[0] * (zv[1] * d[2] - zv[2] * d[1])
            + n[1] * (zv[2] * d[0] - zv[0] * d[2])
            + n[2] * (zv[0] * d[1] - zv[1] * d[0])
    } else {
        dot3(n, zv)
    }
}
