// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace mbfuse {

/// The Markdown table of results.md: one row per report.json object of `reports` (a JSON list).
std::string ResultsTable(const nlohmann::json& reports);

}  // namespace mbfuse
