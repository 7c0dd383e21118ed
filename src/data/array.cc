#include "lotus/data/array.h"

#include <algorithm>

namespace lotus::data {

void flip_image_vertically(uint8_t* image, int64_t height, int64_t width, int64_t channels) {
  const int64_t stride = width * channels;
  for (int64_t r = 0; r < height / 2; ++r)
    std::swap_ranges(image + r * stride, image + (r + 1) * stride, image + (height - 1 - r) * stride);
}

void flip_images_vertically(ArrayU8& images) {
  if (images.rank() != 4) return;
  for (int64_t i = 0; i < images.rows(); ++i)
    flip_image_vertically(images.row(i), images.dim(1), images.dim(2), images.dim(3));
}

}  // namespace lotus::data
