<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS settings of the bench graph (docs/interfaces.md, "DDS timing"). bench_wire.qos.bench_environment
     points FASTRTPS_DEFAULT_PROFILES_FILE at this file for every process it starts (unless the variable is set)
     and, for discovery on this host only (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, the default), hands the
     transport to this file with ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT: rmw_fastrtps's LOCALHOST setting
     replaces every transport of a profile with its own shared memory + UDPv4 pair. rmw_fastrtps starts from these
     default profiles and then applies the ROS QoS of each endpoint, so only what ROS QoS does not set is here. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- A participant (a node's process) is declared gone 8 s after its last announcement; it announces
         itself every second, so a busy machine has to starve its DDS thread for 8 s before a partner is
         lost, while a killed process is noticed within 8 s (Fast DDS default: 20 s lease, 3 s announce). -->
    <!-- UDPv4 on the loopback interface only, no shared memory: a node process ends without the DDS teardown
         (bench_nodes.process_end), and one that ended while a Fast DDS thread held the interprocess mutex of a
         shared-memory port left it locked for good (docs/reliability.md). Up to 64 participants per domain
         find each other by unicast on 127.0.0.1 (two benches in one domain are ~25), no multicast. -->
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>bench_udp_localhost</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <maxInitialPeersRange>64</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="bench_participant" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>bench_udp_localhost</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>8</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
    <!-- Reliable writers: a heartbeat every 100 ms while a sample is unacknowledged (default 3 s), so a
         sample a reader missed is asked for (NACK) and resent within ~0.1 s; NACKs are answered after 5 ms.
         History limits of writers and readers (keep-all topics: the bench's block topics): 200 samples each,
         so a reader at most ~400 blocks behind its writer (its own 200 + the writer's 200 unacknowledged)
         before the writer waits for it: an observer slower than the graph (the analyser on a loaded machine)
         holds the graph back at that bound (measured: a writer absorbed 400 samples into a reader that took
         none; 10 000 with Fast DDS's default 5000 + 5000). A reader's sample pool keeps the largest backlog it
         ever held, so the bound is also the most memory an observer's inputs take (the analyser: ~7 MB,
         estimated), and it is reached early in a run instead of whenever the backlog first peaks
         (docs/reliability.md, "Soak").
         A lock-step reader is never more than a block or two behind. Keep-last endpoints deeper than 200 (the
         recorder's depth-1000 readers) still get their depth (rmw_fastrtps raises the limit). -->
    <data_writer profile_name="bench_writer" is_default_profile="true">
      <topic>
        <resourceLimitsQos>
          <max_samples>200</max_samples>
          <max_samples_per_instance>200</max_samples_per_instance>
          <allocated_samples>100</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>5000000</nanosec></nackResponseDelay>
        <nackSupressionDuration><sec>0</sec><nanosec>0</nanosec></nackSupressionDuration>
      </times>
    </data_writer>
    <!-- Reliable readers: answer a heartbeat at once (Fast DDS default: after 5 ms, which spreads the answers of
         many readers of one multicast heartbeat; here every reader is unicast on the loopback). A writer that
         waits for its acknowledgements waits for that answer: 56 such waits were 0.28 s of a 0.9 s replay. -->
    <data_reader profile_name="bench_reader" is_default_profile="true">
      <topic>
        <resourceLimitsQos>
          <max_samples>200</max_samples>
          <max_samples_per_instance>200</max_samples_per_instance>
          <allocated_samples>100</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times>
        <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>
  </profiles>
</dds>
