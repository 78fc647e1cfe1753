//! What a kernel reads: the walk spec of a batch (the chain, the encoding, the
//! targets and the ants' parameters, fixed over its iterations), the layout of the
//! pheromone tables and packed paths, and what one ant yields ([`AntScore`]). Shared
//! by the CPU twins ([`super::walk`], [`super::local`]) and `shaders/walk.wgsl`.

use super::encoding::{EncodingKind, VarCodec32};
use crate::math::Iso32;
use crate::robot::JointKind;
use serde::Serialize;

/// Where pheromone sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PheromoneModel {
    /// The paper's: on the edge from digit i of column c−1 to digit r of column c
    /// (a 10×10 matrix per column pair, 10 values from Start).
    Edges,
    /// One value per (column, digit), whatever the previous digit: a departure that
    /// keeps what was learnt about later columns when an ant deviates early.
    Positional,
}

impl PheromoneModel {
    /// The shaders' code.
    pub fn code(self) -> u32 {
        match self {
            PheromoneModel::Edges => 0,
            PheromoneModel::Positional => 1,
        }
    }
}

/// Pheromone values of one column with edge pheromone: a 10×10 matrix (row = the
/// previous digit). With positional pheromone a column has one row of 10.
pub const fn block(model: PheromoneModel) -> usize {
    match model {
        PheromoneModel::Edges => 100,
        PheromoneModel::Positional => 10,
    }
}

/// Everything about a batch that stays fixed over its iterations.
#[derive(Clone, Debug)]
pub struct WalkSpec {
    /// Kinds of the free joints.
    pub kinds: Vec<JointKind>,
    /// `F0 … Fn` of the reduced chain in f32.
    pub fixed32: Vec<Iso32>,
    /// Decode parameters of each variable.
    pub vars: Vec<VarCodec32>,
    /// Encoding.
    pub encoding: EncodingKind,
    /// Pheromone placement.
    pub pheromone: PheromoneModel,
    /// Digits per variable.
    pub d: usize,
    /// Ants per group.
    pub ants: usize,
    /// 32-bit seed.
    pub seed: u32,
    /// Target pose of every problem.
    pub targets: Vec<Iso32>,
    /// Random-stream key of every problem ([`super::rng::row_key`] of its global row).
    pub keys: Vec<u32>,
    /// Local-search steps per ant after the walk (0 = the paper's pure colony).
    pub local_steps: u32,
    /// Initial damping λ of the local search.
    pub lambda: f32,
    /// The local search stops once the squared error is below this.
    pub ls_done: f32,
    /// The local search stops when, after two or more steps, the squared error is
    /// above this times that of two steps before (and above 10⁶·`ls_done`); 0 = never.
    pub ls_stall: f32,
    /// Partial poses: 1 for every constrained axis of the target's frame (x, y, z,
    /// rx, ry, rz), 0 for a free one. The local search then minimises the masked
    /// error in the target's frame, and F's error is that error's 1-norm
    /// ([`crate::kernel::objective::pose_err32`]); `None` is the whole pose, with the
    /// paper's ‖A − T‖₁.
    pub mask: Option<[f32; 6]>,
    /// Lazy ants: a problem's step needs its ants only up to the first whose local
    /// search converged ([`hit`]); a backend may skip the ants after it.
    pub lazy: bool,
    /// With a collision model: the obstacles and the moving spheres, whose
    /// penetration F and the position error pay for ([`super::world`]).
    pub world: Option<std::sync::Arc<KernelWorld>>,
}

