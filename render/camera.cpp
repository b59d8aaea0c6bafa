// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/camera.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace tet {

Camera::Camera(const CameraSpec& spec) : m_spec(spec) {
  if (spec.width <= 0 || spec.height <= 0 || spec.width > 65536 || spec.height > 65536) {
    std::ostringstream msg;
    msg << "image size " << spec.width << "x" << spec.height << " is out of range (1..65536 each)";
    throw std::invalid_argument(msg.str());
  }
  const glm::dvec3 f = spec.target - spec.eye;
  if (!(glm::length(f) > 0.0) || !std::isfinite(glm::length(f)))
    throw std::invalid_argument("camera eye and target coincide");
  m_forward = glm::normalize(f);
  const glm::dvec3 side = glm::cross(m_forward, spec.up);
  if (!(glm::length(side) > 1e-12 * glm::length(spec.up)))
    throw std::invalid_argument("camera up vector is zero or parallel to the view direction");
  const glm::dvec3 r = glm::normalize(side);
  const glm::dvec3 u = glm::cross(r, m_forward);
  const double aspect = double(spec.width) / double(spec.height);
  double h = 0.0;
  if (spec.orthographic) {
    if (!(spec.heightWorld > 0.0) || !std::isfinite(spec.heightWorld)) {
      std::ostringstream msg;
      msg << "orthographic height " << spec.heightWorld << " must be positive";
      throw std::invalid_argument(msg.str());
    }
    h = 0.5 * spec.heightWorld;
  } else {
    if (!(spec.fovDeg > 0.0 && spec.fovDeg < 180.0)) {
      std::ostringstream msg;
      msg << "field of view " << spec.fovDeg << " degrees is outside (0, 180)";
      throw std::invalid_argument(msg.str());
    }
    h = std::tan(0.5 * spec.fovDeg * M_PI / 180.0);
  }
  m_right = (h * aspect) * r;
  m_up = h * u;
}

Ray Camera::rayThrough(double px, double py) const {
  const double a = 2.0 * px / m_spec.width - 1.0;
  const double b = 1.0 - 2.0 * py / m_spec.height;
  if (m_spec.orthographic) return Ray{m_spec.eye + a * m_right + b * m_up, m_forward};
  return Ray{m_spec.eye, glm::normalize(m_forward + a * m_right + b * m_up)};
}

ScreenPoint Camera::project(const glm::dvec3& p) const {
  // Paper eq. 1–2: P = C + t·(V − C) on the film plane at unit distance along m_Forward;
  // its coordinates along m_Right and m_Up give the pixel position.
  const glm::dvec3 v = p - m_spec.eye;
  const double depth = glm::dot(v, m_forward);
  double a = glm::dot(v, m_right) / glm::dot(m_right, m_right);
  double b = glm::dot(v, m_up) / glm::dot(m_up, m_up);
  if (!m_spec.orthographic) {
    a /= depth;
    b /= depth;
  }
  return ScreenPoint{(a + 1.0) * 0.5 * m_spec.width, (1.0 - b) * 0.5 * m_spec.height, depth};
}

}  // namespace tet
