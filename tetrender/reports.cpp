// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/reports.h"

#include <cstdio>
#include <sstream>

namespace tet {

namespace {

/// Issue 21 named the ray's piece through one tetrahedron a *segment* everywhere; the keys
/// that said "crossing" are written under their new name and, for one release, under the
/// old one too with the same value (docs/conventions.md §8 lists them).
void putRenamed(nlohmann::json& j, const char* key, const char* oldKey, nlohmann::json value) {
  j[oldKey] = value;
  j[key] = std::move(value);
}

}  // namespace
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

nlohmann::json meshSummaryJson(const MeshReport& r) {
  return {{"valid", r.valid()},
          {"defects", r.defectCount()},
          {"vertices", r.vertexCount},
          {"tets", r.tetCount},
          {"inverted", r.invertedTets.count},
          {"zero_volume", r.zeroVolumeTets.count},
          {"min_dihedral_deg", r.quality.minDihedralDeg},
          {"max_dihedral_deg", r.quality.maxDihedralDeg},
          {"slivers", r.quality.slivers},
          {"duplicate_vertices", r.duplicateVertices.count},
          {"non_manifold_faces", r.nonManifoldFaces.count},
          {"non_conforming_faces", r.nonConformingFaces.count},
          {"boundary_closed", r.boundaryClosed()},
          {"boundary_manifold", r.boundaryManifold()},
          {"components", r.components},
          {"seconds", r.seconds}};
}

nlohmann::json disagreementJson(const SegmentDisagreement& d,
                                const std::vector<std::string>& backends) {
  nlohmann::json found = nlohmann::json::array(), lengths = nlohmann::json::object();
  for (size_t b = 0; b < backends.size(); ++b) {
    if (d.foundBy & (1u << b)) found.push_back(backends[b]);
    lengths[backends[b]] = d.lengths[b];
  }
  return {{"tet", d.tet},
          {"found_by", found},
          {"lengths", lengths},
          {"exact", exactContactName(d.exact.contact)},
          {"exact_t_enter", d.exact.tEnter},
          {"exact_t_exit", d.exact.tExit},
          {"exact_length", d.exactLength()},
          {"class", d.rounding ? "rounding" : "real"}};
}

nlohmann::json comparisonJson(const SegmentComparison& c) {
  nlohmann::json missed = nlohmann::json::object(), spurious = nlohmann::json::object();
  for (size_t b = 0; b < c.backends.size(); ++b) {
    missed[c.backends[b]] = {{"count", c.missedCount[b]},
                             {"length", c.missedLength[b]},
                             {"max_length", c.missedMaxLength[b]}};
    spurious[c.backends[b]] = {{"count", c.spuriousCount[b]}, {"length", c.spuriousLength[b]}};
  }
  nlohmann::json listed = nlohmann::json::array();
  for (const auto& d : c.listed) {
    nlohmann::json entry = disagreementJson(d, c.backends);
    entry["x"] = d.x;
    entry["y"] = d.y;
    listed.push_back(std::move(entry));
  }
  nlohmann::json out = {{"pixels", c.pixels},
                        {"pixels_with_disagreement", c.pixelsWithDisagreement},
                        {"max_common_length_difference", c.maxCommonLengthDifference},
                        {"disagreements", c.disagreements},
                        {"zero_length_touches", c.zeroLengthTouches},
                        {"rounding", c.roundingDisagreements},
                        {"real", c.realDisagreements},
                        {"missed", missed},
                        {"spurious", spurious},
                        {"agree", c.agrees()},
                        {"summary", c.summary()},
                        {"listed", listed}};
  putRenamed(out, "common_segments", "common_crossings", c.commonSegments);
  return out;
}

nlohmann::json referenceCheckJson(const ReferenceCheck& r,
                                  const std::vector<std::string>& backends) {
  nlohmann::json per = nlohmann::json::object();
  for (size_t b = 0; b < backends.size(); ++b)
    per[backends[b]] = {{"missed", r.missedCount[b]},
                        {"missed_length", r.missedLength[b]},
                        {"missed_rounding", r.missedRounding[b]},
                        {"extra", r.extraCount[b]},
                        {"extra_touches", r.extraTouches[b]},
                        {"extra_rounding", r.extraRounding[b]}};
  nlohmann::json out = {{"stride", r.stride},
                        {"pixels", r.pixels},
                        {"contributing_tets", r.contributingTets},
                        {"exact_length", r.exactLength},
                        {"backends", per},
                        {"agree", r.agrees()},
                        {"seconds", r.seconds}};
  putRenamed(out, "exact_segments", "exact_crossings", r.exactSegments);
  return out;
}

nlohmann::json compareReportJson(const Scene& scene, const TetMesh& mesh,
                                 const CompareResult& result) {
  std::vector<std::string> names;
  for (const BackendRun& r : result.runs) names.push_back(r.source->name());
  const bool onePixel = result.pixel.has_value();
  nlohmann::json report = {{"mesh", scene.meshLabel},
                           {"vertices", mesh.vertexCount()},
                           {"tets", mesh.tetCount()},
                           {"width", scene.camera.width},
                           {"height", scene.camera.height},
                           {"integrator", integratorName(scene.integrator.kind)},
                           {"samples", scene.integrator.samples},
                           {"threads", result.threads},
                           {"load_s", scene.loadSeconds},
                           {"compare_s", result.compareSeconds},
                           {"unavailable", result.unavailable}};
  nlohmann::json backends = nlohmann::json::array();
  for (const BackendRun& r : result.runs) {
    nlohmann::json b = sourceStatsJson(r.source->stats());
    b["backend"] = r.source->name();
    b["prepare_s"] = r.prepareSeconds;
    if (!onePixel) {
      b["trace_s"] = r.trace.traceSeconds;
      b["rays"] = r.trace.rays;
      b["segments"] = r.trace.segments;
      putRenamed(b, "segments_per_ray", "crossings_per_ray",
                 r.trace.rays ? double(r.trace.segments) / r.trace.rays : 0.0);
    }
    backends.push_back(b);
  }
  report["backends"] = backends;
  if (!onePixel && !result.runs.empty()) {
    nlohmann::json diffs = nlohmann::json::array();
    for (size_t b = 0; b < result.imageDifference.size(); ++b) {
      const ImageError& d = result.imageDifference[b];
      diffs.push_back({{"backend", names[b + 1]},
                       {"against", names[0]},
                       {"rmse_8bit", d.rmseLevels()},
                       {"max_abs", d.maxAbs}});
    }
    report["image_difference"] = diffs;
  }
  if (onePixel) {
    const PixelComparison& p = *result.pixel;
    nlohmann::json perBackend = nlohmann::json::object();
    for (size_t b = 0; b < names.size(); ++b) {
      perBackend[names[b]] = {{"length", p.length[b]}};
      putRenamed(perBackend[names[b]], "segments", "crossings", p.segments[b]);
    }
    report["pixel"] = {{"x", p.x},
                       {"y", p.y},
                       {"ray_origin", {p.ray.origin.x, p.ray.origin.y, p.ray.origin.z}},
                       {"ray_dir", {p.ray.dir.x, p.ray.dir.y, p.ray.dir.z}},
                       {"backends", perBackend},
                       {"exact_length", p.exactLength}};
    putRenamed(report["pixel"], "exact_segments", "exact_crossings", p.exactSegments);
  }
  if (result.reference) report["exact_reference"] = referenceCheckJson(*result.reference, names);
  putRenamed(report, "segment_sets", "crossing_sets", comparisonJson(result.segments));
  report["agree"] = result.agrees();
  return report;
}

nlohmann::json sourceStatsJson(const SourceStats& s) {
  return {{"build_s", s.buildSeconds},
          {"tets_kept", s.tetsKept},
          {"tets_culled_opacity", s.tetsCulledOpacity},
          {"tets_culled_degenerate", s.tetsCulledDegenerate},
          {"tets_culled_view", s.tetsCulledView},
          {"structure_mb", double(s.memoryBytes()) / (1024.0 * 1024.0)}};
}

nlohmann::json renderStatsJson(const Scene& scene, const RenderResult& r,
                               const ProcessMemory& process) {
  const SourceStats& s = r.source;
  const TraceStats& t = r.trace;
  nlohmann::json memory = nlohmann::json::object();
  uint64_t total = 0;
  const auto count = [&](const std::string& name, uint64_t bytes) {
    memory[name] = bytes;
    total += bytes;
  };
  if (process.atStart > 0) count("process_at_start", process.atStart);
  if (process.codeAndLibraries > 0) count("code_and_libraries", process.codeAndLibraries);
  for (const auto& [name, bytes] : scene.mesh.memory()) count(name, bytes);
  for (const auto& [name, bytes] : s.memory) count(name, bytes);
  count("image", r.image.rgba.capacity() * sizeof(float));
  nlohmann::json j = {
      {"memory", memory},
      {"memory_mb", double(total) / (1024.0 * 1024.0)},
      {"mesh", scene.meshLabel},
      {"vertices", scene.mesh.vertexCount()},
      {"tets", scene.mesh.tetCount()},
      {"width", r.image.width},
      {"height", r.image.height},
      {"backend", r.backend},
      {"integrator", integratorName(scene.integrator.kind)},
      {"samples", scene.integrator.samples},
      {"threads", r.threads},
      {"load_s", scene.loadSeconds},
      {"prepare_s", r.prepareSeconds},
      {"trace_s", t.traceSeconds},
      {"rays", t.rays},
      {"segments", t.segments},
      {"segments_integrated", t.integrated},
      {"walk_steps", t.steps},
      {"walk_entries", t.entries},
      {"walk_face_entries", t.faceEntries},
      {"walk_fallbacks", t.fallbacks},
      {"walk_abandoned", t.abandoned},
      // The walk's kernel: AVX-512 packets, else AVX2 packets, where the CPU has them and
      // --simd lets it (point data), else (and for every other backend) scalar double code
      // built for the baseline x86-64 target (SSE2).
      {"simd", s.simd},
      {"rays_per_s", t.traceSeconds > 0 ? t.rays / t.traceSeconds : 0.0},
      {"segments_per_s", t.traceSeconds > 0 ? t.segments / t.traceSeconds : 0.0},
      {"unit_distance", scene.integrator.unitDistance},
  };
  j.update(sourceStatsJson(s));
  return j;
}

nlohmann::json pixelTraceJson(const PixelTrace& trace, const glm::dvec3& background) {
  nlohmann::json segments = nlohmann::json::array();
  for (size_t i = 0; i < trace.segments.size(); ++i) {
    const Segment& seg = trace.segments[i];
    const SegmentRadiance& rad = trace.radiance[i];
    const bool composited = i < trace.composited;
    const double before = trace.transmittanceBefore[i];
    const glm::dvec3 added = composited ? before * rad.color : glm::dvec3(0.0);
    segments.push_back({{"tet", seg.tet},
                        {"t_enter", seg.tEnter},
                        {"t_exit", seg.tExit},
                        {"s_enter", seg.sEnter},
                        {"s_exit", seg.sExit},
                        {"opacity", 1.0 - rad.transmittance},
                        {"color", {rad.color.r, rad.color.g, rad.color.b}},
                        {"transmittance_before", before},
                        {"contributed", {added.r, added.g, added.b}},
                        {"composited", composited}});
  }
  const glm::dvec3 value = trace.color + trace.transmittance * background;
  nlohmann::json out = {{"color", {value.r, value.g, value.b}},
                        {"alpha", 1.0 - trace.transmittance}};
  putRenamed(out, "segments", "crossings", std::move(segments));
  return out;
}

}  // namespace tet
