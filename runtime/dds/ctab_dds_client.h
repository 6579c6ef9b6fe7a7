/* The ctab DDS query client as a C API (C99), for controllers written in C.
 * A thin wrapper over ctab::dds::Client (runtime/dds/client.h): same
 * semantics, one client per thread.
 */
#ifndef CTAB_RUNTIME_DDS_CTAB_DDS_CLIENT_H_
#define CTAB_RUNTIME_DDS_CTAB_DDS_CLIENT_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ctab_dds_client ctab_dds_client;

/* Below the runtime's CTAB_E_* and the service's status codes. */
#define CTAB_DDS_E_TIMEOUT -200 /* no service within ctab_dds_client_wait's timeout */
#define CTAB_DDS_E_DDS -201     /* DDS entity creation or write failed */
#define CTAB_DDS_E_ARG -202     /* bad argument */
/* The answer to a query not answered by its deadline, or asked while the
   service is lost: unknown, so HOLD (never treat it as free). Not an error
   of the call; never sent on the wire. */
#define CTAB_DDS_UNKNOWN -203
/* Real-time mode refused (ctab_dds_client_open_realtime): no privilege for
   SCHED_FIFO or mlockall, or Cyclone's threads of this process not real-time. */
#define CTAB_DDS_E_REALTIME -204

/* config_path may be NULL (Cyclone's defaults / CYCLONEDDS_URI).
   Returns 0 and *out, or a negative code. */
int ctab_dds_client_open(const char *cell, int domain, const char *config_path,
                         ctab_dds_client **out);
/* As ctab_dds_client_open, in real-time mode (runtime/dds/client.h): the
   calling thread (call it on the controller thread, before any other DDS
   use in the process) goes SCHED_FIFO at priority (1..99), all memory is
   locked (mlockall), the thread is pinned to cpu (-1: not pinned), and
   Cyclone's threads, created now, inherit all three. Needs CAP_SYS_NICE
   (or RLIMIT_RTPRIO >= priority) and CAP_IPC_LOCK (or a large enough
   RLIMIT_MEMLOCK). Returns 0, CTAB_DDS_E_ARG (bad priority or cpu),
   CTAB_DDS_E_REALTIME (refused: the thread is left as it was) or
   CTAB_DDS_E_DDS. why (may be NULL, why_size bytes) gets the reason of a
   failure, NUL-terminated, or what was set on success. */
int ctab_dds_client_open_realtime(const char *cell, int domain, const char *config_path,
                                  int priority, int cpu, ctab_dds_client **out, char *why,
                                  size_t why_size);
void ctab_dds_client_close(ctab_dds_client *c);
/* 0 once a server is matched, CTAB_DDS_E_TIMEOUT otherwise (the service
   then counts as lost). */
int ctab_dds_client_wait(ctab_dds_client *c, int timeout_ms);
/* The default deadline of a query (the controller's cycle budget; 1000 us
   unless set) and the number of missed deadlines in a row after which the
   service counts as lost (3 unless set). 0 or CTAB_DDS_E_ARG. */
int ctab_dds_client_set_deadline(ctab_dds_client *c, int deadline_us, int lost_after_misses);
/* Busy-poll: wait for a reply by checking for it for up to spin_us before
   sleeping (0, the default: sleep at once). 0 or CTAB_DDS_E_ARG. */
int ctab_dds_client_set_spin(ctab_dds_client *c, int spin_us);
/* 1 while the service is lost: queries answer CTAB_DDS_UNKNOWN at once,
   until a server answers again (the client goes on sending them and
   resumes by itself). 0 otherwise. */
int ctab_dds_client_lost(const ctab_dds_client *c);
/* As ctab_query / ctab_query_motion (target NULL: point query), answered by
   the server: CTAB_FREE, CTAB_COLLISION, a negative ctab or service code,
   or CTAB_DDS_UNKNOWN (no answer by the deadline, or the service is lost:
   hold). timeout_ms: this call's deadline, or -1 for the client's
   (ctab_dds_client_set_deadline). pairs (may be NULL) gets the
   colliding-pair mask; version (may be NULL) the table version that
   answered. */
int ctab_dds_query(ctab_dds_client *c, const double *tcp, int robots, const double *target,
                   int timeout_ms, uint64_t *pairs, uint64_t *version);
/* What became of the queries (runtime/dds/client.h, reply counts):
   sent (probes not counted), answered in time (a reply before the query's
   deadline), answered late (the first reply came after the call had
   answered CTAB_DDS_UNKNOWN: the controller held, but the service did
   answer; not lost) and unanswered = sent - on_time - late (no reply yet;
   lost once settled). */
typedef struct ctab_dds_reply_counts {
  uint64_t sent;
  uint64_t on_time;
  uint64_t late;
  uint64_t unanswered;
} ctab_dds_reply_counts;
/* The counts so far (unanswered includes replies still on their way).
   0 or CTAB_DDS_E_ARG. */
int ctab_dds_client_reply_counts(const ctab_dds_client *c, ctab_dds_reply_counts *out);
/* Before closing: waits up to grace_ms for the replies still on their way
   (100 ms is ample on loopback), then fills *out; its unanswered are the
   lost replies. The client stays usable. 0, CTAB_DDS_E_ARG or
   CTAB_DDS_E_DDS. */
int ctab_dds_client_settle(ctab_dds_client *c, int grace_ms, ctab_dds_reply_counts *out);

#ifdef __cplusplus
}
#endif

#endif /* CTAB_RUNTIME_DDS_CTAB_DDS_CLIENT_H_ */
