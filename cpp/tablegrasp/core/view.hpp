#pragma once
// A read-only view of contiguous elements that someone else owns (std::span<const T> for headers
// that must stay C++17: the ROS node compiles them so). Valid only while the owner is.
#include <cstddef>
#include <vector>

namespace tablegrasp {

template <class T>
class View {
 public:
  View() = default;
  View(const T* data, std::size_t size) : data_(data), size_(size) {}
  View(const std::vector<T>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT: implicit on purpose
  View(std::vector<T>&&) = delete;  // a temporary's pixels would be gone before the view is read

  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }

 private:
  const T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace tablegrasp
