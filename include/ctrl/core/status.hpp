#pragma once
/// \file
/// Status codes and the `Result` type returned by every numerical routine of ctrl.
/// Nothing here throws or allocates: a message is a pointer to a static string.

#include <utility>

namespace ctrl {

/// Outcome of a numerical routine. This is the one place where the meaning of each status is
/// written; a routine's documentation lists which ones it returns and when.
enum class Status {
  /// Success, the only success status: the value is valid and passed its own certificate
  /// (residuals, finite values; for a QP, the KKT conditions).
  Ok = 0,
  /// Non-finite data, a wrong size, an asymmetric weight, crossed or NaN bounds, a bad parameter,
  /// or a call before the object's `setup` succeeded. The message names the wrong argument.
  InvalidInput,
  /// (A, B) has an uncontrollable mode outside the stable region.
  NotStabilizable,
  /// (A, Q) has an unobservable mode outside the stable region.
  NotDetectable,
  /// A Hessian or weight that must be positive definite is not (relative to its own scale):
  /// for a QP, the Hessian H; for an MPC, the condensed Hessian (R not positive definite); for
  /// the box QP, the block of H on the free coordinates.
  NotConvex,
  /// The constraints admit no point. A QP reports it with a Farkas certificate: multipliers y,
  /// w with Cᵀy + w = 0 and Σ max(u_i y_i, l_i y_i) + Σ max(zu_j w_j, zl_j w_j) < 0, which no
  /// feasible z allows.
  Infeasible,
  /// An iteration cap (`max_iterations` of the options) was reached before convergence; the
  /// value is the last iterate the routine documents.
  MaxIterations,
  /// A time budget (`time_limit` of the options, seconds) ran out before convergence.
  TimeLimit,
  /// The computation broke down or its result failed the final checks (e.g. it is not finite).
  NumericalFailure,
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

  /// True when the status is `Status::Ok`.
  bool ok() const noexcept { return status_ == Status::Ok; }
  /// Same as `ok()`.
  explicit operator bool() const noexcept { return ok(); }
  /// The status of the computation.
  Status status() const noexcept { return status_; }
  /// A short static string: "" on success, otherwise what was wrong.
  const char* message() const noexcept { return message_; }

  /// The value (see the class comment for its meaning on failure).
  const T& value() const& noexcept { return value_; }
  /// The value, writable.
  T& value() & noexcept { return value_; }
  /// The value, moved out of a temporary result.
  T&& value() && noexcept { return std::move(value_); }
  /// Same as `value()`.
  const T& operator*() const& noexcept { return value_; }
  /// Member access to the value.
  const T* operator->() const noexcept { return &value_; }
  /// Member access to the value, writable.
  T* operator->() noexcept { return &value_; }

 private:
  T value_{};
  Status status_ = Status::Ok;
  const char* message_ = "";
};

/// A status and message with no value, for routines that only update state in place.
class Outcome {
 public:
  /// Success.
  Outcome() = default;
  /// The given status with a static message ("" for success).
  Outcome(Status status, const char* message) : status_(status), message_(message) {}
  /// True when the status is `Status::Ok`.
  bool ok() const noexcept { return status_ == Status::Ok; }
  /// Same as `ok()`.
  explicit operator bool() const noexcept { return ok(); }
  /// The status of the call.
  Status status() const noexcept { return status_; }
  /// A short static string: "" on success, otherwise what was wrong.
  const char* message() const noexcept { return message_; }

 private:
  Status status_ = Status::Ok;
  const char* message_ = "";
};

}  // namespace ctrl
