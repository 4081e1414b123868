// SPDX-License-Identifier: BSD-3-Clause
#pragma once

namespace mbfuse {

/// CDF of the chi-squared distribution with `dof` degrees of freedom at x >= 0.
double ChiSquaredCdf(int dof, double x);
/// Quantile (inverse CDF) for p in (0, 1): the x with ChiSquaredCdf(dof, x) = p, to 1e-12.
/// @throws std::invalid_argument for dof < 1 or p outside (0, 1).
double ChiSquaredQuantile(int dof, double p);

}  // namespace mbfuse
