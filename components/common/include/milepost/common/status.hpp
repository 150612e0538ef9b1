#pragma once
// The status every estimate of the graph carries (idl/Common.idl LocalizationStatus), by name.
#include <milepost/msg/Common.h>

namespace milepost {

// "OK", "DEGRADED" or "LOST"; a value outside the enumeration reads as LOST.
inline const char* status_name(msg::LocalizationStatus s) {
  switch (s) {
    case msg::STATUS_OK: return "OK";
    case msg::STATUS_DEGRADED: return "DEGRADED";
    default: return "LOST";
  }
}

}  // namespace milepost
