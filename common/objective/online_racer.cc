#include "common/objective/online_racer.h"

#include <string>

#include "common/core/error.h"
#include "common/objective/inverse_map.h"

namespace gtos::objective {

OnlineRacer::OnlineRacer(Race* race, const opt::Archive* population, const OnlineRaceConfig& config,
                         nn::Predictor* predictor)
    : race_(race), population_(population), config_(config), predictor_(predictor), layout_(config.game) {
  GTOS_CHECK(race_ && population_, "online race: the race and the population are required");
  config_.game.Validate();
  if (population_->size() == 0) throw Error("online race: the population is empty (run the synthesize stage first)");
  if (config_.population_segment_s <= 0.0) throw Error("online race: population_segment_s must be > 0");
  if (predictor_) {
    const int inputs = predictor_->model().spec.sizes.front();
    if (inputs != layout_.size()) {
      throw Error("online race: the model takes " + std::to_string(inputs) + " features, the game's layout has " +
                  std::to_string(layout_.size()) + " (train it on this run's dataset)");
    }
  }
  const int na = config_.game.num_actions();
  rows_.assign(static_cast<std::size_t>(na * layout_.size()), 0.0f);
  out_.assign(static_cast<std::size_t>(na), 0.0f);
}


int OnlineRacer::Decide(int level, const OnlineRaceResult& r, const std::vector<double>& gaps,
                        std::vector<float>* predicted) {
  const int na = config_.game.num_actions();
  const int f = layout_.size();
  for (int a = 0; a < na; ++a) {
    game::WriteFeatureRow(layout_, level, r.ego_v, r.opp_located, gaps, a,
                          std::span<float>(rows_).subspan(static_cast<std::size_t>(a * f), static_cast<std::size_t>(f)));
  }
  predictor_->Predict(rows_.data(), na, out_.data());
  int best = 0;
  for (int a = 1; a < na; ++a) {
    if (out_[static_cast<std::size_t>(a)] > out_[static_cast<std::size_t>(best)]) best = a;
  }
  predicted->assign(out_.begin(), out_.end());
  return best;
}

OnlineRaceResult OnlineRacer::Run(const RaceSnapshot& start, const game::ObjectivePoint& ego_v0,
                                  const AgentParams& opp, const StepObserver& observer,
                                  const PurePursuit* opp_pursuit) {
  const game::ObjectiveGameConfig& g = config_.game;
  RolloutConfig cfg = config_.rollout;
  cfg.duration = g.segment_seconds();
  cfg.stop_at_collision = true;
  cfg.pursuit = {};
  cfg.pursuit[1] = opp_pursuit;
  const double agg_scale = config_.population_segment_s / g.segment_seconds();
  OnlineRaceResult r;
  std::vector<double> gaps;
  RaceSnapshot s = start;
  game::ObjectivePoint v = ego_v0;
  for (int seg = 0; seg < g.num_segments; ++seg) {
    if (seg > 0 && predictor_) {
      std::vector<float> p;
      const int a = Decide(seg - 1, r, gaps, &p);
      r.actions.push_back(a);
      r.predicted.push_back(std::move(p));
      v = game::ApplyAction(v, a, g);
    }
    r.ego_v.push_back(v);
    const AgentParams agents[2] = {InverseMap(*population_, v), opp};
    const RolloutResult out = race_->Run(s, agents, cfg, observer);
    ++r.segments_played;
    r.segment_end_s.push_back(out.end.world.time);  // world time: continuous across snapshots
    for (int c = 0; c < 2; ++c) {
      const auto& tr = out.trajectories[static_cast<std::size_t>(c)];
      r.trajectories[static_cast<std::size_t>(c)].insert(r.trajectories[static_cast<std::size_t>(c)].end(), tr.begin(),
                                                         tr.end());
    }
    const CarOutcome& o = out.cars[1];
    const int located = population_->Nearest(opt::Point2{o.f_agg * agg_scale, o.f_res});
    const opt::Point2& lv = (*population_)[located].v;
    game::ObjectivePoint opp_v;
    opp_v.v[0] = lv[0];
    opp_v.v[1] = lv[1];
    r.opp_located.push_back(opp_v);
    s = out.end;
    r.gap_m = (s.start_offset[0] + s.world.cars[0].progress) - (s.start_offset[1] + s.world.cars[1].progress);
    gaps.push_back(r.gap_m);
    if (out.cars[0].collision || out.cars[1].collision) {
      r.collision = true;
      break;
    }
  }
  return r;
}

}  // namespace gtos::objective
