// Which wheel-encoder readings the odometry integrates, by their stamps and the clock (ROS-free; the
// odometry node asks before every reading):
//   - a reading stamped at or before the last used one (duplicate, out of order) is dropped, never a
//     reset: its increment is already counted or belongs to the past;
//   - a reading stamped more than max_future_s ahead of the clock is dropped (a corrupt stamp); the
//     limit is generous because /clock reaches a node on its own connection and may lag the readings;
//   - only a reading the odometry actually integrated moves the last stamp (used()), so a corrupt
//     reading that is refused cannot make every later reading look old;
//   - the clock itself going backwards (a simulator restart) means a new run: reset, once per jump;
//   - otherwise the reading is used, and its increment is checked against the elapsed time since the
//     last used stamp, capped at max_gap_s (INT32_MAX ticks 1e6 s later are not a plausible 1e6 s
//     drive, they are a corrupt reading).
#pragma once

namespace vgn {

struct EncoderStampOptions {
  double first_step_s = 0.1;   // the time a first reading is checked against (its start is unknown)
  double max_gap_s = 1.0;      // elapsed times above this are checked as this
  double max_future_s = 60.0;  // stamps further ahead of the clock are refused (none before the first /clock)
  double clock_jump_back_s = 1e-3;  // the clock going back by more than this is a restart
};

enum class EncoderStampVerdict { kUse, kDropOld, kDropFuture, kReset };

struct EncoderStampDecision {
  EncoderStampVerdict verdict = EncoderStampVerdict::kUse;
  double check_step_s = 0.0;  // kUse and kReset: the time the increment is checked against
};

class EncoderStampGate {
 public:
  explicit EncoderStampGate(const EncoderStampOptions& options = {});
  // The verdict for a reading stamped `stamp_s` arriving when the clock reads `now_s` (0: no clock
  // yet). kReset: the caller resets its odometry and then treats the reading as a first one.
  EncoderStampDecision decide(double stamp_s, double now_s);
  // The reading stamped stamp_s was integrated: later readings are measured from it.
  void used(double stamp_s);
  // Forget the stamps (the ~reset service).
  void reset();

 private:
  EncoderStampOptions options_;
  bool have_stamp_ = false;
  double last_stamp_s_ = 0.0;
  bool have_clock_ = false;
  double last_clock_s_ = 0.0;
};

}  // namespace vgn
