#include "fruitcover/experiment/runner.hpp"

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
#include <map>

namespace fruitcover::experiment {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

fs::path withSuffix(const fs::path& dir, const char* suffix) { return fs::path(dir.string() + suffix); }

// Holds an exclusive advisory lock on a file for the lifetime of the run: two runs of the same
// shard into one folder would redo each other's trials.
class FolderLock {
 public:
  FolderLock(const fs::path& path, const std::string& what) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      throw InputError(fmt::format("{}: cannot open the lock file: {}", path.string(), std::strerror(errno)));
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw InputError(fmt::format("{}: another `fruitcover experiment` is running {} in this folder", path.parent_path().string(), what));
    }
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock() { ::close(fd_); }

 private:
  int fd_ = -1;
};

std::string lastLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  std::string last;
  while (std::getline(in, line)) {
    if (!line.empty() && line.find("progress:") != 0) last = line;
  }
  return last;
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

bool trialComplete(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / "summary.json", ec) || !fs::is_regular_file(dir / "metrics.csv", ec)) {
    return false;
  }
  try {
    const nlohmann::json summary = nlohmann::json::parse(readFile(dir / "summary.json"));
    for (const char* key : {"detected_rois", "gt_fruits", "covered_roi_volume", "plan_duration_s", "wall_time_s", "scene",
                            "planner", "seed"}) {
      if (!summary.contains(key)) return false;
    }
    const std::string csv = readFile(dir / "metrics.csv");
    const auto header_end = csv.find('\n');
    return csv.rfind("step,", 0) == 0 && header_end != std::string::npos && header_end + 1 < csv.size();
  } catch (const std::exception&) {
    return false;
  }
}

RunReport runExperiment(const ExperimentSpec& spec, const fs::path& out_dir, const RunOptions& options,
                        const std::function<void(const RunProgress&)>& progress) {
  validate(spec, out_dir.string());
  if (options.jobs < 1) {
    throw InputError(fmt::format("--jobs: expected at least 1, got {}", options.jobs));
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create the experiment folder: {}", out_dir.string(), ec.message()));
  const std::string shard_text = fmt::format("shard {}/{}", options.shard.index, options.shard.count);
  const FolderLock lock(out_dir / fmt::format(".lock-shard-{}-of-{}", options.shard.index, options.shard.count), shard_text);
  const fs::path spec_file = out_dir / "experiment.yaml";
  const std::string spec_text = spec.toYaml();
  if (fs::exists(spec_file, ec)) {
    if (readFile(spec_file) != spec_text) {
      throw InputError(fmt::format("{}: describes a different experiment than this command's; rerun with the same "
                                   "settings to resume it, or give another --out",
                                   spec_file.string()));
    }
  } else {
    writeFileAtomic(spec_file, spec_text);
  }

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
      report.failures.push_back(fmt::format("{}: {}: {}", failed.string(), reason, lastLine(failed / "run.log")));
      ++state.failed;
    }
    state.running = running.size();
    notify();
  }
  return report;
}

}  // namespace fruitcover::experiment
