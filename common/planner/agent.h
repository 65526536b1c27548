// A lattice-planner policy: theta = [gamma, w_mc, w_al, w_hys, w_do, w_co, w_v1, w_v2] in the
// paper's order (global speed scale; weights of max curvature, arc length, hysteresis, distance to
// the race line, collision with the opponent, speed reward, speed x curvature penalty).
#pragma once

#include <array>
#include <filesystem>
#include <string>

namespace gtos {

struct AgentParams {
  static constexpr int kDim = 8;
  static constexpr std::array<const char*, kDim> kNames = {"gamma", "w_mc", "w_al", "w_hys",
                                                           "w_do",  "w_co", "w_v1", "w_v2"};
  static constexpr double kGammaMin = 0.6, kGammaMax = 1.0, kWeightMin = 1.0, kWeightMax = 10.0;

  std::array<double, kDim> theta = {0.9, 5, 5, 5, 5, 5, 5, 5};

  double gamma() const { return theta[0]; }
  double w_mc() const { return theta[1]; }
  double w_al() const { return theta[2]; }
  double w_hys() const { return theta[3]; }
  double w_do() const { return theta[4]; }
  double w_co() const { return theta[5]; }
  double w_v1() const { return theta[6]; }
  double w_v2() const { return theta[7]; }

  static double Lower(int i) { return i == 0 ? kGammaMin : kWeightMin; }
  static double Upper(int i) { return i == 0 ? kGammaMax : kWeightMax; }
  // Throws gtos::Error naming the key when a value is outside its bounds.
  void Validate(const std::string& where = "agent") const;
  std::string ToYaml() const;
};

// Strict YAML: all eight keys, numbers within bounds, no others.
AgentParams LoadAgentParams(const std::filesystem::path& path);

}  // namespace gtos
