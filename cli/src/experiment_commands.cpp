#include "common.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/experiment/report.hpp"
#include "fruitcover/experiment/runner.hpp"
#include "fruitcover/experiment/slurm.hpp"
#include "fruitcover/planning/planner_registry.hpp"
#include "fruitcover/sim/config_aliases.hpp"
#include "fruitcover/sim/trial.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <yaml-cpp/yaml.h>

#include <map>
#include <sstream>

namespace fruitcover::cli {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ',')) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

std::string duration(double seconds) {
  if (seconds < 0) return "?";
  const auto s = static_cast<long long>(seconds + 0.5);
  return s >= 3600 ? fmt::format("{}h{:02d}m", s / 3600, (s % 3600) / 60) : fmt::format("{}m{:02d}s", s / 60, s % 60);
}


// Sets the experiment fields given as flags over those of the file: a budget flag replaces the
// file's budget of the other kind (per trial, per metre).
void applyDeclaredFlags(const std::map<std::string, std::string>& declared, experiment::ExperimentSpec& spec) {
  if (declared.empty()) return;
  YAML::Node values(YAML::NodeType::Map);
  for (const auto& [key, value] : declared) values[key] = value;
  if (declared.contains("budget")) spec.budget_per_metre.reset();
  if (declared.contains("budget_per_metre")) spec.budget.reset();
  ConfigReader::read(YamlField(values, "the command line", ""), spec);
}

// The program running now: every trial runs it again as `fruitcover run`.
fs::path selfExecutable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this program's path (/proc/self/exe): " + ec.message());
  return self;
}

// What `experiment --slurm` was asked for.
struct SlurmRequest {
  int tasks = 0;  ///< 0: one per trial, at most 1000
  int jobs_per_task = 1;
  std::vector<std::string> sbatch_args;
  bool wait = false;
  bool print_script = false;
};

std::string taskTable(const std::vector<experiment::ArrayTaskState>& tasks, int count) {
  std::string table = "task\tshard\tstate\texit_code\tsignal\n";
  for (const experiment::ArrayTaskState& t : tasks) {
    table += fmt::format("{}\t{}/{}\t{}\t{}\t{}\n", t.task, t.task + 1, count, t.state, t.exit_code, t.signal);
  }
  return table;
}

