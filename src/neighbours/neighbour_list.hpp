// Binning of owned + ghost particles into bins aligned with the DMDA's cells (sized by the median
// h; the search of a bin scans, row by row, the runs of bins within reach of its largest h or
// theirs) and the neighbour list of each owned particle (ForEach(i, f) visits them), built once
// per RHS evaluation and shared by the density and force passes. A pair (i, j) is listed when
// r_ij < R (1 + skin) max(h_i, h_j), so the list stays valid for gather (h_i) and scatter (h_j)
// sums while no h grows by more than the skin factor.
//
// The list is packed: each neighbour is stored as its index difference from the one before (the
// first from i), zigzag-folded to an unsigned z (0, -1, 1, -2, ... -> 0, 1, 2, 3, ...) and written
// in 1 to 4 bytes, with 2-bit length codes in separate control bytes (the Stream VByte layout and
// decoding of Lemire, Kurz & Rupp 2018, Inf. Process. Lett. 130, 1). Neighbours lie close in the Z order, so on
// the 3D Orszag-Tang slab most differences take one byte (issue 13 item 4: memory per particle).
#pragma once
#include <petscsys.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>
#if defined(__SSE4_1__)
#include <smmintrin.h>
#elif defined(__SSSE3__)
#include <tmmintrin.h>
#endif

