// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/view_cull.h"

#include <cmath>

namespace tet {

bool tetOutsideView(const Camera& camera, const std::array<glm::dvec3, 4>& p) {
  // Camera coordinates: a = along m_Right, b = along m_Up (scaled so the image spans
  // [−1, 1] at unit depth, or always for orthographic), d = depth along forward.
  const glm::dvec3 right = camera.right() / glm::dot(camera.right(), camera.right());
  const glm::dvec3 up = camera.up() / glm::dot(camera.up(), camera.up());
  bool allBehind = true;
  bool out[4] = {true, true, true, true};  // a > d, a < −d, b > d, b < −d
  for (const glm::dvec3& x : p) {
    const glm::dvec3 v = x - camera.eye();
    const double d = glm::dot(v, camera.forward());
    const double a = glm::dot(v, right), b = glm::dot(v, up);
    const double s = camera.orthographic() ? 1.0 : d;
    const double margin = 1e-9 * (std::abs(a) + std::abs(b) + std::abs(s));
    allBehind = allBehind && d <= 0.0;
    out[0] = out[0] && a - s > margin;
    out[1] = out[1] && a + s < -margin;
    out[2] = out[2] && b - s > margin;
    out[3] = out[3] && b + s < -margin;
  }
  return allBehind || out[0] || out[1] || out[2] || out[3];
}

}  // namespace tet
