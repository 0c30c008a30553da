#include "view_graph_nav/graph/mapper_journal.h"

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/physical_limits.h"
#include "view_graph_nav/graph/view_graph_io.h"

namespace vgn {

namespace {

const char* const kHeader = "view_graph_nav_journal 1";

std::string checksum(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char buffer[24];
  std::snprintf(buffer, sizeof(buffer), "%016" PRIx64, h);
  return buffer;
}

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  return buffer;
}

template <typename Matrix>
void putMatrix(std::string* s, const Matrix& m) {
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) *s += " " + num(m(r, c));
  }
}

// Reads the fields of one record; throws ConfigError naming the journal line.
class Fields {
 public:
  Fields(const std::string& text, const std::string& where) : in_(text), where_(where) {}
  std::string word() {
    std::string w;
    if (!(in_ >> w)) throw ConfigError(where_ + ": record ends early");
    return w;
  }
  double number() {
    const std::string w = word();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0' || errno == ERANGE) {
      throw ConfigError(where_ + ": '" + escapedForMessage(w, 40) + "' is not a number");
    }
    return v;
  }
  int integer() {
    const double v = number();
    if (v != static_cast<double>(static_cast<int>(v))) throw ConfigError(where_ + ": expected an integer");
    return static_cast<int>(v);
  }
  template <typename Matrix>
  void matrix(Matrix* m) {
    for (Eigen::Index r = 0; r < m->rows(); ++r) {
      for (Eigen::Index c = 0; c < m->cols(); ++c) (*m)(r, c) = number();
    }
  }
  void end() {
    std::string extra;
    if (in_ >> extra) throw ConfigError(where_ + ": unexpected field '" + escapedForMessage(extra, 40) + "'");
  }

 private:
  std::istringstream in_;
  std::string where_;
};

void apply(const std::string& record, const std::string& where, GraphMapper* mapper) {
  Fields f(record, where);
  const std::string op = f.word();
  if (op == "N") {
    Snapshot s;
    const int n = f.integer();
    if (n < 0 || n > 1000000) throw ConfigError(where + ": bad pixel count");
    s.values.resize(static_cast<std::size_t>(n));
    for (double& v : s.values) v = f.number();
    Pose2 p;
    p.x = f.number();
    p.y = f.number();
    p.theta = f.number();
    Eigen::Matrix3d c;
    f.matrix(&c);
    f.end();
    mapper->addNode(s, p, c);
  } else if (op == "P") {
    PoseRelation r;
    r.from = f.integer();
    r.to = f.integer();
    r.delta.x = f.number();
    r.delta.y = f.number();
    r.delta.theta = f.number();
    f.matrix(&r.covariance);
    f.end();
    mapper->addPoseRelation(r);
  } else if (op == "T") {
    TripletMeasurement t;
    t.i = f.integer();
    t.j = f.integer();
    t.k = f.integer();
    f.matrix(&t.x_j);
    f.matrix(&t.x_k);
    f.matrix(&t.covariance);
    f.end();
    mapper->addTriplet(t);
  } else if (op == "H") {
    HeadingMeasurement h;
    h.from = f.integer();
    h.to = f.integer();
    h.delta_rad = f.number();
    h.variance_rad2 = f.number();
    f.end();
    mapper->addHeading(h);
  } else if (op == "E") {
    const int a = f.integer(), b = f.integer(), kind = f.integer();
    f.end();
    mapper->markEdge(a, b, kind == 1 ? EdgeKind::kNonTraversable : EdgeKind::kTraversable);
  } else if (op == "D") {
    const int node = f.integer();
    const double bearing = f.number();
    f.end();
    mapper->addDeadEnd(node, bearing);
  } else if (op == "O") {
    const std::string method = f.word();
    f.end();
    // A solve that failed live was not journaled; one that fails on replay is the same code on the
    // same data, so it does not.
    mapper->optimize(method == "-" ? "" : method);
  } else if (op == "R") {
    const int node = f.integer();
    Pose2 p;
    p.x = f.number();
    p.y = f.number();
    p.theta = f.number();
    const double offset = f.number();
    f.end();
    mapper->recalibrate(node, p, offset);
  } else if (op == "L") {
    const std::string path = f.word();
    f.end();
    mapper->load(path);
  } else {
    throw ConfigError(where + ": unknown record '" + escapedForMessage(op, 20) + "'");
  }
}

[[noreturn]] void throwErrno(const std::string& what, const std::string& path) {
  throw IoError(what + " " + path + ": " + std::strerror(errno));
}

}  // namespace

MapperJournal::~MapperJournal() {
  if (fd_ >= 0) ::close(fd_);
}

