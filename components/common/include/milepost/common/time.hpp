#pragma once
// Sensor time as signed nanoseconds; conversions to and from the IDL Time.
#include <cstdint>

#include <milepost/msg/Common.h>

namespace milepost {

using TimeNs = int64_t;

inline msg::Time to_msg_time(TimeNs t) {
  msg::Time out;
  TimeNs sec = t / 1000000000LL;
  TimeNs nsec = t % 1000000000LL;
  if (nsec < 0) {
    nsec += 1000000000LL;
    sec -= 1;
  }
  out.sec(static_cast<int32_t>(sec));
  out.nanosec(static_cast<uint32_t>(nsec));
  return out;
}

inline TimeNs from_msg_time(const msg::Time& t) {
  return static_cast<TimeNs>(t.sec()) * 1000000000LL + static_cast<TimeNs>(t.nanosec());
}

inline double to_seconds(TimeNs t) { return static_cast<double>(t) * 1e-9; }
inline TimeNs from_seconds(double s) { return static_cast<TimeNs>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)); }

}  // namespace milepost
