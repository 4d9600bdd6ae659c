// Status and Result<T>: how errors cross module and I/O boundaries (DESIGN.md section 5).
// A message names the file or device and the problem, e.g. "data.h5: dataset 'H': expected rank 3, got 2".
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace umbra {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // a parameter or option out of range
  kNotFound,         // a file, device or field that does not exist
  kIoError,          // the OS refused a read or write
  kFormatError,      // a file's content is malformed, truncated or of the wrong type
  kDeviceError,      // a device replied with an error or garbage
  kTimeout,          // a device did not answer in time
  kUnimplemented,    // a valid request this build cannot serve
  kInternal,         // an invariant was broken (a bug)
};

const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "format error: data.h5: dataset 'H': ..." ; "ok" when ok.
  std::string ToString() const;

  // A copy of this status whose message is prefixed with `context` ("reading plan.json: ...").
  Status WithContext(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

Status InvalidArgumentError(std::string message);
Status NotFoundError(std::string message);
Status IoError(std::string message);
Status FormatError(std::string message);
Status DeviceError(std::string message);
Status TimeoutError(std::string message);
Status UnimplementedError(std::string message);
Status InternalError(std::string message);

// "FILE: field 'FIELD': PROBLEM": the standard shape of a bad-input message.
Status FieldError(const std::string& file, const std::string& field, const std::string& problem);

// Either a value or the Status that explains why there is none.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}        // NOLINT: implicit by design
  Result(Status status) : data_(std::move(status)) {  // NOLINT
    assert(!std::get<Status>(data_).ok() && "Result constructed from an OK status");
  }

  bool ok() const { return std::holds_alternative<T>(data_); }
  const Status& status() const {
    static const Status kOk;
    return ok() ? kOk : std::get<Status>(data_);
  }
  T& value() & { return std::get<T>(data_); }
  const T& value() const& { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Status> data_;
};

}  // namespace umbra

#define UMBRA_STATUS_CONCAT_INNER(a, b) a##b
#define UMBRA_STATUS_CONCAT(a, b) UMBRA_STATUS_CONCAT_INNER(a, b)

// Returns the Status from the enclosing function when `expr` is not OK.
#define UMBRA_RETURN_IF_ERROR(expr)                \
  do {                                             \
    ::umbra::Status umbra_status_ = (expr);        \
    if (!umbra_status_.ok()) return umbra_status_; \
  } while (0)

// `UMBRA_ASSIGN_OR_RETURN(auto x, ReadThing());` binds the value or returns the error.
#define UMBRA_ASSIGN_OR_RETURN(lhs, expr) \
  UMBRA_ASSIGN_OR_RETURN_IMPL(UMBRA_STATUS_CONCAT(umbra_result_, __LINE__), lhs, expr)
#define UMBRA_ASSIGN_OR_RETURN_IMPL(result, lhs, expr) \
  auto result = (expr);                                \
  if (!result.ok()) return result.status();            \
  lhs = std::move(result).value()