// Writes DIR/experiment.yaml and the job-array script for the shards with work left, then prints
// the script or submits it (and, with `wait`, follows it to the end).
int submitToSlurm(const experiment::ExperimentSpec& spec, const std::string& out, const SlurmRequest& request) {
  const std::size_t trials = experiment::trialList(spec).size();
  experiment::SlurmArray array;
  array.executable = selfExecutable();
  array.out_dir = fs::absolute(out).lexically_normal();
  array.tasks = request.tasks > 0 ? request.tasks : static_cast<int>(std::min<std::size_t>(trials, 1000));
  array.jobs_per_task = request.jobs_per_task;
  array.sbatch_args = request.sbatch_args;
  array.job_name = "fruitcover-" + array.out_dir.filename().string();
  const bool fresh = experiment::prepareExperimentFolder(spec, array.out_dir);
  const std::vector<int> pending = experiment::incompleteTasks(spec, array.out_dir, array.tasks);
  if (pending.empty()) {
    fmt::print("{}: all {} trials are complete; nothing to submit (fruitcover report {})\n", out, trials, out);
    return 0;
  }
  const std::string script = experiment::arrayScript(array, pending);
  const fs::path script_file = experiment::slurmFolder(array.out_dir) / "array.sbatch";
  // Slurm fails a task whose log file cannot be opened: the folder must exist before any submission.
  std::error_code ec;
  fs::create_directories(experiment::slurmFolder(array.out_dir) / "logs", ec);
  if (ec) throw InputError(fmt::format("{}: cannot create the Slurm log folder: {}", out, ec.message()));
  if (request.print_script) {
    fmt::print("{}", script);
    return 0;
  }
  // Once here, not in every task after it waited in the queue: a bad scene or option is one error now.
  try {
    experiment::checkExperiment(spec, array.out_dir, array.executable);
  } catch (const InputError&) {
    if (fresh) experiment::forgetRefusedExperiment(array.out_dir);  // nothing was submitted
    throw;
  }
  writeFileAtomic(script_file, script);
  const std::string job = experiment::submitArray(script_file);
  spdlog::info("submitted job {}: array tasks {} of {} ({} trials), script {}, logs {}/logs", job,
               experiment::arrayRange(pending), array.tasks, trials, script_file.string(),
               experiment::slurmFolder(array.out_dir).string());
  if (!request.wait) {
    fmt::print("{}\n", job);
    return 0;
  }
  ProgressDisplay display;
  const std::vector<experiment::ArrayTaskState> final = experiment::waitForArray(
      job, std::chrono::milliseconds(1000), [&](const std::vector<experiment::ArrayTaskState>& tasks) {
        const auto finished = std::count_if(tasks.begin(), tasks.end(), [](const auto& t) { return t.finished(); });
        const auto running = std::count_if(tasks.begin(), tasks.end(), [](const auto& t) { return t.state == "RUNNING"; });
        display.update(tasks.empty() ? 1.0 : static_cast<double>(finished) / static_cast<double>(tasks.size()),
                       fmt::format("job {}: {}/{} tasks finished, {} running", job, finished, tasks.size(), running), true);
      });
  display.finish();
  fmt::print("job {}\n{}", job, taskTable(final, array.tasks));
  const bool all_ok = !final.empty() && std::all_of(final.begin(), final.end(), [](const auto& t) { return t.succeeded(); });
  if (!all_ok) {
    spdlog::error("job {}: not every task completed (logs in {}/logs); rerun the same command to resubmit the "
                  "shards with trials left", job, experiment::slurmFolder(array.out_dir).string());
  }
  return all_ok ? 0 : 1;
}

}  // namespace

