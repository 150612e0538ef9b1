#pragma once
// A QoS preset (qos.hpp) as Fast DDS writer and reader QoS.
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "milepost/common/qos.hpp"

namespace milepost {

// Applies a preset (or an explicit spec) on top of a base QoS (the profile's defaults).
eprosima::fastdds::dds::DataWriterQos writer_qos(const QosSpec& spec,
                                                 eprosima::fastdds::dds::DataWriterQos base);
eprosima::fastdds::dds::DataReaderQos reader_qos(const QosSpec& spec,
                                                 eprosima::fastdds::dds::DataReaderQos base);
eprosima::fastdds::dds::DataWriterQos writer_qos(QosPreset preset,
                                                 eprosima::fastdds::dds::DataWriterQos base);
eprosima::fastdds::dds::DataReaderQos reader_qos(QosPreset preset,
                                                 eprosima::fastdds::dds::DataReaderQos base);

}  // namespace milepost
