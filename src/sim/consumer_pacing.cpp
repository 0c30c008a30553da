#include "view_graph_nav/sim/consumer_pacing.h"

#include <utility>

#include "view_graph_nav/core/validation.h"

namespace vgn {

ConsumerPacer::ConsumerPacer(const ConsumerPacingOptions& options, std::vector<std::string> stream_names)
    : options_(options) {
  requirePositive("ConsumerPacingOptions", "max_command_lag_s", options.max_command_lag_s);
  requirePositive("ConsumerPacingOptions", "max_stamp_lag_s", options.max_stamp_lag_s);
  for (std::string& name : stream_names) streams_.push_back({std::move(name), false, 0.0});
}

void ConsumerPacer::onCommand(double now_s, bool driving) {
  driving_ = driving;
  last_command_s_ = now_s;
}

void ConsumerPacer::onStamp(int stream, double stamp_s) {
  if (stream < 0 || stream >= static_cast<int>(streams_.size())) return;
  Stream& s = streams_[static_cast<std::size_t>(stream)];
  if (!s.active || stamp_s > s.last_stamp_s) s.last_stamp_s = stamp_s;
  s.active = true;
}

std::string ConsumerPacer::waitingFor(double now_s) const {
  if (!options_.enabled) return "";
  if (driving_ && now_s - last_command_s_ > options_.max_command_lag_s) return "cmd_vel";
  for (const Stream& s : streams_) {
    if (s.active && now_s - s.last_stamp_s > options_.max_stamp_lag_s) return s.name;
  }
  return "";
}

std::string ConsumerPacer::giveUp(double now_s) {
  const std::string what = waitingFor(now_s);
  if (what == "cmd_vel") driving_ = false;
  for (Stream& s : streams_) {
    if (s.name == what) s.active = false;
  }
  return what;
}

void ConsumerPacer::reset() {
  driving_ = false;
  for (Stream& s : streams_) s.active = false;
}

}  // namespace vgn
