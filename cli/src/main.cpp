// fruitcover: one headless program for simulated fruit-coverage viewpoint planning.
// Exit status: 0 success, 2 bad input (file, option, config value), 1 internal error,
// 3 the motion planner found no motion (plan).
// Streams: data (tables, JSON, YAML) go to stdout; every log line, warning and error to stderr.

#include "common.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/version.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <map>

int main(int argc, char** argv) {
  using namespace fruitcover;
  CLI::App app{"fruitcover: plan where a robot arm's cameras look so that every fruit gets seen.\n"
               "Loads Gazebo worlds or generates plants, simulates the RGB-D camera and the camera array."};
  app.set_version_flag("--version", std::string("fruitcover ") + version() + " (" + gitCommit() + ")");
  app.require_subcommand(1);
  // -q and -v are accepted after the subcommand too: subcommands pass what they do not know on.
  app.fallthrough();
  bool verbose = false;
  bool quiet = false;
  CLI::Option* verbose_flag = app.add_flag("-v,--verbose", verbose, "log debug messages");
  app.add_flag("-q,--quiet", quiet, "log errors only")->excludes(verbose_flag);
  spdlog::set_default_logger(spdlog::stderr_color_mt("fruitcover"));
  spdlog::set_pattern("[%l] %v");

  std::map<const CLI::App*, cli::CommandRunner> runners;
  const auto add = [&](cli::CommandRunner (*adder)(CLI::App&)) {
    const std::size_t before = app.get_subcommands({}).size();
    cli::CommandRunner runner = adder(app);
    runners[app.get_subcommands({}).at(before)] = std::move(runner);
  };
  add(cli::addSceneInfoCommand);
  add(cli::addRenderCommand);
  add(cli::addExportSceneCommand);
  add(cli::addGeneratePlantCommand);
  add(cli::addMapCommand);
  add(cli::addPlanCommand);
  add(cli::addRunCommand);
  add(cli::addExperimentCommand);
  add(cli::addReportCommand);
  add(cli::addViewCommand);
  add(cli::addConfigCommand);

  // An unknown command is named as such (CLI11 would say "A subcommand is required").
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.empty() || arg[0] == '-') continue;
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known = known || sub->get_name() == arg;
    }
    if (!known) {
      std::fprintf(stderr, "[error] unknown command '%s' (expected one of: %s; see fruitcover --help)\n", arg.c_str(),
                   names.c_str());
      return 2;
    }
    break;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  spdlog::set_level(verbose ? spdlog::level::debug : quiet ? spdlog::level::err : spdlog::level::info);
  try {
    for (const CLI::App* sub : app.get_subcommands()) {
      return runners.at(sub)();
    }
  } catch (const InputError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return 1;
  }
  return 1;
}
