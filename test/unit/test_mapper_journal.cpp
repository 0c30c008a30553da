// The mapper's crash-safe journal: a replay gives the graph the live mapper had, byte for byte in its
// export; a torn last record (the call in flight at a kill -9) is dropped and cut off; a load restarts
// the journal from the loaded graph.
#include "view_graph_nav/graph/mapper_journal.h"

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/view_graph_io.h"

namespace vgn {
namespace {

std::string tempPath(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "vgn_test_mapper_journal";
  std::filesystem::create_directories(dir);
  const std::filesystem::path p = dir / name;
  std::filesystem::remove(p);
  return p.string();
}

Snapshot view(int phase) {
  Snapshot s;
  for (int i = 0; i < 72; ++i) s.values.push_back(128.0 + 60.0 * std::sin(0.35 * (i + phase)) + 1.0 / 3.0 * (i % 7));
  return s;
}

// Feeds the same operations to a mapper and its journal, as the node does.
void feed(GraphMapper* m, MapperJournal* j) {
  const Pose2 odometry[] = {{0, 0, 0}, {0.31, 0.02, 0.1}, {0.29, 0.33, 1.6}, {-0.01, 0.3, 3.0}};
  for (int i = 0; i < 4; ++i) {
    const Eigen::Matrix3d c = (1e-4 * (i + 1) / 3.0) * Eigen::Matrix3d::Identity();
    m->addNode(view(i), odometry[i], c);
    j->addNode(view(i), odometry[i], c);
  }
  for (int i = 0; i < 4; ++i) {
    const PoseRelation r{i, (i + 1) % 4, between(odometry[i], odometry[(i + 1) % 4]), 1e-3 * Eigen::Matrix3d::Identity()};
    m->addPoseRelation(r);
    j->addPoseRelation(r);
    const HeadingMeasurement h{i, (i + 1) % 4, 0.1 * i + 1.0 / 7.0, 1e-3};
    m->addHeading(h);
    j->addHeading(h);
  }
  const TripletMeasurement t{0, 1, 2, {0.3, 0.01}, {0.31, 0.3}, 1e-3 * Eigen::Matrix4d::Identity()};
  m->addTriplet(t);
  j->addTriplet(t);
  m->markEdge(1, 3, EdgeKind::kNonTraversable);
  j->markEdge(1, 3, EdgeKind::kNonTraversable);
  m->addDeadEnd(2, 0.7);
  j->addDeadEnd(2, 0.7);
  m->optimize("se2");
  j->optimize("se2");
  m->recalibrate(2, {0.28, 0.35, 1.55}, 0.03);
  j->recalibrate(2, {0.28, 0.35, 1.55}, 0.03);
  m->optimize("");
  j->optimize("");
}

TEST(MapperJournal, ReplayGivesTheSameGraphByteForByte) {
  const std::string path = tempPath("same.journal");
  GraphMapper live;
  {
    MapperJournal j;
    j.open(path, false, &live);
    feed(&live, &j);
    EXPECT_EQ(j.records(), 4 + 8 + 1 + 1 + 1 + 3);
  }
  GraphMapper replayed;
  MapperJournal j;
  const JournalReplay r = j.open(path, true, &replayed);
  EXPECT_EQ(r.records, 18);
  EXPECT_FALSE(r.dropped_torn_tail);
  EXPECT_EQ(viewGraphToString(replayed.graph()), viewGraphToString(live.graph()));
  EXPECT_EQ(replayed.reference(), live.reference());
  const Pose2 a = replayed.mapFromOdom(), b = live.mapFromOdom();
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.theta, b.theta);
}

TEST(MapperJournal, ATornLastRecordIsDroppedAndCutOff) {
  const std::string path = tempPath("torn.journal");
  GraphMapper live;
  {
    MapperJournal j;
    j.open(path, false, &live);
    feed(&live, &j);
  }
  const std::string text = readFile(path);
  // Every cut inside the last record: the graph of the first 17 records comes back.
  const std::size_t last = text.rfind('\n', text.size() - 2) + 1;
  for (std::size_t cut : {last + 1, last + 5, text.size() - 1}) {
    writeFileAtomically(path, text.substr(0, cut));
    GraphMapper m;
    MapperJournal j;
    const JournalReplay r = j.open(path, true, &m);
    EXPECT_EQ(r.records, 17);
    EXPECT_TRUE(r.dropped_torn_tail);
    EXPECT_EQ(readFile(path), text.substr(0, last));  // cut off, so new records follow good ones
  }
  // A damaged record in the middle is not silently skipped.
  std::string damaged = text;
  damaged[text.find("\nP ") + 4] = '9';
  writeFileAtomically(path, damaged);
  GraphMapper m;
  MapperJournal j;
  EXPECT_THROW(j.open(path, true, &m), ConfigError);
}

TEST(MapperJournal, TheLastRecordIsKnownAfterAReplaySoARetryIsRecognised) {
  // A client whose answer was lost calls again; the respawned mapper sees the same record text as the
  // last one replayed. A different measurement, or the same one after another record, is not a retry.
  const std::string path = tempPath("retry.journal");
  const HeadingMeasurement h{0, 1, 0.25, 1e-3};
  const Eigen::Matrix3d c = 1e-4 * Eigen::Matrix3d::Identity();
  {
    GraphMapper m;
    MapperJournal j;
    j.open(path, false, &m);
    EXPECT_FALSE(j.repeatsLast(MapperJournal::nodeRecord(view(0), {}, c)));
    m.addNode(view(0), {}, c);
    j.append(MapperJournal::nodeRecord(view(0), {}, c));
    EXPECT_TRUE(j.repeatsLast(MapperJournal::nodeRecord(view(0), {}, c)));
    EXPECT_FALSE(j.repeatsLast(MapperJournal::nodeRecord(view(0), {1e-9, 0.0, 0.0}, c)));
    m.addNode(view(1), {0.3, 0.0, 0.0}, c);
    j.append(MapperJournal::nodeRecord(view(1), {0.3, 0.0, 0.0}, c));
    m.addHeading(h);
    j.append(MapperJournal::headingRecord(h));
  }
  GraphMapper m;
  MapperJournal j;
  j.open(path, true, &m);
  EXPECT_TRUE(j.repeatsLast(MapperJournal::headingRecord(h)));
  EXPECT_FALSE(j.repeatsLast(MapperJournal::headingRecord({0, 1, 0.25, 2e-3})));
  EXPECT_FALSE(j.repeatsLast(MapperJournal::nodeRecord(view(1), {0.3, 0.0, 0.0}, c))) << "not the last record";
  j.addDeadEnd(1, 0.5);
  EXPECT_TRUE(j.repeatsLast(MapperJournal::deadEndRecord(1, 0.5)));
  EXPECT_FALSE(j.repeatsLast(MapperJournal::headingRecord(h)));
  // Without a journal nothing is a retry (no process restarts with the same state).
  MapperJournal closed;
  EXPECT_FALSE(closed.repeatsLast(""));
}

TEST(MapperJournal, WithoutAutoloadTheJournalStartsAnew) {
  const std::string path = tempPath("fresh.journal");
  GraphMapper live;
  {
    MapperJournal j;
    j.open(path, false, &live);
    feed(&live, &j);
  }
  GraphMapper m;
  MapperJournal j;
  EXPECT_EQ(j.open(path, false, &m).records, 0);
  EXPECT_EQ(m.graph().nodeCount(), 0);
  EXPECT_EQ(readFile(path), "view_graph_nav_journal 1\n");
}

TEST(MapperJournal, ALoadRestartsTheJournalFromTheLoadedGraph) {
  const std::string path = tempPath("load.journal");
  const std::string file = tempPath("loaded.yaml");
  GraphMapper source;
  {
    MapperJournal j;
    j.open(tempPath("source.journal"), false, &source);
    feed(&source, &j);
  }
  source.save(file);
  GraphMapper live;
  {
    MapperJournal j;
    j.open(path, false, &live);
    live.load(file);
    j.restartFrom(live);
    live.addDeadEnd(0, -1.0);
    j.addDeadEnd(0, -1.0);
    EXPECT_EQ(j.records(), 2);
  }
  std::filesystem::remove(file);  // the journal does not depend on the user's file
  GraphMapper replayed;
  MapperJournal j;
  EXPECT_EQ(j.open(path, true, &replayed).records, 2);
  EXPECT_EQ(viewGraphToString(replayed.graph()), viewGraphToString(live.graph()));
}

}  // namespace
}  // namespace vgn
