<?xml version="1.0" encoding="UTF-8"?>
<!--
  A Fast DDS (2.x) participant profile for a ctab client that talks to
  `ctab serve` running on configs/dds-loopback.xml on the same host
  (docs/dds-protocol.md section 9): UDPv4 on 127.0.0.1 only, no shared
  memory, no multicast, unicast discovery to the ports of participant
  indices 0..32 on 127.0.0.1. Nothing leaves the host.

  Use: FASTRTPS_DEFAULT_PROFILES_FILE=$PWD/configs/fastdds-client-loopback.xml.
  It is the default profile, so create_participant(domain,
  PARTICIPANT_QOS_DEFAULT) takes it; the domain id comes from the program.
  Fast DDS's own defaults (multicast discovery on every interface) do not
  discover a loopback server.

  Cyclone's discovery tag (CTAB_DDS_TAG) has no Fast DDS equivalent: run
  the server with the tag unset. Types: generate them from
  schemas/ctab_dds.idl (fastddsgen); all are @final, so Fast DDS 2.x's
  XCDR1 reads and writes them. QoS: docs/dds-protocol.md section 4 (reply
  reader RELIABLE and VOLATILE, query writer RELIABLE).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>ctab_udp_loopback</transport_id>
        <type>UDPv4</type>
        <!-- Only the loopback interface. -->
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- The server sends datagrams of up to 65500 B on this setup. -->
        <maxMessageSize>65500</maxMessageSize>
        <!-- The initial peer 127.0.0.1 stands for the discovery ports of
             participant indices 0..32, as the server's
             MaxAutoParticipantIndex 32 (Fast DDS's default, 4, misses a
             server at a higher index). -->
        <maxInitialPeersRange>33</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="ctab_client_loopback" is_default_profile="true">
      <rtps>
        <!-- No built-in transports: no shared memory, no UDP on other
             interfaces; only the transport above. -->
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>ctab_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <!-- Unicast-only discovery: with a unicast metatraffic locator
               and no multicast one, no multicast locator is announced. -->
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
        <defaultUnicastLocatorList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
