//! The one chain form every robot reduces to:
//! `A(q) = F0 · M1(q1) · F1 · M2(q2) ⋯ Mn(qn) · Fn`, with fixed rigid transforms
//! `Fk` and joint motions `Mk` about or along the local z axis.

use crate::error::{Error, Result};
use crate::math::{Iso, Iso32};

/// Most free joints a chain may have (the kernels' fixed-size joint vectors).
pub const MAX_VARS: usize = 16;

/// Largest accepted |length| in a robot description (DH `d`, `a`, prismatic offsets
/// and limits, base, tool and URDF origin translations), in robot units. Larger values
/// are refused as absurd: in f32 they leave no digits for the pose.
pub const MAX_LENGTH: f64 = 1e6;
/// Largest accepted |angle| in a robot description (DH angles, revolute limits), rad.
pub const MAX_ANGLE: f64 = 1e3;

/// How a joint moves along its (local z) axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about z by the joint variable (radians).
    Revolute,
    /// Translation along z by the joint variable (robot units).
    Prismatic,
}

impl JointKind {
    /// The shaders' code for this kind (keep in sync with `shaders/walk.wgsl`).
    pub fn code(self) -> u32 {
        match self {
            JointKind::Revolute => 0,
            JointKind::Prismatic => 1,
        }
    }
}

/// One actuated joint of a chain.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Name (from the URDF, or `joint N`).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Lower and upper limit on the joint variable q.
    pub limits: [f64; 2],
}

/// A serial chain in the one form: `fixed.len() == joints.len() + 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    /// Robot name.
    pub name: String,
    /// Where it was read from: the file, or `built-in NAME` (for messages).
    pub source: String,
    /// Length unit, informational.
    pub unit: Option<String>,
    /// `F0 … Fn`: base and constant parts before the first joint, between joints, and the tool.
    pub fixed: Vec<Iso>,
    /// The joints, in order.
    pub joints: Vec<Joint>,
    /// The links a collision model may attach spheres to, by name.
    pub links: Vec<LinkFrame>,
}

/// Where a link sits on the chain: after the motion of joint `joint` (1-based; 0 is
/// the chain's base) and a constant `offset` from there.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkFrame {
    /// Its name (the URDF's; `base`, `linkK`, `tool` for a DH table).
    pub name: String,
    /// The joint it moves with (1-based), or 0 for the base.
    pub joint: usize,
    /// Its frame from the frame after that joint's motion.
    pub offset: Iso,
    /// Its collision geometry as the robot file gives it (a URDF's `<collision>`
    /// elements; none for a DH table), for sphere models made from it.
    pub geometry: Vec<LinkGeometry>,
    /// For a link that hangs off the chain (a finger below the tip): the joints not
    /// on the chain from the link it hangs from down to it, each held at a value,
    /// and that link's offset; `offset` is the offset with them. Empty otherwise.
    pub hang: Vec<HeldJoint>,
    /// The offset of the chain's link it hangs from (when `hang` is not empty).
    pub anchor: Iso,
}

/// A joint beside the chain (a finger's, below the tip): held at `value`.
#[derive(Clone, Debug, PartialEq)]
pub struct HeldJoint {
    /// Its name.
    pub name: String,
    /// Its motion (`None`: fixed, or one antik does not move).
    pub kind: Option<JointKind>,
    /// Its origin in its parent link's frame.
    pub origin: Iso,
    /// The frame whose z axis is its axis (in the origin's frame).
    pub axis: Iso,
    /// Its limits.
    pub limits: [f64; 2],
    /// The value it is held at (within the limits).
    pub value: f64,
}

impl HeldJoint {
    /// Its transform: origin, then its motion by `value`.
    pub fn transform(&self) -> Iso {
        let motion = match self.kind {
            None => return self.origin,
            Some(JointKind::Revolute) => Iso::rot_z(self.value),
            Some(JointKind::Prismatic) => Iso::trans(0.0, 0.0, self.value),
        };
        self.origin
            .mul(&self.axis)
            .mul(&motion)
            .mul(&self.axis.inverse())
    }

