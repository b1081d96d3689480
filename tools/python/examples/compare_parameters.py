"""Plan a real MOONS field with two parameter sets and compare them.

    python3 compare_parameters.py [--shared ../shared] [--field 1] [--out DIR] [--hex N]

Reads the MOONS 2016 focal plane (1006 positioners) and its target set FIELD from the shared
data folder, in place. Plans it with the default parameters and with the forward DNF alone
(the paper's method, without the way back), prints a table of the two, and writes for each
its trajectory, its plan report and the project's HTML report (the converged-vs-time plot,
the clearances, the deadlocked units). With --hex N it plans a generated N-positioner field
instead (no shared data needed).
"""
import argparse
import os

import numpy as np

import fibertwin

PARAMETER_SETS = {
    "default": {},
    "forward only": {"reverse": 0},
}


def load(args):
    if args.hex:
        return fibertwin.load_scene(model="moons", hex=args.hex, random_targets=args.field)
    data = os.path.join(args.shared, "data", "moons", "from_Stefano", "1006Pos")
    return fibertwin.load_scene(
        model="moons",
        layout=os.path.join(data, "mpmcfgINSfps_2016_07_25.cfg"),
        targets=os.path.join(data, f"output_{args.field}.txt"))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shared", default=os.path.join("..", "shared"))
    parser.add_argument("--field", type=int, default=1)
    parser.add_argument("--hex", type=int, default=0)
    parser.add_argument("--out", default="compare-out")
    parser.add_argument("--video-fps", type=float, default=2.0)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    scene = load(args)
    print(f"{scene.name}: {scene.positioners} positioners, {scene.targets} targets")
    print(f"{'parameters':14} {'converged':>10} {'makespan s':>11} {'x bound':>8} "
          f"{'plan s':>7}  stop")
    plans = {}
    for name, params in PARAMETER_SETS.items():
        plan = fibertwin.plan(scene, params=params)
        plans[name] = plan
        stem = os.path.join(args.out, name.replace(" ", "-"))
        plan.write(stem + ".csv")
        plan.write_report(stem + ".json")
        fibertwin.html_report(scene, plan.trajectory, plan_report=stem + ".json",
                              out=stem + ".html", video_fps=args.video_fps)
        print(f"{name:14} {plan.converged:>5}/{scene.targets:<4} {plan.makespan_s:>11.2f} "
              f"{plan.makespan_s / plan.lower_bound_s:>8.2f} {plan.plan_seconds:>7.2f}  "
              f"{plan.stop_reason}")

    # Convergence over time, from the report's curve (the HTML reports plot the same).
    for name, plan in plans.items():
        curve = np.asarray(plan.report["converged_vs_time"])  # rows of (t_s, converged)
        share = curve[:, 1] / max(scene.targets, 1)
        half = curve[np.argmax(share >= 0.5), 0] if share.max() >= 0.5 else float("nan")
        last = curve[np.argmax(curve[:, 1] == curve[:, 1].max()), 0]
        print(f"{name}: half the targets on target at {half:.2f} s, the last of them at "
              f"{last:.2f} s")
    print(f"reports: {args.out}/*.html")


if __name__ == "__main__":
    main()
