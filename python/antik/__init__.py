"""antik: batch inverse kinematics for serial arms.

A memetic fuzzy ant colony (every ant refines its own point by a few
Levenberg-Marquardt steps) on the GPU (wgpu: Vulkan, Metal, DX12) or the CPU,
with an f64 polish; every returned joint vector is inside the joint limits.

>>> import numpy as np, antik
>>> robot = antik.Robot.builtin("puma560")
>>> T = robot.fk(np.array([0.3, -0.5, 0.2, 0.1, 0.4, -0.2]))
>>> out = antik.Solver(robot, backend="cpu").solve(T[None])
>>> bool(out.converged[0, 0])
True
"""
from __future__ import annotations

import json
import os
import warnings

import numpy as np

from . import _antik

__all__ = ["Robot", "Solver", "Result", "BUILTINS", "reach", "merge_reach", "place", "view", "View",
           "spheres", "Tree", "TargetSolver", "TargetResult"]

BUILTINS = list(_antik.BUILTINS)


class Robot:
    """A serial arm: ``Robot.builtin(name)``, ``Robot.from_urdf(path, base, tip)`` or
    ``Robot.from_toml(path)``.

    ``n`` is the number of joints, ``limits`` an (n, 2) array of [lower, upper]
    (rad, or robot units for prismatic joints), ``fk(q)`` the tool pose(s).
    """

    def __init__(self, core):
        if not isinstance(core, _antik.Robot):
            raise TypeError(
                f"Robot({core!r}): make a robot with Robot.builtin(name), "
                "Robot.from_urdf(path, base, tip) or Robot.from_toml(path)")
        self._core = core

    @staticmethod
    def builtin(name: str) -> "Robot":
        """A built-in arm by name (any case): one of ``antik.BUILTINS``."""
        return Robot(_antik.Robot.builtin(name))

    @staticmethod
    def from_urdf(path, base: str | None = None, tip: str | None = None) -> "Robot":
        """The chain of a URDF file from link ``base`` (default: the root) to
        ``tip`` (default: the single leaf). Raises FileNotFoundError or ValueError
        naming the file, joint and field."""
        return Robot(_antik.Robot.from_urdf(str(path), base, tip))

    @staticmethod
    def from_toml(path) -> "Robot":
        """A TOML DH robot file (format in docs/FORMATS.md)."""
        return Robot(_antik.Robot.from_toml(str(path)))

    @property
    def n(self) -> int:
        """Number of joints."""
        return self._core.n

    @property
    def name(self) -> str:
        return self._core.name

    @property
    def limits(self) -> np.ndarray:
        """(n, 2) array of [lower, upper] joint limits."""
        return np.asarray(self._core.limits_flat(), dtype=np.float64).reshape(self.n, 2)

    def fk(self, q) -> np.ndarray:
        """Tool pose of joint values ``q``: shape (n,) gives (4, 4), (N, n) gives
        (N, 4, 4). Raises ValueError on a wrong shape or a non-finite value."""
        a = np.asarray(q, dtype=np.float64)
        if a.ndim not in (1, 2) or a.shape[-1] != self.n:
            raise ValueError(f"q: expected shape ({self.n},) or (N, {self.n}), got {a.shape}")
        flat = np.ascontiguousarray(a.reshape(-1))
        m = np.asarray(self._core.fk_flat(flat)).reshape(-1, 4, 4)
        return m[0] if a.ndim == 1 else m

    def sample(self, count: int, seed: int = 0, near_limit: int = 0, fix=None,
               unreachable: bool = False):
        """``count`` random poses, as ``antik sample`` writes them: FK of uniformly random
        joints inside the limits (reachable by construction), ``near_limit`` joints
        of each within 0.5 % of their range from a limit, the joints of ``fix``
        ({joint (1-based): value}) held, and with ``unreachable`` the position pushed
        out to 1.2–2 times the arm's reach. Returns ``(poses, q)``: (count, 7) ``x y z
        qw qx qy qz`` (as ``solve`` takes them) and the (count, n) joints they came
        from. The same seed gives the same poses as ``antik sample --seed``."""
        for name, v in (("count", count), ("seed", seed), ("near_limit", near_limit)):
            if isinstance(v, bool) or int(v) != v or v < 0:
                raise ValueError(f"{name}: expected a whole number ≥ 0, got {v!r}")
        fixes = [(int(j), float(v)) for j, v in (fix or {}).items()]
        poses, q = self._core.sample_flat(int(count), int(seed), int(near_limit), fixes,
                                          bool(unreachable))
        return np.asarray(poses).reshape(-1, 7), np.asarray(q).reshape(-1, self.n)

    def with_tool(self, link: str, pose) -> "Robot":
        """The robot with its tool frame (a torch's tip, a gripper's TCP) at ``pose``
        (``x y z qw qx qy qz``) in the frame of ``link``, a link that moves with the
        last joint: ``fk`` and ``Solver`` then work on that frame, as ``--tool
        LINK=x,y,z,qw,qx,qy,qz``. ValueError names the link or the bad pose."""
        p = [float(v) for v in np.asarray(pose, dtype=np.float64).reshape(-1)]
        if len(p) != 7:
            raise ValueError(f"pose: expected 7 values x y z qw qx qy qz, got {len(p)}")
        return Robot(self._core.with_tool(str(link), p))

    @property
    def source(self) -> str:
        """Where the robot was read from: its file, or ``built-in NAME``."""
        return self._core.source

    @staticmethod
    def from_urdf_tree(path) -> "Tree":
        """A URDF file loaded whole, as a :class:`Tree` (two arms on a torso, a
        humanoid, a hand), for several targets at once."""
        return Tree.from_urdf(path)

    def __repr__(self) -> str:
        return repr(self._core)


class Result:
    """Solutions of N poses, K solutions each, n joints, in the conventions of
    cuRobo and pytorch_kinematics:

    - ``q``: (N, K, n) joint values, NaN where a pose has fewer than K solutions
      (a pose without a solution holds its best attempt in slot 0); K is
      ``solutions``, or with ``solutions="all"`` the most solutions of one pose in
      the call;
    - ``converged``: (N, K) bool, both tolerances met inside the limits;
    - ``pos_err``, ``rot_err``: (N, K) position (robot units) and rotation (rad) errors;
    - ``iterations``: (N,) colony iterations;
    - ``status``: list of N strings, ``ok``, ``no-solution`` or ``invalid: ...``
      (and ``branch-change`` from ``Solver.solve_trajectory``);
    - ``max_step``: (N,) each pose's largest joint change from the previous one,
      from ``Solver.solve_trajectory`` (``None`` from ``solve``);
    - ``clearance``: (N, K) with a collision model (``Solver(spheres=...)``): each
      solution's signed clearance from the world and the robot itself (robot units,
      negative in collision; NaN where absent), ``None`` without one;
    - ``branch``, ``sigma_min``: (N, K) with the branch search (``solutions="all"``
      on a chain of at most six free joints, no collision model): each converged
      solution's label (``"s+e-w+"``: shoulder, elbow (``e+`` up) and wrist signs,
      ``""`` elsewhere) and the smallest singular value of its Jacobian (unitless,
      0 at a singularity; NaN elsewhere); ``None`` otherwise.
    """

    def __init__(self, q, converged, pos_err, rot_err, iterations, status):
        self.q = q
        self.converged = converged
        self.pos_err = pos_err
        self.rot_err = rot_err
        self.iterations = iterations
        self.status = status
        self.max_step = None
        self.clearance = None
        self.branch = None
        self.sigma_min = None

    @property
    def success(self) -> np.ndarray:
        """(N,) bool: the pose has at least one converged solution."""
        return self.converged.any(axis=1)

    def __len__(self) -> int:
        return len(self.status)

    def __repr__(self) -> str:
        n = len(self)
        ok = int(self.success.sum())
        return f"antik.Result({n} poses, {ok} converged, q {self.q.shape})"


