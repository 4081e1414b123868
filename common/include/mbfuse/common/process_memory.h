// SPDX-License-Identifier: BSD-3-Clause
#pragma once

namespace mbfuse {

/// For an executable's main(), never called by the libraries: lets the C library keep the memory
/// of freed images for the next ones. By default glibc maps each large block (an image) afresh
/// and gives it back when freed, so every new image pays a page fault per 4 KiB page when first
/// written. On this project's machine that was 3.6 ms of a 0.1 ms depth conversion, and half of
/// the time spent decoding a recorded frame (benchmarks/README.md, "Speed"). This sets glibc's
/// mmap threshold to 32 MiB and its trim threshold to 128 MiB (mallopt), which changes no result,
/// only where the memory comes from. A program that embeds the pipeline can do the same, or set
/// GLIBC_TUNABLES=glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=134217728.
/// Returns false where malloc is not glibc's (another C library, or AddressSanitizer's allocator,
/// which ignores mallopt): nothing is changed then.
bool KeepFreedImageMemory();

}  // namespace mbfuse
