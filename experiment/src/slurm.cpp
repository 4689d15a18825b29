#include "fruitcover/experiment/slurm.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/experiment/runner.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>
#include <thread>

extern char** environ;

namespace fruitcover::experiment {
namespace {

namespace fs = std::filesystem;

struct ProgramOutput {
  int status = -1;  ///< exit status; −1 when it could not be started or was killed
  std::string out;
  std::string err;
};

// A temporary file removed with this object (the child's stdout or stderr).
class TempFile {
 public:
  TempFile() {
    const fs::path dir = fs::temp_directory_path();
    std::string pattern = (dir / "fruitcover-slurm-XXXXXX").string();
    fd_ = ::mkstemp(pattern.data());
    if (fd_ < 0) throw std::runtime_error(fmt::format("cannot create a temporary file in {}: {}", dir.string(), std::strerror(errno)));
    path_ = pattern;
  }
  ~TempFile() {
    ::close(fd_);
    std::error_code ec;
    fs::remove(path_, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  int fd() const { return fd_; }
  std::string text() const { return readFile(path_); }

 private:
  int fd_ = -1;
  fs::path path_;
};

// Runs `program args...` (looked up in PATH) to the end, its output in files rather than pipes so a
// chatty program cannot block on a full pipe. Hand-written: a few lines of posix_spawn, and the
// project's other processes (trials) are spawned the same way.
ProgramOutput runProgram(const std::string& program, const std::vector<std::string>& args) {
  TempFile out;
  TempFile err;
  std::vector<std::string> argv_text{program};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out.fd(), STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err.fd(), STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int spawned = ::posix_spawnp(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ProgramOutput result;
  if (spawned != 0) {
    result.err = fmt::format("cannot start {}: {}", program, std::strerror(spawned));
    return result;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = out.text();
  result.err = err.text();
  return result;
}

std::string lastLines(const std::string& text) {
  std::string trimmed = text;
  while (!trimmed.empty() && (trimmed.back() == '\n' || trimmed.back() == ' ')) trimmed.pop_back();
  return trimmed.empty() ? "(no output)" : trimmed;
}

// A word for the shell: single-quoted unless it is made of safe characters only.
std::string shellWord(const std::string& word) {
  const bool safe = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || std::strchr("/._-+=:,%@", c) != nullptr;
  });
  if (safe) return word;
  std::string quoted = "'";
  for (const char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// "0-3,7,9-10" (a throttle suffix "%2" ignored) → {0, 1, 2, 3, 7, 9, 10}.
std::vector<int> expandTaskIds(std::string text) {
  if (const auto percent = text.find('%'); percent != std::string::npos) text.resize(percent);
  std::vector<int> ids;
  std::istringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    int first = 0;
    int last = 0;
    if (std::sscanf(part.c_str(), "%d-%d", &first, &last) == 2) {
      for (int i = first; i <= last; ++i) ids.push_back(i);
    } else if (std::sscanf(part.c_str(), "%d", &first) == 1) {
      ids.push_back(first);
    }
  }
  return ids;
}

// The fields of one `scontrol -o` record: space-separated KEY=VALUE (values without spaces for the
// fields read here).
std::map<std::string, std::string> recordFields(const std::string& line) {
  std::map<std::string, std::string> fields;
  std::istringstream in(line);
  for (std::string token; in >> token;) {
    const auto eq = token.find('=');
    if (eq != std::string::npos) fields.emplace(token.substr(0, eq), token.substr(eq + 1));
  }
  return fields;
}

}  // namespace

std::vector<int> incompleteTasks(const ExperimentSpec& spec, const fs::path& out_dir, int tasks) {
  std::vector<bool> pending(static_cast<std::size_t>(std::max(tasks, 0)), false);
  for (const TrialSpec& trial : trialList(spec)) {
    const std::size_t task = trial.index % pending.size();
    if (!pending[task] && !trialComplete(out_dir / trialFolder(spec, trial))) pending[task] = true;
  }
  std::vector<int> indices;
  for (std::size_t i = 0; i < pending.size(); ++i) {
    if (pending[i]) indices.push_back(static_cast<int>(i));
  }
  return indices;
}

std::string arrayRange(const std::vector<int>& indices) {
  std::string out;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += j == i ? fmt::format("{}", indices[i]) : fmt::format("{}-{}", indices[i], indices[j]);
    i = j + 1;
  }
  return out;
}

fs::path slurmFolder(const fs::path& out_dir) { return out_dir / "slurm"; }

std::string arrayScript(const SlurmArray& array, const std::vector<int>& indices) {
  if (indices.empty()) throw std::invalid_argument("arrayScript: no array tasks");
  const fs::path logs = slurmFolder(array.out_dir) / "logs";
  std::string script = fmt::format(
      "#!/bin/bash\n"
      "# A fruitcover experiment as a Slurm job array (written by `fruitcover experiment --slurm`).\n"
      "# Array task i runs shard i+1 of {0} of the trial list into the one experiment folder; a\n"
      "# resubmitted task skips the trials of its shard that are complete and redoes broken ones.\n"
      "# Merge with: fruitcover report {1}\n"
      "#SBATCH --job-name={2}\n"
      "#SBATCH --array={3}\n"
      "#SBATCH --output={4}/%A-%a.out\n"
      "#SBATCH --open-mode=append\n",
      array.tasks, shellWord(array.out_dir.string()), shellWord(array.job_name), arrayRange(indices), logs.string());
  for (const std::string& arg : array.sbatch_args) {
    // A newline (or any control character) would end the #SBATCH line and start a shell line.
    if (std::any_of(arg.begin(), arg.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20U || c == '\x7f'; })) {
      throw InputError(fmt::format("--sbatch-arg '{}': control characters (a newline, a tab, ...) are not allowed", arg));
    }
    script += "#SBATCH " + arg + "\n";
  }
  script += fmt::format(
      "set -euo pipefail\n"
      "shard=$((SLURM_ARRAY_TASK_ID + 1))/{0}\n"
      "echo \"fruitcover: job ${{SLURM_ARRAY_JOB_ID}} task ${{SLURM_ARRAY_TASK_ID}} (shard $shard) on $(hostname) at $(date -Is)\"\n"
      "exec {1} experiment {2} --out {3} --shard \"$shard\" --jobs {4}\n",
      array.tasks, shellWord(array.executable.string()), shellWord((array.out_dir / "experiment.yaml").string()),
      shellWord(array.out_dir.string()), array.jobs_per_task);
  return script;
}

std::string submitArray(const fs::path& script) {
  const ProgramOutput result = runProgram("sbatch", {"--parsable", script.string()});
  if (result.status != 0) {
    throw InputError(fmt::format("sbatch {}: {}{}", script.string(), lastLines(result.err),
                                 result.status < 0 ? " (is Slurm installed? its clients sbatch/squeue/scontrol must be on PATH)" : ""));
  }
  // --parsable prints "JOBID" or "JOBID;CLUSTER".
  std::string id = result.out.substr(0, result.out.find_first_of(";\n"));
  if (id.empty() || !std::all_of(id.begin(), id.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; })) {
    throw InputError(fmt::format("sbatch {}: expected a job id, got '{}'", script.string(), lastLines(result.out)));
  }
  return id;
}

bool ArrayTaskState::finished() const {
  return state != "PENDING" && state != "RUNNING" && state != "CONFIGURING" && state != "COMPLETING" &&
         state != "REQUEUED" && state != "RESIZING" && state != "SUSPENDED" && state != "STOPPED";
}

std::vector<ArrayTaskState> parseScontrolJobs(const std::string& text) {
  std::map<int, ArrayTaskState> tasks;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto fields = recordFields(line);
    const auto task_ids = fields.find("ArrayTaskId");
    const auto state = fields.find("JobState");
    if (task_ids == fields.end() || state == fields.end()) continue;
    ArrayTaskState s;
    s.state = state->second;
    if (const auto exit = fields.find("ExitCode"); exit != fields.end()) {
      std::sscanf(exit->second.c_str(), "%d:%d", &s.exit_code, &s.signal);
    }
    for (const int id : expandTaskIds(task_ids->second)) {
      s.task = id;
      tasks[id] = s;
    }
  }
  std::vector<ArrayTaskState> out;
  for (const auto& [id, s] : tasks) out.push_back(s);
  return out;
}

std::vector<ArrayTaskState> arrayTaskStates(const std::string& job_id) {
  const ProgramOutput result = runProgram("scontrol", {"show", "job", "-o", job_id});
  if (result.status < 0) throw InputError(fmt::format("scontrol: {}", lastLines(result.err)));
  return result.status == 0 ? parseScontrolJobs(result.out) : std::vector<ArrayTaskState>{};
}

std::vector<ArrayTaskState> waitForArray(const std::string& job_id, std::chrono::milliseconds poll,
                                         const std::function<void(const std::vector<ArrayTaskState>&)>& changed) {
  std::vector<ArrayTaskState> last;
  for (;;) {
    const std::vector<ArrayTaskState> now = arrayTaskStates(job_id);
    const auto same = [](const ArrayTaskState& a, const ArrayTaskState& b) {
      return a.task == b.task && a.state == b.state && a.exit_code == b.exit_code;
    };
    if (changed && !std::equal(now.begin(), now.end(), last.begin(), last.end(), same)) changed(now);
    last = now;
    if (std::all_of(now.begin(), now.end(), [](const ArrayTaskState& s) { return s.finished(); })) return now;
    std::this_thread::sleep_for(poll);
  }
}

}  // namespace fruitcover::experiment
