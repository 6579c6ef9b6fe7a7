/* ctab: collision tables for packaging robots. The runtime C API (C99).
 *
 * A table is opened once (the file is mapped and fully verified), then
 * queried any number of times from any number of threads. Queries allocate
 * nothing, lock nothing and never fail on a verified table except on bad
 * input (a TCP outside its workspace, NaN or inf).
 *
 * Ownership: ctab_open returns a table the caller owns and releases with
 * ctab_close. Strings returned by ctab_* accessors live as long as the table.
 */
#ifndef CTAB_CTAB_H_
#define CTAB_CTAB_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ctab_table ctab_table;

/* Query answers. */
#define CTAB_FREE 0
#define CTAB_COLLISION 1

/* Errors (negative). ctab_strerror gives a message for each. */
#define CTAB_E_OUTSIDE -1     /* a TCP lies outside its workspace box */
#define CTAB_E_INVALID -2     /* bad argument: NULL pointer, NaN or inf */
#define CTAB_E_IO -3          /* the file could not be opened or read */
#define CTAB_E_FORMAT -4      /* not a ctab table (magic, size) */
#define CTAB_E_VERSION -5     /* unsupported format version */
#define CTAB_E_FEATURE -6     /* requires a feature this runtime lacks */
#define CTAB_E_CHECKSUM -7    /* a section checksum does not match */
#define CTAB_E_CORRUPT -8     /* inconsistent content (bounds, order, ids) */
#define CTAB_E_NOMEM -9       /* out of memory */
#define CTAB_E_RANGE -10      /* index out of range (accessors) */

int ctab_open(const char *path, ctab_table **out); /* 0 or a negative error */
/* Opens a table from memory (copied). Same checks as ctab_open. */
int ctab_open_memory(const void *data, size_t size, ctab_table **out);
void ctab_close(ctab_table *t);
const char *ctab_strerror(int err);
/* After a failed open: a longer message naming what failed (thread-local). */
const char *ctab_last_error_detail(void);

int ctab_robot_count(const ctab_table *t);
int ctab_pair_count(const ctab_table *t);
const char *ctab_cell_name(const ctab_table *t);
const char *ctab_robot_name(const ctab_table *t, int robot);
/* Robot indices of pair k (config order). 0 or CTAB_E_RANGE. */
int ctab_pair_robots(const ctab_table *t, int pair, int *robot_a, int *robot_b);
/* 64-bit content hash of the table (excludes the build time). */
uint64_t ctab_content_hash(const ctab_table *t);
/* ConfigHash of the cell config the table was built from. */
uint64_t ctab_config_hash(const ctab_table *t);
/* Robot r's TCP workspace box (base frame, metres): 3 doubles each; either
   pointer may be NULL. 0, CTAB_E_RANGE or CTAB_E_INVALID. */
int ctab_robot_workspace(const ctab_table *t, int robot, double *min_xyz, double *max_xyz);
/* Cells per robot axis x, y, z. 0 or CTAB_E_INVALID. */
int ctab_grid(const ctab_table *t, uint32_t *cells_xyz);

/* tcp: 3 doubles per robot, config order, each in its own base frame.
   Returns CTAB_FREE (0), CTAB_COLLISION (1) or a negative error
   (CTAB_E_OUTSIDE, CTAB_E_INVALID, ...). If pairs is not NULL, bit k is set
   for each colliding pair k (pair order as in ctab info). Thread-safe. */
int ctab_query(const ctab_table *t, const double *tcp, uint64_t *pairs);

/* Conservative over the straight-line motion of every TCP from `from` to
   `to` (all robots move at once, linearly in their own frames): CTAB_FREE
   only if no cell the motion passes through is colliding. On a
   three-valued table a pair's boundary cells on the way are decided with
   the exact model by conservative advancement (docs/cell-model.md 6.5):
   CTAB_FREE only if the pair is proven apart all along; bounded work (a
   motion needing more steps answers CTAB_COLLISION). Thread-safe. */
int ctab_query_motion(const ctab_table *t, const double *from, const double *to,
                      uint64_t *pairs);

/* n queries: tcp holds n * 3 * robots doubles; results[i] gets what
   ctab_query would return for query i; pairs (may be NULL) gets n masks.
   Returns 0, or CTAB_E_INVALID on NULL arguments. */
int ctab_query_batch(const ctab_table *t, size_t n, const double *tcp, int *results,
                     uint64_t *pairs);

#ifdef __cplusplus
}
#endif

#endif /* CTAB_CTAB_H_ */
