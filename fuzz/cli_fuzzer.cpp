// SPDX-License-Identifier: AGPL-3.0-or-later
// libFuzzer target: the command-line parser (apps/cli.h) and the option readers of the
// commands that render (apps/scene.h), on any words. The bytes are split at NUL and newline
// into argv words; every option is then read with the accessor its value calls for. Bad
// input may only ever throw std::runtime_error or std::invalid_argument (main() prints it
// as one line); anything else (a crash, a sanitizer report, another exception) is a
// finding. No mesh is loaded and nothing is rendered.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/cli.h"
#include "apps/scene.h"

namespace {

std::vector<std::string> splitWords(const uint8_t* data, size_t size) {
  std::vector<std::string> words(1);
  for (size_t i = 0; i < size; ++i) {
    if (data[i] == '\0' || data[i] == '\n')
      words.emplace_back();
    else
      words.back() += char(data[i]);
  }
  if (words.back().empty()) words.pop_back();
  return words;
}

void readEveryOption(const tet::cli::Args& args, const std::vector<tet::cli::OptionSpec>& specs) {
  for (const auto& spec : specs) {
    try {
      if (spec.valueName == "X,Y,Z" || spec.valueName == "R,G,B")
        (void)args.getVec3(spec.name);
      else if (spec.valueName == "WxH")
        (void)tet::imageSizeOption(args);
      else if (spec.valueName == "X,Y")
        (void)args.getPair(spec.name);
      else if (spec.valueName == "N")
        (void)args.getInt(spec.name, 1, 1 << 20);
      else if (!spec.valueName.empty())
        (void)args.getDouble(spec.name);
    } catch (const std::runtime_error&) {
    }
  }
  try {
    (void)tet::meshReadOptions(args);
  } catch (const std::runtime_error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<std::string> words = splitWords(data, size);
  auto specs = tet::sceneOptionSpecs();
  specs.push_back({"out", "FILE", "output image", ""});
  specs.push_back({"pixel", "X,Y", "one pixel", ""});
  specs.push_back({"quiet", "", "print nothing", ""});
  specs.push_back({"help", "", "show this help", ""});
  try {
    const tet::cli::Args args(words, specs, 1);
    readEveryOption(args, specs);
    (void)args.positional();
    if (args.has("help")) (void)tet::cli::helpText("usage", "description", specs);
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
