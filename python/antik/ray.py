"""Scale-out with Ray Data: solve a dataset of poses over a cluster.

Columns of the dataset: ``row`` (int, the pose's global row index; it keys the
pose's random stream, so every pose gets exactly the answer ``Solver.solve`` gives
it in one process) and ``pose`` (a (4, 4) or (3, 4) float tensor column), or the
seven columns ``x, y, z, qw, qx, qy, qz``. Output columns: ``row``, ``q`` (K, n),
``converged`` (K,), ``pos_err`` (K,), ``rot_err`` (K,), ``iterations``, ``status``.

    import ray, antik.ray
    ds = ray.data.read_parquet("poses.parquet")          # row, x, y, z, qw, qx, qy, qz
    out = antik.ray.solve(ds, {"builtin": "panda"}, solutions=4, concurrency=8)
    out.write_parquet("solutions/")
"""
from __future__ import annotations

import numpy as np

from . import Robot, Solver, merge_reach, reach as _reach
from . import _PLACE_KEYS, _place_core

_QUAT = ("x", "y", "z", "qw", "qx", "qy", "qz")


def _robot(spec) -> Robot:
    if isinstance(spec, str):
        return Robot.builtin(spec)
    if "builtin" in spec:
        return Robot.builtin(spec["builtin"])
    if "urdf" in spec:
        return Robot.from_urdf(spec["urdf"], spec.get("base"), spec.get("tip"))
    if "toml" in spec:
        return Robot.from_toml(spec["toml"])
    raise ValueError(f"robot: expected a built-in name or a dict with builtin, urdf or toml, got {spec!r}")


class SolveBatch:
    """A callable class for ``Dataset.map_batches``: each actor builds its solver
    once (``robot`` is a built-in name or ``{"builtin": …}``, ``{"urdf": path,
    "base": …, "tip": …}``, ``{"toml": path}``; ``opts`` are ``Solver``'s
    keywords) and solves numpy batches."""

    def __init__(self, robot, with_worker: bool = False, **opts):
        self.solver = Solver(_robot(robot), **opts)
        self.with_worker = with_worker

    def __call__(self, batch: dict) -> dict:
        if "pose" in batch:
            col = batch["pose"]
            if isinstance(col, np.ndarray) and col.ndim == 3:
                poses = col.astype(np.float64, copy=False)  # a tensor column: one array
            else:
                poses = np.stack([np.asarray(p, dtype=np.float64) for p in col])
        elif all(c in batch for c in _QUAT):
            poses = np.stack([np.asarray(batch[c], dtype=np.float64) for c in _QUAT], axis=1)
        else:
            raise ValueError("batch: need a `pose` column or the columns x, y, z, qw, qx, qy, qz")
        if "row" not in batch:
            raise ValueError("batch: need a `row` column (the pose's global row index)")
        rows = np.asarray(batch["row"]).astype(np.uint64)
        r = self.solver.solve(poses, rows=rows)
        # Every batch has the same K columns (with solutions="all" a call's K is its
        # most solutions of one pose): pad to the solver's.
        k = self.solver.solutions

        def pad(a, fill):
            if a is None or a.shape[1] >= k:
                return a
            width = [(0, 0), (0, k - a.shape[1])] + [(0, 0)] * (a.ndim - 2)
            return np.pad(a, width, constant_values=fill)

        r.q, r.converged = pad(r.q, np.nan), pad(r.converged, False)
        r.pos_err, r.rot_err = pad(r.pos_err, np.nan), pad(r.rot_err, np.nan)
        r.clearance = pad(r.clearance, np.nan)
        out = {
            "row": rows.astype(np.int64),
            "q": r.q,
            "converged": r.converged,
            "pos_err": r.pos_err,
            "rot_err": r.rot_err,
            "iterations": r.iterations,
            "status": np.asarray(r.status, dtype=object),
        }
        if r.clearance is not None:
            out["clearance"] = r.clearance
        if self.with_worker:
            import os

            out["worker"] = np.full(len(rows), os.getpid(), dtype=np.int64)
        return out


def solve(dataset, robot, batch_size: int = 4096, concurrency: int = 2, **opts):
    """Solves every pose of a Ray ``Dataset`` with ``concurrency`` actors; returns
    the dataset of solutions (see the module docs for the columns; with
    ``with_worker=True`` also the solving process's id, ``worker``)."""
    return dataset.map_batches(
        SolveBatch,
        fn_constructor_args=(robot,),
        fn_constructor_kwargs=opts,
        batch_size=batch_size,
        batch_format="numpy",
        concurrency=concurrency,
    )


def _reach_part(robot, k, parts, opts):
    return _reach(_robot(robot), part=(k, parts), **opts)


def reach(robot, parts: int = 4, **opts) -> dict:
    """A reachability map (``antik.reach``'s arrays) split into ``parts`` runs of
    voxel segments, each solved by a Ray task, then merged: equal to the
    one-process map (segments lend each other no seeds). ``robot`` as for
    ``solve``; ``opts`` are ``antik.reach``'s keywords."""
    import ray

    if int(parts) < 1:
        raise ValueError(f"parts {parts}: need at least 1")
    task = ray.remote(_reach_part)
    refs = [task.remote(robot, k, int(parts), opts) for k in range(int(parts))]
    return merge_reach(ray.get(refs))



def _confirm_part(robot, flat, width, bases, mount, solver_options):
    solver = Solver(_robot(robot), **solver_options)
    q, reached = solver._core.place_confirm(flat, width, bases, mount)
    return np.asarray(q), np.asarray(reached)


def place(robot, tasks, parts: int = 4, **opts) -> dict:
    """``antik.place`` with the confirmation of the vote's top candidates spread
    over ``parts`` Ray tasks (the vote and the climb here). Task t is solved as row
    t at every base, so the result equals ``antik.place``'s. ``robot`` as for
    ``solve``; ``opts`` are ``antik.place``'s keywords (with ``Solver``'s)."""
    import ray

    if int(parts) < 1:
        raise ValueError(f"parts {parts}: need at least 1")
    r = _robot(robot)
    solver_options = {k: v for k, v in opts.items() if k not in _PLACE_KEYS}
    if opts.get("map") is None:
        # Built once here, for the vote and for the climb.
        opts["map"] = Solver(r, **solver_options)._core.place_map(
            float(opts.get("map_resolution", 0.05)), int(opts.get("map_orientations", 50)))
    flat, width, mount, v = _place_core(r, tasks, top_only=True, **opts)
    bases = np.asarray(v["top_bases"], dtype=np.float64).reshape(-1, 4)
    chunks = [c for c in np.array_split(bases, int(parts)) if len(c)]
    task = ray.remote(_confirm_part)
    refs = [task.remote(robot, flat, width, np.ascontiguousarray(c).reshape(-1), mount,
                        solver_options) for c in chunks]
    got = ray.get(refs)
    q = np.ascontiguousarray(np.concatenate([g[0] for g in got]))
    reached = np.ascontiguousarray(np.concatenate([g[1] for g in got]))
    return _place_core(r, tasks, top=(q, reached), **opts)
