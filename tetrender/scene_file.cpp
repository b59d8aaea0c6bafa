// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/scene_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "io/raw_volume.h"
#include "io/transfer_function_json.h"
#include "mesh/option_error.h"
#include "tetrender/run_stats.h"

namespace tet {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// Reads one scene file's values, naming the file and the key in every error.
class Reader {
 public:
  Reader(const json& j, std::string source, std::string baseDir)
      : m_j(j), m_source(std::move(source)), m_base(std::move(baseDir)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error(m_source + ": " + key + ": " + what);
  }
  bool has(const char* key) const { return m_j.contains(key); }
  const json& at(const char* key) const { return m_j.at(key); }

  std::optional<double> number(const char* key) const {
    if (!has(key)) return std::nullopt;
    const json& v = at(key);
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(key, "must be a finite number");
    return v.get<double>();
  }
  std::optional<int> integer(const char* key) const {
    if (!has(key)) return std::nullopt;
    const json& v = at(key);
    if (!v.is_number_integer() || v.get<int64_t>() < INT32_MIN || v.get<int64_t>() > INT32_MAX)
      fail(key, "must be an integer");
    return int(v.get<int64_t>());
  }
  std::optional<bool> boolean(const char* key) const {
    if (!has(key)) return std::nullopt;
    if (!at(key).is_boolean()) fail(key, "must be true or false");
    return at(key).get<bool>();
  }
  std::optional<std::string> string(const char* key) const {
    if (!has(key)) return std::nullopt;
    if (!at(key).is_string()) fail(key, "must be a string");
    return at(key).get<std::string>();
  }
  std::optional<std::string> path(const char* key) const {
    auto s = string(key);
    if (!s) return s;
    if (s->empty()) fail(key, "must not be empty");
    const fs::path p(*s);
    return p.is_absolute() || m_base.empty() ? *s
                                             : (fs::path(m_base) / p).lexically_normal().string();
  }
  std::optional<glm::dvec3> vec3(const char* key) const {
    if (!has(key)) return std::nullopt;
    const json& v = at(key);
    if (!v.is_array() || v.size() != 3) fail(key, "must be an array of three numbers");
    glm::dvec3 out;
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
        fail(key, "must be an array of three finite numbers");
      out[i] = v[i].get<double>();
    }
    return out;
  }
  template <class E>
  std::optional<E> choice(const char* key, std::span<const EnumName<E>> table) const {
    auto s = string(key);
    if (!s) return std::nullopt;
    auto value = parseEnum<E>(table, *s);
    if (!value) fail(key, "'" + *s + "' is not " + enumChoices<E>(table));
    return value;
  }
  const std::string& source() const { return m_source; }

 private:
  const json& m_j;
  std::string m_source;
  std::string m_base;
};

