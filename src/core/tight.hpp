// Per-particle work arrays sized to their need: std::vector::resize past the capacity doubles it
// (resize from n to 1.1 n allocates 2 n), which made the local copies and the neighbour list hold up
// to twice their memory. ResizeTight grows to the size asked plus 3%.
#pragma once
#include <cstddef>
#include <vector>

namespace spmhd {

template <class T>
void ResizeTight(std::vector<T> &v, std::size_t n) {
  if (n > v.capacity()) v.reserve(n + n / 32 + 16);
  v.resize(n);
}

// The same for an array that is written whole after it is sized: growth drops the old contents
// first instead of copying them, so that old and new are never held together.
template <class T>
void ResizeDiscard(std::vector<T> &v, std::size_t n) {
  if (n > v.capacity()) {
    std::vector<T>().swap(v);
    v.reserve(n + n / 32 + 16);
  }
  v.resize(n);
}

template <class T>
void AssignTight(std::vector<T> &v, std::size_t n, const T &value) {
  if (n > v.capacity()) v.reserve(n + n / 32 + 16);
  v.assign(n, value);
}

}  // namespace spmhd
