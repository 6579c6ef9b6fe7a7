/* A third-party Cyclone DDS client of `ctab serve`, in plain C: written from
 * schemas/ctab_dds.idl (a copy, compiled with idlc at build time) and
 * docs/dds-protocol.md alone; it includes no header of this project.
 *
 *   cyclone_client --domain N --cell NAME --robots R --queries FILE
 *                  --out FILE [--status-out FILE] [--timeout-ms MS]
 *
 * The DDS configuration comes from CYCLONEDDS_URI (configs/dds-client-cyclone.xml)
 * and CTAB_DDS_TAG, as for any Cyclone application. FILE holds one query per
 * line, 3 * R numbers (TCP x y z per robot, config order). --out gets one line
 * per query: "<status> <pairs hex> <table_version> <table_hash hex>". With
 * --status-out the client then reads ctab/server_status and writes the
 * newest sample of its cell once it counts every query sent (or, at the
 * deadline, the newest it saw): "key value" lines. Exit 0 when every query
 * was answered (and a status sample was read), 1 otherwise. */
#include <dds/dds.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ctab_dds.h" /* idlc -Wno-implicit-extensibility ctab_dds.idl */

enum { kMaxQueries = 100000, kDepth = 256 };

/* "ctab/" + escaped cell + "/" + suffix (docs/dds-protocol.md section 2). */
static void topic_name(char *out, size_t cap, const char *cell, const char *suffix) {
  static const char hex[] = "0123456789abcdef";
  size_t n = (size_t)snprintf(out, cap, "ctab/");
  for (const unsigned char *c = (const unsigned char *)cell; *c && n + 4 < cap; ++c) {
    if ((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9')) {
      out[n++] = (char)*c;
    } else if (*c == '_') {
      out[n++] = '_';
      out[n++] = '_';
    } else {
      out[n++] = '_';
      out[n++] = hex[*c >> 4];
      out[n++] = hex[*c & 15];
    }
  }
  snprintf(out + n, cap - n, "/%s", suffix);
}

static uint64_t random_id(void) {
  uint64_t v = 0;
  FILE *f = fopen("/dev/urandom", "rb");
  while (f != NULL && v == 0) {
    if (fread(&v, sizeof v, 1, f) != 1) break;
  }
  if (f != NULL) fclose(f);
  if (v == 0) v = (uint64_t)dds_time() | 1u;
  return v;
}

/* Writes q and waits up to timeout for the reply with its client_id and
 * seq; 0 and *out, or -1. Other clients' replies and other seqs are dropped. */
static int ask(dds_entity_t wr, dds_entity_t rd, dds_entity_t ws, const ctab_dds_Query *q,
               ctab_dds_Reply *out, dds_duration_t timeout) {
  if (dds_write(wr, q) != DDS_RETCODE_OK) return -1;
  const dds_time_t deadline = dds_time() + timeout;
  for (;;) {
    ctab_dds_Reply r[16];
    void *ptrs[16];
    dds_sample_info_t info[16];
    for (int i = 0; i < 16; ++i) ptrs[i] = &r[i];
    const int n = dds_take(rd, ptrs, info, 16, 16);
    int found = 0;
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data || r[i].client_id != q->client_id || r[i].seq != q->seq) continue;
      if (!found) *out = r[i];
      found = 1;
    }
    if (found) return 0;
    if (n > 0) continue;
    const dds_time_t now = dds_time();
    if (now >= deadline) return -1;
    dds_waitset_wait(ws, NULL, 0, deadline - now);
  }
}

static int wait_matched(dds_entity_t wr, dds_entity_t rd, dds_duration_t timeout) {
  const dds_time_t deadline = dds_time() + timeout;
  while (dds_time() < deadline) {
    dds_publication_matched_status_t pm;
    dds_subscription_matched_status_t sm;
    if (dds_get_publication_matched_status(wr, &pm) == DDS_RETCODE_OK &&
        dds_get_subscription_matched_status(rd, &sm) == DDS_RETCODE_OK &&
        pm.current_count > 0 && sm.current_count > 0) {
      return 0;
    }
    dds_sleepfor(DDS_MSECS(5));
  }
  return -1;
}

/* Reads one query line of 3 * robots numbers into tcp; 1 read, 0 end, -1 bad. */
static int read_query(FILE *in, int robots, double *tcp) {
  char line[4096];
  if (fgets(line, sizeof line, in) == NULL) return 0;
  char *p = line;
  for (int i = 0; i < 3 * robots; ++i) {
    char *end = NULL;
    tcp[i] = strtod(p, &end);
    if (end == p) return -1;
    p = end;
  }
  return 1;
}

