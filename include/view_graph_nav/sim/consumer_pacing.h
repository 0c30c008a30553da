// Pacing the simulated clock by its consumers, so that a run does not depend on how busy the machine
// is (ROS-free; arena_sim asks after every physics step and holds /clock while the answer is yes):
//   - while a controller drives (its last cmd_vel was non-zero), it must answer within
//     max_command_lag_s of sim time; otherwise the clock waits for its next command;
//   - each stamped stream (snapshot, odom) must not fall more than max_stamp_lag_s of sim time behind
//     the clock once it has started.
// A consumer that does not catch up within the caller's wall-time budget is given up (it finished or
// died) until it shows up again, so a stopped controller or a killed node never freezes the clock.
// The effective real-time factor backs off by itself under load and is the target one otherwise.
#pragma once

#include <string>
#include <vector>

namespace vgn {

struct ConsumerPacingOptions {
  bool enabled = true;
  double max_command_lag_s = 0.15;  // 3 periods of a 20 Hz controller
  double max_stamp_lag_s = 0.3;     // 3 periods of a 10 Hz snapshot stream
};

class ConsumerPacer {
 public:
  // stream_names: the stamped streams watched (index = the stream argument below).
  ConsumerPacer(const ConsumerPacingOptions& options, std::vector<std::string> stream_names);

  // A velocity command arrived at sim time now_s; `driving` when it is not all zero.
  void onCommand(double now_s, bool driving);
  // A message of stream `stream` stamped stamp_s arrived.
  void onStamp(int stream, double stamp_s);
  // Empty when the clock may advance at sim time now_s, else what it waits for.
  std::string waitingFor(double now_s) const;
  // The caller's wall budget ran out: stop waiting for what waitingFor(now_s) names until it reports
  // again. Returns what was given up.
  std::string giveUp(double now_s);
  // Forget everything (sim reset).
  void reset();

 private:
  struct Stream {
    std::string name;
    bool active = false;
    double last_stamp_s = 0.0;
  };
  ConsumerPacingOptions options_;
  bool driving_ = false;
  double last_command_s_ = 0.0;
  std::vector<Stream> streams_;
};

}  // namespace vgn
