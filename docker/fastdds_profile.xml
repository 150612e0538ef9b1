<?xml version="1.0" encoding="UTF-8"?>
<!--
  milepost DDS profile (Fast DDS 2.9). Loaded by every node before any default QoS is read;
  override the path with MILEPOST_DDS_PROFILE.
  - Shared memory with 16 MiB segments: a 300k-point cloud (6.9 MB) fits whole, twice over; the
    default 512 KiB segment makes a 1 MiB sample take ~11 ms instead of ~0.35 ms.
  - UDPv4 beside it with 4 MiB socket buffers (default buffers cost ~16 ms per MiB): it carries
    discovery and data to other hosts, to containers without a shared /dev/shm, and to ROS 2
    processes on Fast DDS 3.x, which cannot use 2.x shared memory.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>milepost_shm</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
        <port_queue_capacity>512</port_queue_capacity>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>milepost_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="milepost_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>milepost_shm</transport_id>
          <transport_id>milepost_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
      </rtps>
    </participant>

    <data_writer profile_name="milepost_writer" is_default_profile="true">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="milepost_reader" is_default_profile="true">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
