// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstddef>
#include <vector>

namespace tet {

/// Asks the kernel to back the whole 2 MiB pages inside [data, data + bytes) with
/// transparent huge pages (Debian's default THP mode is `madvise`, which needs this): a
/// builder writing a large array it has just reserved then takes one page fault per 2 MiB
/// instead of one per 4 KiB, which on a virtual machine is most of the cost of filling it.
/// Small ranges and failures are ignored: it is a hint.
void adviseHugePages(const void* data, size_t bytes);

/// Reserves room for `count` elements of `v` and advises huge pages for it.
template <typename T>
void reserveHuge(std::vector<T>& v, size_t count) {
  v.reserve(count);
  adviseHugePages(v.data(), v.capacity() * sizeof(T));
}

}  // namespace tet
