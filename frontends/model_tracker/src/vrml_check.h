// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <mutex>
#include <string>

namespace mbfuse {

/// ViSP 3.5's loadVRMLModel uses what Coin's SoDB::readAll returns without checking it: a .wrl
/// that Coin cannot parse crashed the process (found by the fuzz harness visp_model). This reads
/// the file the same way first and throws std::runtime_error naming it, with Coin's reason.
/// Holds LockCoin() while it reads.
void CheckVrmlReadable(const std::string& path);

/// Coin, which ViSP reads .wrl files with, keeps one scene database per process and is not
/// thread-safe, and ViSP's tracker calls SoDB::finish() when it is destroyed once it read a
/// .wrl: trackers made and destroyed on several threads crashed the process (5 runs of 5). Every
/// use of Coin holds this lock: the check above, ViSP reading a .wrl, and a tracker's destruction.
std::unique_lock<std::mutex> LockCoin();

}  // namespace mbfuse