CommandRunner addExperimentCommand(CLI::App& app) {
  CLI::App* command = app.add_subcommand(
      "experiment",
      "Run every (scenario, planner, seed) trial as its own `fruitcover run` process into DIR/trials/...; a rerun "
      "skips complete trials and redoes broken ones (see docs/experiments.md)");
  struct Options {
    std::string file;
    std::string scenarios;
    std::string planners;
    std::map<std::string, std::string> declared;  ///< experiment fields given as flags, by key
    std::vector<std::string> model_paths;
    std::vector<std::string> world_dirs;
    int jobs = 0;
    std::string shard = "1/1";
    std::string out;
    bool slurm = false;
    int tasks = 0;
    std::vector<std::string> sbatch_args;
    bool wait = false;
    bool print_script = false;
  };
  auto o = std::make_shared<Options>();
  command->add_option("config", o->file, "YAML file with the same fields (command-line options override it)");
  command->add_option("--scenarios", o->scenarios,
                      "comma-separated: paper-1..3, NAME (NAME.world in a --world-dir), PATH.world or NAME=PATH, each "
                      "optionally with :static, :gantry or :rail");
  command->add_option("--planners", o->planners,
                      fmt::format("comma-separated: {}", fmt::join(planning::plannerNames(), ", ")));
  // The experiment's own fields as flags (--trials, --seed, --budget, --budget-per-metre, --arm):
  // help, default, range and choices from the declaration.
  const ConfigNode declaration = ConfigWriter::tree(experiment::ExperimentSpec(experimentKnownNames()));
  for (const char* key : {"trials", "seed", "budget", "budget_per_metre", "arm"}) {
    const ConfigNode& node = *declaration.find(key);
    std::string flag = key;
    std::replace(flag.begin(), flag.end(), '_', '-');
    command->add_option_function<std::string>("--" + flag, [o, key = std::string(key)](const std::string& value) {
      o->declared[key] = value;
    }, declarationHelp(node))->check(declaredValues(node));
  }
  command->add_option("--model-path", o->model_paths, "folder of Gazebo models (repeatable)");
  command->add_option("--world-dir", o->world_dirs, "folder where scenario NAME is looked up as NAME.world (repeatable)");
  command->add_option("--jobs", o->jobs, "trials running at once (default: the YAML's, else 1)")->check(CLI::Range(1, 1024));
  auto* shard = command->add_option("--shard", o->shard, "run only slice K of N of the trial list (K/N, for job arrays)")->capture_default_str();
  command->add_option("--out", o->out, "experiment folder (default: the YAML's out)");
  auto* slurm = command->add_flag("--slurm", o->slurm,
                                  "submit the experiment to Slurm as a job array (one shard per array task, into --out) "
                                  "instead of running it here; see docs/cluster.md");
  slurm->excludes(shard);
  command->add_option("--tasks", o->tasks, "--slurm: array tasks N (default: one per trial, at most 1000)")
      ->check(CLI::Range(1, 100000))->needs(slurm);
  command->add_option("--sbatch-arg", o->sbatch_args,
                      "--slurm: an sbatch option for the script, e.g. --sbatch-arg=--time=01:00:00 (repeatable)")
      ->needs(slurm)
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            // A newline (or any control character) would end the #SBATCH line and start a shell line.
            const bool control = std::any_of(text.begin(), text.end(),
                                             [](char c) { return static_cast<unsigned char>(c) < 0x20U || c == '\x7f'; });
            return control ? "control characters (a newline, a tab, ...) are not allowed" : std::string();
          },
          "TEXT"));
  command->add_flag("--wait", o->wait, "--slurm: follow the array until it ends; report each task's state and exit code")
      ->needs(slurm);
  command->add_flag("--print-script", o->print_script,
                    "--slurm: print the job-array script instead of submitting it (DIR/experiment.yaml is written)")
      ->needs(slurm);
  return [=]() {
    experiment::ExperimentFile file(experimentKnownNames());
    if (!o->file.empty()) {
      file = experiment::loadExperimentFile(o->file, experimentKnownNames());
    }
    experiment::ExperimentSpec& spec = file.spec;
    experiment::ScenarioLookup lookup;
    lookup.built_in = experimentKnownNames().scenarios;
    for (const std::string& dir : o->world_dirs) {
      std::error_code ec;
      if (!fs::is_directory(dir, ec)) throw InputError(fmt::format("--world-dir {}: not a folder", dir));
      lookup.world_dirs.push_back(fs::absolute(dir).lexically_normal());
    }
    if (!o->model_paths.empty()) {
      spec.model_paths.clear();
      for (const std::string& dir : o->model_paths) {
        std::error_code ec;
        if (!fs::is_directory(dir, ec)) throw InputError(fmt::format("--model-path {}: not a folder", dir));
        spec.model_paths.push_back(fs::absolute(dir).lexically_normal());
      }
    }
    if (!o->scenarios.empty()) {
      spec.scenarios.clear();
      for (const std::string& entry : splitList(o->scenarios)) {
        spec.scenarios.push_back(experiment::parseScenarioEntry(entry, lookup, "--scenarios"));
      }
    }
    if (!o->planners.empty()) {
      spec.planners.clear();
      for (const std::string& entry : splitList(o->planners)) {
        spec.planners.push_back(experiment::parsePlannerEntry(entry, experimentKnownNames().planners, "--planners"));
      }
    }
    applyDeclaredFlags(o->declared, spec);
    experiment::validate(spec, o->file.empty() ? "the command line" : o->file);
    const std::string out = !o->out.empty() ? o->out : file.out.string();
    if (out.empty()) throw InputError("--out: the experiment folder is required (or 'out' in the YAML file)");
    if (o->slurm) return submitToSlurm(spec, out, SlurmRequest{o->tasks, o->jobs > 0 ? o->jobs : file.jobs.value_or(1),
                                                                 o->sbatch_args, o->wait, o->print_script});
    experiment::RunOptions run;
    run.executable = selfExecutable();
    run.jobs = o->jobs > 0 ? o->jobs : file.jobs.value_or(1);
    run.shard = experiment::Shard::parse(o->shard, "--shard");
    spdlog::info("experiment: {} scenarios × {} planners × {} trials, {} each, shard {}/{}, {} jobs, into {}",
                 spec.scenarios.size(), spec.planners.size(), spec.trials, spec.budgetText(), run.shard.index, run.shard.count,
                 run.jobs, out);
    ProgressDisplay display;
    std::size_t last_finished = 0;
    const experiment::RunReport report = experiment::runExperiment(spec, out, run, [&](const experiment::RunProgress& p) {
      const std::size_t finished = p.skipped + p.done + p.failed;
      const double fraction = p.total == 0 ? 1.0 : static_cast<double>(finished) / static_cast<double>(p.total);
      display.update(fraction,
                     fmt::format("{}/{} trials done ({} already), {} running, {} failed, {} elapsed, ETA {}", finished,
                                 p.total, p.skipped, p.running, p.failed, duration(p.elapsed_s), duration(p.eta_s)),
                     finished != last_finished);
      last_finished = finished;
    });
    display.finish();
    const experiment::RunProgress& p = report.final;
    fmt::print("{} trials in {}: {} complete before, {} run now, {} failed ({})\n", p.total, out, p.skipped, p.done, p.failed,
               duration(p.elapsed_s));
    for (const std::string& failure : report.failures) {
      spdlog::error("trial failed: {}", failure);
    }
    return report.failures.empty() ? 0 : 1;
  };
}