def _poses_to_rows(poses):
    """(N, 4, 4), (N, 3, 4) or (N, 7) [x y z qw qx qy qz] -> (flat float64 rows,
    values a row): 7, 16 or 12, each row checked and converted in Rust by the
    library's one pose rule (``antik::io::poses::target_from_row``)."""
    a = np.asarray(poses)
    if a.dtype.kind != "f":
        raise ValueError(f"poses: expected float32 or float64, got {a.dtype}")
    a = a.astype(np.float64, copy=False)
    if a.ndim == 2 and a.shape[1] == 7:
        return np.ascontiguousarray(a).reshape(-1), 7
    if a.ndim == 3 and a.shape[1:] in ((4, 4), (3, 4)):
        bad = ~np.isfinite(a).reshape(len(a), a.shape[1] * a.shape[2]).all(axis=1)
        if bad.any():
            raise ValueError(f"poses: row {int(np.argmax(bad))} is not finite")
        return np.ascontiguousarray(a).reshape(-1), a.shape[1] * a.shape[2]
    raise ValueError(f"poses: expected shape (N, 4, 4), (N, 3, 4) or (N, 7), got {a.shape}")


def _rows(rows, n: int) -> np.ndarray:
    """Global row indices: (n,) whole numbers, at least 0 (no silent casts)."""
    r = np.asarray(rows)
    if r.shape != (n,):
        raise ValueError(f"rows: expected shape ({n},), got {r.shape}")
    if r.dtype.kind == "u":
        return np.ascontiguousarray(r.astype(np.uint64))
    if r.dtype.kind not in "if":
        raise ValueError(f"rows: expected whole numbers, got dtype {r.dtype}")
    bad = ~np.isfinite(r) | (r < 0) | (r != np.floor(r)) if r.dtype.kind == "f" else r < 0
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"rows: row {i} is {r[i]!r}, not a whole number at least 0")
    return np.ascontiguousarray(r.astype(np.uint64))


