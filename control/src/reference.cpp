#include "flatnav/control/reference.hpp"

#include <algorithm>

namespace flatnav {
namespace {

AxisState lerp(const AxisState& a, const AxisState& b, double w) {
  return {a.x_m + w * (b.x_m - a.x_m), a.v_mps + w * (b.v_mps - a.v_mps), a.lean_rad + w * (b.lean_rad - a.lean_rad),
          a.lean_rate_radps + w * (b.lean_rate_radps - a.lean_rate_radps),
          a.lean_accel_radps2 + w * (b.lean_accel_radps2 - a.lean_accel_radps2)};
}

AxisState at_rest(AxisState s) {
  s.v_mps = s.lean_rad = s.lean_rate_radps = s.lean_accel_radps2 = 0.0;
  return s;
}

}  // namespace

Reference Reference::from_samples(std::vector<TrajectorySample> samples) {
  Reference r;
  r.samples_ = std::move(samples);
  return r;
}

Reference Reference::from_chain(Chain chain, const FlatConstants& k) {
  Reference r;
  r.chain_ = std::move(chain);
  r.constants_ = k;
  r.analytic_ = true;
  r.chain_duration_s_ = r.chain_.duration_s();
  return r;
}

void Reference::start_at(double start_time_s) {
  if (analytic_) {
    chain_.start_time_s = start_time_s;
    return;
  }
  const double shift = start_time_s - samples_.front().t_s;
  for (TrajectorySample& sample : samples_) sample.t_s += shift;
}

double Reference::start_time_s() const { return analytic_ ? chain_.start_time_s : samples_.front().t_s; }
double Reference::end_time_s() const {
  return analytic_ ? chain_.start_time_s + chain_duration_s_ : samples_.back().t_s;
}

PlanarState Reference::at(double t_s) const {
  if (analytic_) {
    if (t_s <= end_time_s()) return chain_.state(constants_, t_s);
    const PlanarState end = chain_.state(constants_, t_s);  // held after the end, at rest
    return {at_rest(end.x), at_rest(end.y)};
  }
  if (t_s <= samples_.front().t_s) return {samples_.front().x, samples_.front().y};
  if (t_s >= samples_.back().t_s) return {at_rest(samples_.back().x), at_rest(samples_.back().y)};
  const auto next = std::upper_bound(samples_.begin(), samples_.end(), t_s,
                                     [](double t, const TrajectorySample& s) { return t < s.t_s; });
  const auto prev = next - 1;
  const double w = (t_s - prev->t_s) / (next->t_s - prev->t_s);
  return {lerp(prev->x, next->x, w), lerp(prev->y, next->y, w)};
}

}  // namespace flatnav
