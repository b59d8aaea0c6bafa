// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender mesh`: tetrahedralise a closed surface with TetGen, give it a field, write it.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "io/mesh_writer.h"
#include "io/raw_volume.h"
#include "io/surface_files.h"
#include "io/surface_mesh.h"

namespace tet {
namespace {

std::vector<cli::OptionSpec> meshOptionSpecs() {
  return {
      {"quality", "Q", "radius-edge ratio bound (TetGen -q); 0 turns quality refinement off", "2"},
      {"min-dihedral", "DEG", "also bound the smallest dihedral angle (TetGen -q Q/DEG)", ""},
      {"max-volume", "V", "largest tetrahedron volume, world units cubed (TetGen -a)", "none"},
      {"keep-boundary", "", "add no Steiner points on the input surface (TetGen -Y)", ""},
      {"field", "NAME",
       "analytic field at the vertices: boundary-distance | x | y | z | radius | marschner-lobb",
       "boundary-distance"},
      {"volume", "RAW", "instead of --field, sample this .raw volume (trilinear) at the vertices",
       ""},
      {"dims", "NXxNYxNZ", "--volume: grid points", "from the file name"},
      {"type", "T", "--volume: uint8 | uint16 | float32", "from the file name"},
      {"spacing", "X,Y,Z", "--volume: grid spacing", "1,1,1"},
      {"origin", "X,Y,Z", "--volume: grid origin", "0,0,0"},
      {"out", "FILE", "output mesh: .node (+ .ele beside it) or .vtk", ""},
      {"verbose", "", "let TetGen print its statistics", ""},
      {"quiet", "", "print nothing but errors", ""},
      {"help", "", "show this help", ""},
  };
}

TetGenOptions tetgenOptions(const cli::Args& args) {
  TetGenOptions o;
  if (auto q = args.getDouble("quality")) o.quality = *q;
  if (auto d = args.getDouble("min-dihedral")) {
    if (!(*d > 0.0 && *d < 70.0))
      throw std::runtime_error("--min-dihedral: " + *args.get("min-dihedral") +
                               " must be between 0 and 70 degrees");
    o.minDihedral = *d;
  }
  if (auto v = args.getDouble("max-volume")) {
    if (!(*v > 0.0))
      throw std::runtime_error("--max-volume: " + *args.get("max-volume") + " must be positive");
    o.maxVolume = *v;
  }
  o.keepBoundary = args.has("keep-boundary");
  o.verbose = args.has("verbose");
  return o;
}

}  // namespace

int meshCommand(const std::vector<std::string>& words) {
  const auto specs = meshOptionSpecs();
  const cli::Args args(words, specs, 1);
  if (args.has("help")) {
    std::cout << cli::helpText(
        "tetrender mesh SURFACE --out OUT.node|OUT.vtk [options]",
        "Tetrahedralises the volume a closed surface encloses with TetGen (SURFACE: .off,\n"
        ".stl, .ply, or a TetGen PLC .poly/.smesh with holes and regions), gives the\n"
        "vertices a scalar field (an analytic one, or a .raw volume sampled there), and\n"
        "writes the mesh. Self-intersecting or open surfaces are reported, nothing written.",
        specs);
    return 0;
  }
  if (args.positional().empty()) throw std::runtime_error("mesh: no input surface (see --help)");
  const std::string in = args.positional()[0];
  if (!surfaceFormatOf(in))
    throw std::runtime_error(in + ": not a surface file (.off .stl .ply .poly .smesh)");
  const auto out = args.get("out");
  if (!out) throw std::runtime_error("mesh: --out OUT.node|OUT.vtk is required");
  if (args.has("volume") && args.has("field"))
    throw std::runtime_error("mesh: give --field or --volume, not both");
  const TetGenOptions options = tetgenOptions(args);
  // Fail before the (possibly long) meshing when the output cannot be written.
  const std::filesystem::path outDir = std::filesystem::path(*out).parent_path();
  if (!outDir.empty() && !std::filesystem::is_directory(outDir))
    throw std::runtime_error(*out + ": folder '" + outDir.string() + "' does not exist");

  std::optional<RegularVolume> volume;
  if (auto raw = args.get("volume")) {
    RawVolumeOptions ro;
    if (auto d = args.get("dims")) {
      ro.dims = parseDims(*d);
      if (!ro.dims) throw std::runtime_error("--dims: '" + *d + "' is not NXxNYxNZ");
    }
    if (auto t = args.get("type")) {
      ro.type = parseRawType(*t);
      if (!ro.type)
        throw std::runtime_error("--type: '" + *t + "' is not " +
                                 enumChoices<RawType>(kRawTypeNames));
    }
    if (auto v = args.getVec3("spacing")) ro.spacing = *v;
    if (auto v = args.getVec3("origin")) ro.origin = *v;
    if (!ro.dims) {
      if (auto named = parseRawFileName(*raw)) ro.dims = named->first;
    }
    TetMesh grid = readRawVolume(*raw, ro);
    volume = RegularVolume{*ro.dims, ro.origin, ro.spacing, grid.scalars()};
  }

  const SurfaceMesh result =
      meshSurfaceFile(in, args.get("field").value_or(""), options, volume ? &*volume : nullptr);
  writeMesh(*out, result.mesh);
  if (!args.has("quiet")) {
    std::printf(
        "wrote %s: %zu vertices, %zu tets (%zu Steiner points) from %zu points, %zu facets; "
        "field %s [%g, %g]; TetGen -%s %.3f s\n",
        out->c_str(), result.mesh.vertexCount(), result.mesh.tetCount(),
        result.report.steinerPoints, result.surfacePoints, result.surfaceFacets,
        result.mesh.scalarName().c_str(), result.mesh.scalarMin(), result.mesh.scalarMax(),
        result.report.switches.c_str(), result.report.seconds);
  }
  return 0;
}

}  // namespace tet
