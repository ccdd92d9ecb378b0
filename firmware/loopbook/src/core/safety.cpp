#include "safety.h"

#include "numeric.h"

namespace loopbook {

bool StallGuard::update(uint32_t now_us, float v_applied, int32_t count) {
  if (!(abs_f(v_applied) > threshold_v_)) {
    watching_ = false;
    return false;
  }
  if (!watching_ || count != count_) {
    // High voltage, and either it just started or the shaft moved: restart the window.
    watching_ = true;
    since_us_ = now_us;
    count_ = count;
    return false;
  }
  return now_us - since_us_ > window_us_;
}

}  // namespace loopbook
