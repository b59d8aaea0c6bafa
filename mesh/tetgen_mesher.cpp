// SPDX-License-Identifier: AGPL-3.0-or-later
// The TetGen front end: the only translation unit that includes <tetgen.h> (it defines
// REAL, which collides with Boost). TETLIBRARY comes from the
// TetGen::tetgen target, so TetGen's failures arrive as `throw int`, never as exit().
#include "mesh/tetgen_mesher.h"

#include <sys/wait.h>
#include <tetgen.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <limits>
#include <new>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "mesh/option_error.h"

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
      return "two input facets are too close to each other (try keeping the boundary as it is: "
             "no Steiner points on it)";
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

// TetGen assumes every facet is planar and crashes on some that are not: check first,
// relative to the size of the whole surface (TetGen's own tolerance, -T, is 1e-8).
void checkPlanar(const Surface& surface, const std::string& source) {
  const double tolerance = 1e-8 * std::max(surface.bounds().diagonal(), 1e-300);
  const auto& p = surface.points;
  for (size_t f = 0; f < surface.facets.size(); ++f) {
    const SurfaceFacet& facet = surface.facets[f];
    // Newell's normal of the largest polygon, through its centroid.
    glm::dvec3 normal(0.0), centre(0.0);
    size_t best = 0;
    for (const auto& poly : facet.polygons) {
      if (poly.size() < 3) continue;
      glm::dvec3 n(0.0), c(0.0);
      for (size_t k = 0; k < poly.size(); ++k) {
        const glm::dvec3& a = p[poly[k]];
        const glm::dvec3& b = p[poly[(k + 1) % poly.size()]];
        n += glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x),
                        (a.x - b.x) * (a.y + b.y));
        c += a;
      }
      if (glm::length(n) > glm::length(normal)) {
        normal = n;
        centre = c / double(poly.size());
        best = poly.size();
      }
    }
    const double len = glm::length(normal);
    if (best == 0 || !(len > 0.0)) continue;  // segments only, or a degenerate polygon
    normal /= len;
    for (const auto& poly : facet.polygons) {
      for (uint32_t v : poly) {
        const double d = std::abs(glm::dot(p[v] - centre, normal));
        if (d > tolerance) {
          std::ostringstream msg;
          msg << source << ": facet " << f << " is not planar: point " << v << " lies " << d
              << " off the plane of its polygons (TetGen needs planar facets)";
          throw std::runtime_error(msg.str());
        }
      }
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

// What one TetGen run produced, as plain arrays (so it can cross a pipe).
struct RunOutcome {
  int code = 0;          // TetGen's `throw int`; 0: none
  int intersecting = 0;  // facets the -d check found crossing others
  glm::dvec3 intersectAt{0.0};
  std::vector<double> points;  // xyz
  std::vector<int> tets;       // 4 per tet, 0-based
  std::vector<int> faces;      // 3 per boundary face
  std::string printed;         // what TetGen wrote to stdout
};

RunOutcome runTetGen(const Surface& surface, const std::string& switchText, bool verbose) {
  RunOutcome o;
  tetgenio in;
  fillInput(surface, in);
  auto run = [&](const std::string& text, tetgenio& result) {
    std::vector<char> sw(text.begin(), text.end());
    sw.push_back('\0');
    std::optional<StdoutCapture> capture;
    if (!verbose) capture.emplace();
    try {
      tetrahedralize(sw.data(), &in, &result);
    } catch (int c) {
      o.code = c;
    } catch (const std::bad_alloc&) {
      o.code = 1;
    }
    if (capture) o.printed = capture->finish();
  };
  // TetGen 1.5.0 may crash (not throw) on self-intersecting facets during the boundary
  // recovery, so look for intersections first with its -d diagnosis, which returns the
  // offending faces instead of a mesh.
  {
    tetgenio check;
    run("pzQd", check);
    if (o.code != 0) return o;
    if (check.numberoftrifaces > 0 && check.trifacelist && check.pointlist) {
      o.intersecting = check.numberoftrifaces;
      for (int k = 0; k < 3; ++k) {
        const int v = check.trifacelist[k] - check.firstnumber;
        if (v < 0 || v >= check.numberofpoints) continue;
        for (int a = 0; a < 3; ++a) o.intersectAt[a] += check.pointlist[3 * v + a] / 3.0;
      }
      return o;
    }
  }
  tetgenio out;
  run(switchText, out);
  if (o.code != 0) return o;
  if (out.pointlist && out.numberofpoints > 0)
    o.points.assign(out.pointlist, out.pointlist + 3 * size_t(out.numberofpoints));
  if (out.tetrahedronlist && out.numberoftetrahedra > 0 && out.numberofcorners >= 4) {
    o.tets.resize(4 * size_t(out.numberoftetrahedra));
    for (size_t t = 0; t < size_t(out.numberoftetrahedra); ++t)
      for (int k = 0; k < 4; ++k)
        o.tets[4 * t + k] =
            out.tetrahedronlist[size_t(out.numberofcorners) * t + k] - out.firstnumber;
  }
  if (out.trifacelist && out.numberoftrifaces > 0) {
    o.faces.assign(out.trifacelist, out.trifacelist + 3 * size_t(out.numberoftrifaces));
    for (int& v : o.faces) v -= out.firstnumber;
  }
  return o;
}

// ---- running TetGen in a child process ----------------------------------------------------

template <class T>
void putPod(std::string& buf, const T& v) {
  buf.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void putArray(std::string& buf, const std::vector<T>& v) {
  putPod<uint64_t>(buf, v.size());
  buf.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

class Unpacker {
 public:
  explicit Unpacker(const std::string& buf) : m_buf(buf) {}
  template <class T>
  T pod() {
    T v{};
    if (m_pos + sizeof(T) > m_buf.size()) throw std::runtime_error("short");
    std::memcpy(&v, m_buf.data() + m_pos, sizeof(T));
    m_pos += sizeof(T);
    return v;
  }
  template <class T>
  std::vector<T> array() {
    const uint64_t n = pod<uint64_t>();
    if (n > (m_buf.size() - m_pos) / sizeof(T)) throw std::runtime_error("short");
    std::vector<T> v(n);
    // An empty vector's data() may be null, and memcpy(nullptr, ..., 0) is undefined
    // (UBSan reports it): copy only when there is something to copy.
    if (n != 0) std::memcpy(v.data(), m_buf.data() + m_pos, n * sizeof(T));
    m_pos += n * sizeof(T);
    return v;
  }

 private:
  const std::string& m_buf;
  size_t m_pos = 0;
};

std::string pack(const RunOutcome& o) {
  std::string buf;
  putPod(buf, o.code);
  putPod(buf, o.intersecting);
  putPod(buf, o.intersectAt.x);
  putPod(buf, o.intersectAt.y);
  putPod(buf, o.intersectAt.z);
  putArray(buf, o.points);
  putArray(buf, o.tets);
  putArray(buf, o.faces);
  putArray(buf, std::vector<char>(o.printed.begin(), o.printed.end()));
  return buf;
}

RunOutcome unpack(const std::string& buf) {
  Unpacker u(buf);
  RunOutcome o;
  o.code = u.pod<int>();
  o.intersecting = u.pod<int>();
  o.intersectAt.x = u.pod<double>();
  o.intersectAt.y = u.pod<double>();
  o.intersectAt.z = u.pod<double>();
  o.points = u.array<double>();
  o.tets = u.array<int>();
  o.faces = u.array<int>();
  const auto printed = u.array<char>();
  o.printed.assign(printed.begin(), printed.end());
  return o;
}

// TetGen 1.5.0 can crash on inputs its checks miss. Run it in a forked child, so that a
// crash becomes an error message instead of taking the caller down; the result comes back
// through a pipe. Falls back to running in-process when fork() is not possible.
RunOutcome runIsolated(const Surface& surface, const std::string& switchText, bool verbose,
                       const std::string& source) {
#if defined(TET_ASAN)
  // Under AddressSanitizer (the sanitizer build), in-process: ASan's allocator has no fork
  // handlers, so a child forked while another thread (a library's thread pool starting up)
  // holds the allocator's lock deadlocks in its first malloc — observed as a hang in the
  // sanitizer stage with GCC 12's libasan. Clang 14's runtime (the sanitize preset's) is
  // the same: neither intercepts fork() nor registers pthread_atfork handlers.
  // glibc's malloc, in every other build, is fork-safe.
  (void)source;
  return runTetGen(surface, switchText, verbose);
#endif
  int fds[2];
  if (::pipe(fds) != 0) return runTetGen(surface, switchText, verbose);
  std::fflush(stdout);
  std::fflush(stderr);
  // The child's stderr (where TetGen's failed assertions go) lands here, for the message.
  std::FILE* errors = std::tmpfile();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    if (errors) std::fclose(errors);
    return runTetGen(surface, switchText, verbose);
  }
  if (pid == 0) {
    ::close(fds[0]);
    if (errors && !verbose) ::dup2(::fileno(errors), 2);
    RunOutcome o;
    try {
      o = runTetGen(surface, switchText, verbose);
    } catch (...) {
      o = RunOutcome{};
      o.code = 2;
    }
    const std::string buf = pack(o);
    size_t done = 0;
    while (done < buf.size()) {
      const ssize_t n = ::write(fds[1], buf.data() + done, buf.size() - done);
      if (n <= 0) ::_exit(3);
      done += size_t(n);
    }
    ::close(fds[1]);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string buf;
  char chunk[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fds[0], chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    buf.append(chunk, size_t(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::string stderrText;
  if (errors) {
    std::rewind(errors);
    char line[1024];
    while (std::fgets(line, sizeof line, errors) && stderrText.size() < (1u << 16))
      stderrText += line;
    std::fclose(errors);
  }
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    std::string msg = source + ": TetGen crashed (signal " + std::to_string(sig) + ", " +
                      (::strsignal(sig) ? ::strsignal(sig) : "?") +
                      ") on this input: it is probably degenerate or self-intersecting in a "
                      "way TetGen's checks miss";
    if (const size_t a = stderrText.find("Assertion"); a != std::string::npos) {
      std::string assertion = stderrText.substr(a, stderrText.find('\n', a) - a);
      msg += " (" + assertion + ")";
    }
    throw std::runtime_error(msg);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(source + ": TetGen's worker process failed");
  try {
    return unpack(buf);
  } catch (const std::runtime_error&) {
    throw std::runtime_error(source + ": TetGen's worker process returned a short result");
  }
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
    throw OptionError("quality", formatNumber(options.quality) +
                                     " must be 0 (off) or at least 1 (TetGen needs a "
                                     "radius-edge bound above 1 to terminate)");
  if (options.maxVolume < 0.0)
    throw OptionError("max_volume", formatNumber(options.maxVolume) + " must be positive");
  checkClosed(surface, source);
  checkPlanar(surface, source);
  const Bounds box = surface.bounds();
  if (!(box.extent().x > 0 && box.extent().y > 0 && box.extent().z > 0))
    throw std::runtime_error(source +
                             ": the surface is flat (its bounding box has zero "
                             "thickness), it encloses no volume");

  TetGenResult result;
  result.report.switches = tetgenSwitches(options, surface);
  result.report.inputPoints = surface.points.size();
  result.report.inputFacets = surface.facets.size();

  const auto start = std::chrono::steady_clock::now();
  const RunOutcome out = options.isolate
                             ? runIsolated(surface, result.report.switches, options.verbose, source)
                             : runTetGen(surface, result.report.switches, options.verbose);
  result.report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (out.intersecting > 0) {
    std::ostringstream msg;
    msg << source << ": the surface intersects itself: " << out.intersecting
        << " facets cross others (one of them near " << out.intersectAt.x << ", "
        << out.intersectAt.y << ", " << out.intersectAt.z << ")";
    throw std::runtime_error(msg.str());
  }
  if (out.code != 0) {
    std::string msg = source + ": " + reasonOf(out.code);
    const std::string detail = tetgenDetail(out.printed);
    if (!detail.empty()) msg += " — TetGen: " + detail;
    throw std::runtime_error(msg);
  }
  if (out.tets.empty() || out.points.empty()) {
    throw std::runtime_error(source +
                             ": TetGen produced no tetrahedra: the surface encloses no "
                             "volume (is it open, or carved away entirely by its holes?)");
  }
  const size_t pointCount = out.points.size() / 3;
  for (int v : out.tets)
    if (v < 0 || size_t(v) >= pointCount)
      throw std::runtime_error(source + ": TetGen returned a tet with vertex " + std::to_string(v) +
                               " of " + std::to_string(pointCount));
  for (int v : out.faces)
    if (v < 0 || size_t(v) >= pointCount)
      throw std::runtime_error(source + ": TetGen returned a face with vertex " +
                               std::to_string(v) + " of " + std::to_string(pointCount));

  std::vector<glm::dvec3> points(pointCount);
  for (size_t i = 0; i < points.size(); ++i)
    points[i] = {out.points[3 * i], out.points[3 * i + 1], out.points[3 * i + 2]};
  std::vector<Tet> tets(out.tets.size() / 4);
  for (size_t t = 0; t < tets.size(); ++t)
    for (int k = 0; k < 4; ++k) tets[t][k] = uint32_t(out.tets[4 * t + k]);
  result.boundary.resize(out.faces.size() / 3);
  for (size_t f = 0; f < result.boundary.size(); ++f)
    for (int k = 0; k < 3; ++k) result.boundary[f][k] = uint32_t(out.faces[3 * f + k]);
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

TetMesh delaunayTetrahedralization(const std::vector<glm::dvec3>& points,
                                   const std::string& source) {
  if (points.size() < 4 || points.size() > size_t(std::numeric_limits<int>::max() / 3))
    throw std::runtime_error(source + ": " + std::to_string(points.size()) +
                             " points: a Delaunay tetrahedralisation needs 4 or more");
  for (const glm::dvec3& p : points)
    if (!std::isfinite(p.x + p.y + p.z))
      throw std::runtime_error(source + ": a point has a non-finite coordinate");
  tetgenio in, out;
  in.firstnumber = 0;
  in.numberofpoints = int(points.size());
  in.pointlist = new REAL[3 * points.size()];
  for (size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) in.pointlist[3 * i + k] = points[i][k];
  char switches[] = "zQ";
  int code = 0;
  {
    StdoutCapture capture;
    try {
      tetrahedralize(switches, &in, &out);
    } catch (int c) {
      code = c;
    } catch (const std::bad_alloc&) {
      code = 1;
    }
  }
  if (code != 0) throw std::runtime_error(source + ": " + reasonOf(code));
  if (!out.tetrahedronlist || out.numberoftetrahedra <= 0 || out.numberofcorners < 4)
    throw std::runtime_error(source + ": TetGen produced no tetrahedra (are the points coplanar?)");
  std::vector<glm::dvec3> outPoints(size_t(out.numberofpoints));
  for (size_t i = 0; i < outPoints.size(); ++i)
    outPoints[i] = {out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]};
  std::vector<Tet> tets(size_t(out.numberoftetrahedra));
  for (size_t t = 0; t < tets.size(); ++t) {
    for (int k = 0; k < 4; ++k) {
      const int v = out.tetrahedronlist[size_t(out.numberofcorners) * t + k] - out.firstnumber;
      if (v < 0 || size_t(v) >= outPoints.size())
        throw std::runtime_error(source + ": TetGen returned a tet with vertex " +
                                 std::to_string(v));
      tets[t][k] = uint32_t(v);
    }
  }
  std::vector<double> zero(outPoints.size(), 0.0);
  return TetMesh(std::move(outPoints), std::move(tets), std::move(zero), "zero");
}

}  // namespace tet
