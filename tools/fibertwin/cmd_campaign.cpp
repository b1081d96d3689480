// `fibertwin campaign`: plans many fields — generated ones over a seed range, and recorded ones —
// checks every plan with the swept checker, and writes one row per field and the totals: the
// convergence figures of docs/performance.md come from here.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "models/bodies.h"
#include "models/error.h"
#include "planner/check.h"
#include "planner/parallel.h"
#include "planner/planner.h"
#include "scenes/atomic_file.h"
#include "scenes/generate.h"
#include "scenes/recorded.h"
#include "tools/fibertwin/campaign_ranks.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/progress.h"
#include "tools/fibertwin/regress_runner.h"
#include "tools/fibertwin/scene_options.h"

namespace fibertwin::cli {

namespace {

CampaignRanks& ranks_storage() {
  static CampaignRanks ranks;
  return ranks;
}

struct CampaignOptions {
  std::string model = "moons";
  bool guard_bodies = false;
  int hex = 1051;
  std::vector<int64_t> seeds{1, 10};  ///< first and last seed; none with --no-generated
  double fill = 1.0;
  double separation = -1;
  std::string parities = "given";  ///< given, open or alternate (odd seeds given)
  std::vector<std::string> recorded;
  int threads = 1;  ///< fields planned at once
  std::vector<std::string> set;
  std::string out;
  bool generated = true;
  bool quiet = false;  ///< no progress line
};

struct Row {
  std::string name;
  int positioners = 0, targets = 0, feasible = 0, converged = 0, deadlocked = 0, infeasible = 0;
  double makespan = 0, bound = 0, clearance = 0, plan_s = 0;
  int collisions = 0, violations = 0;
  std::string error;
};

// A row as JSON and back, exactly (nlohmann-json writes doubles to round-trip): what ranks send.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Row, name, positioners, targets, feasible, converged, deadlocked,
                                   infeasible, makespan, bound, clearance, plan_s, collisions,
                                   violations, error)

// Under MPI each rank planned fields k = rank, rank + size, ...: every rank gets every row.
void gather_rows(const CampaignRanks& ranks, std::vector<Row>& rows) {
  nlohmann::json mine = nlohmann::json::array();
  for (long k = ranks.rank; k < static_cast<long>(rows.size()); k += ranks.size)
    mine.push_back({{"k", k}, {"row", rows[static_cast<size_t>(k)]}});
  for (const std::string& text : ranks.all_gather(mine.dump()))
    for (const nlohmann::json& j : nlohmann::json::parse(text))
      rows.at(j.at("k").get<size_t>()) = j.at("row").get<Row>();
}

Row run_field(const Scene& scene, const PlannerParams& params) {
  Row row;
  row.name = scene.name;
  const Problem problem = make_problem(scene, params);
  const PlanResult r = plan(problem);
  const CheckResult c = check_trajectory(scene, r.trajectory);
  row.positioners = static_cast<int>(scene.arms.size());
  for (size_t i = 0; i < scene.arms.size(); ++i) {
    if (scene.target_of[i] < 0) continue;
    ++row.targets;
    const bool feasible = problem.kind[i] == GoalKind::kTarget;
    row.feasible += feasible;
    row.converged += feasible && r.outcome[i] == Outcome::kConverged;
    row.deadlocked += r.outcome[i] == Outcome::kDeadlocked;
    row.infeasible += r.outcome[i] == Outcome::kInfeasible;
  }
  row.makespan = r.makespan_s;
  row.bound = problem.lower_bound_s;
  row.clearance = 1e300;
  for (double v : c.min_clearance_mm) row.clearance = std::min(row.clearance, v);
  if (c.min_clearance_mm.empty()) row.clearance = 0;
  row.plan_s = r.plan_seconds;
  row.collisions = static_cast<int>(c.collisions.size());
  row.violations = static_cast<int>(c.violations.size());
  return row;
}

int run_campaign(const CampaignOptions& o) {
  PlannerParams params;
  for (const auto& [name, value] : parse_set_options(o.set))
    set_planner_param(params, name, value, "--set");
  // Each field on one thread, several fields at once: the same rows for any --threads.
  std::vector<std::function<Scene()>> fields;
  if (o.generated && o.seeds.size() == 2)
    for (int64_t seed = o.seeds[0]; seed <= o.seeds[1]; ++seed)
      fields.push_back([&o, seed] {
        const Model model =
            o.guard_bodies ? with_body_layers(load_model(o.model)) : load_model(o.model);
        Layout layout = hex_layout(o.hex, model.pitch_mm);
        FieldOptions f;
        f.seed = static_cast<uint64_t>(seed);
        f.fill_fraction = o.fill;
        f.min_separation_mm = o.separation;
        f.open_parities = o.parities == "open" || (o.parities == "alternate" && seed % 2 == 0);
        TargetSet targets = random_field(model, layout, f);
        return make_scene(model, std::move(layout), std::move(targets),
                          "seed " + std::to_string(seed) + (f.open_parities ? " open" : ""));
      });
  for (const std::string& path : o.recorded)
    fields.push_back(
        [path] { return load_recorded_scene(read_recorded_field(path), FIBERTWIN_SHARED_DATA); });
  std::vector<Row> rows(fields.size());
  const long count = static_cast<long>(fields.size());
  const CampaignRanks& ranks = campaign_ranks();
  // This rank's fields: every field in one process, field k on rank k mod size under MPI.
  std::vector<long> mine;
  for (long k = ranks.rank; k < count; k += ranks.size) mine.push_back(k);
  {
    ProgressLine progress("fields", static_cast<double>(mine.size()), !o.quiet);
    parallel_for(o.threads, static_cast<long>(mine.size()), 1, [&](long m) {
      const long k = mine[static_cast<size_t>(m)];
      try {
        rows[k] = run_field(fields[k](), params);
        progress.advance(rows[k].name + ": " + std::to_string(rows[k].converged) + "/" +
                         std::to_string(rows[k].targets));
      } catch (const std::exception& e) {
        progress.advance();
        rows[k].name = k < static_cast<long>(fields.size() - o.recorded.size())
                           ? "field " + std::to_string(k)
                           : o.recorded[k - (fields.size() - o.recorded.size())];
        rows[k].error = e.what();
      }
    });
  }
  if (ranks.size > 1) gather_rows(ranks, rows);
  std::ostringstream csv;
  csv << "field,positioners,targets,feasible,converged,deadlocked,infeasible,complete,"
         "makespan_s,lower_bound_s,ratio,min_clearance_mm,collisions,violations,plan_s,error\n";
  long feasible = 0, converged = 0, complete = 0, collisions = 0, failed = 0;
  double worst_ratio = 0, sum_ratio = 0, plan_s = 0;
  for (const Row& r : rows) {
    const double ratio = r.bound > 0 ? r.makespan / r.bound : 0;
    char line[512];
    std::snprintf(line, sizeof line, "%s,%d,%d,%d,%d,%d,%d,%d,%.2f,%.2f,%.3f,%.4f,%d,%d,%.3f,%s\n",
                  r.name.c_str(), r.positioners, r.targets, r.feasible, r.converged, r.deadlocked,
                  r.infeasible, r.error.empty() && r.converged == r.feasible, r.makespan, r.bound,
                  ratio, r.clearance, r.collisions, r.violations, r.plan_s,
                  r.error.empty() ? "" : ("\"" + r.error + "\"").c_str());
    csv << line;
    if (!r.error.empty()) {
      ++failed;
      continue;
    }
    feasible += r.feasible;
    converged += r.converged;
    complete += r.converged == r.feasible;
    collisions += r.collisions + r.violations;
    worst_ratio = std::max(worst_ratio, ratio);
    sum_ratio += ratio;
    plan_s += r.plan_s;
  }
  const long ok = count - failed;
  const double per = ok ? 1.0 / static_cast<double>(ok) : 0.0;
  const int code = failed ? 3 : collisions > 0 ? 1 : 0;
  if (ranks.rank != 0) return code;  // every rank has the table; rank 0 writes it
  if (!o.out.empty())
    write_file_atomically(o.out, [&](std::ostream& out) { out << csv.str(); });
  else
    std::fputs(csv.str().c_str(), stdout);
  if (ranks.size > 1) std::printf("campaign: fields spread over %d MPI ranks\n", ranks.size);
  std::printf(
      "campaign: %ld fields, %ld feasible targets, %ld converged (%.3f%%), %ld complete fields "
      "(%.1f%%), makespan/bound mean %.3f max %.3f, %ld collisions or violations, plan %.2f s "
      "mean%s\n",
      ok, feasible, converged,
      feasible ? 100.0 * static_cast<double>(converged) / static_cast<double>(feasible) : 0.0,
      complete, 100.0 * static_cast<double>(complete) * per, sum_ratio * per, worst_ratio,
      collisions, plan_s * per,
      failed ? (", " + std::to_string(failed) + " fields failed").c_str() : "");
  return code;
}

}  // namespace

