// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>
#include <string_view>

#include "render/transfer_function.h"

namespace tet {

/// Parses a ParaView colour-map preset (docs/conventions.md §4): one object or a one-element array
/// with "RGBPoints" [s,r,g,b,...] and optional "Points" [s,a,midpoint,sharpness,...]. Only midpoint
/// 0.5 and sharpness 0 (plain linear) are accepted; any other value is an error. "ColorSpace" other
/// than RGB is accepted and interpolated in RGB. Without "Points" the opacity ramps 0 → 1 over the
/// colour range. Throws std::runtime_error naming `source` and the entry at fault.
TransferFunction parseTransferFunctionJson(std::string_view text, const std::string& source);

/// Reads and parses a preset file.
TransferFunction readTransferFunction(const std::string& path);

/// `tf` as a ParaView preset object ("Name", "ColorSpace": "RGB", "RGBPoints", and "Points"
/// with midpoint 0.5 and sharpness 0), as JSON text that parseTransferFunctionJson() reads
/// back to the same knots, bit for bit.
std::string transferFunctionJson(const TransferFunction& tf, const std::string& name = "tetrender");

}  // namespace tet
