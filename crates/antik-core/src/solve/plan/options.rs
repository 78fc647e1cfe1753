//! What a plan is asked: [`PathOptions`], the free tool axis and the state cost,
//! and their checks.

use super::PathSolver;
use crate::error::{Error, Result};
use crate::solve::ladder::{JumpCost, StepCost};
use glam::{DAffine3, DVec3};

/// The clearance (robot units) below which [`StateCost::clearance`] costs.
pub const CLEARANCE_SCALE: f64 = 0.1;

/// How [`plan`](super::plan) plans.
#[derive(Clone, Debug, PartialEq)]
pub struct PathOptions {
    /// A jump is a step in which some joint moves more than this (default 0.5).
    pub max_step: f64,
    /// The cost of a step (default [`StepCost::L2`]).
    pub cost: StepCost,
    /// With a collision model: check every step at the joints between, every this
    /// much of the largest joint change (at least `max_step` / [`MAX_EDGE_CHECKS`]);
    /// a step that collides counts as a jump.
    pub edge_check: Option<f64>,
    /// Sample the rotation about a tool axis at each waypoint.
    pub free_axis: Option<FreeAxis>,
    /// A cost of each chosen solution, added to the steps' (default none).
    pub state: StateCost,
    /// Where the rungs are samples (no closed form gives every branch): sweeps of
    /// smoothing of the chosen path along the self-motion, and about the free axis
    /// (default 30; 0: none).
    pub smooth: usize,
    /// Where the rungs are samples: fresh samples every this many waypoints (1:
    /// every waypoint), and at any waypoint no track reaches; between them each
    /// rung holds the tracks, every solution of the waypoint before carried on to
    /// this one by a local solve (default 10).
    pub resample: usize,
    /// The most memory (bytes) the plan may take, estimated before anything is
    /// allocated ([`plan_bytes`](super::plan_bytes); default
    /// [`crate::memory::default_max_memory`], 4 GiB or what the machine has if less):
    /// a longer path is refused, naming this option.
    pub max_memory: u64,
    /// The robot's joints before the path (all joints; MoveIt's Cartesian paths
    /// start from the current state): the step from them to the first waypoint
    /// counts in the cost (not as a jump), so the plan starts at the branch and 2π
    /// copy nearest them. Without one, plans of equal cost go to the copies
    /// nearest zero.
    pub start: Option<Vec<f64>>,
    /// What a jump's step costs in what the plan minimises (default
    /// [`JumpCost::Step`]: a path that must jump jumps where it moves least;
    /// [`JumpCost::Free`] is far faster where most steps jump, a file of unrelated
    /// poses). The plan's reported cost counts every step either way.
    pub jump_cost: JumpCost,
}

impl Default for PathOptions {
    fn default() -> Self {
        PathOptions {
            max_step: 0.5,
            cost: StepCost::L2,
            edge_check: None,
            free_axis: None,
            state: StateCost::default(),
            smooth: 30,
            resample: 10,
            max_memory: crate::memory::default_max_memory(),
            start: None,
            jump_cost: JumpCost::Step,
        }
    }
}

/// A free rotation about a tool axis, sampled (as Tesseract's `sampleToolZAxis`).
#[derive(Clone, Debug, PartialEq)]
pub struct FreeAxis {
    /// The axis in the tool's frame (unit).
    pub axis: [f64; 3],
    /// The range of angles (rad), `[from, to]`.
    pub range: [f64; 2],
    /// The step between sampled angles (rad).
    pub step: f64,
}

/// The most sweeps of smoothing ([`PathOptions::smooth`]).
pub const MAX_SMOOTH: usize = 10_000;

/// The most configurations checked between two waypoints by the edge check
/// ([`PathOptions::edge_check`] is at least `max_step` over this).
pub const MAX_EDGE_CHECKS: usize = 10_000;

/// The largest weight of a state cost term ([`StateCost`]): each term is at most
/// its weight a waypoint, so the plan's sum stays finite.
pub const MAX_STATE_WEIGHT: f64 = 1e9;

/// A state cost: per chosen solution, the sum of each term in [0, 1] times its
/// weight (all weights 0 by default: none), each weight at most
/// [`MAX_STATE_WEIGHT`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StateCost {
    /// Weight of 1 − 2 × the margin to the limits (0 with every joint at the centre
    /// of its range, 1 with one at a limit; the margin of [`crate::solve::Prefer::Margin`]).
    pub margin: f64,
    /// Weight of 1 / (1 + Yoshikawa's manipulability).
    pub manipulability: f64,
    /// Weight of max(0, 1 − clearance / [`CLEARANCE_SCALE`]) (1 in contact, 0 at
    /// 0.1 robot units and beyond); needs a collision model.
    pub clearance: f64,
}

