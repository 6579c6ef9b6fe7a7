// The C API of runtime/include/ctab/ctab.h over ctab::rt::Table. No
// exception leaves this file: open catches everything, queries are noexcept.
#include <memory>
#include <new>
#include <string>

#include "ctab/ctab.h"
#include "runtime/src/table.h"

// The query function and a copy of its FastPair sit in the handle itself,
// so ctab_query computes the kernel's argument (&fast) instead of loading
// it through impl: two dependent loads fewer on every query's path.
struct ctab_table {
  ctab::rt::QueryFn query;
  ctab::rt::FastPair fast;  // a copy of impl's (its pointers point into impl)
  std::unique_ptr<ctab::rt::Table> impl;
};

namespace {

// Per thread, so concurrent opens do not clobber each other's messages.
thread_local std::string g_last_error;

int OpenWith(ctab_table** out, std::string* detail,
             int (*open)(const void*, const void*, std::unique_ptr<ctab::rt::Table>*, std::string*),
             const void* a, const void* b) {
  if (out == nullptr) {
    *detail = "NULL output pointer";
    return CTAB_E_INVALID;
  }
  *out = nullptr;
  try {
    std::unique_ptr<ctab::rt::Table> t;
    int rc = open(a, b, &t, detail);
    if (rc != 0) return rc;
    ctab_table* h = new ctab_table{t->query_fn(), t->fast_pair(), nullptr};
    h->impl = std::move(t);
    *out = h;
    return 0;
  } catch (const std::bad_alloc&) {
    *detail = "out of memory";
    return CTAB_E_NOMEM;
  } catch (...) {
    *detail = "internal error while opening";
    return CTAB_E_CORRUPT;
  }
}

}  // namespace

extern "C" {

int ctab_open(const char* path, ctab_table** out) {
  std::string detail;
  int rc;
  if (path == nullptr) {
    detail = "NULL path";
    rc = CTAB_E_INVALID;
  } else {
    rc = OpenWith(
        out, &detail,
        [](const void* p, const void*, std::unique_ptr<ctab::rt::Table>* t, std::string* d) {
          return ctab::rt::Table::OpenFile(static_cast<const char*>(p), t, d);
        },
        path, nullptr);
  }
  g_last_error = rc == 0 ? std::string() : detail;
  return rc;
}

int ctab_open_memory(const void* data, size_t size, ctab_table** out) {
  std::string detail;
  int rc;
  if (data == nullptr && size > 0) {
    detail = "NULL data";
    rc = CTAB_E_INVALID;
  } else {
    static const unsigned char kEmpty = 0;
    const size_t sz = size;
    rc = OpenWith(
        out, &detail,
        [](const void* p, const void* s, std::unique_ptr<ctab::rt::Table>* t, std::string* d) {
          return ctab::rt::Table::OpenMemory(p, *static_cast<const size_t*>(s), t, d);
        },
        data != nullptr ? data : &kEmpty, &sz);
  }
  g_last_error = rc == 0 ? std::string() : detail;
  return rc;
}

void ctab_close(ctab_table* t) { delete t; }

const char* ctab_strerror(int err) {
  switch (err) {
    case CTAB_FREE: return "free";
    case CTAB_COLLISION: return "collision";
    case CTAB_E_OUTSIDE: return "a TCP lies outside its workspace box";
    case CTAB_E_INVALID: return "invalid argument (NULL pointer, NaN or inf)";
    case CTAB_E_IO: return "the table file could not be opened or read";
    case CTAB_E_FORMAT: return "not a ctab table (bad magic or size)";
    case CTAB_E_VERSION: return "unsupported table format version";
    case CTAB_E_FEATURE: return "the table requires a feature this runtime lacks";
    case CTAB_E_CHECKSUM: return "a table checksum does not match";
    case CTAB_E_CORRUPT: return "the table's content is inconsistent";
    case CTAB_E_NOMEM: return "out of memory";
    case CTAB_E_RANGE: return "index out of range";
    default: return "unknown ctab error";
  }
}

const char* ctab_last_error_detail(void) { return g_last_error.c_str(); }

int ctab_robot_count(const ctab_table* t) { return t ? t->impl->robot_count() : CTAB_E_INVALID; }
int ctab_pair_count(const ctab_table* t) { return t ? t->impl->pair_count() : CTAB_E_INVALID; }

const char* ctab_cell_name(const ctab_table* t) {
  return t ? t->impl->view().cell.c_str() : nullptr;
}

const char* ctab_robot_name(const ctab_table* t, int robot) {
  if (t == nullptr || robot < 0 || robot >= t->impl->robot_count()) return nullptr;
  return t->impl->view().robots[robot].name.c_str();
}

int ctab_pair_robots(const ctab_table* t, int pair, int* robot_a, int* robot_b) {
  if (t == nullptr) return CTAB_E_INVALID;
  if (pair < 0 || pair >= t->impl->pair_count()) return CTAB_E_RANGE;
  const auto& p = t->impl->view().pairs[pair];
  if (robot_a != nullptr) *robot_a = static_cast<int>(p.robot_a);
  if (robot_b != nullptr) *robot_b = static_cast<int>(p.robot_b);
  return 0;
}

uint64_t ctab_content_hash(const ctab_table* t) { return t ? t->impl->view().content_hash : 0; }

uint64_t ctab_config_hash(const ctab_table* t) { return t ? t->impl->view().config_hash : 0; }

int ctab_robot_workspace(const ctab_table* t, int robot, double* min_xyz, double* max_xyz) {
  if (t == nullptr) return CTAB_E_INVALID;
  if (robot < 0 || robot >= t->impl->robot_count()) return CTAB_E_RANGE;
  const auto& r = t->impl->view().robots[robot];
  for (int i = 0; i < 3; ++i) {
    if (min_xyz != nullptr) min_xyz[i] = r.workspace_min[i];
    if (max_xyz != nullptr) max_xyz[i] = r.workspace_max[i];
  }
  return 0;
}

int ctab_grid(const ctab_table* t, uint32_t* cells_xyz) {
  if (t == nullptr || cells_xyz == nullptr) return CTAB_E_INVALID;
  for (int i = 0; i < 3; ++i) cells_xyz[i] = t->impl->view().grid[i];
  return 0;
}

int ctab_query(const ctab_table* t, const double* tcp, uint64_t* pairs) {
  if (t == nullptr) {
    if (pairs != nullptr) *pairs = 0;
    return CTAB_E_INVALID;
  }
  return t->query(&t->fast, tcp, pairs);
}

int ctab_query_motion(const ctab_table* t, const double* from, const double* to,
                      uint64_t* pairs) {
  if (t == nullptr) {
    if (pairs != nullptr) *pairs = 0;
    return CTAB_E_INVALID;
  }
  return t->impl->QueryMotion(from, to, pairs);
}

int ctab_query_batch(const ctab_table* t, size_t n, const double* tcp, int* results,
                     uint64_t* pairs) {
  if (t == nullptr) return CTAB_E_INVALID;
  return t->impl->QueryBatch(n, tcp, results, pairs);
}

}  // extern "C"
