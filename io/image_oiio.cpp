// SPDX-License-Identifier: AGPL-3.0-or-later
// The image plugin: the one file that includes OpenImageIO (see io/image_plugin.h).
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "io/image_plugin.h"

namespace {

int fail(const std::string& what, char* error, size_t errorSize) {
  if (errorSize > 0) {
    const size_t n = std::min(what.size(), errorSize - 1);
    std::memcpy(error, what.data(), n);
    error[n] = '\0';
  }
  return 1;
}

}  // namespace

extern "C" {

int tet_image_can_write(const char* path, char* error, size_t errorSize) {
  if (!OIIO::ImageOutput::create(path)) return fail("no image writer for this file extension", error, errorSize);
  return 0;
}

int tet_image_write(const char* path, int width, int height, int channels, int floatPixels,
                    const float* pixels, int attributeCount, const char* const* names,
                    const char* const* values, unsigned char** bytes, size_t* size, char* error,
                    size_t errorSize) {
  *bytes = nullptr;
  *size = 0;
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return fail("no image writer for this file extension", error, errorSize);
  OIIO::ImageSpec spec(width, height, channels,
                       floatPixels ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  if (channels == 4) spec.alpha_channel = 3;  // premultiplied, as OIIO assumes by default
  for (int i = 0; i < attributeCount; ++i) spec.attribute(names[i], values[i]);
  OIIO::Filesystem::IOVecOutput memory;
  const bool inMemory = out->supports("ioproxy") && out->set_ioproxy(&memory);
  if (!out->open(path, spec)) return fail("cannot write: " + out->geterror(), error, errorSize);
  const bool ok = out->write_image(OIIO::TypeDesc::FLOAT, pixels);
  const bool closed = out->close();
  if (!ok || !closed) return fail("write failed: " + out->geterror(), error, errorSize);
  if (inMemory) {
    const std::vector<unsigned char>& encoded = memory.buffer();
    *bytes = static_cast<unsigned char*>(std::malloc(std::max<size_t>(encoded.size(), 1)));
    if (!*bytes) return fail("write failed: out of memory", error, errorSize);
    std::memcpy(*bytes, encoded.data(), encoded.size());
    *size = encoded.size();
  }
  return 0;
}

int tet_image_read(const char* path, int* width, int* height, int* channels, float** pixels,
                   char* error, size_t errorSize) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return fail("cannot read image: " + OIIO::geterror(), error, errorSize);
  const OIIO::ImageSpec& spec = in->spec();
  const size_t count = size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels);
  auto* data = static_cast<float*>(std::malloc(std::max<size_t>(count, 1) * sizeof(float)));
  if (!data) return fail("cannot read image: out of memory", error, errorSize);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data)) {
    std::free(data);
    return fail("cannot read image: " + in->geterror(), error, errorSize);
  }
  *width = spec.width;
  *height = spec.height;
  *channels = spec.nchannels;
  *pixels = data;
  return 0;
}

int tet_image_read_text(const char* path, const char* name, char** value, char* error,
                        size_t errorSize) {
  *value = nullptr;
  auto in = OIIO::ImageInput::open(path);
  if (!in) return fail("cannot read image: " + OIIO::geterror(), error, errorSize);
  const OIIO::ParamValue* p = in->spec().find_attribute(name, OIIO::TypeDesc::STRING);
  if (!p) return 0;
  const std::string text = p->get_string();
  *value = static_cast<char*>(std::malloc(text.size() + 1));
  if (!*value) return fail("cannot read image: out of memory", error, errorSize);
  std::memcpy(*value, text.c_str(), text.size() + 1);
  return 0;
}

int tet_image_render_text(const char* text, const char* fontPath, int pixelSize, int* width,
                          int* height, int* originX, int* baselineY, float** coverage,
                          char* error, size_t errorSize) {
  *coverage = nullptr;
  const OIIO::ROI extent = OIIO::ImageBufAlgo::text_size(text, pixelSize, fontPath);
  if (!extent.defined())
    return fail("cannot render text with " + std::string(fontPath) + ": " + OIIO::geterror(),
                error, errorSize);
  // One pixel of margin: antialiased edges may reach past the glyphs' boxes.
  const int w = extent.width() + 2, h = extent.height() + 2;
  OIIO::ImageBuf mask(OIIO::ImageSpec(w, h, 1, OIIO::TypeDesc::FLOAT));
  OIIO::ImageBufAlgo::zero(mask);
  const int x = 1 - extent.xbegin, y = 1 - extent.ybegin;
  const float white = 1.0f;  // over zero, the blended value is the glyph coverage itself
  if (!OIIO::ImageBufAlgo::render_text(mask, x, y, text, pixelSize, fontPath, {&white, 1}))
    return fail("cannot render text with " + std::string(fontPath) + ": " + mask.geterror(),
                error, errorSize);
  auto* data = static_cast<float*>(std::malloc(size_t(w) * size_t(h) * sizeof(float)));
  if (!data) return fail("cannot render text: out of memory", error, errorSize);
  if (!mask.get_pixels(OIIO::ROI(0, w, 0, h), OIIO::TypeDesc::FLOAT, data)) {
    std::free(data);
    return fail("cannot render text: " + mask.geterror(), error, errorSize);
  }
  *width = w;
  *height = h;
  *originX = x;
  *baselineY = y;
  *coverage = data;
  return 0;
}

void tet_image_free(void* memory) { std::free(memory); }
}