void set_campaign_ranks(CampaignRanks ranks) {
  ranks_storage() = std::move(ranks);
}

const CampaignRanks& campaign_ranks() {
  return ranks_storage();
}

void add_campaign_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* cmd = app.add_subcommand(
      "campaign", "plan many fields (a seed range, recorded fields), check each, print the totals");
  cmd->add_option("--model", o->model, "model of the generated fields")->capture_default_str();
  cmd->add_flag("--guard-bodies", o->guard_bodies,
                std::string(kGuardBodiesHelp) +
                    "; for the generated fields (recorded ones keep their own model)");
  cmd->add_option("--hex", o->hex, "positioners of the generated fields")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seeds", o->seeds, "first and last seed of the generated fields")
      ->expected(2)
      ->capture_default_str();
  cmd->add_flag("!--no-generated", o->generated, "only the recorded fields");
  cmd->add_flag("--quiet", o->quiet, "no progress line on the terminal (the table is printed)");
  cmd->add_option("--fill", o->fill, "share of positioners with a target")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--separation", o->separation, "minimum target separation (mm; < 0: the model's)")
      ->capture_default_str();
  cmd->add_option("--parities", o->parities,
                  "given (the generator writes a clearing parity), open, or alternate (odd seeds "
                  "given, even open)")
      ->check(CLI::IsMember({"given", "open", "alternate"}))
      ->capture_default_str();
  cmd->add_option("--recorded", o->recorded, "recorded field manifests (scenes/fields/*.json)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->set, "planner parameter NAME=VALUE (as in the report)");
  add_threads_option(*cmd, o->threads, "fields planned at once");
  cmd->add_option("--out", o->out, "CSV to write (default: standard output)");
  cmd->callback(guarded(exit_code, [o] { return run_campaign(*o); }));
}

}  // namespace fibertwin::cli
