/* A minimal C controller that asks a running `ctab serve` over DDS instead
 * of opening a table: the C API of ctab::dds (<ctab/ctab_dds_client.h>).
 *
 *   controller-dds CELL ROBOTS DOMAIN CONFIG [QUERIES]
 *
 * CONFIG: the Cyclone DDS XML of the server's setup (e.g.
 * configs/dds-client-cyclone.xml for a server on configs/dds-loopback.xml).
 * Input as main.c; output as main.c plus "unknown" for a query not
 * answered within 1 s (hold, never free). */
#include <stdio.h>
#include <stdlib.h>

#include <ctab/ctab.h>
#include <ctab/ctab_dds_client.h>

#define MAX_ROBOTS 8

int main(int argc, char **argv) {
  if (argc < 5 || argc > 6) {
    fprintf(stderr, "usage: %s CELL ROBOTS DOMAIN CONFIG [QUERIES]\n", argv[0]);
    return 2;
  }
  const int robots = atoi(argv[2]);
  if (robots < 1 || robots > MAX_ROBOTS) {
    fprintf(stderr, "ROBOTS must be 1..%d\n", MAX_ROBOTS);
    return 2;
  }
  ctab_dds_client *client = NULL;
  int rc = ctab_dds_client_open(argv[1], atoi(argv[3]), argv[4], &client);
  if (rc != 0) {
    fprintf(stderr, "ctab_dds_client_open: %d\n", rc);
    return 1;
  }
  if (ctab_dds_client_wait(client, 20000) != 0) {
    fprintf(stderr, "no server of cell %s\n", argv[1]);
    ctab_dds_client_close(client);
    return 1;
  }
  FILE *in = argc == 6 ? fopen(argv[5], "r") : stdin;
  if (in == NULL) {
    perror(argv[5]);
    ctab_dds_client_close(client);
    return 1;
  }
  char line[4096];
  double tcp[3 * MAX_ROBOTS];
  int status = 0;
  while (fgets(line, sizeof line, in) != NULL) {
    char *p = line;
    int n = 0;
    while (n < 3 * robots) {
      char *end;
      const double v = strtod(p, &end);
      if (end == p) break;
      tcp[n++] = v;
      p = end;
    }
    if (n == 0 && (line[0] == '#' || line[0] == '\n')) continue;
    if (n != 3 * robots) {
      fprintf(stderr, "expected %d numbers: %s", 3 * robots, line);
      status = 1;
      continue;
    }
    uint64_t pairs = 0;
    rc = ctab_dds_query(client, tcp, robots, NULL, 1000, &pairs, NULL);
    if (rc == CTAB_FREE) {
      printf("free\n");
    } else if (rc == CTAB_COLLISION) {
      printf("collision %llu\n", (unsigned long long)pairs);
    } else if (rc == CTAB_E_OUTSIDE) {
      printf("outside\n");
    } else if (rc == CTAB_DDS_UNKNOWN) {
      printf("unknown\n");
      status = 1;
    } else {
      printf("invalid\n");
    }
  }
  if (in != stdin) fclose(in);
  ctab_dds_client_close(client);
  return status;
}
