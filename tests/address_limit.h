// SPDX-License-Identifier: AGPL-3.0-or-later
// What the tests that run under an address-space limit (ulimit -v, prlimit --as) share.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <string>

/// Skips the test in the sanitizer build, saying why; to be used first in its body.
#if defined(TET_ASAN)
#define TET_SKIP_UNDER_ASAN_ADDRESS_LIMIT()                                              \
  GTEST_SKIP() << "ASan maps terabytes of shadow memory: no address-space limit can be " \
                  "set under it (the release build runs this test)"
#else
#define TET_SKIP_UNDER_ASAN_ADDRESS_LIMIT() static_cast<void>(0)
#endif

namespace tet::testing {

/// A side³ uint8 .raw volume of varied values: large meshes for the memory checks.
inline std::string rawVolume(size_t side) {
  std::string volume(side * side * side, '\0');
  for (size_t i = 0; i < volume.size(); ++i) volume[i] = char(i * 7 % 251);
  return volume;
}

}  // namespace tet::testing
