// fibertwin._core: the C++ library seen from Python (tools/python/fibertwin/__init__.py documents
// the package). Every call runs the code the command line runs, on the same inputs, so a plan
// from Python is the command line's to the bit; the long calls release the GIL; a trajectory's
// angles come back as NumPy views of the C++ arrays, not copies.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "models/error.h"
#include "models/model.h"
#include "models/units.h"
#include "planner/check.h"
#include "planner/decollide.h"
#include "planner/drive.h"
#include "planner/move_table_export.h"
#include "planner/parallel.h"
#include "planner/param_table.h"
#include "planner/planner.h"
#include "planner/point_export.h"
#include "planner/report.h"
#include "render/movie.h"
#include "render/renderer.h"
#include "render/report.h"
#include "scenes/atomic_file.h"
#include "scenes/trajectory.h"
#include "scenes/validate.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/regress_runner.h"
#include "tools/fibertwin/scene_options.h"
#include "twin/report.h"
#include "twin/twin.h"

namespace py = pybind11;

namespace fibertwin::python {

namespace {

py::object parse_json(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

// A plan and what it was planned from: the problem points into the scene, the arrays of the
// trajectory into the result, so all three live as long as any Python object that needs them.
struct PlanRun {
  std::shared_ptr<const Scene> scene;
  Problem problem;
  PlanResult result;
  std::optional<DriveResult> drive;  // plan(..., drive=True): the driver's move is the result's
};

// As --threads: 1 to 256, or 0 for the cores that are free now.
int checked_threads(int threads) {
  if (threads < 0 || threads > 256)
    throw InputError("threads: " + std::to_string(threads) + " is outside [0, 256]",
                     ExitCode::kUsage);
  return resolve_threads(threads);
}

PlannerParams planner_params(const py::dict& values, int threads) {
  PlannerParams params;
  for (const auto& [key, value] : values) {
    const std::string name = py::str(key);
    if (!py::isinstance<py::int_>(value) && !py::isinstance<py::float_>(value))
      throw InputError("params['" + name + "']: expected a number", ExitCode::kUsage);
    if (auto error = set_planner_param(params, name, value.cast<double>()))
      throw InputError("params['" + name + "']: " + *error, ExitCode::kUsage);
  }
  params.threads = checked_threads(threads);
  return params;
}

std::shared_ptr<Scene> load(const std::string& model, const std::string& layout,
                            const std::string& targets, int hex, std::optional<int64_t> seed,
                            double fill, bool open_parities, bool skip_invalid,
                            const std::string& black_dots, bool guard_bodies) {
  cli::SceneOptions o;
  o.model = model;
  o.guard_bodies = guard_bodies;
  o.layout = layout;
  o.targets = targets;
  o.hex = hex;
  o.random_targets = seed.value_or(-1);
  o.fill = fill;
  o.open_parities = open_parities;
  o.skip_invalid = skip_invalid;
  o.black_dots = black_dots;
  auto scene = std::make_shared<Scene>(cli::load_scene(o));
  // As `fibertwin plan --skip-invalid`: what a plan cannot start from is left out here too.
  if (skip_invalid) make_plannable(*scene, true);
  return scene;
}

std::shared_ptr<PlanRun> plan_scene(const Scene& scene, const py::dict& params, int threads,
                                    bool drive) {
  auto run = std::make_shared<PlanRun>();
  auto copy = std::make_shared<Scene>(scene);
  make_plannable(*copy, false);  // refuses what `fibertwin plan` refuses
  if (drive) segment_rules(copy->model, "plan(drive=True)");  // before planning for nothing
  run->scene = copy;
  run->problem = make_problem(*copy, planner_params(params, threads));
  py::gil_scoped_release unlocked;
  run->result = plan(run->problem);
  if (drive) run->drive = drive_in_place(*copy, run->result, run->problem.params);
  return run;
}

// A read-only view of `values` (row-major, `rows` x `cols`, or 1-D when cols is 0) that keeps
// `owner` alive. Read-only: a plan's angles are what check proved safe, and `write` writes them.
py::array view(const std::vector<double>& values, size_t rows, size_t cols, py::handle owner) {
  py::array a = cols == 0
                    ? py::array_t<double>({rows}, {sizeof(double)}, values.data(), owner)
                    : py::array_t<double>({rows, cols}, {cols * sizeof(double), sizeof(double)},
                                          values.data(), owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

// A new array holding a copy of `values`: `cols` columns, or 1-D when cols is 0.
py::array rows_of(const std::vector<double>& values, size_t cols) {
  if (cols == 0) return py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
  return py::array_t<double>({values.size() / cols, cols}, values.data());
}

void bind_scene(py::module_& m) {
  py::class_<Scene, std::shared_ptr<Scene>>(m, "Scene",
                                            "A focal plane with its model and targets, ready to "
                                            "plan, check, validate and render.")
      .def_property_readonly("name", [](const Scene& s) { return s.name; })
      .def_property_readonly("model", [](const Scene& s) { return s.model.name; })
      .def_property_readonly("positioners", [](const Scene& s) { return s.arms.size(); })
      .def_property_readonly("ids",
                             [](const Scene& s) {
                               std::vector<int> ids;
                               for (const LayoutEntry& e : s.layout.positioners)
                                 ids.push_back(e.id);
                               return py::array_t<int>(static_cast<py::ssize_t>(ids.size()),
                                                       ids.data());
                             })
      .def_property_readonly(
          "bases_mm",
          [](const Scene& s) {
            std::vector<double> xy;
            for (const Arm& a : s.arms) xy.insert(xy.end(), {a.base.x(), a.base.y()});
            return rows_of(xy, 2);
          },
          "float64 [positioners, 2]: x, y of each base (mm, focal-plane frame)")
      .def_property_readonly(
          "start",
          [](const Scene& s) {
            std::vector<double> q;
            for (const JointPose& p : s.start) q.insert(q.end(), {p.alpha, p.beta});
            return rows_of(q, 2);
          },
          "float64 [positioners, 2]: alpha, beta of each start pose (rad)")
      .def_property_readonly(
          "targets_mm",
          [](const Scene& s) {
            std::vector<double> xy;
            for (int t : s.target_of) {
              const Vec2 p =
                  t >= 0 ? s.targets.targets[t].position : Vec2(std::nan(""), std::nan(""));
              xy.insert(xy.end(), {p.x(), p.y()});
            }
            return rows_of(xy, 2);
          },
          "float64 [positioners, 2]: x, y of each unit's target (mm), NaN for none")
      .def_property_readonly("targets",
                             [](const Scene& s) {
                               int n = 0;
                               for (int t : s.target_of) n += t >= 0;
                               return n;
                             })
      .def_property_readonly(
          "skipped",
          [](const Scene& s) {
            py::list out;
            for (const Skipped& k : s.skipped)
              out.append(py::dict(py::arg("id") = k.id, py::arg("what") = k.what,
                                  py::arg("reason") = k.reason, py::arg("where") = k.where));
            return out;
          },
          "what --skip-invalid left out, as in the plan report")
      .def("__repr__", [](const Scene& s) {
        return "<fibertwin.Scene '" + s.name + "': " + std::to_string(s.arms.size()) +
               " positioners, model " + s.model.name + ">";
      });
}

void bind_trajectory(py::module_& m) {
  py::class_<Trajectory, std::shared_ptr<Trajectory>>(
      m, "Trajectory", "Joint angles (rad) of every positioner at every sample time (s).")
      .def_property_readonly("samples", &Trajectory::samples)
      .def_property_readonly("positioners", [](const Trajectory& t) { return t.positioners; })
      .def_property_readonly(
          "times",
          [](py::object self) {
            const auto& t = self.cast<const Trajectory&>();
            return view(t.times, t.samples(), 0, self);
          },
          "float64 [samples], a read-only view")
      .def_property_readonly(
          "alpha",
          [](py::object self) {
            const auto& t = self.cast<const Trajectory&>();
            return view(t.alpha, t.samples(), t.positioners, self);
          },
          "float64 [samples, positioners] (rad), a read-only view")
      .def_property_readonly(
          "beta",
          [](py::object self) {
            const auto& t = self.cast<const Trajectory&>();
            return view(t.beta, t.samples(), t.positioners, self);
          },
          "float64 [samples, positioners] (rad), a read-only view")
      .def(
          "write",
          [](const Trajectory& t, const std::string& path, const Scene& scene) {
            write_trajectory(path, t, scene.layout);
          },
          py::arg("path"), py::arg("scene"), "writes the trajectory CSV, as plan --out does")
      .def(
          "played_backwards",
          [](const Trajectory& t) { return std::make_shared<Trajectory>(played_backwards(t)); },
          "the way back: the same move played backwards, as plan --to-datum writes it");
  m.def(
      "read_trajectory",
      [](const std::string& path, const Scene& scene) {
        return std::make_shared<Trajectory>(read_trajectory(path, scene.layout));
      },
      py::arg("path"), py::arg("scene"), "reads a trajectory CSV for the units of `scene`");
}

void bind_plan(py::module_& m) {
  py::class_<PlanRun, std::shared_ptr<PlanRun>>(m, "Plan", "A planned move and its report.")
      .def_property_readonly("trajectory",
                             [](const std::shared_ptr<PlanRun>& run) {
                               // Aliasing: the trajectory keeps the whole plan alive.
                               return std::shared_ptr<Trajectory>(run, &run->result.trajectory);
                             })
      .def_property_readonly(
          "report",
          [](const PlanRun& run) {
            return parse_json(
                plan_report_json(run.problem, run.result, run.drive ? &*run.drive : nullptr));
          },
          "the plan report, as plan --report writes it (docs/formats.md)")
      .def_property_readonly("makespan_s", [](const PlanRun& r) { return r.result.makespan_s; })
      .def_property_readonly("lower_bound_s",
                             [](const PlanRun& r) { return r.problem.lower_bound_s; })
      .def_property_readonly("steps", [](const PlanRun& r) { return r.result.steps; })
      .def_property_readonly("stop_reason", [](const PlanRun& r) { return r.result.stop_reason; })
      .def_property_readonly("plan_seconds", [](const PlanRun& r) { return r.result.plan_seconds; })
      .def_property_readonly("outcomes",
                             [](const PlanRun& r) {
                               std::vector<std::string> out;
                               for (Outcome o : r.result.outcome) out.push_back(outcome_name(o));
                               return out;
                             })
      .def_property_readonly(
          "final_error_mm", [](const PlanRun& r) { return rows_of(r.result.final_error_mm, 0); },
          "float64 [positioners]: fiber to target at the end (mm), 0 without a target")
      .def_property_readonly("converged",
                             [](const PlanRun& r) {
                               int n = 0;
                               for (Outcome o : r.result.outcome) n += o == Outcome::kConverged;
                               return n;
                             })
      .def(
          "write",
          [](const PlanRun& r, const std::string& path) {
            write_trajectory(path, r.result.trajectory, r.scene->layout);
          },
          py::arg("path"), "writes the trajectory CSV, as plan --out does")
      .def(
          "write_report",
          [](const PlanRun& r, const std::string& path) {
            write_file_atomically(path, [&](std::ostream& out) {
              out << plan_report_json(r.problem, r.result, r.drive ? &*r.drive : nullptr);
            });
          },
          py::arg("path"), "writes the plan report JSON, as plan --report does");
  m.def("plan", &plan_scene, py::arg("scene"), py::arg("params") = py::dict(),
        py::arg("threads") = 1, py::arg("drive") = false,
        "Plans the move of `scene`. `params` sets planner parameters by their report names "
        "(docs/commands.md), `reverse` 1/0 for --strategy; threads 0 = the free cores; drive: "
        "the move as the model's driver runs it, as --drive (the report's 'drive' says how it "
        "follows the plan). The same plan as `fibertwin plan`, for any thread count. Releases "
        "the GIL while it plans.");
}

void bind_checks(py::module_& m) {
  m.def(
      "check",
      [](const Scene& scene, const Trajectory& t, int threads, bool any_timing, bool to_datum,
         bool separating) {
        const int workers = checked_threads(threads);
        CheckResult r;
        {
          py::gil_scoped_release unlocked;
          r = check_trajectory(scene, t, workers, any_timing,
                               to_datum ? CheckGoal::kDatum : CheckGoal::kTargets, separating);
        }
        return parse_json(check_report_json(scene, r));
      },
      py::arg("scene"), py::arg("trajectory"), py::arg("threads") = 1,
      py::arg("any_timing") = false, py::arg("to_datum") = false, py::arg("separating") = false,
      "fibertwin check: its report as a dict (to_datum: a way back, as --to-datum; separating: "
      "a decollision, as --separating)");
  m.def(
      "decollide",
      [](const Scene& scene, double guard_clearance_mm, double dt_s) {
        PlannerParams params;
        for (const auto& [name, value] :
             {std::pair{"guard_clearance_mm", guard_clearance_mm}, std::pair{"dt_s", dt_s}})
          if (const auto error = set_planner_param(params, name, value))
            throw InputError(*error, ExitCode::kUsage);
        DecollideResult r;
        {
          py::gil_scoped_release unlocked;
          r = decollide(scene, params);
        }
        return py::make_tuple(std::make_shared<Trajectory>(std::move(r.trajectory)),
                              parse_json(decollide_report_json(scene, r)));
      },
      py::arg("scene"), py::arg("guard_clearance_mm") = PlannerParams{}.guard_clearance_mm,
      py::arg("dt_s") = PlannerParams{}.dt_s,
      "fibertwin decollide: (the separating move, its report as a dict)");
  m.def(
      "point_lists",
      [](const Scene& scene, const Trajectory& t, int threads) {
        if (!scene.model.drive || scene.model.drive->kind != DriveRules::Kind::kPoints)
          throw InputError("point_lists: the model '" + scene.model.name +
                               "' has no point-list rule set (sdssv has one: docs/formats.md)",
                           ExitCode::kUsage);
        const int workers = checked_threads(threads);
        PointExport e;
        {
          py::gil_scoped_release unlocked;
          e = export_point_paths(scene, t, workers, "point_lists: the trajectory");
        }
        // jaeger's form: {positioner id: {"alpha": [[deg, s], ...], "beta": [...]}}.
        py::dict lists;
        for (const PointPaths::Unit& u : e.paths.units) {
          py::dict joints;
          const char* names[2] = {"alpha", "beta"};
          for (int joint = 0; joint < 2; ++joint) {
            py::list points;
            for (const PointPaths::Point& x : u.joint[joint])
              points.append(py::make_tuple(x.angle / kRadPerDeg, x.t_s));
            joints[names[joint]] = points;
          }
          lists[py::int_(u.id)] = joints;
        }
        py::dict info;
        info["rules"] = e.paths.rules;
        info["max_error_deg"] = e.paths.max_error / kRadPerDeg;
        info["points"] = e.points;
        info["tightened"] = e.tightened;
        info["min_clearance_mm"] = e.min_clearance_mm;
        return py::make_tuple(lists, info);
      },
      py::arg("scene"), py::arg("trajectory"), py::arg("threads") = 1,
      "fibertwin export for a point-list rule set (sdssv): (per positioner id its 'alpha' and "
      "'beta' lists of (degrees, seconds), as jaeger takes them; what was kept: points, units "
      "brought closer, the lists' least clearance). The lists' move is checked collision free.");
  m.def(
      "move_tables",
      [](const Scene& scene, const Trajectory& t, int threads) {
        if (!scene.model.drive || scene.model.drive->kind != DriveRules::Kind::kMoveTable)
          throw InputError("move_tables: the model '" + scene.model.name +
                               "' has no move-table rule set (desi has one: docs/formats.md)",
                           ExitCode::kUsage);
        const DriveRules& rules = *scene.model.drive;
        const int workers = checked_threads(threads);
        MoveTableExport e;
        {
          py::gil_scoped_release unlocked;
          e = export_move_table(scene, t, workers, "move_tables: the trajectory");
        }
        // DESI's hardware tables (posmovetable's for_hardware): per positioner id lists of the
        // rows' fields.
        py::dict tables;
        for (const MoveTable::Unit& u : e.table.units) {
          py::dict table;
          const char* steps[2] = {"motor_steps_T", "motor_steps_P"};
          const char* modes[2] = {"speed_mode_T", "speed_mode_P"};
          for (int joint = 0; joint < 2; ++joint) {
            py::list n, mode;
            for (const MoveTable::Row& r : u.rows) {
              n.append(r.axis[joint].steps);
              mode.append(r.axis[joint].cruise ? "cruise" : "creep");
            }
            table[steps[joint]] = n;
            table[modes[joint]] = mode;
          }
          py::list times, pauses;
          for (const MoveTable::Row& r : u.rows) {
            times.append(row_move_time(rules, r));
            pauses.append(r.pause_ms);
          }
          table["move_time"] = times;
          table["postpause"] = pauses;
          table["nrows"] = u.rows.size();
          table["start_deg"] =
              py::make_tuple(u.start.alpha / kRadPerDeg, u.start.beta / kRadPerDeg);
          tables[py::int_(u.id)] = table;
        }
        py::dict info;
        info["rules"] = rules.name;
        info["rows"] = e.rows;
        info["max_rows"] = e.max_rows;
        info["refined"] = e.refined;
        info["backlash_skipped"] = e.backlash_skipped;
        info["makespan_s"] = e.makespan_s;
        info["min_clearance_mm"] = e.min_clearance_mm;
        return py::make_tuple(tables, info);
      },
      py::arg("scene"), py::arg("trajectory"), py::arg("threads") = 1,
      "fibertwin export for a move-table rule set (desi): (per positioner id DESI's hardware "
      "table: motor_steps_T/P, speed_mode_T/P, move_time, postpause, nrows, start_deg; what it "
      "took: rows, max_rows, refined, backlash_skipped, makespan_s, min_clearance_mm). The "
      "tables, replayed as the firmware runs them, are checked collision free.");
  m.def(
      "validate",
      [](const Scene& scene, const Trajectory& t, double substep_s, double near_margin_mm) {
        TwinOptions o;
        o.substep_s = substep_s;
        o.near_margin_mm = near_margin_mm;
        ReplayResult r;
        {
          py::gil_scoped_release unlocked;
          r = replay(scene, t, o);
        }
        return parse_json(replay_report_json(scene, r, o));
      },
      py::arg("scene"), py::arg("trajectory"), py::arg("substep_s") = 0.01,
      py::arg("near_margin_mm") = 0.1, "fibertwin validate (the Bullet twin): its report");
  m.def(
      "render",
      [](const Scene& scene, const Trajectory& t, const std::string& still, const std::string& mp4,
         const std::string& png_dir, std::pair<int, int> size, const std::string& view_kind,
         double fps, int supersample) {
        if (still.empty() && mp4.empty() && png_dir.empty())
          throw InputError("render: nothing to write: give still, mp4 or png_dir",
                           ExitCode::kUsage);
        render::MovieOptions o;
        o.view.width = size.first;
        o.view.height = size.second;
        o.view.kind = render::parse_view(view_kind);
        o.view.supersample = supersample;
        o.fps = fps;
        o.still = still;
        o.mp4 = mp4;
        o.png_dir = png_dir;
        render::MovieStats s;
        {
          py::gil_scoped_release unlocked;
          s = render::render_movie(scene, t, o);
        }
        return py::dict(py::arg("frames") = s.frames, py::arg("render_seconds") = s.render_seconds,
                        py::arg("codec") = s.codec);
      },
      py::arg("scene"), py::arg("trajectory"), py::kw_only(), py::arg("still") = "",
      py::arg("mp4") = "", py::arg("png_dir") = "", py::arg("size") = std::pair{1280, 720},
      py::arg("view") = "top", py::arg("fps") = 0.0, py::arg("supersample") = 2,
      "fibertwin render, offscreen: a still PNG, an MP4 and/or PNG frames");
  m.def(
      "html_report",
      [](const Scene& scene, const Trajectory& t, const std::string& plan_report,
         const std::string& out, const std::string& twin_report, const std::string& video,
         std::pair<int, int> video_size, double video_fps) {
        render::ReportOptions o;
        o.plan_report = plan_report;
        o.twin_report = twin_report;
        o.video = video;
        o.video_width = video_size.first;
        o.video_height = video_size.second;
        o.video_fps = video_fps;
        py::gil_scoped_release unlocked;
        const std::string html = render::html_report(scene, t, o);
        write_file_atomically(out, [&](std::ostream& stream) { stream << html; });
      },
      py::arg("scene"), py::arg("trajectory"), py::kw_only(), py::arg("plan_report"),
      py::arg("out"), py::arg("twin_report") = "", py::arg("video") = "",
      py::arg("video_size") = std::pair{960, 540}, py::arg("video_fps") = 0.0,
      "fibertwin report: the self-contained HTML report (convergence plot, clearances, "
      "deadlocks, the video) of a plan report JSON (Plan.write_report)");
  m.def(
      "regress",
      [](const std::string& manifest, int threads, bool twin) {
        const RecordedField field = read_recorded_field(manifest);
        cli::ReplayOptions o;
        o.shared_data = FIBERTWIN_SHARED_DATA;
        o.threads = checked_threads(threads);
        o.twin = twin;
        RecordedOutcome r;
        {
          py::gil_scoped_release unlocked;
          r = cli::replay_recorded_field(field, o);
        }
        py::dict out(
            py::arg("positioners") = r.positioners, py::arg("targets") = r.targets,
            py::arg("converged") = r.converged, py::arg("unconverged_ids") = r.unconverged_ids,
            py::arg("makespan_s") = r.makespan_s, py::arg("min_clearance_mm") = r.min_clearance_mm,
            py::arg("steps") = r.steps, py::arg("check") = r.check, py::arg("twin") = r.twin,
            py::arg("digest") = r.digest);
        out["stored_digest"] =
            field.outcome ? py::object(py::str(field.outcome->digest)) : py::object(py::none());
        return out;
      },
      py::arg("manifest"), py::arg("threads") = 1, py::arg("twin") = true,
      "replays one recorded field (scenes/fields/*.json) through planner, checker and twin");
}

}  // namespace

}  // namespace fibertwin::python

PYBIND11_MODULE(_core, m) {
  using namespace fibertwin;
  using namespace fibertwin::python;
  m.doc() = "fibertwin's C++ core; use the fibertwin package.";
  // InputError carries the command line's message and its exit code.
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object error = py::handle(input_error.ptr())(e.what());
      error.attr("exit_code") = static_cast<int>(e.code());
      PyErr_SetObject(input_error.ptr(), error.ptr());
    }
  });
  m.def("model_names", &builtin_model_names, "the built-in instrument models");
  m.def("load_scene", &load, py::kw_only(), py::arg("model") = "moons", py::arg("layout") = "",
        py::arg("targets") = "", py::arg("hex") = 0, py::arg("random_targets") = py::none(),
        py::arg("fill") = 1.0, py::arg("open_parities") = false, py::arg("skip_invalid") = false,
        py::arg("black_dots") = "", py::arg("guard_bodies") = false,
        "A scene as the command line's --model, --layout, --targets, --hex, --random-targets, "
        "--fill, --open-parities, --skip-invalid, --black-dots and --guard-bodies build it; with "
        "no layout and no hex the built-in default scene.");
  bind_scene(m);
  bind_trajectory(m);
  bind_plan(m);
  bind_checks(m);
  m.def(
      "main",
      [](const std::vector<std::string>& argv) {
        std::vector<const char*> args;
        for (const std::string& a : argv) args.push_back(a.c_str());
        py::gil_scoped_release unlocked;
        return cli::run_cli(static_cast<int>(args.size()), args.data());
      },
      py::arg("argv"), "the fibertwin command line: argv[0] is the program name");
}
