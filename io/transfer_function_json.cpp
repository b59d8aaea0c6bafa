// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/transfer_function_json.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace tet {
namespace {

std::vector<double> numberArray(const nlohmann::json& obj, const char* key,
                                const std::string& source) {
  const auto& arr = obj.at(key);
  if (!arr.is_array()) throw std::runtime_error(source + ": \"" + key + "\" is not an array");
  std::vector<double> values;
  values.reserve(arr.size());
  for (size_t i = 0; i < arr.size(); ++i) {
    if (!arr[i].is_number()) {
      std::ostringstream msg;
      msg << source << ": \"" << key << "\"[" << i << "] is " << arr[i].dump() << ", not a number";
      throw std::runtime_error(msg.str());
    }
    values.push_back(arr[i].get<double>());
    if (!std::isfinite(values.back())) {
      std::ostringstream msg;
      msg << source << ": \"" << key << "\"[" << i << "] is not finite";
      throw std::runtime_error(msg.str());
    }
  }
  if (values.empty() || values.size() % 4 != 0) {
    std::ostringstream msg;
    msg << source << ": \"" << key << "\" has " << values.size()
        << " numbers; expected a non-empty multiple of 4";
    throw std::runtime_error(msg.str());
  }
  return values;
}

}  // namespace

TransferFunction parseTransferFunctionJson(std::string_view text, const std::string& source) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::ostringstream msg;
    msg << source << ": not valid JSON at byte " << e.byte << " ("
        << std::string(e.what()).substr(std::string(e.what()).rfind(':') + 2) << ")";
    throw std::runtime_error(msg.str());
  } catch (const nlohmann::json::exception& e) {
    // A number too large for a double (1e3000) is out_of_range, not a parse_error.
    const std::string what = e.what();
    const size_t bracket = what.find("] ");
    throw std::runtime_error(source + ": not valid JSON (" +
                             (bracket == std::string::npos ? what : what.substr(bracket + 2)) +
                             ")");
  }
  if (doc.is_array()) {
    if (doc.size() != 1)
      throw std::runtime_error(source + ": a preset array must hold exactly one preset, found " +
                               std::to_string(doc.size()));
    doc = doc[0];
  }
  if (!doc.is_object()) throw std::runtime_error(source + ": preset is not a JSON object");
  if (!doc.contains("RGBPoints")) throw std::runtime_error(source + ": no \"RGBPoints\"");

  const auto rgb = numberArray(doc, "RGBPoints", source);
  std::vector<ColorKnot> color;
  for (size_t i = 0; i < rgb.size(); i += 4)
    color.push_back({rgb[i], {rgb[i + 1], rgb[i + 2], rgb[i + 3]}});

  std::vector<OpacityKnot> opacity;
  if (doc.contains("Points")) {
    const auto pts = numberArray(doc, "Points", source);
    for (size_t i = 0; i < pts.size(); i += 4) {
      if (pts[i + 2] != 0.5 || pts[i + 3] != 0.0) {
        std::ostringstream msg;
        msg << source << ": \"Points\" knot " << i / 4 << " has midpoint " << pts[i + 2]
            << " and sharpness " << pts[i + 3]
            << "; only midpoint 0.5 and sharpness 0 (linear) are supported";
        throw std::runtime_error(msg.str());
      }
      opacity.push_back({pts[i], pts[i + 1]});
    }
  } else {
    opacity = {{color.front().s, 0.0}, {color.back().s, 1.0}};
  }
  try {
    return TransferFunction(std::move(color), std::move(opacity));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(source + ": " + e.what());
  }
}

TransferFunction readTransferFunction(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open transfer function");
  std::ostringstream text;
  text << in.rdbuf();
  return parseTransferFunctionJson(text.str(), path);
}

std::string transferFunctionJson(const TransferFunction& tf, const std::string& name) {
  nlohmann::json rgb = nlohmann::json::array(), points = nlohmann::json::array();
  for (const ColorKnot& k : tf.colorKnots()) {
    rgb.push_back(k.s);
    rgb.push_back(k.rgb.r);
    rgb.push_back(k.rgb.g);
    rgb.push_back(k.rgb.b);
  }
  for (const OpacityKnot& k : tf.opacityKnots()) {
    points.push_back(k.s);
    points.push_back(k.alpha);
    points.push_back(0.5);
    points.push_back(0.0);
  }
  const nlohmann::json j = {
      {"Name", name}, {"ColorSpace", "RGB"}, {"RGBPoints", rgb}, {"Points", points}};
  return j.dump(2);
}

}  // namespace tet
