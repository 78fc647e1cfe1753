from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

BUILTINS: list[str]

class Robot:
    @staticmethod
    def builtin(name: str) -> Robot: ...
    @staticmethod
    def from_urdf(path: Union[str, PathLike[str]], base: Optional[str] = ..., tip: Optional[str] = ...) -> Robot: ...
    @staticmethod
    def from_toml(path: Union[str, PathLike[str]]) -> Robot: ...
    @property
    def n(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def limits(self) -> npt.NDArray[np.float64]: ...
    @property
    def source(self) -> str: ...
    def with_tool(self, link: str, pose: npt.ArrayLike) -> Robot: ...
    @staticmethod
    def from_urdf_tree(path: Union[str, PathLike[str]]) -> Tree: ...
    def fk(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def sample(
        self,
        count: int,
        seed: int = ...,
        near_limit: int = ...,
        fix: Optional[Mapping[int, float]] = ...,
        unreachable: bool = ...,
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

class Result:
    q: npt.NDArray[np.float64]
    converged: npt.NDArray[np.bool_]
    pos_err: npt.NDArray[np.float64]
    rot_err: npt.NDArray[np.float64]
    iterations: npt.NDArray[np.int64]
    status: list[str]
    max_step: Optional[npt.NDArray[np.float64]]
    clearance: Optional[npt.NDArray[np.float64]]
    branch: Optional[npt.NDArray[np.object_]]
    sigma_min: Optional[npt.NDArray[np.float64]]
    @property
    def success(self) -> npt.NDArray[np.bool_]: ...
    def __len__(self) -> int: ...

class Solver:
    robot: Robot
    solutions: int
    def __init__(
        self,
        robot: Robot,
        backend: str = ...,
        pos_tol: float = ...,
        rot_tol: float = ...,
        solutions: Union[int, str] = ...,
        seed: int = ...,
        max_iter: int = ...,
        fix: Optional[Mapping[int, float]] = ...,
        prefer: str = ...,
        tol: Optional[Sequence[float]] = ...,
        position_only: bool = ...,
        budget_ms: Optional[float] = ...,
        spheres: Optional[Union[str, PathLike[str], Mapping[str, Any]]] = ...,
        world: Optional[Union[str, PathLike[str], Mapping[str, Any]]] = ...,
        self_collision: bool = ...,
        margin: Optional[float] = ...,
        kernel_collision: bool = ...,
        copies: bool = ...,
        package_paths: Optional[Mapping[str, Union[str, PathLike[str]]]] = ...,
        srdf: Optional[Union[str, PathLike[str]]] = ...,
        hold: Optional[Mapping[str, float]] = ...,
    ) -> None: ...
    @property
    def backend_info(self) -> str: ...
    def solve(
        self,
        poses: npt.ArrayLike,
        q0: Optional[npt.ArrayLike] = ...,
        first_row: int = ...,
        rows: Optional[Sequence[int]] = ...,
    ) -> Result: ...
    def clearance(self, q: npt.ArrayLike) -> Dict[str, Any]: ...
    def solve_trajectory(
        self,
        poses: npt.ArrayLike,
        q0: Optional[npt.ArrayLike] = ...,
        max_step: float = ...,
    ) -> Result: ...
    def solve_path(
        self,
        poses: npt.ArrayLike,
        q0: Optional[npt.ArrayLike] = ...,
        max_step: float = ...,
    ) -> Result: ...
    def plan_path(
        self,
        poses: npt.ArrayLike,
        max_step: float = ...,
        cost: str = ...,
        weights: Optional[Sequence[float]] = ...,
        edge_check: Optional[float] = ...,
        free_axis: Optional[str] = ...,
        free_range: Tuple[float, float] = ...,
        free_step: float = ...,
        state_cost: Optional[Mapping[str, float]] = ...,
        smooth: int = ...,
        resample: int = ...,
        max_memory: Optional[int] = ...,
        start: Optional[npt.ArrayLike] = ...,
        jump_cost: str = ...,
    ) -> Dict[str, Any]: ...

def reach(
    robot: Robot,
    resolution: float = ...,
    orientations: int = ...,
    bounds: Optional[Sequence[float]] = ...,
    keep_solutions: bool = ...,
    neighbours: bool = ...,
    block: int = ...,
    part: Optional[Tuple[int, int]] = ...,
    max_iter: int = ...,
    max_memory: Optional[int] = ...,
    **solver_options: Any,
) -> Dict[str, Any]: ...
def merge_reach(parts: Sequence[Mapping[str, Any]]) -> Dict[str, Any]: ...
def spheres(
    robot: Robot,
    source: str = ...,
    *,
    radius: float = ...,
    max_error: Optional[float] = ...,
    package_paths: Optional[Mapping[str, Union[str, PathLike[str]]]] = ...,
    srdf: Optional[Union[str, PathLike[str]]] = ...,
    hold: Optional[Mapping[str, float]] = ...,
    samples: int = ...,
) -> str: ...
def place(
    robot: Robot,
    tasks: npt.ArrayLike,
    region: Sequence[float],
    z: Optional[float] = ...,
    z_range: Optional[Sequence[float]] = ...,
    yaw_steps: int = ...,
    step: Optional[float] = ...,
    map: Union[str, PathLike[str], Mapping[str, Any], None] = ...,
    mount: Optional[Sequence[float]] = ...,
    confirm: int = ...,
    climb: int = ...,
    map_resolution: float = ...,
    map_orientations: int = ...,
    **solver_options: Any,
) -> Dict[str, Any]: ...

class View:
    html: str
    warnings: List[str]
    def __init__(self, html: str, warnings: Sequence[str], inputs: Sequence[Union[str, PathLike[str]]] = ...) -> None: ...
    def save(self, path: Union[str, PathLike[str]]) -> None: ...
    def _repr_html_(self) -> str: ...

def view(
    robot: Robot,
    q: Union[npt.ArrayLike, Result, Mapping[str, Any], None] = ...,
    *,
    path: bool = ...,
    targets: Optional[npt.ArrayLike] = ...,
    reach: Union[str, PathLike[str], Mapping[str, Any], None] = ...,
    place: Union[str, PathLike[str], Mapping[str, Any], None] = ...,
    spheres: Optional[Union[str, PathLike[str], Mapping[str, Any]]] = ...,
    world: Optional[Union[str, PathLike[str], Mapping[str, Any]]] = ...,
    package_paths: Optional[Mapping[str, Union[str, PathLike[str]]]] = ...,
    labels: Optional[Sequence[str]] = ...,
    title: Optional[str] = ...,
    triangles: int = ...,
) -> View: ...

class Tree:
    @staticmethod
    def from_urdf(path: Union[str, PathLike[str]]) -> Tree: ...
    @property
    def n(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def links(self) -> List[str]: ...
    @property
    def root(self) -> str: ...
    @property
    def limits(self) -> npt.NDArray[np.float64]: ...
    def fk(
        self, q: npt.ArrayLike, links: Sequence[str], base: Optional[npt.ArrayLike] = ...
    ) -> npt.NDArray[np.float64]: ...

class TargetResult:
    q: npt.NDArray[np.float64]
    converged: npt.NDArray[np.bool_]
    pos_err: npt.NDArray[np.float64]
    rot_err: npt.NDArray[np.float64]
    errors: Dict[str, npt.NDArray[np.float64]]
    base: Optional[npt.NDArray[np.float64]]
    iterations: npt.NDArray[np.int64]
    status: List[str]
    max_step: Optional[npt.NDArray[np.float64]]
    @property
    def success(self) -> npt.NDArray[np.bool_]: ...
    def __len__(self) -> int: ...

class TargetSolver:
    tree: Tree
    def __init__(
        self,
        tree: Tree,
        floating_base: bool = ...,
        restarts: int = ...,
        start_iter: int = ...,
        seed: int = ...,
        chain_groups: bool = ...,
        tol: Tuple[float, float] = ...,
        tols: Optional[Mapping[str, Sequence[float]]] = ...,
        weights: Optional[Mapping[str, float]] = ...,
        tools: Optional[Mapping[str, Sequence[float]]] = ...,
        posture: Union[str, npt.ArrayLike, None] = ...,
        posture_weight: Union[float, npt.ArrayLike, None] = ...,
        look_at: Optional[Mapping[str, Sequence[float]]] = ...,
    ) -> None: ...
    def solve_targets(
        self,
        targets: Mapping[str, npt.ArrayLike],
        q0: Optional[npt.ArrayLike] = ...,
        first_row: int = ...,
    ) -> TargetResult: ...
    def solve_trajectory(
        self,
        targets: Mapping[str, npt.ArrayLike],
        q0: Optional[npt.ArrayLike] = ...,
        first_row: int = ...,
    ) -> TargetResult: ...
    def sample(
        self, targets: Mapping[str, str], count: int, seed: int = ...
    ) -> Tuple[Dict[str, npt.NDArray[np.float64]], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