def _yaml_text(value, what):
    """A sphere model or world given as a dict (cuRobo's schema; numpy arrays and
    numbers allowed inside) as JSON text, which the YAML reader takes."""
    def plain(v):
        if isinstance(v, dict):
            return {str(k): plain(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [plain(x) for x in v]
        if isinstance(v, np.ndarray):
            return plain(v.tolist())
        if isinstance(v, (np.floating, np.integer)):
            return v.item()
        if isinstance(v, (str, int, float, bool)) or v is None:
            return v
        raise TypeError(f"{what}: {type(v).__name__} values are not allowed in the dict")
    return json.dumps(plain(value), allow_nan=True)


def _world_columns(world):
    """A world dict whose shape kinds may also be given as columns of arrays, one row
    an obstacle (``{"cuboid": {"dims": (N, 3), "pose": (N, 7)}, "sphere": {"radius":
    (M,), "position": (M, 3)}}``), in the named form (``cuboid0``, ``cuboid1``, ...)."""
    if not isinstance(world, dict):
        return world
    out = {}
    for kind, shapes in world.items():
        if isinstance(shapes, dict) and shapes and not any(isinstance(v, dict) for v in shapes.values()):
            cols = {k: np.asarray(v, dtype=float) for k, v in shapes.items()}
            lengths = {len(c) if c.ndim else 1 for c in cols.values()}
            if len(lengths) != 1:
                raise ValueError(f"world {kind}: columns of different lengths {sorted(lengths)}")
            n = lengths.pop()
            out[kind] = {f"{kind}{i}": {k: (c[i] if c.ndim else c) for k, c in cols.items()} for i in range(n)}
        else:
            out[kind] = shapes
    return out


def _path_or_text(spheres, world, self_collision, margin):
    """The binding's (spheres path, world path, self_collision, margin, spheres text,
    world text)."""
    def split(v, what):
        if v is None:
            return None, None
        if isinstance(v, dict):
            return None, _yaml_text(v, what)
        return os.fspath(v), None
    sp, st = split(spheres, "spheres")
    wp, wt = split(_world_columns(world), "world")
    return sp, wp, bool(self_collision), None if margin is None else float(margin), st, wt


class Solver:
    """Solves batches of target poses for one robot.

    ``Solver(robot, backend="auto", pos_tol=1e-5, rot_tol=1e-4, solutions=1,
    seed=1, max_iter=64, fix=None, prefer="first", tol=None, position_only=False,
    budget_ms=None)``:
    ``backend`` is ``"cpu"``,
    ``"gpu"`` or ``"auto"`` (a hardware GPU when there is one). ``spheres`` (a sphere
    model, cuRobo's robot-config schema) and ``world`` (cuRobo's world schema), each
    a YAML path or a dict of that schema (numpy arrays allowed inside; a world's
    shapes also as columns, ``{"cuboid": {"dims": (N, 3), "pose": (N, 7)}}``), make every
    solution collision-free (status ``collision`` when the best attempt meets the
    pose but collides); a ``world`` without ``spheres`` takes the robot's spheres
    from its URDF's geometry (``<collision>`` primitives covered within 0.02, meshes
    fitted within 0.01; ``<visual>`` where a link has none, with a warning), mesh
    files found through ``package_paths={"NAME": dir}`` (for ``package://NAME/…``),
    then ``ROS_PACKAGE_PATH``, then a folder NAME above the URDF's; ``srdf`` (MoveIt's
    SRDF path): its ``<disable_collisions>`` link pairs are not checked for
    self-collision (instead of the sampled pairs, or besides a sphere file's);
    ``hold={"JOINT": value}`` holds joints beside the chain (a gripper's fingers)
    at those values instead of 0 (or the nearest limit), where their links'
    geometry is checked; ``kernel_collision=True`` puts the
    world in the colony's kernel too (measured slower, off by default); ``self_collision=False`` checks the
    world only; ``margin`` (0.01 by default; at most the arm's reach) is the
    clearance below which the polish pushes solutions away from contact
    (``margin``, ``kernel_collision=True`` and ``self_collision=False`` without
    ``spheres`` or ``world`` raise ValueError); ``prefer="clearance"`` puts the solution farthest
    from contact first. ``fix`` maps 1-based
    joint numbers to values held fixed (inside their limits); ``prefer`` picks which
    solution comes first: ``"first"`` (as found), ``"closest"`` (to the pose's seed
    ``q0``), ``"margin"`` (farthest from the limits) or ``"manipulability"``. A revolute
    joint whose range spans more than 2π reaches a pose at several values: each
    solution comes as one copy (nearest the seed ``q0``, else 0; ``"margin"``:
    nearest the middle of the range), or with ``copies=True`` every copy inside the
    limits as a solution of its own. ``solutions="all"`` returns every distinct solution
    found within the budget (up to 64 a pose; ``converged.sum(axis=1)`` counts them;
    a pose stops after 8 colony iterations without a new one). ``budget_ms`` bounds
    each pose's share of the CPU time (as TRAC-IK's timeout; answers then depend on
    the machine's speed); with a preference the pose collects solutions until then.
    ``tol`` (six values x, y, z, rx, ry, rz; ``inf`` =
    free) gives per-axis tolerances in the target's frame instead of ``pos_tol`` and
    ``rot_tol``: a partial pose, as TRAC-IK's bounds; ``position_only=True`` is
    ``tol=(pos_tol,)*3 + (inf,)*3``. ``pos_err``/``rot_err`` then report the
    constrained components. ``solve(poses)`` releases
    the GIL while it works, so several threads can solve at once; Ctrl-C
    interrupts it between chunks of 2048 poses. A pose's answer depends on the
    seed and its row only (``first_row`` offsets the rows), so splitting a set
    over threads, processes or machines gives the same answers.
    """

    def __init__(self, robot: Robot, backend: str = "auto", pos_tol: float = 1e-5,
                 rot_tol: float = 1e-4, solutions: int = 1, seed: int = 1,
                 max_iter: int = 64, fix: dict | None = None, prefer: str = "first",
                 tol=None, position_only: bool = False, budget_ms: float | None = None,
                 spheres=None, world=None, self_collision: bool = True,
                 margin: float | None = None, kernel_collision: bool = False,
                 copies: bool = False, package_paths: dict | None = None, srdf=None,
                 hold: dict | None = None):
        if not isinstance(robot, Robot):
            raise TypeError("robot: expected an antik.Robot")
        self.robot = robot
        every = isinstance(solutions, str) and solutions.lower() == "all"
        if isinstance(solutions, str) and not every:
            raise ValueError(f"solutions {solutions!r}: expected a number or \"all\"")
        self.solutions = _antik.MAX_SOLUTIONS if every else int(solutions)
        fixes = [(int(j), float(v)) for j, v in (fix or {}).items()]
        if position_only:
            if tol is not None:
                raise ValueError("tol and position_only: give one of them")
            tol = (float(pos_tol),) * 3 + (float("inf"),) * 3
        if tol is not None:
            tol = [float(v) for v in tol]
            if len(tol) != 6:
                raise ValueError(f"tol: expected six values x, y, z, rx, ry, rz, got {len(tol)}")
        self._core = _antik.Solver(robot._core, str(backend), float(pos_tol), float(rot_tol),
                                   self.solutions, int(seed), int(max_iter), fixes,
                                   str(prefer), tol, every,
                                   None if budget_ms is None else float(budget_ms),
                                   *_path_or_text(spheres, world, self_collision, margin),
                                   bool(kernel_collision), bool(copies),
                                   [(str(k), os.fspath(v)) for k, v in (package_paths or {}).items()],
                                   None if srdf is None else os.fspath(srdf),
                                   [(str(k), float(v)) for k, v in (hold or {}).items()])
        self._collision = spheres is not None or world is not None

    @property
    def backend_info(self) -> str:
        """Which backend and device the solver runs on."""
        return self._core.backend_info

    def solve(self, poses, q0=None, first_row: int = 0, rows=None) -> Result:
        """Solves poses of shape (N, 4, 4), (N, 3, 4) or (N, 7) [x y z qw qx qy qz],
        float32 or float64. Raises ValueError naming the first bad row (wrong
        shape or dtype, NaN, a non-rigid matrix). ``q0``, shape (n,) for every pose
        or (N, n), seeds each pose (its first start, and the reference of
        ``prefer="closest"``); a seed outside the limits is clamped into them (a start,
        not an answer), a seed that is not finite raises ValueError. ``rows`` (N,) gives each pose's global row index (for
        example from a dataset column); by default rows ``first_row, first_row+1, ...``."""
        flat, width = _poses_to_rows(poses)
        count = len(flat) // width
        n, k = self.robot.n, self.solutions
        seeds = None
        if q0 is not None:
            q = np.asarray(q0, dtype=np.float64)
            if q.shape == (n,):
                q = np.broadcast_to(q, (count, n))
            if q.shape != (count, n):
                raise ValueError(f"q0: expected shape ({n},) or ({count}, {n}), got {q.shape}")
            if not np.all(np.isfinite(q)):
                bad = int(np.argwhere(~np.isfinite(q))[0][0])
                raise ValueError(f"q0: row {bad}: not finite")
            seeds = np.ascontiguousarray(q).reshape(-1)
        if rows is None:
            if int(first_row) < 0:
                raise ValueError(f"first_row {first_row}: must be at least 0")
            rows = np.arange(first_row, first_row + count, dtype=np.uint64)
        else:
            rows = _rows(rows, count)
        q, conv, pe, re, its, status, _, clear, branch, sigma = self._core.solve_flat(
            flat, rows, seeds, width=width)
        for i, s in enumerate(status):
            if s.startswith("invalid"):
                raise ValueError(f"poses: row {i}: {s[len('invalid: '):]}")
        N = len(status)
        k = len(conv) // N if N else k  # with solutions="all": the most of one pose
        r = Result(np.asarray(q).reshape(N, k, n), np.asarray(conv).reshape(N, k),
                   np.asarray(pe).reshape(N, k), np.asarray(re).reshape(N, k),
                   np.asarray(its), list(status))
        if self._collision:
            r.clearance = np.asarray(clear).reshape(N, k)
        if self._core.branch_search:
            r.branch = np.asarray(branch, dtype=object).reshape(N, k)
            r.sigma_min = np.asarray(sigma).reshape(N, k)
        return r

    def plan_path(self, poses, max_step: float = 0.5, cost: str = "l2", weights=None,
                  edge_check=None, free_axis=None, free_range=(-np.pi, np.pi),
                  free_step: float = np.radians(10.0), state_cost=None,
                  smooth: int = 30, resample: int = 10, max_memory=None, start=None,
                  jump_cost: str = "step") -> dict:
        """Plans poses (as ``solve`` takes them) as one Cartesian path, whole: every
        waypoint's solutions (build the solver with ``solutions="all"`` for every
        branch of an arm with a closed form), with their 2π copies, are a rung of a
        ladder graph, and a dynamic program picks one per waypoint, first with the
        fewest jumps (a step in which some joint moves more than ``max_step``; with
        ``edge_check`` and a collision model, also a step that collides at the joints
        between, checked every ``edge_check`` rad), then with the least summed
        ``cost`` (``"l2"``, ``"linf"``, or ``"weighted"`` with ``weights``, one a
        joint). ``free_axis`` (``"x"``, ``"y"`` or ``"z"``) samples the rotation about
        that tool axis over ``free_range`` every ``free_step``. ``state_cost``, a
        dict of weights of ``"margin"``, ``"manipulability"`` and ``"clearance"``
        (each term in [0, 1], as ``antik path --state-cost``), adds a cost of each
        chosen solution. Where the rungs are samples (no closed form), the greedy
        trajectory's answers join them, fresh samples are drawn every ``resample``
        waypoints with every solution of the waypoint before carried on to the next
        by a local solve, and ``smooth`` sweeps smooth the chosen path along the
        self-motion. A waypoint without a solution splits the path. ``start`` (n,),
        the robot's current joints, makes the step from it to the first waypoint
        count, so that the plan starts at the branch and 2π copy nearest it; without
        it, plans of equal cost go to the copies nearest zero. ``jump_cost``:
        ``"step"`` counts a jump's step in the cost minimised (a path that must jump
        jumps where it moves least), ``"free"`` does not (far faster where most
        steps jump). A path estimated
        to need more than ``max_memory`` MiB (default: 4096, or what the machine has
        free if less) raises MemoryError before anything is allocated. Returns a dict: ``q`` (N, n; NaN rows where a waypoint has none),
        ``segment`` (N; -1: none), ``step``, ``jump``, ``rung`` (solutions a
        waypoint), ``angle`` (NaN without a free axis), and ``jumps``, ``cost``,
        ``segments``, ``state_cost``, ``smoothed`` (waypoints the smoothing moved).
        The same planner as ``antik path`` and the Rust ``Solver::plan_path``."""
        flat, width = _poses_to_rows(poses)
        terms = ("margin", "manipulability", "clearance")
        state_cost = dict(state_cost or {})
        unknown = sorted(set(state_cost) - set(terms))
        if unknown:
            raise ValueError(f"state_cost: unknown terms {unknown}; expected {list(terms)}")
        # Whole numbers the binding can take (the library checks their ranges).
        if isinstance(smooth, bool) or int(smooth) != smooth or not 0 <= smooth < 2**32:
            raise ValueError(f"smooth: expected a whole number of sweeps ≥ 0, got {smooth!r}")
        if isinstance(resample, bool) or int(resample) != resample or not 1 <= resample <= 2**32:
            raise ValueError(f"resample: expected a whole number of waypoints ≥ 1, got {resample!r}")
        if max_memory is not None and (isinstance(max_memory, bool) or int(max_memory) != max_memory
                                       or not 1 <= max_memory <= 2**40):
            raise ValueError(f"max_memory: expected a whole number of MiB ≥ 1, got {max_memory!r}")
        free_range = tuple(free_range)
        if len(free_range) != 2:
            raise ValueError(f"free_range: expected (from, to), got {len(free_range)} values")
        q, seg, step, jump, rung, angle, (jumps, total, segments, state, smoothed) = \
            self._core.plan_flat(
                flat, width, float(max_step), str(cost),
                None if weights is None else [float(w) for w in weights],
                None if edge_check is None else float(edge_check),
                None if free_axis is None else str(free_axis),
                (float(free_range[0]), float(free_range[1])), float(free_step),
                [float(state_cost.get(t, 0.0)) for t in terms], int(smooth), int(resample),
                None if max_memory is None else int(max_memory),
                None if start is None else [float(v) for v in np.asarray(start, dtype=float).reshape(-1)],
                str(jump_cost))
        N = len(seg)
        return {"q": np.asarray(q).reshape(N, self.robot.n), "segment": np.asarray(seg),
                "step": np.asarray(step), "jump": np.asarray(jump), "rung": np.asarray(rung),
                "angle": np.asarray(angle), "jumps": int(jumps), "cost": float(total),
                "segments": int(segments), "state_cost": float(state), "smoothed": int(smoothed)}

    def clearance(self, q) -> dict:
        """The clearance of joint vectors ``q`` ((n,) or (N, n), all joints) with the
        solver's collision model, as ``antik clearance`` measures it: ``distance``
        (robot units, signed: below 0 is a collision; NaN with nothing to check),
        ``link`` and ``other`` (the closest pair: a link, and an obstacle or a link),
        and ``free`` (collision-free, buffers counted). Arrays of N (lists for the
        names), or single values for one vector. ValueError without ``spheres`` or
        ``world``, or on a row that is not n finite joints (its index named)."""
        a = np.asarray(q, dtype=np.float64)
        n = self.robot.n
        if a.ndim not in (1, 2) or a.shape[-1] != n:
            raise ValueError(f"q: expected shape ({n},) or (N, {n}), got {a.shape}")
        d, link, other, free = self._core.clearance_flat(np.ascontiguousarray(a.reshape(-1)))
        out = {"distance": np.asarray(d), "link": list(link), "other": list(other),
               "free": np.asarray(free)}
        if a.ndim == 1:
            return {"distance": float(out["distance"][0]), "link": out["link"][0],
                    "other": out["other"][0], "free": bool(out["free"][0])}
        return out

    def solve_path(self, poses, q0=None, max_step: float = 0.5) -> Result:
        """The former name of ``solve_trajectory`` ("path" now names the planner,
        ``plan_path``); it warns and calls it."""
        warnings.warn("Solver.solve_path is renamed Solver.solve_trajectory",
                      DeprecationWarning, stacklevel=2)
        return self.solve_trajectory(poses, q0=q0, max_step=max_step)

    def solve_trajectory(self, poses, q0=None, max_step: float = 0.5) -> Result:
        """Solves poses (as ``solve``) as one ordered trajectory: every pose is
        seeded by the last converged solution of the path and solved with
        ``prefer="closest"``; the first by ``q0`` (shape (n,)) when given. A pose
        without a solution is reported (``no-solution``) and does not steer the path.
        The result gains ``max_step`` (N,): each converged pose's largest joint
        change from the last converged solution (NaN for the first and for poses
        without a solution); a converged pose whose step exceeds ``max_step`` (a
        positive number) gets the status ``branch-change``. The same rules as
        ``antik solve --trajectory`` and the Rust ``Solver::solve_trajectory``. The poses
        are solved one after another (Ctrl-C is checked at the end)."""
        flat, width = _poses_to_rows(poses)
        n, k = self.robot.n, self.solutions
        seed = None
        if q0 is not None:
            seed = np.asarray(q0, dtype=np.float64)
            if seed.shape != (n,):
                raise ValueError(f"q0: expected shape ({n},), got {seed.shape}")
            if not np.all(np.isfinite(seed)):
                raise ValueError("q0: not finite")
        rows = np.arange(len(flat) // width, dtype=np.uint64)
        q, conv, pe, re, its, status, steps, clear, branch, sigma = self._core.solve_flat(
            flat, rows, seed, True, float(max_step), width)
        for i, s in enumerate(status):
            if s.startswith("invalid"):
                raise ValueError(f"poses: row {i}: {s[len('invalid: '):]}")
        steps = np.asarray(steps)
        N = len(status)
        k = len(conv) // N if N else k  # with solutions="all": the most of one pose
        r = Result(np.asarray(q).reshape(N, k, n), np.asarray(conv).reshape(N, k),
                   np.asarray(pe).reshape(N, k), np.asarray(re).reshape(N, k),
                   np.asarray(its), status)
        r.max_step = steps
        if self._collision:
            r.clearance = np.asarray(clear).reshape(N, k)
        return r


def reach(robot: Robot, resolution: float = 0.05, orientations: int = 50, bounds=None,
          keep_solutions: bool = False, neighbours: bool = True, block: int = 64,
          part=None, max_iter: int = 6, max_memory=None, **solver_options) -> dict:
    """A reachability map of ``robot``, the arrays of ``antik reach``'s ``.npz``:
    ``centers`` (V, 3) voxel centres in the base frame, ``orientations`` (O, 4)
    unit quaternions w, x, y, z (a super-Fibonacci spiral, the same at every voxel),
    ``reached`` and ``rejected`` (V, O) bool (query (v, o) is position
    ``centers[v]`` with rotation ``orientations[o]``; rejected: surely out of
    reach, not solved), ``index`` (V,) the share of orientations reached,
    ``manipulability`` (V,) the best reached, ``q`` (V, O, n) with
    ``keep_solutions=True`` (NaN where none), ``shape`` (3,) voxels along x, y, z
    (``centers.reshape(*shape, 3)``), ``bounds`` (6,), ``resolution``, ``solved``
    and ``seeded`` (queries solved, and seeded by a neighbouring voxel),
    ``fingerprint`` (the robot, collision model and options, shared by the parts of
    one map) and ``part`` ((k, parts), or None for a whole map).
    ``bounds`` (xmin, xmax, ymin, ymax, zmin, zmax) defaults to the arm's reach;
    ``neighbours=False`` solves every voxel on its own; ``part=(k, parts)`` solves
    the k-th of ``parts`` runs of voxel segments only (``merge_reach`` of all the
    parts equals the whole map: ``antik.ray.reach`` spreads them over a cluster).
    A map estimated to need more than ``max_memory`` MiB (default: 4096, or what
    the machine has free if less) raises MemoryError before anything is
    allocated. ``max_iter`` (6) and ``solver_options`` (``pos_tol``,
    ``rot_tol``, ``tol``, ``position_only``, ``backend``, ``seed``, ``fix``,
    ``spheres``, ``world``, ...) are ``Solver``'s."""
    for name, v in (("orientations", orientations), ("block", block),
                    ("max_memory", 1 if max_memory is None else max_memory)):
        if int(v) < 1:
            raise ValueError(f"{name} {v}: need at least 1")
    solver = Solver(robot, max_iter=max_iter, **solver_options)
    if bounds is not None:
        bounds = [float(v) for v in bounds]
    if part is not None:
        part = (int(part[0]), int(part[1]))
        if min(part) < 0:
            raise ValueError(f"part {part}: need part k < parts, both at least 0")
    return solver._core.reach(
        float(resolution), int(orientations), bounds, bool(keep_solutions),
        bool(neighbours), int(block), part, None if max_memory is None else int(max_memory))


def merge_reach(parts) -> dict:
    """The map of the parts of one map (``reach(..., part=(k, parts))``): what any
    part reached, rejected or kept, the best manipulability, the counts summed.
    ``parts`` must be every part of one map, each once, in any order (one
    fingerprint, grid and robot; all with ``q`` or none): anything else raises
    ValueError naming what does not fit."""
    return _antik.merge_reach(list(parts))


def spheres(robot: Robot, source: str = "auto", *, radius: float = 0.06, max_error=None,
            package_paths: dict | None = None, srdf=None, hold: dict | None = None,
            samples: int = 2000) -> str:
    """A sphere model of ``robot`` (cuRobo's robot-config YAML, as text), made as
    ``antik spheres`` makes it, to the byte: ``source="collision"`` covers the URDF's
    geometry (``<collision>`` primitives within ``max_error``, default 0.02 m; meshes
    fitted within it, default 0.01 m; ``<visual>`` where a link has none), found
    through ``package_paths={"NAME": dir}``, ``ROS_PACKAGE_PATH`` and a folder NAME
    above the URDF's; ``source="links"`` puts spheres of ``radius`` along the links;
    ``"auto"`` takes the geometry when the robot has any. The ignore list holds the
    adjacent links and the pairs in contact in 95 % of ``samples`` random
    configurations and at home, or with ``srdf`` (MoveIt's SRDF, geometry only) its
    ``<disable_collisions>`` pairs; ``hold={"JOINT": value}`` places joints beside
    the chain. Notes on the geometry come as warnings. The text's comment names the
    ``antik spheres`` command that makes the same file. ValueError names the
    option at fault."""
    if not isinstance(robot, Robot):
        raise TypeError("robot: expected an antik.Robot")
    if isinstance(samples, bool) or int(samples) != samples or samples < 0:
        raise ValueError(f"samples: expected a whole number ≥ 0, got {samples!r}")
    yaml, notes, _ = _antik.spheres(
        robot._core, str(source), float(radius), None if max_error is None else float(max_error),
        [(str(k), os.fspath(v)) for k, v in (package_paths or {}).items()],
        None if srdf is None else os.fspath(srdf),
        [(str(k), float(v)) for k, v in (hold or {}).items()], int(samples))
    for n in notes:
        warnings.warn(n, UserWarning, stacklevel=2)
    return yaml


_PLACE_KEYS = ("region", "z", "z_range", "yaw_steps", "step", "map", "mount", "confirm",
               "climb", "map_resolution", "map_orientations")


def _place_setup(robot, tasks, region, z, z_range, yaw_steps, step, mount, confirm, climb,
                 solver_options):
    """The solver, flat tasks and checked options of a placement."""
    if not isinstance(robot, Robot):
        raise TypeError("robot: expected an antik.Robot")
    try:
        flat, width = _poses_to_rows(tasks)
    except ValueError as e:
        raise ValueError(str(e).replace("poses:", "tasks:", 1)) from None
    region = [float(v) for v in region]
    if len(region) != 4:
        raise ValueError(f"region: expected four values x0, x1, y0, y1, got {len(region)}")
    if z_range is not None:
        if z is not None:
            raise ValueError("z and z_range: give one of them")
        a, b, s = (float(v) for v in z_range)
        heights = _antik.heights(a, b, s)
    else:
        heights = [0.0 if z is None else float(z)]
    for name, v, low in (("yaw_steps", yaw_steps, 1), ("confirm", confirm, 1), ("climb", climb, 0)):
        if isinstance(v, bool) or int(v) != v or v < low:
            raise ValueError(f"{name}: need a whole number ≥ {low}, got {v!r}")
    mount = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0] if mount is None else [float(v) for v in mount]
    if len(mount) != 7:
        raise ValueError(f"mount: expected seven values x, y, z, qw, qx, qy, qz, got {len(mount)}")
    solver = Solver(robot, **solver_options)
    return solver, flat, width, (region, heights, int(yaw_steps),
                                 None if step is None else float(step), mount, int(confirm),
                                 int(climb))


def _place_core(robot, tasks, region, z=None, z_range=None, yaw_steps=8, step=None, map=None,
                mount=None, confirm=10, climb=8, map_resolution=0.05, map_orientations=50,
                top=None, top_only=False, **solver_options):
    """One call of the compiled placement (``top``: the top candidates' (q, reached)
    solved elsewhere; ``top_only``: the vote's top bases only)."""
    solver, flat, width, args = _place_setup(robot, tasks, region, z, z_range, yaw_steps, step,
                                             mount, confirm, climb, solver_options)
    if map is not None and not isinstance(map, dict):
        map = os.fspath(map)
    top_q, top_reached = (None, None) if top is None else top
    v = solver._core.place(flat, width, map, *args, float(map_resolution), int(map_orientations),
                           bool(top_only), top_q, top_reached)
    if top_only:
        return flat, width, args[4], v
    nx, ny, nw, nz = v["shape"]
    grid = (nx, ny, nw) if nz == 1 else (nx, ny, nw, nz)
    k, t, cols = v["k"], v["t"], 3 if nz == 1 else 4
    q = np.asarray(v["candidate_q"]).reshape(k, t, robot.n)
    reached = np.asarray(v["candidate_reached"]).reshape(k, t)
    given = {"region": args[0], "z": args[1], "yaw_steps": args[2], "step": args[3],
             "mount": args[4], "confirm": args[5], "climb": args[6],
             "map_meta": json.loads(v["map_meta"] or "null")}
    return {
        "score": np.asarray(v["score"]).reshape(grid),
        "estimate": np.asarray(v["estimate"]).reshape(grid),
        "blocked": np.asarray(v["blocked"]).reshape(grid),
        "x": np.asarray(v["x"]), "y": np.asarray(v["y"]),
        "yaw": np.asarray(v["yaw"]), "z": np.asarray(v["z"]),
        "candidates": np.asarray(v["bases"]).reshape(k, 4)[:, :cols],
        "candidate_score": np.asarray(v["candidate_score"]),
        "candidate_estimate": np.asarray(v["candidate_estimate"]),
        "confirmed": np.asarray(v["confirmed"]),
        "q": q[0], "reached": reached[0],
        "candidate_q": q, "candidate_reached": reached,
        "meta": json.dumps(given),
    }


def place(robot: Robot, tasks, region, z=None, z_range=None, yaw_steps: int = 8, step=None,
          map=None, mount=None, confirm: int = 10, climb: int = 8, map_resolution: float = 0.05,
          map_orientations: int = 50, **solver_options) -> dict:
    """Where to put ``robot`` so that it reaches ``tasks`` (poses in the world frame,
    as ``Solver.solve`` takes them): the same search as ``antik place``. A vote over
    planar bases (x, y, yaw) of ``region`` (x0, x1, y0, y1; every ``step``, by default
    the map's voxel side; ``yaw_steps`` angles 2πk/K) at height ``z`` (default 0) or
    at the heights of ``z_range`` (a, b, s), the arm's base at ``mount`` (x, y, z, qw,
    qx, qy, qz) on the planar base, from ``map`` (a path to ``antik reach``'s .npz or
    ``antik.reach``'s dict, made for the same robot and tolerances without a world;
    by default one built here at ``map_resolution`` with ``map_orientations``); the
    ``confirm`` best by the vote are solved by IK on every task, collision-aware
    when ``spheres`` or ``world`` (world frame: the world stays, the robot moves)
    are given, then up to ``climb`` steps go from the best confirmed base to the
    best of its grid neighbours (confirmed by IK) while that reaches more tasks.
    ``solver_options`` are ``Solver``'s. Returns a dict: ``score``, ``estimate``
    (the share of tasks the map expects reached) and ``blocked`` (the arm's fixed
    links in an obstacle), each (nx, ny, nyaw) or (nx, ny, nyaw, nz) with several
    heights; the axes ``x``, ``y``, ``yaw``, ``z``; ``candidates`` (K, 3) x, y, yaw,
    or (K, 4) with z: every base confirmed, best first (by the share confirmed,
    then the score); ``candidate_score``, ``candidate_estimate`` and ``confirmed``
    (K,); ``q`` (T, n) the best candidate's solutions, NaN where none;
    ``reached`` (T,); ``candidate_q`` (K, T, n) and ``candidate_reached`` (K, T);
    ``meta`` (JSON text). ``antik.ray.place`` spreads the confirmation over a
    cluster with the same answers."""
    return _place_core(robot, tasks, region, z, z_range, yaw_steps, step, map, mount, confirm,
                       climb, map_resolution, map_orientations, **solver_options)


class View:
    """A page of ``antik.view``: ``html`` (one self-contained HTML document:
    three.js and the data embedded, no network needed) and ``warnings`` (what
    could not be drawn as asked, such as a mesh drawn as a box). Shows inline in
    Jupyter; ``save(path)`` writes it."""

    def __init__(self, html: str, warnings, inputs=()):
        self.html = html
        self.warnings = list(warnings)
        self._inputs = [os.fspath(p) for p in inputs]

    def save(self, path) -> None:
        """Writes the page to ``path``, whole (through ``path.partial``, renamed when
        complete), as ``antik view --out`` does: a folder, a path without a file
        name, or one of the page's inputs (the robot's URDF, its meshes, the files
        it was drawn from) raises ``ValueError`` and nothing is written."""
        _antik.save_page(self.html, os.fspath(path), self._inputs)

    def _repr_html_(self) -> str:
        import html as _html
        return ('<iframe srcdoc="' + _html.escape(self.html, quote=True) +
                '" style="width:100%;height:560px;border:0" sandbox="allow-scripts"></iframe>')

    def __repr__(self) -> str:
        return f"View({len(self.html) / 1e6:.1f} MB, {len(self.warnings)} warnings)"


def _place_arrays(place):
    """An ``antik.place`` dict as the binding's (name, shape, flat float64)
    arrays and meta."""
    keys = ["x", "y", "estimate", "blocked", "candidates", "confirmed", "q"]
    missing = [k for k in keys if k not in place]
    if missing:
        raise ValueError(f"place: the dict has no {missing[0]!r} (not antik.place's)")
    out = []
    for k in keys:
        a = np.asarray(place[k])
        out.append((k, list(a.shape), np.ascontiguousarray(a, dtype=np.float64).reshape(-1)))
    meta = place.get("meta")
    return out, None if meta is None else str(meta)


def view(robot: Robot, q=None, *, path: bool = False, targets=None, reach=None, place=None,
         spheres=None, world=None, package_paths=None, labels=None, title=None,
         triangles: int = 150_000) -> View:
    """A 3D page of ``robot`` (``antik view``'s): its URDF's visual meshes (its
    collision geometry where a link has none; a DH robot as capsules), with

    - ``q``: configurations on a slider with play: an (N, n) array, a ``Result``
      (its successful rows; every solution of a multi-solution result), or
      ``Solver.plan_path``'s dict (then shown as a path); ``path=True`` calls an
      array's rows waypoints. ``labels`` names each row.
    - ``targets``: target poses (as ``Solver.solve`` takes them), drawn as dots;
      with as many as there are rows of ``q``, each row's target as axes.
    - ``reach``: a map (a path to ``antik reach``'s .npz or ``antik.reach``'s dict),
      its voxels coloured by the share of orientations reached.
    - ``place``: a placement (a path to ``antik place``'s .npz or ``antik.place``'s
      dict): its scores on the floor, the robot at the best base and the tasks'
      solutions there (``targets`` are then the tasks).
    - ``spheres`` / ``world``: as ``Solver``'s; the spheres with a toggle, the
      obstacles, and the links in collision in red at each row.

    Meshes keep at most ``triangles`` triangles in all. Returns a ``View``."""
    kind = "solutions"
    rows = np.zeros((0, robot.n))
    pose_of = None
    if isinstance(q, dict):
        if "q" not in q:
            raise ValueError("q: a dict must be Solver.plan_path's (it has no 'q')")
        rows, kind = np.asarray(q["q"], dtype=float), "path"
    elif isinstance(q, Result):
        a = np.asarray(q.q, dtype=float)
        ok = np.asarray(q.converged, dtype=bool)
        if a.ndim == 2:
            a, ok = a[:, None, :], ok.reshape(-1, 1)
        rows = a[ok]
        pose_of = np.nonzero(ok)[0]
    elif q is not None:
        rows = np.asarray(q, dtype=float)
    if rows.ndim == 1 and rows.size == robot.n:
        rows = rows.reshape(1, -1)
    if rows.ndim != 2 or (rows.size and rows.shape[1] != robot.n):
        raise ValueError(f"q: expected shape (N, {robot.n}) for {robot.name}'s {robot.n} joints, "
                         f"got {rows.shape}")
    if pose_of is None:
        pose_of = np.arange(len(rows))
    if rows.size and isinstance(q, dict):
        # A plan's rows without a solution (NaN) are not drawn.
        keep = np.isfinite(rows).all(axis=1)
        rows, pose_of = rows[keep], pose_of[keep]
    elif rows.size:
        bad = np.nonzero(~np.isfinite(rows).all(axis=1))[0]
        if len(bad):
            raise ValueError(f"q: row {int(bad[0])} holds a value that is not a finite number "
                             f"({rows[bad[0]].tolist()})")
    if path:
        kind = "path"
    n_rows = len(rows)
    if labels is None:
        word = "waypoint" if kind == "path" else "pose"
        labels = [f"{word} {k}" for k in pose_of]
    labels = [str(s) for s in labels]
    if len(labels) != n_rows:
        raise ValueError(f"labels: {len(labels)} labels for {n_rows} rows")
    flat, width = (np.zeros(0), 0) if targets is None else _poses_to_rows(targets)
    n_targets = len(flat) // width if width else 0
    # Each row's target: its pose's row, when the targets are the poses solved.
    n_poses = len(q.q) if isinstance(q, Result) else n_rows
    frame_targets = [int(t) for t in pose_of] if n_targets and n_targets == n_poses else []
    sp, wp, _, _, st, wt = _path_or_text(spheres, world, True, None)
    place_path = place_arrays = place_meta = None
    if isinstance(place, dict):
        place_arrays, place_meta = _place_arrays(place)
    elif place is not None:
        place_path = os.fspath(place)
    if isinstance(reach, (str, os.PathLike)):
        reach = os.fspath(reach)
    html, warnings, inputs = _antik.view_html(
        robot._core, np.ascontiguousarray(rows, dtype=np.float64).reshape(-1).tolist(), labels,
        kind, np.asarray(flat, dtype=np.float64).tolist(), width, frame_targets, reach,
        place_path, [(k, s, a.tolist()) for k, s, a in place_arrays] if place_arrays else None,
        place_meta, sp, wp, st, wt,
        [(str(k), os.fspath(v)) for k, v in (package_paths or {}).items()],
        title, int(triangles))
    return View(html, warnings, inputs)


class Tree:
    """A URDF robot loaded whole (``Tree.from_urdf(path)``): every movable joint,
    ``<mimic>`` joints following their masters (not variables), continuous joints
    unbounded.

    ``n`` is the number of free joints, ``joint_names`` their names in the URDF's
    order (the columns of a solution), ``limits`` an (n, 2) array (±inf for a
    continuous joint), ``links`` every link, the ``root`` first.
    """

    def __init__(self, core):
        if not isinstance(core, _antik.Tree):
            raise TypeError(f"Tree({core!r}): make a tree with Tree.from_urdf(path)")
        self._core = core

    @staticmethod
    def from_urdf(path) -> "Tree":
        """The URDF file at ``path``, whole. Raises FileNotFoundError, or ValueError
        naming the file, link or joint (a mimic cycle, a link with two parents)."""
        return Tree(_antik.Tree.from_urdf(str(path)))

    @property
    def n(self) -> int:
        """Number of free joints (movable joints that mimic none)."""
        return self._core.n

    @property
    def name(self) -> str:
        return self._core.name

    @property
    def joint_names(self) -> list:
        """The free joints' names, in the URDF's order."""
        return list(self._core.joint_names)

    @property
    def links(self) -> list:
        """Every link's name, the root first."""
        return list(self._core.links)

    @property
    def root(self) -> str:
        return self._core.root

    @property
    def limits(self) -> np.ndarray:
        """(n, 2) array of [lower, upper] (narrowed by the joints that mimic one)."""
        return np.asarray(self._core.limits_flat(), dtype=np.float64).reshape(self.n, 2)

    def fk(self, q, links, base=None) -> np.ndarray:
        """The 4×4 poses of ``links`` (a list of names) at joints ``q``: (n,) gives
        (len(links), 4, 4), (N, n) gives (N, len(links), 4, 4); the root at
        ``base`` (x y z qw qx qy qz) when given, else at the origin."""
        a = np.asarray(q, dtype=np.float64)
        if a.ndim not in (1, 2) or a.shape[-1] != self.n:
            raise ValueError(f"q: expected shape ({self.n},) or (N, {self.n}), got {a.shape}")
        links = [str(x) for x in links]
        b = None if base is None else [float(v) for v in np.asarray(base, dtype=np.float64).reshape(-1)]
        if b is not None and len(b) != 7:
            raise ValueError("base: expected 7 values x y z qw qx qy qz")
        m = np.asarray(self._core.fk_flat(np.ascontiguousarray(a.reshape(-1)), links, b))
        m = m.reshape(-1, len(links), 4, 4)
        return m[0] if a.ndim == 1 else m

    def __repr__(self) -> str:
        return repr(self._core)


def _target_rows(a, label):
    """A target's rows -> (flat float64, values a row, whole pose?): (N, 3) a
    position; (N, 7), (N, 4, 4) or (N, 3, 4) a pose, converted in Rust by the
    library's one pose rule, as ``Solver.solve`` does."""
    arr = np.asarray(a)
    if arr.ndim == 2 and arr.shape[1] == 3:
        if arr.dtype.kind != "f":
            raise ValueError(f"targets[{label!r}]: expected float32 or float64, got {arr.dtype}")
        return np.ascontiguousarray(arr.astype(np.float64, copy=False)).reshape(-1), 3, False
    try:
        flat, width = _poses_to_rows(arr)
    except ValueError as e:
        raise ValueError(f"targets[{label!r}]: {e} (or (N, 3) for a position)") from None
    return flat, width, True


class TargetResult:
    """Solutions of N rows of several targets on a :class:`Tree`:

    - ``q``: (N, n) free joints (``Tree.joint_names``'s order), the best attempt
      where a row did not converge;
    - ``converged``: (N,) bool, every target met inside every limit;
    - ``pos_err``, ``rot_err``: (N,) the largest over the targets;
    - ``errors``: {label: (N, 2)} each target's position and rotation errors;
    - ``base``: (N, 7) the root's pose (x y z qw qx qy qz) with a floating base,
      else ``None``;
    - ``iterations``: (N,); ``status``: list of ``ok`` or ``no_solution``;
    - ``max_step``: (N,) from ``TargetSolver.solve_trajectory`` (``None`` otherwise).
    """

    def __init__(self, q, converged, pos_err, rot_err, errors, base, iterations):
        self.q = q
        self.converged = converged
        self.pos_err = pos_err
        self.rot_err = rot_err
        self.errors = errors
        self.base = base
        self.iterations = iterations
        self.status = ["ok" if c else "no_solution" for c in converged]
        self.max_step = None

    @property
    def success(self) -> np.ndarray:
        """(N,) bool: the row converged."""
        return self.converged

    def __len__(self) -> int:
        return len(self.status)

    def __repr__(self) -> str:
        return f"antik.TargetResult({len(self)} rows, {int(self.converged.sum())} converged, q {self.q.shape})"


class TargetSolver:
    """Several targets on one :class:`Tree`, solved together:
    ``TargetSolver(tree).solve_targets({"left_gripper": poses, "right_gripper":
    poses})``. A target is a link (``"link@ref"``: its pose in the frame of link
    ``ref``); its rows are (N, 7) ``x y z qw qx qy qz`` or (N, 4, 4) for a whole
    pose, (N, 3) for a position. Groups of targets that share no joint are solved
    apart; a one-target chain group by the chain solver (``chain_groups``), the
    rest by a damped least squares on the stacked Jacobian from the seed and up to
    ``restarts`` random starts of ``start_iter`` iterations. ``tol`` is every
    target's (position, rotation) tolerance; ``tols`` a target's own (2 values, or
    6 per axis with ``inf`` free); ``weights`` and ``tools`` (x y z qw qx qy qz
    from the link's frame) per target. ``posture`` is a goal below the targets:
    ``"middle"`` (the middle of every limit, the joint-limit margin) or (n,) joints;
    once a group meets its targets, steps in their null space move its joints
    towards it, weighted by ``posture_weight`` (a number or (n,)). ``look_at``
    maps a target's label to an axis of its link (in the link's frame): that
    target's rows are points the axis must point through (within ``tol``'s
    rotation), as a camera or a head looks at them.
    """

    def __init__(self, tree: Tree, floating_base: bool = False, restarts: int = 20,
                 start_iter: int = 100, seed: int = 0, chain_groups: bool = True,
                 tol=(1e-5, 1e-4), tols=None, weights=None, tools=None, posture=None,
                 posture_weight=None, look_at=None):
        if not isinstance(tree, Tree):
            raise TypeError("tree: expected an antik.Tree (Tree.from_urdf(path))")
        for name, v in (("restarts", restarts), ("start_iter", start_iter), ("seed", seed)):
            if isinstance(v, bool) or int(v) != v or v < 0:
                raise ValueError(f"{name}: expected a whole number ≥ 0, got {v!r}")
        self.tree = tree
        if posture is None:
            if posture_weight is not None:
                raise ValueError("posture_weight: needs a posture")
            post = None
        elif isinstance(posture, str):
            if posture != "middle":
                raise ValueError(f"posture: expected 'middle' or {tree.n} joint values, got {posture!r}")
            post = (None,)
        else:
            p = np.asarray(posture, dtype=np.float64).reshape(-1)
            if p.shape != (tree.n,):
                raise ValueError(f"posture: expected {tree.n} joint values, got {p.shape}")
            post = ([float(v) for v in p],)
        pw = [] if posture_weight is None else [float(v) for v in np.broadcast_to(
            np.asarray(posture_weight, dtype=np.float64), (tree.n,))]
        self._opts = (bool(floating_base), int(restarts), int(start_iter), int(seed),
                      bool(chain_groups), None if post is None else post[0], pw)
        self._posture = post is not None
        self._tol = tuple(float(v) for v in tol)
        self._tols = dict(tols or {})
        self._weights = {k: float(v) for k, v in (weights or {}).items()}
        self._tools = {k: [float(x) for x in v] for k, v in (tools or {}).items()}
        self._look_at = {}
        for k, v in (look_at or {}).items():
            a = [float(x) for x in np.asarray(v, dtype=np.float64).reshape(-1)]
            if len(a) != 3 or not np.isfinite(a).all() or np.linalg.norm(a) < 1e-9:
                raise ValueError(f"look_at[{k!r}]: expected a finite non-zero axis of 3 values")
            self._look_at[k] = a
        self._cache = {}

    def _core(self, labels, kinds):
        key = (tuple(labels), tuple(kinds))
        if key not in self._cache:
            for name, d in (("tols", self._tols), ("weights", self._weights),
                            ("look_at", self._look_at)):
                extra = sorted(set(d) - set(labels))
                if extra:
                    raise ValueError(f"{name}: no such target {extra} (targets: {list(labels)})")
            links = {lab.split("@")[0] for lab in labels}
            extra = sorted(set(self._tools) - links)
            if extra:
                raise ValueError(f"tools: no target is on link {extra}")
            args = []
            for lab, pose in zip(labels, kinds):
                t = self._tols.get(lab)
                t = None if t is None else [float(v) for v in t]
                if t is not None and len(t) not in (2, 6):
                    raise ValueError(f"tols[{lab!r}]: expected (pos, rot) or 6 per-axis values")
                args.append((lab, pose, tuple(t) if t and len(t) == 2 else self._tol,
                             t if t and len(t) == 6 else None,
                             self._weights.get(lab), self._tools.get(lab.split("@")[0]),
                             self._look_at.get(lab)))
            fb, rs, si, sd, cg, post, pw = self._opts
            self._cache[key] = _antik.TargetSolver(
                self.tree._core, args, fb, rs, si, sd, cg, posture=post,
                posture_middle=self._posture and post is None, posture_weight=pw)
        return self._cache[key]

    def solve_targets(self, targets, q0=None, first_row: int = 0) -> TargetResult:
        """Solves N rows: ``targets`` maps each target's label to its N rows;
        ``q0`` (N, n) seeds (clamped into the limits) or ``None``; row k is row
        ``first_row + k`` of the whole set (its random starts depend on it, never on
        the batch)."""
        core, labels, flat, n_rows = self._prepared(targets)
        seeds = None
        if q0 is not None:
            s = np.asarray(q0, dtype=np.float64)
            if s.shape != (n_rows, self.tree.n):
                raise ValueError(f"q0: expected shape ({n_rows}, {self.tree.n}), got {s.shape}")
            seeds = np.ascontiguousarray(s.reshape(-1))
        if isinstance(first_row, bool) or int(first_row) != first_row or first_row < 0:
            raise ValueError(f"first_row: expected a whole number ≥ 0, got {first_row!r}")
        return self._result(core.solve_flat(flat[0], flat[1], seeds, int(first_row)), labels, n_rows)

    def _prepared(self, targets):
        if not targets:
            raise ValueError("targets: give at least one target")
        labels = [str(k) for k in targets]
        rows = [_target_rows(targets[k], k) for k in targets]
        n_rows = len(rows[0][0]) // rows[0][1]
        for lab, (r, w, _) in zip(labels, rows):
            if len(r) // w != n_rows:
                raise ValueError(f"targets[{lab!r}]: {len(r) // w} rows, the first target has {n_rows}")
        core = self._core(labels, [k for _, _, k in rows])
        return core, labels, ([r for r, _, _ in rows], [w for _, w, _ in rows]), n_rows

    def _result(self, out, labels, n_rows):
        q, conv, pe, re, errs, base, its = out
        errs = np.asarray(errs).reshape(n_rows, len(labels), 2)
        return TargetResult(
            np.asarray(q).reshape(n_rows, self.tree.n), np.asarray(conv), np.asarray(pe),
            np.asarray(re), {lab: errs[:, k] for k, lab in enumerate(labels)},
            np.asarray(base).reshape(n_rows, 7) if self._opts[0] else None, np.asarray(its))

    def solve_trajectory(self, targets, q0=None, first_row: int = 0) -> TargetResult:
        """Solves the rows in order as one trajectory (retargeting, teleoperation, as
        ``antik solve --trajectory``): each row starts from the previous answer (the
        first from ``q0``, (n,) joints, when given). The result's ``max_step`` (N,)
        holds each row's largest joint step from the previous one (NaN for the first
        without ``q0``)."""
        core, labels, flat, n_rows = self._prepared(targets)
        start = None
        if q0 is not None:
            a = np.asarray(q0, dtype=np.float64).reshape(-1)
            if a.shape != (self.tree.n,) or not np.isfinite(a).all():
                raise ValueError(f"q0: expected {self.tree.n} finite joint values, got {a.shape}")
            start = [float(v) for v in a]
        if isinstance(first_row, bool) or int(first_row) != first_row or first_row < 0:
            raise ValueError(f"first_row: expected a whole number ≥ 0, got {first_row!r}")
        out, steps = core.trajectory_flat(flat[0], flat[1], start, int(first_row))
        res = self._result(out, labels, n_rows)
        res.max_step = np.asarray(steps)
        return res

    def sample(self, targets, count: int, seed: int = 0):
        """``count`` rows of reachable targets, as ``antik sample --target``:
        ``targets`` maps labels to ``"pose"`` or ``"position"``. Returns ``(poses,
        q, base)``: {label: (count, 7) or (count, 3)}, the (count, n) joints they
        came from, and the (count, 7) root poses (random with a floating base)."""
        labels = [str(k) for k in targets]
        kinds = []
        for k in targets:
            if targets[k] not in ("pose", "position"):
                raise ValueError(f"targets[{k!r}]: expected 'pose' or 'position', got {targets[k]!r}")
            kinds.append(targets[k] == "pose")
        if isinstance(count, bool) or int(count) != count or count < 0:
            raise ValueError(f"count: expected a whole number ≥ 0, got {count!r}")
        per, q, base = self._core(labels, kinds).sample_flat(int(count), int(seed))
        poses = {}
        for lab, pose, p in zip(labels, kinds, per):
            p = np.asarray(p).reshape(-1, 7)
            poses[lab] = p if pose else p[:, :3].copy()
        return poses, np.asarray(q).reshape(-1, self.tree.n), np.asarray(base).reshape(-1, 7)
