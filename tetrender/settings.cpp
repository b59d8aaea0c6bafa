// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/settings.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <type_traits>

#include "io/raw_volume.h"
#include "render/preintegrated_integrator.h"

namespace tet {
namespace {

using nlohmann::json;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string number(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

template <class E>
std::vector<std::string> names(std::span<const EnumName<E>> table) {
  std::vector<std::string> out;
  for (const auto& entry : table) out.emplace_back(entry.name);
  return out;
}

template <class E>
E choice(std::span<const EnumName<E>> table, const SettingValue& v) {
  return *parseEnum<E>(table, std::get<std::string>(v));  // checked against the choices
}

double asNumber(const SettingValue& v) { return std::get<double>(v); }
int asInt(const SettingValue& v) { return int(std::get<int64_t>(v)); }
const glm::dvec3& asVec3(const SettingValue& v) { return std::get<glm::dvec3>(v); }
const std::string& asText(const SettingValue& v) { return std::get<std::string>(v); }

template <class T>
std::optional<SettingValue> some(const std::optional<T>& v) {
  if (!v) return std::nullopt;
  return SettingValue(*v);
}

// GCC 12 warns about every member a designated initializer leaves to its default member
// initializer, which is what designated initializers are for here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
std::vector<Setting> makeSettings() {
  const unsigned all = kEverywhere;
  const unsigned files = kOnCommandLine | kInSceneFile | kInPython;  // not per viewer request
  std::vector<Setting> s;
  const auto add = [&](Setting setting) { s.push_back(std::move(setting)); };
  add({.key = "field", .kind = SettingKind::kText, .places = files, .valueName = "NAME",
       .help = "point or cell array used as the scalar: NAME, point:NAME or cell:NAME (a "
               "name both have: the point array), NAME:0|1|2|x|y|z a component, NAME:mag the "
               "magnitude (a vector's default); a surface: its analytic field",
       .defaultText = "the first point array, else the first cell array (a surface: "
                      "boundary-distance)",
       .reader = true,
       .store = [](SceneSpec& p, const SettingValue& v) { p.read.field = asText(v); }});
  add({.key = "cell_to_point", .kind = SettingKind::kSwitch, .places = files, .valueName = "",
       .help = "convert the cell array to point data as ParaView's Cell Data to Point Data "
               "does (each point: the mean of the values of the cells using it) instead of "
               "rendering it constant over each cell",
       .reader = true,
       .store = [](SceneSpec& p, const SettingValue& v) {
         p.read.cellToPoint = std::get<bool>(v);
       }});
  add({.key = "tf", .kind = SettingKind::kPath, .places = files,
       .valueName = "FILE.json",
       .help = "transfer function, ParaView preset JSON (docs/conventions.md §4)",
       .defaultText = "Cool to Warm, opacity ramp over the scalar range",
       .store = [](SceneSpec& p, const SettingValue& v) {
         p.tf.reset();
         p.tfPath = asText(v);
       }});
  add({.key = "view", .kind = SettingKind::kChoice, .places = files, .valueName = "",
       .help = "camera preset around the bounds, as ParaView's view directions (+x: looking "
               "along +X)",
       .defaultText = "-z", .choices = names<ViewPreset>(kViewPresetNames),
       .store = [](SceneSpec& p, const SettingValue& v) {
         p.view = choice<ViewPreset>(kViewPresetNames, v);
       }});
  add({.key = "eye", .kind = SettingKind::kVec3, .places = all, .valueName = "X,Y,Z",
       .help = "camera position", .defaultText = "fits the whole mesh in view",
       .store = [](SceneSpec& p, const SettingValue& v) { p.eye = asVec3(v); },
       .held = [](const SceneSpec& p) { return some(p.eye); }});
  add({.key = "target", .kind = SettingKind::kVec3, .places = all, .valueName = "X,Y,Z",
       .help = "point the camera looks at", .defaultText = "centre of the bounding box",
       .store = [](SceneSpec& p, const SettingValue& v) { p.target = asVec3(v); },
       .held = [](const SceneSpec& p) { return some(p.target); }});
  add({.key = "up", .kind = SettingKind::kVec3, .places = all, .valueName = "X,Y,Z",
       .help = "camera up vector", .defaultText = "0,1,0",
       .store = [](SceneSpec& p, const SettingValue& v) { p.up = asVec3(v); },
       .held = [](const SceneSpec& p) { return some(p.up); }});
  add({.key = "fov", .kind = SettingKind::kNumber, .places = all, .valueName = "DEG",
       .help = "vertical field of view in degrees", .defaultText = "30", .lo = 0.0,
       .hi = 180.0, .loOpen = true, .hiOpen = true, .unit = "degrees",
       .store = [](SceneSpec& p, const SettingValue& v) { p.fovDeg = asNumber(v); },
       .held = [](const SceneSpec& p) { return std::optional<SettingValue>(p.fovDeg); }});
  add({.key = "ortho_height", .kind = SettingKind::kNumber, .places = all, .valueName = "H",
       .help = "orthographic camera with this world height of the image", .lo = 0.0,
       .hi = kInf, .loOpen = true,
       .store = [](SceneSpec& p, const SettingValue& v) { p.orthoHeight = asNumber(v); },
       .held = [](const SceneSpec& p) { return some(p.orthoHeight); }});
  add({.key = "size", .kind = SettingKind::kSize, .places = all, .valueName = "WxH",
       .help = "image size in pixels", .defaultText = "512x512", .lo = 1, .hi = 65536,
       .store =
           [](SceneSpec& p, const SettingValue& v) {
             const auto& [w, h] = std::get<std::pair<int64_t, int64_t>>(v);
             p.width = int(w);
             p.height = int(h);
           },
       .held = [](const SceneSpec& p) {
         return std::optional<SettingValue>(std::pair<int64_t, int64_t>(p.width, p.height));
       }});
  add({.key = "unit_distance", .kind = SettingKind::kNumber, .places = all, .valueName = "U",
       .help = "world length over which opacity α gives extinction α/U",
       .defaultText = "bounding-box diagonal / 100", .lo = 0.0, .hi = kInf, .loOpen = true,
       .store = [](SceneSpec& p, const SettingValue& v) { p.unitDistance = asNumber(v); },
       .held = [](const SceneSpec& p) { return some(p.unitDistance); }});
  add({.key = "background", .kind = SettingKind::kVec3, .places = files, .valueName = "R,G,B",
       .help = "background colour, linear", .defaultText = "0,0,0",
       .store = [](SceneSpec& p, const SettingValue& v) { p.background = asVec3(v); },
       .held = [](const SceneSpec& p) { return std::optional<SettingValue>(p.background); }});
  add({.key = "backend", .kind = SettingKind::kChoice, .places = all, .valueName = "NAME",
       .help = "how rays find their tetrahedra", .defaultText = "walk",
       .choices = names<BackendKind>(kBackendNames),
       .store = [](SceneSpec& p, const SettingValue& v) {
         p.backend = choice<BackendKind>(kBackendNames, v);
       }});
  add({.key = "integrator", .kind = SettingKind::kChoice, .places = all, .valueName = "NAME",
       .help = "", .defaultText = "exact", .choices = names<IntegratorKind>(kIntegratorNames),
       .store = [](SceneSpec& p, const SettingValue& v) {
         p.integrator = choice<IntegratorKind>(kIntegratorNames, v);
       }});
  add({.key = "simd", .kind = SettingKind::kChoice, .places = files, .valueName = "NAME",
       .help = "the walk's kernel: auto (the widest this CPU runs), avx512 or avx2 "
               "(eight-ray packets), sse2 (one ray at a time); the image is the same",
       .defaultText = "auto", .choices = names<SimdChoice>(kSimdNames),
       .store = [](SceneSpec& p, const SettingValue& v) {
         p.simd = choice<SimdChoice>(kSimdNames, v);
       }});
  add({.key = "samples", .kind = SettingKind::kInteger, .places = all, .valueName = "N",
       .help = "samples per tetrahedron for the samples integrator", .defaultText = "8",
       .lo = 1, .hi = 1 << 20,
       .store = [](SceneSpec& p, const SettingValue& v) { p.samples = asInt(v); },
       .held = [](const SceneSpec& p) { return std::optional<SettingValue>(int64_t(p.samples)); }});
  add({.key = "table_size", .kind = SettingKind::kInteger, .places = all, .valueName = "N",
       .help = "preintegrated: scalar nodes per pre-integration table axis",
       .defaultText = "128", .lo = 2, .hi = PreintegratedIntegrator::kMaxTableSize,
       .store = [](SceneSpec& p, const SettingValue& v) { p.tableSize = asInt(v); },
       .held = [](const SceneSpec& p) {
         return std::optional<SettingValue>(int64_t(p.tableSize));
       }});
  add({.key = "termination", .kind = SettingKind::kNumber, .places = all, .valueName = "EPS",
       .help = "early ray termination once transmittance < EPS (0 = off)",
       .defaultText = "0.001953125 (1/512)", .lo = 0.0, .hi = 1.0,
       .store = [](SceneSpec& p, const SettingValue& v) { p.termination = asNumber(v); },
       .held = [](const SceneSpec& p) { return std::optional<SettingValue>(p.termination); }});
  add({.key = "cull", .kind = SettingKind::kSwitch, .places = files, .valueName = "",
       .help = "keep tetrahedra that cannot contribute (for checking culling)",
       .store = [](SceneSpec& p, const SettingValue& v) { p.cull = std::get<bool>(v); }});
  add({.key = "legend", .kind = SettingKind::kSwitch, .places = all, .valueName = "",
       .help = "draw a colour legend: the transfer function's colours and opacity as a bar "
               "at the right edge, with round tick values and the field's name",
       .store = [](SceneSpec& p, const SettingValue& v) { p.legend = std::get<bool>(v); }});
  add({.key = "orbit", .kind = SettingKind::kInteger, .places = files,
       .valueName = "N",
       .help = "N frames around the target, axis = up through it (frame k turned by 360°·k/N)",
       .lo = 1, .hi = 100000,
       .store = [](SceneSpec& p, const SettingValue& v) { p.orbit = asInt(v); },
       .held = [](const SceneSpec& p) {
         return p.orbit == 0 ? std::nullopt : std::optional<SettingValue>(int64_t(p.orbit));
       }});
  add({.key = "fps", .kind = SettingKind::kInteger, .places = kOnCommandLine | kInSceneFile,
       .valueName = "N", .help = "frames a second of a movie (--out .mp4, .webm)",
       .defaultText = "24", .lo = 1, .hi = 240,
       .store = [](SceneSpec& p, const SettingValue& v) { p.fps = asInt(v); },
       .held = [](const SceneSpec& p) { return std::optional<SettingValue>(int64_t(p.fps)); }});
  add({.key = "threads", .kind = SettingKind::kInteger, .places = files, .valueName = "N",
       .help = "worker threads", .defaultText = "all cores", .lo = 1, .hi = 1024,
       .store = [](SceneSpec& p, const SettingValue& v) { p.threads = asInt(v); },
       .held = [](const SceneSpec& p) {
         return p.threads == 0 ? std::nullopt : std::optional<SettingValue>(int64_t(p.threads));
       }});
  add({.key = "dims", .kind = SettingKind::kDims, .places = files, .valueName = "NXxNYxNZ",
       .help = ".raw volume: grid points", .defaultText = "from the file name", .lo = 1,
       .hi = 1 << 20, .reader = true,
       .store = [](SceneSpec& p, const SettingValue& v) {
         const auto& d = std::get<std::array<int64_t, 3>>(v);
         p.read.raw.dims = GridDims{uint32_t(d[0]), uint32_t(d[1]), uint32_t(d[2])};
       }});
  add({.key = "type", .kind = SettingKind::kChoice, .places = files, .valueName = "T",
       .help = ".raw volume", .defaultText = "from the file name",
       .choices = names<RawType>(kRawTypeNames), .reader = true,
       .store = [](SceneSpec& p, const SettingValue& v) {
         p.read.raw.type = choice<RawType>(kRawTypeNames, v);
       }});
  add({.key = "split", .kind = SettingKind::kChoice, .places = files, .valueName = "NAME",
       .help = "structured grids", .defaultText = "alt5",
       .choices = names<GridSplit>(kGridSplitNames), .reader = true,
       .store = [](SceneSpec& p, const SettingValue& v) {
         p.read.raw.split = choice<GridSplit>(kGridSplitNames, v);
       }});
  add({.key = "spacing", .kind = SettingKind::kVec3, .places = files, .valueName = "X,Y,Z",
       .help = ".raw volume: grid spacing", .defaultText = "1,1,1", .reader = true,
       .store = [](SceneSpec& p, const SettingValue& v) { p.read.raw.spacing = asVec3(v); }});
  add({.key = "origin", .kind = SettingKind::kVec3, .places = files, .valueName = "X,Y,Z",
       .help = ".raw volume: grid origin", .defaultText = "0,0,0", .reader = true,
       .store = [](SceneSpec& p, const SettingValue& v) { p.read.raw.origin = asVec3(v); }});
  // Surfaces meshed on the fly (the options `tetrender mesh` takes as its own flags).
  add({.key = "quality", .kind = SettingKind::kNumber, .places = kInSceneFile,
       .help = "surfaces: TetGen's radius-edge bound (0: no quality refinement)", .lo = 0.0,
       .hi = kInf, .reader = true,
       .store = [](SceneSpec& p, const SettingValue& v) { p.read.tetgen.quality = asNumber(v); }});
  add({.key = "max_volume", .kind = SettingKind::kNumber, .places = kInSceneFile,
       .help = "surfaces: largest tet volume", .lo = 0.0, .hi = kInf, .loOpen = true,
       .reader = true,
       .store = [](SceneSpec& p, const SettingValue& v) {
         p.read.tetgen.maxVolume = asNumber(v);
       }});
  add({.key = "keep_boundary", .kind = SettingKind::kSwitch, .places = kInSceneFile,
       .help = "surfaces: no Steiner points on the boundary", .reader = true,
       .store = [](SceneSpec& p, const SettingValue& v) {
         p.read.tetgen.keepBoundary = std::get<bool>(v);
       }});
  return s;
}
#pragma GCC diagnostic pop

[[noreturn]] void wrongKind(const Setting& s, const std::string& message) {
  throw SettingError(std::string(s.key), message, true);
}

std::string quoted(const std::string& text) { return "'" + text + "'"; }

// The whole text as one number (a leading '+' allowed); a double must be finite.
template <class T>
std::optional<T> parsed(std::string_view text) {
  T v{};
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  const auto [p, ec] = std::from_chars(b, e, v);
  if (b == e || ec != std::errc() || p != e) return std::nullopt;
  if constexpr (std::is_floating_point_v<T>)
    if (!std::isfinite(v)) return std::nullopt;
  return v;
}

// "A" + "x" + "B" (+ "x" + "C"): counts separated by 'x'.
template <size_t N>
std::optional<std::array<int64_t, N>> counts(const std::string& text) {
  std::array<int64_t, N> out{};
  size_t start = 0;
  for (size_t i = 0; i < N; ++i) {
    const size_t end = i + 1 < N ? text.find_first_of("xX", start) : text.size();
    if (end == std::string::npos) return std::nullopt;
    const auto v = parsed<int64_t>(std::string_view(text).substr(start, end - start));
    if (!v) return std::nullopt;
    out[i] = *v;
    start = end + 1;
  }
  return out;
}

bool inRange(const Setting& s, double v) {
  return (s.loOpen ? v > s.lo : v >= s.lo) && (s.hiOpen ? v < s.hi : v <= s.hi);
}

std::string rangeText(const Setting& s) {
  if (s.loOpen && s.lo == 0.0 && s.hi == kInf) return "must be positive";
  if (s.loOpen && s.hiOpen) {
    std::string text = "must be between " + number(s.lo) + " and " + number(s.hi);
    if (!s.unit.empty()) text.append(" ").append(s.unit);
    return text;
  }
  if (s.hi == kInf) return "must be at least " + number(s.lo);
  return "is outside [" + number(s.lo) + ", " + number(s.hi) + "]";
}

}  // namespace

std::string Setting::flagName() const {
  if (key == "cull") return "no-cull";
  std::string flag(key);
  for (char& c : flag)
    if (c == '_') c = '-';
  return flag;
}

std::string Setting::choiceList(std::string_view separator, std::string_view last) const {
  std::string out;
  for (size_t i = 0; i < choices.size(); ++i) {
    if (i > 0) out += (i + 1 == choices.size()) ? last : separator;
    out += choices[i];
  }
  return out;
}

const std::vector<Setting>& settings() {
  static const std::vector<Setting> table = makeSettings();
  return table;
}

const Setting* findSetting(std::string_view key) {
  for (const Setting& s : settings())
    if (s.key == key) return &s;
  return nullptr;
}

const Setting* findSettingByFlag(std::string_view flag) {
  for (const Setting& s : settings())
    if ((s.places & kOnCommandLine) && s.flagName() == flag) return &s;
  return nullptr;
}

SettingValue settingFromText(const Setting& s, const std::string& text) {
  SettingValue value;
  switch (s.kind) {
    case SettingKind::kNumber: {
      const auto v = parsed<double>(text);
      if (!v) wrongKind(s, quoted(text) + " is not a number");
      value = *v;
      break;
    }
    case SettingKind::kInteger: {
      const auto v = parsed<int64_t>(text);
      if (!v) wrongKind(s, quoted(text) + " is not a whole number");
      value = *v;
      break;
    }
    case SettingKind::kVec3: {
      glm::dvec3 v(0.0);
      size_t start = 0;
      int n = 0;
      bool ok = !text.empty();
      while (ok && start <= text.size()) {
        const size_t comma = std::min(text.find(',', start), text.size());
        const auto d = parsed<double>(std::string_view(text).substr(start, comma - start));
        ok = d && n < 3;
        if (ok) v[n++] = *d;
        start = comma + 1;
      }
      if (!ok || n != 3) wrongKind(s, quoted(text) + " is not three numbers X,Y,Z");
      value = v;
      break;
    }
    case SettingKind::kSize: {
      const auto v = counts<2>(text);
      if (!v) wrongKind(s, quoted(text) + " is not an image size WxH");
      value = std::pair<int64_t, int64_t>((*v)[0], (*v)[1]);
      break;
    }
    case SettingKind::kDims: {
      const auto v = counts<3>(text);
      if (!v) wrongKind(s, quoted(text) + " is not NXxNYxNZ");
      value = *v;
      break;
    }
    case SettingKind::kSwitch:
      if (text == "true" || text == "1" || text.empty())
        value = true;
      else if (text == "false" || text == "0")
        value = false;
      else
        wrongKind(s, quoted(text) + " is not true or false");
      break;
    case SettingKind::kChoice:
    case SettingKind::kText:
    case SettingKind::kPath:
      value = text;
      break;
  }
  checkSetting(s, value);
  return value;
}

SettingValue settingFromJson(const Setting& s, const json& j) {
  SettingValue value;
  switch (s.kind) {
    case SettingKind::kNumber:
      if (!j.is_number() || j.is_boolean() || !std::isfinite(j.get<double>()))
        wrongKind(s, "must be a finite number");
      value = j.get<double>();
      break;
    case SettingKind::kInteger:
      if (!j.is_number_integer() || j.is_boolean()) wrongKind(s, "must be an integer");
      if (j.is_number_unsigned() && j.get<uint64_t>() > uint64_t(INT64_MAX))
        value = int64_t(INT64_MAX);
      else
        value = j.get<int64_t>();
      break;
    case SettingKind::kVec3: {
      if (!j.is_array() || j.size() != 3) wrongKind(s, "must be an array of three numbers");
      glm::dvec3 v;
      for (int i = 0; i < 3; ++i) {
        if (!j[i].is_number() || j[i].is_boolean() || !std::isfinite(j[i].get<double>()))
          wrongKind(s, "must be an array of three finite numbers");
        v[i] = j[i].get<double>();
      }
      value = v;
      break;
    }
    case SettingKind::kSize:
    case SettingKind::kDims: {
      const size_t n = s.kind == SettingKind::kSize ? 2 : 3;
      const char* shape = n == 2 ? "must be [width, height] in pixels or \"WxH\""
                                 : "must be [nx, ny, nz] or \"NXxNYxNZ\"";
      if (j.is_string()) return settingFromText(s, j.get<std::string>());
      if (!j.is_array() || j.size() != n) wrongKind(s, shape);
      std::array<int64_t, 3> c{};
      for (size_t i = 0; i < n; ++i) {
        if (!j[i].is_number_integer() || j[i].is_boolean()) wrongKind(s, shape);
        c[i] = j[i].is_number_unsigned() && j[i].get<uint64_t>() > uint64_t(INT64_MAX)
                   ? INT64_MAX
                   : j[i].get<int64_t>();
      }
      if (n == 2)
        value = std::pair<int64_t, int64_t>(c[0], c[1]);
      else
        value = c;
      break;
    }
    case SettingKind::kSwitch:
      if (!j.is_boolean()) wrongKind(s, "must be true or false");
      value = j.get<bool>();
      break;
    case SettingKind::kChoice:
    case SettingKind::kText:
    case SettingKind::kPath:
      if (!j.is_string()) wrongKind(s, "must be a string");
      value = j.get<std::string>();
      break;
  }
  checkSetting(s, value);
  return value;
}

void checkSetting(const Setting& s, const SettingValue& value) {
  const auto refuse = [&](const std::string& message) {
    throw SettingError(std::string(s.key), message, false);
  };
  switch (s.kind) {
    case SettingKind::kNumber: {
      const double v = std::get<double>(value);
      if (!inRange(s, v)) refuse(number(v) + " " + rangeText(s));
      break;
    }
    case SettingKind::kInteger: {
      const int64_t v = std::get<int64_t>(value);
      if (!inRange(s, double(v))) refuse(std::to_string(v) + " " + rangeText(s));
      break;
    }
    case SettingKind::kSize: {
      const auto [w, h] = std::get<std::pair<int64_t, int64_t>>(value);
      if (!inRange(s, double(w)) || !inRange(s, double(h)))
        refuse(std::to_string(w) + "x" + std::to_string(h) + " is outside " + number(s.lo) +
               ".." + number(s.hi) + " pixels a side");
      break;
    }
    case SettingKind::kDims: {
      const auto& d = std::get<std::array<int64_t, 3>>(value);
      for (const int64_t n : d)
        if (!inRange(s, double(n)))
          refuse(std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]) +
                 " is outside " + number(s.lo) + ".." + number(s.hi) + " points a side");
      break;
    }
    case SettingKind::kVec3: {
      const glm::dvec3& v = std::get<glm::dvec3>(value);
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
        refuse("must be three finite numbers");
      break;
    }
    case SettingKind::kChoice: {
      const std::string& text = std::get<std::string>(value);
      bool known = false;
      for (const std::string& c : s.choices) known = known || c == text;
      if (!known) refuse(quoted(text) + " is not " + s.choiceList());
      break;
    }
    case SettingKind::kPath:
      if (std::get<std::string>(value).empty()) refuse("must not be empty");
      break;
    case SettingKind::kSwitch:
    case SettingKind::kText:
      break;
  }
}

void storeSetting(SceneSpec& spec, const Setting& setting, const SettingValue& value) {
  checkSetting(setting, value);
  setting.store(spec, value);
}

SceneSpec sceneSpecFromJson(const json& object, SettingPlace place, SceneSpec spec) {
  if (!object.is_object()) throw std::invalid_argument("settings: not a JSON object");
  for (const auto& [key, value] : object.items()) {
    const Setting* s = findSetting(key);
    if (!s || !(s->places & place)) throw SettingError(key, "is not a setting here", true);
    storeSetting(spec, *s, settingFromJson(*s, value));
  }
  return spec;
}

MeshReadOptions readOptionsFromJson(const json& object, MeshReadOptions base) {
  if (!object.is_object()) throw std::invalid_argument("settings: not a JSON object");
  SceneSpec spec;
  spec.read = std::move(base);
  for (const auto& [key, value] : object.items()) {
    const Setting* s = findSetting(key);
    if (!s || !s->reader || !(s->places & kInPython))
      throw SettingError(key, "is not a reader setting", true);
    storeSetting(spec, *s, settingFromJson(*s, value));
  }
  return spec.read;
}

}  // namespace tet
