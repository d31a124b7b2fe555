"""essaim from Python: runs equal the recorded command-line runs, maps are
numpy arrays in the documented encoding, Python strategies decide as the
Rust ones they mimic, and errors arrive as Python exceptions that say
where and why."""

import json
import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import essaim

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"


def recorded_hashes():
    """(scenario path, strategy, trace hash) as .ci/check-trace-hashes records them."""
    out = []
    for line in (ROOT / "tests/data/trace-hashes/shipped.txt").read_text().splitlines():
        path, strategy, h = line.split()
        out.append((path, strategy, h))
    return out


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    # Scenario files name their map files relative to themselves, and the
    # recorded paths are relative to the repository.
    monkeypatch.chdir(ROOT)


@pytest.mark.parametrize(
    "path,strategy,expected",
    [r for r in recorded_hashes() if "scenarios/figures/" not in r[0]],
)
def test_runs_give_the_recorded_trace_hashes(path, strategy, expected):
    out = essaim.run(path, strategy=strategy)
    assert out["trace_hash"] == expected


def test_a_run_is_the_command_lines_json():
    binary = ROOT / "target/release/essaim"
    if not binary.exists():
        pytest.skip("no target/release/essaim: cargo build --release")
    cli = subprocess.run(
        [str(binary), "run", "scenarios/maze.ron", "--strategy", "minpos", "--seed", "3", "--format", "json"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert essaim.run("scenarios/maze.ron", strategy="minpos", seed=3) == json.loads(cli.stdout)


def test_strategies_lists_the_built_in_names():
    names = essaim.strategies()
    assert names[:2] == ["nearest", "greedy"] and "minpos" in names and "hungarian" in names


def test_maps_are_numpy_arrays_and_knowledge_only_grows():
    sim = essaim.Simulation("scenarios/rooms.ron", strategy="nearest", seed=1)
    truth = sim.true_map()
    assert truth.dtype == np.uint8 and truth.shape == (25, 33)
    assert set(np.unique(truth)) == {0, 1}
    assert sim.tick is None and sim.positions().shape == (4, 2)
    before = None
    while not sim.done:
        sim.step()
        own = sim.known_map(0)
        assert own.shape == truth.shape and own.dtype == np.uint8
        assert set(np.unique(own)) <= {0, 1, 2, 3}
        union = sim.swarm_map()
        known = union > 0
        if before is not None:
            assert (known | before == known).all(), "the swarm never forgets"
        before = known
        # What a robot knows without noise is the truth: free is 1, walls 2.
        seen = own > 0
        assert ((own[seen] == 1) == (truth[seen] == 0)).all()
        x, y = sim.positions()[0]
        assert truth[y, x] == 0, "bodies stand on free cells"
    assert sim.explored_fraction == 1.0
    assert sim.outcome() == essaim.run("scenarios/rooms.ron", strategy="nearest", seed=1)


def test_a_run_stepped_or_in_pieces_is_the_whole_run():
    whole = essaim.run("scenarios/maze.ron", strategy="greedy", seed=2)
    sim = essaim.Simulation("scenarios/maze.ron", strategy="greedy", seed=2)
    sim.run(until=10)
    assert sim.tick == 10
    sim.step()
    assert sim.tick == 11
    sim.run()
    assert sim.done and sim.outcome() == whole


class PyNearest:
    """Nearest frontier in Python: the cheapest candidate, ties to the first
    in reading order (ctx.candidates is in reading order)."""

    def __init__(self):
        self.calls = 0

    def decide(self, ctx):
        self.calls += 1
        assert ctx.map.shape == (25, 33) or ctx.map.ndim == 2
        assert ctx.candidates.shape == (len(ctx.costs), 2)
        assert ctx.peers.shape[1] == 3
        if len(ctx.costs) == 0:
            return None
        return int(np.argmin(ctx.costs))


@pytest.mark.parametrize("scenario", ["maze.ron", "rooms.ron", "corridor.ron"])
def test_a_python_nearest_decides_as_nearest(scenario):
    mine = PyNearest()
    ours = essaim.run(f"scenarios/{scenario}", strategy=mine, seed=1)
    theirs = essaim.run(f"scenarios/{scenario}", strategy="nearest", seed=1)
    assert mine.calls > 0
    assert ours["makespan_ticks"] == theirs["makespan_ticks"]
    assert ours["total_distance"] == theirs["total_distance"]
    assert ours["strategy"] == "python"
    assert essaim.run(f"scenarios/{scenario}", strategy=PyNearest(), seed=1) == ours


def test_a_strategy_that_raises_stops_the_run_naming_robot_and_tick():
    class Boom:
        def decide(self, ctx):
            if ctx.tick >= 5:
                raise KeyError("no such frontier")
            return None if len(ctx.costs) == 0 else 0

    with pytest.raises(essaim.StrategyError, match=r"robot \d+ at tick \d+") as e:
        essaim.run("scenarios/rooms.ron", strategy=Boom())
    assert isinstance(e.value.__cause__, KeyError)
    sim = essaim.Simulation("scenarios/rooms.ron", strategy=Boom())
    with pytest.raises(essaim.StrategyError):
        sim.run()
    with pytest.raises(RuntimeError, match="stopped on an error"):
        sim.step()


def test_a_bad_return_value_is_a_clear_error():
    class Wrong:
        def decide(self, ctx):
            return len(ctx.costs)  # one past the end

    with pytest.raises(ValueError, match=r"robot 0 at tick 0; expected an index into ctx.candidates"):
        essaim.run("scenarios/maze.ron", strategy=Wrong())

    class Text:
        def decide(self, ctx):
            return "north"

    with pytest.raises(ValueError, match=r"returned 'north'"):
        essaim.run("scenarios/maze.ron", strategy=Text())


def test_scenario_errors_say_where():
    with pytest.raises(essaim.ScenarioError, match="nope.ron"):
        essaim.run("scenarios/nope.ron")
    with pytest.raises(essaim.ScenarioError, match=r"<text>:1:\d+"):
        essaim.Simulation.from_ron("Scenario(map: Inline([\"...\"]), robots: At([(0, 0)]), sensr: ())")
    with pytest.raises(essaim.ScenarioError, match="comm has no field `rnage`"):
        essaim.run("scenarios/maze.ron", fields={"comm.rnage": 3.0})
    with pytest.raises(ValueError, match="unknown strategy `fastest`"):
        essaim.run("scenarios/maze.ron", strategy="fastest")
    with pytest.raises(ValueError, match="decide"):
        essaim.run("scenarios/maze.ron", strategy=42)


def test_fields_and_scenario_text():
    near = essaim.run("scenarios/rooms.ron", fields={"comm.range": 2.0})
    far = essaim.run("scenarios/rooms.ron", fields={"comm.range": 50.0, "redecide": "every_step"})
    assert near["trace_hash"] != far["trace_hash"]
    text = (SCENARIOS / "maze.ron").read_text()
    sim = essaim.Simulation.from_ron(text, strategy="minpos", seed=4)
    sim.run()
    assert sim.outcome() == essaim.run("scenarios/maze.ron", strategy="minpos", seed=4)
    cut = essaim.run("scenarios/rooms.ron", max_ticks=20)
    assert cut["reason"] == "max_ticks"


def test_sweeps_return_one_row_per_run_with_axis_columns(tmp_path):
    sweep = tmp_path / "s.ron"
    sweep.write_text(
        f'Sweep(scenarios: ["{SCENARIOS / "maze.ron"}"], strategies: ["nearest", "minpos"], seeds: 2,'
        ' vary: {"comm.range": [3.0, 20.0]})'
    )
    rows = essaim.sweep(sweep, jobs=2)
    assert len(rows) == 8
    assert {r["comm.range"] for r in rows} == {"3.0", "20.0"}
    assert all(r["completed"] for r in rows)
    again = essaim.sweep(sweep, jobs=1, out=tmp_path / "out")
    assert again == rows
    assert (tmp_path / "out" / "results.csv").exists()


def test_acting_between_steps_is_reproducible_and_refused_when_it_does_not_fit():
    def scripted():
        sim = essaim.Simulation("scenarios/rooms.ron", seed=1)
        sim.run(until=100)
        sim.act("close", cell=(16, 5))  # the door between the upper rooms
        sim.act("crash", robot=3)
        with pytest.raises(ValueError, match="crashed already"):
            sim.act("crash", robot=3)
        with pytest.raises(ValueError, match="outside"):
            sim.act("close", cell=(99, 1))
        with pytest.raises(ValueError, match="needs robot"):
            sim.act("revive")
        sim.run(until=150)
        assert sim.last_decision(3)[0] <= 100
        assert sim.radio()["messages_sent"] > 0
        sim.run()
        return sim.outcome()

    a, b = scripted(), scripted()
    assert a == b
    assert a["trace_hash"] != essaim.run("scenarios/rooms.ron", seed=1)["trace_hash"]
