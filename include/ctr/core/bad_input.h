#pragma once
// Marker base of the exceptions that mean "bad input from the user" (a configuration file with
// an unknown key, a wrong type or a value out of range): `ctrguide` exits 2 for them, 1 for
// other failures. Header-only, so that catching it needs no library.

namespace ctr::core {

/// Mixed into an exception type next to std::exception (what() comes from there).
class BadInput {
 public:
  virtual ~BadInput() = default;
};

}  // namespace ctr::core
