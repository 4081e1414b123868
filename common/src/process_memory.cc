// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/common/process_memory.h"

#include <cstdlib>  // Defines __GLIBC__ where the C library is glibc.

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace mbfuse {

bool KeepFreedImageMemory() {
#if defined(__GLIBC__)
  constexpr int kMmapThreshold = 32 << 20;   // Larger than any frame buffer.
  constexpr int kTrimThreshold = 128 << 20;  // A few dozen frames' worth.
  return mallopt(M_MMAP_THRESHOLD, kMmapThreshold) == 1 &&
         mallopt(M_TRIM_THRESHOLD, kTrimThreshold) == 1;
#else
  return false;
#endif
}

}  // namespace mbfuse
