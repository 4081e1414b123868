// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <visp3/core/vpHomogeneousMatrix.h>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// Our Pose3 as ViSP's 4x4 homogeneous matrix and back (the same transform: ViSP's cMo is our
/// T_C_M, docs/model_tracker.md). Private to the tracker and its tests: no ViSP type is public.
vpHomogeneousMatrix ToVisp(const Pose3& T);
Pose3 FromVisp(const vpHomogeneousMatrix& M);
/// Whether all 16 entries are finite (ViSP can return NaN poses after a failed optimisation).
bool IsFinite(const vpHomogeneousMatrix& M);

}  // namespace mbfuse
