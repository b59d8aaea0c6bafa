// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstddef>

#include "render/image.h"

namespace tet {

/// Porter & Duff "over" of premultiplied RGBA pixels, `count` pixels of 4 floats:
/// back ← front over back, i.e. C = C_f + (1 − A_f)·C_b and A = A_f + (1 − A_f)·A_b.
/// Associative (not commutative), so partial images of regions sorted front to back can be
/// combined in any grouping (sort-last compositing, docs/conventions.md §5: with
/// T = 1 − A this is the ray's own C += T·c, T *= T_seg across region boundaries).
void compositeOverPixels(const float* front, float* back, size_t count);

/// `back` ← `front` over `back`. Throws std::invalid_argument when the sizes differ.
void compositeOver(const Image& front, Image& back);

}  // namespace tet
