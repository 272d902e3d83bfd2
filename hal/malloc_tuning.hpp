#pragma once
// Allocator policy for the per-frame buffers (glibc). By default glibc maps every block
// above 128 KiB with mmap and unmaps it on free, and only raises that threshold after a
// large block was freed. A frame's OpenCV work (SIFT's pyramids, ~4 MB per shown
// object; images of 0.1-1 MB) then page-faults its memory in afresh on every frame: the
// object recogniser measured 18-36 ms instead of 13-18 ms (docs/eval/showing.md). The
// daemon (and the benchmarks that stand for it) therefore keep such blocks on the heap
// and let the heap keep some free memory between frames.
#include <malloc.h>

namespace att::hal {

/// Blocks up to 16 MiB come from the heap; a heap keeps up to 32 MiB free at its top.
/// Call once at start-up, before the threads start. Returns false if glibc refused.
inline bool keep_frame_buffers_on_the_heap() {
  const bool mmap_ok = ::mallopt(M_MMAP_THRESHOLD, 16 << 20) == 1;
  const bool trim_ok = ::mallopt(M_TRIM_THRESHOLD, 32 << 20) == 1;
  return mmap_ok && trim_ok;
}

}  // namespace att::hal
