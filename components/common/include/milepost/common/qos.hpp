#pragma once
// QoS presets (DESIGN.md section 3). A topic's preset is part of its contract, like its type.
// The Fast DDS QoS they become is the node kit's (dds_qos.hpp).
#include <string>

namespace milepost {

enum class QosPreset {
  Sensor,   // best-effort, volatile, keep last 5: lidar, imu, gnss, vehicle command
  State,    // reliable, volatile, keep last 10: poses, filter outputs, ground truth, diagnostics
  Latched,  // reliable, transient-local, keep last 1: map metadata, launch info
};

struct QosSpec {
  bool reliable = false;
  bool transient_local = false;
  int depth = 5;
};

QosSpec qos_spec(QosPreset preset);
const char* qos_name(QosPreset preset);
// "sensor", "state", "latched"; false for anything else.
bool parse_qos(const std::string& text, QosPreset& out);

}  // namespace milepost