namespace spmhd {

// The packing of one particle's n neighbour indices (see above): first ceil(n/4) control bytes,
// 2 bits per entry giving its length in bytes minus 1 (entry k in bits 2(k mod 4) of byte k/4),
// then the entries, each z in 1 to 4 little-endian bytes. Pack writes ids[0..n), each after the
// one before (the first after prev), at p and returns the end; p needs Bytes(n) of room. Unpack
// calls f(id) for the n entries at p, which needs 16 readable bytes after the last: it decodes 4
// entries at a time (with SSSE3: one byte shuffle from the control byte's table row, the zigzag
// and a prefix sum in a register) into a buffer of 64, then calls f for them.
struct PackedIds {
  static constexpr std::size_t kPad = 16;
  static std::size_t Bytes(PetscInt n) { return (std::size_t)(n + 3) / 4 + 4 * (std::size_t)n + kPad; }
  static unsigned char *Pack(const PetscInt *ids, PetscInt n, PetscInt prev, unsigned char *p) {
    unsigned char *ctrl = p, *d = p + (n + 3) / 4;
    std::memset(ctrl, 0, (n + 3) / 4);
    PetscInt k = 0;
#if defined(__SSE4_1__)
    if constexpr (sizeof(PetscInt) == 4) {
      // 4 entries at a time: differences and zigzag in a register, the lengths from three unsigned
      // compares, the control byte from them, and one byte shuffle (the table's inverse of Unpack's)
      // that packs the used bytes to the front of a 16-byte store (Bytes(n) leaves the room).
      __m128i before = _mm_set1_epi32((std::int32_t)prev);
      const __m128i t1 = _mm_set1_epi32(1 << 8), t2 = _mm_set1_epi32(1 << 16), t3 = _mm_set1_epi32(1 << 24);
      const __m128i lanes = _mm_setr_epi8(0, 4, 8, 12, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
      for (; k + 4 <= n; k += 4) {
        const __m128i cur = _mm_loadu_si128((const __m128i *)(ids + k));
        const __m128i diff = _mm_sub_epi32(cur, _mm_alignr_epi8(cur, before, 12));
        const __m128i z = _mm_xor_si128(_mm_slli_epi32(diff, 1), _mm_srai_epi32(diff, 31));
        __m128i len = _mm_cmpeq_epi32(_mm_min_epu32(z, t1), t1);  // -1 per threshold reached
        len = _mm_add_epi32(len, _mm_cmpeq_epi32(_mm_min_epu32(z, t2), t2));
        len = _mm_add_epi32(len, _mm_cmpeq_epi32(_mm_min_epu32(z, t3), t3));
        const std::uint32_t L = (std::uint32_t)_mm_cvtsi128_si32(_mm_shuffle_epi8(_mm_sub_epi32(_mm_setzero_si128(), len), lanes));
        const unsigned c = (L & 0x3) | ((L >> 6) & 0xC) | ((L >> 12) & 0x30) | ((L >> 18) & 0xC0);
        ctrl[k / 4] = (unsigned char)c;
        _mm_storeu_si128((__m128i *)d, _mm_shuffle_epi8(z, _mm_load_si128((const __m128i *)Tables().pack[c])));
        d += Tables().bytes[c];
        before = cur;
      }
      if (k > 0) prev = ids[k - 1];
    }
#endif
    for (; k < n; ++k) {
      const std::uint32_t diff = (std::uint32_t)ids[k] - (std::uint32_t)prev;
      prev = ids[k];
      const std::uint32_t z = (diff << 1) ^ (0u - (diff >> 31));
      const std::uint32_t len = (z >= (1u << 8)) + (z >= (1u << 16)) + (z >= (1u << 24));  // bytes - 1
      ctrl[k / 4] |= (unsigned char)(len << (2 * (k % 4)));
      std::memcpy(d, &z, 4);
      d += len + 1;
    }
    return d;
  }
  template <class F>
  static void Unpack(const unsigned char *p, PetscInt n, PetscInt prev, F &&f) {
    const unsigned char *ctrl = p, *d = p + (n + 3) / 4;
    alignas(16) std::int32_t buf[64];
#if defined(__SSSE3__)
    __m128i base = _mm_set1_epi32((std::int32_t)prev);
    const __m128i one = _mm_set1_epi32(1), zero = _mm_setzero_si128();
#else
    std::uint32_t id = (std::uint32_t)prev;
#endif
    for (PetscInt k = 0; k < n; k += 64) {
      const PetscInt m = n - k < 64 ? n - k : 64;
      for (PetscInt g = 0; g < m; g += 4) {  // a last group of fewer than 4 decodes junk after them, unvisited
        const unsigned c = *ctrl++;
#if defined(__SSSE3__)
        __m128i v = _mm_shuffle_epi8(_mm_loadu_si128((const __m128i *)d), _mm_load_si128((const __m128i *)Tables().shuffle[c]));
        v = _mm_xor_si128(_mm_srli_epi32(v, 1), _mm_sub_epi32(zero, _mm_and_si128(v, one)));  // z -> difference
        v = _mm_add_epi32(v, _mm_slli_si128(v, 4));
        v = _mm_add_epi32(v, _mm_slli_si128(v, 8));
        v = _mm_add_epi32(v, base);
        _mm_store_si128((__m128i *)(buf + g), v);
        base = _mm_shuffle_epi32(v, 0xFF);
#else
        for (int e = 0, off = 0; e < 4; ++e) {
          const std::uint32_t len = (c >> (2 * e)) & 3;
          std::uint32_t w;
          std::memcpy(&w, d + off, 4);
          const std::uint32_t z = w & (0xFFFFFFFFu >> (24 - 8 * len));
          id += (z >> 1) ^ (0u - (z & 1));
          buf[g + e] = (std::int32_t)id;
          off += (int)len + 1;
        }
#endif
        d += Tables().bytes[c];
      }
      for (PetscInt t = 0; t < m; ++t) f((PetscInt)buf[t]);
    }
  }

 private:
  // Per control byte: the bytes its 4 entries take, the shuffle that spreads them to 4 lanes of 4
  // bytes (0x80: a zero byte), and its inverse that packs 4 lanes into them (Pack).
  struct Table {
    alignas(16) unsigned char shuffle[256][16];
    alignas(16) unsigned char pack[256][16];
    unsigned char bytes[256];
    constexpr Table() : shuffle{}, pack{}, bytes{} {
      for (int c = 0; c < 256; ++c) {
        int off = 0;
        for (int b = 0; b < 16; ++b) pack[c][b] = 0x80;
        for (int e = 0; e < 4; ++e) {
          const int len = ((c >> (2 * e)) & 3) + 1;
          for (int b = 0; b < 4; ++b) shuffle[c][4 * e + b] = b < len ? (unsigned char)(off + b) : 0x80;
          for (int b = 0; b < len; ++b) pack[c][off + b] = (unsigned char)(4 * e + b);
          off += len;
        }
        bytes[c] = (unsigned char)off;
      }
    }
  };
  static const Table &Tables() {
    static constexpr Table t{};
    return t;
  }
};

// The particles that can pair with a marked one: keep[j] != 0 for every j (of nloc) with
// r_ij < radius max(h_i, h_j) for some marked i (marked: nmarked indices, themselves included), and
// some more (h with stride hstride; hall: at least every h). A coarse grid (side radius times the marked particles' mean h) over their
// bounding box grown by the largest reach; a particle is kept when it lies in a cell within a
// marked particle's reach (radius times the largest marked h of that one's cell) or a marked cell
// lies within its own reach; individual time steps search only around the active particles.
class ReachMask {
 public:
  void Mark(int dim, PetscInt nloc, const PetscReal *x, PetscInt stride, const PetscReal *h, PetscInt hstride, const PetscInt *marked,
            PetscInt nmarked, PetscReal hall, PetscReal radius, char *keep);

