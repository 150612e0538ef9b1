<?xml version="1.0" encoding="UTF-8"?>
<!--
  milepost DDS profiles (Fast DDS 2.9). Loaded by every node before any default QoS is read;
  override the file with MILEPOST_DDS_PROFILE, choose the participant profile with
  MILEPOST_DDS_PARTICIPANT (default milepost_participant).

  milepost_participant: shared memory only, 16 MiB segments. A 300k-point cloud (6.9 MB) fits
    whole, twice over; the default 512 KiB segment makes a 1 MiB sample take ~11 ms instead of
    ~0.35 ms. This is the graph on one host (processes, or containers sharing the IPC namespace).
  milepost_participant_udp: the same shared memory plus UDPv4 with 4 MiB socket buffers (default
    buffers cost ~16 ms per MiB), for a participant that must reach other hosts, containers
    without a shared /dev/shm, or ROS 2 on Fast DDS 3.x (which cannot use 2.x shared memory).
    Fast DDS 2.9 then sends local samples over UDP as well: a 100k-point cloud takes ~2.7 ms
    instead of ~1.1 ms (milepost-bench-transport), so use it only where it is needed.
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
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <participant profile_name="milepost_participant_udp">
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
