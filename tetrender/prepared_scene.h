// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include "render/camera.h"
#include "render/integrator.h"
#include "render/segment_source.h"
#include "render/transfer_function.h"
#include "tetrender/scene.h"

namespace tet {

class WalkMesh;
class WalkSource;

// A scene made ready to trace, in three parts by how long each lives:
//  - per mesh (PreparedMesh): the mesh, checked to fit in memory with its render
//    structures, and the walk's face pairing, shared by every look and view;
//  - per look (PreparedLook): the backend, the transfer function and the integrator built
//    for it (its tables), and the walk's visibility flags and entry structure;
//  - per view (PreparedScene): the camera and the backend's per-view part (the list
//    backends' footprints or BVH, the walk's eye location).
// Each part holds the longer-lived ones it needs. A new view of the same look builds only
// its per-view part; a new transfer function keeps the per-mesh part.

/// The per-mesh part. `mesh` must outlive it.
class PreparedMesh {
 public:
  /// Refuses (std::runtime_error naming `label`, as checkMeshMemory) a mesh whose render
  /// structures would not fit in the memory available, before any of them is built.
  PreparedMesh(const TetMesh& mesh, std::string label, SourceOptions options = {});

  const TetMesh& mesh() const { return m_mesh; }
  const std::string& label() const { return m_label; }

  /// The options a backend is built with: for the walk, with its per-mesh structure, built
  /// on first use. Throws std::invalid_argument, with the same reason every time, for a
  /// mesh the walk cannot take (overlapping tets).
  SourceOptions sourceOptions(BackendKind kind) const;

 private:
  const TetMesh& m_mesh;
  std::string m_label;
  SourceOptions m_options;
  mutable std::once_flag m_walkOnce;
  mutable std::shared_ptr<const WalkMesh> m_walk;
  mutable std::string m_walkRefused;
};

/// The per-look part: one backend, transfer function and integrator over a prepared mesh.
/// Held by shared_ptr (the integrator refers to its own copy of the transfer function).
class PreparedLook {
 public:
  PreparedLook(std::shared_ptr<const PreparedMesh> mesh, BackendKind backend, TransferFunction tf,
               const IntegratorSettings& integrator);
  PreparedLook(const PreparedLook&) = delete;
  PreparedLook& operator=(const PreparedLook&) = delete;
  ~PreparedLook();

  /// The backend for one view. The walk's per-look part is built with the first view and
  /// kept, so later views build only their per-view part; safe to call from several
  /// threads.
  std::shared_ptr<const SegmentSource> source(const Camera& camera) const;

  const PreparedMesh& mesh() const { return *m_mesh; }
  BackendKind backend() const { return m_backend; }
  const TransferFunction& transferFunction() const { return m_tf; }
  const IntegratorSettings& integratorSettings() const { return m_settings; }
  const Integrator& integrator() const { return m_integrator; }

  /// True when a look of these would be this one.
  bool same(BackendKind backend, const TransferFunction& tf,
            const IntegratorSettings& integrator) const {
    return backend == m_backend && tf == m_tf && integrator == m_settings;
  }

 private:
  std::shared_ptr<const PreparedMesh> m_mesh;
  BackendKind m_backend;
  TransferFunction m_tf;
  IntegratorSettings m_settings;
  Integrator m_integrator;
  mutable std::mutex m_walkMutex;
  mutable std::shared_ptr<const WalkSource> m_walkBase;
};

/// The per-view part, and what a render takes: the camera, its backend and the integrator.
struct PreparedScene {
  std::shared_ptr<const PreparedLook> look;
  Camera camera;
  std::shared_ptr<const SegmentSource> source;  ///< holds the look (and so the mesh part)
  double prepareSeconds = 0.0;  ///< building what this call built (the parts not there yet)

  const Integrator& integrator() const { return look->integrator(); }
};

/// How many of each part this process has built so far (counted when built): what
/// `--stats` reports, so that an animation shows its per-mesh and per-look parts built once.
struct PrepareCounts {
  uint64_t meshes = 0;      ///< PreparedMesh objects
  uint64_t walkMeshes = 0;  ///< the walk's per-mesh structure (face pairing) built
  uint64_t looks = 0;       ///< PreparedLook objects
  uint64_t views = 0;       ///< per-view parts (prepareView())
};
PrepareCounts prepareCounts();

/// Prepares `scene` (resolved for `mesh`, which must outlive the result): all three parts.
PreparedScene prepare(const Scene& scene, const TetMesh& mesh);

/// A look over an existing mesh part, and its first view.
PreparedScene prepare(std::shared_ptr<const PreparedMesh> mesh, BackendKind backend,
                      const TransferFunction& tf, const IntegratorSettings& integrator,
                      const CameraSpec& camera);

/// Another view of an existing look: only the per-view part is built.
PreparedScene prepareView(std::shared_ptr<const PreparedLook> look, const CameraSpec& camera);

}  // namespace tet
