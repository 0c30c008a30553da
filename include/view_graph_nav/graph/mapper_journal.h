// Crash-safe persistence of the mapper: an append-only journal of every accepted operation, one text
// line each, written and fdatasync'ed before the service answers, so a kill -9 at any moment loses at
// most the call in flight. On start the journal is replayed through the same GraphMapper code, which is
// deterministic, so the graph (and its export) is the one the dead process had.
//
// Why a journal of our own and not SQLite: the records are few and small (one per service call), only
// ever appended and read whole on start; a line format with a checksum needs no new dependency, is
// readable with `less`, and a torn last line (the call in flight) is recognised and dropped.
//
// Line: "<op> <fields …> #<checksum>" with doubles in %.17g (exact round trip) and the checksum the
// FNV-1a 64 hash of the text before " #" in hex. First line: "view_graph_nav_journal 1".
//   N <pixels> <v…> <x y θ> <cov 9>      add_node (odometry pose, covariance)
//   P <from to> <dx dy dθ> <cov 9>       pose relation
//   T <i j k> <xj 2> <xk 2> <cov 16>     triplet
//   H <from to> <delta variance>         heading
//   E <a b kind>                         mark edge (kind 0 traversable, 1 non-traversable)
//   D <node bearing>                     dead end
//   O <method>                           batch optimisation ("-" for the default)
//   R <node x y θ offset>                recalibrate
//   L <path>                             the base: the graph loaded by load_graph, saved beside the
//                                        journal (<journal>.base-<k>.yaml); the journal restarts with it
#pragma once

#include <string>

#include "view_graph_nav/graph/graph_mapper.h"

namespace vgn {

struct JournalReplay {
  int records = 0;            // operations replayed
  bool dropped_torn_tail = false;  // a last line without newline or with a bad checksum was dropped
  std::string warning;        // what was dropped, with the line number
};

class MapperJournal {
 public:
  MapperJournal() = default;
  MapperJournal(const MapperJournal&) = delete;
  MapperJournal& operator=(const MapperJournal&) = delete;
  ~MapperJournal();

  // Opens (creating the folder and the file if missing) `path`. With `replay`, the records are applied
  // to *mapper (which should be empty) and the file is cut after the last good record; without, the
  // journal is started anew. Throws IoError / ConfigError naming the file and line.
  JournalReplay open(const std::string& path, bool replay, GraphMapper* mapper);
  bool isOpen() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }
  int records() const { return records_; }

  // Appends one accepted operation (call after the mapper accepted it). Throws IoError.
  void addNode(const Snapshot& snapshot, const Pose2& odometry_pose, const Eigen::Matrix3d& covariance);
  void addPoseRelation(const PoseRelation& r);
  void addTriplet(const TripletMeasurement& t);
  void addHeading(const HeadingMeasurement& h);
  void markEdge(NodeId a, NodeId b, EdgeKind kind);
  void addDeadEnd(NodeId node, double bearing_rad);
  void optimize(const std::string& method);
  void recalibrate(NodeId node, const Pose2& odometry_pose, double heading_offset_rad);
  // After a successful load: the journal restarts from the loaded graph (saved into it as the base).
  void restartFrom(const GraphMapper& mapper);

  // Retries. A client whose call was answered by no one (the mapper died after the record was synced,
  // before the answer went out) calls again, and the respawned mapper must not apply it twice. The
  // record texts of the operations that would be applied twice, and whether a record is the same text
  // as the last one accepted (also after a replay). Two identical consecutive measurements do not
  // come from a robot (its images and odometry are noisy), so an identical one is taken for a retry.
  static std::string nodeRecord(const Snapshot& snapshot, const Pose2& odometry_pose, const Eigen::Matrix3d& covariance);
  static std::string poseRelationRecord(const PoseRelation& r);
  static std::string tripletRecord(const TripletMeasurement& t);
  static std::string headingRecord(const HeadingMeasurement& h);
  static std::string deadEndRecord(NodeId node, double bearing_rad);
  bool repeatsLast(const std::string& record) const { return fd_ >= 0 && record == last_record_; }
  // Appends a record made by the functions above (call after the mapper accepted it). Throws IoError.
  void append(const std::string& record);

 private:
  void writeAll(const std::string& text);

  std::string path_;
  int fd_ = -1;
  int records_ = 0;
  std::string last_record_;  // text of the last record accepted or replayed
};

}  // namespace vgn
