// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace tet {

// Fresh memory: arrays a builder writes whole, whose cost is mostly the kernel's first touch
// of their pages. No transparent huge pages are asked for (madvise): on this project's
// virtual machines a fresh process's huge pages cost 0.3 GB/s to fault in (the host backs
// and the guest initialises them, after free page reporting has handed them back),
// against 1.7–2.2 GB/s for 4 KiB pages, and wave_128's first frame took 2.6–3.5 s with them
// against 2.0–2.3 s without (README, "Huge pages, measured cold"). Only right after a
// process freed them are they faster (18–23 GB/s), which repeated runs of a benchmark see
// and a user's first render does not.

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

/// Takes the page faults of [data, data + bytes) on all threads, writing a zero byte into
/// each 4 KiB page (fresh memory reads as zero, so the bytes do not change): the kernel's
/// zeroing of fresh pages, the larger part of filling a new array on a VM, is then shared
/// instead of falling on the one thread that fills it.
void faultInParallel(void* data, size_t bytes);

/// resize() to `count` zero-initialised elements, the page faults of the part beyond the
/// old size taken on all threads first (faultInParallel()).
template <typename T>
void resizePrefaulted(std::vector<T>& v, size_t count) {
  static_assert(std::is_trivially_copyable_v<T>, "written as bytes before construction");
  const size_t old = v.size();
  if (count > old) {
    v.reserve(count);
    faultInParallel(v.data() + old, (count - old) * sizeof(T));
  }
  v.resize(count);
}

}  // namespace tet
