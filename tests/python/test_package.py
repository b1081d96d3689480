"""fibertwin from Python: the same plans as the command line, NumPy views, errors, the GIL."""
import json
import math
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import fibertwin

FIELD = ["--model", "moons", "--hex", "91", "--random-targets", "2"]


def field():
    return fibertwin.load_scene(model="moons", hex=91, random_targets=2)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def same_as_the_command_line(tmp_path, run_cli, plan, *flags):
    """`plan` (from Python) writes the trajectory `fibertwin plan FIELD flags` writes, and its
    report is the command line's but for the planning time."""
    cli_traj, cli_report = tmp_path / "cli.csv", tmp_path / "cli.json"
    run_cli("plan", *FIELD, *flags, "--out", str(cli_traj), "--report", str(cli_report),
            "--quiet")
    plan.write(str(tmp_path / "py.csv"))
    assert read(tmp_path / "py.csv") == read(cli_traj)
    ours, theirs = plan.report, json.loads(read(cli_report))
    for report in (ours, theirs):
        report.pop("plan_seconds", None)
    assert ours == theirs
    return ours


def test_a_plan_is_the_command_lines_bit_for_bit(tmp_path, run_cli):
    plan = fibertwin.plan(field())
    same_as_the_command_line(tmp_path, run_cli, plan)
    # Any thread count: the same plan.
    two = fibertwin.plan(field(), threads=2)
    assert np.array_equal(two.trajectory.alpha, plan.trajectory.alpha)
    assert np.array_equal(two.trajectory.beta, plan.trajectory.beta)


def test_the_drivers_move_is_the_command_lines_and_keeps_every_rule(tmp_path, run_cli):
    driven = fibertwin.plan(field(), drive=True)
    report = same_as_the_command_line(tmp_path, run_cli, driven, "--drive")
    assert report["drive"]["rules"] == "moons-waveform"
    # One sample per 125 ms segment, where the plan samples every 50 ms.
    assert np.allclose(np.diff(driven.trajectory.times), 0.125)
    run_cli("export", *FIELD, "--traj", str(tmp_path / "py.csv"), "--out",
            str(tmp_path / "w.json"), "--quiet")
    run_cli("export", *FIELD, "--check", str(tmp_path / "w.json"), "--quiet")
    # A model without a driver's rule set is refused before anything is planned.
    with pytest.raises(fibertwin.InputError, match="drive"):
        fibertwin.plan(fibertwin.load_scene(model="desi", hex=19, random_targets=1), drive=True)


def test_guarding_the_bodies_plans_as_the_command_line_does(tmp_path, run_cli):
    field = ["--hex", "37", "--random-targets", "3", "--guard-bodies"]
    run_cli("plan", *field, "--out", str(tmp_path / "cli.csv"), "--quiet")
    plan = fibertwin.plan(fibertwin.load_scene(hex=37, random_targets=3, guard_bodies=True))
    plan.write(str(tmp_path / "py.csv"))
    assert read(tmp_path / "py.csv") == read(tmp_path / "cli.csv")
    assert "beta_arm_z6_7" in plan.report["min_clearance_mm"]


def test_parameters_by_their_report_names_match_the_flags(tmp_path, run_cli):
    run_cli("plan", *FIELD, "--strategy", "forward", "--repulsion-gain", "0.05", "--out",
            str(tmp_path / "cli.csv"), "--quiet")
    plan = fibertwin.plan(field(), params={"reverse": 0, "repulsion_gain": 0.05})
    plan.write(str(tmp_path / "py.csv"))
    assert read(tmp_path / "py.csv") == read(tmp_path / "cli.csv")


