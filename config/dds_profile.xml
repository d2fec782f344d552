<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS timing of the bench graph (docs/interfaces.md, "DDS timing"). The launcher points
     FASTRTPS_DEFAULT_PROFILES_FILE at this file for every node it starts (unless the variable is set already);
     rmw_fastrtps starts from these default profiles and then applies the ROS QoS of each endpoint, so only
     what ROS QoS does not set is decided here. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- A participant (a node's process) is declared gone 8 s after its last announcement; it announces
         itself every second, so a busy machine has to starve its DDS thread for 8 s before a partner is
         lost, while a killed process is noticed within 8 s (Fast DDS default: 20 s lease, 3 s announce). -->
    <participant profile_name="bench_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>8</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <!-- Reliable writers: a heartbeat every 100 ms while a sample is unacknowledged (default 3 s), so a
         sample a reader missed is asked for (NACK) and resent within ~0.1 s; NACKs are answered after 5 ms. -->
    <data_writer profile_name="bench_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>5000000</nanosec></nackResponseDelay>
        <nackSupressionDuration><sec>0</sec><nanosec>0</nanosec></nackSupressionDuration>
      </times>
    </data_writer>
    <!-- Reliable readers: answer a heartbeat that shows a gap after 5 ms. -->
    <data_reader profile_name="bench_reader" is_default_profile="true">
      <times>
        <heartbeatResponseDelay><sec>0</sec><nanosec>5000000</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>
  </profiles>
</dds>
