#pragma once
// GNSS fixes to the world frame: WGS84 latitude/longitude to UTM with GeographicLib (the same
// transverse Mercator the simulator and the maps use).
#include <string>

namespace milepost::eskf {

struct UtmPoint {
  int zone = 0;
  bool north = true;
  double easting = 0.0, northing = 0.0;
};

// `zone` 0 picks the standard zone of the point; 1..60 forces that zone (a route near a zone
// border stays in one frame). Returns false with `error` set for a point UTM cannot hold.
bool to_utm(double latitude_deg, double longitude_deg, int zone, UtmPoint* out, std::string* error = nullptr);

}  // namespace milepost::eskf