def test_the_arrays_are_views_of_the_plan_with_their_shape_and_dtype(tmp_path, run_cli):
    scene = field()
    plan = fibertwin.plan(scene)
    traj = plan.trajectory
    n, samples = scene.positioners, traj.samples
    assert traj.alpha.shape == (samples, n) and traj.beta.shape == (samples, n)
    assert traj.times.shape == (samples,)
    for a in (traj.alpha, traj.beta, traj.times):
        assert a.dtype == np.float64
        assert not a.flags.owndata  # a view of the C++ storage, not a copy
        with pytest.raises(ValueError):  # read-only: what was checked is what is written
            a[0] = 1.0
    # Two reads see the same memory, which outlives the Plan object.
    assert np.shares_memory(plan.trajectory.alpha, traj.alpha)
    alpha = traj.alpha
    del plan, traj
    assert np.all(np.isfinite(alpha))
    # The values are the file's: read back from the CSV the command line wrote.
    run_cli("plan", *FIELD, "--out", str(tmp_path / "cli.csv"), "--quiet")
    back = fibertwin.read_trajectory(str(tmp_path / "cli.csv"), scene)
    assert np.array_equal(back.alpha, alpha)
    assert scene.ids.dtype.kind == "i" and len(scene.ids) == n
    # The scene's geometry: bases on the 2016 pitch, start poses where the trajectory starts.
    assert scene.bases_mm.shape == (n, 2) and np.allclose(scene.bases_mm[0], 0)
    assert np.isclose(np.linalg.norm(scene.bases_mm[1]), 25.2587)
    assert np.allclose(scene.start, np.stack([alpha[0], back.beta[0]], axis=1), atol=1e-8)
    targeted = ~np.isnan(scene.targets_mm[:, 0])
    assert targeted.sum() == scene.targets
    errors = fibertwin.plan(scene).final_error_mm
    assert errors.shape == (n,) and np.all(errors[~targeted] == 0)


def test_bad_input_raises_the_command_lines_message_and_exit_code(tmp_path):
    with pytest.raises(fibertwin.InputError) as e:
        fibertwin.load_scene(layout=str(tmp_path / "missing.csv"), random_targets=1)
    assert "missing.csv: cannot open the file" in str(e.value) and e.value.exit_code == 3
    assert isinstance(e.value, ValueError)
    with pytest.raises(fibertwin.InputError) as e:
        fibertwin.plan(field(), params={"no_such_parameter": 1})
    assert "no_such_parameter" in str(e.value) and e.value.exit_code == 2
    for bad in ({"dt_s": -1.0}, {"dt_s": float("nan")}, {"max_escapes": 1.5}):
        with pytest.raises(fibertwin.InputError) as e:
            fibertwin.plan(field(), params=bad)
        assert e.value.exit_code == 2, bad
    with pytest.raises(fibertwin.InputError):
        fibertwin.plan(field(), threads=-1)
    layout = tmp_path / "l.csv"
    layout.write_text("id,x_mm,y_mm\n1,0,0\n")
    targets = tmp_path / "t.csv"
    targets.write_text("id,x_mm,y_mm,parity\n1,24.8,0,R\n")  # beyond beta's stop in parity R
    scene = fibertwin.load_scene(layout=str(layout), targets=str(targets))
    with pytest.raises(fibertwin.InputError) as e:
        fibertwin.plan(scene)
    assert "unreachable within the joint ranges" in str(e.value) and e.value.exit_code == 4
    skipped = fibertwin.load_scene(layout=str(layout), targets=str(targets), skip_invalid=True)
    assert [k["id"] for k in skipped.skipped] == [1]
    assert fibertwin.plan(skipped).stop_reason


def test_check_validate_and_render_give_the_commands_reports(tmp_path):
    scene = fibertwin.load_scene(model="moons", hex=19, random_targets=4)
    plan = fibertwin.plan(scene)
    check = fibertwin.check(scene, plan.trajectory)
    assert check["collisions"] == [] and check["violations"] == []
    twin = fibertwin.validate(scene, plan.trajectory)
    assert twin["verdict"] == "clean" and twin["positioners"] == 19
    still = tmp_path / "still.png"
    fibertwin.render(scene, plan.trajectory, still=str(still), size=(320, 240))
    assert read(still)[:8] == b"\x89PNG\r\n\x1a\n"
    frames = tmp_path / "frames"
    stats = fibertwin.render(scene, plan.trajectory, png_dir=str(frames), size=(160, 120), fps=1)
    assert stats["frames"] >= 2 and len(list(frames.glob("frame_*.png"))) == stats["frames"]
    with pytest.raises(fibertwin.InputError):
        fibertwin.render(scene, plan.trajectory)  # nothing to write


