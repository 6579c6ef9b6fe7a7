/* Uses ctab.h from C99: opens a golden table, checks the recorded answers,
   errors, the batch call and the motion call. Exit status 0 on success. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ctab/ctab.h"

static int failures = 0;
#define CHECK(cond)                                                   \
  do {                                                                \
    if (!(cond)) {                                                    \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                     \
    }                                                                 \
  } while (0)

int main(void) {
  const char *dir = CTAB_SOURCE_DIR "/tests/runtime/golden/";
  char path[1024];
  ctab_table *t = NULL;
  FILE *in;
  double tcp[9], batch[9 * 600];
  int want[600], got[600];
  uint64_t want_mask[600], got_mask[600], mask;
  int n = 0, i, r, collisions = 0;

  CHECK(ctab_open("/nonexistent.ctab", &t) == CTAB_E_IO);
  CHECK(t == NULL);
  CHECK(strlen(ctab_last_error_detail()) > 0);
  CHECK(strcmp(ctab_strerror(CTAB_E_CHECKSUM), ctab_strerror(CTAB_E_CORRUPT)) != 0);

  snprintf(path, sizeof path, "%sv1_multi.ctab", dir);
  if (ctab_open(path, &t) != 0) {
    fprintf(stderr, "cannot open %s: %s\n", path, ctab_last_error_detail());
    return 1;
  }
  CHECK(ctab_robot_count(t) == 3);
  CHECK(ctab_pair_count(t) == 3);
  CHECK(strcmp(ctab_robot_name(t, 2), "r2") == 0);
  CHECK(ctab_content_hash(t) != 0);

  snprintf(path, sizeof path, "%sv1_multi.answers", dir);
  in = fopen(path, "r");
  if (in == NULL) return 1;
  while (n < 600) {
    unsigned long long m;
    for (i = 0; i < 9; ++i)
      if (fscanf(in, "%lf", &batch[9 * n + i]) != 1) break;
    if (i < 9 || fscanf(in, "%d %llu", &want[n], &m) != 2) break;
    want_mask[n] = m;
    ++n;
  }
  fclose(in);
  CHECK(n == 500);
  for (i = 0; i < n; ++i) {
    r = ctab_query(t, &batch[9 * i], &mask);
    CHECK(r == want[i]);
    CHECK(mask == want_mask[i]);
    /* A motion that does not move is the point query. */
    CHECK(ctab_query_motion(t, &batch[9 * i], &batch[9 * i], &mask) == want[i]);
    CHECK(mask == want_mask[i]);
    collisions += want[i];
  }
  CHECK(collisions > 0 && collisions < n);
  CHECK(ctab_query_batch(t, (size_t)n, batch, got, got_mask) == 0);
  for (i = 0; i < n; ++i) {
    CHECK(got[i] == want[i]);
    CHECK(got_mask[i] == want_mask[i]);
  }

  memcpy(tcp, batch, sizeof tcp);
  tcp[4] = NAN;
  CHECK(ctab_query(t, tcp, &mask) == CTAB_E_INVALID);
  tcp[4] = 1e6;
  CHECK(ctab_query(t, tcp, &mask) == CTAB_E_OUTSIDE);
  CHECK(mask == 0);
  CHECK(ctab_query_motion(t, batch, tcp, NULL) == CTAB_E_OUTSIDE);
  CHECK(ctab_query(NULL, tcp, NULL) == CTAB_E_INVALID);
  ctab_close(t);
  ctab_close(NULL);
  if (failures != 0) fprintf(stderr, "%d failures\n", failures);
  return failures != 0;
}
