// ctab.hpp: header-only C++ RAII wrapper over the C API of ctab.h.
//
//   ctab::Table table;
//   ctab::OpenError err;
//   if (!ctab::Table::Open("cell.ctab", &table, &err)) { log(err.message); }
//   ctab::Answer a = table.Query(tcp);           // a.result, a.pairs
//   if (a.result == ctab::QueryResult::kCollision) ...
//
// Table is move-only and owns its ctab_table. Query, MotionQuery and
// QueryBatch are const, noexcept, allocate nothing and may be called from
// any number of threads on one Table.
#ifndef CTAB_CTAB_HPP_
#define CTAB_CTAB_HPP_

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <utility>

#include "ctab/ctab.h"

namespace ctab {

enum class QueryResult : int {
  kFree = CTAB_FREE,
  kCollision = CTAB_COLLISION,
  kOutside = CTAB_E_OUTSIDE,
  kInvalid = CTAB_E_INVALID,
};

struct Answer {
  QueryResult result = QueryResult::kInvalid;
  uint64_t pairs = 0;  // bit k: pair k collides
  bool collision() const { return result == QueryResult::kCollision; }
};

struct OpenError {
  int code = 0;         // CTAB_E_*
  std::string message;  // ctab_strerror + ctab_last_error_detail
};

class Table {
 public:
  Table() = default;
  ~Table() { ctab_close(t_); }
  Table(Table&& o) noexcept : t_(std::exchange(o.t_, nullptr)) {}
  Table& operator=(Table&& o) noexcept {
    if (this != &o) {
      ctab_close(t_);
      t_ = std::exchange(o.t_, nullptr);
    }
    return *this;
  }
  Table(const Table&) = delete;
  Table& operator=(const Table&) = delete;

  // Opens and verifies `path`. On failure *out is unchanged, *error (if
  // given) gets the code and message, and false is returned.
  static bool Open(const std::string& path, Table* out, OpenError* error = nullptr) {
    ctab_table* t = nullptr;
    const int rc = ctab_open(path.c_str(), &t);  // before reading t
    return Finish(rc, t, out, error);
  }
  static bool OpenMemory(const void* data, size_t size, Table* out, OpenError* error = nullptr) {
    ctab_table* t = nullptr;
    const int rc = ctab_open_memory(data, size, &t);
    return Finish(rc, t, out, error);
  }

  bool is_open() const { return t_ != nullptr; }
  const ctab_table* get() const { return t_; }
  int robot_count() const { return t_ ? ctab_robot_count(t_) : 0; }
  int pair_count() const { return t_ ? ctab_pair_count(t_) : 0; }
  std::string cell_name() const { return t_ ? ctab_cell_name(t_) : ""; }
  std::string robot_name(int r) const {
    const char* n = t_ ? ctab_robot_name(t_, r) : nullptr;
    return n ? n : "";
  }
  uint64_t content_hash() const { return t_ ? ctab_content_hash(t_) : 0; }

  // tcp: 3 * robot_count() doubles (config order, base frames).
  Answer Query(const double* tcp) const noexcept {
    Answer a;
    a.result = static_cast<QueryResult>(ctab_query(t_, tcp, &a.pairs));
    return a;
  }
  Answer MotionQuery(const double* from, const double* to) const noexcept {
    Answer a;
    a.result = static_cast<QueryResult>(ctab_query_motion(t_, from, to, &a.pairs));
    return a;
  }
  // tcp holds n * 3 * robot_count() doubles; results (and pairs, if not
  // empty) hold n entries each. False on mismatched sizes or NULL table.
  bool QueryBatch(std::span<const double> tcp, std::span<int> results,
                  std::span<uint64_t> pairs = {}) const noexcept {
    const size_t n = results.size();
    const size_t stride = 3 * static_cast<size_t>(robot_count());
    if (stride == 0 || tcp.size() != n * stride || (!pairs.empty() && pairs.size() != n)) {
      return false;
    }
    return ctab_query_batch(t_, n, tcp.data(), results.data(),
                            pairs.empty() ? nullptr : pairs.data()) == 0;
  }

 private:
  static bool Finish(int rc, ctab_table* t, Table* out, OpenError* error) {
    if (rc != 0) {
      if (error != nullptr) {
        error->code = rc;
        error->message = std::string(ctab_strerror(rc)) + ": " + ctab_last_error_detail();
      }
      return false;
    }
    *out = Table();
    out->t_ = t;
    return true;
  }
  ctab_table* t_ = nullptr;
};

}  // namespace ctab

#endif  // CTAB_CTAB_HPP_
