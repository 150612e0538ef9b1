#pragma once
// The text of every file in idl/, compiled into milepost_msgs.
#include <string>
#include <vector>

namespace milepost::msg {

struct IdlFile {
  std::string name;  // "Sensors.idl"
  std::string text;
};

const std::vector<IdlFile>& idl_files();

}  // namespace milepost::msg
