#pragma once
/// \file
/// Status codes and the `Result` type returned by every numerical routine of ctrl.
/// Nothing here throws or allocates: a message is a pointer to a static string.

#include <utility>

namespace ctrl {

/// Outcome of a numerical routine.
enum class Status {
  Ok = 0,            ///< Success; the value is valid.
  Optimal = Ok,      ///< Success of an optimization (same value as `Ok`).
  InvalidInput,      ///< Non-finite data, a wrong size, an asymmetric weight, a bad parameter.
  NotStabilizable,   ///< (A, B) has an uncontrollable mode outside the stable region.
  NotDetectable,     ///< (A, Q) has an unobservable mode outside the stable region.
  NotConvex,         ///< A Hessian or weight that must be positive definite is not.
  Infeasible,        ///< The constraints admit no point.
  MaxIterations,     ///< An iteration cap was reached before convergence.
  TimeLimit,         ///< A time budget ran out before convergence.
  NumericalFailure,  ///< The computation broke down or its result failed the final checks.
};

/// Name of a status, e.g. "NotStabilizable". Never null.
constexpr const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::Ok:
      return "Ok";
    case Status::InvalidInput:
      return "InvalidInput";
    case Status::NotStabilizable:
      return "NotStabilizable";
    case Status::NotDetectable:
      return "NotDetectable";
    case Status::NotConvex:
      return "NotConvex";
    case Status::Infeasible:
      return "Infeasible";
    case Status::MaxIterations:
      return "MaxIterations";
    case Status::TimeLimit:
      return "TimeLimit";
    case Status::NumericalFailure:
      return "NumericalFailure";
  }
  return "Unknown";
}

/// A value together with the status of the computation that produced it.
///
/// On success `value()` is the result. On failure `message()` says what was wrong, and
/// `value()` holds what the producing routine documents (often the last good iterate, or a
/// default-constructed value); it never pretends to be a valid answer because `ok()` is false.
template <typename T>
class Result {
 public:
  /// A successful result.
  explicit Result(T value) : value_(std::move(value)) {}
  /// A failed result carrying a default-constructed value.
  Result(Status status, const char* message) : status_(status), message_(message) {}
  /// A result with an explicit status and the value to hand back with it.
  Result(Status status, const char* message, T value)
      : value_(std::move(value)), status_(status), message_(message) {}

  bool ok() const noexcept { return status_ == Status::Ok; }
  explicit operator bool() const noexcept { return ok(); }
  Status status() const noexcept { return status_; }
  /// A short static string: "" on success, otherwise what was wrong.
  const char* message() const noexcept { return message_; }

  const T& value() const& noexcept { return value_; }
  T& value() & noexcept { return value_; }
  T&& value() && noexcept { return std::move(value_); }
  const T& operator*() const& noexcept { return value_; }
  const T* operator->() const noexcept { return &value_; }
  T* operator->() noexcept { return &value_; }

 private:
  T value_{};
  Status status_ = Status::Ok;
  const char* message_ = "";
};

/// A status and message with no value, for routines that only update state in place.
class Outcome {
 public:
  Outcome() = default;
  Outcome(Status status, const char* message) : status_(status), message_(message) {}
  bool ok() const noexcept { return status_ == Status::Ok; }
  explicit operator bool() const noexcept { return ok(); }
  Status status() const noexcept { return status_; }
  const char* message() const noexcept { return message_; }

 private:
  Status status_ = Status::Ok;
  const char* message_ = "";
};

}  // namespace ctrl
