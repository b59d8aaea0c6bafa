// SPDX-License-Identifier: AGPL-3.0-or-later
// The settings table (tetrender/settings.h) walked setting by setting: every front end that
// takes a setting — the command line, scene files, the viewer's queries (the Python module in
// tests/python/test_settings.py) — accepts the same values, storing the same scene, and
// refuses the same values for the same reason, each naming the setting in its own spelling.
#include "tetrender/settings.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "apps/cli.h"
#include "apps/scene.h"
#include "tetrender/scene_file.h"

namespace tet {
namespace {

using nlohmann::json;

// Every field of a scene spec, as text: two specs are the same scene when these agree.
std::string describe(const SceneSpec& p) {
  std::ostringstream out;
  out.precision(17);
  const auto vec = [&](const glm::dvec3& v) { out << v.x << ',' << v.y << ',' << v.z << ' '; };
  const auto opt = [&](const std::optional<glm::dvec3>& v) {
    if (v)
      vec(*v);
    else
      out << "- ";
  };
  out << p.mesh << ' ' << p.read.field << ' ';
  if (p.read.raw.dims) out << p.read.raw.dims->nx << 'x' << p.read.raw.dims->ny << 'x' << p.read.raw.dims->nz;
  out << ' ' << (p.read.raw.type ? int(*p.read.raw.type) : -1) << ' ' << int(p.read.raw.split) << ' ';
  vec(p.read.raw.spacing);
  vec(p.read.raw.origin);
  out << p.read.tetgen.quality << ' ' << p.read.tetgen.maxVolume << ' ' << p.read.tetgen.keepBoundary
      << ' ' << p.read.cellToPoint
      << ' ' << p.tfPath.value_or("-") << ' ' << (p.view ? int(*p.view) : -1) << ' ';
  opt(p.eye);
  opt(p.target);
  opt(p.up);
  out << p.fovDeg << ' ' << p.orthoHeight.value_or(-1) << ' ' << p.width << 'x' << p.height << ' '
      << int(p.backend) << ' ' << int(p.integrator) << ' ' << p.samples << ' ' << p.tableSize << ' '
      << p.unitDistance.value_or(-1) << ' ';
  vec(p.background);
  out << p.termination << ' ' << p.cull << ' ' << p.threads << ' ' << int(p.simd) << ' ' << p.legend
      << ' ' << p.orbit << ' ' << p.fps;
  return out.str();
}

// What a front end made of one value: the scene it stored, or the one line it refused it with.
struct Outcome {
  bool accepted = false;
  std::string scene;  // describe() of what was stored
  std::string error;  // the whole message
};

std::string number(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

// One value of a setting in both syntaxes.
struct Value {
  std::string text;
  json j;
};

// The scene `read()` stores, or the line it refuses the value with.
template <class Read>
Outcome attempt(Read&& read) {
  Outcome o;
  try {
    o.scene = describe(read());
    o.accepted = true;
  } catch (const std::exception& e) {
    o.error = e.what();
  }
  return o;
}

Outcome onCommandLine(const Setting& s, const Value& v) {
  return attempt([&] {
    std::vector<std::string> words = {"--" + s.flagName()};
    if (s.kind != SettingKind::kSwitch) words.push_back(v.text);
    return sceneSpec(cli::Args(words, sceneOptionSpecs(), 1));
  });
}

Outcome inSceneFile(const Setting& s, const Value& v) {
  return attempt([&] {
    return parseSceneJson(json{{std::string(s.key), v.j}}.dump(), "s.json", "");
  });
}

Outcome inViewer(const Setting& s, const Value& v) {
  return attempt([&] {
    std::set<std::string> given;
    SceneSpec spec = querySettings({{std::string(s.key), v.text}}, given);
    EXPECT_EQ(given.count(std::string(s.key)), 1u) << s.key << ": taken but not reported";
    return spec;
  });
}

// The front ends that take `s`, each with its spelling of the setting in front of a reason.
struct FrontEnd {
  const char* name;
  Outcome (*run)(const Setting&, const Value&);
  std::string (*prefix)(const Setting&);
  SettingPlace place;
};
const FrontEnd kFrontEnds[] = {
    {"command line", onCommandLine, [](const Setting& s) { return "--" + s.flagName() + ": "; },
     kOnCommandLine},
    {"scene file", inSceneFile, [](const Setting& s) { return "s.json: " + std::string(s.key) + ": "; },
     kInSceneFile},
    {"viewer", inViewer, [](const Setting& s) { return "parameter '" + std::string(s.key) + "': "; },
     kInViewer},
};

// A value the setting takes.
Value goodValue(const Setting& s) {
  switch (s.kind) {
    case SettingKind::kNumber: {
      const double v = std::isfinite(s.hi) ? 0.5 * (s.lo + s.hi) : s.lo + 1.5;
      return {number(v), v};
    }
    case SettingKind::kInteger:
      return {std::to_string(int64_t(s.lo) + 1), int64_t(s.lo) + 1};
    case SettingKind::kVec3:
      return {"1,2,3", json::array({1, 2, 3})};
    case SettingKind::kSize:
      return {"64x48", json::array({64, 48})};
    case SettingKind::kDims:
      return {"4x5x6", json::array({4, 5, 6})};
    case SettingKind::kChoice:
    {
      // A choice other than the default, so that storing it shows.
      const auto other = std::find_if(s.choices.begin(), s.choices.end(),
                                      [&](const std::string& c) { return c != s.defaultText; });
      const std::string& pick = other == s.choices.end() ? s.choices.front() : *other;
      return {pick, pick};
    }
    case SettingKind::kSwitch:
      return {"", s.key != "cull"};  // the flag --no-cull is cull = false
    case SettingKind::kText:
      return {"Density", "Density"};
    case SettingKind::kPath:
      return {"some/preset.json", "some/preset.json"};
  }
  return {};
}

// Values of the right kind the setting refuses, with the reason it gives (one per kind that
// has a range or choices).
std::vector<std::pair<Value, std::string>> badValues(const Setting& s) {
  std::vector<std::pair<Value, std::string>> bad;
  switch (s.kind) {
    case SettingKind::kNumber: {
      const double below = s.loOpen ? s.lo : s.lo - 1.0;
      bad.push_back({{number(below), below}, ""});
      if (std::isfinite(s.hi)) {
        const double above = s.hiOpen ? s.hi : s.hi + 1.0;
        bad.push_back({{number(above), above}, ""});
      }
      break;
    }
    case SettingKind::kInteger:
      bad.push_back({{std::to_string(int64_t(s.lo) - 1), int64_t(s.lo) - 1}, ""});
      bad.push_back({{std::to_string(int64_t(s.hi) + 1), int64_t(s.hi) + 1}, ""});
      break;
    case SettingKind::kSize:
      bad.push_back({{"0x10", json::array({0, 10})}, ""});
      bad.push_back({{"10x65537", json::array({10, 65537})}, ""});
      break;
    case SettingKind::kDims:
      bad.push_back({{"0x2x2", json::array({0, 2, 2})}, ""});
      break;
    case SettingKind::kChoice:
      bad.push_back({{"nonsense", "nonsense"}, ""});
      break;
    case SettingKind::kPath:
      bad.push_back({{"", ""}, ""});
      break;
    case SettingKind::kVec3:
    case SettingKind::kSwitch:
    case SettingKind::kText:
      break;
  }
  // The reason, from the table's own check.
  for (auto& [value, reason] : bad) {
    try {
      checkSetting(s, settingFromJson(s, value.j));
      ADD_FAILURE() << s.key << ": " << value.text << " is not refused";
    } catch (const SettingError& e) {
      EXPECT_FALSE(e.wrongKind()) << s.key;
      reason = e.message();
    }
  }
  return bad;
}

TEST(Settings, TheTableIsConsistent) {
  std::set<std::string_view> keys;
  std::set<std::string> flags;
  for (const Setting& s : settings()) {
    EXPECT_TRUE(keys.insert(s.key).second) << "key twice: " << s.key;
    EXPECT_NE(s.places, 0u) << s.key << " is given nowhere";
    EXPECT_TRUE(s.store) << s.key;
    if (s.places & kOnCommandLine) {
      EXPECT_TRUE(flags.insert(s.flagName()).second) << s.flagName();
      EXPECT_EQ(findSettingByFlag(s.flagName()), &s);
    }
    if (s.kind == SettingKind::kChoice) EXPECT_FALSE(s.choices.empty()) << s.key;
    if (s.kind == SettingKind::kNumber || s.kind == SettingKind::kInteger) EXPECT_LT(s.lo, s.hi) << s.key;
    EXPECT_EQ(findSetting(s.key), &s);
  }
  // --help lists every command-line setting, with its help.
  const std::string help = cli::helpText("tetrender render", "", sceneOptionSpecs());
  for (const Setting& s : settings())
    if (s.places & kOnCommandLine)
      EXPECT_NE(help.find("--" + s.flagName() + " "), std::string::npos) << s.flagName();
}

TEST(Settings, EveryFrontEndAcceptsTheSameValuesAndStoresTheSameScene) {
  for (const Setting& s : settings()) {
    const Value good = goodValue(s);
    std::string first, firstName;
    for (const FrontEnd& f : kFrontEnds) {
      if (!(s.places & f.place)) continue;
      const Outcome o = f.run(s, good);
      ASSERT_TRUE(o.accepted) << f.name << " refuses " << s.key << " = " << good.text << ": " << o.error;
      if (first.empty()) {
        first = o.scene;
        firstName = f.name;
        EXPECT_NE(first, describe(SceneSpec{})) << s.key << ": storing it changed nothing";
      } else {
        EXPECT_EQ(o.scene, first) << s.key << ": " << f.name << " and " << firstName << " differ";
      }
    }
  }
}

TEST(Settings, EveryFrontEndRefusesTheSameValuesForTheSameReason) {
  size_t checked = 0;
  for (const Setting& s : settings()) {
    for (const auto& [value, reason] : badValues(s)) {
      for (const FrontEnd& f : kFrontEnds) {
        if (!(s.places & f.place)) continue;
        const Outcome o = f.run(s, value);
        EXPECT_FALSE(o.accepted) << f.name << " takes " << s.key << " = " << value.text;
        EXPECT_EQ(o.error, f.prefix(s) + reason) << f.name << ", " << s.key << " = " << value.text;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 40u);
}

TEST(Settings, RangeEndsAreTakenOrRefusedAlikeEverywhere) {
  // At each finite end of a range, every front end decides the same way, and as the table
  // says (an open end is refused, a closed one taken).
  for (const Setting& s : settings()) {
    if (s.kind != SettingKind::kNumber && s.kind != SettingKind::kInteger) continue;
    for (const auto& [end, open] : {std::pair(s.lo, s.loOpen), std::pair(s.hi, s.hiOpen)}) {
      if (!std::isfinite(end)) continue;
      const Value v = s.kind == SettingKind::kInteger
                          ? Value{std::to_string(int64_t(end)), int64_t(end)}
                          : Value{number(end), end};
      for (const FrontEnd& f : kFrontEnds) {
        if (!(s.places & f.place)) continue;
        EXPECT_EQ(f.run(s, v).accepted, !open) << f.name << ", " << s.key << " = " << v.text;
      }
    }
  }
}

TEST(Settings, ValuesOfTheWrongKindAreRefusedNamingTheSetting) {
  for (const Setting& s : settings()) {
    if (s.kind == SettingKind::kText || s.kind == SettingKind::kPath ||
        s.kind == SettingKind::kChoice)
      continue;  // any text is of their kind
    const Value wrong{"abc", json::array({"abc"})};
    for (const FrontEnd& f : kFrontEnds) {
      if (!(s.places & f.place) || (f.place == kOnCommandLine && s.kind == SettingKind::kSwitch))
        continue;
      const Outcome o = f.run(s, wrong);
      EXPECT_FALSE(o.accepted) << f.name << ", " << s.key;
      EXPECT_EQ(o.error.rfind(f.prefix(s), 0), 0u) << f.name << ": " << o.error;
    }
    try {
      settingFromJson(s, wrong.j);
      ADD_FAILURE() << s.key;
    } catch (const SettingError& e) {
      EXPECT_TRUE(e.wrongKind()) << s.key;
    }
  }
}

}  // namespace
}  // namespace tet
