// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/image_io.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "io/atomic_file.h"
#include "io/image_plugin.h"
#include "io/png_file.h"

namespace tet {
namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext;
}

bool isFloatFormat(const std::string& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".exr" || ext == ".hdr" || ext == ".pfm";
}

// The formats whose OpenImageIO writers keep an attribute of any name (PNG as a tEXt chunk,
// EXR as a string attribute); the others (TIFF, JPEG, …) write only the tags they know.
bool keepsAnyAttribute(const std::string& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".png" || ext == ".exr";
}

constexpr const char* kDescription = "ImageDescription";

std::runtime_error systemError(const std::string& path, const std::string& what) {
  return std::runtime_error(path + ": " + what + ": " + std::strerror(errno));
}

/// Writes `bytes` to a new file `tmp`, every write and the final flush to the disk checked
/// (a full disk fails here, not silently later); removes `tmp` on failure.
void writeFileBytes(const std::filesystem::path& tmp, const unsigned char* bytes, size_t size,
                    const std::string& target) {
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw systemError(target, "cannot write");
  for (size_t at = 0; at < size;) {
    const ssize_t n = ::write(fd, bytes + at, size - at);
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

// The plugin's functions, opened once (io/image_plugin.h says why it is a plugin).
struct Plugin {
  decltype(&tet_image_can_write) canWrite = nullptr;
  decltype(&tet_image_write) write = nullptr;
  decltype(&tet_image_read) read = nullptr;
  decltype(&tet_image_read_text) readText = nullptr;
  decltype(&tet_image_render_text) renderText = nullptr;
  decltype(&tet_image_free) release = nullptr;
};

#if defined(TET_IMAGE_LINKED)
// The sanitizer build links the plugin's code in (io/CMakeLists.txt says why).
const Plugin& plugin() {
  static const Plugin linked{&tet_image_can_write, &tet_image_write,       &tet_image_read,
                             &tet_image_read_text,  &tet_image_render_text, &tet_image_free};
  return linked;
}
#else
// Where the plugin may be: beside the library or program holding this code (installed:
// <libdir>/tetrender/ next to libtetrender.so, or from <prefix>/bin), then the build tree's
// and the configured install's own paths.
std::vector<std::filesystem::path> pluginCandidates() {
  std::vector<std::filesystem::path> out;
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&pluginCandidates), &info) && info.dli_fname) {
    const std::filesystem::path here = std::filesystem::path(info.dli_fname).parent_path();
    out.push_back(here / "tetrender" / TET_IMAGE_PLUGIN_NAME);
    out.push_back(here / ".." / "lib" / "tetrender" / TET_IMAGE_PLUGIN_NAME);
  }
  out.emplace_back(TET_IMAGE_PLUGIN_BUILD_PATH);
  out.emplace_back(TET_IMAGE_PLUGIN_INSTALL_PATH);
  return out;
}

const Plugin& plugin() {
  static Plugin loaded;
  static std::string failure;
  static std::once_flag once;
  std::call_once(once, [] {
    std::string tried;
    for (const auto& path : pluginCandidates()) {
      void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) {
        if (std::filesystem::exists(path)) tried.append(" ").append(dlerror()).append(";");
        continue;
      }
      loaded.canWrite = reinterpret_cast<decltype(loaded.canWrite)>(dlsym(handle, "tet_image_can_write"));
      loaded.write = reinterpret_cast<decltype(loaded.write)>(dlsym(handle, "tet_image_write"));
      loaded.read = reinterpret_cast<decltype(loaded.read)>(dlsym(handle, "tet_image_read"));
      loaded.readText =
          reinterpret_cast<decltype(loaded.readText)>(dlsym(handle, "tet_image_read_text"));
      loaded.renderText =
          reinterpret_cast<decltype(loaded.renderText)>(dlsym(handle, "tet_image_render_text"));
      loaded.release = reinterpret_cast<decltype(loaded.release)>(dlsym(handle, "tet_image_free"));
      if (loaded.canWrite && loaded.write && loaded.read && loaded.readText &&
          loaded.renderText && loaded.release)
        return;
      tried.append(" ").append(path.string()).append(" lacks the image functions;");
      loaded = Plugin{};
    }
    failure = "image support (" + std::string(TET_IMAGE_PLUGIN_NAME) +
              ", OpenImageIO) not found beside the program or in " + TET_IMAGE_PLUGIN_INSTALL_PATH +
              tried;
  });
  if (!loaded.write) throw std::runtime_error(failure);
  return loaded;
}
#endif

}  // namespace

