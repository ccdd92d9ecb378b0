#include "velocity.h"

namespace loopbook {

static const float kTwoPi = 6.283185307179586f;

VelocityEstimator::VelocityEstimator()
    : rad_per_count_(kTwoPi / 979.62f), filter_s_(0.05f), inv_sum_(1.0f / 0.055f), ts_s_(0.005f), w_(0.0f),
      prev_(0), has_prev_(false) {}

void VelocityEstimator::configure(float counts_per_rev, float filter_s, float ts_s) {
  rad_per_count_ = kTwoPi / counts_per_rev;
  filter_s_ = filter_s;
  ts_s_ = ts_s;
  inv_sum_ = 1.0f / (filter_s + ts_s);
}

void VelocityEstimator::reset() {
  w_ = 0.0f;
  has_prev_ = false;
}

float VelocityEstimator::update(int32_t count) {
  if (!has_prev_) {
    prev_ = count;
    has_prev_ = true;
  }
  // Wrapping difference: well defined on unsigned, then reinterpreted.
  const int32_t dc = static_cast<int32_t>(static_cast<uint32_t>(count) - static_cast<uint32_t>(prev_));
  prev_ = count;
  const float dtheta = static_cast<float>(dc) * rad_per_count_;
  w_ = (filter_s_ * w_ + dtheta) * inv_sum_;
  return w_;
}

}  // namespace loopbook