/// `TERM=WEIGHT,…` (`margin`, `manipulability`, `clearance`; each at most once,
/// each weight a number ≥ 0): the state cost of `antik path --state-cost`. The
/// error names the term at fault; the caller names the option.
impl std::str::FromStr for StateCost {
    type Err = String;

    fn from_str(text: &str) -> std::result::Result<StateCost, String> {
        let mut s = StateCost::default();
        let mut seen = Vec::new();
        for term in text.split(',') {
            let Some((name, w)) = term.split_once('=') else {
                return Err(format!("`{term}`: expected TERM=WEIGHT"));
            };
            let w: f64 = match w.trim().parse() {
                Ok(w) if f64::is_finite(w) && w >= 0.0 => w,
                _ => return Err(format!("`{term}`: the weight must be a number ≥ 0")),
            };
            let name = name.trim();
            if seen.contains(&name) {
                return Err(format!("`{name}`: given twice"));
            }
            seen.push(name);
            match name {
                "margin" => s.margin = w,
                "manipulability" => s.manipulability = w,
                "clearance" => s.clearance = w,
                other => {
                    return Err(format!(
                        "`{other}`: expected margin, manipulability or clearance"
                    ));
                }
            }
        }
        Ok(s)
    }
}

impl StateCost {
    pub(super) fn is_none(&self) -> bool {
        self.margin == 0.0 && self.manipulability == 0.0 && self.clearance == 0.0
    }

    /// The state cost of `q` (all joints).
    pub(super) fn of(&self, solver: &dyn PathSolver, q: &[f64]) -> f64 {
        if self.is_none() {
            return 0.0;
        }
        let free = solver.free_chain();
        let x = free.free_of(q);
        let mut c = 0.0;
        if self.margin > 0.0 {
            c += self.margin * (1.0 - 2.0 * crate::solve::margin(free, &x));
        }
        if self.manipulability > 0.0 {
            let m = crate::solve::manipulability(free, &x);
            c += self.manipulability / (1.0 + m);
        }
        if let (true, Some(model)) = (self.clearance > 0.0, &solver.options().collision) {
            let d = model
                .closest(&model.centers(&free.chain, q))
                .map_or(f64::INFINITY, |k| k.clearance);
            c += self.clearance * (1.0 - d / CLEARANCE_SCALE).clamp(0.0, 1.0);
        }
        c
    }
}

impl PathOptions {
    /// Checks the options for `solver`; the sampled angles (`[0]` without a free
    /// axis).
    pub(super) fn check(&self, solver: &dyn PathSolver) -> Result<Vec<f64>> {
        let dof = solver.free_chain().chain.dof();
        let collision = solver.options().collision.is_some();
        if !(self.max_step.is_finite() && self.max_step > 0.0) {
            return Err(Error::param(
                "max_step",
                crate::text::num(self.max_step),
                "must be a positive number (rad, or robot units)",
            ));
        }
        if let StepCost::Weighted(w) = &self.cost
            && (w.len() != dof || w.iter().any(|v| !(v.is_finite() && *v > 0.0)))
        {
            return Err(Error::param(
                "weights",
                format!("{w:?}"),
                format!("need one positive number for each of the {dof} joints"),
            ));
        }
        if let Some(e) = self.edge_check {
            if !(e.is_finite() && e > 0.0) {
                return Err(Error::param(
                    "edge_check",
                    crate::text::num(e),
                    "must be a positive step",
                ));
            }
            if !collision {
                return Err(Error::param(
                    "edge_check",
                    crate::text::num(e),
                    "means nothing without a collision model (spheres or a world)",
                ));
            }
            // A step no jump is at most max_step: at most MAX_EDGE_CHECKS checks.
            let floor = self.max_step / MAX_EDGE_CHECKS as f64;
            if e < floor {
                return Err(Error::param(
                    "edge_check",
                    crate::text::num(e),
                    format!(
                        "at most {MAX_EDGE_CHECKS} checks a step: at least max_step / {MAX_EDGE_CHECKS} = {}",
                        crate::text::num(floor)
                    ),
                ));
            }
        }
        self.check_state(collision)?;
        if let Some(q) = &self.start
            && let Some(why) =
                crate::robot::chain::joints_error(&solver.free_chain().chain, q, false)
        {
            return Err(Error::param("start", "", why));
        }
        if self.resample == 0 {
            return Err(Error::param(
                "resample",
                "0",
                "must be 1 (every waypoint) or more",
            ));
        }
        if self.smooth > MAX_SMOOTH {
            return Err(Error::param(
                "smooth",
                self.smooth,
                format!("at most {MAX_SMOOTH} sweeps"),
            ));
        }
        match &self.free_axis {
            None => Ok(vec![0.0]),
            Some(f) => f.angles(),
        }
    }

