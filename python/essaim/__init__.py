"""essaim: reproducible simulation of decentralised multi-robot exploration.

Robots with their own maps explore an unknown grid and share what they
learn over a short-range, lossy radio; a run is a pure function of its
scenario and seed. This package drives the Rust core:

>>> import essaim
>>> out = essaim.run("scenarios/maze.ron", strategy="minpos", seed=3)
>>> out["completed"], out["makespan_ticks"]            # doctest: +SKIP
(True, 123)
>>> sim = essaim.Simulation("scenarios/rooms.ron", strategy="nearest")
>>> sim.run(until=50)
>>> sim.known_map(0).shape                               # doctest: +SKIP
(25, 33)

``run`` returns exactly the fields of ``essaim run --format json`` (the
same ``trace_hash`` as the command line for the same scenario and seed).
A strategy may be written in Python: any object with ``decide(ctx)``
(see ``Simulation`` and the guide, docs/guide/python.md).
"""

from ._essaim import (
    ScenarioError,
    Simulation,
    StrategyError,
    __version__,
    run,
    strategies,
    sweep,
)

__all__ = [
    "ScenarioError",
    "Simulation",
    "StrategyError",
    "__version__",
    "run",
    "strategies",
    "sweep",
]
