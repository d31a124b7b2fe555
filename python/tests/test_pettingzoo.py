"""The PettingZoo environment: the API test passes, episodes are
reproducible from a seed, observations are the robot's own map around it
and its pose, and moves move the robots one cell."""

import pathlib

import numpy as np
import pytest

pettingzoo = pytest.importorskip("pettingzoo")
from pettingzoo.test import parallel_api_test  # noqa: E402

from essaim.pettingzoo import parallel_env  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def test_the_parallel_api_test_passes():
    parallel_api_test(parallel_env("scenarios/rooms.ron", view=3), num_cycles=200)


def episode(seed, steps=60):
    env = parallel_env("scenarios/rooms.ron", view=2, max_cycles=steps)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(7)
    trail = [obs]
    rewards = []
    while env.agents:
        actions = {a: int(rng.integers(0, env.action_space(a).n)) for a in env.agents}
        obs, rew, term, trunc, _ = env.step(actions)
        trail.append(obs)
        rewards.append(rew)
    return trail, rewards


def same(a, b):
    return all(
        a[k].keys() == b[k].keys() and all(np.array_equal(a[k][f], b[k][f]) for f in a[k])
        for k in a
    )


def test_the_same_seed_and_actions_give_the_same_episode():
    a, ra = episode(1)
    b, rb = episode(1)
    assert len(a) == len(b) and all(same(x, y) for x, y in zip(a, b)) and ra == rb
    assert sum(r["robot_0"] for r in ra) > 0, "moving about, the swarm learns"


def test_observations_are_the_robots_own_map_and_pose():
    env = parallel_env("scenarios/corridor.ron", view=2)
    obs, _ = env.reset(seed=1)
    space = env.observation_space("robot_3")
    o = obs["robot_3"]
    assert space.contains(o)
    x, y, heading = o["pose"]
    assert (x, y, heading) == (11, 1, 1)  # the corridor's rightmost robot, facing east
    assert o["map"][2, 2] == 1, "it stands on a free cell it knows"
    assert (o["map"][0, :] == 2).all(), "the wall above the corridor"
    # East is free: one step east moves it one cell, and it learns the corridor ahead.
    obs, rew, *_ = env.step({"robot_3": 2})
    assert tuple(obs["robot_3"]["pose"][:2]) == (12, 1)
    assert rew["robot_3"] >= 0
    # Robot 2's west is robot 1: it turns to face west and stays.
    obs, *_ = env.step({"robot_2": 4})
    assert tuple(obs["robot_2"]["pose"]) == (10, 1, 3)


def test_bad_actions_and_agents_are_refused():
    env = parallel_env("scenarios/rooms.ron")
    env.reset(seed=1)
    with pytest.raises(ValueError, match="expected 0 \\(stay\\) to 4"):
        env.step({"robot_0": 9})
    with pytest.raises(KeyError, match="robot_9"):
        env.step({"robot_9": 0})
