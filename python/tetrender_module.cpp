// SPDX-License-Identifier: AGPL-3.0-or-later
// tetrender._core: the native half of the Python module (python/tetrender/__init__.py is the
// other). Render and read settings arrive as one JSON object, the keywords the package was
// given (a dict), and are read, checked and stored by the settings table
// (tetrender/settings.h), as scene files are. A setting refused raises
// tetrender._core.SettingError(key, message, wrong_kind), which the package turns into the
// TypeError or ValueError that names the keyword; other std::invalid_argument become
// ValueError and std::runtime_error RuntimeError (pybind11's own), message unchanged.
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/task_arena.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/image_io.h"
#include "io/mesh_reader.h"
#include "io/transfer_function_json.h"
#include "mesh/tet_mesh.h"
#include "render/renderer.h"
#include "render/transfer_function.h"
#include "tetrender/animation.h"
#include "tetrender/check.h"
#include "tetrender/compare.h"
#include "tetrender/render.h"
#include "tetrender/settings.h"

namespace py = pybind11;

namespace tet {
namespace {

/// Arrays in: C-contiguous, converted to the element type only when they are not of it.
template <typename T>
using InArray = py::array_t<T, py::array::c_style | py::array::forcecast>;

/// Throws std::invalid_argument unless `a` has `ndim` dimensions and, where `cols` > 0, that
/// many columns: "points: shape (10, 2), expected (N, 3)".
void requireShape(const py::array& a, const char* name, py::ssize_t ndim, py::ssize_t cols) {
  bool ok = a.ndim() == ndim && (cols <= 0 || a.shape(ndim - 1) == cols);
  if (ok) return;
  std::ostringstream msg;
  msg << name << ": shape (";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) msg << (i ? ", " : "") << a.shape(i);
  msg << (a.ndim() == 1 ? ",)" : ")") << ", expected " << (ndim == 1 ? "(N,)" : "(N, ")
      << (ndim == 1 ? "" : std::to_string(cols) + ")");
  throw std::invalid_argument(msg.str());
}

/// The mesh from numpy arrays: one copy into the mesh's own arrays (the constructor
/// validates them and reorients negative tets in place, so it cannot borrow the caller's).
std::shared_ptr<TetMesh> meshFromArrays(const InArray<double>& points, const InArray<int64_t>& tets,
                                        const std::optional<InArray<double>>& pointScalars,
                                        std::string name,
                                        const std::optional<InArray<double>>& cellScalars) {
  requireShape(points, "points", 2, 3);
  requireShape(tets, "tets", 2, 4);
  if (pointScalars.has_value() == cellScalars.has_value())
    throw std::invalid_argument("Mesh: give either scalars (one per point) or cell_scalars "
                                "(one per tet)");
  const InArray<double>& scalars = pointScalars ? *pointScalars : *cellScalars;
  requireShape(scalars, pointScalars ? "scalars" : "cell_scalars", 1, 0);
  const size_t n = size_t(points.shape(0)), m = size_t(tets.shape(0));
  std::vector<glm::dvec3> positions(n);
  static_assert(sizeof(glm::dvec3) == 3 * sizeof(double));
  if (n) std::memcpy(positions.data(), points.data(), n * sizeof(glm::dvec3));
  std::vector<Tet> cells(m);
  const int64_t* t = tets.data();
  for (size_t i = 0; i < m; ++i) {
    for (int k = 0; k < 4; ++k) {
      const int64_t v = t[i * 4 + k];
      // Negative or beyond 32 bits: the constructor's message, with the value as given.
      if (v < 0 || uint64_t(v) >= n) {
        std::ostringstream msg;
        msg << "tet " << i << " refers to vertex " << v << ", but the mesh has " << n
            << " vertices";
        throw std::invalid_argument(msg.str());
      }
      cells[i][k] = uint32_t(v);
    }
  }
  std::vector<double> values(scalars.data(), scalars.data() + scalars.shape(0));
  py::gil_scoped_release release;
  if (cellScalars)
    return std::make_shared<TetMesh>(TetMesh::withCellScalars(
        std::move(positions), std::move(cells), std::move(values), std::move(name)));
  return std::make_shared<TetMesh>(std::move(positions), std::move(cells), std::move(values),
                                   std::move(name));
}

/// A read-only numpy view of `count` rows of `cols` elements at `data`, kept alive by `owner`.
template <typename T>
py::array view(const T* data, size_t count, size_t cols, py::handle owner) {
  py::array a(py::dtype::of<T>(), {py::ssize_t(count), py::ssize_t(cols)},
              {py::ssize_t(cols * sizeof(T)), py::ssize_t(sizeof(T))}, data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

TransferFunction transferFunctionFromArrays(const InArray<double>& colors,
                                            const InArray<double>& opacities) {
  requireShape(colors, "colors", 2, 4);
  requireShape(opacities, "opacities", 2, 2);
  std::vector<ColorKnot> c(size_t(colors.shape(0)));
  for (size_t i = 0; i < c.size(); ++i) {
    const double* row = colors.data() + i * 4;
    c[i] = {row[0], {row[1], row[2], row[3]}};
  }
  std::vector<OpacityKnot> o(size_t(opacities.shape(0)));
  for (size_t i = 0; i < o.size(); ++i)
    o[i] = {opacities.data()[i * 2], opacities.data()[i * 2 + 1]};
  return TransferFunction(std::move(c), std::move(o));
}

/// The settings object the package sends (its keywords as JSON text).
nlohmann::json settingsObject(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (!j.is_object()) throw std::invalid_argument("settings: not a JSON object");
  return j;
}

std::shared_ptr<TetMesh> readMeshFile(const std::string& path, const std::string& settings) {
  const MeshReadOptions options = readOptionsFromJson(settingsObject(settings));
  py::gil_scoped_release release;
  return std::make_shared<TetMesh>(readMesh(path, options));
}

/// The scene `tetrender render` would resolve for `mesh` with these settings; `tf`, when
/// given, replaces the transfer function.
Scene sceneFor(const TetMesh& mesh, const std::string& settings, const TransferFunction* tf,
               int* orbit = nullptr) {
  const SceneSpec spec = sceneSpecFromJson(settingsObject(settings), kInPython);
  if (!orbit && spec.orbit > 0)
    throw SettingError("orbit", "this function renders one view; render_orbit() renders the "
                                "frames of an orbit", false);
  if (orbit) *orbit = spec.orbit;
  Scene scene = resolveSceneFor(mesh, mesh.scalarName(), spec);
  if (tf) scene.tf = *tf;
  return scene;
}

// Image::composited() and the clamp are what writeImage() does to a float image: RGB over
// the background and A, clamped to [0, 1], into h·w·4 floats at `dst`.
void writePixels(const Image& image, const glm::dvec3& background, float* dst) {
  const std::vector<float> rgb = image.composited(background);
  const size_t pixels = size_t(image.width) * image.height;
  for (size_t i = 0; i < pixels; ++i) {
    for (int c = 0; c < 3; ++c) dst[i * 4 + c] = std::clamp(rgb[i * 3 + c], 0.0f, 1.0f);
    dst[i * 4 + 3] = std::clamp(image.rgba[i * 4 + 3], 0.0f, 1.0f);
  }
}

/// `tetrender render --orbit N` of `mesh`: the frames as an (N, h, w, 4) float32 array, each
/// as renderMesh() gives one; the mesh and look prepared once (tetrender/animation.h).
py::array_t<float> renderOrbitFrames(const TetMesh& mesh, const std::string& settings,
                                     const TransferFunction* tf) {
  int frames = 0;
  const Scene scene = sceneFor(mesh, settings, tf, &frames);
  if (frames <= 0) throw SettingError("orbit", "must be given: the number of frames", true);
  const int w = scene.camera.width, h = scene.camera.height;
  py::array_t<float> out({py::ssize_t(frames), py::ssize_t(h), py::ssize_t(w), py::ssize_t(4)});
  float* dst = out.mutable_data();
  {
    py::gil_scoped_release release;
    tbb::task_arena arena(scene.threads > 0 ? scene.threads : tbb::info::default_concurrency());
    arena.execute([&] {
      renderOrbit(scene, mesh, frames, [&](const AnimationFrame& frame) {
        writePixels(frame.image, scene.background, dst + size_t(frame.index) * w * h * 4);
      });
    });
  }
  return out;
}

/// `tetrender compare` of `mesh`: the report as JSON text, as `compare --json` writes it.
std::string compareMesh(const TetMesh& mesh, const std::string& settings,
                        const TransferFunction* tf, std::optional<std::pair<int, int>> pixel,
                        int maxListed, int referenceStride, const std::string& label) {
  if (maxListed < 0)
    throw SettingError("list", std::to_string(maxListed) + " is negative", false);
  if (referenceStride < 0)
    throw SettingError("reference_stride", std::to_string(referenceStride) + " is negative",
                       false);
  Scene scene = sceneFor(mesh, settings, tf);
  scene.meshLabel = label;
  CompareOptions options;
  options.pixel = pixel;
  options.maxListed = size_t(maxListed);
  options.referenceStride = referenceStride;
  std::string report;
  {
    py::gil_scoped_release release;
    tbb::task_arena arena(scene.threads > 0 ? scene.threads : tbb::info::default_concurrency());
    arena.execute([&] { report = compareBackends(scene, mesh, options).report.dump(); });
  }
  return report;
}

/// `tetrender render` of `mesh` with these settings, as an (h, w, 4) float32 array:
/// RGB = C + T·background and A = 1 − T, clamped to [0, 1], exactly the values the CLI
/// writes to a float image. `tf`, when given, replaces the transfer function.
py::array_t<float> renderMesh(const TetMesh& mesh, const std::string& settings,
                              const TransferFunction* tf) {
  const Scene scene = sceneFor(mesh, settings, tf);
  Image image;
  {
    py::gil_scoped_release release;
    // An arena of its own: the thread count holds for this render only, and two Python
    // threads rendering at once do not change each other's.
    tbb::task_arena arena(scene.threads > 0 ? scene.threads : tbb::info::default_concurrency());
    arena.execute([&] { image = renderScene(scene, mesh).image; });
  }
  py::array_t<float> out({py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(4)});
  writePixels(image, scene.background, out.mutable_data());
  return out;
}

/// An image file as (h, w, 4) float32: RGB, and A (1 where the file has no alpha).
py::array_t<float> readImageFile(const std::string& path) {
  Image image;
  {
    py::gil_scoped_release release;
    image = readImage(path);
  }
  py::array_t<float> out({py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(4)});
  std::copy(image.rgba.begin(), image.rgba.end(), out.mutable_data());
  return out;
}

/// `tetrender check` of `mesh`: the report as JSON text (the package turns it into a dict).
std::string checkReport(const TetMesh& mesh, const std::string& label,
                        std::optional<double> tolerance, int examples) {
  if (tolerance && !(*tolerance >= 0.0))
    throw SettingError("tolerance", "must be >= 0", false);
  if (examples < 0 || examples > 1000000)
    throw SettingError("examples", std::to_string(examples) + " is outside [0, 1000000]", false);
  CheckOptions options;
  options.tolerance = tolerance;
  options.maxExamples = size_t(examples);
  MeshReport report;
  {
    py::gil_scoped_release release;
    report = checkMesh(mesh, options);
  }
  return meshReportJson(label, report).dump();
}

}  // namespace
}  // namespace tet

PYBIND11_MODULE(_core, m) {
  using namespace tet;
  m.doc() = "tetrender's native extension; use the package `tetrender`.";
  m.attr("__version__") = TET_VERSION;

  py::class_<TetMesh, std::shared_ptr<TetMesh>>(m, "Mesh", py::dynamic_attr(),
                                                R"(A tetrahedral mesh with one scalar per vertex.

Mesh(points, tets, scalars, name="scalar"): points (N, 3) float64, tets (M, 4) vertex
indices (0-based), scalars (N,). Or cell data, Mesh(points, tets, cell_scalars=values): one
value per tet, constant over it. The arrays are copied once into the mesh (which validates
them and reorients negative tets); points, tets, scalars and cell_scalars are read-only
views of the mesh's own arrays, no copy.)")
      .def(py::init(&meshFromArrays), py::arg("points"), py::arg("tets"),
           py::arg("scalars") = py::none(), py::arg("name") = "scalar", py::kw_only(),
           py::arg("cell_scalars") = py::none())
      .def_property_readonly("cell_data", &TetMesh::cellData,
                             "True when the scalar is per tet (cell_scalars), not per point.")
      .def_property_readonly(
          "cell_scalars",
          [](py::object self) {
            const auto& t = self.cast<const TetMesh&>();
            return view(t.cellScalars().data(), t.cellScalars().size(), 1, self)
                .attr("reshape")(-1);
          },
          "(M,) float64, read-only view: the per-tet scalar of cell data; empty for point data")
      .def_property_readonly("vertex_count", &TetMesh::vertexCount)
      .def_property_readonly("tet_count", &TetMesh::tetCount)
      .def_property_readonly("scalar_name", &TetMesh::scalarName)
      .def_property_readonly(
          "scalar_range",
          [](const TetMesh& t) { return py::make_tuple(t.scalarMin(), t.scalarMax()); },
          "Smallest and largest finite scalar; (0, 0) when there is none.")
      .def_property_readonly(
          "bounds",
          [](const TetMesh& t) {
            const Bounds& b = t.bounds();
            return py::make_tuple(py::make_tuple(b.lo.x, b.lo.y, b.lo.z),
                                  py::make_tuple(b.hi.x, b.hi.y, b.hi.z));
          },
          "((xmin, ymin, zmin), (xmax, ymax, zmax))")
      .def_property_readonly(
          "points",
          [](py::object self) {
            const auto& t = self.cast<const TetMesh&>();
            return view(reinterpret_cast<const double*>(t.positions().data()), t.vertexCount(), 3,
                        self);
          },
          "(N, 3) float64, read-only view")
      .def_property_readonly(
          "tets",
          [](py::object self) {
            const auto& t = self.cast<const TetMesh&>();
            return view(reinterpret_cast<const uint32_t*>(t.tets().data()), t.tetCount(), 4, self);
          },
          "(M, 4) uint32, read-only view; every tet positively oriented")
      .def_property_readonly(
          "scalars",
          [](py::object self) {
            const auto& t = self.cast<const TetMesh&>();
            return view(t.scalars().data(), t.vertexCount(), 1, self).attr("reshape")(-1);
          },
          "(N,) float64, read-only view (all 0 for cell data: see cell_scalars)")
      .def_property_readonly("total_volume", &TetMesh::totalVolume)
      .def("__repr__", [](const TetMesh& t) {
        return "<tetrender.Mesh: " + std::to_string(t.vertexCount()) + " vertices, " +
               std::to_string(t.tetCount()) + " tets, scalar '" + t.scalarName() + "'>";
      });

  py::class_<TransferFunction>(m, "TransferFunction", R"(Piecewise-linear colour and opacity.

TransferFunction(colors, opacities): colors (K, 4) rows [s, r, g, b] (linear RGB in [0, 1]),
opacities (L, 2) rows [s, alpha]; knots non-decreasing in s, clamped outside.)")
      .def(py::init(&transferFunctionFromArrays), py::arg("colors"), py::arg("opacities"))
      .def_static("from_file", &readTransferFunction, py::arg("path"),
                  "A ParaView colour-map preset file (the CLI's --tf).")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& source) {
            return parseTransferFunctionJson(text, source);
          },
          py::arg("text"), py::arg("source") = "<json>",
          "A ParaView preset from its JSON text; errors name `source`.")
      .def_static("ramp", &TransferFunction::ramp, py::arg("s0"), py::arg("s1"),
                  "ParaView's Cool to Warm with opacity 0 → 1 over [s0, s1].")
      .def("color",
           [](const TransferFunction& tf, double s) {
             const glm::dvec3 c = tf.color(s);
             return py::make_tuple(c.r, c.g, c.b);
           })
      .def("opacity", &TransferFunction::opacity)
      .def_property_readonly("colors",
                             [](const TransferFunction& tf) {
                               const auto& k = tf.colorKnots();
                               py::array_t<double> a({py::ssize_t(k.size()), py::ssize_t(4)});
                               for (size_t i = 0; i < k.size(); ++i) {
                                 a.mutable_at(i, 0) = k[i].s;
                                 for (int c = 0; c < 3; ++c) a.mutable_at(i, c + 1) = k[i].rgb[c];
                               }
                               return a;
                             })
      .def_property_readonly("opacities", [](const TransferFunction& tf) {
        const auto& k = tf.opacityKnots();
        py::array_t<double> a({py::ssize_t(k.size()), py::ssize_t(2)});
        for (size_t i = 0; i < k.size(); ++i) {
          a.mutable_at(i, 0) = k[i].s;
          a.mutable_at(i, 1) = k[i].alpha;
        }
        return a;
      });