    fn check_state(&self, collision: bool) -> Result<()> {
        let s = &self.state;
        for (name, w) in [
            ("state_cost margin", s.margin),
            ("state_cost manipulability", s.manipulability),
            ("state_cost clearance", s.clearance),
        ] {
            // Each term is at most the weight a waypoint; a weight beyond 1e9 says
            // nothing more and would overflow the plan's sum.
            if !(w.is_finite() && (0.0..=MAX_STATE_WEIGHT).contains(&w)) {
                return Err(Error::param(
                    name,
                    crate::text::num(w),
                    "must be a weight from 0 to 1e9",
                ));
            }
        }
        if s.clearance > 0.0 && !collision {
            return Err(Error::param(
                "state_cost clearance",
                crate::text::num(s.clearance),
                "needs a collision model (spheres or a world)",
            ));
        }
        Ok(())
    }
}

impl FreeAxis {
    /// The tool axis named `x`, `y` or `z` (any case), as a unit vector.
    pub fn axis_named(name: &str) -> Option<[f64; 3]> {
        ["x", "y", "z"]
            .iter()
            .position(|a| name.eq_ignore_ascii_case(a))
            .map(|k| {
                let mut v = [0.0; 3];
                v[k] = 1.0;
                v
            })
    }

    /// The sampled angles, after checking the axis and the range.
    pub(super) fn angles(&self) -> Result<Vec<f64>> {
        let [a, b] = self.range;
        let norm = self.axis.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !norm.is_finite() || (norm - 1.0).abs() >= 1e-9 {
            return Err(Error::param(
                "free_axis",
                format!("{:?}", self.axis),
                "must be a unit vector",
            ));
        }
        if !(a.is_finite() && b.is_finite() && a <= b && self.step.is_finite() && self.step > 0.0) {
            return Err(Error::param(
                "free_range",
                format!(
                    "[{}, {}] step {}",
                    crate::text::num(a),
                    crate::text::num(b),
                    crate::text::num(self.step)
                ),
                "need finite from ≤ to and a positive step",
            ));
        }
        // A turn about the tool axis: each end within one turn of 0.
        let turn = std::f64::consts::TAU + 1e-9;
        if a.abs() > turn || b.abs() > turn {
            return Err(Error::param(
                "free_range",
                format!("[{}, {}]", crate::text::num(a), crate::text::num(b)),
                "each end must lie within ±2π rad",
            ));
        }
        // Counted in f64: no count that overflows or wraps.
        let n = ((b - a) / self.step + 1e-9).floor() + 1.0;
        if n > 360.0 {
            return Err(Error::param(
                "free_step",
                crate::text::num(self.step),
                format!("{} angles a waypoint: at most 360", crate::text::num(n)),
            ));
        }
        Ok((0..n as usize).map(|i| a + i as f64 * self.step).collect())
    }

    /// The turn by `angle` about the axis.
    pub(super) fn turn(&self, angle: f64) -> DAffine3 {
        DAffine3::from_axis_angle(DVec3::from(self.axis), angle)
    }

    /// The coordinate axis (0, 1, 2 for x, y, z) and its sign, when the axis is
    /// one.
    pub(super) fn coordinate(&self) -> Option<(usize, f64)> {
        let k = (0..3).find(|&k| self.axis[k].abs() == 1.0)?;
        Some((k, self.axis[k]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_state_cost_reads_each_term_once_with_a_weight_of_at_least_0() {
        let s: StateCost = "margin=1, clearance=0.5".parse().unwrap();
        assert_eq!((s.margin, s.manipulability, s.clearance), (1.0, 0.0, 0.5));
        for (text, why) in [
            ("margin", "expected TERM=WEIGHT"),
            ("margin=-1", "≥ 0"),
            ("margin=nan", "≥ 0"),
            ("reach=1", "expected margin, manipulability or clearance"),
            ("margin=1,margin=2", "given twice"),
        ] {
            let e = text.parse::<StateCost>().unwrap_err();
            assert!(e.contains(why), "{text}: {e}");
        }
    }

    #[test]
    fn a_free_axis_is_named_x_y_or_z() {
        assert_eq!(FreeAxis::axis_named("x"), Some([1.0, 0.0, 0.0]));
        assert_eq!(FreeAxis::axis_named("Z"), Some([0.0, 0.0, 1.0]));
        assert_eq!(FreeAxis::axis_named("w"), None);
        assert_eq!(FreeAxis::axis_named(""), None);
    }
}
