// One buffer per hull construction.
//
// The talk ("Memory Bounds"): the hull of N points has V <= N, E <= 3N-6, F <= 2N-4; pre-allocate
// one buffer for vertices, half-edges and faces, manage it with free lists, and double it for
// temporaries. Arena does the "one buffer" part in two passes over the same carving code: a
// measuring pass sums the bytes, then one allocation, then the real pass hands out aligned slices.
// The memory is not zero-filled: pages the build never touches are never committed by the OS, so
// the worst-case bound costs nothing for inputs whose hull is small.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>

namespace qh {

class Arena {
 public:
  // Measuring mode: take() returns nullptr and only counts bytes.
  void begin_measure() { measuring_ = true; used_ = 0; }
  // Allocates the measured size; false when the system refuses.
  bool allocate() {
    measuring_ = false;
    size_ = used_;
    used_ = 0;
    buf_.reset(new (std::nothrow) unsigned char[size_ + 64]);
    return buf_ != nullptr;
  }
  template <class U>
  U* take(size_t count) {
    size_t at = (used_ + 63) & ~size_t(63);  // cache-line aligned slices
    used_ = at + count * sizeof(U);
    if (measuring_) return nullptr;
    return reinterpret_cast<U*>(buf_.get() + at);
  }
  size_t bytes() const { return size_; }

 private:
  std::unique_ptr<unsigned char[]> buf_;
  size_t size_ = 0, used_ = 0;
  bool measuring_ = true;
};

// Free list over slots [0, cap): a bump pointer for never-used slots plus a stack of freed ones.
// alloc() returns -1 when full (the caller reports "pool exhausted" instead of writing past it).
struct FreeList {
  int32_t* stack = nullptr;
  int32_t cap = 0, bump = 0, top = 0;
  int32_t alloc() {
    if (top > 0) return stack[--top];
    if (bump < cap) return bump++;
    return -1;
  }
  void release(int32_t i) { stack[top++] = i; }
  int32_t live() const { return bump - top; }
};

}  // namespace qh
