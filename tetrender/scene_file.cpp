// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/scene_file.h"

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "io/raw_volume.h"
#include "io/transfer_function_json.h"
#include "mesh/option_error.h"
#include "tetrender/run_stats.h"
#include "tetrender/settings.h"

namespace tet {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json vec(const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); }

std::string relativePath(const std::string& path, const std::string& baseDir) {
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec);
  if (ec) return path;
  if (baseDir.empty()) return abs.lexically_normal().string();
  const fs::path base = fs::absolute(baseDir, ec);
  if (ec) return abs.string();
  const fs::path rel = abs.lexically_normal().lexically_relative(base.lexically_normal());
  return rel.empty() ? abs.string() : rel.string();
}

}  // namespace

SceneSpec parseSceneJson(const std::string& text, const std::string& source,
                         const std::string& baseDir) {
  json j;
  try {
    j = json::parse(text);
  } catch (const std::exception&) {
    throw std::runtime_error(source + ": not valid JSON");
  }
  if (!j.is_object()) throw std::runtime_error(source + ": a scene file is one JSON object");
  // A path as written, or against the scene file's folder when relative.
  const auto resolve = [&](const std::string& path) {
    const fs::path p(path);
    return p.is_absolute() || baseDir.empty() ? path
                                              : (fs::path(baseDir) / p).lexically_normal().string();
  };
  SceneSpec spec;
  for (const auto& [key, value] : j.items()) {
    const Setting* setting = findSetting(key);
    if (key != "mesh" && !(setting && (setting->places & kInSceneFile)))
      throw std::runtime_error(source + ": unknown key '" + key + "'");
    try {
      if (key == "mesh") {
        if (!value.is_string() || value.get<std::string>().empty())
          throw SettingError(key, "must be the path of a mesh file", true);
        spec.mesh = resolve(value.get<std::string>());
      } else if (key == "tf" && (value.is_object() || value.is_array())) {
        spec.tfPath.reset();
        spec.tf = parseTransferFunctionJson(value.dump(), source + ": tf");
      } else if (key == "tf" && !value.is_string()) {
        throw SettingError(key, "must be a ParaView preset object or the path of a preset file",
                           true);
      } else {
        SettingValue v = settingFromJson(*setting, value);
        if (setting->kind == SettingKind::kPath) v = resolve(std::get<std::string>(v));
        storeSetting(spec, *setting, v);
      }
    } catch (const OptionError& e) {
      throw std::runtime_error(source + ": " + e.what());
    }
  }
  try {
    validateSceneSpec(spec);
  } catch (const OptionError& e) {
    throw std::runtime_error(source + ": " + e.what());
  }
  return spec;
}

namespace {

// Whether `path` holds a scene file rather than an image (readSceneFile()'s rule).
bool isSceneText(const std::string& path, std::ifstream& in) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".json") return true;
  char c = 0;
  while (in.get(c) && std::isspace(static_cast<unsigned char>(c))) {
  }
  const bool brace = in && c == '{';
  in.clear();
  in.seekg(0);
  return brace;
}

}  // namespace

const char* tetrenderVersion() { return TET_VERSION; }

ImageTexts sceneImageTexts(const SceneSpec& spec, const Scene& scene) {
  return {{kImageSceneKey, sceneJson(spec, scene, "")}, {kImageVersionKey, tetrenderVersion()}};
}

StoredScene readImageScene(const std::string& path) {
  StoredScene stored;
  const auto json = readImageText(path, kImageSceneKey);
  if (!json)
    throw std::runtime_error(path + ": no tetrender scene in the image's metadata (only images "
                                    "written by tetrender render hold one)");
  stored.json = *json;
  stored.version = readImageText(path, kImageVersionKey).value_or("");
  return stored;
}

SceneSpec readSceneFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open scene file");
  if (!isSceneText(path, in)) {
    StoredScene stored;
    try {
      stored = readImageScene(path);
    } catch (const std::runtime_error& e) {
      if (std::string(e.what()).find(": cannot read image") == std::string::npos) throw;
      throw std::runtime_error(path + ": neither a scene file (JSON) nor an image");
    }
    return parseSceneJson(stored.json, path, fs::path(path).parent_path().string());
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (text.str().size() > (64u << 20)) throw std::runtime_error(path + ": scene file over 64 MiB");
  return parseSceneJson(text.str(), path, fs::path(path).parent_path().string());
}

std::string sceneJson(const SceneSpec& spec, const Scene& scene, const std::string& baseDir) {
  json j;
  if (!spec.mesh.empty()) j["mesh"] = relativePath(spec.mesh, baseDir);
  if (!spec.read.field.empty()) j["field"] = spec.read.field;
  if (spec.read.cellToPoint) j["cell_to_point"] = true;
  const RawVolumeOptions& raw = spec.read.raw;
  if (raw.dims)
    j["dims"] = std::to_string(raw.dims->nx) + "x" + std::to_string(raw.dims->ny) + "x" +
                std::to_string(raw.dims->nz);
  if (raw.type) j["type"] = rawTypeName(*raw.type);
  if (raw.split != RawVolumeOptions{}.split) j["split"] = gridSplitName(raw.split);
  if (raw.spacing != RawVolumeOptions{}.spacing) j["spacing"] = vec(raw.spacing);
  if (raw.origin != RawVolumeOptions{}.origin) j["origin"] = vec(raw.origin);
  const TetGenOptions tetgenDefaults = MeshReadOptions{}.tetgen;
  if (spec.read.tetgen.quality != tetgenDefaults.quality) j["quality"] = spec.read.tetgen.quality;
  if (spec.read.tetgen.maxVolume > 0.0) j["max_volume"] = spec.read.tetgen.maxVolume;
  if (spec.read.tetgen.keepBoundary) j["keep_boundary"] = true;
  j["tf"] = json::parse(transferFunctionJson(scene.tf));
  const CameraSpec& c = scene.camera;
  j["eye"] = vec(c.eye);
  j["target"] = vec(c.target);
  j["up"] = vec(c.up);
  if (c.orthographic)
    j["ortho_height"] = c.heightWorld;
  else
    j["fov"] = c.fovDeg;
  j["size"] = json::array({c.width, c.height});
  j["backend"] = backendName(scene.backend);
  j["integrator"] = integratorName(scene.integrator.kind);
  if (scene.integrator.kind == IntegratorKind::kSamples) j["samples"] = scene.integrator.samples;
  if (scene.integrator.kind == IntegratorKind::kPreintegrated)
    j["table_size"] = scene.integrator.tableSize;
  j["unit_distance"] = scene.integrator.unitDistance;
  j["background"] = vec(scene.background);
  j["termination"] = scene.render.termination;
  if (!scene.source.cull) j["cull"] = false;
  if (scene.source.simd != SimdChoice::kAuto)
    j["simd"] = enumName<SimdChoice>(kSimdNames, scene.source.simd);
  if (scene.threads > 0) j["threads"] = scene.threads;
  if (scene.legend) j["legend"] = true;
  if (spec.orbit > 0) j["orbit"] = spec.orbit;
  if (spec.fps != SceneSpec{}.fps) j["fps"] = spec.fps;
  return j.dump(2) + "\n";
}

void writeSceneFile(const std::string& path, const SceneSpec& spec, const Scene& scene) {
  const fs::path dir = fs::path(path).parent_path();
  writeTextFile(path, sceneJson(spec, scene, dir.empty() ? "." : dir.string()));
}

}  // namespace tet
