#pragma once
/// \file
/// The lid-driven cavity's disk cache: a solved stream function kept in a
/// file per (Re, nodes), so the processes of a mission read it instead of
/// each solving it (0.03 s against 0.74 s at the vortex scenario's size).
/// The directory is $AUVMAP_CACHE_DIR, else $XDG_CACHE_HOME/auvmap, else
/// ~/.cache/auvmap; an empty AUVMAP_CACHE_DIR means no disk cache. A file
/// is a tag (format and byte order), n, Re's bits, the n * n values and an
/// FNV-1a hash of all of that; a damaged, torn or foreign file is solved
/// again and replaced. Writing is atomic (a temporary file and a rename);
/// when it fails there is no cache and nothing else changes.
///
/// Thread safety: the files are written atomically; concurrent processes
/// at worst solve the same flow twice.

#include <string>
#include <vector>

namespace auvmap {

/// The cache directory from the environment, or empty: none.
std::string CavityCacheDir();
/// The file of (Re, n), or empty when there is no cache directory.
std::string CavityCachePath(double reynolds, int n);
/// psi of (Re, n): from the file when it is whole and of this (Re, n), else
/// solved and stored. `loaded` tells which.
std::vector<double> CavityPsi(double reynolds, int n, bool* loaded = nullptr);

}  // namespace auvmap
