#include "view_graph_nav/motion/encoder_stamps.h"

#include <algorithm>
#include <cmath>

#include "view_graph_nav/core/validation.h"

namespace vgn {

EncoderStampGate::EncoderStampGate(const EncoderStampOptions& options) : options_(options) {
  requirePositive("EncoderStampOptions", "first_step_s", options.first_step_s);
  requirePositive("EncoderStampOptions", "max_gap_s", options.max_gap_s);
  requireNonNegative("EncoderStampOptions", "max_future_s", options.max_future_s);
  requireNonNegative("EncoderStampOptions", "clock_jump_back_s", options.clock_jump_back_s);
}

void EncoderStampGate::reset() {
  have_stamp_ = false;
  have_clock_ = false;
}

EncoderStampDecision EncoderStampGate::decide(double stamp_s, double now_s) {
  EncoderStampDecision d;
  bool restarted = false;
  const bool have_now = std::isfinite(now_s) && now_s > 0.0;
  if (have_now) {
    if (have_clock_ && now_s < last_clock_s_ - options_.clock_jump_back_s) {
      restarted = true;
      have_stamp_ = false;
    }
    have_clock_ = true;
    last_clock_s_ = now_s;
  }
  if (!std::isfinite(stamp_s) || (have_now && stamp_s > now_s + options_.max_future_s)) {
    d.verdict = EncoderStampVerdict::kDropFuture;
    return d;
  }
  if (!have_stamp_) {
    d.verdict = restarted ? EncoderStampVerdict::kReset : EncoderStampVerdict::kUse;
    d.check_step_s = options_.first_step_s;
  } else if (stamp_s <= last_stamp_s_) {
    d.verdict = EncoderStampVerdict::kDropOld;
  } else {
    d.verdict = EncoderStampVerdict::kUse;
    d.check_step_s = std::min(stamp_s - last_stamp_s_, options_.max_gap_s);
  }
  return d;
}

void EncoderStampGate::used(double stamp_s) {
  have_stamp_ = true;
  last_stamp_s_ = stamp_s;
}

}  // namespace vgn
