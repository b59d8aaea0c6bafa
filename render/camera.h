// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <glm/glm.hpp>

#include "render/ray.h"

namespace tet {

/// What a user says about the camera (docs/conventions.md §3).
struct CameraSpec {
  glm::dvec3 eye{0.0, 0.0, 1.0};
  glm::dvec3 target{0.0};
  glm::dvec3 up{0.0, 1.0, 0.0};
  double fovDeg = 30.0;  ///< vertical field of view, perspective only
  bool orthographic = false;
  double heightWorld = 1.0;  ///< orthographic: world height of the image
  int width = 512;
  int height = 512;
};

/// A point in screen space: continuous pixel coordinates (pixel (x,y) has its centre at
/// (x+0.5, y+0.5), y down) and the depth along the forward axis from the eye.
struct ScreenPoint {
  double px = 0.0;
  double py = 0.0;
  double depth = 0.0;
};

/// The pinhole (or orthographic) camera of docs/conventions.md §3, which is the seed paper's
/// m_Forward, m_Right (= w·r) and m_Up (= h·u). Validates its spec in the constructor.
class Camera {
 public:
  explicit Camera(const CameraSpec& spec);

  const CameraSpec& spec() const { return m_spec; }
  int width() const { return m_spec.width; }
  int height() const { return m_spec.height; }
  bool orthographic() const { return m_spec.orthographic; }
  const glm::dvec3& eye() const { return m_spec.eye; }
  const glm::dvec3& forward() const { return m_forward; }
  /// m_Right of the paper: r scaled by w (perspective) or by half the world width (ortho).
  const glm::dvec3& right() const { return m_right; }
  /// m_Up of the paper: u scaled by h (perspective) or by half the world height (ortho).
  const glm::dvec3& up() const { return m_up; }

  /// The ray through the centre of pixel (x, y), docs/conventions.md §3.
  Ray pixelRay(int x, int y) const { return rayThrough(x + 0.5, y + 0.5); }
  /// The ray through continuous pixel coordinates (px, py).
  Ray rayThrough(double px, double py) const;
  /// Screen-space projection of a world point (paper §2.2). For a perspective camera the
  /// pixel coordinates are meaningful only where depth > 0.
  ScreenPoint project(const glm::dvec3& p) const;

 private:
  CameraSpec m_spec;
  glm::dvec3 m_forward{0.0};
  glm::dvec3 m_right{0.0};
  glm::dvec3 m_up{0.0};
};

}  // namespace tet
