"""Planning from Python against the command line: the same plan, and what it costs.

    PYTHONPATH=build/python python3 bench/python_overhead.py [--rounds 5] [--binary build/bin/fibertwin]

Plans the default scene (1051 MOONS positioners, random field 1) alternately with the command
line (its report's plan_seconds) and with fibertwin.plan in this process (Plan.plan_seconds), and
prints per round and as medians the wall time and the microseconds per positioner-step; it also
times the calls around the plan (load_scene, the report dict, the array views) and checks that
both trajectories are the same bytes.
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

import fibertwin


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--binary", default=os.path.join("build", "bin", "fibertwin"))
    args = parser.parse_args()
    work = tempfile.mkdtemp()
    cli_us, py_us, cli_s, py_s, around = [], [], [], [], []
    for k in range(args.rounds):
        subprocess.run([args.binary, "plan", "--out", f"{work}/cli.csv", "--report",
                        f"{work}/cli.json", "--quiet"], check=True)
        with open(f"{work}/cli.json") as f:
            r = json.load(f)
        cli_s.append(r["plan_seconds"])
        cli_us.append(1e6 * r["plan_seconds"] / (r["steps"] * r["positioners"]))

        t0 = time.perf_counter()
        scene = fibertwin.load_scene()
        plan = fibertwin.plan(scene)
        t1 = time.perf_counter()
        report = plan.report
        alpha = plan.trajectory.alpha
        t2 = time.perf_counter()
        py_s.append(plan.plan_seconds)
        py_us.append(1e6 * plan.plan_seconds / (plan.steps * scene.positioners))
        around.append((t1 - t0 - plan.plan_seconds) + (t2 - t1))
        plan.write(f"{work}/py.csv")
        with open(f"{work}/cli.csv", "rb") as a, open(f"{work}/py.csv", "rb") as b:
            same = a.read() == b.read()
        print(f"round {k + 1}: command line {cli_s[-1]:.3f} s ({cli_us[-1]:.2f} us/pos-step), "
              f"Python {py_s[-1]:.3f} s ({py_us[-1]:.2f} us/pos-step), around the plan "
              f"{around[-1]:.3f} s, {alpha.shape} {report['converged']} converged, "
              f"{'same bytes' if same else 'DIFFERENT'}")
        if not same:
            raise SystemExit("the trajectories differ")
    print(f"median: command line {statistics.median(cli_s):.3f} s "
          f"({statistics.median(cli_us):.2f} us per positioner-step), Python "
          f"{statistics.median(py_s):.3f} s ({statistics.median(py_us):.2f}), around the plan "
          f"{statistics.median(around):.3f} s")


if __name__ == "__main__":
    main()
