// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

namespace mbfuse {

/// Writes `content` to `path` whole or not at all: into a temporary file beside it, then renamed
/// over it (a rename within a folder is atomic), so that a process killed meanwhile leaves the
/// earlier file or none, never a half-written one.
/// @throws std::runtime_error naming the path if it cannot be written.
void WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace mbfuse