void checkImageWritable(const std::string& path) {
  char error[512];
  // PNG is always writable: without alpha by encodePngRgb8(), with it by the plugin, whose
  // PNG writer every OpenImageIO build has; so a render to .png never waits for the plugin.
  if (lowerExtension(path) != ".png" && plugin().canWrite(path.c_str(), error, sizeof error) != 0)
    throw std::runtime_error(path + ": " + error);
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
                bool alpha, const ImageTexts& texts, PngEncoder png) {
  checkImageWritable(path);
  const int channels = alpha ? 4 : 3;
  std::vector<float> pixels;
  if (alpha) {
    pixels = image.rgba;
  } else {
    pixels = image.composited(background);
  }
  for (float& v : pixels) v = std::clamp(v, 0.0f, 1.0f);

  // Same folder, so the rename is atomic; keep the extension, the writer goes by it.
  const std::filesystem::path target(path);
  const std::filesystem::path tmp = temporaryBeside(target);
  if (!alpha && png == PngEncoder::kOwn && lowerExtension(path) == ".png") {
    // The default output, encoded here (io/png_file.h says why): the plugin is not loaded.
    const std::vector<uint8_t> bytes = encodePngRgb8(image.width, image.height, pixels.data(), texts);
    writeFileBytes(tmp, bytes.data(), bytes.size(), path);
    commitTemporary(tmp, target);
    return;
  }
  const Plugin& p = plugin();
  unsigned char* bytes = nullptr;
  size_t size = 0;
  char error[512];
  std::vector<std::string> names, values;
  if (keepsAnyAttribute(path)) {
    for (const auto& [name, value] : texts) {
      names.push_back(name);
      values.push_back(value);
    }
  } else if (!texts.empty()) {
    nlohmann::json all = nlohmann::json::object();
    for (const auto& [name, value] : texts) all[name] = value;
    names.push_back(kDescription);
    values.push_back(all.dump());
  }
  std::vector<const char*> namePointers, valuePointers;
  for (size_t i = 0; i < names.size(); ++i) {
    namePointers.push_back(names[i].c_str());
    valuePointers.push_back(values[i].c_str());
  }
  if (p.write(tmp.c_str(), image.width, image.height, channels, isFloatFormat(path),
              pixels.data(), int(names.size()), namePointers.data(), valuePointers.data(), &bytes,
              &size, error, sizeof error) != 0) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path + ": " + error);
  }
  // Encoded in memory where the format allows, and written by writeFileBytes(): OIIO's PNG
  // writer does not report a failed write (a full disk left a truncated file behind).
  if (bytes) {
    const std::unique_ptr<unsigned char, decltype(p.release)> owned(bytes, p.release);
    writeFileBytes(tmp, bytes, size, path);
  }
  commitTemporary(tmp, target);
}

Image readImage(const std::string& path) {
  const Plugin& p = plugin();
  int width = 0, height = 0, channels = 0;
  float* data = nullptr;
  char error[512];
  if (p.read(path.c_str(), &width, &height, &channels, &data, error, sizeof error) != 0)
    throw std::runtime_error(path + ": " + error);
  const std::unique_ptr<float, decltype(p.release)> owned(data, p.release);
  Image image(width, height);
  for (size_t i = 0; i < size_t(width) * height; ++i) {
    for (int c = 0; c < 3; ++c)
      image.rgba[i * 4 + c] = data[i * channels + std::min(c, channels - 1)];
    image.rgba[i * 4 + 3] = channels >= 4 ? data[i * channels + 3] : 1.0f;
  }
  return image;
}

namespace {

// The text attribute `name` of the image, as the plugin reads it (nullopt: none).
std::optional<std::string> readAttribute(const Plugin& p, const std::string& path,
                                         const char* name) {
  char* value = nullptr;
  char error[512];
  if (p.readText(path.c_str(), name, &value, error, sizeof error) != 0)
    throw std::runtime_error(path + ": " + error);
  if (!value) return std::nullopt;
  const std::unique_ptr<char, decltype(p.release)> owned(value, p.release);
  return std::string(value);
}

}  // namespace

std::optional<std::string> readImageText(const std::string& path, const std::string& name) {
  const Plugin& p = plugin();
  if (auto value = readAttribute(p, path, name.c_str())) return value;
  // Formats that keep only known tags hold every text in one JSON object (writeImage()).
  const auto description = readAttribute(p, path, kDescription);
  if (!description) return std::nullopt;
  const nlohmann::json all = nlohmann::json::parse(*description, nullptr, false);
  if (!all.is_object() || !all.contains(name) || !all[name].is_string()) return std::nullopt;
  return all[name].get<std::string>();
}

TextMask renderText(const std::string& text, int pixelSize) {
  if (!std::filesystem::exists(kTextFont))
    throw std::runtime_error(std::string("font ") + kTextFont +
                             " not found (Debian package fonts-dejavu-core)");
  const Plugin& p = plugin();
  TextMask mask;
  float* coverage = nullptr;
  char error[512];
  if (p.renderText(text.c_str(), kTextFont, pixelSize, &mask.width, &mask.height, &mask.originX,
                   &mask.baselineY, &coverage, error, sizeof error) != 0)
    throw std::runtime_error(error);
  const std::unique_ptr<float, decltype(p.release)> owned(coverage, p.release);
  mask.coverage.assign(coverage, coverage + size_t(mask.width) * mask.height);
  return mask;
}

}  // namespace tet
