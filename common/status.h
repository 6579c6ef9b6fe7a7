// Status and Result<T>: the error type of every path that can fail on input
// (config load, table open, shard merge). Queries do not use it: they are
// noexcept and return small enums.
//
// A Status is either OK or carries a code and a human-readable message that
// names what failed (a file, a line, a key path). Cheap to move; copying an
// error copies its message.
#ifndef CTAB_COMMON_STATUS_H_
#define CTAB_COMMON_STATUS_H_

#include <cassert>
#include <optional>
#include <string>
#include <utility>

namespace ctab {

enum class StatusCode : int {
  kOk = 0,
  kInvalidArgument = 1,  // bad input: config, command line, query
  kNotFound = 2,         // a file or a name that does not exist
  kIoError = 3,          // read, write, rename, mmap failed
  kCorrupt = 4,          // a file that fails its checks (magic, checksum, bounds)
  kUnsupported = 5,      // a valid file using a version or feature we do not have
  kMismatch = 6,         // inputs that do not belong together (foreign shard)
  kCancelled = 7,        // interrupted by the user (Ctrl-C)
  kInternal = 8,         // a bug: an invariant failed
};

const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  // OK
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
  static Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
  static Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
  static Status Corrupt(std::string m) { return {StatusCode::kCorrupt, std::move(m)}; }
  static Status Unsupported(std::string m) { return {StatusCode::kUnsupported, std::move(m)}; }
  static Status Mismatch(std::string m) { return {StatusCode::kMismatch, std::move(m)}; }
  static Status Cancelled(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }
  static Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "corrupt: table.ctab: section 2 checksum mismatch"
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

// A value or an error. REQUIRES: value() only when ok().
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  Result(Status status) : status_(std::move(status)) {  // NOLINT
    assert(!status_.ok() && "Result constructed from an OK status without a value");
  }

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  T& value() & {
    assert(ok());
    return *value_;
  }
  const T& value() const& {
    assert(ok());
    return *value_;
  }
  T&& value() && {
    assert(ok());
    return std::move(*value_);
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() { return value(); }
  const T& operator*() const { return value(); }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace ctab

// Returns early from the enclosing function if `expr` (a Status) is an error.
#define CTAB_RETURN_IF_ERROR(expr)            \
  do {                                        \
    ::ctab::Status ctab_status_ = (expr);     \
    if (!ctab_status_.ok()) return ctab_status_; \
  } while (0)

#endif  // CTAB_COMMON_STATUS_H_
