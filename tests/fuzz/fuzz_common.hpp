#pragma once
// What the fuzz targets share: the input as a file for the readers that take a path, the input
// taken apart into numbers, and the one rule every target checks: the library answers any input
// with a result or a tablegrasp::Error; anything else (another exception, a crash, a sanitizer
// report, a hang) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::fuzz {

// A file of this process's own (in /dev/shm when there is one: no disk traffic per input).
inline std::string input_path(const std::string& name) {
  static const std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  return dir + "/tablegrasp-fuzz-" + std::to_string(getpid()) + "-" + name;
}

inline std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const std::string path = input_path(name);
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

// Runs `f`: a typed error is the library refusing the input, which is fine.
template <class F>
void refused_or_done(F&& f) {
  try {
    f();
  } catch (const tablegrasp::Error&) {
  }
}

// Takes numbers off the front of the input; zeros when it runs out.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  template <class T>
  T take() {
    T value{};
    const std::size_t n = std::min(sizeof(T), size_);
    std::memcpy(&value, data_, n);
    data_ += n, size_ -= n;
    return value;
  }
  // A value in [lo, hi] from one byte.
  double in_range(double lo, double hi) { return lo + (hi - lo) * take<std::uint8_t>() / 255.0; }
  const std::uint8_t* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
};

}  // namespace tablegrasp::fuzz
