// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

namespace mbfuse {

/// ViSP 3.5's loadVRMLModel uses what Coin's SoDB::readAll returns without checking it: a .wrl
/// that Coin cannot parse crashed the process (found by the fuzz harness visp_model). This reads
/// the file the same way first and throws std::runtime_error naming it, with Coin's reason.
void CheckVrmlReadable(const std::string& path);

}  // namespace mbfuse
