#include "auvmap/common/cavity_cache.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "auvmap/common/atomic_file.hpp"
#include "auvmap/common/fnv.hpp"
#include "auvmap/common/lid_driven_cavity.hpp"

namespace auvmap {
namespace {

// The cache file: a tag (format and byte order), n, Re's bits, the n * n
// values of psi, and an FNV-1a hash of all of that.
constexpr char kTag[8] = {'a', 'u', 'v', 'c', 'a', 'v', '0', '1'};
constexpr std::uint32_t kByteOrder = 0x01020304u;

std::vector<unsigned char> Header(double reynolds, int n) {
  std::vector<unsigned char> out(sizeof kTag + 4 + 4 + 8);
  unsigned char* p = out.data();
  std::memcpy(p, kTag, sizeof kTag);
  std::memcpy(p + 8, &kByteOrder, 4);
  const auto n32 = static_cast<std::int32_t>(n);
  std::memcpy(p + 12, &n32, 4);
  std::memcpy(p + 16, &reynolds, 8);
  return out;
}

// psi from the cache file, or empty when there is none fit to use.
std::vector<double> LoadPsi(const std::string& path, double reynolds, int n) {
  if (path.empty()) return {};
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  const std::vector<unsigned char> head = Header(reynolds, n);
  const std::size_t values = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  const std::size_t size = head.size() + 8 * values + 8;
  std::vector<unsigned char> bytes(size + 1);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (static_cast<std::size_t>(in.gcount()) != size) return {};  // truncated or too long
  if (std::memcmp(bytes.data(), head.data(), head.size()) != 0) return {};
  std::uint64_t sum = 0;
  std::memcpy(&sum, bytes.data() + size - 8, 8);
  if (sum != Fnv1a(bytes.data(), size - 8)) return {};
  std::vector<double> psi(values);
  std::memcpy(psi.data(), bytes.data() + head.size(), 8 * values);
  for (double v : psi)
    if (!std::isfinite(v)) return {};
  return psi;
}

void StorePsi(const std::string& path, double reynolds, int n, const std::vector<double>& psi) {
  if (path.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  std::vector<unsigned char> bytes = Header(reynolds, n);
  const std::size_t at = bytes.size();
  bytes.resize(at + 8 * psi.size());
  std::memcpy(bytes.data() + at, psi.data(), 8 * psi.size());
  const std::uint64_t sum = Fnv1a(bytes.data(), bytes.size());
  bytes.resize(bytes.size() + 8);
  std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  WriteFileAtomically(path, bytes.data(), bytes.size());  // when it fails: no cache; nothing depends on it
}

}  // namespace

std::string CavityCacheDir() {
  if (const char* d = std::getenv("AUVMAP_CACHE_DIR")) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/auvmap";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/auvmap";
  return {};
}

std::string CavityCachePath(double reynolds, int n) {
  const std::string dir = CavityCacheDir();
  if (dir.empty()) return {};
  std::uint64_t bits = 0;
  std::memcpy(&bits, &reynolds, 8);
  char name[64];
  std::snprintf(name, sizeof name, "/cavity-re%016llx-n%d.psi", static_cast<unsigned long long>(bits), n);
  return dir + name;
}

std::vector<double> CavityPsi(double reynolds, int n, bool* loaded) {
  const std::string file = CavityCachePath(reynolds, n);
  std::vector<double> psi = LoadPsi(file, reynolds, n);
  if (loaded) *loaded = !psi.empty();
  if (psi.empty()) {
    psi = internal::SolveCavityPsi(reynolds, n);
    StorePsi(file, reynolds, n, psi);
  }
  return psi;
}

}  // namespace auvmap