  // SettingError(key, message, wrong_kind): a ValueError the package re-raises naming the
  // keyword (TypeError when wrong_kind).
  static py::exception<SettingError> settingError(m, "SettingError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const OptionError& e) {
      const auto* s = dynamic_cast<const SettingError*>(&e);
      const py::tuple args = py::make_tuple(e.option(), e.message(), s && s->wrongKind());
      PyErr_SetObject(settingError.ptr(), args.ptr());
    }
  });
  m.def(
      "setting_keys",
      [] {
        std::vector<std::string> keys;
        for (const Setting& s : settings())
          if (s.places & kInPython) keys.emplace_back(s.key);
        return keys;
      },
      "The keys of the settings the Python module takes (the settings table's).");
  m.def(
      "settings_table",
      [] {
        static const char* const kKinds[] = {"number", "integer", "vec3",  "size", "dims",
                                             "choice", "switch",  "text",  "path"};
        py::list table;
        for (const Setting& s : settings()) {
          if (!(s.places & kInPython)) continue;
          py::dict d;
          d["key"] = std::string(s.key);
          d["kind"] = kKinds[int(s.kind)];
          d["lo"] = s.lo;
          d["hi"] = s.hi;
          d["lo_open"] = s.loOpen;
          d["hi_open"] = s.hiOpen;
          d["choices"] = s.choices;
          d["reader"] = s.reader;
          d["flag"] = s.flagName();
          table.append(d);
        }
        return table;
      },
      "The settings the Python module takes, as the settings table states them.");
  m.def(
      "reader_setting_keys",
      [] {
        std::vector<std::string> keys;
        for (const Setting& s : settings())
          if ((s.places & kInPython) && s.reader) keys.emplace_back(s.key);
        return keys;
      },
      "The keys of the reader settings (read()'s keywords).");
  m.def("read", &readMeshFile, py::arg("path"), py::arg("settings"),
        "readMesh with the reader settings as a JSON object's text.");
  m.def("check", &checkReport, py::arg("mesh"), py::arg("label"), py::arg("tolerance"),
        py::arg("examples"), "`tetrender check`'s JSON report of `mesh`, as text.");
  m.def("compare", &compareMesh, py::arg("mesh"), py::arg("settings"), py::arg("tf"), py::arg("pixel"),
        py::arg("max_listed"), py::arg("reference_stride"), py::arg("label"),
        "`tetrender compare`'s JSON report of `mesh`, as text.");
  m.def("read_image", &readImageFile, py::arg("path"),
        "An image file (what `tetrender render --out` writes) as (h, w, 4) float32.");
  m.def(
      "render",
      [](const TetMesh& mesh, const std::string& settings, const TransferFunction* tf) {
        return renderMesh(mesh, settings, tf);
      },
      py::arg("mesh"), py::arg("settings"), py::arg("tf") = nullptr,
      "`tetrender render` of `mesh` with the settings (a JSON object's text); (h, w, 4) "
      "float32.");
  m.def("render_orbit", &renderOrbitFrames, py::arg("mesh"), py::arg("settings"),
        py::arg("tf") = nullptr,
        "`tetrender render --orbit N` of `mesh` with the settings (a JSON object's text, "
        "with orbit); (N, h, w, 4) float32.");
}
