// Errors and validation results shared by every stage.
//
// - `Status` is what `validate()` of an options struct returns: ok, or a message that names the
//   field, the value and the rule broken.
// - `InputError` is thrown when a user's file or value is wrong (missing file, wrong columns, NaN,
//   a calibration that does not fit its layout). Its message names the file (and line, where there
//   is one) and says what to do next. Commands map it to exit code 1.
// - `CancelledError` is thrown by long work when the caller's cancel flag is set.
// Programmer errors (broken preconditions) are assertions or std::logic_error, never InputError.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace ilme {

class Status {
 public:
  static Status ok() { return Status(); }
  static Status invalid(std::string message) { return Status(std::move(message)); }

  bool isOk() const { return message_.empty(); }
  explicit operator bool() const { return isOk(); }
  const std::string& message() const { return message_; }

 private:
  Status() = default;
  explicit Status(std::string message) : message_(std::move(message)) {
    if (message_.empty()) message_ = "invalid";
  }
  std::string message_;
};

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CancelledError : public std::runtime_error {
 public:
  CancelledError() : std::runtime_error("cancelled") {}
};

// Throws InputError(prefix + ": " + message) when the status is not ok. Use it to turn an options
// struct's validate() into an error that names where the options came from.
inline void throwIfInvalid(const Status& status, const std::string& prefix = {}) {
  if (!status.isOk()) {
    throw InputError(prefix.empty() ? status.message() : prefix + ": " + status.message());
  }
}

}  // namespace ilme
