"""A PettingZoo ``ParallelEnv`` over an essaim scenario: each robot is an
agent that moves one cell at a time, sees its own map around it, and is
rewarded for what the swarm learns.

>>> from essaim.pettingzoo import parallel_env
>>> env = parallel_env("scenarios/rooms.ron", view=5)
>>> obs, infos = env.reset(seed=1)
>>> actions = {a: env.action_space(a).sample() for a in env.agents}
>>> obs, rewards, terminations, truncations, infos = env.step(actions)

The robots are the scenario's, with its radio, protocol and sensor: each
keeps its own map from its readings and what it hears, so an agent's
observation is what that robot knows, not the truth (a decentralised
policy reads only its own).

Spaces, for every agent:

- action: ``Discrete(5)``: 0 stays, 1 to 4 go one cell north, east, south,
  west (``Discrete(9)`` with the scenario's ``movement: eight``: 5 to 8 go
  north-east, south-east, south-west, north-west). A robot facing elsewhere
  turns first; a wall or another robot in the way leaves it where it is.
- observation: ``Dict(map=Box(0, 3, (2·view+1, 2·view+1), uint8),
  pose=Box((0, 0, 0), (width-1, height-1, 7), int64))``: its own map
  around its cell (0 unknown, 1 free, 2 obstacle, 3 conflict; past the
  map's edge 2), rows ``y``, columns ``x``, the robot at the centre; and
  its pose, x, y and heading (0 N, 1 E, 2 S, 3 W, 4 NE, 5 SE, 6 SW, 7 NW).

A step gives every live agent its move and runs the simulation until all
moves are over (a turn and a step take the scenario's ``body`` ticks; at
most ``ticks_per_step`` ticks). Every agent's reward is the number of cells
the swarm learnt in that step (a shared, cooperative reward). All agents
terminate when the swarm knows every reachable cell, and are truncated
after ``max_cycles`` steps or at the scenario's ``max_ticks``.
``reset(seed=s)`` starts the scenario again with seed ``s`` (else the
scenario's own): the same seed and the same actions give the same episode.
"""

from __future__ import annotations

import functools
from typing import Any, Mapping, Optional

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from . import Simulation

__all__ = ["ExplorationEnv", "parallel_env"]


class ExplorationEnv(ParallelEnv):
    """Multi-robot exploration of an essaim scenario, one agent per robot."""

    metadata = {"name": "essaim_exploration_v0", "render_modes": [], "is_parallelizable": True}

    def __init__(
        self,
        path: str,
        *,
        view: int = 5,
        max_cycles: int = 1000,
        ticks_per_step: int = 50,
        seed: Optional[int] = None,
        fields: Optional[Mapping[str, Any]] = None,
    ) -> None:
        if view < 0:
            raise ValueError(f"view is {view}; expected 0 or more cells around the robot")
        self._path = str(path)
        self._view = view
        self._fields = dict(fields) if fields else None
        self._seed = seed
        self.max_cycles = max_cycles
        self.ticks_per_step = ticks_per_step
        probe = Simulation(self._path, seed=seed, fields=self._fields, commanded=True)
        height, width = probe.true_map().shape
        self._moves = probe.moves
        self.possible_agents = [f"robot_{i}" for i in range(probe.robots)]
        self.agents: list[str] = []
        side = 2 * view + 1
        self._observation_space = spaces.Dict(
            {
                "map": spaces.Box(0, 3, (side, side), np.uint8),
                "pose": spaces.Box(
                    np.array([0, 0, 0], dtype=np.int64),
                    np.array([width - 1, height - 1, 7], dtype=np.int64),
                    dtype=np.int64,
                ),
            }
        )
        self._action_space = spaces.Discrete(self._moves)
        self._sim: Optional[Simulation] = None
        self._known = 0
        self._cycles = 0

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent: str) -> spaces.Space:
        return self._observation_space

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent: str) -> spaces.Space:
        return self._action_space

    def _observe(self) -> dict[str, dict[str, np.ndarray]]:
        assert self._sim is not None
        maps = self._sim.windows(self._view)
        poses = self._sim.poses()
        index = {a: i for i, a in enumerate(self.possible_agents)}
        return {a: {"map": maps[index[a]], "pose": poses[index[a]]} for a in self.agents}

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        if seed is not None:
            self._seed = seed
        self._sim = Simulation(self._path, seed=self._seed, fields=self._fields, commanded=True)
        self._sim.step()  # tick 0: the bodies start and sense
        self.agents = self.possible_agents[:]
        self._known = self._sim.known_cells
        self._cycles = 0
        return self._observe(), {a: {} for a in self.agents}

    def step(self, actions: Mapping[str, Any]):
        if self._sim is None:
            raise RuntimeError("reset() the environment before step()")
        sim = self._sim
        index = {a: i for i, a in enumerate(self.possible_agents)}
        for agent, action in actions.items():
            if agent not in index:
                raise KeyError(f"no agent {agent!r}; agents are {self.possible_agents}")
            if agent in self.agents:
                sim.give(index[agent], int(action))
        for _ in range(self.ticks_per_step):
            if sim.done:
                break
            sim.step()
            if sim.all_over():
                break
        known = sim.known_cells
        reward = float(known - self._known)
        self._known = known
        self._cycles += 1
        complete = sim.explored_fraction >= 1.0
        cut = self._cycles >= self.max_cycles or (sim.done and not complete)
        agents = self.agents
        observations = self._observe()
        rewards = {a: reward for a in agents}
        terminations = {a: complete for a in agents}
        truncations = {a: cut and not complete for a in agents}
        infos = {a: {"tick": sim.tick, "explored_fraction": sim.explored_fraction} for a in agents}
        if complete or cut:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """What the swarm knows together, ``uint8`` (height, width)."""
        if self._sim is None:
            raise RuntimeError("reset() the environment first")
        return self._sim.swarm_map()

    def close(self) -> None:
        self._sim = None


def parallel_env(path: str, **options: Any) -> ExplorationEnv:
    """The environment of the scenario at ``path`` (a ``.ron`` scenario or
    a bare map file); ``options`` are ``ExplorationEnv``'s: ``view``,
    ``max_cycles``, ``ticks_per_step``, ``seed``, ``fields``."""
    return ExplorationEnv(path, **options)