/// The obstacles and the moving collision spheres, as the kernels read them (made
/// by [`super::world`], which also evaluates them).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct KernelWorld {
    /// Per sphere of the model: the free variable after whose motion it moves
    /// (0-based), or [`NONE`].
    pub joint: Vec<u32>,
    /// Per sphere: its centre in the frame after that motion (the base frame for
    /// [`NONE`]), and its radius.
    pub spheres: Vec<[f32; 4]>,
    /// Per obstacle, 16 values: its code, then (cuboid) rotation rows, origin, half
    /// dimensions; (sphere) centre, radius; (capsule) both ends, radius; (cylinder)
    /// rotation rows, origin, radius, half height; (half-space) normal, point.
    pub shapes: Vec<[f32; 16]>,
    /// Self-collision, link by link: per link with spheres in a checked pair, a
    /// sphere about all its spheres (radius grown by the link's buffer) in the frame
    /// of [`KernelWorld::bound_joint`] ([`NONE`]: the base frame), the broad phase.
    pub bounds: Vec<[f32; 4]>,
    /// Per bound: the free variable it moves after, or [`NONE`].
    pub bound_joint: Vec<u32>,
    /// Per pair of links whose distance the joints change: both bounds and the
    /// range `[start, end)` of [`KernelWorld::pairs`] between them.
    pub links: Vec<[u32; 4]>,
    /// Per pair of spheres checked: both spheres and the distance of their centres
    /// below which they collide (the radii and both links' buffers).
    pub pairs: Vec<(u32, u32, f32)>,
    /// The activation margin: the local search pays for every check closer than
    /// this (metres); F and the reported error pay for penetration only.
    pub margin: f32,
}

/// [`KernelWorld::joint`] of a sphere that no free joint moves (its centre is in the
/// base frame): it counts in self pairs only.
pub const NONE: u32 = u32::MAX;

/// Whether an ant's local search converged: its squared 6-vector error, from its
/// reported position and rotation errors, is below `ls_done`. The host and every
/// backend decide it by this one formula on the same numbers.
#[inline(always)]
pub fn hit(s: &AntScore, ls_done: f32) -> bool {
    s.pos * s.pos + s.rot * s.rot < ls_done
}

/// The score of an ant a lazy backend skipped (never ranked above a walked one).
pub const SKIPPED: AntScore = AntScore {
    f: f32::NEG_INFINITY,
    err: f32::INFINITY,
    pos: f32::INFINITY,
    rot: f32::INFINITY,
};

impl WalkSpec {
    /// The ants of a problem's step that count: all `m`, or with lazy ants those up
    /// to and including the first that converged.
    pub fn valid_ants(&self, scores: &[AntScore]) -> usize {
        if self.lazy && self.local_steps > 0 {
            scores
                .iter()
                .position(|s| hit(s, self.ls_done))
                .map_or(scores.len(), |a| a + 1)
        } else {
            scores.len()
        }
    }
}

/// What one ant's step yields besides its path: F and ‖A − T‖₁ (eq. 4) at the ant's
/// final point, and with local search that point's position error and rotation
/// angle (−1 without: the pure colony does not compute them), all in f32.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AntScore {
    /// Objective F.
    pub f: f32,
    /// `‖A − T‖₁`.
    pub err: f32,
    /// Position error (robot units).
    pub pos: f32,
    /// Rotation error (rad).
    pub rot: f32,
}

impl WalkSpec {
    /// Number of free variables.
    pub fn n(&self) -> usize {
        self.kinds.len()
    }
    /// Columns of a path.
    pub fn columns(&self) -> usize {
        self.d * self.n()
    }
    /// u32 words of a packed path (8 digits a word).
    pub fn words(&self) -> usize {
        self.columns().div_ceil(8)
    }
    /// Pheromone values per problem.
    pub fn table_len(&self) -> usize {
        self.columns() * block(self.pheromone)
    }
    /// Number of problems.
    pub fn problems(&self) -> usize {
        self.targets.len()
    }
}

/// Index of the pheromone on the move into column `c` from digit `prev`, to digit `r`.
#[inline(always)]
pub fn edge_index(model: PheromoneModel, c: usize, prev: u32, r: u32) -> usize {
    match model {
        PheromoneModel::Edges => c * 100 + prev as usize * 10 + r as usize,
        PheromoneModel::Positional => c * 10 + r as usize,
    }
}

/// Unpacks digit `c` of a packed path.
#[inline(always)]
pub fn path_digit(path: &[u32], c: usize) -> u32 {
    (path[c / 8] >> (4 * (c % 8))) & 0xF
}

/// Unpacks a whole path.
pub fn unpack_path(path: &[u32], columns: usize) -> Vec<u8> {
    (0..columns).map(|c| path_digit(path, c) as u8).collect()
}
