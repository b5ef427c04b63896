<?xml version="1.0" encoding="UTF-8"?>
<!--
  Sextant default participant profile: everything confined to this host's loopback.
  Builtin transports are disabled; user data goes over shared memory, discovery over UDPv4
  restricted to 127.0.0.1, never multicast. Every participant started by tests, benchmarks and
  default runs uses this profile (docs/architecture.md, "Conventions"). Selected by name `sextant_loopback`.

  The participant id is set by the code from the agent id (world 0, agent i -> i + 1), so that
  no port probing is needed when many processes start at once. maxInitialPeersRange bounds the
  participant ids reachable through the unicast initial peer 127.0.0.1.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>sextant_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>sextant_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>120</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="sextant_loopback" is_default_profile="true">
      <rtps>
        <name>sextant</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>sextant_shm</transport_id>
          <transport_id>sextant_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
            <!-- No participant lease: nobody is ever dropped by one. A dead or cut-off process
                 is seen by its writers' liveliness instead (an agent's status writer, 1 s; the
                 world's spec writer, 3 s), so a partition ends without rediscovery, and no
                 lease timer can race a participant's goodbye, which aborts Fast DDS 2.9.1
                 (PDP.cpp:1140; docs/reliability.md, "Leaving a run"). -->
            <leaseDuration>DURATION_INFINITY</leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period>
                <sec>0</sec>
                <nanosec>50000000</nanosec>
              </period>
            </initialAnnouncements>
          </discovery_config>
          <avoid_builtin_multicast>true</avoid_builtin_multicast>
          <!-- Explicit unicast metatraffic and no multicast list: no default multicast locator. -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
