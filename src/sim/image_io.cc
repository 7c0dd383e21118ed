#include "lotus/sim/image_io.h"

#include <gif_lib.h>
#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>

#include "lotus/core/error.h"
#include "lotus/core/files.h"

namespace lotus::sim {
namespace {

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};

// The fixed palette: 6 levels of red, 7 of green, 6 of blue (252 colours).
constexpr int kR = 6, kG = 7, kB = 6;

int level(uint8_t v, int n) { return (v * (n - 1) + 127) / 255; }

}  // namespace

Image upright_image(const uint8_t* stored, int width, int height) {
  Image img(width, height);
  const size_t row = static_cast<size_t>(width) * 3;
  for (int y = 0; y < height; ++y)
    std::memcpy(img.rgb.data() + static_cast<size_t>(y) * row, stored + static_cast<size_t>(height - 1 - y) * row, row);
  return img;
}

Image side_by_side(const std::vector<Image>& images, int gap, uint8_t background) {
  int w = 0, h = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    w += images[i].width + (i ? gap : 0);
    h = std::max(h, images[i].height);
  }
  Image out(w, h);
  std::fill(out.rgb.begin(), out.rgb.end(), background);
  int x0 = 0;
  for (const auto& im : images) {
    for (int y = 0; y < im.height; ++y)
      std::memcpy(out.rgb.data() + (static_cast<size_t>(y) * w + x0) * 3,
                  im.rgb.data() + static_cast<size_t>(y) * im.width * 3, static_cast<size_t>(im.width) * 3);
    x0 += im.width + gap;
  }
  return out;
}

Image scale_up(const Image& image, int factor) {
  if (factor <= 1) return image;
  Image out(image.width * factor, image.height * factor);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      std::memcpy(out.rgb.data() + (static_cast<size_t>(y) * out.width + x) * 3,
                  image.rgb.data() + (static_cast<size_t>(y / factor) * image.width + x / factor) * 3, 3);
  return out;
}

void write_png(const std::filesystem::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0) throw Error("write_png " + path.string() + ": empty image");
  files::ensure_dir(path.parent_path().empty() ? "." : path.parent_path());
  files::AtomicFile out(path);
  {
    std::unique_ptr<FILE, FileCloser> f(std::fopen(out.temp_path().c_str(), "wb"));
    if (!f) throw Error("cannot write " + path.string());
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
      png_destroy_write_struct(&png, &info);
      throw Error("write_png " + path.string() + ": libpng initialisation failed");
    }
    if (setjmp(png_jmpbuf(png))) {
      png_destroy_write_struct(&png, &info);
      throw Error("write_png " + path.string() + ": libpng failed (disk full?)");
    }
    png_init_io(png, f.get());
    png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
                 PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < image.height; ++y)
      png_write_row(png, const_cast<png_bytep>(image.rgb.data() + static_cast<size_t>(y) * image.width * 3));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    if (std::fflush(f.get()) != 0) throw Error("cannot write " + path.string());
  }
  out.commit();
}

Image read_png(const std::filesystem::path& path) {
  std::unique_ptr<FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) throw Error("cannot read " + path.string());
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error("read_png " + path.string() + ": libpng initialisation failed");
  }
  Image img;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error(path.string() + " is not a readable PNG file");
  }
  png_init_io(png, f.get());
  png_read_info(png, info);
  png_set_strip_16(png);
  png_set_strip_alpha(png);
  png_set_palette_to_rgb(png);
  png_set_gray_to_rgb(png);
  png_read_update_info(png, info);
  img = Image(static_cast<int>(png_get_image_width(png, info)), static_cast<int>(png_get_image_height(png, info)));
  for (int y = 0; y < img.height; ++y)
    png_read_row(png, img.rgb.data() + static_cast<size_t>(y) * img.width * 3, nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return img;
}

void write_gif(const std::filesystem::path& path, const std::vector<Image>& frames, int delay_cs) {
  if (frames.empty()) throw Error("write_gif " + path.string() + ": no frames");
  const int w = frames[0].width, h = frames[0].height;
  for (const auto& fr : frames)
    if (fr.width != w || fr.height != h) throw Error("write_gif " + path.string() + ": frames differ in size");
  files::ensure_dir(path.parent_path().empty() ? "." : path.parent_path());
  files::AtomicFile out(path);
  int err = 0;
  GifFileType* gif = EGifOpenFileName(out.temp_path().c_str(), false, &err);
  if (!gif) throw Error("cannot write " + path.string() + ": " + GifErrorString(err));
  auto fail = [&](const char* what) {
    int e = gif->Error;
    EGifCloseFile(gif, &err);
    throw Error("write_gif " + path.string() + ": " + what + ": " + (GifErrorString(e) ? GifErrorString(e) : "?"));
  };
  GifColorType colors[256] = {};
  for (int r = 0; r < kR; ++r)
    for (int g = 0; g < kG; ++g)
      for (int b = 0; b < kB; ++b) {
        GifColorType& c = colors[(r * kG + g) * kB + b];
        c.Red = static_cast<GifByteType>(r * 255 / (kR - 1));
        c.Green = static_cast<GifByteType>(g * 255 / (kG - 1));
        c.Blue = static_cast<GifByteType>(b * 255 / (kB - 1));
      }
  ColorMapObject* map = GifMakeMapObject(256, colors);
  EGifSetGifVersion(gif, true);
  if (EGifPutScreenDesc(gif, w, h, 8, 0, map) == GIF_ERROR) {
    GifFreeMapObject(map);
    fail("screen descriptor");
  }
  GifFreeMapObject(map);
  // NETSCAPE2.0 application extension: loop forever.
  unsigned char loop[3] = {1, 0, 0};
  if (EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE) == GIF_ERROR ||
      EGifPutExtensionBlock(gif, 11, "NETSCAPE2.0") == GIF_ERROR || EGifPutExtensionBlock(gif, 3, loop) == GIF_ERROR ||
      EGifPutExtensionTrailer(gif) == GIF_ERROR)
    fail("loop extension");
  std::vector<GifByteType> line(static_cast<size_t>(w));
  for (const auto& fr : frames) {
    GraphicsControlBlock gcb{};
    gcb.DisposalMode = DISPOSAL_UNSPECIFIED;
    gcb.DelayTime = delay_cs;
    gcb.TransparentColor = NO_TRANSPARENT_COLOR;
    GifByteType ext[4];
    size_t len = EGifGCBToExtension(&gcb, ext);
    if (EGifPutExtension(gif, GRAPHICS_EXT_FUNC_CODE, static_cast<int>(len), ext) == GIF_ERROR) fail("frame delay");
    if (EGifPutImageDesc(gif, 0, 0, w, h, false, nullptr) == GIF_ERROR) fail("image descriptor");
    for (int y = 0; y < h; ++y) {
      const uint8_t* px = fr.rgb.data() + static_cast<size_t>(y) * w * 3;
      for (int x = 0; x < w; ++x)
        line[static_cast<size_t>(x)] = static_cast<GifByteType>(
            (level(px[3 * x], kR) * kG + level(px[3 * x + 1], kG)) * kB + level(px[3 * x + 2], kB));
      if (EGifPutLine(gif, line.data(), w) == GIF_ERROR) fail("pixels");
    }
  }
  if (EGifCloseFile(gif, &err) == GIF_ERROR) throw Error("write_gif " + path.string() + ": " + GifErrorString(err));
  out.commit();
}

}  // namespace lotus::sim
