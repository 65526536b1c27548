#include "common/objective/online_racer.h"

#include <cstdio>

#include <cmath>
#include <string>

#include "common/core/error.h"

namespace gtos::objective {

double OnlineRaceResult::GapAfter(int decisions) const {
  if (decisions >= 0 && decisions < static_cast<int>(segment_gap.size())) return segment_gap[static_cast<std::size_t>(decisions)];
  return gap_m;
}

bool OnlineRaceResult::CollisionBy(int decisions) const { return collision && segments_played <= decisions + 1; }

int InferredAction(const game::ObjectivePoint& before, const game::ObjectivePoint& after,
                   const game::ObjectiveGameConfig& game) {
  int best = -1;
  double best_move = 0.0;
  for (int d = 0; d < game.num_objectives; ++d) {
    const double move = after.v[static_cast<std::size_t>(d)] - before.v[static_cast<std::size_t>(d)];
    if (std::abs(move) > best_move) {
      best_move = std::abs(move);
      best = 2 * d + (move > 0 ? 0 : 1);  // action 2d: +ε on axis d, 2d + 1: −ε (ApplyAction)
    }
  }
  return best;
}

namespace {

void CheckPolicy(const GtPolicy& p, const game::FeatureLayout& layout, const char* who) {
  if (p.space == nullptr) throw Error(std::string("online race: the ") + who + " needs an Objective Space");
  if (p.predictor) {
    const int inputs = p.predictor->model().spec.sizes.front();
    if (inputs != layout.size()) {
      throw Error(std::string("online race: the ") + who + "'s model takes " + std::to_string(inputs) +
                  " features, the game's layout (" + game::FeatureKindName(layout.kind) + ") has " +
                  std::to_string(layout.size()) + " (train it on this run's dataset)");
    }
  }
}

}  // namespace

OnlineRacer::OnlineRacer(Race* race, const GtPolicy& ego, const OnlineRaceConfig& config)
    : race_(race), ego_(ego), config_(config), layout_(config.game, config.features) {
  GTOS_CHECK(race_ != nullptr, "online race: the race is required");
  config_.game.Validate();
  if (config_.population_segment_s <= 0.0) throw Error("online race: population_segment_s must be > 0");
  if (config_.Decisions() < 1 || config_.Decisions() > config_.game.num_segments) {
    throw Error("online race: " + std::to_string(config_.Decisions()) + " decisions; the features hold " +
                std::to_string(config_.game.num_segments) + " segments of history (1 .. m decisions)");
  }
  CheckPolicy(ego_, layout_, "ego");
  const int na = config_.game.num_actions();
  if (ego_.fixed_action >= na) throw Error("online race: fixed action " + std::to_string(ego_.fixed_action) + " of " +
                                           std::to_string(na) + " actions");
  rows_.assign(static_cast<std::size_t>(na * layout_.size()), 0.0f);
  out_.assign(static_cast<std::size_t>(na), 0.0f);
}

int OnlineRacer::Decide(const GtPolicy& p, int level, const RacerTrace& self, const std::vector<double>& gaps,
                        std::vector<float>* predicted) {
  const int na = config_.game.num_actions();
  const int f = layout_.size();
  game::FeatureHistory h;
  h.self_v = self.v;
  h.opp_v = self.opp_located;
  h.gap = gaps;
  if (level > 0) {
    h.opp_prev_action = InferredAction(self.opp_located[static_cast<std::size_t>(level - 1)],
                                       self.opp_located[static_cast<std::size_t>(level)], config_.game);
  }
  for (int a = 0; a < na; ++a) {
    game::WriteFeatureRow(layout_, level, h, a,
                          std::span<float>(rows_).subspan(static_cast<std::size_t>(a * f), static_cast<std::size_t>(f)));
  }
  p.predictor->Predict(rows_.data(), na, out_.data());
  int best = 0;
  for (int a = 1; a < na; ++a) {
    if (out_[static_cast<std::size_t>(a)] > out_[static_cast<std::size_t>(best)]) best = a;
  }
  predicted->assign(out_.begin(), out_.end());
  return best;
}

OnlineRaceResult OnlineRacer::Run(const RaceSnapshot& start, const game::ObjectivePoint& ego_v0, const OpponentSpec& opp,
                                  const StepObserver& observer) {
  const game::ObjectiveGameConfig& g = config_.game;
  const bool racer = opp.pursuit == nullptr && opp.frenet == nullptr && opp.racer.space != nullptr;
  if (racer) CheckPolicy(opp.racer, layout_, "opponent racer");
  RolloutConfig cfg = config_.rollout;
  cfg.duration = g.segment_seconds();
  cfg.stop_at_collision = true;
  cfg.pursuit = {};
  cfg.frenet = {};
  cfg.pursuit[1] = opp.pursuit;
  cfg.frenet[1] = opp.pursuit == nullptr ? opp.frenet : nullptr;
  const double agg_scale = config_.population_segment_s / g.segment_seconds();
  OnlineRaceResult r;
  std::vector<double> gaps, opp_gaps;
  RaceSnapshot s = start;
  game::ObjectivePoint v = ego_v0, v_opp = opp.racer_v0;
  for (int seg = 0; seg <= config_.Decisions(); ++seg) {
    if (seg > 0 && (ego_.predictor || ego_.fixed_action >= 0)) {
      std::vector<float> p;
      const int a = ego_.predictor ? Decide(ego_, seg - 1, r.ego, gaps, &p) : ego_.fixed_action;
      r.ego.actions.push_back(a);
      r.ego.predicted.push_back(std::move(p));
      v = game::ApplyAction(v, a, g);
    }
    if (seg > 0 && racer && opp.racer.predictor) {
      std::vector<float> p;
      const int a = Decide(opp.racer, seg - 1, r.opp, opp_gaps, &p);
      r.opp.actions.push_back(a);
      r.opp.predicted.push_back(std::move(p));
      v_opp = game::ApplyAction(v_opp, a, g);
    }
    const int ego_id = ego_.space->Nearest(v);
    r.ego.v.push_back(v);
    r.ego.inverse_ids.push_back(ego_id);
    AgentParams opp_theta = opp.theta;
    if (racer) {
      const int opp_id = opp.racer.space->Nearest(v_opp);
      r.opp.v.push_back(v_opp);
      r.opp.inverse_ids.push_back(opp_id);
      opp_theta = ThetaOf(opp.racer.space->population().archive[opp_id]);
    }
    const AgentParams agents[2] = {ThetaOf(ego_.space->population().archive[ego_id]), opp_theta};
    const RolloutResult out = race_->Run(s, agents, cfg, observer);
    ++r.segments_played;
    r.segment_end_s.push_back(out.end.world.time);  // world time: continuous across snapshots
    for (int c = 0; c < 2; ++c) {
      const auto& tr = out.trajectories[static_cast<std::size_t>(c)];
      r.trajectories[static_cast<std::size_t>(c)].insert(r.trajectories[static_cast<std::size_t>(c)].end(), tr.begin(),
                                                         tr.end());
    }
    const CarOutcome& o = out.cars[1];
    r.ego.opp_located.push_back(ego_.space->Locate(o.f_agg * agg_scale, o.f_res));
    if (racer) {
      const CarOutcome& e = out.cars[0];
      r.opp.opp_located.push_back(opp.racer.space->Locate(e.f_agg * agg_scale, e.f_res));
    }
    s = out.end;
    r.gap_m = (s.start_offset[0] + s.world.cars[0].progress) - (s.start_offset[1] + s.world.cars[1].progress);
    gaps.push_back(r.gap_m);
    opp_gaps.push_back(-r.gap_m);
    r.segment_gap.push_back(r.gap_m);
    if (out.cars[0].collision || out.cars[1].collision) {
      r.collision = true;
      break;
    }
  }
  return r;
}

std::string DecisionCaption(const RacerTrace& t, std::size_t k) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "decision %zu: opponent located at (%.2f, %.2f) -> %s, V = (%.2f, %.2f), planner #%d",
                k + 1, t.opp_located[k].v[0], t.opp_located[k].v[1], ActionName(t.actions[k]), t.v[k + 1].v[0],
                t.v[k + 1].v[1], t.inverse_ids[k + 1]);
  return buf;
}

}  // namespace gtos::objective