static void write_status(FILE *f, const ctab_dds_ServerStatus *s) {
  fprintf(f, "cell %s\nserver_id %llx\nhas_table %d\nlive_version %llu\nlive_hash %llx\n", s->cell,
          (unsigned long long)s->server_id, s->has_table ? 1 : 0,
          (unsigned long long)s->live_version, (unsigned long long)s->live_hash);
  fprintf(f, "versions_accepted %llu\nversions_rejected %llu\nqueries %llu\nquery_errors %llu\n",
          (unsigned long long)s->versions_accepted, (unsigned long long)s->versions_rejected,
          (unsigned long long)s->queries, (unsigned long long)s->query_errors);
  fprintf(f, "queries_refused %llu\nclients %llu\nlast_rejection %s\n",
          (unsigned long long)s->queries_refused, (unsigned long long)s->clients,
          s->last_rejection);
  /* The live table's layout: robots, their workspaces, the pairs (bit k of
   * Reply.pairs). Counts beyond the arrays are reported, not followed. */
  const unsigned robots = s->robot_count, pairs = s->pair_count;
  fprintf(f, "robot_count %u\npair_count %u\n", robots, pairs);
  if (robots > ctab_dds_kMaxRobots || pairs > ctab_dds_kMaxPairs) return;
  fprintf(f, "robots");
  for (unsigned r = 0; r < robots; ++r) fprintf(f, " %.*s", 64, s->robot_names[r].name);
  fprintf(f, "\n");
  for (unsigned r = 0; r < robots; ++r) {
    fprintf(f, "workspace %u", r);
    for (int a = 0; a < 3; ++a) {
      fprintf(f, " %.17g %.17g", s->workspace_min[3 * r + a], s->workspace_max[3 * r + a]);
    }
    fprintf(f, "\n");
  }
  fprintf(f, "pairs");
  for (unsigned k = 0; k < pairs; ++k) {
    const unsigned a = s->pair_robot_a[k], b = s->pair_robot_b[k];
    if (a < robots && b < robots) {
      fprintf(f, " %.*s-%.*s", 64, s->robot_names[a].name, 64, s->robot_names[b].name);
    } else {
      fprintf(f, " bad-index-%u-%u", a, b);
    }
  }
  fprintf(f, "\n");
}

/* Takes status samples of `cell` until one counts at least `queries`
 * answers or the deadline passes; 0 and *out (the newest seen), or -1. */
static int read_status(dds_entity_t rd, dds_entity_t ws, const char *cell, uint64_t queries,
                       ctab_dds_ServerStatus *out, dds_duration_t timeout) {
  const dds_time_t deadline = dds_time() + timeout;
  int seen = 0;
  for (;;) {
    ctab_dds_ServerStatus s[4];
    void *ptrs[4];
    dds_sample_info_t info[4];
    for (int i = 0; i < 4; ++i) ptrs[i] = &s[i];
    const int n = dds_take(rd, ptrs, info, 4, 4);
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data || strcmp(s[i].cell, cell) != 0) continue;
      *out = s[i];
      seen = 1;
    }
    if (seen && out->queries >= queries) return 0;
    if (n > 0) continue;
    const dds_time_t now = dds_time();
    if (now >= deadline) return seen ? 0 : -1;
    dds_waitset_wait(ws, NULL, 0, deadline - now);
  }
}

