// `gtos raceline`: the minimum-curvature race line of a track folder, with its velocity profile,
// written in the TUM CSV format; compared with the track's shipped line when it has one.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "common/core/error.h"
#include "common/raceline/min_curvature.h"
#include "common/viz/map_canvas.h"
#include "common/core/cli_checks.h"
#include "cli/commands.h"
#include "cli/outputs.h"

namespace gtos::cli {
namespace {

struct RacelineArgs {
  std::string track;
  std::string out;
  bool json = false;
  std::string render;
  std::string vehicle;
  MinCurvatureOptions opt{};
  VelocityProfileOptions profile{8.0, 1.0};
  double metric_step = 0.1;
};

nlohmann::json MetricsJson(const LineMetrics& m, const std::string& prefix) {
  nlohmann::json j;
  j[prefix + "lap_time_s"] = m.lap_time;
  j[prefix + "sum_curvature_sq"] = m.sum_curvature_sq;
  j[prefix + "max_abs_curvature"] = m.max_abs_curvature;
  j[prefix + "min_wall_clearance_m"] = m.min_wall_clearance;
  j[prefix + "length_m"] = m.length;
  j[prefix + "min_speed_mps"] = m.min_speed;
  return j;
}

int RunRaceline(const RacelineArgs& a) {
  std::vector<std::filesystem::path> inputs = TrackInputs(a.track);
  if (!a.vehicle.empty()) inputs.emplace_back(a.vehicle);
  CheckOutputs({{"--out", a.out}, {"--render", a.render}}, inputs);
  const TrackModel track = TrackModel::Load(a.track);
  const VehicleParams params = a.vehicle.empty() ? VehicleParams{} : LoadVehicleParams(a.vehicle);
  const MinCurvatureResult r = OptimizeMinCurvature(track, params, a.opt, a.profile);
  WriteRaceLineCsv(r.line, a.out, "track " + track.name() + ", " + std::to_string(r.iterations.size()) +
                   " IQP iterations, clearance " + std::to_string(r.clearance) + " m");
  const LineMetrics ours = EvaluateLine(r.line.line, track, params, a.profile, a.metric_step);
  LineMetrics ref;
  if (track.has_raceline()) ref = EvaluateLine(track.raceline().line, track, params, a.profile, a.metric_step);

  if (!a.render.empty()) {
    MapCanvas canvas(track);
    canvas.DrawPolyline(track.centerline().line.x(), track.centerline().line.y(), {170, 170, 170}, 1, true);
    canvas.DrawLegendEntry("centerline", {170, 170, 170}, 0);
    if (track.has_raceline()) {
      canvas.DrawPolyline(track.raceline().line.x(), track.raceline().line.y(), {60, 60, 255}, 2, true);
      canvas.DrawLegendEntry("shipped race line (TUM)", {60, 60, 255}, 1);
    }
    canvas.DrawColoredPath(r.line.line.x(), r.line.line.y(), r.line.vx, 0.0, a.profile.v_cap,
                           "GTOS min-curvature line, speed (m/s)", 2);
    char buf[256];
    std::snprintf(buf, sizeof(buf), "%s: lap %.2f s, sum k^2 %.3f /m, clearance %.3f m%s",
                  track.name().c_str(), ours.lap_time, ours.sum_curvature_sq, ours.min_wall_clearance,
                  track.has_raceline() ? "" : " (no shipped line)");
    canvas.DrawText(buf, 0);
    if (track.has_raceline()) {
      std::snprintf(buf, sizeof(buf), "shipped line, same model: lap %.2f s, sum k^2 %.3f /m, clearance %.3f m",
                    ref.lap_time, ref.sum_curvature_sq, ref.min_wall_clearance);
      canvas.DrawText(buf, 1);
    }
    canvas.Save(a.render);
  }

  const MinCurvatureIteration& last = r.iterations.back();
  if (a.json) {
    nlohmann::json j = MetricsJson(ours, "");
    j["track"] = track.name();
    j["out"] = a.out;
    j["iterations"] = static_cast<int>(r.iterations.size());
    j["converged"] = r.converged;
    j["curvature_error"] = last.curvature_error;
    j["solve_time_s"] = r.solve_time_s;
    j["clearance_imposed_m"] = r.clearance;
    j["length_weight"] = r.length_weight;
    j["reference_points"] = r.reference_points;
    j["qp_primal_residual"] = last.primal_residual;
    j["qp_dual_residual"] = last.dual_residual;
    j["solve_cpu_s"] = r.solve_cpu_s;
    j["qp_method"] = last.qp_method == QpMethod::kInteriorPoint ? "interior_point" : "admm";
    j["qp_iterations"] = last.qp_iterations;
    j["metric_step_m"] = a.metric_step;
    j["v_cap_mps"] = a.profile.v_cap;
    j["friction_scale"] = a.profile.friction_scale;
    nlohmann::json iters = nlohmann::json::array();
    for (const auto& it : r.iterations) {
      iters.push_back({{"curvature_error", it.curvature_error}, {"max_abs_alpha", it.max_abs_alpha},
                       {"objective", it.objective}, {"true_objective", it.true_objective}, {"phase", it.phase}, {"qp_iterations", it.qp_iterations},
                       {"accepted", it.accepted}, {"trust_region", it.trust_region}, {"clearance_deficit", it.clearance_deficit},
                       {"primal_residual", it.primal_residual}, {"dual_residual", it.dual_residual},
                       {"polished", it.polished}});
    }
    j["iqp"] = iters;
    j["has_reference"] = track.has_raceline();
    if (track.has_raceline()) j.update(MetricsJson(ref, "reference_"));
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("track %s: %zu IQP iterations (%s, curvature error %.2e rad/m), solve %.3f s\n",
                track.name().c_str(), r.iterations.size(), r.converged ? "converged" : "NOT converged",
                last.curvature_error, r.solve_time_s);
    std::printf("  ours:     lap %.3f s, sum k^2 %.4f 1/m, max |k| %.3f, min clearance %.3f m -> %s\n",
                ours.lap_time, ours.sum_curvature_sq, ours.max_abs_curvature, ours.min_wall_clearance,
                a.out.c_str());
    if (track.has_raceline()) {
      std::printf("  shipped:  lap %.3f s, sum k^2 %.4f 1/m, max |k| %.3f, min clearance %.3f m\n",
                  ref.lap_time, ref.sum_curvature_sq, ref.max_abs_curvature, ref.min_wall_clearance);
    }
  }
  return 0;
}

}  // namespace

std::function<int()> RegisterRaceline(CLI::App* app) {
  auto a = std::make_shared<RacelineArgs>();
  app->add_option("--track", a->track, "Track folder in the F1TENTH format (<Name>_map.yaml, "
                  "<Name>_centerline.csv; a shipped <Name>_raceline.csv is used for comparison)")->required();
  app->add_option("--out", a->out, "Write the race line here (TUM CSV: s_m; x_m; y_m; psi_rad; "
                  "kappa_radpm; vx_mps; ax_mps2)")->required();
  app->add_flag("--json", a->json, "Print one JSON object: lap_time_s, sum_curvature_sq, max_abs_curvature, "
                "iterations, min_wall_clearance_m, solve_time_s, reference_* for the shipped line");
  app->add_option("--render", a->render, "Write a PNG of the map with both race lines");
  app->add_option("--vehicle", a->vehicle, "YAML of vehicle parameters (default: F1TENTH gym parameters)");
  app->add_option("--step", a->opt.step, "Spacing of the optimization points (m)")
      ->check(cli::FiniteRange(0.05, 5.0))->capture_default_str();
  app->add_option("--safety-margin", a->opt.safety_margin, "Clearance to the walls beyond half the car "
                  "width (m), measured on the map")->check(cli::FiniteRange(0.0, 2.0))->capture_default_str();
  app->add_option("--curvature-limit", a->opt.curvature_limit, "Largest |curvature| (rad/m)")
      ->check(cli::FiniteRange(1e-3, 100.0))->capture_default_str();
  app->add_option("--max-iterations", a->opt.iters_exact, "Most IQP re-linearizations (trust-region "
                  "Gauss-Newton steps on the summed squared curvature)")
      ->check(CLI::Range(3, 200))->capture_default_str();
  app->add_option("--length-weight", a->opt.length_weight, "Weight (1/m^2) of the line's length "
                  "next to its summed squared curvature (0: pure minimum curvature; < 0: automatic, "
                  "2 (a/v_cap^2)^2 from the velocity profile's friction limit a)")
      ->check(cli::FiniteRange(-1.0, 10.0))->capture_default_str();
  app->add_flag("--tum-phase", a->opt.tum_phase, "Start with TUM's IQP (frozen tangents, knot-sum "
                "objective) before the exact IQP");
  app->add_option("--output-step", a->opt.output_step, "Spacing of the written line (m)")
      ->check(cli::FiniteRange(0.01, 2.0))->capture_default_str();
  app->add_option("--v-cap", a->profile.v_cap, "Speed cap of the velocity profile (m/s)")
      ->check(cli::FiniteRange(0.1, 100.0))->capture_default_str();
  app->add_option("--friction-scale", a->profile.friction_scale, "Fraction of mu*g usable by the "
                  "velocity profile (friction circle)")->check(cli::FiniteRange(0.05, 1.0))->capture_default_str();
  app->footer("Exit status: 0 on success, 1 on bad input or an infeasible corridor (with a one-line reason).");
  return [a] { return RunRaceline(*a); };
}

}  // namespace gtos::cli
