<?xml version="1.0" encoding="UTF-8"?>
<!--
  configs/dds-loopback.xml with Cyclone DDS's receive thread scheduled for
  the real-time mode (ctab serve's and ctab-sim's real-time options,
  ClientOptions::realtime; see the README). Everything outside the two
  "real-time" blocks is dds-loopback.xml's (tests/repo checks that).

  What it changes, and why:
  - One receive thread. Cyclone 0.10 by default receives unicast data on a
    thread of its own, "recvUC", which its Threads settings cannot name
    (only recv, tev, gc, lease, dq.builtins, xmit.user, dq.user, debmon and
    fsm). With MultipleReceiveThreads off, "recv" receives everything, and
    it delivers queries and replies straight to the readers (synchronous
    delivery, Cyclone's default): no delivery thread in between.
  - "recv" runs SCHED_FIFO at 85, above the default 80 of the process's
    own threads (the server's query thread, the controller's thread), so a
    reply or a query that arrives is taken in at once, even while the
    controller's thread busy-polls for it on the same CPU.
  The other Cyclone threads inherit the process's real-time mode.

  Use it only together with the real-time mode: Cyclone creates "recv"
  with an explicit SCHED_FIFO policy, which needs CAP_SYS_NICE (or an
  RLIMIT_RTPRIO of 85); without the privilege Cyclone would abort the
  process, so ctab refuses such a config before it starts the domain,
  saying what is missing.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <!-- real-time: begin -->
    <Threads>
      <Thread name="recv">
        <Scheduling>
          <Class>realtime</Class>
          <Priority>85</Priority>
        </Scheduling>
      </Thread>
    </Threads>
    <!-- real-time: end -->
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
      <!-- real-time: begin -->
      <MultipleReceiveThreads>false</MultipleReceiveThreads>
      <!-- real-time: end -->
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
