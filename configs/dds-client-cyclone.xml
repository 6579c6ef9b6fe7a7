<?xml version="1.0" encoding="UTF-8"?>
<!--
  A minimal Cyclone DDS (0.10) configuration for a ctab client (a
  controller, a monitor, `ctab ask`) that talks to `ctab serve` running on
  configs/dds-loopback.xml on the same host. Nothing leaves 127.0.0.1.

  Why a client needs one at all: on Cyclone's built-in defaults a
  participant uses a non-loopback interface and multicast discovery, while
  a loopback server listens on lo only, never joins a multicast group and
  sends its unicast discovery to 127.0.0.1 ports: the two never discover
  each other (docs/dds-protocol.md section 9).

  Use: CYCLONEDDS_URI=file://$PWD/configs/dds-client-cyclone.xml, or pass
  it as --config to ctab ask / ctab-sim. The domain id comes from the
  program. What this file leaves out of dds-loopback.xml (large messages,
  socket buffers, the sample size bound) matters only to table versions,
  which a client neither reads nor writes.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <!-- Unicast discovery to our own host: the ports of participant
           indices 0..32, where the server's and ours are. -->
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <!-- The server's discovery tag (empty unless CTAB_DDS_TAG is set for
           both). -->
      <Tag>${CTAB_DDS_TAG:-}</Tag>
    </Discovery>
    <SharedMemory>
      <Enable>false</Enable>
    </SharedMemory>
  </Domain>
</CycloneDDS>
