// Image pieces the report needs beyond lotus/sim/image_io.h (which writes and reads PNG/GIF files):
// PNG bytes in memory for data URIs, area-averaging downscale for thumbnails, and a check of a GIF
// file's structure (size, frames, duration) before it is embedded.
#pragma once

#include <string>

#include "lotus/sim/image_io.h"

namespace lotus::eval {

// PNG file bytes of an upright RGB image (libpng's simplified API).
std::string png_bytes(const sim::Image& image);

// Area-averaging resize: each output pixel is the mean of the source pixels it covers (upsampling
// repeats pixels).
sim::Image resize_area(const sim::Image& src, int width, int height);

// What an animated GIF holds, read from its records without decoding pixels.
struct GifInfo {
  int width = 0, height = 0;  // logical screen size
  int frames = 0;
  double seconds = 0;  // sum of the frame delays
};
// A lotus::Error naming `what` when the bytes are not a complete GIF.
GifInfo inspect_gif(const std::string& bytes, const std::string& what);

}  // namespace lotus::eval