    /// The value it takes unless told: 0, or the nearest limit when 0 lies outside.
    pub fn default_value(limits: [f64; 2]) -> f64 {
        0.0f64.clamp(limits[0], limits[1])
    }
}

/// One `<collision>` element of a URDF link, as read (checked only when a sphere
/// model is made from it).
#[derive(Clone, Debug, PartialEq)]
pub struct LinkGeometry {
    /// Its origin in the link's frame: `xyz` and `rpy`.
    pub origin: ([f64; 3], [f64; 3]),
    /// Its shape.
    pub shape: GeometryShape,
    /// Whether it is a `<visual>` element, taken because the link has no
    /// `<collision>` element.
    pub visual: bool,
}

/// The shape of a [`LinkGeometry`] (URDF's: centred on its origin, cylinders and
/// capsules along its z axis).
#[derive(Clone, Debug, PartialEq)]
pub enum GeometryShape {
    /// A ball.
    Sphere {
        /// Its radius.
        radius: f64,
    },
    /// A box of these dimensions.
    Box {
        /// Its dimensions along x, y, z.
        size: [f64; 3],
    },
    /// A solid cylinder of this radius and length.
    Cylinder {
        /// Its radius.
        radius: f64,
        /// Its length along z.
        length: f64,
    },
    /// A cylinder of this radius and length with hemispheres on its ends.
    Capsule {
        /// Its radius.
        radius: f64,
        /// The length of its axis between the hemispheres' centres.
        length: f64,
    },
    /// A mesh file (STL, COLLADA or OBJ), read when a sphere model is fitted to it.
    Mesh {
        /// The mesh file as the URDF names it (`package://…`, `file://…` or a path).
        filename: String,
        /// The URDF's `scale` (1 1 1 when absent), applied before the origin.
        scale: [f64; 3],
    },
}

impl Chain {
    /// The joints beside the chain that hold its hanging links, once each, in the
    /// order the links meet them.
    pub fn held_joints(&self) -> Vec<&HeldJoint> {
        let mut out: Vec<&HeldJoint> = Vec::new();
        for j in self.links.iter().flat_map(|l| &l.hang) {
            if j.kind.is_some() && out.iter().all(|o| o.name != j.name) {
                out.push(j);
            }
        }
        out
    }

    /// The chain with its tool frame at `offset` from link `link`: the pose it
    /// solves and reports is then that frame's (a torch's tip, a gripper's TCP),
    /// with no edited robot file. `link` must move with the last joint (the tip, or
    /// a link rigid on it); an error names a link the chain lacks, or one before
    /// the last joint (end the chain there with its tip instead).
    pub fn with_tool(&self, link: &str, offset: Iso) -> crate::error::Result<Chain> {
        let field = format!("tool {}", crate::text::clip(link, 80));
        let n = self.joints.len();
        let Some(l) = self.links.iter().find(|l| l.name == link) else {
            let names: Vec<&str> = self
                .links
                .iter()
                .filter(|l| l.joint == n && l.hang.is_empty())
                .map(|l| l.name.as_str())
                .collect();
            return Err(crate::error::Error::param(
                &field,
                "",
                format!(
                    "the chain has no link of that name (at its end: {})",
                    names.join(", ")
                ),
            ));
        };
        if l.joint != n || !l.hang.is_empty() {
            return Err(crate::error::Error::param(
                &field,
                "",
                "the link does not move with the chain's last joint: end the chain there (its tip) instead",
            ));
        }
        if !offset.t.iter().all(|v| v.is_finite() && v.abs() <= 1e4) {
            return Err(crate::error::Error::param(
                &field,
                "",
                "the offset must be finite, within 1e4 robot units",
            ));
        }
        let mut c = self.clone();
        c.fixed[n] = l.offset.mul(&offset);
        Ok(c)
    }

