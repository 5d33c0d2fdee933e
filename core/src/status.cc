#include "regard/core/status.h"

namespace regard {

const char* ToString(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kInvalidArgument:
      return "invalid argument";
    case StatusCode::kNotFound:
      return "not found";
    case StatusCode::kParseError:
      return "parse error";
    case StatusCode::kIoError:
      return "i/o error";
    case StatusCode::kUnsupported:
      return "unsupported";
    case StatusCode::kInternal:
      return "internal error";
  }
  return "unknown";
}

std::string Status::ToString() const {
  if (ok()) return "ok";
  return std::string(regard::ToString(code_)) + ": " + message_;
}

void CheckFailed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "regard: internal check failed: %s at %s:%d\n", condition, file, line);
  std::abort();
}

}  // namespace regard
