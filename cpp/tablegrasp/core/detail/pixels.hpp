#pragma once
// Pixel indices of an organized image (internal, not installed): the column and row of indices
// visited in ascending order without a division each, and the marked bytes of a mask listed
// eight at a time.
#include <cstdint>
#include <cstring>
#include <vector>

namespace tablegrasp::detail {

// The column and row of ascending pixel indices (a cluster's, a mask's members, both in row
// order). Moving on costs a step per row passed: a frame's worth costs its rows, not a division
// per pixel.
class RowCursor {
 public:
  explicit RowCursor(int width) : width_(width) {}
  // Pixel i, not before the last one moved to.
  void move_to(int i) {
    while (i >= row_start_ + width_) row_start_ += width_, ++v_;
    u_ = i - row_start_;
  }
  int u() const { return u_; }
  int v() const { return v_; }

 private:
  int width_, row_start_ = 0, u_ = 0, v_ = 0;
};

// Appends the indices of the non-zero bytes of mask[0, n), ascending. Candidates are sparse: a
// word of eight empty bytes costs one test, and a word's marked bytes are found from its bits.
inline void append_marked(const std::uint8_t* mask, int n, std::vector<int>& out) {
  int at = 0;
  for (; at + 8 <= n; at += 8) {
    std::uint64_t word;
    std::memcpy(&word, mask + at, sizeof word);
    if (!word) continue;
    // Bit 0 of each byte: the byte is not zero.
    word |= word >> 4, word |= word >> 2, word |= word >> 1;
    word &= 0x0101010101010101ull;
    for (; word; word &= word - 1) out.push_back(at + (__builtin_ctzll(word) >> 3));
  }
  for (; at < n; ++at)
    if (mask[at]) out.push_back(at);
}

}  // namespace tablegrasp::detail
