// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/check.h"

#include <cstdio>
#include <sstream>

namespace tet {
namespace {

std::string examples(const DefectList& d, const char* what) {
  if (d.count == 0) return "";
  std::ostringstream out;
  out << "  (" << what << " ";
  for (size_t i = 0; i < d.examples.size(); ++i) out << (i ? ", " : "") << d.examples[i];
  if (d.count > d.examples.size()) out << ", …";
  out << ")";
  return out.str();
}

std::string faceExamples(const DefectList& d) {
  if (d.count == 0) return "";
  std::ostringstream out;
  out << "  (tet.face ";
  for (size_t i = 0; i < d.examples.size(); ++i)
    out << (i ? ", " : "") << d.examples[i] / 4 << "." << d.examples[i] % 4;
  if (d.count > d.examples.size()) out << ", …";
  out << ")";
  return out.str();
}

const char* yesNo(bool b) { return b ? "yes" : "no"; }

nlohmann::json defectJson(const DefectList& d) {
  return {{"count", d.count}, {"examples", d.examples}};
}

}  // namespace

void printMeshReport(std::ostream& out, const std::string& label, const MeshReport& r) {
  const QualityStats& q = r.quality;
  char line[512];
  out << "mesh " << label << ": " << r.vertexCount << " vertices, " << r.tetCount << " tets\n";
  out << "orientation (exact predicates, as read)\n";
  out << "  positive " << r.positiveTets << ", inverted " << r.invertedTets.count
      << examples(r.invertedTets, "tets") << "\n";
  out << "  zero volume " << r.zeroVolumeTets.count << " (coincident " << r.coincidentTets
      << ", collinear " << r.collinearTets << ", coplanar " << r.coplanarTets << ")"
      << examples(r.zeroVolumeTets, "tets") << "\n";
  out << "quality (" << q.measured << " tets of non-zero volume)\n";
  std::snprintf(line, sizeof line,
                "  dihedral angle  min %.4f°  max %.4f°\n"
                "  radius-edge     min %.4g  mean %.4g  max %.4g\n"
                "  volume          min %.6g  max %.6g  total %.10g\n",
                q.minDihedralDeg, q.maxDihedralDeg, q.minRadiusEdge, q.meanRadiusEdge,
                q.maxRadiusEdge, q.minVolume, q.maxVolume, q.totalVolume);
  out << line;
  std::snprintf(line, sizeof line,
                "  needles %zu, wedges %zu, caps %zu, slivers %zu  (poor: edge < %.2g × longest, "
                "dihedral < %g° or > %g°)\n",
                q.needles, q.wedges, q.caps, q.slivers, kShortEdgeRatio, kSmallDihedralDeg,
                kLargeDihedralDeg);
  out << line;
  out << "  dihedral angles:";
  for (size_t k = 0; k < q.dihedralHistogram.size(); ++k)
    if (q.dihedralHistogram[k] > 0)
      out << "  " << 10 * k << "–" << 10 * k + 10 << "° " << q.dihedralHistogram[k];
  out << "\n";
  out << "topology\n";
  out << "  duplicate vertices " << r.duplicateVertices.count
      << examples(r.duplicateVertices, "vertices") << ", within " << r.tolerance << ": "
      << r.nearDuplicateVertices.count << examples(r.nearDuplicateVertices, "vertices") << "\n";
  out << "  unused vertices " << r.unusedVertices.count << examples(r.unusedVertices, "vertices")
      << "\n";
  out << "  duplicate tets " << r.duplicateTets.count << examples(r.duplicateTets, "tets") << "\n";
  out << "  faces in more than two tets " << r.nonManifoldFaces.count
      << examples(r.nonManifoldFaces, "tets") << "\n";
  out << "  non-conforming faces " << r.nonConformingFaces.count
      << faceExamples(r.nonConformingFaces) << "\n";
  out << "  faces: " << r.interiorFaces << " interior, " << r.boundaryFaces << " boundary\n";
  out << "  boundary closed " << yesNo(r.boundaryClosed()) << ", 2-manifold "
      << yesNo(r.boundaryManifold()) << " (open edges " << r.openBoundaryEdges
      << ", non-manifold edges " << r.nonManifoldBoundaryEdges << ", pinched vertices "
      << r.nonManifoldBoundaryVertices << ")\n";
  out << "  connected components " << r.components << "\n";
  out << "scalars: non-finite " << r.nonFiniteScalars.count
      << examples(r.nonFiniteScalars, "vertices") << "\n";
  std::snprintf(line, sizeof line, "checked in %.3f s\n", r.seconds);
  out << line;
  if (r.valid())
    out << "VALID\n";
  else
    out << "INVALID: " << r.defectCount() << " defects\n";
}

nlohmann::json meshReportJson(const std::string& label, const MeshReport& r) {
  const QualityStats& q = r.quality;
  return {
      {"mesh", label},
      {"vertices", r.vertexCount},
      {"tets", r.tetCount},
      {"valid", r.valid()},
      {"defects", r.defectCount()},
      {"seconds", r.seconds},
      {"orientation",
       {{"positive", r.positiveTets},
        {"inverted", defectJson(r.invertedTets)},
        {"zero_volume", defectJson(r.zeroVolumeTets)},
        {"coincident", r.coincidentTets},
        {"collinear", r.collinearTets},
        {"coplanar", r.coplanarTets}}},
      {"quality",
       {{"measured", q.measured},
        {"min_dihedral_deg", q.minDihedralDeg},
        {"max_dihedral_deg", q.maxDihedralDeg},
        {"min_radius_edge", q.minRadiusEdge},
        {"mean_radius_edge", q.meanRadiusEdge},
        {"max_radius_edge", q.maxRadiusEdge},
        {"min_volume", q.minVolume},
        {"max_volume", q.maxVolume},
        {"total_volume", q.totalVolume},
        {"needles", q.needles},
        {"wedges", q.wedges},
        {"caps", q.caps},
        {"slivers", q.slivers},
        {"thresholds",
         {{"short_edge_ratio", kShortEdgeRatio},
          {"small_dihedral_deg", kSmallDihedralDeg},
          {"large_dihedral_deg", kLargeDihedralDeg}}},
        {"dihedral_histogram_10deg", q.dihedralHistogram}}},
      {"topology",
       {{"tolerance", r.tolerance},
        {"duplicate_vertices", defectJson(r.duplicateVertices)},
        {"near_duplicate_vertices", defectJson(r.nearDuplicateVertices)},
        {"unused_vertices", defectJson(r.unusedVertices)},
        {"duplicate_tets", defectJson(r.duplicateTets)},
        {"non_manifold_faces", defectJson(r.nonManifoldFaces)},
        {"non_conforming_faces", defectJson(r.nonConformingFaces)},
        {"interior_faces", r.interiorFaces},
        {"boundary_faces", r.boundaryFaces},
        {"boundary_closed", r.boundaryClosed()},
        {"boundary_manifold", r.boundaryManifold()},
        {"open_boundary_edges", r.openBoundaryEdges},
        {"non_manifold_boundary_edges", r.nonManifoldBoundaryEdges},
        {"non_manifold_boundary_vertices", r.nonManifoldBoundaryVertices},
        {"components", r.components}}},
      {"non_finite_scalars", defectJson(r.nonFiniteScalars)},
  };
}

}  // namespace tet
