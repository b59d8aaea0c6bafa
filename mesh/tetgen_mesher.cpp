// SPDX-License-Identifier: AGPL-3.0-or-later
// The TetGen front end: the only translation unit that includes <tetgen.h> (it defines
// REAL, which collides with Boost; DEPENDENCIES.md pitfall 2). TETLIBRARY comes from the
// TetGen::tetgen target, so TetGen's failures arrive as `throw int`, never as exit().
#include "mesh/tetgen_mesher.h"

#include <tetgen.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <new>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#ifndef TETLIBRARY
#error "tetgen.h must be compiled with TETLIBRARY (link TetGen::tetgen)"
#endif

namespace tet {
namespace {

// TetGen writes progress, warnings and error details with printf. Send file descriptor 1
// to a temporary file while it runs, so our stdout stays clean and the details can go
// into the error message.
class StdoutCapture {
 public:
  StdoutCapture() {
    std::fflush(stdout);
    m_file = std::tmpfile();
    if (!m_file) return;
    m_saved = ::dup(1);
    if (m_saved < 0 || ::dup2(::fileno(m_file), 1) < 0) restore();
  }
  ~StdoutCapture() { restore(); }
  StdoutCapture(const StdoutCapture&) = delete;
  StdoutCapture& operator=(const StdoutCapture&) = delete;

  /// Restores stdout and returns what was written meanwhile.
  std::string finish() {
    std::fflush(stdout);
    std::string text;
    if (m_file) {
      restoreFd();
      std::rewind(m_file);
      char buf[4096];
      size_t n;
      while ((n = std::fread(buf, 1, sizeof buf, m_file)) > 0 && text.size() < (1u << 20))
        text.append(buf, n);
    }
    restore();
    return text;
  }

