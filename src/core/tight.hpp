// Per-particle work arrays sized to their need: std::vector::resize past the capacity doubles it
// (resize from n to 1.1 n allocates 2 n), which made the local copies and the neighbour list hold up
// to twice their memory. ResizeTight grows to the size asked plus 3%.
// Blocks of 32 MiB and more (those the driver's glibc maps on their own, -malloc_mmap_threshold) are marked for
// transparent huge pages before their first touch: on this VM a fresh 4 KiB page's fault costs about
// 9 us (0.57 s to touch 256 MiB), with 2 MiB pages 0.06 s (the 2-step run at 1e6, bench/memory.sh:
// 16.0 s before, 14.6 s with the advice).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace spmhd {

inline void AdviseHugePages(const void *p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (bytes < (std::size_t(32) << 20)) return;
  const std::uintptr_t page = 4096, a = ((std::uintptr_t)p + page - 1) & ~(page - 1), e = ((std::uintptr_t)p + bytes) & ~(page - 1);
  if (e > a) (void)madvise((void *)a, e - a, MADV_HUGEPAGE);  // advice only: nothing to do where it is refused
#else
  (void)p, (void)bytes;
#endif
}

// Capacity for n elements plus 3%, with the huge-page advice for a large block.
template <class T>
void ReserveTight(std::vector<T> &v, std::size_t n) {
  v.reserve(n + n / 32 + 16);
  AdviseHugePages(v.data(), v.capacity() * sizeof(T));
}

template <class T>
void ResizeTight(std::vector<T> &v, std::size_t n) {
  if (n > v.capacity()) ReserveTight(v, n);
  v.resize(n);
}

// The same for an array that is written whole after it is sized: growth drops the old contents
// first instead of copying them, so that old and new are never held together.
template <class T>
void ResizeDiscard(std::vector<T> &v, std::size_t n) {
  if (n > v.capacity()) {
    std::vector<T>().swap(v);
    ReserveTight(v, n);
  }
  v.resize(n);
}

// A fresh work array of n value-initialised elements (the huge-page advice for a large block).
template <class T>
std::vector<T> TightArray(std::size_t n) {
  std::vector<T> v;
  ReserveTight(v, n);
  v.resize(n);
  return v;
}

template <class T>
void AssignTight(std::vector<T> &v, std::size_t n, const T &value) {
  if (n > v.capacity()) ReserveTight(v, n);
  v.assign(n, value);
}

}  // namespace spmhd
