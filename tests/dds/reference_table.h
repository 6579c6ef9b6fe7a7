// A table opened in this process from its bytes, to compare the service's
// answers with (tests only).
#ifndef CTAB_TESTS_DDS_REFERENCE_TABLE_H_
#define CTAB_TESTS_DDS_REFERENCE_TABLE_H_

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "ctab/ctab.h"

namespace ctab::dds::testing {

class Reference {
 public:
  explicit Reference(const std::string& bytes) {
    EXPECT_EQ(ctab_open_memory(bytes.data(), bytes.size(), &t_), 0);
  }
  ~Reference() { ctab_close(t_); }
  Reference(const Reference&) = delete;
  Reference& operator=(const Reference&) = delete;

  // ctab_query, or ctab_query_motion to `target` if it is not null; *pairs
  // is 0 unless the answer is CTAB_COLLISION.
  int Query(const double* tcp, const double* target, uint64_t* pairs) const {
    *pairs = 0;
    const int s = target ? ctab_query_motion(t_, tcp, target, pairs) : ctab_query(t_, tcp, pairs);
    if (s != CTAB_COLLISION) *pairs = 0;
    return s;
  }
  int Query(const double* tcp, uint64_t* pairs) const { return Query(tcp, nullptr, pairs); }
  uint64_t hash() const { return ctab_content_hash(t_); }
  uint64_t config_hash() const { return ctab_config_hash(t_); }

 private:
  ctab_table* t_ = nullptr;
};

}  // namespace ctab::dds::testing

#endif  // CTAB_TESTS_DDS_REFERENCE_TABLE_H_