 private:
  void restoreFd() {
    if (m_saved >= 0) {
      std::fflush(stdout);
      ::dup2(m_saved, 1);
      ::close(m_saved);
      m_saved = -1;
    }
  }
  void restore() {
    restoreFd();
    if (m_file) {
      std::fclose(m_file);
      m_file = nullptr;
    }
  }
  std::FILE* m_file = nullptr;
  int m_saved = -1;
};

// The first line of TetGen's output that explains a failure, if any.
std::string tetgenDetail(const std::string& out) {
  std::istringstream in(out);
  std::string line, detail;
  while (std::getline(in, line)) {
    if (line.find("rror") != std::string::npos || line.find("ntersect") != std::string::npos ||
        line.find("arning") != std::string::npos) {
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
      size_t start = line.find_first_not_of(' ');
      detail = start == std::string::npos ? line : line.substr(start);
      break;
    }
  }
  return detail;
}

std::string reasonOf(int code) {
  switch (code) {
    case 1:
      return "TetGen ran out of memory";
    case 2:
      return "TetGen hit an internal error (often a degenerate or nearly self-intersecting "
             "input)";
    case 3:
      return "the surface intersects itself (TetGen found facets that cross)";
    case 4:
      return "the surface has a feature too small for TetGen's tolerance (nearly coincident "
             "points or a sliver facet)";
    case 5:
      return "two input facets are too close to each other (try --keep-boundary)";
    case 10:
      return "TetGen rejected the input as invalid";
    default:
      return "TetGen failed with code " + std::to_string(code);
  }
}

std::string formatNumber(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// Fills TetGen's input structure. tetgenio frees every array with delete[].
void fillInput(const Surface& surface, tetgenio& in) {
  in.firstnumber = 0;
  in.numberofpoints = int(surface.points.size());
  in.pointlist = new REAL[3 * surface.points.size()];
  for (size_t i = 0; i < surface.points.size(); ++i)
    for (int k = 0; k < 3; ++k) in.pointlist[3 * i + k] = surface.points[i][k];
  in.numberoffacets = int(surface.facets.size());
  in.facetlist = new tetgenio::facet[surface.facets.size()];
  in.facetmarkerlist = new int[surface.facets.size()];
  for (size_t f = 0; f < surface.facets.size(); ++f) {
    const SurfaceFacet& src = surface.facets[f];
    tetgenio::facet& dst = in.facetlist[f];
    tetgenio::init(&dst);
    in.facetmarkerlist[f] = src.marker;
    dst.numberofpolygons = int(src.polygons.size());
    dst.polygonlist = new tetgenio::polygon[src.polygons.size()];
    for (size_t p = 0; p < src.polygons.size(); ++p) {
      tetgenio::polygon& poly = dst.polygonlist[p];
      tetgenio::init(&poly);
      poly.numberofvertices = int(src.polygons[p].size());
      poly.vertexlist = new int[src.polygons[p].size()];
      for (size_t k = 0; k < src.polygons[p].size(); ++k)
        poly.vertexlist[k] = int(src.polygons[p][k]);
    }
    if (!src.holes.empty()) {
      dst.numberofholes = int(src.holes.size());
      dst.holelist = new REAL[3 * src.holes.size()];
      for (size_t h = 0; h < src.holes.size(); ++h)
        for (int k = 0; k < 3; ++k) dst.holelist[3 * h + k] = src.holes[h][k];
    }
  }
  if (!surface.holes.empty()) {
    in.numberofholes = int(surface.holes.size());
    in.holelist = new REAL[3 * surface.holes.size()];
    for (size_t h = 0; h < surface.holes.size(); ++h)
      for (int k = 0; k < 3; ++k) in.holelist[3 * h + k] = surface.holes[h][k];
  }
  if (!surface.regions.empty()) {
    in.numberofregions = int(surface.regions.size());
    in.regionlist = new REAL[5 * surface.regions.size()];
    for (size_t r = 0; r < surface.regions.size(); ++r) {
      const SurfaceRegion& reg = surface.regions[r];
      REAL* d = in.regionlist + 5 * r;
      d[0] = reg.point.x;
      d[1] = reg.point.y;
      d[2] = reg.point.z;
      d[3] = reg.attribute;
      d[4] = reg.maxVolume > 0.0 ? reg.maxVolume : -1.0;  // TetGen ignores bounds <= 0
    }
  }
}

void checkClosed(const Surface& surface, const std::string& source) {
  if (!surface.isTriangleSurface()) return;  // PLC facets may meet in T-junctions
  const auto bad = nonManifoldEdges(surface.triangles());
  if (bad.empty()) return;
  size_t open = 0;
  for (const auto& e : bad) open += e[2] == 1;
  const auto& e = bad.front();
  std::ostringstream msg;
  msg << source << ": ";
  if (open > 0) {
    for (const auto& b : bad)
      if (b[2] == 1) {
        msg << "the surface is open: edge (" << b[0] << ", " << b[1]
            << ") belongs to only one triangle (" << open << " such boundary edges)";
        break;
      }
  } else {
    msg << "the surface is not a 2-manifold: edge (" << e[0] << ", " << e[1] << ") belongs to "
        << e[2] << " triangles (" << bad.size() << " such edges)";
  }
  throw std::runtime_error(msg.str());
}

}  // namespace

std::string tetgenSwitches(const TetGenOptions& options, const Surface& surface) {
  // p: a PLC; z: number from 0; Q: quiet.
  std::ostringstream s;
  s << std::setprecision(12) << (options.verbose ? "pz" : "pzQ");
  if (options.quality > 0.0) {
    s << "q" << options.quality;
    if (options.minDihedral > 0.0) s << "/" << options.minDihedral;
  }
  double maxVolume = options.maxVolume;
  if (maxVolume <= 0.0 && options.maxVolumeOfBox > 0.0) {
    const glm::dvec3 e = surface.bounds().extent();
    maxVolume = options.maxVolumeOfBox * e.x * e.y * e.z;
  }
  if (maxVolume > 0.0) s << "a" << maxVolume;
  bool regionVolumes = false;
  for (const auto& r : surface.regions) regionVolumes |= r.maxVolume > 0.0;
  if (regionVolumes) s << "a";  // a bare -a applies the regions' volume bounds
  if (!surface.regions.empty()) s << "A";
  if (options.keepBoundary) s << "Y";
  return s.str();
}

TetGenResult tetrahedralizeSurface(const Surface& surface, const TetGenOptions& options,
                                   const std::string& source) {
  try {
    surface.validate(source);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  if (surface.points.size() > size_t(std::numeric_limits<int>::max() / 3))
    throw std::runtime_error(source + ": too many points for TetGen (" +
                             std::to_string(surface.points.size()) + ")");
  if (!(options.quality == 0.0 || options.quality >= 1.0))
    throw std::runtime_error("--quality: " + formatNumber(options.quality) +
                             " must be 0 (off) or at least 1 (TetGen needs a radius-edge "
                             "bound above 1 to terminate)");
  if (options.maxVolume < 0.0)
    throw std::runtime_error("--max-volume: " + formatNumber(options.maxVolume) +
                             " must be positive");
  checkClosed(surface, source);
  const Bounds box = surface.bounds();
  if (!(box.extent().x > 0 && box.extent().y > 0 && box.extent().z > 0))
    throw std::runtime_error(source +
                             ": the surface is flat (its bounding box has zero "
                             "thickness), it encloses no volume");

  TetGenResult result;
  result.report.switches = tetgenSwitches(options, surface);
  result.report.inputPoints = surface.points.size();
  result.report.inputFacets = surface.facets.size();
  tetgenio in, out;
  fillInput(surface, in);
  std::vector<char> switches(result.report.switches.begin(), result.report.switches.end());
  switches.push_back('\0');

  const auto start = std::chrono::steady_clock::now();
  int code = 0;
  bool outOfMemory = false;
  std::string printed;
  auto run = [&](char* sw, tetgenio& result) {
    std::optional<StdoutCapture> capture;
    if (!options.verbose) capture.emplace();
    try {
      tetrahedralize(sw, &in, &result);
    } catch (int c) {
      code = c;
    } catch (const std::bad_alloc&) {
      outOfMemory = true;
    }
    if (capture) printed = capture->finish();
  };
  // TetGen 1.5.0 may crash (not throw) on self-intersecting facets during the boundary
  // recovery, so look for intersections first with its -d diagnosis, which returns the
  // offending faces instead of a mesh.
  {
    std::string diagnose = "pzQd";
    std::vector<char> sw(diagnose.begin(), diagnose.end());
    sw.push_back('\0');
    tetgenio check;
    run(sw.data(), check);
    if (code == 0 && !outOfMemory && check.numberoftrifaces > 0 && check.trifacelist &&
        check.pointlist) {
      const int* f = check.trifacelist;
      glm::dvec3 c(0.0);
      for (int k = 0; k < 3; ++k)
        for (int a = 0; a < 3; ++a) c[a] += check.pointlist[3 * (f[k] - check.firstnumber) + a] / 3;
      std::ostringstream msg;
      msg << source << ": the surface intersects itself: " << check.numberoftrifaces
          << " facets cross others (one of them near " << c.x << ", " << c.y << ", " << c.z << ")";
      throw std::runtime_error(msg.str());
    }
  }
  if (code == 0 && !outOfMemory) run(switches.data(), out);
  result.report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (outOfMemory) code = 1;
  if (code != 0) {
    std::string msg = source + ": " + reasonOf(code);
    const std::string detail = tetgenDetail(printed);
    if (!detail.empty()) msg += " — TetGen: " + detail;
    throw std::runtime_error(msg);
  }
  if (out.numberoftetrahedra <= 0 || out.numberofpoints <= 0) {
    throw std::runtime_error(source +
                             ": TetGen produced no tetrahedra: the surface encloses no "
                             "volume (is it open, or carved away entirely by its holes?)");
  }
  if (out.numberofcorners < 4 || out.firstnumber != 0 || out.pointlist == nullptr ||
      out.tetrahedronlist == nullptr)
    throw std::runtime_error(source + ": TetGen returned an unexpected mesh layout");

  std::vector<glm::dvec3> points(size_t(out.numberofpoints));
  for (size_t i = 0; i < points.size(); ++i)
    points[i] = {out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]};
  std::vector<Tet> tets(size_t(out.numberoftetrahedra));
  const int nc = out.numberofcorners;
  for (size_t t = 0; t < tets.size(); ++t)
    for (int k = 0; k < 4; ++k) tets[t][k] = uint32_t(out.tetrahedronlist[nc * t + k]);
  if (out.trifacelist != nullptr) {
    result.boundary.resize(size_t(out.numberoftrifaces));
    for (size_t f = 0; f < result.boundary.size(); ++f)
      for (int k = 0; k < 3; ++k) result.boundary[f][k] = uint32_t(out.trifacelist[3 * f + k]);
  }
  result.report.steinerPoints =
      points.size() > surface.points.size() ? points.size() - surface.points.size() : 0;
  std::vector<double> zero(points.size(), 0.0);
  try {
    result.mesh = TetMesh(std::move(points), std::move(tets), std::move(zero), "zero");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(source + ": TetGen's output is not a valid mesh: " + e.what());
  }
  return result;
}

}  // namespace tet
