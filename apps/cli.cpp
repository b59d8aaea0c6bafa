// SPDX-License-Identifier: AGPL-3.0-or-later
#include "apps/cli.h"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace tet::cli {

Args::Args(const std::vector<std::string>& words, const std::vector<OptionSpec>& specs,
           size_t maxPositional) {
  for (size_t i = 0; i < words.size(); ++i) {
    const std::string& w = words[i];
    if (w.size() > 2 && w.compare(0, 2, "--") == 0) {
      std::string name = w.substr(2);
      std::optional<std::string> value;
      if (const size_t eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      const OptionSpec* spec = nullptr;
      for (const auto& s : specs)
        if (s.name == name) spec = &s;
      if (!spec) throw std::runtime_error("unknown option '--" + name + "' (see --help)");
      if (spec->valueName.empty()) {
        if (value) throw std::runtime_error("option '--" + name + "' takes no value");
        m_values[name] = "";
        continue;
      }
      if (!value) {
        if (i + 1 >= words.size())
          throw std::runtime_error("option '--" + name + "' needs a value " + spec->valueName);
        value = words[++i];
      }
      m_values[name] = *value;
    } else if (w.size() > 1 && w[0] == '-' && !parseDouble(w)) {
      throw std::runtime_error("unknown option '" + w + "' (see --help)");
    } else {
      if (m_positional.size() >= maxPositional)
        throw std::runtime_error("unexpected argument '" + w + "'");
      m_positional.push_back(w);
    }
  }
}

std::optional<std::string> Args::get(const std::string& name) const {
  auto it = m_values.find(name);
  if (it == m_values.end()) return std::nullopt;
  return it->second;
}

std::optional<double> parseDouble(const std::string& text) {
  double v = 0.0;
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') ++begin;
  auto [p, ec] = std::from_chars(begin, end, v);
  if (ec != std::errc() || p != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<double> Args::getDouble(const std::string& name) const {
  auto text = get(name);
  if (!text) return std::nullopt;
  auto v = parseDouble(*text);
  if (!v) throw std::runtime_error("--" + name + ": '" + *text + "' is not a number");
  return v;
}

std::optional<int> Args::getInt(const std::string& name, int lo, int hi) const {
  auto text = get(name);
  if (!text) return std::nullopt;
  int v = 0;
  auto [p, ec] = std::from_chars(text->data(), text->data() + text->size(), v);
  if (ec != std::errc() || p != text->data() + text->size())
    throw std::runtime_error("--" + name + ": '" + *text + "' is not a whole number");
  if (v < lo || v > hi) {
    std::ostringstream msg;
    msg << "--" << name << ": " << v << " is outside [" << lo << ", " << hi << "]";
    throw std::runtime_error(msg.str());
  }
  return v;
}

std::optional<glm::dvec3> Args::getVec3(const std::string& name) const {
  auto text = get(name);
  if (!text) return std::nullopt;
  glm::dvec3 v(0.0);
  std::stringstream ss(*text);
  std::string part;
  int n = 0;
  while (std::getline(ss, part, ',')) {
    auto d = parseDouble(part);
    if (!d || n >= 3) {
      n = -1;
      break;
    }
    v[n++] = *d;
  }
  if (n != 3 || text->back() == ',')
    throw std::runtime_error("--" + name + ": '" + *text + "' is not three numbers X,Y,Z");
  return v;
}

std::optional<std::pair<int, int>> Args::getSize(const std::string& name) const {
  auto text = get(name);
  if (!text) return std::nullopt;
  int w = 0, h = 0;
  const char* b = text->data();
  const char* e = b + text->size();
  auto r1 = std::from_chars(b, e, w);
  bool ok = r1.ec == std::errc() && r1.ptr != e && (*r1.ptr == 'x' || *r1.ptr == 'X');
  if (ok) {
    auto r2 = std::from_chars(r1.ptr + 1, e, h);
    ok = r2.ec == std::errc() && r2.ptr == e;
  }
  if (!ok || w < 1 || h < 1 || w > 65536 || h > 65536)
    throw std::runtime_error("--" + name + ": '" + *text +
                             "' is not an image size WxH (1..65536 each)");
  return std::make_pair(w, h);
}

std::optional<std::pair<int, int>> Args::getPair(const std::string& name) const {
  auto text = get(name);
  if (!text) return std::nullopt;
  int a = 0, b = 0;
  const char* s = text->data();
  const char* e = s + text->size();
  auto r1 = std::from_chars(s, e, a);
  bool ok = r1.ec == std::errc() && r1.ptr != e && *r1.ptr == ',';
  if (ok) {
    auto r2 = std::from_chars(r1.ptr + 1, e, b);
    ok = r2.ec == std::errc() && r2.ptr == e;
  }
  if (!ok) throw std::runtime_error("--" + name + ": '" + *text + "' is not two integers X,Y");
  return std::make_pair(a, b);
}

std::string helpText(const std::string& usage, const std::string& description,
                     const std::vector<OptionSpec>& specs) {
  std::ostringstream out;
  out << "Usage: " << usage << "\n\n" << description << "\n\nOptions:\n";
  for (const auto& s : specs) {
    std::string left = "  --" + s.name + (s.valueName.empty() ? "" : " " + s.valueName);
    out << left;
    if (left.size() < 28)
      out << std::string(28 - left.size(), ' ');
    else
      out << "\n" << std::string(28, ' ');
    out << s.help;
    if (!s.defaultText.empty()) out << " [default: " << s.defaultText << "]";
    out << "\n";
  }
  return out.str();
}

}  // namespace tet::cli
