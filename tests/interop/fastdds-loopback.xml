<?xml version="1.0" encoding="UTF-8"?>
<!--
  A Fast DDS 2.9 participant profile that meets `ctab serve` on
  configs/dds-loopback.xml (docs/dds-protocol.md section 9): UDPv4 on
  127.0.0.1 only, no shared memory, no multicast, unicast discovery to the
  ports of participant indices 0..32 on 127.0.0.1. Nothing leaves the host.

  Use it with FASTRTPS_DEFAULT_PROFILES_FILE=<this file>; it is the default
  profile, so create_participant(domain, PARTICIPANT_QOS_DEFAULT) takes it.
  The domain id comes from the program. Cyclone's discovery tag
  (CTAB_DDS_TAG) has no Fast DDS equivalent: serve such clients with the
  tag unset, on a domain of their own.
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
        <!-- Cyclone sends datagrams of up to 65500 B on this setup. -->
        <maxMessageSize>65500</maxMessageSize>
        <!-- The initial peer 127.0.0.1 stands for the discovery ports of
             participant indices 0..32, as Cyclone's MaxAutoParticipantIndex
             32 (the default, 4, misses a server at a higher index). -->
        <maxInitialPeersRange>33</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="ctab_loopback" is_default_profile="true">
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
