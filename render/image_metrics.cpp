// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/image_metrics.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace tet {

ImageError imageError(const Image& image, const Image& reference, const glm::dvec3& background) {
  if (image.width != reference.width || image.height != reference.height) {
    throw std::invalid_argument(
        "image is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
        ", reference " + std::to_string(reference.width) + "x" + std::to_string(reference.height));
  }
  const std::vector<float> a = image.composited(background), b = reference.composited(background);
  ImageError e;
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double d = double(a[i]) - double(b[i]);
    sum += d * d;
    e.maxAbs = std::max(e.maxAbs, std::abs(d));
  }
  e.rmse = a.empty() ? 0.0 : std::sqrt(sum / double(a.size()));
  return e;
}

}  // namespace tet
