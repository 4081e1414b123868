// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/types.h"

namespace mbfuse {

const char* ToString(Verdict verdict) {
  switch (verdict) {
    case Verdict::kInitialized:
      return "initialized";
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kGated:
      return "gated";
    case Verdict::kTooOld:
      return "too_old";
    case Verdict::kDeferred:
      return "deferred";
    case Verdict::kIgnored:
      return "ignored";
    case Verdict::kSolveFailed:
      return "solve_failed";
  }
  return "unknown";
}

}  // namespace mbfuse
