// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace tet {

/// Asks the kernel to back the whole 2 MiB pages inside [data, data + bytes) with
/// transparent huge pages (Debian's default THP mode is `madvise`, which needs this): a
/// builder writing a large array it has just reserved then takes one page fault per 2 MiB
/// instead of one per 4 KiB, which on a virtual machine is most of the cost of filling it.
/// Small ranges and failures are ignored: it is a hint.
void adviseHugePages(const void* data, size_t bytes);

/// std::allocator, except that a value-less construction (`resize(n)`, `vector(n)`) leaves
/// the elements uninitialised (default-initialised) instead of zeroing them: for a large
/// array that a parallel pass writes whole, so that its pages are first touched by that
/// pass's threads and not by one thread's memset before it (on this VM the page faults of
/// fresh memory cost as much as the pass itself). Only for trivial element types.
template <typename T>
struct UninitAllocator : std::allocator<T> {
  static_assert(std::is_trivially_default_constructible_v<T>);
  using value_type = T;
  UninitAllocator() noexcept = default;
  template <typename U>
  UninitAllocator(const UninitAllocator<U>&) noexcept {}
  template <typename U>
  struct rebind {
    using other = UninitAllocator<U>;
  };
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
/// Every UninitAllocator is interchangeable (stateless, as std::allocator).
template <typename T, typename U>
bool operator==(const UninitAllocator<T>&, const UninitAllocator<U>&) noexcept {
  return true;
}
/// See operator==.
template <typename T, typename U>
bool operator!=(const UninitAllocator<T>&, const UninitAllocator<U>&) noexcept {
  return false;
}

/// A vector whose resize() does not initialise its elements (see UninitAllocator).
template <typename T>
using UninitVector = std::vector<T, UninitAllocator<T>>;

/// Reserves room for `count` elements of `v` and advises huge pages for it.
template <typename T, typename Allocator>
void reserveHuge(std::vector<T, Allocator>& v, size_t count) {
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