    /// Holds the joint `name` beside the chain at `value` (inside its limits) and
    /// places the links below it accordingly. An error names a joint that is not
    /// one of [`Chain::held_joints`] (a joint of the chain itself is fixed with
    /// `--fix` instead) or a value outside its limits.
    pub fn hold(&mut self, name: &str, value: f64) -> crate::error::Result<()> {
        let field = format!("hold {name}");
        let Some(j) = self.held_joints().into_iter().find(|j| j.name == name) else {
            let why = if self.joints.iter().any(|j| j.name == name) {
                "is a joint of the chain: fix it instead".to_string()
            } else {
                let names: Vec<&str> = self.held_joints().iter().map(|j| j.name.as_str()).collect();
                format!(
                    "no joint of that name beside the chain (joints held: {})",
                    if names.is_empty() {
                        "none".to_string()
                    } else {
                        names.join(", ")
                    }
                )
            };
            return Err(crate::error::Error::param(
                &field,
                crate::text::num(value),
                why,
            ));
        };
        let [lo, hi] = j.limits;
        if !value.is_finite() || value < lo || value > hi {
            return Err(crate::error::Error::param(
                &field,
                crate::text::num(value),
                format!(
                    "outside the joint's limits [{}, {}]",
                    crate::text::num(lo),
                    crate::text::num(hi)
                ),
            ));
        }
        for l in &mut self.links {
            if !l.hang.iter().any(|h| h.name == name) {
                continue;
            }
            for h in &mut l.hang {
                if h.name == name {
                    h.value = value;
                }
            }
            l.offset = l
                .hang
                .iter()
                .fold(l.anchor, |acc, h| acc.mul(&h.transform()));
        }
        Ok(())
    }

