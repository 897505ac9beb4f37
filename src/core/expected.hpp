#pragma once
// A value or an Error. g++ 12 in C++20 mode has no std::expected; this keeps its shape so the
// switch at C++23 is mechanical.

#include <cassert>
#include <exception>
#include <new>
#include <string>
#include <utility>
#include <variant>

#include "error.hpp"

namespace heliodrone {

template <class T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : state_(std::in_place_index<0>, std::move(value)) {}
  Expected(Error error) : state_(std::in_place_index<1>, std::move(error)) {}

  bool has_value() const { return state_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  T& value() & { return checked(); }
  const T& value() const& { return const_cast<Expected*>(this)->checked(); }
  T&& value() && { return std::move(checked()); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const {
    assert(!has_value());
    return std::get<1>(state_);
  }

 private:
  T& checked() {
    if (!has_value()) throw HeliodroneError(std::get<1>(state_));
    return std::get<0>(state_);
  }
  std::variant<T, Error> state_;
};

// Expected<void>: success or an Error. A job's result holds one as `call` (whether the call ran,
// apart from what it found: HiGHS's call status beside its model status).
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), ok_(false) {}
  static Status success() { return {}; }
  bool ok() const { return ok_; }
  bool has_value() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const { return error_; }
  // The error's message, "" on success.
  const std::string& message() const { return error_.message; }

 private:
  Error error_;
  bool ok_ = true;
};

// An Error of `code` with a message and no position (an option, not a file, was wrong).
inline Error make_error(ErrorCode code, std::string message) { return Error{code, std::move(message), {}}; }

// Runs `f`, which returns an Expected, and turns a HeliodroneError or another exception escaping
// it into the Error it returns: an entry point never throws to its caller.
template <class F>
auto guarded(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const HeliodroneError& e) {
    return e.error();
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::kInternal, "out of memory");
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kInternal, e.what());
  }
}

// Runs `f` and turns a HeliodroneError it throws into an Expected holding that Error.
template <class F>
auto capture(F&& f) -> Expected<decltype(f())> {
  try {
    return f();
  } catch (const HeliodroneError& e) {
    return e.error();
  }
}

}  // namespace heliodrone
