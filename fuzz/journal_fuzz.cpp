// The journal reader on an arbitrary file (a damaged disk, a file that is
// not a journal): measurements, skipped rows counted, or an InputError.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/journal.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = auvmap::fuzz::AsFile(data, size, ".db");
  std::remove((path + "-wal").c_str());
  std::remove((path + "-shm").c_str());
  try {
    auvmap::Journal j(path);
    const auvmap::JournalLoad l = j.Load();
    (void)l;
    j.LastSampleSeq();
  } catch (const auvmap::InputError&) {
  } catch (const std::runtime_error&) {  // SQLite: "database disk image is malformed" and the like
  }
  return 0;
}
