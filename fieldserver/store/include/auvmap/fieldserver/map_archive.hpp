#pragma once
/// \file
/// MapArchive: the map over time as a NetCDF-4 file following the CF
/// conventions (CF-1.8), readable by ncdump, xarray, Panoply and the other
/// tools oceanographers use.
///
/// With a geodetic origin the file also has `latitude` and `longitude`
/// (on (y, x): WGS84, degrees, GeographicLib's local tangent plane at the
/// origin) as CF auxiliary coordinates of every field variable.
///
/// Variables on (time, z, y, x), float32, deflated: `estimate`, `variance`,
/// the known flow (`u_north`, `v_east`, `w_up`, m/s, with CF's sea-water
/// velocity standard names) and, in simulation, `truth`. Coordinates are the cell centres in metres
/// in the mission's local NED frame: x north (standard name
/// projection_y_coordinate, CF axis Y), y east (projection_x_coordinate,
/// axis X), z depth (positive down, axis Z); time in seconds since the
/// mission start (its UTC date in the units, as CF requires). The dimension
/// order keeps the grid's cell order (x varies fastest), which CF permits
/// though it recommends T, Z, Y, X by axis.
///
/// Each snapshot is one record on the unlimited time dimension, synced to
/// disk when written. A snapshot at the time of the last record replaces it.
/// Opening an existing archive of the same grid continues it (a restarted
/// field server); a file that is not such an archive is an error, never
/// overwritten.
///
/// Thread safety: none.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/common/field_map.hpp"
#include "auvmap/common/local_frame.hpp"

namespace auvmap::fieldserver {

struct ArchiveInfo {
  std::string title;              ///< the scenario's name
  std::string variable = "field";  ///< long name of the mapped variable
  std::string units = "1";        ///< its units (UDUNITS)
  std::string standard_name;      ///< CF standard name, when it has one
  std::string start_utc = "1970-01-01 00:00:00";  ///< the mission start, UTC ("YYYY-MM-DD hh:mm:ss")
  bool with_truth = false;
  /// Where the grid's NED origin lies on the Earth: latitude and longitude
  /// are written when given.
  std::optional<GeodeticOrigin> geodetic_origin;
};

class MapArchive {
 public:
  /// \throws InputError naming the file and the reason.
  MapArchive(const std::string& path, const Grid3& grid, const ArchiveInfo& info);
  ~MapArchive();
  MapArchive(const MapArchive&) = delete;
  MapArchive& operator=(const MapArchive&) = delete;

  /// Appends (or replaces the last) snapshot. `truth` is ignored unless the
  /// archive has a truth variable. \throws std::runtime_error on a write
  /// failure.
  /// `velocity` holds the flow at the cell centres: north, east, down.
  void Write(double t_s, const FieldMap& map, const std::vector<float>* truth,
             const std::array<std::vector<float>, 3>* velocity = nullptr);

  std::size_t records() const { return records_; }
  const std::string& path() const { return path_; }

 private:
  void Create(const ArchiveInfo& info);
  void Reopen(const ArchiveInfo& info);
  std::string path_;
  Grid3 grid_;
  int nc_ = -1;
  int time_var_ = -1, estimate_var_ = -1, variance_var_ = -1, truth_var_ = -1;
  std::array<int, 3> velocity_vars_{-1, -1, -1};
  std::size_t records_ = 0;
  double last_t_ = 0.0;
  std::vector<float> buffer_;
};

/// The CF standard name of sea-water temperature or salinity when the
/// units say so, else empty.
std::string StandardNameFor(const std::string& units);

}  // namespace auvmap::fieldserver
