// The lid-driven cavity's disk cache: the same flow from the file as
// solved, and a damaged, torn or foreign file solved again and replaced.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/cavity_cache.hpp"
#include "auvmap/common/lid_driven_cavity.hpp"

namespace auvmap {
namespace {

TEST(LidDrivenCavity, DiskCacheGivesTheSameFlowAndIgnoresADamagedFile) {
  const std::string dir = ::testing::TempDir() + "/auvmap-cavity-cache";
  std::filesystem::remove_all(dir);
  const char* before = std::getenv("AUVMAP_CACHE_DIR");
  const std::string saved = before ? before : "";
  ::setenv("AUVMAP_CACHE_DIR", dir.c_str(), 1);
  const double re = 37.5;
  const int n = 33;
  bool loaded = true;
  const std::vector<double> solved = CavityPsi(re, n, &loaded);
  EXPECT_FALSE(loaded);
  const std::string file = CavityCachePath(re, n);
  ASSERT_TRUE(std::filesystem::exists(file)) << file;
  auto same = [&](const std::vector<double>& psi) {
    return psi.size() == solved.size() && std::memcmp(psi.data(), solved.data(), 8 * psi.size()) == 0;
  };
  EXPECT_TRUE(same(CavityPsi(re, n, &loaded)));
  EXPECT_TRUE(loaded);
  const auto size = std::filesystem::file_size(file);
  auto damage = [&](std::uintmax_t offset) {
    std::fstream f(file, std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(static_cast<std::streamoff>(offset));
    f.put('\x5a');
  };
  damage(size / 2);  // a value
  EXPECT_TRUE(same(CavityPsi(re, n, &loaded)));
  EXPECT_FALSE(loaded);
  EXPECT_TRUE(same(CavityPsi(re, n, &loaded)));  // replaced
  EXPECT_TRUE(loaded);
  std::filesystem::resize_file(file, size - 9);  // torn
  EXPECT_TRUE(same(CavityPsi(re, n, &loaded)));
  EXPECT_FALSE(loaded);
  // Another Reynolds number's file under this name: its header differs.
  const std::vector<double> other = CavityPsi(40.0, n, &loaded);
  std::filesystem::copy_file(CavityCachePath(40.0, n), file, std::filesystem::copy_options::overwrite_existing);
  EXPECT_TRUE(same(CavityPsi(re, n, &loaded)));
  EXPECT_FALSE(loaded);
  EXPECT_FALSE(std::memcmp(other.data(), solved.data(), 8 * solved.size()) == 0);
  // A folder that cannot be made (under a file), and no disk cache at all.
  ::setenv("AUVMAP_CACHE_DIR", (file + "/below").c_str(), 1);
  EXPECT_TRUE(same(CavityPsi(re, n, &loaded)));
  EXPECT_FALSE(loaded);
  ::setenv("AUVMAP_CACHE_DIR", "", 1);
  EXPECT_EQ(CavityCachePath(re, n), "");
  EXPECT_TRUE(same(CavityPsi(re, n, &loaded)));
  EXPECT_FALSE(loaded);
  if (before)
    ::setenv("AUVMAP_CACHE_DIR", saved.c_str(), 1);
  else
    ::unsetenv("AUVMAP_CACHE_DIR");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace auvmap
