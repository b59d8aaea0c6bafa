// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "io/atomic_file.h"

namespace tet {
namespace {

bool isFloatFormat(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".exr" || ext == ".hdr" || ext == ".pfm";
}

}  // namespace

void checkImageWritable(const std::string& path) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw std::runtime_error(path + ": no image writer for this file extension");
  const auto dir = std::filesystem::path(path).parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir))
    throw std::runtime_error(path + ": folder '" + dir.string() + "' does not exist");
}

void writeImage(const std::string& path, const Image& image, const glm::dvec3& background,
                bool alpha) {
  checkImageWritable(path);
  const int channels = alpha ? 4 : 3;
  std::vector<float> pixels;
  if (alpha) {
    pixels = image.rgba;
  } else {
    pixels = image.composited(background);
  }
  for (float& v : pixels) v = std::clamp(v, 0.0f, 1.0f);

  // Same folder, so the rename is atomic; keep the extension, OIIO picks the format by it.
  const std::filesystem::path target(path);
  const std::filesystem::path tmp = temporaryBeside(target);
  auto out = OIIO::ImageOutput::create(tmp.string());
  if (!out) throw std::runtime_error(path + ": no image writer for this file extension");
  OIIO::ImageSpec spec(image.width, image.height, channels,
                       isFloatFormat(path) ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  if (alpha) spec.alpha_channel = 3;  // premultiplied, as OIIO assumes by default
  if (!out->open(tmp.string(), spec))
    throw std::runtime_error(path + ": cannot write: " + out->geterror());
  const bool ok = out->write_image(OIIO::TypeDesc::FLOAT, pixels.data());
  const bool closed = out->close();
  if (!ok || !closed) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path + ": write failed: " + out->geterror());
  }
  commitTemporary(tmp, target);
}

Image readImage(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<float> data(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data.data()))
    throw std::runtime_error(path + ": cannot read image: " + in->geterror());
  Image image(spec.width, spec.height);
  for (size_t i = 0; i < size_t(spec.width) * spec.height; ++i) {
    for (int c = 0; c < 3; ++c)
      image.rgba[i * 4 + c] = data[i * spec.nchannels + std::min(c, spec.nchannels - 1)];
    image.rgba[i * 4 + 3] = spec.nchannels >= 4 ? data[i * spec.nchannels + 3] : 1.0f;
  }
  return image;
}

}  // namespace tet
