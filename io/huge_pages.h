// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

// The readers' huge-page hint lives with the meshes, which the walk's structures use too.
#include "mesh/huge_pages.h"
