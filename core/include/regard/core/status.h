// Errors that bad input can cause are returned as Status / Result<T>; programmer misuse (a broken
// precondition inside regard) is caught by REGARD_CHECK, which aborts with the failed condition.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <variant>

namespace regard {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // an option or parameter breaks a documented rule
  kNotFound,         // a file, column or key that must exist does not
  kParseError,       // a file's content is not what its format promises
  kIoError,          // the operating system failed to read or write
  kUnsupported,      // valid input that regard does not handle (yet)
  kInternal,         // a library regard uses failed (e.g. Embree could not create its device)
};

const char* ToString(StatusCode code);

// The outcome of an operation: ok, or a code with a message for a person. Messages name the file,
// the line (or JSON line and key) and what was expected, e.g.
//   "gaze.csv:17: column 'gaze_normal0_x': expected a number, got 'abc'".
class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "parse error: gaze.csv:17: ..." (or "ok").
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status OkStatus() { return {}; }
inline Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
inline Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status ParseError(std::string m) { return {StatusCode::kParseError, std::move(m)}; }
inline Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
inline Status Unsupported(std::string m) { return {StatusCode::kUnsupported, std::move(m)}; }
inline Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

[[noreturn]] void CheckFailed(const char* condition, const char* file, int line);

#define REGARD_CHECK(cond) ((cond) ? static_cast<void>(0) : ::regard::CheckFailed(#cond, __FILE__, __LINE__))

// A value of type T, or the Status that explains why there is none.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}        // NOLINT: implicit by design
  Result(Status status) : v_(std::move(status)) {  // NOLINT
    REGARD_CHECK(!std::get<Status>(v_).ok());      // an ok Result must carry a value
  }

  bool ok() const { return std::holds_alternative<T>(v_); }
  const Status& status() const {
    static const Status kOk;
    return ok() ? kOk : std::get<Status>(v_);
  }
  T& value() & { return checked(); }
  const T& value() const& { return const_cast<Result*>(this)->checked(); }
  T&& value() && { return std::move(checked()); }
  T* operator->() { return &checked(); }
  const T* operator->() const { return &const_cast<Result*>(this)->checked(); }
  T& operator*() & { return checked(); }
  const T& operator*() const& { return const_cast<Result*>(this)->checked(); }

 private:
  T& checked() {
    REGARD_CHECK(ok());
    return std::get<T>(v_);
  }
  std::variant<T, Status> v_;
};

#define REGARD_CONCAT_INNER(a, b) a##b
#define REGARD_CONCAT(a, b) REGARD_CONCAT_INNER(a, b)

#define REGARD_RETURN_IF_ERROR(expr)                 \
  do {                                               \
    ::regard::Status regard_status_ = (expr);        \
    if (!regard_status_.ok()) return regard_status_; \
  } while (0)

#define REGARD_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                 \
  if (!tmp.ok()) return tmp.status();                \
  lhs = std::move(tmp).value()

#define REGARD_ASSIGN_OR_RETURN(lhs, expr) \
  REGARD_ASSIGN_OR_RETURN_IMPL(REGARD_CONCAT(regard_result_, __LINE__), lhs, expr)

}  // namespace regard
