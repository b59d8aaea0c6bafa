// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/prepared_scene.h"

#include <atomic>
#include <chrono>

#include "render/walk_mesh.h"
#include "render/walk_source.h"

namespace tet {
namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::atomic<uint64_t> g_meshes{0}, g_walkMeshes{0}, g_looks{0}, g_views{0};

}  // namespace

PrepareCounts prepareCounts() {
  return {g_meshes.load(), g_walkMeshes.load(), g_looks.load(), g_views.load()};
}

PreparedMesh::PreparedMesh(const TetMesh& mesh, std::string label, SourceOptions options)
    : m_mesh(mesh), m_label(std::move(label)), m_options(std::move(options)) {
  checkMeshMemory(m_mesh, m_label);
  ++g_meshes;
  if (m_options.walkMesh && &m_options.walkMesh->mesh() != &m_mesh) m_options.walkMesh.reset();
}

SourceOptions PreparedMesh::sourceOptions(BackendKind kind) const {
  if (kind != BackendKind::kWalk) return m_options;
  std::call_once(m_walkOnce, [this] {
    try {
      if (m_options.walkMesh) {
        m_walk = m_options.walkMesh;
      } else {
        m_walk = std::make_shared<const WalkMesh>(m_mesh);
        ++g_walkMeshes;
      }
    } catch (const std::invalid_argument& e) {
      m_walkRefused = e.what();
    }
  });
  if (!m_walk) throw std::invalid_argument(m_walkRefused);
  SourceOptions options = m_options;
  options.walkMesh = m_walk;
  return options;
}

PreparedLook::PreparedLook(std::shared_ptr<const PreparedMesh> mesh, BackendKind backend,
                           TransferFunction tf, const IntegratorSettings& integrator)
    : m_mesh(std::move(mesh)),
      m_backend(backend),
      m_tf(std::move(tf)),
      m_settings(integrator),
      m_integrator(makeIntegrator(m_settings, m_tf)) {
  ++g_looks;
}

PreparedLook::~PreparedLook() = default;

std::shared_ptr<const SegmentSource> PreparedLook::source(const Camera& camera) const {
  if (m_backend != BackendKind::kWalk)
    return makeSegmentSource(m_backend, m_mesh->mesh(), camera, m_tf,
                             m_mesh->sourceOptions(m_backend));
  {
    std::lock_guard<std::mutex> lock(m_walkMutex);
    if (m_walkBase) return std::make_shared<const WalkSource>(*m_walkBase, camera);
  }
  const SourceOptions options = m_mesh->sourceOptions(m_backend);
  auto fresh = std::make_shared<const WalkSource>(options.walkMesh, camera, m_tf, options);
  std::lock_guard<std::mutex> lock(m_walkMutex);
  if (!m_walkBase) m_walkBase = fresh;
  return fresh;
}

PreparedScene prepareView(std::shared_ptr<const PreparedLook> look, const CameraSpec& camera) {
  const auto start = std::chrono::steady_clock::now();
  PreparedScene p{std::move(look), Camera(camera), nullptr, 0.0};
  ++g_views;
  // The source refers to the look's transfer function and the mesh part's structures:
  // whoever holds it holds them too.
  struct Held {
    std::shared_ptr<const PreparedLook> look;
    std::shared_ptr<const SegmentSource> source;
  };
  auto held = std::make_shared<const Held>(Held{p.look, p.look->source(p.camera)});
  p.source = std::shared_ptr<const SegmentSource>(held, held->source.get());
  p.prepareSeconds = secondsSince(start);
  return p;
}

PreparedScene prepare(std::shared_ptr<const PreparedMesh> mesh, BackendKind backend,
                      const TransferFunction& tf, const IntegratorSettings& integrator,
                      const CameraSpec& camera) {
  const auto start = std::chrono::steady_clock::now();
  auto look = std::make_shared<const PreparedLook>(std::move(mesh), backend, tf, integrator);
  PreparedScene p = prepareView(std::move(look), camera);
  p.prepareSeconds = secondsSince(start);
  return p;
}

PreparedScene prepare(const Scene& scene, const TetMesh& mesh) {
  const auto start = std::chrono::steady_clock::now();
  auto meshPart = std::make_shared<const PreparedMesh>(mesh, scene.meshLabel, scene.source);
  PreparedScene p = prepare(std::move(meshPart), scene.backend, scene.tf, scene.integrator,
                            scene.camera);
  p.prepareSeconds = secondsSince(start);
  return p;
}

}  // namespace tet
