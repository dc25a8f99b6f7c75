"""Type stubs of graspik (metres, radians, 4×4 homogeneous matrices, float64)."""

from os import PathLike
from typing import Dict, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_F64 = npt.NDArray[np.float64]
_Path = Union[str, "PathLike[str]"]
_Certify = Literal["bounds", "palm", "normals", "workspaces"]

__version__: str

class Solutions:
    """The answers of a batch solve, one row per grasp (no leading axis for one grasp)."""

    q: _F64
    """Joint values ``(N, dof)`` (radians; metres for a prismatic joint)."""
    found: npt.NDArray[np.bool_]
    """Whether forward kinematics of ``q`` meets the tolerance (and, with a scene, clears it)."""
    ended: npt.NDArray[np.str_]
    """What ended each solve: ``converged``, ``iterations``, ``time``, ``unreachable``, ``collision``,
    ``stalled`` (in a scene, the fast solver's retrials stopped improving)."""
    seconds: _F64
    """The wall time of each solve (seconds), measured on the thread that ran it."""
    iterations: npt.NDArray[np.uint32]
    retrials: npt.NDArray[np.uint32]
    objective: _F64
    """The mean objective F of each answer (eq. 13–14 of the paper)."""
    position_error: _F64
    """Distance of each fingertip from its target ``(N, K)`` (metres)."""
    angle_error: _F64
    """Rotation angle between each fingertip and its target ``(N, K)`` (radians)."""
    reason: list[Optional[str]]
    """Why a grasp is unreachable (the reach bounds), else ``None``."""

class Model:
    """A hand–arm model: an arm carrying a hand of K fingers, ``dof`` joints in all."""

    @staticmethod
    def rx90_mai() -> "Model":
        """The Stäubli RX90 with the MA-I hand of the paper's appendix (4 fingers, 34 joints)."""
    @staticmethod
    def from_json(text: str) -> "Model":
        """A model from graspik's JSON model format (mm and degrees)."""
    @staticmethod
    def from_urdf(
        path: _Path,
        *,
        attach: Optional[_Path] = None,
        at: Optional[str] = None,
        mount: Optional[Sequence[float]] = None,
        tips: Optional[Sequence[str]] = None,
        continuous_range_deg: float = 180.0,
        contact_spheres: bool = True,
    ) -> "Model":
        """A model from a URDF file, with the hand URDF ``attach`` mounted on link ``at`` at
        ``mount`` = (x, y, z, roll, pitch, yaw) in metres and radians."""
    def to_json(self) -> str:
        """The model in graspik's JSON format (mm and degrees)."""
    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def finger_count(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def tips(self) -> list[str]: ...
    @property
    def lower(self) -> _F64:
        """Lower joint limits ``(dof,)`` (radians; metres for a prismatic joint)."""
    @property
    def upper(self) -> _F64:
        """Upper joint limits ``(dof,)`` (radians; metres for a prismatic joint)."""
    def fk(self, q: npt.ArrayLike) -> _F64:
        """Fingertip frames: ``(dof,)`` → ``(K, 4, 4)``, ``(N, dof)`` → ``(N, K, 4, 4)``."""
    def random_grasps(self, n: int, seed: int) -> Tuple[_F64, _F64]:
        """``(q, targets)``: ``n`` seeded configurations inside the limits and their fingertip
        frames, shapes ``(n, dof)`` and ``(n, K, 4, 4)``."""
    def solve(
        self,
        targets: npt.ArrayLike,
        q0: Optional[npt.ArrayLike] = None,
        *,
        method: str = "fast",
        epsilon: Optional[float] = None,
        max_iterations: Optional[int] = None,
        budget_ms: Optional[float] = None,
        threads: Optional[int] = None,
        scene: Optional[str] = None,
        certify: Optional[_Certify] = None,
    ) -> Solutions:
        """Solves ``(K, 4, 4)`` or ``(N, K, 4, 4)`` targets (metres), from the start sequence
        or ``q0`` (``(dof,)`` or ``(N, dof)``), on ``threads`` threads with the GIL released.
        ``certify`` (the fast solver's, default ``"normals"``): how far it goes to prove a
        grasp unreachable (``"bounds"``, ``"palm"``, ``"normals"``, ``"workspaces"``)."""
    def solve_path(
        self,
        targets: npt.ArrayLike,
        q0: Optional[npt.ArrayLike] = None,
        *,
        method: str = "fast",
        epsilon: Optional[float] = None,
        max_iterations: Optional[int] = None,
        budget_ms: Optional[float] = None,
        scene: Optional[str] = None,
        certify: Optional[_Certify] = None,
    ) -> Solutions:
        """Solves a path ``(T, K, 4, 4)`` in order, each grasp warm-started from the previous
        answer (the first from ``q0``, ``(dof,)``)."""
    def solve_grasp_file(
        self,
        text: str,
        *,
        method: str = "fast",
        epsilon: Optional[float] = None,
        max_iterations: Optional[int] = None,
        budget_ms: Optional[float] = None,
        threads: Optional[int] = None,
        scene: Optional[str] = None,
        certify: Optional[_Certify] = None,
    ) -> list[str]:
        """Solves a grasp file in graspik's format (mm) into JSON lines as ``graspik solve``
        prints them, without the timing."""

def reach_map(
    model: Model,
    targets: npt.ArrayLike,
    x: Tuple[float, float],
    y: Tuple[float, float],
    z: Tuple[float, float],
    step: float,
    yaw_steps: int = 1,
    *,
    method: str = "fast",
    max_iterations: Optional[int] = None,
    budget_ms: Optional[float] = None,
    threads: Optional[int] = None,
    scene: Optional[str] = None,
    miss_iterations: Optional[int] = None,
    turns: bool = True,
    seed_iterations: int = 1000,
    certify: Optional[_Certify] = None,
) -> Dict[str, npt.NDArray[np.generic]]:
    """A reachability map: the grasp ``targets`` ``(K, 4, 4)``, given in the object's frame,
    with that frame at every (x, y, z) of the ranges (metres, ``step`` apart) turned by
    ``yaw_steps`` yaws over 360° about the base's z axis; every cell solved and classified.
    Keys: ``x``, ``y``, ``z`` (m), ``yaw`` (rad), ``status`` (uint8 ``(nx, ny, nz, nyaw)``: 0 not
    found, 1 found, 2 unreachable by the reach bounds, 3 reaches but collides), ``iterations``
    (uint32), ``seconds`` and ``q`` (radians, NaN where not found, ``shape + (dof,)``): what
    ``graspik reach`` writes, in the package's units. The same map for any ``threads``.
    ``miss_iterations`` (≥ 1) caps the budget of a cell after one that nothing reached on its
    slab, as ``graspik reach --miss-iterations`` does; ``turns=False`` leaves out the second
    pass's retries from turned cells (``--no-turns``); ``seed_iterations`` are those of its cold
    retries (``--seed-iterations``; 0: none)."""
