#include "milepost/eskf/gnss.hpp"

#include <GeographicLib/UTMUPS.hpp>
#include <cmath>

namespace milepost::eskf {

bool to_utm(double latitude_deg, double longitude_deg, int zone, UtmPoint* out, std::string* error) {
  if (!std::isfinite(latitude_deg) || !std::isfinite(longitude_deg) || latitude_deg < -80.0 || latitude_deg > 84.0 ||
      longitude_deg < -180.0 || longitude_deg > 180.0 || zone < 0 || zone > 60) {
    if (error) *error = "latitude/longitude outside the UTM range or bad zone";
    return false;
  }
  try {
    double gamma = 0.0, k = 0.0;
    GeographicLib::UTMUPS::Forward(latitude_deg, longitude_deg, out->zone, out->north, out->easting, out->northing,
                                   gamma, k, zone == 0 ? GeographicLib::UTMUPS::STANDARD : zone);
  } catch (const GeographicLib::GeographicErr& e) {
    if (error) *error = e.what();
    return false;
  }
  return true;
}

}  // namespace milepost::eskf
