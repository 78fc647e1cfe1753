//! The world in the kernel: each ant's final point pays for how deep its collision
//! spheres sit inside the world's obstacles (the CPU twin of the shader's
//! `world_penalty`, same order of operations). The penalty enters F (eq. 4 with the
//! penetration added to the error) and the reported position error, so that a
//! colliding ant is never a hit: the colony ranks and learns from the clear ants,
//! lazy ants do not stop at a colliding one, and the pheromone can learn where the
//! collision-free solutions are. Self-collision stays on the host (its pairs grow
//! with the square of the spheres).

use super::spec::{AntScore, KernelWorld, WalkSpec};
use crate::collision::{Model, Shape};
use crate::math::Iso32;
use crate::robot::FreeChain;
use crate::robot::chain::apply_motion32;

/// Shape codes of [`KernelWorld::shapes`]' first value.
const CUBOID: f32 = 0.0;
const SPHERE: f32 = 1.0;
const CAPSULE: f32 = 2.0;
const CYLINDER: f32 = 3.0;
const HALF_SPACE: f32 = 4.0;

impl KernelWorld {
    /// The world of `model` for the free chain `chain`: the spheres that move with a
    /// free joint (those rigid on the base, or behind held joints only, keep a
    /// constant clearance and are left to the host), and every obstacle. `None`
    /// when the model has no obstacles.
    pub fn new(model: &Model, chain: &FreeChain) -> Option<KernelWorld> {
        if model.world.is_empty() {
            return None;
        }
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
        let mut w = KernelWorld::default();
        for s in &model.spheres {
            let at = full.links[s.link].joint; // 1-based; 0 is the base
            let Some(k) = chain.free.iter().rposition(|&f| f < at) else {
                continue;
            };
            let c = after[chain.free[k]].inverse().point(links[s.link].point(s.center));
            w.joint.push(k as u32);
            w.spheres.push([c[0] as f32, c[1] as f32, c[2] as f32, s.radius as f32]);
        }
        for (_, shape) in &model.world {
            w.shapes.push(encode(shape));
        }
        Some(w)
    }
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
/// inside each obstacle (0 when clear), at the free variables `x` (the shader's
/// `world_penalty`).
pub fn penalty32(spec: &WalkSpec, w: &KernelWorld, x: &[f32]) -> f32 {
    let mut t: Iso32 = spec.fixed32[0];
    let mut pen = 0.0f32;
    for k in 0..spec.n() {
        apply_motion32(&mut t, spec.kinds[k], x[k]);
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
    pen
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
    pub g: [f32; crate::robot::MAX_VARS],
    /// Σ rowᵢ·rowⱼ.
    pub a: [f32; crate::robot::MAX_VARS * (crate::robot::MAX_VARS + 1) / 2],
}

impl PenaltyRows {
    /// Nothing yet.
    pub const ZERO: PenaltyRows = PenaltyRows {
        cost: 0.0,
        g: [0.0; crate::robot::MAX_VARS],
        a: [0.0; crate::robot::MAX_VARS * (crate::robot::MAX_VARS + 1) / 2],
    };

    /// Adds the rows of the spheres moving with free variable `k` (its frame after
    /// the motion `t`; the axes `z[j]` and origins `p[j]` of variables `j ≤ k`, the
    /// kinds `kinds`): a sphere inside an obstacle by `depth` adds depth² to the
    /// cost, `row·depth` to `Jᵀe` and `rowᵢ·rowⱼ` to `JᵀJ`, `row_j = ∇d · ∂c/∂x_j`
    /// (`z_j × (c − p_j)` for a revolute variable, `z_j` for a prismatic one), so
    /// the step moves the sphere out along the distance's gradient (the shader's
    /// `world_rows`).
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
                let depth = s[3] - sdf32(o, c);
                if depth <= 0.0 {
                    continue;
                }
                let n = sdf_grad32(o, c);
                let mut row = [0.0f32; crate::robot::MAX_VARS];
                for (v, r) in row.iter_mut().enumerate().take(k + 1) {
                    let zv = z(v);
                    *r = if revolute(v) {
                        let pv = p(v);
                        let d = [c[0] - pv[0], c[1] - pv[1], c[2] - pv[2]];
                        n[0] * (zv[1] * d[2] - zv[2] * d[1])
                            + n[1] * (zv[2] * d[0] - zv[0] * d[2])
                            + n[2] * (zv[0] * d[1] - zv[1] * d[0])
                    } else {
                        dot3(n, zv)
                    };
                }
                self.cost += depth * depth;
                for i in 0..=k {
                    self.g[i] += row[i] * depth;
                    for jj in 0..=i {
                        self.a[i * (i + 1) / 2 + jj] += row[i] * row[jj];
                    }
                }
            }
        }
    }
}
