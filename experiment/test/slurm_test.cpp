#include "fruitcover/experiment/slurm.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace fruitcover::experiment {
namespace {

namespace fs = std::filesystem;

TEST(Slurm, ArrayRangesCollapseRuns) {
  EXPECT_EQ(arrayRange({0, 1, 2, 3}), "0-3");
  EXPECT_EQ(arrayRange({0, 1, 2, 5}), "0-2,5");
  EXPECT_EQ(arrayRange({1, 3, 4, 7, 8, 9}), "1,3-4,7-9");
  EXPECT_EQ(arrayRange({6}), "6");
  EXPECT_EQ(arrayRange({}), "");
}

// `scontrol show job -o` of Slurm 22.05 on a 4-task array, two finished and two still pending as
// one record (fields the parser does not read shortened).
TEST(Slurm, ScontrolRecordsGiveEveryTaskItsStateAndExitCode) {
  const std::string text =
      "JobId=7 ArrayJobId=5 ArrayTaskId=2-3 JobName=fruitcover UserId=root(0) JobState=PENDING Reason=Resources "
      "Dependency=(null) Requeue=1 Restarts=0 BatchFlag=1 Reboot=0 ExitCode=0:0 RunTime=00:00:00\n"
      "JobId=6 ArrayJobId=5 ArrayTaskId=1 JobName=fruitcover UserId=root(0) JobState=CANCELLED Reason=None "
      "Dependency=(null) Requeue=1 Restarts=0 BatchFlag=1 Reboot=0 ExitCode=0:15 RunTime=00:00:03\n"
      "JobId=5 ArrayJobId=5 ArrayTaskId=0 JobName=fruitcover UserId=root(0) JobState=FAILED Reason=NonZeroExitCode "
      "Dependency=(null) Requeue=1 Restarts=0 BatchFlag=1 Reboot=0 ExitCode=2:0 RunTime=00:00:01\n";
  const std::vector<ArrayTaskState> tasks = parseScontrolJobs(text);
  ASSERT_EQ(tasks.size(), 4U);
  EXPECT_EQ(tasks[0].task, 0);
  EXPECT_EQ(tasks[0].state, "FAILED");
  EXPECT_EQ(tasks[0].exit_code, 2);
  EXPECT_TRUE(tasks[0].finished());
  EXPECT_FALSE(tasks[0].succeeded());
  EXPECT_EQ(tasks[1].state, "CANCELLED");
  EXPECT_EQ(tasks[1].signal, 15);
  EXPECT_EQ(tasks[2].task, 2);
  EXPECT_EQ(tasks[3].task, 3);
  EXPECT_EQ(tasks[3].state, "PENDING");
  EXPECT_FALSE(tasks[3].finished());
  EXPECT_TRUE(parseScontrolJobs("slurm_load_jobs error: Invalid job id specified\n").empty());
}

TEST(Slurm, ThrottledAndListedTaskIdsAreExpanded) {
  const std::vector<ArrayTaskState> tasks =
      parseScontrolJobs("JobId=9 ArrayJobId=9 ArrayTaskId=1,4-5%2 JobState=PENDING ExitCode=0:0\n");
  ASSERT_EQ(tasks.size(), 3U);
  EXPECT_EQ(tasks[0].task, 1);
  EXPECT_EQ(tasks[1].task, 4);
  EXPECT_EQ(tasks[2].task, 5);
}

ExperimentSpec fiveTrials() {
  ExperimentSpec spec;
  spec.scenarios.push_back({"paper-1", {}, ""});
  spec.planners.push_back({"combined", "combined", {}});
  spec.trials = 5;
  return spec;
}

TEST(Slurm, EveryShardOfAnEmptyFolderIsPendingButNoEmptyShard) {
  const fs::path dir = fs::temp_directory_path() / "fruitcover-slurm-test-empty";
  fs::remove_all(dir);
  EXPECT_EQ(incompleteTasks(fiveTrials(), dir, 3), (std::vector<int>{0, 1, 2}));
  // 8 tasks for 5 trials: tasks 5..7 have no trial and never need to run.
  EXPECT_EQ(incompleteTasks(fiveTrials(), dir, 8), (std::vector<int>{0, 1, 2, 3, 4}));
}

// The script's shell arithmetic, run by bash with the program replaced by echo: task i runs shard
// i + 1 of N, with paths quoted.
// Issue 35, item 8: a newline in an sbatch option would write a shell line into the script.
TEST(Slurm, SbatchOptionsWithControlCharactersAreRefused) {
  SlurmArray array;
  array.tasks = 2;
  array.executable = "/usr/bin/fruitcover";
  array.out_dir = "/tmp/study";
  array.job_name = "study";
  array.sbatch_args = {"--time=01:00:00"};
  EXPECT_NE(arrayScript(array, {0, 1}).find("#SBATCH --time=01:00:00\n"), std::string::npos);
  for (const char* bad : {"--time=1\nrm -rf ~", "--x\ty", "--x\ry"}) {
    array.sbatch_args = {bad};
    EXPECT_THROW((void)arrayScript(array, {0, 1}), InputError) << bad;
  }
}

TEST(Slurm, TheScriptRunsShardTaskPlusOneOfN) {
  SlurmArray array;
  array.executable = "/bin/echo";
  array.out_dir = "/tmp/a study";
  array.tasks = 4;
  array.jobs_per_task = 2;
  array.sbatch_args = {"--time=00:10:00", "--cpus-per-task=2"};
  const std::string script = arrayScript(array, {1, 2, 3});
  EXPECT_NE(script.find("#SBATCH --array=1-3\n"), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --output=/tmp/a study/slurm/logs/%A-%a.out\n"), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --time=00:10:00\n#SBATCH --cpus-per-task=2\n"), std::string::npos);
  const fs::path file = fs::temp_directory_path() / "fruitcover-slurm-test.sbatch";
  writeFileAtomic(file, script);
  const fs::path output = fs::temp_directory_path() / "fruitcover-slurm-test.out";
  const std::string command = "SLURM_ARRAY_JOB_ID=5 SLURM_ARRAY_TASK_ID=2 bash " + file.string() + " > " + output.string();
  ASSERT_EQ(std::system(command.c_str()), 0);
  const std::string printed = readFile(output);
  EXPECT_NE(printed.find("experiment /tmp/a study/experiment.yaml --out /tmp/a study --shard 3/4 --jobs 2\n"),
            std::string::npos)
      << printed;
  fs::remove(file);
  fs::remove(output);
}

}  // namespace
}  // namespace fruitcover::experiment
