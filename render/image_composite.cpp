// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/image_composite.h"

#include <stdexcept>
#include <string>

namespace tet {

void compositeOverPixels(const float* front, float* back, size_t count) {
  for (size_t i = 0; i < count; ++i) {
    const float* f = front + 4 * i;
    float* b = back + 4 * i;
    const float t = 1.0f - f[3];
    for (int c = 0; c < 4; ++c) b[c] = f[c] + t * b[c];
  }
}

void compositeOver(const Image& front, Image& back) {
  if (front.width != back.width || front.height != back.height)
    throw std::invalid_argument(
        "compositeOver: a " + std::to_string(front.width) + "x" + std::to_string(front.height) +
        " image over a " + std::to_string(back.width) + "x" + std::to_string(back.height) + " one");
  compositeOverPixels(front.rgba.data(), back.rgba.data(), size_t(front.width) * front.height);
}

}  // namespace tet
