#include "milepost/common/qos.hpp"

namespace milepost {

namespace dds = eprosima::fastdds::dds;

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

namespace {
template <typename Qos>
void apply(const QosSpec& spec, Qos& qos) {
  qos.reliability().kind =
      spec.reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind =
      spec.transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = spec.depth;
  // Large unbounded sequences need payloads that can grow (PREALLOCATED fails to write them).
  qos.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}
}  // namespace

dds::DataWriterQos writer_qos(const QosSpec& spec, dds::DataWriterQos base) {
  apply(spec, base);
  return base;
}

dds::DataReaderQos reader_qos(const QosSpec& spec, dds::DataReaderQos base) {
  apply(spec, base);
  return base;
}

dds::DataWriterQos writer_qos(QosPreset preset, dds::DataWriterQos base) {
  return writer_qos(qos_spec(preset), std::move(base));
}

dds::DataReaderQos reader_qos(QosPreset preset, dds::DataReaderQos base) {
  return reader_qos(qos_spec(preset), std::move(base));
}

}  // namespace milepost
