// facefarm submit --slurm without a cluster: the scripts (array range, per-task chunk,
// batch's --no-finish / --finish-only, the afterok dependency), --dry-run writing
// nothing, a clear error without sbatch, and the submission path against a stand-in
// sbatch that records its arguments. The real cluster test is tests/slurm/.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "anim/core/input_error.h"
#include "renderer/farm/slurm.h"
#include "tests/support/facefarm_process.h"
#include "tests/support/scratch_dir.h"

namespace {

namespace fs = std::filesystem;
using namespace facefarm;
using facefarm::test::slurp;

class Submit : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = facefarm::test::fresh_scratch_dir("submit");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs facefarm with PATH = `path`; stdout/stderr into the scratch folder.
  int run(std::vector<std::string> args, const std::string& path) {
    return facefarm::test::wait_exit(
        facefarm::test::spawn_facefarm(std::move(args), dir_ / "stdout", dir_ / "stderr", {"PATH=" + path}));
  }
  std::string scene() const { return std::string(FACEFARM_TEST_DATA) + "/tiny.toml"; }
  fs::path dir_;
};

TEST(SubmitArgs, PassThroughDropsSubmitsOwnOptionsOnly) {
  const auto rest = submit_pass_through({"batch", "s.toml", "--slurm", "--chunks", "4", "--partition=gpu", "--time",
                                         "1:00:00", "--emotions", "joy,fear", "--dry-run", "--set", "render.spp=8",
                                         "--cpus-per-task", "2", "--out", "o"},
                                        "batch", "s.toml");
  EXPECT_EQ(rest, (std::vector<std::string>{"--emotions", "joy,fear", "--set", "render.spp=8", "--out", "o"}));
}

TEST(SubmitArgs, ShellQuoting) {
  EXPECT_EQ(shell_quote("render.spp=8"), "render.spp=8");
  EXPECT_EQ(shell_quote("a b"), "'a b'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_quote("output.shot=\"x\""), "'output.shot=\"x\"'");
  EXPECT_EQ(shell_quote("$HOME"), "'$HOME'");
  EXPECT_EQ(shell_quote(""), "''");
}

TEST(SubmitArgs, BadSettingsAreInputErrors) {
  SlurmSubmission s;
  s.command = "render";
  s.scene = "a.toml";
  s.job_dir = "/tmp/j";
  s.time_limit = "two hours";
  EXPECT_THROW(make_slurm_scripts(s), InputError);
  s.time_limit = "1-02:00:00";
  s.partition = "a b";
  EXPECT_THROW(make_slurm_scripts(s), InputError);
  s.partition = "debug";
  s.pass_through = {"--chunk", "1/2"};
  EXPECT_THROW(make_slurm_scripts(s), InputError);
  s.pass_through = {};
  EXPECT_NO_THROW(make_slurm_scripts(s));
}

TEST_F(Submit, DryRunPrintsArrayAndFinishScriptsAndWritesNothing) {
  ASSERT_EQ(run({"submit", "render", scene(), "--slurm", "--chunks", "4", "--partition", "debug", "--time", "30:00",
                 "--cpus-per-task", "2", "--dry-run", "--out", (dir_ / "out").string(), "--spp", "8"},
                "/nonexistent"), 0)
      << slurp(dir_ / "stderr");
  const std::string out = slurp(dir_ / "stdout");
  const std::string job = (dir_ / "out" / "tiny").string();
  EXPECT_NE(out.find("#SBATCH --array=0-3\n"), std::string::npos) << out;
  EXPECT_NE(out.find("#SBATCH --partition=debug\n"), std::string::npos);
  EXPECT_NE(out.find("#SBATCH --time=30:00\n"), std::string::npos);
  EXPECT_NE(out.find("#SBATCH --cpus-per-task=2\n"), std::string::npos);
  EXPECT_NE(out.find("#SBATCH --output=" + job + "/slurm/render-%A_%a.log\n"), std::string::npos) << out;
  EXPECT_NE(out.find(std::string(" render ") + scene() + " --out " + (dir_ / "out").string() +
                     " --spp 8 --threads \"${SLURM_CPUS_PER_TASK}\" --chunk \"$((SLURM_ARRAY_TASK_ID+1))/4\"\n"),
            std::string::npos) << out;
  // The finishing job: the same render with --finish-only (video, plots, report), no chunk.
  EXPECT_NE(out.find(std::string(" render ") + scene() + " --out " + (dir_ / "out").string() + " --spp 8 --finish-only\n"),
            std::string::npos) << out;
  EXPECT_NE(out.find("sbatch --parsable " + job + "/slurm/render.sbatch\n"), std::string::npos) << out;
  EXPECT_NE(out.find("sbatch --parsable '--dependency=afterok:<array job id>' " + job + "/slurm/render-finish.sbatch"),
            std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ / "out"));  // nothing written
}

