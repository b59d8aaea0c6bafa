// SPDX-License-Identifier: AGPL-3.0-or-later
// The image plugin: the one file that includes OpenImageIO (see io/image_plugin.h).
#include <OpenImageIO/filesystem.h>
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
                    const float* pixels, unsigned char** bytes, size_t* size, char* error,
                    size_t errorSize) {
  *bytes = nullptr;
  *size = 0;
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return fail("no image writer for this file extension", error, errorSize);
  OIIO::ImageSpec spec(width, height, channels,
                       floatPixels ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  if (channels == 4) spec.alpha_channel = 3;  // premultiplied, as OIIO assumes by default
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

void tet_image_free(void* memory) { std::free(memory); }
}
