// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/runner/option_table.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "mbfuse/runner/config.h"
#include "testing/option_values.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

TEST(OptionTableTest, EveryOptionIsDeclaredOnceWithItsDefaultInRange) {
  const std::vector<OptionDeclaration>& table = OptionTable();
  EXPECT_GE(table.size(), 160u);  // Every option of every component (docs/executables.md).
  std::set<std::string> keys;
  const RunOptions defaults;
  for (const OptionDeclaration& d : table) {
    EXPECT_TRUE(keys.insert(d.key).second) << d.key << " is declared twice";
    EXPECT_FALSE(d.doc.empty()) << d.key;
    RunOptions copy = defaults;
    EXPECT_NO_THROW(d.set(d.get(defaults), &copy)) << d.key << " = " << d.get(defaults);
  }
  std::string why;
  EXPECT_TRUE(OptionsInRange(defaults, &why)) << why;
}

// Each key changes its own field and no other: a declaration that pointed at another option's
// field, or two keys for one field, would show here.
TEST(OptionTableTest, EachKeySetsItsOwnFieldAndNothingElse) {
  const RunOptions defaults;
  for (const OptionDeclaration& d : OptionTable()) {
    RunOptions options = defaults;
    const std::string value = testing::NonDefaultValue(d, defaults);
    SetOption(d.key, value, &options);
    EXPECT_EQ(d.get(options), value) << d.key;
    for (const OptionDeclaration& other : OptionTable()) {
      if (other.key != d.key) {
        EXPECT_EQ(other.get(options), other.get(defaults)) << d.key << " also set " << other.key;
      }
    }
  }
}

// Every key through a config file: all changed at once, written as --print-config writes them,
// read back by the reader the runs use.
TEST(OptionTableTest, EveryOptionArrivesFromTheConfigFile) {
  const RunOptions defaults;
  RunOptions changed = defaults;
  for (const OptionDeclaration& d : OptionTable())
    SetOption(d.key, testing::NonDefaultValue(d, defaults), &changed);
  testing::TempDir dir;
  testing::WriteText(dir / "all.yaml", ConfigAsYaml(changed));
  RunOptions read;
  ReadPipelineConfig(dir / "all.yaml", &read);
  for (const OptionDeclaration& d : OptionTable()) {
    EXPECT_EQ(d.get(read), d.get(changed)) << d.key;
    EXPECT_NE(d.get(read), d.get(defaults)) << d.key;
  }
  // And the JSON of report.json holds the same values.
  const nlohmann::json json = ConfigAsJson(changed);
  EXPECT_EQ(json["tracker"]["depth_check"]["min_agreement"].get<double>(),
            changed.pipeline.tracker.depth_check.min_agreement);
  EXPECT_EQ(json["mode"].get<std::string>(), ToString(changed.pipeline.mode));
}

TEST(OptionTableTest, OutOfRangeAndWrongTypesAreRefusedNamingTheKey) {
  RunOptions options;
  MBFUSE_EXPECT_THROW_WITH(SetOption("odometry.ratio", "1.5", &options),
                           std::invalid_argument,
                           "odometry.ratio",
                           "[0, 1]");
  MBFUSE_EXPECT_THROW_WITH(
      SetOption("smoother.window_size", "9.5", &options), std::invalid_argument, "integer");
  MBFUSE_EXPECT_THROW_WITH(
      SetOption("tracker.use_depth", "yes", &options), std::invalid_argument, "0 or 1");
  MBFUSE_EXPECT_THROW_WITH(
      SetOption("odometry.features", "surf", &options), std::invalid_argument, "orb | sift");
  MBFUSE_EXPECT_THROW_WITH(
      SetOption("tracker.me_range", "8", &options), std::invalid_argument, "unknown option");
  MBFUSE_EXPECT_THROW_WITH(
      SetOption("fuser.history_s", "nan", &options), std::invalid_argument, "finite");
  EXPECT_EQ(options.pipeline.odometry.ratio, RunOptions().pipeline.odometry.ratio);
  options.pipeline.fuser.gate_quantile = 2.0;  // Set in code, past the table.
  std::string why;
  EXPECT_FALSE(OptionsInRange(options, &why));
  EXPECT_NE(why.find("fuser.gate_quantile"), std::string::npos) << why;
}

// docs/executables.md holds the table mbfuse_run --list-options prints, generated from the
// declarations: a new or changed option without the docs fails here.
TEST(OptionTableTest, TheDocsListEveryOptionAsDeclared) {
  std::ifstream file(MBFUSE_SOURCE_DIR "/docs/executables.md");
  std::stringstream docs;
  docs << file.rdbuf();
  EXPECT_NE(docs.str().find(OptionReferenceMarkdown()), std::string::npos)
      << "docs/executables.md's \"Every option\" table is not mbfuse_run --list-options' output; "
         "paste it in again";
}

}  // namespace
}  // namespace mbfuse