def test_the_way_back_is_the_command_lines_and_ends_at_the_datum(tmp_path, run_cli):
    run_cli("plan", *FIELD, "--to-datum", "--out", str(tmp_path / "cli.csv"), "--quiet")
    scene = field()
    back = fibertwin.plan(scene).trajectory.played_backwards()
    back.write(str(tmp_path / "py.csv"), scene)
    assert read(tmp_path / "py.csv") == read(tmp_path / "cli.csv")
    check = fibertwin.check(scene, back, to_datum=True)
    assert check["ok"] and check["at_datum"] == 91
    assert not fibertwin.check(scene, back)["ok"]  # it does not start at the datum


def test_decollide_separates_a_tangled_start_as_the_command_line_does(tmp_path, run_cli):
    layout, targets = tmp_path / "l.csv", tmp_path / "t.csv"
    layout.write_text("id,x_mm,y_mm,alpha_deg,beta_deg\n1,0,0,5,360\n2,25.2587,0,180,360\n")
    targets.write_text("id,x_mm,y_mm\n")
    run_cli("decollide", "--layout", str(layout), "--targets", str(targets), "--out",
            str(tmp_path / "cli.csv"), "--quiet")
    scene = fibertwin.load_scene(layout=str(layout), targets=str(targets))
    move, report = fibertwin.decollide(scene)
    assert report["separated"] and [p["ids"] for p in report["touching"]] == [[1, 2]]
    move.write(str(tmp_path / "py.csv"), scene)
    assert read(tmp_path / "py.csv") == read(tmp_path / "cli.csv")
    assert fibertwin.check(scene, move, separating=True)["ok"]
    assert fibertwin.check(scene, move)["collisions"]
    with pytest.raises(fibertwin.InputError):
        fibertwin.decollide(scene, guard_clearance_mm=-1)


def test_a_recorded_field_replays_to_its_stored_digest():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    out = fibertwin.regress(os.path.join(root, "scenes", "fields", "moons-hex-61-fill1.0.json"))
    assert out["digest"] == out["stored_digest"]
    assert out["check"] == "ok"


def test_planning_releases_the_gil():
    scene = fibertwin.load_scene(model="moons", hex=397, random_targets=5)
    ticks = []
    during = {}

    def planner():
        during["before"] = len(ticks)
        fibertwin.plan(scene)
        during["after"] = len(ticks)

    worker = threading.Thread(target=planner)
    worker.start()
    while worker.is_alive():
        ticks.append(1)
        time.sleep(0.001)
    worker.join()
    # Held, the GIL would let this thread tick only between two bytecodes of the planner's
    # thread; released, it ticks all through the plan (hundreds of times).
    assert during["after"] - during["before"] > 20, during


def test_python_m_fibertwin_is_the_command_line(tmp_path, run_cli):
    run_cli("plan", *FIELD, "--out", str(tmp_path / "cli.csv"), "--quiet")
    env = dict(os.environ)
    module = subprocess.run([sys.executable, "-m", "fibertwin", "plan", *FIELD, "--out",
                             str(tmp_path / "py.csv"), "--quiet"], capture_output=True, env=env)
    assert module.returncode == 0, module.stderr
    assert read(tmp_path / "py.csv") == read(tmp_path / "cli.csv")
    usage = subprocess.run([sys.executable, "-m", "fibertwin", "plan", "--no-such-flag"],
                           capture_output=True, text=True)
    cli = run_cli("plan", "--no-such-flag", check=False)
    assert usage.returncode == cli.returncode == 2
    assert usage.stderr == cli.stderr


def test_the_plan_report_and_the_html_report_are_the_commands(tmp_path, run_cli):
    scene = fibertwin.load_scene(model="moons", hex=19, random_targets=4)
    plan = fibertwin.plan(scene)
    plan.write_report(str(tmp_path / "r.json"))
    report = json.loads(read(tmp_path / "r.json"))
    assert report["converged"] == plan.converged == report["targets"]
    fibertwin.html_report(scene, plan.trajectory, plan_report=str(tmp_path / "r.json"),
                          out=str(tmp_path / "r.html"), video_size=(160, 120), video_fps=1)
    html = read(tmp_path / "r.html").decode()
    assert html.startswith("<!DOCTYPE html>") and "<svg" in html


