// Writing images for people to look at: PNG (libpng) and animated GIF (giflib). Every writer
// takes upright RGB images (row 0 = top); flip stored (OpenGL-order) frames first. Files are
// written atomically.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace lotus::sim {

// An upright RGB image.
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // height * width * 3

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3, 0) {}
};

// A stored frame (rows bottom-up, as datasets and observations hold them) as an upright Image.
Image upright_image(const uint8_t* stored, int width, int height);

// Images placed left to right with `gap` background pixels between them (heights may differ;
// shorter ones are top-aligned).
Image side_by_side(const std::vector<Image>& images, int gap = 2, uint8_t background = 255);

// Nearest-neighbour enlargement by an integer factor (small frames are easier to look at).
Image scale_up(const Image& image, int factor);

void write_png(const std::filesystem::path& path, const Image& image);
// Reads a PNG as 8-bit RGB (for tests and tools); the error names the file.
Image read_png(const std::filesystem::path& path);

// An animated GIF, looping forever, `delay_cs` hundredths of a second per frame. Colours are
// quantised to a fixed 6x7x6 palette (fast, deterministic); all frames must have one size.
void write_gif(const std::filesystem::path& path, const std::vector<Image>& frames, int delay_cs = 5);

}  // namespace lotus::sim
