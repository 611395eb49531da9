#pragma once
// A small reflection interface for the parameter structs. Each struct lists its fields once, in
// `visit`, with its doc string; the file loader, the dumper, the CLI, the Python module and the
// docs all go through that one list, so no default or name is repeated anywhere.
#include <cmath>
#include <cstdint>
#include <functional>
#include <sstream>
#include <string>
#include <string_view>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp {

class ParamVisitor {
 public:
  virtual ~ParamVisitor() = default;
  // A nested struct: `body` visits its fields.
  virtual void section(std::string_view name, std::string_view doc, const std::function<void(ParamVisitor&)>& body) = 0;
  virtual void field(std::string_view name, double& value, std::string_view doc) = 0;
  virtual void field(std::string_view name, int& value, std::string_view doc) = 0;
  virtual void field(std::string_view name, bool& value, std::string_view doc) = 0;
  virtual void field(std::string_view name, std::uint64_t& value, std::string_view doc) = 0;
};

// Validation helpers: they throw InvalidArgument("section.name = value must be ...").
namespace check {

template <class T>
[[noreturn]] void fail(std::string_view where, T value, std::string_view rule) {
  std::ostringstream message;
  message << where << " = " << value << " " << rule;
  throw InvalidArgument(message.str());
}

inline void finite(std::string_view where, double value) {
  if (!std::isfinite(value)) fail(where, value, "must be a finite number");
}
inline void positive(std::string_view where, double value) {
  finite(where, value);
  if (!(value > 0.0)) fail(where, value, "must be > 0");
}
inline void non_negative(std::string_view where, double value) {
  finite(where, value);
  if (!(value >= 0.0)) fail(where, value, "must be >= 0");
}
inline void in_range(std::string_view where, double value, double lo, double hi) {
  finite(where, value);
  if (value < lo || value > hi) {
    std::ostringstream rule;
    rule << "must be in [" << lo << ", " << hi << "]";
    fail(where, value, rule.str());
  }
}
inline void less(std::string_view where_a, double a, std::string_view where_b, double b) {
  if (!(a < b)) {
    std::ostringstream rule;
    rule << "must be < " << where_b << " = " << b;
    fail(where_a, a, rule.str());
  }
}

}  // namespace check
}  // namespace tablegrasp