const std::set<std::string>& knownKeys() {
  static const std::set<std::string> keys = {
      "mesh",       "field",        "dims",    "type",         "split",
      "spacing",    "origin",       "tf",      "view",         "eye",
      "target",     "up",           "fov",     "ortho_height", "size",
      "backend",    "integrator",   "samples", "table_size",   "unit_distance",
      "background", "termination",  "cull",    "threads",      "quality",
      "max_volume", "keep_boundary"};
  return keys;
}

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
  for (const auto& [key, value] : j.items())
    if (!knownKeys().count(key)) throw std::runtime_error(source + ": unknown key '" + key + "'");
  const Reader r(j, source, baseDir);
  SceneSpec spec;
  if (auto m = r.path("mesh")) spec.mesh = *m;
  if (auto f = r.string("field")) spec.read.field = *f;
  if (auto d = r.string("dims")) {
    spec.read.raw.dims = parseDims(*d);
    if (!spec.read.raw.dims) r.fail("dims", "'" + *d + "' is not NXxNYxNZ");
  }
  spec.read.raw.type = r.choice<RawType>("type", kRawTypeNames);
  if (auto s = r.choice<GridSplit>("split", kGridSplitNames)) spec.read.raw.split = *s;
  if (auto v = r.vec3("spacing")) spec.read.raw.spacing = *v;
  if (auto v = r.vec3("origin")) spec.read.raw.origin = *v;
  if (auto q = r.number("quality")) spec.read.tetgen.quality = *q;
  if (auto v = r.number("max_volume")) {
    if (!(*v > 0.0)) r.fail("max_volume", "must be positive");
    spec.read.tetgen.maxVolume = *v;
  }
  if (auto k = r.boolean("keep_boundary")) spec.read.tetgen.keepBoundary = *k;
  if (r.has("tf")) {
    const json& tf = r.at("tf");
    if (tf.is_string()) {
      spec.tfPath = r.path("tf");
    } else if (tf.is_object() || tf.is_array()) {
      spec.tf = parseTransferFunctionJson(tf.dump(), source + ": tf");
    } else {
      r.fail("tf", "must be a ParaView preset object or the path of a preset file");
    }
  }
  spec.view = r.choice<ViewPreset>("view", kViewPresetNames);
  spec.eye = r.vec3("eye");
  spec.target = r.vec3("target");
  spec.up = r.vec3("up");
  if (auto v = r.number("fov")) spec.fovDeg = *v;
  spec.orthoHeight = r.number("ortho_height");
  if (r.has("size")) {
    const json& s = r.at("size");
    if (s.is_string()) {
      int w = 0, h = 0;
      char x = 0, rest = 0;
      std::istringstream in(s.get<std::string>());
      if (!(in >> w >> x >> h) || x != 'x' || (in >> rest)) r.fail("size", "must be \"WxH\"");
      spec.width = w;
      spec.height = h;
    } else if (s.is_array() && s.size() == 2 && s[0].is_number_integer() &&
               s[1].is_number_integer() && s[0].get<int64_t>() > 0 && s[1].get<int64_t>() > 0 &&
               s[0].get<int64_t>() <= 1 << 20 && s[1].get<int64_t>() <= 1 << 20) {
      spec.width = int(s[0].get<int64_t>());
      spec.height = int(s[1].get<int64_t>());
    } else {
      r.fail("size", "must be [width, height] in pixels (1 to 1048576) or \"WxH\"");
    }
  }
  if (auto b = r.choice<BackendKind>("backend", kBackendNames)) spec.backend = *b;
  if (auto i = r.choice<IntegratorKind>("integrator", kIntegratorNames)) spec.integrator = *i;
  if (auto n = r.integer("samples")) spec.samples = *n;
  if (auto n = r.integer("table_size")) spec.tableSize = *n;
  spec.unitDistance = r.number("unit_distance");
  if (auto v = r.vec3("background")) spec.background = *v;
  if (auto v = r.number("termination")) spec.termination = *v;
  if (auto c = r.boolean("cull")) spec.cull = *c;
  if (auto n = r.integer("threads")) spec.threads = *n;
  try {
    validateSceneSpec(spec);
  } catch (const OptionError& e) {
    throw std::runtime_error(source + ": " + e.what());
  }
  return spec;
}

SceneSpec readSceneFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open scene file");
  std::ostringstream text;
  text << in.rdbuf();
  if (text.str().size() > (64u << 20)) throw std::runtime_error(path + ": scene file over 64 MiB");
  return parseSceneJson(text.str(), path, fs::path(path).parent_path().string());
}

std::string sceneJson(const SceneSpec& spec, const Scene& scene, const std::string& baseDir) {
  json j;
  if (!spec.mesh.empty()) j["mesh"] = relativePath(spec.mesh, baseDir);
  if (!spec.read.field.empty()) j["field"] = spec.read.field;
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
  if (scene.threads > 0) j["threads"] = scene.threads;
  return j.dump(2) + "\n";
}

void writeSceneFile(const std::string& path, const SceneSpec& spec, const Scene& scene) {
  const fs::path dir = fs::path(path).parent_path();
  writeTextFile(path, sceneJson(spec, scene, dir.empty() ? "." : dir.string()));
}

}  // namespace tet
