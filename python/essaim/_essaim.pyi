"""Type stubs of the Rust extension module (re-exported by ``essaim``)."""

from os import PathLike
from typing import Any, Mapping, Optional, Protocol, Union

import numpy as np
import numpy.typing as npt

Path = Union[str, "PathLike[str]"]
FieldValue = Union[bool, int, float, str]

__version__: str

class ScenarioError(ValueError):
    """A scenario, map or sweep file that cannot be run (the message gives
    the file, line and column and what was expected)."""

class StrategyError(RuntimeError):
    """A Python strategy raised (the cause); the message names the robot
    and the tick. A return value that is not a candidate is a ValueError."""

class DecisionContext(Protocol):
    """What ``decide(ctx)`` is given: one robot's own view."""

    robot: int
    """The deciding robot's id."""
    tick: int
    """Now."""
    position: tuple[int, int]
    """Its cell, (x, y), by dead reckoning."""
    candidates: npt.NDArray[np.int64]
    """(k, 2) int64: the candidate cells it can reach, (x, y) rows, in reading order."""
    costs: npt.NDArray[np.int64]
    """(k,) int64: its own path cost to each candidate."""
    peers: npt.NDArray[np.int64]
    """(m, 3) int64: each teammate it has heard of, (id, x, y) as last heard."""
    peer_targets: npt.NDArray[np.int64]
    """(j, 3) int64: the targets teammates announced, (id, x, y)."""
    heard_at: npt.NDArray[np.int64]
    """(m,) int64: when each teammate of ``peers`` was last heard."""
    current_target: Optional[tuple[int, int]]
    """The target it is heading for, if any."""
    map: npt.NDArray[np.uint8]
    """(height, width) uint8: its own map, 0 unknown, 1 free, 2 obstacle, 3 conflict."""

class PythonStrategy(Protocol):
    def decide(self, ctx: DecisionContext) -> Optional[int]:
        """The index of the chosen candidate in ``ctx.candidates``, or None to stay idle."""
        ...

Strategy = Union[str, PythonStrategy, None]

def run(
    path: Path,
    strategy: Strategy = None,
    seed: Optional[int] = None,
    max_ticks: Optional[int] = None,
    fields: Optional[Mapping[str, FieldValue]] = None,
) -> dict[str, Any]:
    """Runs a scenario (``.ron``) or a bare map file to the end; the fields
    of ``essaim run --format json``. ``fields`` sets scenario fields by
    path, e.g. ``{"comm.range": 20.0, "redecide": "every_step"}``."""
    ...

def strategies() -> list[str]:
    """The registered strategy names."""
    ...

def sweep(path: Path, jobs: int = 0, out: Optional[Path] = None) -> list[dict[str, Any]]:
    """Runs a sweep file; one dict per run (the columns of results.csv)."""
    ...

class Simulation:
    """One run, stepped from Python."""

    def __init__(
        self,
        path: Path,
        strategy: Strategy = None,
        seed: Optional[int] = None,
        max_ticks: Optional[int] = None,
        fields: Optional[Mapping[str, FieldValue]] = None,
        commanded: bool = False,
    ) -> None:
        """``commanded=True``: no strategy; each robot carries out the moves
        given with ``give`` (keeping and sharing its own map as ever)."""
        ...
    @staticmethod
    def from_ron(
        text: str,
        strategy: Strategy = None,
        seed: Optional[int] = None,
        max_ticks: Optional[int] = None,
        fields: Optional[Mapping[str, FieldValue]] = None,
        commanded: bool = False,
    ) -> "Simulation": ...
    def step(self) -> None:
        """Runs one tick (tick 0 at the first call)."""
        ...
    def run(self, until: Optional[int] = None) -> None:
        """Runs every tick up to and including ``until``, or to the end."""
        ...
    @property
    def tick(self) -> Optional[int]:
        """The last tick run; None before the first step."""
        ...
    @property
    def done(self) -> bool: ...
    @property
    def robots(self) -> int: ...
    @property
    def explored_fraction(self) -> float: ...
    def outcome(self) -> dict[str, Any]:
        """The dict ``run`` returns; the run must be over."""
        ...
    def true_map(self) -> npt.NDArray[np.uint8]:
        """(height, width) uint8: 0 free, 1 obstacle."""
        ...
    def known_map(self, robot: int) -> npt.NDArray[np.uint8]:
        """(height, width) uint8: robot's own map, 0 unknown, 1 free, 2 obstacle, 3 conflict."""
        ...
    def swarm_map(self) -> npt.NDArray[np.uint8]:
        """The join of every robot's map, encoded as ``known_map``."""
        ...
    def positions(self) -> npt.NDArray[np.int64]:
        """(robots, 2) int64: each body's true cell, x then y."""
        ...
    def give(self, robot: int, move_code: int) -> None:
        """A commanded robot's next move: 0 stays, 1-4 go N, E, S, W (5-8: NE, SE, SW, NW)."""
        ...
    def pending(self, robot: int) -> bool:
        """Whether the robot has a move given and not yet over."""
        ...
    def all_over(self) -> bool:
        """Whether every robot's moves are over."""
        ...
    @property
    def moves(self) -> int:
        """Moves a commanded robot may take: 5, or 9 with 8-connected movement."""
        ...
    @property
    def known_cells(self) -> int:
        """Cells (free or obstacle) some robot knows."""
        ...
    def windows(self, half: int) -> npt.NDArray[np.uint8]:
        """(robots, 2*half+1, 2*half+1) uint8: each robot's own map around its cell (off the map: 2)."""
        ...
    def poses(self) -> npt.NDArray[np.int64]:
        """(robots, 3) int64: x, y, heading (0 N, 1 E, 2 S, 3 W, 4 NE, 5 SE, 6 SW, 7 NW)."""
        ...
    def act(self, action: str, robot: Optional[int] = None, cell: Optional[tuple[int, int]] = None) -> None:
        """Between steps: "crash", "revive", "blackout_start", "blackout_end" (robot=)
        or "close", "open" (cell=(x, y)); first of the next tick, traced there."""
        ...
    def last_decision(self, robot: int) -> Optional[tuple[int, Optional[tuple[int, int]], Optional[int]]]:
        """(tick, target or None, cost or None) of the robot's latest decision."""
        ...
    def radio(self) -> dict[str, int]:
        """messages_sent, messages_relayed, messages_delivered, messages_dropped, bytes_sent so far."""
        ...
