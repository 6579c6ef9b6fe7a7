/* A minimal C controller: opens a table with the C API, answers the queries
 * read from a file or stdin, closes the table.
 *
 *   controller-c TABLE [QUERIES]
 *
 * QUERIES: one query a line, 3 numbers per robot (each TCP in its robot's
 * base frame, config order); blank lines and lines starting with '#' are
 * skipped. Prints one answer a line: "free", "collision MASK" (bit k: pair k
 * collides), "outside" or "invalid". */
#include <stdio.h>
#include <stdlib.h>

#include <ctab/ctab.h>

#define MAX_ROBOTS 64

int main(int argc, char **argv) {
  if (argc < 2 || argc > 3) {
    fprintf(stderr, "usage: %s TABLE [QUERIES]\n", argv[0]);
    return 2;
  }
  ctab_table *table = NULL;
  int rc = ctab_open(argv[1], &table);
  if (rc != 0) {
    fprintf(stderr, "%s: %s: %s\n", argv[1], ctab_strerror(rc), ctab_last_error_detail());
    return 1;
  }
  const int robots = ctab_robot_count(table);
  fprintf(stderr, "cell %s: %d robots, %d pairs\n", ctab_cell_name(table), robots,
          ctab_pair_count(table));
  if (robots > MAX_ROBOTS) {
    fprintf(stderr, "more than %d robots\n", MAX_ROBOTS);
    ctab_close(table);
    return 1;
  }

  FILE *in = argc == 3 ? fopen(argv[2], "r") : stdin;
  if (in == NULL) {
    perror(argv[2]);
    ctab_close(table);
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
    rc = ctab_query(table, tcp, &pairs);
    if (rc == CTAB_FREE) {
      printf("free\n");
    } else if (rc == CTAB_COLLISION) {
      printf("collision %llu\n", (unsigned long long)pairs);
    } else if (rc == CTAB_E_OUTSIDE) {
      printf("outside\n");
    } else {
      printf("invalid\n");
    }
  }
  if (in != stdin) fclose(in);
  ctab_close(table);
  return status;
}
