#pragma once
// The Control EKF's samples from the IDL messages (idl/Vehicle.idl, idl/Localization.idl) and its
// output as /localization/output's LocalizationOutput: the one place where the filter meets the
// messages.
#include <milepost/msg/types.hpp>

#include "milepost/common/time.hpp"
#include "milepost/control_ekf/control_ekf.hpp"

namespace milepost::control_ekf {

CommandSample command_from_msg(const msg::VehicleCommand& command);
EskfSample eskf_from_msg(const msg::Pva& pva);
msg::LocalizationOutput to_msg(const ControlOutput& out);

// Feeds a message through its conversion: what the node and the offline runner do with each.
inline bool on_message(ControlEkf& f, const msg::VehicleCommand& m) { return f.on_command(command_from_msg(m)); }
inline bool on_message(ControlEkf& f, const msg::Pva& m) { return f.on_eskf(eskf_from_msg(m)); }
// The filter's output as a message; false before the first ESKF sample.
inline bool output_message(const ControlEkf& f, msg::LocalizationOutput* out) {
  ControlOutput o;
  if (!f.output(&o)) return false;
  *out = to_msg(o);
  return true;
}

}  // namespace milepost::control_ekf
