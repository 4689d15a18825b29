#include "fruitcover/experiment/runner.hpp"

#include "fruitcover/outputs/metrics_table.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <deque>
#include <fstream>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <sstream>

namespace fruitcover::experiment {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

fs::path withSuffix(const fs::path& dir, const char* suffix) { return fs::path(dir.string() + suffix); }

// An exclusive advisory lock on a file, held for the lock's lifetime. `wait`: block until it is
// free (short critical sections); else fail at once when another process holds it.
class FileLock {
 public:
  FileLock(const fs::path& path, bool wait) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      throw InputError(fmt::format("{}: cannot open the lock file: {}", path.string(), std::strerror(errno)));
    }
    int result = 0;
    do {
      result = ::flock(fd_, wait ? LOCK_EX : LOCK_EX | LOCK_NB);
    } while (result != 0 && errno == EINTR);
    held_ = result == 0;
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  ~FileLock() { ::close(fd_); }
  bool held() const { return held_; }

 private:
  int fd_ = -1;
  bool held_ = false;
};

// Takes the lock of this run's shard. Under the folder's own lock, so that two runs cannot both
// pass the checks: the folder must describe this experiment (or nothing yet), and no run with
// another shard count may be running (shards of different counts overlap; of the same count,
// e.g. the tasks of one job array, they are disjoint and may run together).
// Under the folder's lock: experiment.yaml written, or checked to describe `spec`.
// True when it wrote the file now (the folder described no experiment before).
bool writeOrCheckSpec(const ExperimentSpec& spec, const fs::path& out_dir) {
  const fs::path spec_file = out_dir / "experiment.yaml";
  const std::string spec_text = spec.toYaml();
  std::error_code ec;
  if (!fs::exists(spec_file, ec)) {
    writeFileAtomic(spec_file, spec_text);
    return true;
  }
  // Compared by value, not as text: comments, quoting and key order of an earlier version's
  // writer do not make another experiment.
  ExperimentSpec written(spec.known);
  try {
    ConfigReader::read(YamlField::loadFile(spec_file), written);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: cannot be read as an experiment ({}); give another --out", spec_file.string(), e.what()));
  }
  if (written.toYaml() != spec_text) {
    throw InputError(fmt::format("{}: describes a different experiment than this command's; rerun with the same "
                                 "settings to resume it, or give another --out",
                                 spec_file.string()));
  }
  return false;
}

std::unique_ptr<FileLock> claimShard(const ExperimentSpec& spec, const fs::path& out_dir, const Shard& shard) {
  const FileLock folder(out_dir / ".lock", true);
  writeOrCheckSpec(spec, out_dir);
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(out_dir, ec)) {
    const std::string name = entry.path().filename().string();
    int k = 0;
    int n = 0;
    if (std::sscanf(name.c_str(), ".lock-shard-%d-of-%d", &k, &n) != 2 || n == shard.count) continue;
    if (!FileLock(entry.path(), false).held()) {
      throw InputError(fmt::format("{}: shard {}/{} of this experiment is running; a run with {} shards would overlap it "
                                   "(use the same shard count, or wait for it)",
                                   out_dir.string(), k, n, shard.count));
    }
  }
  auto lock = std::make_unique<FileLock>(out_dir / fmt::format(".lock-shard-{}-of-{}", shard.index, shard.count), false);
  if (!lock->held()) {
    throw InputError(fmt::format("{}: another `fruitcover experiment` is running shard {}/{} in this folder",
                                 out_dir.string(), shard.index, shard.count));
  }
  return lock;
}

// The reason a trial process gave: its last error line (CLI11 follows one with "Run with --help").
std::string errorLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  std::string last;
  std::string last_error;
  while (std::getline(in, line)) {
    if (line.empty() || line.rfind("progress:", 0) == 0 || line.rfind("Run with --help", 0) == 0) continue;
    last = line;
    if (line.rfind("[error]", 0) == 0 || line.rfind("--", 0) == 0) last_error = line;
  }
  return last_error.empty() ? last : last_error;
}

// A trial process being run.
struct Running {
  std::size_t trial = 0;
  fs::path partial;
  fs::path final;
  Clock::time_point started;
};