JournalReplay MapperJournal::open(const std::string& path, bool replay, GraphMapper* mapper) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  path_ = path;
  records_ = 0;
  last_record_.clear();
  JournalReplay result;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) makeDirectories(parent.string());
  std::string keep = std::string(kHeader) + "\n";
  if (replay && std::filesystem::exists(path)) {
    const std::string text = readFile(path);
    std::size_t pos = 0;
    int line = 0;
    std::string good = "";
    while (pos < text.size()) {
      const std::size_t nl = text.find('\n', pos);
      ++line;
      const std::string where = path + ":" + std::to_string(line);
      if (nl == std::string::npos) {  // the call in flight when the process died
        result.dropped_torn_tail = true;
        result.warning = where + ": dropped an unterminated last record (written when the mapper died)";
        break;
      }
      const std::string l = text.substr(pos, nl - pos);
      pos = nl + 1;
      if (line == 1) {
        if (l != kHeader) throw ConfigError(where + ": not a view_graph_nav journal ('" + escapedForMessage(l, 60) + "')");
        continue;
      }
      const std::size_t hash = l.rfind(" #");
      if (hash == std::string::npos || checksum(l.substr(0, hash)) != l.substr(hash + 2)) {
        if (pos >= text.size()) {
          result.dropped_torn_tail = true;
          result.warning = where + ": dropped a last record with a bad checksum (written when the mapper died)";
          break;
        }
        throw ConfigError(where + ": bad checksum in the middle of the journal: '" + escapedForMessage(l, 60) +
                          "'");
      }
      try {
        apply(l.substr(0, hash), where, mapper);
      } catch (const ConfigError&) {
        throw;
      } catch (const std::exception& e) {
        throw ConfigError(where + ": replay refused: " + e.what());
      }
      keep += l + "\n";
      last_record_ = l.substr(0, hash);
      ++result.records;
    }
  }
  records_ = result.records;
  // Start from what was replayed (a torn tail is cut off), atomically, then append.
  writeFileAtomically(path, keep);
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) throwErrno("cannot open the journal", path);
  return result;
}

void MapperJournal::writeAll(const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throwErrno("cannot append to the journal", path_);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fdatasync(fd_) != 0) throwErrno("cannot sync the journal", path_);
}

void MapperJournal::append(const std::string& text) {
  if (fd_ < 0) return;
  writeAll(text + " #" + checksum(text) + "\n");
  last_record_ = text;
  ++records_;
}

std::string MapperJournal::nodeRecord(const Snapshot& snapshot, const Pose2& p, const Eigen::Matrix3d& covariance) {
  std::string s = "N " + std::to_string(snapshot.size());
  for (double v : snapshot.values) s += " " + num(v);
  s += " " + num(p.x) + " " + num(p.y) + " " + num(p.theta);
  putMatrix(&s, covariance);
  return s;
}

std::string MapperJournal::poseRelationRecord(const PoseRelation& r) {
  std::string s = "P " + std::to_string(r.from) + " " + std::to_string(r.to) + " " + num(r.delta.x) + " " +
                  num(r.delta.y) + " " + num(r.delta.theta);
  putMatrix(&s, r.covariance);
  return s;
}

std::string MapperJournal::tripletRecord(const TripletMeasurement& t) {
  std::string s = "T " + std::to_string(t.i) + " " + std::to_string(t.j) + " " + std::to_string(t.k);
  putMatrix(&s, t.x_j);
  putMatrix(&s, t.x_k);
  putMatrix(&s, t.covariance);
  return s;
}

std::string MapperJournal::headingRecord(const HeadingMeasurement& h) {
  return "H " + std::to_string(h.from) + " " + std::to_string(h.to) + " " + num(h.delta_rad) + " " +
         num(h.variance_rad2);
}

std::string MapperJournal::deadEndRecord(NodeId node, double bearing_rad) {
  return "D " + std::to_string(node) + " " + num(bearing_rad);
}

void MapperJournal::addNode(const Snapshot& snapshot, const Pose2& p, const Eigen::Matrix3d& covariance) {
  append(nodeRecord(snapshot, p, covariance));
}

void MapperJournal::addPoseRelation(const PoseRelation& r) { append(poseRelationRecord(r)); }

void MapperJournal::addTriplet(const TripletMeasurement& t) { append(tripletRecord(t)); }

void MapperJournal::addHeading(const HeadingMeasurement& h) { append(headingRecord(h)); }

void MapperJournal::markEdge(NodeId a, NodeId b, EdgeKind kind) {
  append("E " + std::to_string(a) + " " + std::to_string(b) + (kind == EdgeKind::kNonTraversable ? " 1" : " 0"));
}

void MapperJournal::addDeadEnd(NodeId node, double bearing_rad) { append(deadEndRecord(node, bearing_rad)); }

void MapperJournal::optimize(const std::string& method) { append("O " + (method.empty() ? "-" : method)); }

void MapperJournal::recalibrate(NodeId node, const Pose2& p, double offset) {
  append("R " + std::to_string(node) + " " + num(p.x) + " " + num(p.y) + " " + num(p.theta) + " " + num(offset));
}

void MapperJournal::restartFrom(const GraphMapper& mapper) {
  if (fd_ < 0) return;
  // A new base file each time, so the journal on disk always names a base that exists.
  int k = 0;
  std::string base;
  do {
    base = path_ + ".base-" + std::to_string(++k) + ".yaml";
  } while (std::filesystem::exists(base));
  mapper.save(base);
  const std::string record = "L " + base;
  writeFileAtomically(path_, std::string(kHeader) + "\n" + record + " #" + checksum(record) + "\n");
  ::close(fd_);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) throwErrno("cannot open the journal", path_);
  records_ = 1;
  last_record_ = record;
  for (int j = 1; j < k; ++j) {  // older bases are no longer named
    std::error_code ignored;
    std::filesystem::remove(path_ + ".base-" + std::to_string(j) + ".yaml", ignored);
  }
}

}  // namespace vgn