    /// The frames of [`Chain::links`] (base frame) at the full joint vector `q`.
    pub fn link_frames(&self, q: &[f64]) -> Vec<Iso> {
        let (after, _) = self.joint_frames(q);
        self.links
            .iter()
            .map(|l| {
                if l.joint == 0 {
                    l.offset
                } else {
                    after[l.joint - 1].mul(&l.offset)
                }
            })
            .collect()
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// A fingerprint of the chain's geometry: its fixed transforms, its joints'
    /// kinds, and its links (name, joint, offset, or what hangs them). Two robots
    /// whose links are named alike but sit elsewhere (every DH built-in names its
    /// links `base`, `link1`, …) differ; names of the robot and its joints, limits,
    /// the values held joints are held at and the source do not count.
    pub fn fingerprint(&self) -> u64 {
        let mut b: Vec<u8> = Vec::new();
        let iso = |b: &mut Vec<u8>, t: &Iso| {
            for v in t.r.iter().flatten().chain(&t.t) {
                b.extend((v + 0.0).to_bits().to_le_bytes());
            }
        };
        for f in &self.fixed {
            iso(&mut b, f);
        }
        for j in &self.joints {
            b.extend(j.kind.code().to_le_bytes());
        }
        for l in &self.links {
            b.extend(l.name.as_bytes());
            b.push(0);
            b.extend((l.joint as u64).to_le_bytes());
            // A hanging link by what hangs it, not by the values its joints are
            // held at (a model fits the robot whatever they are).
            if l.hang.is_empty() {
                iso(&mut b, &l.offset);
            } else {
                iso(&mut b, &l.anchor);
                for h in &l.hang {
                    b.extend(h.name.as_bytes());
                    b.push(0);
                    iso(&mut b, &h.origin);
                    iso(&mut b, &h.axis);
                }
            }
        }
        crate::text::fnv1a(&b)
    }

    /// Bounds on the chain's reach from its first joint's origin (the triangle
    /// inequality over the constant parts, plus every prismatic joint's largest
    /// travel): the largest distance to the origin of the last joint, and to the
    /// tip.
    pub fn reach(&self) -> (f64, f64) {
        let n = self.joints.len();
        let len = |t: &[f64; 3]| (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
        let travel = |k: usize| match self.joints[k].kind {
            JointKind::Prismatic => self.joints[k].limits[0]
                .abs()
                .max(self.joints[k].limits[1].abs()),
            JointKind::Revolute => 0.0,
        };
        // Joint k (0-based) moves along or about its axis through the origin of the
        // frame F0·M1·F1 ⋯ F(k): its origin is |F(k)| (+ travel) from the one before.
        let inner: f64 = (1..n).map(|k| len(&self.fixed[k].t)).sum::<f64>()
            + (0..n.saturating_sub(1)).map(travel).sum::<f64>();
        let tip = inner + len(&self.fixed[n].t) + if n > 0 { travel(n - 1) } else { 0.0 };
        (inner, tip)
    }

    /// Forward kinematics in f64: the tool pose for joint values `q` (one per joint).
    ///
    /// # Panics
    /// If `q.len()` differs from the number of joints.
    pub fn fk(&self, q: &[f64]) -> Iso {
        assert_eq!(q.len(), self.joints.len(), "fk: one value per joint");
        let mut t = self.fixed[0];
        for (k, j) in self.joints.iter().enumerate() {
            t = t.mul(&motion(j.kind, q[k])).mul(&self.fixed[k + 1]);
        }
        t
    }

    /// The frames after every joint's motion (`A_k = F0·M1(q1)·F1 ⋯ Mk(qk)`, k =
    /// 1..n) and before it (`B_k`, the joint's axis frame), for the full `q`.
    pub fn joint_frames(&self, q: &[f64]) -> (Vec<Iso>, Vec<Iso>) {
        let (mut after, mut before) = (Vec::with_capacity(q.len()), Vec::with_capacity(q.len()));
        let mut t = self.fixed[0];
        for (k, j) in self.joints.iter().enumerate() {
            before.push(t);
            t = t.mul(&motion(j.kind, q[k]));
            after.push(t);
            t = t.mul(&self.fixed[k + 1]);
        }
        (after, before)
    }

    /// The link named `name`, if the chain has it.
    pub fn link(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// `[lower, upper]` of every joint.
    pub fn limits(&self) -> Vec<[f64; 2]> {
        self.joints.iter().map(|j| j.limits).collect()
    }

    /// Whether every value of `q` lies within its joint's limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.iter()
            .zip(&self.joints)
            .all(|(v, j)| *v >= j.limits[0] && *v <= j.limits[1])
    }

    /// The chain the kernels see once the joints in `fixed` (1-based joint number → value)
    /// are folded into the neighbouring fixed transforms.
    pub fn reduce(&self, fixed: &[(usize, f64)]) -> Result<FreeChain> {
        let n = self.joints.len();
        let mut values: Vec<Option<f64>> = vec![None; n];
        for &(j, v) in fixed {
            if j == 0 || j > n {
                return Err(Error::param(
                    "fix",
                    format!("{j}={v}"),
                    format!("joint numbers run 1..={n}"),
                ));
            }
            if !v.is_finite() {
                return Err(Error::param(
                    "fix",
                    format!("{j}={v}"),
                    "value must be finite",
                ));
            }
            if values[j - 1].is_some() {
                return Err(Error::param(
                    "fix",
                    format!("{j}={v}"),
                    format!("joint {j} is held twice"),
                ));
            }
            let [lo, hi] = self.joints[j - 1].limits;
            if v < lo || v > hi {
                return Err(Error::param(
                    "fix",
                    format!("{j}={v}"),
                    format!("outside joint {j}'s limits [{lo}, {hi}]"),
                ));
            }
            values[j - 1] = Some(v);
        }
        // A joint whose limits are equal cannot move: it is held at that value.
        for (k, j) in self.joints.iter().enumerate() {
            if values[k].is_none() && j.limits[0] == j.limits[1] {
                values[k] = Some(j.limits[0]);
            }
        }
        let mut out_fixed = vec![self.fixed[0]];
        let mut free = Vec::new();
        for (k, j) in self.joints.iter().enumerate() {
            match values[k] {
                Some(v) => {
                    let last = out_fixed.last_mut().expect("non-empty");
                    *last = last.mul(&motion(j.kind, v)).mul(&self.fixed[k + 1]);
                }
                None => {
                    free.push(k);
                    out_fixed.push(self.fixed[k + 1]);
                }
            }
        }
        if free.is_empty() {
            return Err(Error::param(
                "fix",
                format!("{} joints", fixed.len()),
                "every joint is fixed (by `fix` or by equal limits): nothing to solve",
            ));
        }
        if free.len() > MAX_VARS {
            return Err(Error::Robot {
                source_name: self.source.clone(),
                message: format!(
                    "{} free joints: at most {MAX_VARS} can be solved (hold some with --fix)",
                    free.len()
                ),
            });
        }
        let fixed32 = out_fixed.iter().copied().map(Iso::to_f32).collect();
        Ok(FreeChain {
            chain: self.clone(),
            fixed_values: values,
            free,
            fixed: out_fixed,
            fixed32,
        })
    }
}

/// `t ← t · M(q)` in place: a rotation about z turns the first two columns, a
/// translation along z moves the origin along the third (a fifth of a full product).
#[inline(always)]
pub fn apply_motion(t: &mut Iso, kind: JointKind, q: f64) {
    match kind {
        JointKind::Revolute => {
            let (s, c) = q.sin_cos();
            for i in 0..3 {
                let (u, v) = (t.r[i][0], t.r[i][1]);
                t.r[i][0] = c * u + s * v;
                t.r[i][1] = c * v - s * u;
            }
        }
        JointKind::Prismatic => {
            for i in 0..3 {
                t.t[i] += q * t.r[i][2];
            }
        }
    }
}

/// The motion `M(q)` of a joint.
pub fn motion(kind: JointKind, q: f64) -> Iso {
    match kind {
        JointKind::Revolute => Iso::rot_z(q),
        JointKind::Prismatic => Iso::trans(0.0, 0.0, q),
    }
}

/// A chain with some joints held at fixed values: what the colony and the kernels solve over.
#[derive(Clone, Debug, PartialEq)]
pub struct FreeChain {
    /// The full chain.
    pub chain: Chain,
    /// Per joint of the full chain: its fixed value, or `None` when free.
    pub fixed_values: Vec<Option<f64>>,
    /// Indices (0-based) of the free joints in the full chain.
    pub free: Vec<usize>,
    /// `F0 … Fn'` for the free joints only, fixed joints folded in.
    pub fixed: Vec<Iso>,
    /// The same in f32, the kernels' input.
    pub fixed32: Vec<Iso32>,
}

impl FreeChain {
    /// Number of free variables.
    pub fn n(&self) -> usize {
        self.free.len()
    }

    /// The k-th free joint.
    pub fn joint(&self, k: usize) -> &Joint {
        &self.chain.joints[self.free[k]]
    }

    /// FK in f64 over the free variables.
    pub fn fk(&self, x: &[f64]) -> Iso {
        let mut t = self.fixed[0];
        for k in 0..self.free.len() {
            apply_motion(&mut t, self.joint(k).kind, x[k]);
            t = t.mul(&self.fixed[k + 1]);
        }
        t
    }

    /// The pose of every free joint's frame (before its motion) and the tool pose,
    /// for Jacobians.
    pub fn frames(&self, x: &[f64]) -> (Vec<Iso>, Iso) {
        let mut out = Vec::with_capacity(x.len());
        let mut t = self.fixed[0];
        for k in 0..x.len() {
            out.push(t);
            t = t
                .mul(&motion(self.joint(k).kind, x[k]))
                .mul(&self.fixed[k + 1]);
        }
        (out, t)
    }

    /// As [`FreeChain::frames`], into `out` (at least `x.len()` long), without allocating.
    #[inline]
    pub fn frames_into(&self, x: &[f64], out: &mut [Iso]) -> Iso {
        let mut t = self.fixed[0];
        for k in 0..x.len() {
            out[k] = t;
            apply_motion(&mut t, self.joint(k).kind, x[k]);
            t = t.mul(&self.fixed[k + 1]);
        }
        t
    }

    /// FK in f32 over the free variables: the CPU twin of the shader's `fk`.
    #[inline]
    pub fn fk32(&self, x: &[f32]) -> Iso32 {
        let mut t = self.fixed32[0];
        for k in 0..self.free.len() {
            apply_motion32(&mut t, self.joint(k).kind, x[k]);
            t = t.mul(&self.fixed32[k + 1]);
        }
        t
    }

    /// Per free joint: ±1 when it is revolute, the previous free joint is revolute and
    /// their axes are parallel (same or opposite direction) with no joint between, else 0.
    pub fn parallel_signs(&self) -> Vec<f64> {
        (0..self.n())
            .map(|k| {
                if k == 0
                    || self.joint(k).kind != JointKind::Revolute
                    || self.joint(k - 1).kind != JointKind::Revolute
                {
                    return 0.0;
                }
                let zz = self.fixed[k].r[2][2];
                if (zz.abs() - 1.0).abs() < 1e-9 {
                    zz.signum()
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// The full joint vector (fixed joints included) from the free variables.
    pub fn full_q(&self, x: &[f64]) -> Vec<f64> {
        let mut it = x.iter();
        self.fixed_values
            .iter()
            .map(|v| v.unwrap_or_else(|| *it.next().expect("one value per free joint")))
            .collect()
    }

    /// The free variables picked out of a full joint vector.
    pub fn free_of(&self, q: &[f64]) -> Vec<f64> {
        self.free.iter().map(|&k| q[k]).collect()
    }

    /// Whether every free variable of `x` lies within its joint's limits.
    pub fn within_limits(&self, x: &[f64]) -> bool {
        x.iter().enumerate().all(|(k, v)| {
            let [lo, hi] = self.joint(k).limits;
            *v >= lo && *v <= hi
        })
    }

    /// Clamps every free variable of `x` into its joint's limits.
    pub fn clamp_to_limits(&self, x: &mut [f64]) {
        for (k, v) in x.iter_mut().enumerate() {
            let [lo, hi] = self.joint(k).limits;
            *v = v.clamp(lo, hi);
        }
    }

    /// Moves revolute joints of `x` outside their limits by multiples of 2π into
    /// them, where a multiple lands inside (the pose is unchanged).
    pub fn wrap_into_limits(&self, x: &mut [f64]) {
        let tau = std::f64::consts::TAU;
        for (k, v) in x.iter_mut().enumerate() {
            let j = self.joint(k);
            if j.kind != JointKind::Revolute || (*v >= j.limits[0] && *v <= j.limits[1]) {
                continue;
            }
            let w = j.limits[0] + (*v - j.limits[0]).rem_euclid(tau);
            if w <= j.limits[1] {
                *v = w;
            }
        }
    }
}

/// `t ← t · M(q)` in f32.
#[inline(always)]
pub fn apply_motion32(t: &mut Iso32, kind: JointKind, q: f32) {
    match kind {
        JointKind::Revolute => {
            let (s, c) = crate::math::sincos_f32(q);
            t.post_rot_z(s, c);
        }
        JointKind::Prismatic => t.post_trans_z(q),
    }
}

/// Why `q` is not a vector of all joints of `chain`: its length, or a value of a
/// joint that is not finite or (with `limits`) outside its limits. Only the joints
/// `check` holds are looked at (the free ones of a seed: fixed joints are ignored).
pub fn joints_error(chain: &Chain, q: &[f64], limits: bool) -> Option<String> {
    joints_error_of(chain, q, limits, &mut (0..chain.dof()))
}

/// [`joints_error`] over the joints `check` holds only.
pub fn joints_error_of(
    chain: &Chain,
    q: &[f64],
    limits: bool,
    check: &mut dyn Iterator<Item = usize>,
) -> Option<String> {
    if q.len() != chain.dof() {
        return Some(format!(
            "has {} values, the robot has {} joints",
            q.len(),
            chain.dof()
        ));
    }
    for k in check {
        let (v, [lo, hi]) = (q[k], chain.joints[k].limits);
        if !v.is_finite() {
            return Some(format!(
                "joint {} = {} is not finite",
                k + 1,
                crate::text::num(v)
            ));
        }
        if limits && !(v >= lo && v <= hi) {
            return Some(format!(
                "joint {} = {} is outside its limits [{lo}, {hi}]",
                k + 1,
                crate::text::num(v)
            ));
        }
    }
    None
}

/// A uniformly random joint vector within the chain's limits.
pub fn random_q(chain: &Chain, rng: &mut crate::math::SplitMix64) -> Vec<f64> {
    chain
        .joints
        .iter()
        .map(|j| rng.range(j.limits[0], j.limits[1]))
        .collect()
}