// Starts `executable args...` with stdout and stderr in `log`. The child asks the kernel to kill it
// when this process dies, so an experiment killed by any signal leaves no trial running.
pid_t spawn(const fs::path& executable, const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv_text{executable.string()};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  {
    std::string command;
    for (const std::string& a : argv_text) command += (command.empty() ? "" : " ") + a;
    writeFileAtomic(log, "command: " + command + "\n");
  }
  const int log_fd = ::open(log.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (log_fd < 0) {
    throw InputError(fmt::format("{}: cannot open the trial log: {}", log.string(), std::strerror(errno)));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log_fd);
    throw std::runtime_error(fmt::format("fork failed: {}", std::strerror(errno)));
  }
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(125);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    static const char message[] = "exec of the fruitcover program failed\n";
    [[maybe_unused]] const auto written = ::write(STDERR_FILENO, message, sizeof(message) - 1);
    ::_exit(127);
  }
  ::close(log_fd);
  return pid;
}

std::string describeStatus(int status) {
  if (WIFEXITED(status)) return fmt::format("exit status {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
  return "ended abnormally";
}

void removeAll(const fs::path& dir) {
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot remove: {}", dir.string(), ec.message()));
}

}  // namespace

std::string trialIncompleteReason(const fs::path& dir) {
  std::error_code ec;
  for (const char* file : {"summary.json", "metrics.csv", "config.yaml", "map.ot", "trajectory.csv"}) {
    if (!fs::is_regular_file(dir / file, ec) || fs::file_size(dir / file, ec) == 0) return fmt::format("no {}", file);
  }
  try {
    const nlohmann::json summary = nlohmann::json::parse(readFile(dir / "summary.json"));
    for (const char* key : {"detected_rois", "gt_fruits", "covered_roi_volume", "plan_duration_s", "wall_time_s", "scene",
                            "planner", "seed", "motions"}) {
      if (!summary.contains(key)) return fmt::format("summary.json has no '{}'", key);
    }
    // metrics.csv must be the one this summary ends: one row per motion and the start, the last
    // row's detections and plan duration those of the summary.
    const CsvTable csv = outputs::readMetricsCsv(dir / "metrics.csv");
    if (csv.rowCount() != static_cast<std::size_t>(summary.at("motions").get<int>() + 1)) {
      return fmt::format("metrics.csv has {} rows for the summary's {} motions", csv.rowCount(), summary.at("motions").get<int>());
    }
    const std::size_t last = csv.rowCount() - 1;
    const bool same = csv.number(last, csv.requireColumn("detected_rois")) == summary.at("detected_rois").get<double>() &&
                      std::abs(csv.number(last, csv.requireColumn("plan_duration_s")) -
                               summary.at("plan_duration_s").get<double>()) < 1e-5;
    if (!same) return "metrics.csv does not end where summary.json does";
    // Every output the trial wrote, of the size it had (trials of earlier versions list none).
    if (const auto files = summary.find("files"); files != summary.end() && files->is_object()) {
      for (const auto& [name, bytes] : files->items()) {
        const fs::path file = dir / name;
        if (!fs::is_regular_file(file, ec)) return fmt::format("no {} (summary.json lists it)", name);
        const std::uintmax_t size = fs::file_size(file, ec);
        if (!bytes.is_number_unsigned() || size != bytes.get<std::uintmax_t>()) {
          return fmt::format("{} has {} bytes, summary.json says {} (a cut or changed file)", name, size, bytes.dump());
        }
      }
    }
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

bool trialComplete(const fs::path& dir) { return trialIncompleteReason(dir).empty(); }

std::vector<std::string> preflightFailures(const ExperimentSpec& spec, const std::vector<TrialSpec>& trials,
                                           const fs::path& executable, const fs::path& scratch) {
  std::vector<std::string> failures;
  std::set<std::pair<std::size_t, std::size_t>> checked;
  std::error_code ec;
  fs::create_directories(scratch, ec);
  for (const TrialSpec& trial : trials) {
    if (!checked.insert({trial.scenario, trial.planner}).second) continue;
    std::vector<std::string> args = runArguments(spec, trial, scratch / "unused");
    args.push_back("--check");
    const fs::path log = scratch / "check.log";
    const pid_t pid = spawn(executable, args, log);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      failures.push_back(fmt::format("{} / {}: {}", spec.scenarios[trial.scenario].name, spec.planners[trial.planner].name,
                                     errorLine(log)));
    }
  }
  fs::remove_all(scratch, ec);
  return failures;
}

bool prepareExperimentFolder(const ExperimentSpec& given, const fs::path& out_dir) {
  ExperimentSpec spec = given;
  validate(spec, out_dir.string());
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create the experiment folder: {}", out_dir.string(), ec.message()));
  const FileLock folder(out_dir / ".lock", true);
  return writeOrCheckSpec(spec, out_dir);
}

void forgetRefusedExperiment(const fs::path& out_dir) {
  std::error_code ec;
  fs::remove(out_dir / "experiment.yaml", ec);
}

void checkExperiment(const ExperimentSpec& spec, const fs::path& out_dir, const fs::path& executable) {
  const std::vector<std::string> failures = preflightFailures(spec, trialList(spec), executable, out_dir / ".check-submission");
  if (!failures.empty()) {
    throw InputError(fmt::format("{}: the experiment cannot run:\n  {}", out_dir.string(), fmt::join(failures, "\n  ")));
  }
}

RunReport runExperiment(const ExperimentSpec& spec, const fs::path& out_dir, const RunOptions& options,
                        const std::function<void(const RunProgress&)>& progress) {
  if (options.jobs < 1) {
    throw InputError(fmt::format("--jobs: expected at least 1, got {}", options.jobs));
  }
  const bool fresh = prepareExperimentFolder(spec, out_dir);
  std::error_code ec;
  const std::unique_ptr<FileLock> lock = claimShard(spec, out_dir, options.shard);

  const std::vector<TrialSpec> all = trialList(spec);
  std::deque<std::size_t> queue;
  RunReport report;
  RunProgress& state = report.final;
  for (const TrialSpec& trial : all) {
    if (!options.shard.contains(trial)) continue;
    ++state.total;
    const fs::path dir = out_dir / trialFolder(spec, trial);
    removeAll(withSuffix(dir, ".partial"));
    if (trialComplete(dir)) {
      ++state.skipped;
      continue;
    }
    removeAll(dir);
    removeAll(withSuffix(dir, ".failed"));
    queue.push_back(trial.index);
  }
  // Every scene and planner variant this run needs is checked before the first trial, so a bad
  // one is one clear error, not every trial of it failing one by one.
  if (options.preflight && !queue.empty()) {
    std::vector<TrialSpec> pending;
    for (const std::size_t index : queue) pending.push_back(all[index]);
    const std::vector<std::string> failures = preflightFailures(
        spec, pending, options.executable, out_dir / fmt::format(".check-shard-{}-of-{}", options.shard.index, options.shard.count));
    if (!failures.empty()) {
      // Nothing ran: a folder this run started describes no experiment, so the corrected
      // command may start there.
      if (fresh) forgetRefusedExperiment(out_dir);
      throw InputError(fmt::format("{}: the experiment cannot run:\n  {}", out_dir.string(), fmt::join(failures, "\n  ")));
    }
  }

  const auto start = Clock::now();
  double finished_seconds = 0.0;
  const auto notify = [&] {
    state.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
    const std::size_t finished = state.done + state.failed;
    if (finished > 0) {
      const double per_trial = finished_seconds / static_cast<double>(finished);
      const double remaining = static_cast<double>(queue.size() + state.running);
      state.eta_s = per_trial * remaining / static_cast<double>(std::min<std::size_t>(options.jobs, std::max<std::size_t>(1, queue.size() + state.running)));
    }
    if (progress) progress(state);
  };
  notify();
  std::map<pid_t, Running> running;
  while (!queue.empty() || !running.empty()) {
    while (!queue.empty() && running.size() < static_cast<std::size_t>(options.jobs)) {
      const TrialSpec& trial = all[queue.front()];
      queue.pop_front();
      Running r{trial.index, {}, out_dir / trialFolder(spec, trial), Clock::now()};
      r.partial = withSuffix(r.final, ".partial");
      fs::create_directories(r.partial, ec);
      if (ec) throw InputError(fmt::format("{}: cannot create: {}", r.partial.string(), ec.message()));
      const pid_t pid = spawn(options.executable, runArguments(spec, trial, r.partial), r.partial / "run.log");
      running.emplace(pid, std::move(r));
      state.running = running.size();
      notify();
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(fmt::format("waitpid failed: {}", std::strerror(errno)));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;  // not one of ours
    const Running r = it->second;
    running.erase(it);
    finished_seconds += std::chrono::duration<double>(Clock::now() - r.started).count();
    const bool exited_ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (exited_ok && trialComplete(r.partial)) {
      fs::rename(r.partial, r.final, ec);  // atomic: the folder appears complete or not at all
      if (ec) throw InputError(fmt::format("{}: cannot rename to {}: {}", r.partial.string(), r.final.string(), ec.message()));
      ++state.done;
    } else {
      const fs::path failed = withSuffix(r.final, ".failed");
      fs::rename(r.partial, failed, ec);
      const std::string reason = exited_ok ? "exit status 0 but incomplete results" : describeStatus(status);
      report.failures.push_back(fmt::format("{}: {}: {}", failed.string(), reason, errorLine(failed / "run.log")));
      ++state.failed;
    }
    state.running = running.size();
    notify();
  }
  return report;
}

}  // namespace fruitcover::experiment