TEST_F(Submit, BatchTasksDoNotFinishAndTheLastJobOnlyFinishes) {
  ASSERT_EQ(run({"submit", "batch", scene(), "--slurm", "--chunks", "2", "--dry-run", "--emotions", "joy,fear", "--out",
                 (dir_ / "out").string()},
                "/nonexistent"), 0)
      << slurp(dir_ / "stderr");
  const std::string out = slurp(dir_ / "stdout");
  EXPECT_NE(out.find(" batch " + scene() + " --emotions joy,fear --out " + (dir_ / "out").string() +
                     " --no-finish --chunk \"$((SLURM_ARRAY_TASK_ID+1))/2\"\n"),
            std::string::npos) << out;
  EXPECT_NE(out.find(" batch " + scene() + " --emotions joy,fear --out " + (dir_ / "out").string() + " --finish-only\n"),
            std::string::npos) << out;
}

TEST_F(Submit, MissingSbatchIsOneClearLineAndExitOne) {
  EXPECT_EQ(run({"submit", "render", scene(), "--slurm", "--out", (dir_ / "out").string()}, "/nonexistent"), 1);
  const std::string err = slurp(dir_ / "stderr");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("sbatch not found on PATH"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  EXPECT_EQ(run({"submit", "render", scene(), "--chunks", "2", "--dry-run"}, "/nonexistent"), 2);  // no --slurm
  EXPECT_NE(slurp(dir_ / "stderr").find("--slurm"), std::string::npos);
}

TEST_F(Submit, SubmitsArrayThenFinishJobDependingOnIt) {
  // A stand-in sbatch: records its arguments, answers job ids 4242 then 4243.
  const fs::path bin = dir_ / "bin";
  fs::create_directories(bin);
  std::ofstream(bin / "sbatch") << "#!/bin/sh\necho \"$@\" >> " << (dir_ / "calls").string()
                                << "\nn=$(wc -l < " << (dir_ / "calls").string() << ")\necho $((4241 + n))\n";
  fs::permissions(bin / "sbatch", fs::perms::owner_all);
  ASSERT_EQ(run({"submit", "render", scene(), "--slurm", "--chunks", "3", "--out", (dir_ / "out").string()},
                bin.string() + ":/usr/bin:/bin"), 0)
      << slurp(dir_ / "stderr");
  const fs::path job = dir_ / "out" / "tiny";
  EXPECT_EQ(slurp(dir_ / "calls"), "--parsable " + (job / "slurm" / "render.sbatch").string() + "\n" +
                                       "--parsable --dependency=afterok:4242 " +
                                       (job / "slurm" / "render-finish.sbatch").string() + "\n");
  EXPECT_NE(slurp(dir_ / "stdout").find("submitted array job 4242 (3 task(s)) and finishing job 4243"), std::string::npos);
  EXPECT_NE(slurp(job / "slurm" / "render.sbatch").find("#SBATCH --array=0-2\n"), std::string::npos);
  EXPECT_TRUE(fs::exists(job / "slurm" / "render-finish.sbatch"));
}

}  // namespace
