#include "milepost/common/qos.hpp"

namespace milepost {

QosSpec qos_spec(QosPreset preset) {
  switch (preset) {
    case QosPreset::Sensor: return {false, false, 5};
    case QosPreset::State: return {true, false, 10};
    case QosPreset::Latched: return {true, true, 1};
  }
  return {};
}

const char* qos_name(QosPreset preset) {
  switch (preset) {
    case QosPreset::Sensor: return "sensor";
    case QosPreset::State: return "state";
    case QosPreset::Latched: return "latched";
  }
  return "?";
}

bool parse_qos(const std::string& text, QosPreset& out) {
  for (QosPreset p : {QosPreset::Sensor, QosPreset::State, QosPreset::Latched}) {
    if (text == qos_name(p)) {
      out = p;
      return true;
    }
  }
  return false;
}

}  // namespace milepost
