#pragma once
// Typed errors of the library. The library never prints and never aborts: bad input throws one
// of these, with a message that names the field or file, the value and the rule.
#include <stdexcept>
#include <string>

namespace tablegrasp {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad input data or parameters (wrong size, NaN, non-rigid pose, value out of range).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

// A file that cannot be read or written, or whose content is malformed.
class IoError : public Error {
 public:
  using Error::Error;
};

}  // namespace tablegrasp
