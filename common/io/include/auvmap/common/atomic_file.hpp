#pragma once
/// \file
/// Replacing a file so that a reader sees either the old file or the whole
/// new one, never part of it: the bytes go to a temporary file beside the
/// target (named for this process and call, so two writers never share
/// one) and are renamed over it. A failed write removes its temporary file
/// and leaves the old file as it was.

#include <cstddef>
#include <string>

namespace auvmap {

/// True when `path` now holds the bytes; false, with `why` (when given)
/// naming the path and the cause, when they could not be written.
bool WriteFileAtomically(const std::string& path, const void* data, std::size_t size, std::string* why = nullptr);
inline bool WriteFileAtomically(const std::string& path, const std::string& text, std::string* why = nullptr) {
  return WriteFileAtomically(path, text.data(), text.size(), why);
}

}  // namespace auvmap
