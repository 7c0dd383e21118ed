#include "lotus/eval/report_image.h"

#include <gif_lib.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::eval {

std::string png_bytes(const sim::Image& image) {
  if (image.width <= 0 || image.height <= 0 || image.rgb.size() != static_cast<size_t>(image.width) * image.height * 3)
    throw Error(strings::format("png_bytes: inconsistent %dx%d image", image.width, image.height));
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  img.width = static_cast<png_uint_32>(image.width);
  img.height = static_cast<png_uint_32>(image.height);
  img.format = PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&img, nullptr, &size, 0, image.rgb.data(), 0, nullptr))
    throw Error(std::string("png_bytes: ") + img.message);
  std::string out(size, '\0');
  if (!png_image_write_to_memory(&img, out.data(), &size, 0, image.rgb.data(), 0, nullptr))
    throw Error(std::string("png_bytes: ") + img.message);
  out.resize(size);
  return out;
}

namespace {
// For each output index, the source indices it covers and their share of it (summing to 1).
struct Tap {
  int index;
  float weight;
};
std::vector<std::vector<Tap>> area_taps(int src, int dst) {
  std::vector<std::vector<Tap>> taps(static_cast<size_t>(dst));
  const double scale = static_cast<double>(src) / dst;
  for (int o = 0; o < dst; ++o) {
    if (scale < 1) {  // upsampling: the source pixel under the centre
      taps[o].push_back({std::min(src - 1, static_cast<int>((o + 0.5) * scale)), 1.0f});
      continue;
    }
    const double a = o * scale, b = (o + 1) * scale;
    for (int i = static_cast<int>(std::floor(a)); i < std::min(src, static_cast<int>(std::ceil(b))); ++i) {
      double cover = std::min<double>(b, i + 1) - std::max<double>(a, i);
      if (cover > 1e-9) taps[o].push_back({i, static_cast<float>(cover / scale)});
    }
  }
  return taps;
}
}  // namespace

sim::Image resize_area(const sim::Image& src, int width, int height) {
  if (src.width <= 0 || src.height <= 0 || width <= 0 || height <= 0)
    throw Error(strings::format("resize_area: bad sizes %dx%d -> %dx%d", src.width, src.height, width, height));
  if (src.width == width && src.height == height) return src;
  auto tx = area_taps(src.width, width), ty = area_taps(src.height, height);
  sim::Image out(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float acc[3] = {0, 0, 0};
      for (const Tap& v : ty[y])
        for (const Tap& h : tx[x]) {
          const uint8_t* p = src.rgb.data() + (static_cast<size_t>(v.index) * src.width + h.index) * 3;
          const float w = v.weight * h.weight;
          for (int c = 0; c < 3; ++c) acc[c] += w * p[c];
        }
      uint8_t* q = out.rgb.data() + (static_cast<size_t>(y) * width + x) * 3;
      for (int c = 0; c < 3; ++c) q[c] = static_cast<uint8_t>(std::clamp(std::lround(acc[c]), 0L, 255L));
    }
  return out;
}

namespace {
struct MemoryReader {
  const std::string* bytes;
  size_t pos = 0;
};
int read_memory(GifFileType* gif, GifByteType* buf, int n) {
  auto* r = static_cast<MemoryReader*>(gif->UserData);
  size_t take = std::min(static_cast<size_t>(n), r->bytes->size() - r->pos);
  std::memcpy(buf, r->bytes->data() + r->pos, take);
  r->pos += take;
  return static_cast<int>(take);
}
}  // namespace

GifInfo inspect_gif(const std::string& bytes, const std::string& what) {
  if (bytes.size() < 6 || (bytes.compare(0, 6, "GIF87a") != 0 && bytes.compare(0, 6, "GIF89a") != 0))
    throw Error(what + ": not a GIF image");
  MemoryReader reader{&bytes};
  int err = 0;
  GifFileType* gif = DGifOpen(&reader, read_memory, &err);
  if (!gif) throw Error(what + ": broken GIF (header: " + GifErrorString(err) + ")");
  GifInfo info;
  info.width = gif->SWidth;
  info.height = gif->SHeight;
  auto fail = [&](const char* stage) {
    const char* why = GifErrorString(gif->Error);
    std::string msg = what + ": broken GIF (" + stage + ": " + (why ? why : "?") + ")";
    DGifCloseFile(gif, &err);
    throw Error(msg);
  };
  // Walk the records; image data is skipped block by block (DGifGetCode), not decoded.
  for (bool done = false; !done;) {
    GifRecordType type;
    if (DGifGetRecordType(gif, &type) == GIF_ERROR) fail("record");
    if (type == IMAGE_DESC_RECORD_TYPE) {
      if (DGifGetImageDesc(gif) == GIF_ERROR) fail("image descriptor");
      int code_size = 0;
      GifByteType* block = nullptr;
      if (DGifGetCode(gif, &code_size, &block) == GIF_ERROR) fail("image data");
      while (block)
        if (DGifGetCodeNext(gif, &block) == GIF_ERROR) fail("image data");
      ++info.frames;
    } else if (type == EXTENSION_RECORD_TYPE) {
      int code = 0;
      GifByteType* ext = nullptr;
      if (DGifGetExtension(gif, &code, &ext) == GIF_ERROR) fail("extension");
      if (code == GRAPHICS_EXT_FUNC_CODE && ext) {
        GraphicsControlBlock gcb;
        if (DGifExtensionToGCB(ext[0], ext + 1, &gcb) == GIF_OK) info.seconds += gcb.DelayTime / 100.0;
      }
      while (ext)
        if (DGifGetExtensionNext(gif, &ext) == GIF_ERROR) fail("extension");
    } else if (type == TERMINATE_RECORD_TYPE) {
      done = true;
    }
  }
  DGifCloseFile(gif, &err);
  if (info.frames == 0) throw Error(what + ": GIF without frames");
  return info;
}

}  // namespace lotus::eval
