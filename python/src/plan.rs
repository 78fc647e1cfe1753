//! Cartesian paths planned whole.

use crate::args::*;
use crate::solver::PySolver;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

#[pymethods]
impl PySolver {
    /// A Cartesian path planned whole (`antik::Solver::plan_poses`): flat pose
    /// rows as `solve_flat` takes them; returns the chosen joints (N·n, NaN where
    /// a waypoint has none), per waypoint its segment (-1: none), step, jump flag,
    /// rung size and free-axis angle (NaN without one), and the jumps, cost,
    /// segments, state cost and smoothed waypoints. `state` holds the weights of
    /// the margin, manipulability and clearance terms.
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (poses, width, max_step, cost, weights, edge_check, free_axis, free_range, free_step, state=[0.0, 0.0, 0.0], smooth=30, resample=10, max_memory=None, start=None, jump_cost="step"))]
    fn plan_flat<'py>(
        &self,
        py: Python<'py>,
        poses: PyReadonlyArray1<'py, f64>,
        width: usize,
        max_step: f64,
        cost: &str,
        weights: Option<Vec<f64>>,
        edge_check: Option<f64>,
        free_axis: Option<&str>,
        free_range: [f64; 2],
        free_step: f64,
        state: [f64; 3],
        smooth: usize,
        resample: usize,
        max_memory: Option<u64>,
        start: Option<Vec<f64>>,
        jump_cost: &str,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<i64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<i64>>,
        Bound<'py, PyArray1<f64>>,
        (usize, f64, usize, f64, usize),
    )> {
        check_width(width, poses.len(), "poses")?;
        let flat = poses.as_slice()?.to_vec();
        let targets: Vec<Option<glam::DAffine3>> = flat
            .chunks(width)
            .map(|v| antik::io::poses::target_from_row(v).ok())
            .collect();
        let cost = antik::StepCost::named(cost, weights).map_err(|_| {
            PyValueError::new_err(format!(
                "cost `{cost}`: expected \"l2\", \"linf\" or \"weighted\" (weighted takes weights, the others none)"
            ))
        })?;
        let free_axis = match free_axis {
            None => None,
            Some(name) => Some(antik::FreeAxis::axis_named(name).ok_or_else(|| {
                PyValueError::new_err(format!("free_axis: expected 'x', 'y' or 'z', got {name:?}"))
            })?),
        };
        let opts = antik::PathOptions {
            max_step,
            cost,
            edge_check,
            free_axis: free_axis.map(|axis| antik::FreeAxis {
                axis,
                range: free_range,
                step: free_step,
            }),
            state: antik::StateCost {
                margin: state[0],
                manipulability: state[1],
                clearance: state[2],
            },
            smooth,
            resample,
            max_memory: mib_or_default(max_memory),
            start,
            jump_cost: jump_cost.parse().map_err(to_py)?,
        };
        let plan = py
            .detach(|| self.inner.plan_poses(&targets, &opts))
            .map_err(to_py)?;
        let n = self.n;
        let q: Vec<f64> = plan
            .q
            .iter()
            .flat_map(|q| q.clone().unwrap_or_else(|| vec![f64::NAN; n]))
            .collect();
        let p = &plan.plan;
        let segment: Vec<i64> = p
            .segment
            .iter()
            .map(|s| s.map_or(-1, |v| v as i64))
            .collect();
        let rungs: Vec<i64> = plan.rungs.iter().map(|&r| r as i64).collect();
        let angle: Vec<f64> = plan.angle.iter().map(|a| a.unwrap_or(f64::NAN)).collect();
        Ok((
            q.into_pyarray(py),
            segment.into_pyarray(py),
            p.step.clone().into_pyarray(py),
            p.jump.clone().into_pyarray(py),
            rungs.into_pyarray(py),
            angle.into_pyarray(py),
            (p.jumps, p.cost, p.segments, p.state, plan.smoothed),
        ))
    }
}
