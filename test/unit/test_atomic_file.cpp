#include "view_graph_nav/core/atomic_file.h"

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              ("vgn_atomic_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  std::filesystem::path folder_;
};

TEST_F(AtomicFileTest, WritesAndReadsBack) {
  const std::string path = (folder_ / "a.txt").string();
  std::string content = "line 1\nline 2\n";
  content.push_back('\0');
  content += "binary";
  writeFileAtomically(path, content);
  EXPECT_EQ(readFile(path), content);
}

TEST_F(AtomicFileTest, ReplacesAndLeavesNoTemporaryFiles) {
  const std::string path = (folder_ / "b.txt").string();
  writeFileAtomically(path, "old");
  writeFileAtomically(path, "new content");
  EXPECT_EQ(readFile(path), "new content");
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder_)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST_F(AtomicFileTest, FailureKeepsTheOldFileAndNamesThePath) {
  const std::string missing_folder = (folder_ / "no" / "such" / "c.txt").string();
  try {
    writeFileAtomically(missing_folder, "x");
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(missing_folder), std::string::npos);
  }
  EXPECT_THROW(readFile(missing_folder), IoError);
}

TEST_F(AtomicFileTest, MakeDirectoriesCreatesParents) {
  const std::string nested = (folder_ / "x" / "y" / "z").string();
  makeDirectories(nested);
  EXPECT_TRUE(std::filesystem::is_directory(nested));
  makeDirectories(nested);  // idempotent
  const std::string file = (folder_ / "file").string();
  writeFileAtomically(file, "x");
  EXPECT_THROW(makeDirectories(file + "/sub"), IoError);
}

}  // namespace
}  // namespace vgn