CommandRunner addReportCommand(CLI::App& app) {
  CLI::App* command = app.add_subcommand(
      "report", "Merge the trials under one or more experiment (or shard) folders into curves, Table I with one-sided "
                "Mann–Whitney U tests, report.md, report.html and results.json");
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto grid = std::make_shared<double>(1.0);
  auto alpha = std::make_shared<double>(0.05);
  auto notes = std::make_shared<std::string>();
  command->add_option("dirs", *dirs, "experiment folders (several: shards of one study)")->required();
  command->add_option("--out", *out, "report folder (default: DIR/report of the first folder)");
  command->add_option("--grid", *grid, "plan-duration grid step of the curves (s)")->capture_default_str()->check(finiteRange(0.01, 1e4));
  command->add_option("--alpha", *alpha, "significance level (bold cells)")->capture_default_str()->check(finiteRange(1e-9, 0.5));
  command->add_option("--notes", *notes, "Markdown file whose text the report shows as its Notes section")
      ->check(CLI::ExistingFile);
  return [=]() {
    std::vector<fs::path> roots(dirs->begin(), dirs->end());
    requireWritableFile((out->empty() ? roots.front() / "report" : fs::path(*out)) / "report.md");
    std::vector<std::string> warnings;
    const std::vector<experiment::TrialRecord> trials = experiment::loadTrials(roots, warnings);
    for (const std::string& w : warnings) spdlog::warn("{}", w);
    const fs::path out_dir = out->empty() ? roots.front() / "report" : fs::path(*out);
    experiment::ReportOptions options;
    options.grid_step_s = *grid;
    options.alpha = *alpha;
    if (!notes->empty()) options.notes = readFile(*notes);
    options.planner_order = experimentKnownNames().planners;
    options.command = "fruitcover report";
    for (const std::string& d : *dirs) options.command += " " + d;
    if (!out->empty()) options.command += " --out " + *out;
    if (!notes->empty()) options.command += " --notes " + *notes;
    const experiment::ReportSummary summary = experiment::writeReport(trials, out_dir, options);
    fmt::print("{} trials, {} scenarios, {} planners: {}/report.md, report.html, results.json, figures/\n", summary.trials,
               summary.scenarios.size(), summary.planners.size(), out_dir.string());
    return 0;
  };
}

}  // namespace fruitcover::cli
