#pragma once
// One error policy: steady-state code returns Status / Result<T>, which the caller must use;
// code that builds a process may turn them into exceptions with value_or_throw().

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace mapless {

/// The outcome of an operation: ok, or an error code with a message naming what is wrong.
class [[nodiscard]] Status {
 public:
  enum class Code { kOk, kInvalidArgument, kNotFound, kIoError, kOutOfRange, kFailedPrecondition, kInternal };

  Status() = default;
  Status(Code code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status ok() { return {}; }
  static Status invalid_argument(std::string m) { return {Code::kInvalidArgument, std::move(m)}; }
  static Status not_found(std::string m) { return {Code::kNotFound, std::move(m)}; }
  static Status io_error(std::string m) { return {Code::kIoError, std::move(m)}; }
  static Status out_of_range(std::string m) { return {Code::kOutOfRange, std::move(m)}; }
  static Status failed_precondition(std::string m) { return {Code::kFailedPrecondition, std::move(m)}; }
  static Status internal(std::string m) { return {Code::kInternal, std::move(m)}; }

  bool is_ok() const { return code_ == Code::kOk; }
  explicit operator bool() const { return is_ok(); }
  Code code() const { return code_; }
  const std::string& message() const { return message_; }

  /// Returns this status with `context + ": "` put before its message (ok stays ok).
  Status with_context(const std::string& context) const {
    if (is_ok()) return *this;
    return {code_, context + ": " + message_};
  }

 private:
  Code code_ = Code::kOk;
  std::string message_;
};

/// A value or the error that prevented it.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Status status) : status_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    if (status_.is_ok()) status_ = Status::internal("Result built from an ok Status without a value");
  }

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  const T& value() const& { return *value_; }
  T& value() & { return *value_; }
  T&& value() && { return std::move(*value_); }
  const T& operator*() const& { return *value_; }
  T& operator*() & { return *value_; }
  const T* operator->() const { return &*value_; }
  T* operator->() { return &*value_; }

 private:
  std::optional<T> value_;
  Status status_;
};

/// Thrown while a process is being built; main() catches it and exits non-zero.
class BuildError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws BuildError if `status` is an error.
inline void throw_if_error(const Status& status) {
  if (!status.is_ok()) throw BuildError(status.message());
}

/// Returns the value of `result`, or throws BuildError with its message.
template <class T>
T value_or_throw(Result<T> result) {
  if (!result.ok()) throw BuildError(result.status().message());
  return std::move(result).value();
}

}  // namespace mapless
