#include "milepost/common/dds_qos.hpp"

namespace milepost {

namespace dds = eprosima::fastdds::dds;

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
