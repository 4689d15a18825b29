#pragma once
/// @file
/// An experiment as a Slurm job array: array task i runs shard i + 1 of N of the trial list with
/// `fruitcover experiment DIR/experiment.yaml --out DIR --shard K/N`, so every task writes into the
/// one experiment folder and a resubmitted task skips the trials its shard has complete. Submission
/// goes through `sbatch`, following through `squeue` and `scontrol` (no accounting database needed).

#include "fruitcover/experiment/spec.hpp"

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace fruitcover::experiment {

/// What the job-array script runs and how it asks Slurm for it.
struct SlurmArray {
  std::filesystem::path executable;      ///< the fruitcover program (absolute)
  std::filesystem::path out_dir;         ///< the experiment folder (absolute)
  int tasks = 1;                         ///< N: shards, one per array task
  int jobs_per_task = 1;                 ///< trials at once inside a task (`--jobs`)
  std::string job_name = "fruitcover";
  std::vector<std::string> sbatch_args;  ///< written as `#SBATCH ARG` lines, after ours (so they win)
};

/// The 0-based array indices whose shard (index + 1 of `tasks`) has a trial not complete in
/// `out_dir`: what a (re)submission needs to run.
std::vector<int> incompleteTasks(const ExperimentSpec& spec, const std::filesystem::path& out_dir, int tasks);

/// Slurm's --array syntax for sorted indices, runs collapsed: {0, 1, 2, 5} → "0-2,5".
std::string arrayRange(const std::vector<int>& indices);

/// The batch script for the array tasks `indices` (per-task logs in DIR/slurm/logs/JOB-TASK.out).
std::string arrayScript(const SlurmArray& array, const std::vector<int>& indices);

/// Where the script and the task logs go: DIR/slurm.
std::filesystem::path slurmFolder(const std::filesystem::path& out_dir);

/// Submits `script` with `sbatch --parsable` and returns the job id. InputError with sbatch's own
/// message when it is missing or refuses the job.
std::string submitArray(const std::filesystem::path& script);

/// One array task as Slurm reports it.
struct ArrayTaskState {
  int task = -1;            ///< array index
  std::string state;        ///< PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, TIMEOUT, ...
  int exit_code = 0;        ///< the batch script's exit status
  int signal = 0;           ///< the signal that ended it, 0 if none
  bool finished() const;    ///< no longer pending or running
  bool succeeded() const { return state == "COMPLETED" && exit_code == 0; }
};

/// The array's tasks from `scontrol show job -o JOB` (an array still pending as one record with a
/// range of task ids is expanded), sorted by task. Empty when Slurm no longer knows the job.
std::vector<ArrayTaskState> arrayTaskStates(const std::string& job_id);

/// Parses `scontrol show job -o` output (one record per line); for tests.
std::vector<ArrayTaskState> parseScontrolJobs(const std::string& text);

/// Follows the job until no task is pending or running (polled every `poll`), calling `changed` when
/// a task's state changes; returns the final states.
std::vector<ArrayTaskState> waitForArray(const std::string& job_id, std::chrono::milliseconds poll,
                                         const std::function<void(const std::vector<ArrayTaskState>&)>& changed = {});

}  // namespace fruitcover::experiment
