#include "core/status.h"

namespace umbra {

const char* StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kInvalidArgument:
      return "invalid argument";
    case StatusCode::kNotFound:
      return "not found";
    case StatusCode::kIoError:
      return "I/O error";
    case StatusCode::kFormatError:
      return "format error";
    case StatusCode::kDeviceError:
      return "device error";
    case StatusCode::kTimeout:
      return "timeout";
    case StatusCode::kUnimplemented:
      return "unimplemented";
    case StatusCode::kInternal:
      return "internal error";
  }
  return "unknown";
}

std::string Status::ToString() const {
  if (ok()) return "ok";
  return std::string(StatusCodeName(code_)) + ": " + message_;
}

Status Status::WithContext(const std::string& context) const {
  if (ok()) return *this;
  return Status(code_, context + ": " + message_);
}

Status InvalidArgumentError(std::string m) { return Status(StatusCode::kInvalidArgument, std::move(m)); }
Status NotFoundError(std::string m) { return Status(StatusCode::kNotFound, std::move(m)); }
Status IoError(std::string m) { return Status(StatusCode::kIoError, std::move(m)); }
Status FormatError(std::string m) { return Status(StatusCode::kFormatError, std::move(m)); }
Status DeviceError(std::string m) { return Status(StatusCode::kDeviceError, std::move(m)); }
Status TimeoutError(std::string m) { return Status(StatusCode::kTimeout, std::move(m)); }
Status UnimplementedError(std::string m) { return Status(StatusCode::kUnimplemented, std::move(m)); }
Status InternalError(std::string m) { return Status(StatusCode::kInternal, std::move(m)); }

Status FieldError(const std::string& file, const std::string& field, const std::string& problem) {
  return FormatError(file + ": field '" + field + "': " + problem);
}

}  // namespace umbra