 private:
  std::vector<PetscInt> sat_;               // prefix sums of the marked cells
  std::vector<PetscReal> hmark_;            // per cell: the largest marked h (-1: none)
  std::vector<char> near_;                  // the cell is kept
};

class NeighbourList {
 public:
  // x: positions of nloc particles with stride `stride`; h: smoothing lengths with stride hstride;
  // radius: kernel support in units of h, times (1 + skin). Lists are built for i < nown.
  // origin, box: corner and edge lengths of the DMDA box, which the bins divide; pairs_hint: the
  // expected pairs per owned particle (sizes the list's memory at the first build).
  PetscErrorCode Build(int dim, PetscInt nown, PetscInt nloc, const PetscReal *x, PetscInt stride, const PetscReal *h,
                       PetscInt hstride, PetscReal radius, const PetscReal origin[3], const PetscReal box[3], PetscReal pairs_hint);
  // f(j) for each neighbour j of owned particle i, in list order.
  template <class F>
  void ForEach(PetscInt i, F &&f) const {
    PackedIds::Unpack(code_.data() + begin_[i], count_[i], i, f);
  }
  PetscInt Count(PetscInt i) const { return count_[i]; }
  PetscInt NumPairs() const { return npairs_; }
  // Bytes the packed list holds (its entries, not its capacity).
  std::size_t PackedBytes() const { return nbytes_; }
  // h values the list was built with (the validity check compares new h against these).
  const std::vector<PetscReal> &BuildH() const { return hbuild_; }
  // Reuse of the list for later RHS evaluations of a step (same particles, moved by at most delta):
  // a pair it lacks had r >= radius max(h_build) then, so it stays out of every kernel support while
  // each h <= (1 + skin) h_build - 2 delta / R (R the kernel radius). Track() measures delta
  // (false if the particle count changed); Reach() is that bound on h_i (h_build (1 + skin) right
  // after a build).
  bool Track(PetscInt nloc, const PetscReal *x, PetscInt stride, PetscReal kernel_radius);
  PetscReal Reach(PetscInt i, PetscReal skin) const { return hbuild_[i] * (1 + skin) - shrink_; }

 private:
  std::vector<std::uint32_t> begin_;  // byte offset of each owned particle's entries in code_
  std::vector<PetscInt> count_;       // and their number
  // The packed list, in memory from malloc: realloc grows and shrinks a block this large by moving
  // its pages (mremap), where a std::vector would hold the old and the new copy together.
  struct ByteBuffer {
    unsigned char *p = nullptr;
    std::size_t n = 0;
    ByteBuffer() = default;
    ByteBuffer(const ByteBuffer &) = delete;
    ByteBuffer &operator=(const ByteBuffer &) = delete;
    ~ByteBuffer() { std::free(p); }
    unsigned char *data() const { return p; }
    std::size_t size() const { return n; }
    PetscErrorCode Resize(std::size_t m);
  } code_;
  std::vector<PetscInt> row_;         // one particle's neighbours before packing
  std::vector<PetscInt> cell_start_, cell_items_;  // reused across builds
  std::vector<PetscReal> hbuild_, cell_hmax_, xbin_;  // xbin_: x, y, z in bin order, one block each
  std::vector<PetscInt> runs_, cand_m_, cand_id_;  // runs_: [q0, q1) pairs of the bins within reach of a bin
  std::vector<PetscReal> row_hmax_;               // the largest h of each row of bins along x
  std::vector<char> cell_owned_;                  // the bin holds an owned particle
  std::vector<PetscReal> cand_x_;                   // a bin's candidates: x, y, z, reach^2, one block each
  int dim_ = 3;
  PetscReal shrink_ = 0;
  PetscInt npairs_ = 0;
  std::size_t nbytes_ = 0;
  PetscInt nown_built_ = 0;  // owned particles of the last build
};

}  // namespace spmhd
