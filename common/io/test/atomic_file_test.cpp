// Replacing a file whole or not at all.
#include "auvmap/common/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace auvmap {
namespace {

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Files in dir other than the ones named.
int Others(const std::string& dir, const std::string& keep) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename() != keep) ++n;
  return n;
}

TEST(AtomicFile, WritesReplacesAndLeavesNoTemporaryFile) {
  const std::string dir = ::testing::TempDir() + "/auvmap-atomic-file";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/status.json";
  std::string why;
  ASSERT_TRUE(WriteFileAtomically(path, "{\"step\": 1}\n", &why)) << why;
  EXPECT_EQ(Read(path), "{\"step\": 1}\n");
  const std::string bytes("\0\1\2binary\0", 10);
  ASSERT_TRUE(WriteFileAtomically(path, bytes.data(), bytes.size(), &why)) << why;
  EXPECT_EQ(Read(path), bytes);
  ASSERT_TRUE(WriteFileAtomically(path, "", &why)) << why;
  EXPECT_EQ(std::filesystem::file_size(path), 0u);
  EXPECT_EQ(Others(dir, "status.json"), 0);
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, AFailedWriteSaysWhyAndKeepsTheOldFile) {
  const std::string dir = ::testing::TempDir() + "/auvmap-atomic-file-fail";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::string why;
  // A folder that does not exist: nothing can be created there.
  EXPECT_FALSE(WriteFileAtomically(dir + "/missing/out.txt", "x", &why));
  EXPECT_NE(why.find(dir + "/missing/out.txt.tmp"), std::string::npos) << why;
  EXPECT_NE(why.find("No such file or directory"), std::string::npos) << why;
  // The target is a non-empty folder: the rename fails, the folder and its
  // file stay, and the temporary file is gone.
  const std::string target = dir + "/taken";
  std::filesystem::create_directories(target);
  std::ofstream(target + "/inside") << "kept";
  why.clear();
  EXPECT_FALSE(WriteFileAtomically(target, "new", &why));
  EXPECT_NE(why.find("cannot replace " + target), std::string::npos) << why;
  EXPECT_EQ(Read(target + "/inside"), "kept");
  EXPECT_EQ(Others(dir, "taken"), 0);
  // Without `why` a failure is only the result.
  EXPECT_FALSE(WriteFileAtomically(dir + "/missing/out.txt", "x"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace auvmap
