#pragma once
// What the robot is asked to follow: a sampled trajectory (a CSV from any
// flatnav command) or an analytic chain. Before the start it holds the first
// state, after the end the last one, at rest.

#include <array>
#include <vector>

#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {

class Reference {
 public:
  /// Samples with strictly increasing times (precondition).
  static Reference from_samples(std::vector<TrajectorySample> samples);
  static Reference from_chain(Chain chain, const FlatConstants& k);

  /// Per axis: position, velocity, lean, lean rate, lean acceleration at t.
  [[nodiscard]] PlanarState at(double t_s) const;
  [[nodiscard]] double start_time_s() const;
  /// The same trajectory, started at start_time_s instead (shifted in time; nothing allocated).
  void start_at(double start_time_s);
  [[nodiscard]] double end_time_s() const;

 private:
  std::vector<TrajectorySample> samples_;
  Chain chain_;
  FlatConstants constants_;
  bool analytic_ = false;
  double chain_duration_s_ = 0.0;  // summed once: the control step reads the end time every call
};

}  // namespace flatnav
