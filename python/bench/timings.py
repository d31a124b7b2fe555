"""Timings of the Python package (a benchmark script, not a test):

    .venv/bin/python python/bench/timings.py [--quick]

1. essaim.run on 64 robots on 64room_005 (range 1000) against the command
   line, timed alternately;
2. a Python strategy's cost per decision (a nearest in Python against the
   built-in nearest, on the same run);
3. PettingZoo steps per second, 64 agents on the same 512x512 map.
"""

import argparse
import pathlib
import subprocess
import time

import numpy as np

import essaim

ROOT = pathlib.Path(__file__).resolve().parents[2]
G1 = "scenarios/scale/64room-r1000.ron"


class PyNearest:
    def decide(self, ctx):
        if len(ctx.costs) == 0:
            return None
        return int(np.argmin(ctx.costs))


def timed(f):
    t = time.perf_counter()
    out = f()
    return time.perf_counter() - t, out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer repeats, a cut G1 run")
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()
    import os

    os.chdir(ROOT)
    binary = ROOT / "target/release/essaim"
    fields = {"max_ticks": 1500} if args.quick else None
    cli_args = [str(binary), "run", G1, "--quiet", "--format", "json"] + (
        ["--max-ticks", "1500"] if args.quick else []
    )

    print("1. essaim.run against the command line,", G1, "(quick: first 1500 ticks)" if args.quick else "")
    py, cli = [], []
    for _ in range(args.repeat):
        t, out = timed(lambda: essaim.run(G1, fields=fields))
        py.append(t)
        t, _ = timed(lambda: subprocess.run(cli_args, check=True, capture_output=True))
        cli.append(t)
    print(f"   python {min(py):.2f} s (of {[round(x, 2) for x in py]}), command line {min(cli):.2f} s "
          f"(of {[round(x, 2) for x in cli]}): ratio {min(py) / min(cli):.3f}; {out['events']} events")

    scenario = "scenarios/rooms.ron"
    print("2. a Python strategy's cost per decision,", scenario)
    t_rust, o_rust = timed(lambda: essaim.run(scenario, strategy="nearest"))
    t_py, o_py = timed(lambda: essaim.run(scenario, strategy=PyNearest()))
    per = (t_py - t_rust) / max(o_py["decisions"], 1)
    print(f"   built-in nearest {t_rust * 1e3:.1f} ms, Python nearest {t_py * 1e3:.1f} ms for "
          f"{o_py['decisions']} decisions: {per * 1e6:.0f} us a decision more "
          f"({o_py['decisions'] / t_py:.0f} decisions/s), same makespan: {o_py['makespan_ticks'] == o_rust['makespan_ticks']}")

    from essaim.pettingzoo import parallel_env

    steps = 20 if args.quick else 100
    print(f"3. PettingZoo, 64 agents on {G1}, {steps} steps of random moves")
    env = parallel_env(G1, view=5, max_cycles=steps)
    env.reset(seed=1)
    rng = np.random.default_rng(1)
    t = time.perf_counter()
    n = 0
    while env.agents:
        env.step({a: int(rng.integers(0, 5)) for a in env.agents})
        n += 1
    dt = time.perf_counter() - t
    print(f"   {n} steps in {dt:.2f} s: {n / dt:.1f} steps/s ({1e3 * dt / n:.1f} ms a step, 64 agents)")


if __name__ == "__main__":
    main()
