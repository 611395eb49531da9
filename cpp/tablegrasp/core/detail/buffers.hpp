#pragma once
// Buffers reused frame after frame (internal, not installed). A buffer whose size follows the
// scene (an object's pixels, a cluster's points) changes by a little every frame with the sensor's
// noise; grown to exactly the size it needs it would reallocate whenever a frame needs one more.
// Grown with headroom it stops allocating after the first frames of a stream.
#include <cstddef>
#include <vector>

namespace tablegrasp::detail {

template <class T>
void reserve_with_headroom(std::vector<T>& buffer, std::size_t size) {
  if (buffer.capacity() < size) buffer.reserve(size + size / 4 + 16);
}

template <class T, class Iterator>
void assign_with_headroom(std::vector<T>& buffer, Iterator first, Iterator last) {
  reserve_with_headroom(buffer, std::size_t(last - first));
  buffer.assign(first, last);
}

}  // namespace tablegrasp::detail
