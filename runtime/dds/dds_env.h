// What every ctab DDS entity shares: how a participant is created on a
// domain with a config, the topic names, the QoS of each topic and the
// clock used in timestamps. One place, so servers, clients and publishers
// can never disagree on a QoS and silently fail to match.
//
// Thread safety: all functions are safe to call from any thread.
#ifndef CTAB_RUNTIME_DDS_DDS_ENV_H_
#define CTAB_RUNTIME_DDS_DDS_ENV_H_

#include <dds/dds.h>

#include <cstdint>
#include <string>

#include "common/status.h"

namespace ctab::dds {

// Where to talk. domain: the DDS domain id (0..232 with the default port
// mapping). config_path: a Cyclone XML file (e.g. configs/dds-loopback.xml);
// empty = Cyclone's default lookup (CYCLONEDDS_URI or built-in defaults).
struct DdsOptions {
  int domain = 0;
  std::string config_path;
};

// Creates a participant on options.domain. The first call for a domain in
// a process creates the domain from config_path; later calls for the same
// domain reuse it (a process has one config per domain: Cyclone rule). The
// domain then lives until the process exits. Returns the participant
// handle, owned by the caller (dds_delete it).
Result<dds_entity_t> CreateParticipant(const DdsOptions& options);

// Topic names. Per-cell request/reply topics (like ROS 2 services) so a
// server only receives its own cell's queries; the cell name is encoded
// injectively into DDS topic-name characters ([A-Za-z0-9_/] only: '_' ->
// "__", any other byte -> "_xx" hex).
std::string QueryTopicName(const std::string& cell);
std::string ReplyTopicName(const std::string& cell);
// Routed replies (reply_router.h): a client's reply reader is in the
// default partition and in RoutedReplyPartition(its id), "ctab.reply."
// and the id as 16 lowercase hex digits; the server's routed writer for
// that client is in the latter only.
inline constexpr const char* kRoutedReplyPrefix = "ctab.reply.";
std::string RoutedReplyPartition(uint64_t client_id);
inline constexpr const char* kTableVersionTopic = "ctab/table_version";
inline constexpr const char* kServerStatusTopic = "ctab/server_status";

// Most queries one client may have in flight (pipelining).
inline constexpr int kMaxInFlight = 256;

// Replies kept per client instance (writer and reader history): more than
// kMaxInFlight, as a client that gives up a query (its deadline passed, or
// the service is lost) sends the next ones at once; a server that falls
// behind answers the backlog in a burst, all of which must reach the
// client (to count late, not lost). The server's query reader holds at
// most kQueryReaderDepth queries, so no client has more replies owed.
inline constexpr int kReplyDepth = 4096;

// Queries the server's reader holds before it drops the oldest: 16 clients'
// full pipelines, and about 50 ms of the server's throughput.
inline constexpr int kQueryReaderDepth = 4096;

// QoS (caller owns the result: dds_delete_qos).
//   Query:   reliable, volatile, writer KEEP_LAST kMaxInFlight, reader
//            KEEP_LAST kQueryReaderDepth (the topic has no key: the newest
//            queries of all clients; a server that falls behind drops the
//            oldest, and their clients hold at their deadlines).
//   Reply:   reliable, volatile (a late or restarted reader never gets
//            replies written before it matched: not other clients', not an
//            earlier incarnation's), KEEP_LAST kReplyDepth per client
//            instance, lifespan 10 s (bounds what a reader that stopped
//            acknowledging keeps in the writer's history).
//   Version: reliable, transient-local, KEEP_LAST 1 per cell; writes may
//            block up to 60 s on a slow reader of a 64 MiB blob. The
//            server's reader (VersionReaderQos) is KEEP_ALL with at most
//            kVersionReaderDepth samples: no sample in its history is
//            replaced by a later one (a flood of junk cannot flush a good
//            version out before it is examined); when it is full, reliable
//            delivery waits until the server has taken one.
//   Status:  reliable, transient-local, KEEP_LAST 1 per (cell, server).
dds_qos_t* QueryWriterQos();
dds_qos_t* QueryReaderQos();
dds_qos_t* ReplyQos();
dds_qos_t* VersionQos();
inline constexpr int kVersionReaderDepth = 4;
dds_qos_t* VersionReaderQos();
dds_qos_t* StatusQos();

// CLOCK_MONOTONIC in nanoseconds (latency measurement) and CLOCK_REALTIME
// in nanoseconds (logs, status).
int64_t MonotonicNs();
int64_t RealtimeNs();

// A random 64-bit id, never 0 (client ids, server ids), from a generator
// seeded per process from random_device, the clocks and the pid.
uint64_t RandomId();

// "dds_create_topic: ... (DDS_RETCODE_...)" from a negative return code.
std::string DdsError(const char* what, dds_return_t rc);

// Copies s into a fixed char[N] field, NUL-terminated. False if it does not fit.
bool CopyBounded(const std::string& s, char* dst, size_t capacity);

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_DDS_ENV_H_
