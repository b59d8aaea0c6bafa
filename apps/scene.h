// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "apps/cli.h"
#include "io/mesh_reader.h"
#include "tetrender/scene.h"

namespace tet {

/// The options of docs/conventions.md §8 shared by every subcommand that renders, with
/// --scene, --save-scene and --view.
std::vector<cli::OptionSpec> sceneOptionSpecs();

/// The reader options (--field, --dims, --type, --split, --spacing, --origin): the reader
/// settings of the settings table, for subcommands that read a mesh without rendering it.
std::vector<cli::OptionSpec> readerOptionSpecs();

/// The reader options (--field, --dims, --type, --split, --spacing, --origin) from `args`,
/// over `base`. Throws std::runtime_error naming the option at fault.
MeshReadOptions meshReadOptions(const cli::Args& args, MeshReadOptions base = {});

/// The --size option (default 512x512), refused before any work with the size and the bytes
/// it would need when a render of that size cannot fit in the memory available.
std::pair<int, int> imageSizeOption(const cli::Args& args);

/// The scene the options describe: the --scene file (if any), then every flag over it.
/// Throws std::runtime_error naming the option or file at fault.
SceneSpec sceneSpec(const cli::Args& args);

/// The settings of a viewer request (those placed kInViewer, each under its key; `unit` is
/// the old name of unit_distance) stored over a default SceneSpec; the keys given go into
/// `given`. A value refused throws std::invalid_argument "parameter 'KEY': reason".
SceneSpec querySettings(const std::map<std::string, std::string>& query,
                        std::set<std::string>& given);

/// Throws std::runtime_error when `spec` is an animation (--orbit, a .pvd time series),
/// which only `tetrender render` makes (compare, bench, view and tetrender-mpi show one view).
void refuseAnimation(const SceneSpec& spec);

/// sceneSpec(), then the library's loadScene(); writes --save-scene when asked. Library
/// errors about a setting come back with the flag's name ("--unit-distance: …"). The spec
/// the scene was loaded from goes into `*used` when given. An animation is refused
/// (refuseAnimation()) unless `animation`: then only its first frame's scene is loaded.
Scene loadScene(const cli::Args& args, SceneSpec* used = nullptr, bool animation = false);

/// Runs `f`, turning an OptionError about a setting into the flag that sets it
/// ("unit_distance: …" → "--unit-distance: …").
template <class F>
auto withFlagNames(F&& f) -> decltype(f());

/// The flag that sets a library setting ("unit_distance" → "--unit-distance").
std::string flagForSetting(const std::string& setting);

}  // namespace tet

#include "mesh/option_error.h"

template <class F>
auto tet::withFlagNames(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const OptionError& e) {
    throw std::runtime_error(flagForSetting(e.option()) + ": " + e.message());
  }
}
