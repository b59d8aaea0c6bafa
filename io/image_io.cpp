// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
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

std::runtime_error systemError(const std::string& path, const std::string& what) {
  return std::runtime_error(path + ": " + what + ": " + std::strerror(errno));
}

/// Writes `bytes` to a new file `tmp`, every write and the final flush to the disk checked
/// (a full disk fails here, not silently later); removes `tmp` on failure.
void writeFileBytes(const std::filesystem::path& tmp, const std::vector<unsigned char>& bytes,
                    const std::string& target) {
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw systemError(target, "cannot write");
  for (size_t at = 0; at < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + at, bytes.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const auto error = systemError(target, "write failed");
      ::close(fd);
      std::filesystem::remove(tmp);
      throw error;
    }
    at += size_t(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const auto error = systemError(target, "write failed");
    std::filesystem::remove(tmp);
    throw error;
  }
}

}  // namespace

void checkImageWritable(const std::string& path) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw std::runtime_error(path + ": no image writer for this file extension");
  const auto dir = std::filesystem::path(path).parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir))
    throw std::runtime_error(path + ": folder '" + dir.string() + "' does not exist");
  // The temporary file writeImage() will write, created and removed: the folder's
  // permissions, a read-only or pseudo file system, all answered before any work.
  const auto probe = temporaryBeside(path);
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw systemError(path, "cannot write in its folder");
  ::close(fd);
  std::filesystem::remove(probe);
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
  // Encoded in memory where the format allows, and written by writeFileBytes(): OIIO's PNG
  // writer does not report a failed write (a full disk left a truncated file behind).
  OIIO::Filesystem::IOVecOutput memory;
  const bool inMemory = out->supports("ioproxy") && out->set_ioproxy(&memory);
  if (!out->open(tmp.string(), spec))
    throw std::runtime_error(path + ": cannot write: " + out->geterror());
  const bool ok = out->write_image(OIIO::TypeDesc::FLOAT, pixels.data());
  const bool closed = out->close();
  if (!ok || !closed) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path + ": write failed: " + out->geterror());
  }
  if (inMemory) writeFileBytes(tmp, memory.buffer(), path);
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
