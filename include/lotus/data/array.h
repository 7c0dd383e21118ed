// A dense row-major array with a shape: what a dataset key holds in memory.
#pragma once

#include <cstddef>
#include <cstdint>
#include <numeric>
#include <vector>

namespace lotus::data {

template <class T>
struct Array {
  std::vector<int64_t> shape;
  std::vector<T> data;

  Array() = default;
  explicit Array(std::vector<int64_t> s) : shape(std::move(s)), data(static_cast<size_t>(count(shape))) {}

  static int64_t count(const std::vector<int64_t>& s) {
    return std::accumulate(s.begin(), s.end(), int64_t{1}, [](int64_t a, int64_t b) { return a * b; });
  }
  int rank() const { return static_cast<int>(shape.size()); }
  int64_t dim(int i) const { return shape[static_cast<size_t>(i)]; }
  int64_t rows() const { return shape.empty() ? 0 : shape[0]; }
  // Elements per row (product of all but the first dimension).
  int64_t row_size() const { return shape.size() <= 1 ? 1 : count({shape.begin() + 1, shape.end()}); }
  bool empty() const { return data.empty(); }
  T* row(int64_t i) { return data.data() + i * row_size(); }
  const T* row(int64_t i) const { return data.data() + i * row_size(); }
  bool operator==(const Array& o) const { return shape == o.shape && data == o.data; }
};

using ArrayF64 = Array<double>;
using ArrayF32 = Array<float>;
using ArrayU8 = Array<uint8_t>;

// Flips each (H, W, C) image of `images` (N, H, W, C) upside down, in place: OpenGL (bottom-up,
// as LIBERO stores) <-> upright.
void flip_images_vertically(ArrayU8& images);
void flip_image_vertically(uint8_t* image, int64_t height, int64_t width, int64_t channels);

}  // namespace lotus::data
