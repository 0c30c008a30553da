// Atomic file writing: the content goes to a temporary file in the same folder, which is flushed and
// then renamed over the target, so that a reader never sees a half-written file.
#pragma once

#include <string>

namespace vgn {

// Writes `content` to `path` atomically. Throws IoError naming the path on failure.
void writeFileAtomically(const std::string& path, const std::string& content);
// Reads a whole file. Throws IoError naming the path on failure.
std::string readFile(const std::string& path);
// Creates a folder and its parents if missing. Throws IoError on failure.
void makeDirectories(const std::string& path);

}  // namespace vgn