def test_the_example_compares_two_parameter_sets(tmp_path):
    example = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
        os.path.abspath(__file__)))), "tools", "python", "examples", "compare_parameters.py")
    out = subprocess.run([sys.executable, example, "--hex", "37", "--out", str(tmp_path),
                          "--video-fps", "1"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "default" in out.stdout and "forward only" in out.stdout
    for stem in ("default", "forward-only"):
        for ext in (".csv", ".json", ".html"):
            assert (tmp_path / (stem + ext)).stat().st_size > 0


def test_black_dots_park_the_units_without_a_target(tmp_path):
    # PFS's seven-cobra hex (8 mm pitch): the sites by distance, then angle.
    sites = [(0.0, 0.0)] + [
        (8 * math.cos(math.radians(a)), 8 * math.sin(math.radians(a))) for a in range(0, 360, 60)
    ]
    dots = tmp_path / "dots.csv"
    dots.write_text(
        "spotId,x,y,r\n"
        + "".join(f"{k + 1},{x + 2.0},{y + 1.0},0.75\n" for k, (x, y) in enumerate(sites))
    )
    plain = fibertwin.load_scene(model="pfs", hex=7, random_targets=1, fill=0.4)
    parked = fibertwin.load_scene(
        model="pfs", hex=7, random_targets=1, fill=0.4, black_dots=str(dots)
    )
    assert plain.targets < 7
    assert parked.targets == 7
    assert fibertwin.plan(parked).converged == 7


def test_sdssv_point_lists_are_the_command_lines_in_jaegers_form(tmp_path, run_cli):
    args = ["--model", "sdssv", "--hex", "19", "--random-targets", "2"]
    run_cli("plan", *args, "--out", str(tmp_path / "p.csv"), "--quiet")
    run_cli("export", *args, "--traj", str(tmp_path / "p.csv"), "--out", str(tmp_path / "t.json"),
            "--quiet")
    scene = fibertwin.load_scene(model="sdssv", hex=19, random_targets=2)
    plan = fibertwin.plan(scene)
    lists, info = fibertwin.point_lists(scene, plan.trajectory)
    assert info["rules"] == "sdssv-trajectory" and info["max_error_deg"] == pytest.approx(0.1)
    assert sorted(lists) == list(range(1, 20))
    cli = {p["id"]: p for p in json.loads(read(tmp_path / "t.json"))["positioners"]}
    for pid, joints in lists.items():
        for joint in ("alpha", "beta"):
            points = joints[joint]
            assert points[0][1] == 0.0
            assert [round(t, 6) for _, t in points] == [t for _, t in cli[pid][joint]]
            assert [round(a, 6) for a, _ in points] == pytest.approx([a for a, _ in cli[pid][joint]],
                                                                     abs=1e-6)
    assert info["points"] == sum(len(j["alpha"]) + len(j["beta"]) for j in lists.values())
    with pytest.raises(fibertwin.InputError):
        fibertwin.point_lists(field(), fibertwin.plan(field()).trajectory)  # MOONS: segments


def test_desi_move_tables_are_the_command_lines_in_desis_hardware_form(tmp_path, run_cli):
    args = ["--model", "desi", "--hex", "19", "--random-targets", "2"]
    run_cli("plan", *args, "--out", str(tmp_path / "p.csv"), "--quiet")
    run_cli("export", *args, "--traj", str(tmp_path / "p.csv"), "--out", str(tmp_path / "t.json"),
            "--quiet")
    scene = fibertwin.load_scene(model="desi", hex=19, random_targets=2)
    tables, info = fibertwin.move_tables(scene, fibertwin.plan(scene).trajectory)
    assert info["rules"] == "desi-move-table" and info["max_rows"] <= 50
    assert sorted(tables) == list(range(1, 20))
    cli = {p["id"]: p for p in json.loads(read(tmp_path / "t.json"))["positioners"]}
    for pid, table in tables.items():
        for key in ("motor_steps_T", "speed_mode_T", "motor_steps_P", "speed_mode_P", "postpause"):
            assert table[key] == cli[pid][key]
        assert table["nrows"] == cli[pid]["nrows"]
        assert table["move_time"] == pytest.approx(cli[pid]["move_time"], abs=1e-6)
    assert info["rows"] == sum(t["nrows"] for t in tables.values())
    with pytest.raises(fibertwin.InputError):
        fibertwin.move_tables(field(), fibertwin.plan(field()).trajectory)  # MOONS: segments
