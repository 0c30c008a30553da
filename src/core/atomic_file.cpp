#include "view_graph_nav/core/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/physical_limits.h"

namespace vgn {

namespace {
std::string systemError() { return std::strerror(errno); }
// A path as messages quote it: control bytes escaped, at most 300 bytes.
std::string named(const std::string& path) { return escapedForMessage(path, 300); }
}  // namespace

void writeFileAtomically(const std::string& path, const std::string& content) {
  const std::filesystem::path target(path);
  const std::filesystem::path folder = target.has_parent_path() ? target.parent_path() : ".";
  std::string temp = (folder / ("." + target.filename().string() + ".tmpXXXXXX")).string();
  const int fd = ::mkstemp(temp.data());
  if (fd < 0) throw IoError(named(path) + ": cannot create a temporary file: " + systemError());
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = systemError();
      ::close(fd);
      ::unlink(temp.c_str());
      throw IoError(named(path) + ": write failed: " + why);
    }
    written += static_cast<std::size_t>(n);
  }
  // mkstemp creates 0600; give the file the usual permissions of a result file.
  if (::fchmod(fd, 0644) != 0 || ::fsync(fd) != 0) {
    const std::string why = systemError();
    ::close(fd);
    ::unlink(temp.c_str());
    throw IoError(named(path) + ": cannot finish the temporary file: " + why);
  }
  if (::close(fd) != 0) {
    const std::string why = systemError();
    ::unlink(temp.c_str());
    throw IoError(named(path) + ": close failed: " + why);
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string why = systemError();
    ::unlink(temp.c_str());
    throw IoError(named(path) + ": rename failed: " + why);
  }
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(named(path) + ": cannot open for reading: " + systemError());
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw IoError(named(path) + ": read failed");
  return buffer.str();
}

void makeDirectories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw IoError(named(path) + ": cannot create folder: " + ec.message());
}

}  // namespace vgn
