//! Reachability maps: for each voxel of a grid over the workspace, which of a fixed
//! set of orientations the arm reaches at the voxel's centre (Zacharias et al.'s
//! capability maps; the `index` is the share reached).
//!
//! - The orientations are the first `O` points of a super-Fibonacci spiral
//!   ([`orientations`]), the same set at every voxel.
//! - The voxels are solved in Morton (Z-curve) order, block by block; with neighbour
//!   seeding (the default) a query whose orientation a neighbouring voxel already
//!   reached starts from that voxel's solution (its first start, and the pheromone
//!   drawn to it when it fails), so the colony carries what it learnt across
//!   neighbouring voxels.
//! - Queries that surely cannot be reached are rejected before any solve
//!   ([`ReachBound`]): beyond the chain's reach from its first joint, or, for a fully
//!   constrained orientation, with the last joint's origin beyond the reach of the
//!   joints before it. The bounds are sums of link lengths (the triangle
//!   inequality), so they never reject a reachable query.
//! - Query `(v, o)` is the pose with position `centers[v]` and rotation
//!   `orientations[o]`, solved as row `v·O + o` of one set: its answer does not depend
//!   on how the map is split, apart from the seeds its neighbours lend it.

mod bound;
mod check;
mod grid;
mod map;
mod read;
mod resume;
mod sweep;

pub use bound::ReachBound;
pub use check::{ReachCheck, reach_check};
pub use grid::{Grid, MAX_VOXELS, orientations};
pub use map::ReachMap;
pub use read::{check_meta, meta_text, solver_meta};
pub use sweep::{Progress, reach_map, reach_map_from};

use crate::error::{Error, Result};

/// The most orientations a voxel may have.
pub const MAX_ORIENTATIONS: usize = 100_000;

/// How a reachability map is built.
#[derive(Clone, Debug, PartialEq)]
pub struct ReachOptions {
    /// Voxel side (metres).
    pub resolution: f64,
    /// Orientations per voxel ([`orientations`]).
    pub orientations: usize,
    /// `xmin, xmax, ymin, ymax, zmin, zmax`; `None`: the reach's box
    /// ([`ReachBound::bounds`]).
    pub bounds: Option<[f64; 6]>,
    /// Keep every query's solution (`q`, NaN where none).
    pub keep_solutions: bool,
    /// Seed each query from a neighbouring voxel's solution of the same orientation.
    pub neighbours: bool,
    /// Voxels solved together (one call of the solver; seeds come from earlier
    /// blocks of the same segment: [`SEGMENT`] blocks in Morton order).
    pub block: usize,
    /// Solve part `k` of `parts` only (`Some((k, parts))`): the `k`-th of `parts`
    /// runs of whole segments; the other voxels' queries stay unreached and
    /// unrejected. Segments do not lend each other seeds, so the parts of a map,
    /// [`ReachMap::merge`]d, equal the whole map (`None`).
    pub part: Option<(usize, usize)>,
    /// The most memory the build may take (bytes, [`ReachMap::memory`]'s estimate);
    /// more is refused before anything is allocated.
    pub max_memory: u64,
}

pub use crate::io::memory::{DEFAULT_MAX_MEMORY, available_memory, default_max_memory};

/// Blocks a segment: seeds pass between the blocks of one segment only, so that a
/// map split into runs of segments (processes, machines) equals the whole map.
pub const SEGMENT: usize = 64;

impl Default for ReachOptions {
    fn default() -> Self {
        ReachOptions {
            resolution: 0.05,
            orientations: 50,
            bounds: None,
            keep_solutions: false,
            neighbours: true,
            block: 64,
            part: None,
            max_memory: default_max_memory(),
        }
    }
}

/// The options' own checks (the grid checks its bounds and resolution).
fn check(opts: &ReachOptions) -> Result<()> {
    if let Some((k, parts)) = opts.part
        && (parts == 0 || k >= parts)
    {
        return Err(Error::param(
            "part",
            format!("{k} of {parts}"),
            "need part k < parts (counted from 0)",
        ));
    }
    if opts.orientations == 0 || opts.orientations > MAX_ORIENTATIONS {
        return Err(Error::param(
            "orientations",
            opts.orientations,
            format!("need 1 to {MAX_ORIENTATIONS}"),
        ));
    }
    Ok(())
}
