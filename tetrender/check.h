// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

// The check report's writers, printMeshReport() and meshReportJson(), are declared with
// every other report in tetrender/reports.h; this header stays for the programs that
// include it.
#include "tetrender/reports.h"
