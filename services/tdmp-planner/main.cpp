// tdmp-planner: MetaParameters (+ the latest ArmState) in, Tight DMP trajectories out.
// Offline: `tdmp-planner plan --typical FILE --start x,y,z --goal x,y,z --tau S --dt S --out
// traj.csv`.
#include "planner_node.hpp"

#include "datethin/dds/service_main.hpp"
#include "datethin/motion/offline_plan.hpp"

#include <iostream>

using namespace datethin;

int main(int argc, char** argv) {
  CLI::App* plan_cmd = nullptr;
  std::string typical, start, goal, out;
  double tau_s = 0.0, dt_s = 0.01;
  bool no_checks = false;

  return dds::service_main(
      argc, argv,
      {.name = "tdmp-planner",
       .description = "MetaParameters and ArmState in, Tight DMP Trajectory out",
       .schema = planner::config_schema(),
       .add_options =
           [&](CLI::App& app) {
             plan_cmd = app.add_subcommand(
                 "plan", "plan one trajectory offline and write it as CSV (t,x,y,z,vx,vy,vz)");
             plan_cmd->add_option("--typical", typical, "typical trajectory CSV (t,x,y,z)")
                 ->required();
             plan_cmd->add_option("--start", start, "start x,y,z in metres, base frame")
                 ->required();
             plan_cmd->add_option("--goal", goal, "goal x,y,z in metres, base frame")->required();
             plan_cmd->add_option("--tau", tau_s, "duration tau in seconds")->required();
             plan_cmd->add_option("--dt", dt_s, "waypoint spacing in seconds (default 0.01)");
             plan_cmd->add_option("--out", out, "output CSV")->required();
             plan_cmd->add_flag("--no-workspace-check", no_checks,
                                "skip the workspace check of the config");
           },
       .offline = [&](const runtime::RuntimeOptions&,
                      const runtime::Config& config) -> std::optional<int> {
         if (plan_cmd == nullptr || !*plan_cmd) return std::nullopt;
         motion::OfflinePlanRequest request;
         try {
           request.start_m = motion::parse_vector3(start);
           request.goal_m = motion::parse_vector3(goal);
         } catch (const std::invalid_argument& e) {
           std::cerr << "tdmp-planner plan: " << e.what() << "\n";
           return runtime::kExitUsage;
         }
         if (!(tau_s > 0.0) || !(dt_s > 0.0) || dt_s > tau_s) {
           std::cerr << "tdmp-planner plan: need --tau > 0 and 0 < --dt <= --tau (got tau " << tau_s
                     << ", dt " << dt_s << ")\n";
           return runtime::kExitUsage;
         }
         request.typical_path = typical;
         request.tau_s = tau_s;
         request.dt_s = dt_s;
         request.out_path = out;
         if (!no_checks) request.workspace = planner::settings_from(config).workspace;
         const runtime::Result<motion::Plan> result = motion::plan_offline(request);
         if (!result) {
           std::cerr << "tdmp-planner plan: " << result.refusal().reason() << "\n";
           return runtime::kExitUsage;
         }
         std::cerr << "tdmp-planner plan: " << result->trajectory.waypoints.size()
                   << " waypoints written to " << out << "\n";
         return runtime::kExitOk;
       },
       .partitioned = true,
       .run =
           [](dds::ServiceNode& node, const runtime::Config& config) {
             planner::PlannerNode planner(node, config);
             return node.run();
           }});
}
