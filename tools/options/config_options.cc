// SPDX-License-Identifier: BSD-3-Clause
#include "config_options.h"

#include <cstdio>

#include "mbfuse/runner/config.h"
#include "mbfuse/runner/option_table.h"

namespace mbfuse {

void AddConfigOptions(CLI::App* app, ConfigCommandLine* c, bool with_mode) {
  if (with_mode) {
    app->add_option("--mode",
                    c->mode,
                    FusionModeNames() +
                        " (model: the tracker alone; reset: the paper, ungated; reset_gated: "
                        "behind the chi-squared gate)")
        ->check(CLI::IsMember(FindOption("mode")->choices));
  }
  app->add_option("--init",
                  c->init,
                  "points (<model>.init + <model>.2d.txt, or door.init + door.2d.txt, as clicked), "
                  "pose (<model>.0.pos, ViSP's), groundtruth, or auto (found from the frames; "
                  "relocalises after a loss)")
      ->check(CLI::IsMember(FindOption("init")->choices));
  app->add_option("--tracker-every", c->tracker_every, "Model tracker on every n-th frame")
      ->check(CLI::PositiveNumber);
  app->add_option("--window-size", c->window_size, "Smoother window, states")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--config",
                  c->config,
                  "Pipeline config (YAML; config/pipeline.yaml shows the common keys, "
                  "--list-options every one), over the sequence's own sensor.yaml");
  app->add_option("--set",
                  c->settings,
                  "KEY=VALUE: any option of --list-options, over the config file (repeatable)");
  app->add_flag("--print-config",
                c->print_config,
                "Print the effective configuration as a config file, and stop");
  app->add_flag("--list-options",
                c->list_options,
                "List every option (key, default, unit, range, what it is), and stop");
}

void ApplyCommandLine(const CLI::App& app, const ConfigCommandLine& c, RunOptions* options) {
  std::vector<std::string> settings;
  const CLI::Option* mode = app.get_option_no_throw("--mode");  // mbfuse_bench has --modes.
  if (mode && mode->count() > 0)
    settings.push_back("mode=" + c.mode);
  if (app.count("--init"))
    settings.push_back("init=" + c.init);
  if (app.count("--tracker-every"))
    settings.push_back("tracker_every_n_frames=" + std::to_string(c.tracker_every));
  if (app.count("--window-size"))
    settings.push_back("smoother.window_size=" + std::to_string(c.window_size));
  settings.insert(settings.end(), c.settings.begin(), c.settings.end());
  ApplyConfig(c.config, settings, options);
}

bool PrintIfAsked(const ConfigCommandLine& c, const RunOptions& options) {
  if (c.list_options)
    std::printf("%s", OptionReferenceMarkdown().c_str());
  else if (c.print_config)
    std::printf("%s", ConfigAsYaml(options).c_str());
  return c.list_options || c.print_config;
}

}  // namespace mbfuse
