// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstddef>
#include <type_traits>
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

/// Takes the page faults of [data, data + bytes) on all threads, writing a zero byte into
/// each 4 KiB page (fresh memory reads as zero, so the bytes do not change): the kernel's
/// zeroing of fresh pages, the larger part of filling a new array on a VM, is then shared
/// instead of falling on the one thread that fills it.
void faultInParallel(void* data, size_t bytes);

/// reserveHuge() and resize() for a `count` of zero-initialised elements, the page faults
/// taken on all threads first (faultInParallel()).
template <typename T>
void resizeHuge(std::vector<T>& v, size_t count) {
  static_assert(std::is_trivially_copyable_v<T>, "written as bytes before construction");
  reserveHuge(v, count);
  if (v.empty()) faultInParallel(v.data(), count * sizeof(T));
  v.resize(count);
}

}  // namespace tet
