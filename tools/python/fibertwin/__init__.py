"""fibertwin from Python: plan, check, validate and render moves of fiber positioners.

The calls run the C++ code of the ``fibertwin`` command on the same inputs, so a plan made here is
the command line's, bit for bit::

    import fibertwin
    scene = fibertwin.load_scene(model="moons", random_targets=1)   # the default MOONS field
    plan = fibertwin.plan(scene, params={"repulsion_gain": 0.04})
    plan.trajectory.alpha          # float64 [samples, positioners], radians: a view, no copy
    plan.report["converged"]       # the plan report of ``fibertwin plan --report``
    fibertwin.check(scene, plan.trajectory)["ok"]
    # SDSS-V: jaeger's trajectories, {id: {"alpha": [(deg, s), ...], "beta": [...]}}, checked
    lists, info = fibertwin.point_lists(sdssv_scene, sdssv_plan.trajectory)
    # DESI: the hardware move tables, {id: {"motor_steps_T": [...], ..., "postpause": [...]}}
    tables, info = fibertwin.move_tables(desi_scene, desi_plan.trajectory)

Errors in the inputs raise :class:`InputError` (a ``ValueError``) with the command line's message
and its exit code in ``exit_code``. Planning, checking, validating, rendering and ``regress``
release the GIL. ``python -m fibertwin`` is the command line itself.
"""
from fibertwin._core import (
    InputError,
    Plan,
    Scene,
    Trajectory,
    check,
    decollide,
    html_report,
    load_scene,
    main,
    model_names,
    move_tables,
    plan,
    point_lists,
    read_trajectory,
    regress,
    render,
    validate,
)

__all__ = [
    "InputError",
    "Plan",
    "Scene",
    "Trajectory",
    "check",
    "decollide",
    "html_report",
    "load_scene",
    "main",
    "model_names",
    "move_tables",
    "plan",
    "point_lists",
    "read_trajectory",
    "regress",
    "render",
    "validate",
]
