<?xml version="1.0" encoding="UTF-8"?>
<!--
  Template for a run across hosts (docs/runtime.md): UDPv4 unicast between explicitly listed
  hosts, no multicast, SHM between processes on the same host. Copy this file, replace the
  addresses (THIS_HOST_ADDRESS: the address of the interface this host uses for the run;
  PEER_*: the other hosts), and select it with `--profile-file FILE --profile sextant_udp`.
  Nothing in the project loads this file by default.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>sextant_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>sextant_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>THIS_HOST_ADDRESS</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>120</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="sextant_udp">
      <rtps>
        <name>sextant</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>sextant_shm</transport_id>
          <transport_id>sextant_udp</transport_id>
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
          </discovery_config>
          <avoid_builtin_multicast>true</avoid_builtin_multicast>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>THIS_HOST_ADDRESS</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>THIS_HOST_ADDRESS</address>
              </udpv4>
            </locator>
            <locator>
              <udpv4>
                <address>PEER_1_ADDRESS</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
