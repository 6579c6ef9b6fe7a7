<?xml version="1.0" encoding="UTF-8"?>
<!--
  ctab's loopback-only Cyclone DDS 0.10 configuration, used by the tests,
  the benchmarks and `make demo`. Nothing here reaches beyond 127.0.0.1.

  Use it with CYCLONEDDS_URI=file://$PWD/configs/dds-loopback.xml, or pass
  it with --config to ctab serve / ctab-build publish / ctab-sim (they hand
  it to dds_create_domain). The domain id comes from the caller (--domain),
  so one file serves every test, each on its own domain id.

  Isolation between concurrent runs on one machine: the discovery tag is
  taken from the environment variable CTAB_DDS_TAG (empty when unset).
  Participants only match peers with the same tag, so two test runs that
  happen to pick the same domain id cannot answer each other's queries.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <!-- Unicast only: multicast on lo is not reliable on every kernel and
           would leave the host if the interface selection ever changed. -->
      <AllowMulticast>false</AllowMulticast>
      <!-- lo has a 64 KiB MTU: one UDP datagram of ~64 KB is not IP-
           fragmented there. Fewer, larger RTPS fragments make a 64 MiB
           table version ~1100 datagrams instead of ~50000 at the default
           1344-byte fragments. 65500 stays below the 65507-byte UDP limit. -->
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>62000B</FragmentSize>
      <!-- Retransmits of table-version fragments go in the same large
           datagrams (the default, 1456 B, would resend 64 MiB in small
           pieces after a loss). -->
      <MaxRexmitMessageSize>65500B</MaxRexmitMessageSize>
    </General>
    <Discovery>
      <!-- Unicast discovery to our own host only. -->
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- Unicast SPDP probes ports of participant indices 0..N on each
           peer: a test process holds up to ~8 participants (server,
           publisher, several clients); 32 leaves room for a demo running
           next to a test on the same domain. -->
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Tag>${CTAB_DDS_TAG:-}</Tag>
    </Discovery>
    <Internal>
      <!-- Kernel socket buffers: a 64 MiB burst over lo overflows the
           default ~208 KiB receive buffer and forces retransmits. The
           kernel caps these at net.core.rmem_max / wmem_max; "min" is
           left at default so a capped kernel is not an error. -->
      <SocketReceiveBufferSize min="default" max="8MiB"/>
      <SocketSendBufferSize min="default" max="8MiB"/>
      <!-- Writer flow control: allow several MiB unacknowledged so a
           large blob streams instead of stalling every 500 kB. -->
      <Watermarks>
        <WhcHigh>8MiB</WhcHigh>
      </Watermarks>
      <!-- Largest serialized sample sent or received; a larger one is
           dropped with a warning before it is reassembled, so a huge blob
           cannot make a process allocate its size. 193 MiB: ctab serve's
           default --max-table-bytes (192 MiB) plus a version's other
           fields; raise both together. CTAB_DDS_MAX_SAMPLE_SIZE overrides
           it (the tests use a small one). -->
      <MaxSampleSize>${CTAB_DDS_MAX_SAMPLE_SIZE:-193MiB}</MaxSampleSize>
    </Internal>
    <!-- Never put table versions (or anything else) on iceoryx shared
         memory: blobs must go through the verified receive path. -->
    <SharedMemory>
      <Enable>false</Enable>
    </SharedMemory>
  </Domain>
</CycloneDDS>