int main(int argc, char **argv) {
  int domain = -1, robots = 0, timeout_ms = 2000;
  const char *cell = NULL, *queries_path = NULL, *out_path = NULL, *status_path = NULL;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (strcmp(argv[i], "--domain") == 0) domain = atoi(argv[i + 1]);
    else if (strcmp(argv[i], "--cell") == 0) cell = argv[i + 1];
    else if (strcmp(argv[i], "--robots") == 0) robots = atoi(argv[i + 1]);
    else if (strcmp(argv[i], "--queries") == 0) queries_path = argv[i + 1];
    else if (strcmp(argv[i], "--out") == 0) out_path = argv[i + 1];
    else if (strcmp(argv[i], "--status-out") == 0) status_path = argv[i + 1];
    else if (strcmp(argv[i], "--timeout-ms") == 0) timeout_ms = atoi(argv[i + 1]);
    else {
      fprintf(stderr, "cyclone_client: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  if (domain < 0 || cell == NULL || strlen(cell) > ctab_dds_kMaxCellName || robots < 1 ||
      robots > (int)ctab_dds_kMaxRobots || queries_path == NULL || out_path == NULL ||
      timeout_ms < 1) {
    fprintf(stderr,
            "usage: cyclone_client --domain N --cell NAME --robots R --queries FILE --out FILE "
            "[--status-out FILE] [--timeout-ms MS]\n");
    return 2;
  }
  FILE *in = fopen(queries_path, "r");
  FILE *out = fopen(out_path, "w");
  if (in == NULL || out == NULL) {
    fprintf(stderr, "cyclone_client: cannot open %s or %s: %s\n", queries_path, out_path,
            strerror(errno));
    return 1;
  }

  char qname[256], rname[256];
  topic_name(qname, sizeof qname, cell, "query");
  topic_name(rname, sizeof rname, cell, "reply");
  const dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (pp < 0) {
    fprintf(stderr, "cyclone_client: dds_create_participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  const dds_entity_t qt = dds_create_topic(pp, &ctab_dds_Query_desc, qname, NULL, NULL);
  const dds_entity_t rt = dds_create_topic(pp, &ctab_dds_Reply_desc, rname, NULL, NULL);
  const dds_entity_t st =
      dds_create_topic(pp, &ctab_dds_ServerStatus_desc, "ctab/server_status", NULL, NULL);

  /* QoS of docs/dds-protocol.md section 4. */
  dds_qos_t *qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, kDepth);
  /* Volatile query writer and reply reader: a reply written before our
   * reader matched is lost, which the probes below cover. */
  const dds_entity_t wr = dds_create_writer(pp, qt, qos, NULL);
  const dds_entity_t rd = dds_create_reader(pp, rt, qos, NULL);
  /* The status topic is transient-local: the current sample at once. */
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t srd = dds_create_reader(pp, st, qos, NULL);
  dds_delete_qos(qos);
  if (qt < 0 || rt < 0 || st < 0 || wr < 0 || rd < 0 || srd < 0) {
    fprintf(stderr, "cyclone_client: creating topics, writer or readers failed\n");
    dds_delete(pp);
    return 1;
  }
  const dds_entity_t ws = dds_create_waitset(pp);
  dds_waitset_attach(ws, dds_create_readcondition(rd, DDS_ANY_STATE), 0);
  const dds_entity_t sws = dds_create_waitset(pp);
  dds_waitset_attach(sws, dds_create_readcondition(srd, DDS_ANY_STATE), 0);

  ctab_dds_Query q;
  memset(&q, 0, sizeof q);
  q.client_id = random_id();
  memcpy(q.cell, cell, strlen(cell) + 1);
  ctab_dds_Reply r;
  int rc = 1;
  if (wait_matched(wr, rd, DDS_SECS(20)) != 0) {
    fprintf(stderr, "cyclone_client: no server matched %s within 20 s\n", qname);
    goto done;
  }
  /* Probes (robot_count 0) until one is answered: both directions matched. */
  for (int tries = 0;; ++tries) {
    if (tries == 100) {
      fprintf(stderr, "cyclone_client: no probe answered\n");
      goto done;
    }
    q.seq++;
    if (ask(wr, rd, ws, &q, &r, DDS_MSECS(100)) == 0 && r.status == ctab_dds_kStatusProbe) break;
  }

  uint64_t sent = 0;
  for (;;) {
    double tcp[3 * ctab_dds_kMaxRobots];
    const int got = read_query(in, robots, tcp);
    if (got == 0) break;
    if (got < 0 || sent == kMaxQueries) {
      fprintf(stderr, "cyclone_client: bad query line %llu\n", (unsigned long long)sent + 1);
      goto done;
    }
    memset(q.tcp, 0, sizeof q.tcp);
    memcpy(q.tcp, tcp, sizeof(double) * 3 * (size_t)robots);
    q.robot_count = (uint16_t)robots;
    q.has_target = false;
    q.seq++;
    if (ask(wr, rd, ws, &q, &r, DDS_MSECS(timeout_ms)) != 0) {
      fprintf(stderr, "cyclone_client: query %llu (seq %llu) not answered within %d ms\n",
              (unsigned long long)sent + 1, (unsigned long long)q.seq, timeout_ms);
      goto done;
    }
    fprintf(out, "%d %llx %llu %llx\n", (int)r.status, (unsigned long long)r.pairs,
            (unsigned long long)r.table_version, (unsigned long long)r.table_hash);
    ++sent;
  }
  fprintf(stderr, "cyclone_client: %llu queries answered\n", (unsigned long long)sent);
  rc = 0;
  if (status_path != NULL) {
    ctab_dds_ServerStatus s;
    FILE *sf = NULL;
    if (read_status(srd, sws, cell, sent, &s, DDS_SECS(15)) != 0) {
      fprintf(stderr, "cyclone_client: no status sample of %s on ctab/server_status\n", cell);
      rc = 1;
    } else if ((sf = fopen(status_path, "w")) == NULL) {
      fprintf(stderr, "cyclone_client: cannot write %s\n", status_path);
      rc = 1;
    } else {
      write_status(sf, &s);
      if (fclose(sf) != 0) rc = 1;
    }
  }
done:
  dds_delete(pp);
  fclose(in);
  if (fclose(out) != 0) rc = 1;
  return rc;
}
