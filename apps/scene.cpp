// SPDX-License-Identifier: AGPL-3.0-or-later
#include "apps/scene.h"

#include <cctype>
#include <filesystem>
#include <stdexcept>

#include "tetrender/scene_file.h"
#include "tetrender/settings.h"

namespace tet {

namespace {

// A setting's --help line: a choice lists its names ("walk | bvh | projection").
cli::OptionSpec optionSpec(const Setting& s) {
  std::string valueName(s.valueName), help(s.help);
  if (s.kind == SettingKind::kChoice) {
    if (valueName.empty())
      valueName = s.choiceList("|", "|");
    else
      help = help.empty() ? s.choiceList(" | ", " | ") : help + ": " + s.choiceList(" | ", " | ");
  }
  return {s.flagName(), valueName, help, std::string(s.defaultText)};
}

}  // namespace

std::vector<cli::OptionSpec> readerOptionSpecs() {
  std::vector<cli::OptionSpec> specs;
  for (const Setting& s : settings())
    if ((s.places & kOnCommandLine) && s.reader) specs.push_back(optionSpec(s));
  return specs;
}

std::vector<cli::OptionSpec> sceneOptionSpecs() {
  std::vector<cli::OptionSpec> specs = {
      {"scene", "FILE", "every render setting from a scene file (.json), or from the scene "
                        "an image rendered by tetrender keeps in its metadata; flags override it",
       ""},
      {"save-scene", "FILE.json", "write the scene file of the render as done", ""}};
  for (const Setting& s : settings())
    if (s.places & kOnCommandLine) specs.push_back(optionSpec(s));
  return specs;
}

std::string flagForSetting(const std::string& setting) {
  if (setting == "camera") return "camera";  // not one flag: eye, target, up, fov together
  if (const Setting* s = findSetting(setting)) return "--" + s->flagName();
  std::string flag = "--" + setting;
  for (char& c : flag)
    if (c == '_') c = '-';
  return flag;
}

namespace {

// Every command-line setting the arguments give (only the reader's with `readerOnly`),
// stored over `spec`; a value refused comes back with the flag's name ("--samples: 0 is
// outside [1, 1048576]").
void storeFlags(const cli::Args& args, SceneSpec& spec, bool readerOnly) {
  for (const Setting& s : settings()) {
    if (!(s.places & kOnCommandLine) || (readerOnly && !s.reader)) continue;
    const std::string flag = s.flagName();
    const auto text = args.get(flag);
    if (!text) continue;
    withFlagNames([&] {
      // A switch is its flag alone; --no-cull turns culling off.
      const SettingValue value = s.kind == SettingKind::kSwitch
                                     ? SettingValue(s.key != "cull")
                                     : settingFromText(s, *text);
      storeSetting(spec, s, value);
    });
  }
}

}  // namespace

MeshReadOptions meshReadOptions(const cli::Args& args, MeshReadOptions read) {
  SceneSpec spec;
  spec.read = std::move(read);
  storeFlags(args, spec, true);
  return spec.read;
}

std::pair<int, int> imageSizeOption(const cli::Args& args) {
  const auto size = args.getSize("size").value_or(std::make_pair(512, 512));
  withFlagNames([&] { checkImageSize(size.first, size.second); });
  return size;
}

SceneSpec sceneSpec(const cli::Args& args) {
  SceneSpec spec;
  if (auto path = args.get("scene")) spec = readSceneFile(*path);
  if (!args.positional().empty()) spec.mesh = args.positional()[0];
  storeFlags(args, spec, false);
  // A preset on the command line replaces the scene file's camera position.
  if (args.has("view") && args.has("scene")) {
    if (!args.has("eye")) spec.eye.reset();
    if (!args.has("target")) spec.target.reset();
    if (!args.has("up")) spec.up.reset();
  }
  withFlagNames([&] { validateSceneSpec(spec); });
  return spec;
}

SceneSpec querySettings(const std::map<std::string, std::string>& query,
                        std::set<std::string>& given) {
  SceneSpec spec;
  for (const Setting& s : settings()) {
    if (!(s.places & kInViewer)) continue;
    const std::string key(s.key);
    auto it = query.find(key);
    if (it == query.end() && key == "unit_distance") it = query.find("unit");
    if (it == query.end()) continue;
    try {
      storeSetting(spec, s, settingFromText(s, it->second));
    } catch (const SettingError& e) {
      throw std::invalid_argument("parameter '" + key + "': " + e.message());
    }
    given.insert(key);
  }
  return spec;
}

void refuseAnimation(const SceneSpec& spec) {
  if (spec.orbit > 0)
    throw std::runtime_error("--orbit: animations are made by tetrender render only");
  const std::filesystem::path mesh(spec.mesh);
  std::string ext = mesh.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".pvd")
    throw std::runtime_error(spec.mesh + ": a time series (.pvd) is rendered by tetrender "
                                         "render only; give one of its files here");
}

Scene loadScene(const cli::Args& args, SceneSpec* used, bool animation) {
  const SceneSpec spec = sceneSpec(args);
  if (!animation) refuseAnimation(spec);
  const auto savePath = args.get("save-scene");
  Scene scene = withFlagNames([&] { return tet::loadScene(spec); });
  if (savePath) writeSceneFile(*savePath, spec, scene);
  if (used) *used = spec;
  return scene;
}

}  // namespace tet
