// Outputs never destroy data, through the real executable: nodes stay nodes, inputs stay intact,
// concurrent writers never mix, an interrupted write leaves nothing, a run's report is one set, and
// a simulation that diverges says so.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.hpp"

namespace flatnav {
namespace {

using namespace flatnav::cli_test;

const std::string kRequests = FLATNAV_SOURCE_DIR "/config/requests/";

/// Files in a folder whose name starts with '.' and holds the temporary marker of output_files.
std::vector<std::string> temporaries_in(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 1 && name[0] == '.') found.push_back(name);
  }
  return found;
}

TEST(OutputFiles, AFifoOrADeviceIsRefusedAndStaysWhatItWas) {
  const fs::path dir = work_dir() / "nodes";
  fs::create_directories(dir);
  const fs::path fifo = dir / "pipe.csv";
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  for (const std::string& target : {fifo.string(), std::string("/dev/null")}) {
    const CliRun r = flatnav("trajectory --request " + kRequests + "rest_to_rest.yaml --out " + target);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  }
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_TRUE(temporaries_in(dir).empty());
}

TEST(OutputFiles, AnInputNamedAsTheOutputIsLeftIntact) {
  const fs::path dir = work_dir() / "inputs";
  fs::create_directories(dir);
  for (const char* f : {"depot.yaml", "depot.pgm"}) {
    fs::copy_file(fs::path(FLATNAV_SOURCE_DIR "/config/maps") / f, dir / f, fs::copy_options::overwrite_existing);
  }
  const std::string image_before = slurp(dir / "depot.pgm");
  const CliRun r = flatnav("plan --map " + (dir / "depot.yaml").string() + " --start 2.5,2 --goal 10,2 --out " +
                           (dir / "depot.pgm").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(slurp(dir / "depot.pgm"), image_before);
  // The same file by another name (a symlink) is the same input.
  fs::remove(dir / "alias.yaml");
  fs::create_symlink(dir / "depot.yaml", dir / "alias.yaml");
  const std::string yaml_before = slurp(dir / "depot.yaml");
  const CliRun linked =
      flatnav("map --map " + (dir / "depot.yaml").string() + " --svg " + (dir / "alias.yaml").string());
  EXPECT_EQ(linked.exit_code, 2) << linked.err;
  EXPECT_EQ(slurp(dir / "depot.yaml"), yaml_before);
}

TEST(OutputFiles, ASymlinkToARegularFileStaysALinkAndItsTargetIsReplaced) {
  const fs::path dir = work_dir() / "links";
  fs::create_directories(dir);
  fs::remove(dir / "target.csv");
  fs::remove(dir / "link.csv");
  std::ofstream(dir / "target.csv") << "old\n";
  fs::create_symlink(dir / "target.csv", dir / "link.csv");
  const CliRun r =
      flatnav("trajectory --request " + kRequests + "rest_to_rest.yaml --out " + (dir / "link.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "link.csv"));
  EXPECT_EQ(slurp(dir / "target.csv").rfind("t,x,y", 0), 0u);
}

TEST(OutputFiles, ADanglingSymlinkStaysALinkAndItsTargetIsCreated) {
  const fs::path dir = work_dir() / "dangling";
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::create_symlink("target.csv", dir / "link.csv");  // relative, to a file that does not exist yet
  const CliRun r =
      flatnav("trajectory --request " + kRequests + "rest_to_rest.yaml --out " + (dir / "link.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "link.csv"));
  EXPECT_EQ(slurp(dir / "target.csv").rfind("t,x,y", 0), 0u);
  // A dangling link into a folder that does not exist is refused before any work.
  fs::create_symlink(dir / "nowhere" / "target.csv", dir / "lost.csv");
  const CliRun lost =
      flatnav("trajectory --request " + kRequests + "rest_to_rest.yaml --out " + (dir / "lost.csv").string());
  EXPECT_EQ(lost.exit_code, 2);
  EXPECT_TRUE(fs::is_symlink(dir / "lost.csv"));
}

TEST(OutputFiles, TwentyPairsOfConcurrentWritersLeaveOneWholeFileEachTime) {
  const fs::path dir = work_dir() / "race";
  fs::create_directories(dir);
  // What each writer writes alone.
  const std::string requests[2] = {kRequests + "rest_to_rest.yaml", kRequests + "waypoints.yaml"};
  std::string whole[2];
  for (int i = 0; i < 2; ++i) {
    const fs::path alone = dir / ("alone" + std::to_string(i) + ".csv");
    ASSERT_EQ(flatnav("trajectory --request " + requests[i] + " --out " + alone.string()).exit_code, 0);
    whole[i] = slurp(alone);
  }
  ASSERT_NE(whole[0], whole[1]);
  const fs::path shared = dir / "shared.csv";
  for (int pair = 0; pair < 20; ++pair) {
    pid_t children[2];
    for (int i = 0; i < 2; ++i) {
      children[i] = ::fork();
      ASSERT_GE(children[i], 0);
      if (children[i] == 0) {
        ::freopen("/dev/null", "w", stdout);
        ::execl(FLATNAV_EXE, FLATNAV_EXE, "trajectory", "--request", requests[i].c_str(), "--out", shared.c_str(),
                static_cast<char*>(nullptr));
        ::_exit(127);
      }
    }
    for (pid_t child : children) {
      int status = 0;
      ::waitpid(child, &status, 0);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "pair " << pair;
    }
    const std::string result = slurp(shared);
    EXPECT_TRUE(result == whole[0] || result == whole[1]) << "pair " << pair << ": a mixed or partial file";
  }
  EXPECT_TRUE(temporaries_in(dir).empty());
}

/// Runs `flatnav ARGS` (split as a shell splits words) with the test hook `hook` naming a marker file,
/// waits until the command holds there, calls `while_held`, sends `signal` and returns the wait
/// status: the signal reaches that stage of the write every time, not by timing.
int signal_at_hold(const char* hook, const std::string& name, const std::string& args, int signal,
                   const std::function<void()>& while_held) {
  const fs::path marker = work_dir() / (name + ".ready");
  fs::remove(marker);
  const pid_t child = ::fork();
  if (child < 0) return -1;
  if (child == 0) {
    ::setenv(hook, marker.c_str(), 1);
    ::freopen("/dev/null", "w", stdout);
    const std::string command = "exec " + std::string(FLATNAV_EXE) + " " + args;
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  for (int i = 0; i < 6000 && !fs::exists(marker); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_TRUE(fs::exists(marker)) << name << ": the command never reached its hold";
  while_held();
  ::kill(child, signal);
  int status = 0;
  ::waitpid(child, &status, 0);
  return status;
}

/// The files' contents, in order.
std::vector<std::string> contents(const fs::path& dir, const std::vector<std::string>& files) {
  std::vector<std::string> out;
  for (const std::string& f : files) out.push_back(slurp(dir / f));
  return out;
}

/// A `flatnav trajectory` whose write holds, its temporary complete and not yet renamed (the
/// FLATNAV_TEST_HOLD_BEFORE_RENAME hook), is sent `signal` there: the process ends by it, leaving
/// neither the temporary nor the output. The signal comes at that point every time, not by timing.
void expect_signal_at_rename_leaves_nothing(int signal, const std::string& name) {
  SCOPED_TRACE(name);
  const fs::path dir = work_dir() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "trajectory.csv";
  const int status =
      signal_at_hold("FLATNAV_TEST_HOLD_BEFORE_RENAME", name,
                     "trajectory --request " + kRequests + "rest_to_rest.yaml --out " + out.string(), signal,
                     [&] { EXPECT_FALSE(temporaries_in(dir).empty()); });  // the temporary is there, complete
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), signal);
  EXPECT_TRUE(temporaries_in(dir).empty());
  EXPECT_FALSE(fs::exists(out));  // nothing half written, nothing renamed
}

TEST(OutputFiles, AnInterruptedWriteLeavesNoTemporary) {
  expect_signal_at_rename_leaves_nothing(SIGINT, "interrupted");
}

TEST(OutputFiles, ASignalWhileARunsReportIsWrittenLeavesTheWholeOldSet) {
  // Held once the first of its files is written to a temporary, the others not yet (the
  // FLATNAV_TEST_HOLD_WHILE_WRITING hook), and signalled there: nothing of the new run appears.
  const fs::path dir = work_dir() / "while_writing";
  fs::remove_all(dir);
  const std::string run = "run --start 3,12 --goal 6,12 --map " FLATNAV_SOURCE_DIR
                          "/config/maps/depot.yaml --out-dir " +
                          dir.string() + " --bag " + (dir / "trip.bag").string();
  ASSERT_EQ(flatnav(run).exit_code, 0);
  const std::vector<std::string> files{"plan.csv", "simulation.csv", "run.svg", "trip.bag"};
  const std::vector<std::string> old = contents(dir, files);
  const int status =
      signal_at_hold("FLATNAV_TEST_HOLD_WHILE_WRITING", "while_writing", run + " --push 2,0.2,0", SIGTERM,
                     [&] { EXPECT_FALSE(temporaries_in(dir).empty()); });  // the first, complete
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_EQ(contents(dir, files), old);
  EXPECT_TRUE(temporaries_in(dir).empty());
}

TEST(OutputFiles, ASignalBetweenTheRenamesOfARunsReportLeavesTheWholeNewSet) {
  // The run is held after the first file of its set is renamed into place (the
  // FLATNAV_TEST_HOLD_BETWEEN_RENAMES hook) and signalled there, every time, not by timing.
  const fs::path dir = work_dir() / "between", reference = work_dir() / "between_reference";
  fs::remove_all(dir), fs::remove_all(reference);
  const std::string map = " --map " FLATNAV_SOURCE_DIR "/config/maps/depot.yaml";
  const auto run_to = [&](const fs::path& out, const char* goal) {
    return "run --start 3,12 --goal " + std::string(goal) + map + " --out-dir " + out.string() + " --bag " +
           (out / "trip.bag").string();
  };
  ASSERT_EQ(flatnav(run_to(dir, "6,12")).exit_code, 0);
  ASSERT_EQ(flatnav(run_to(reference, "5,12")).exit_code, 0);
  const std::vector<std::string> files{"plan.csv", "simulation.csv", "run.svg", "trip.bag"};
  const std::vector<std::string> old = contents(dir, files);
  const int status = signal_at_hold("FLATNAV_TEST_HOLD_BETWEEN_RENAMES", "between", run_to(dir, "5,12"), SIGTERM, [&] {
    EXPECT_EQ(slurp(dir / "plan.csv"), slurp(reference / "plan.csv"));  // renamed: the new run's
    EXPECT_EQ(slurp(dir / "simulation.csv"), old[1]);                   // not yet: the old run's
  });
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  const std::vector<std::string> now = contents(dir, files);
  for (std::size_t i = 0; i < files.size(); ++i) EXPECT_NE(now[i], old[i]) << files[i] << " is the old run's";
  EXPECT_EQ(now[1], slurp(reference / "simulation.csv"));
  EXPECT_TRUE(temporaries_in(dir).empty());
}

TEST(OutputFiles, ARunWithoutAPlanLeavesNoEarlierReportBehind) {
  const fs::path dir = work_dir() / "report";
  fs::remove_all(dir);
  const std::string map = " --map " FLATNAV_SOURCE_DIR "/config/maps/depot.yaml --out-dir " + dir.string();
  const std::string named = " --bag " + (dir / "trip.bag").string() + " --svg " + (work_dir() / "report.svg").string();
  ASSERT_EQ(flatnav("run --start 3,12 --goal 6,12" + map + named).exit_code, 0);
  ASSERT_TRUE(fs::exists(dir / "trip.bag") && fs::exists(work_dir() / "report.svg"));
  const CliRun blocked = flatnav("run --start 3,12 --goal 7.6,4.0" + map + named);
  EXPECT_EQ(blocked.exit_code, 1) << blocked.err;
  for (const char* f : {"plan.csv", "simulation.csv", "trip.bag"}) EXPECT_FALSE(fs::exists(dir / f)) << f;
  EXPECT_FALSE(fs::exists(work_dir() / "report.svg"));  // the picture it names too, wherever it is
}

TEST(OutputFiles, ASimulationThatDivergesIsAFallAndExitsOne) {
  const fs::path dir = work_dir() / "diverge";
  fs::create_directories(dir);
  const fs::path plan = dir / "plan.csv";
  ASSERT_EQ(flatnav("trajectory --request " + kRequests + "rest_to_rest.yaml --out " + plan.string()).exit_code, 0);
  const CliRun r =
      flatnav("simulate --trajectory " + plan.string() + " --out " + (dir / "log.csv").string() + " --push 1,1e10,0");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("\"diverged\": true"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"fell\": true"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(dir / "log.csv").find("nan"), std::string::npos);  // the log ends before the state does
}

TEST(OutputFiles, AReportThatCannotBeWrittenToStandardOutputIsAnError) {
  // /dev/full takes nothing: the JSON report is lost, so the command must not report success.
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const fs::path err = work_dir() / "full.err";
  for (const std::string& command : std::vector<std::string>{
           "map --map " FLATNAV_SOURCE_DIR "/config/maps/depot.yaml",
           "trajectory --request " + kRequests + "rest_to_rest.yaml --out " + (work_dir() / "full.csv").string()}) {
    const std::string shell = std::string(FLATNAV_EXE) + " " + command + " > /dev/full 2> " + err.string();
    const int status = std::system(shell.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << command;
    EXPECT_EQ(WEXITSTATUS(status), 2) << command;
    const std::string message = slurp(err);
    EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
    EXPECT_NE(message.find("standard output"), std::string::npos) << message;
  }
}

TEST(OutputFiles, AHangUpRemovesTheTemporaryLikeAnInterrupt) {
  expect_signal_at_rename_leaves_nothing(SIGHUP, "hangup");
  expect_signal_at_rename_leaves_nothing(SIGQUIT, "quit");
  expect_signal_at_rename_leaves_nothing(SIGPIPE, "broken_pipe");
}

TEST(OutputFiles, AWritePastTheFileSizeLimitFailsCleanlyInsteadOfKillingTheProcess) {
  // SIGXFSZ is ignored: the write fails with EFBIG and takes the error path, temporaries removed.
  const fs::path dir = work_dir() / "fsize";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "big.csv", err = work_dir() / "fsize.err";
  const std::string shell = "ulimit -f 64; " + std::string(FLATNAV_EXE) + " trajectory --request " + kRequests +
                            "rest_to_rest.yaml --out " + out.string() + " --dt 0.0001 > /dev/null 2> " + err.string();
  const int status = std::system(("bash -c '" + shell + "'").c_str());
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string message = slurp(err);
  EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
  EXPECT_NE(message.find("big.csv"), std::string::npos) << message;
  EXPECT_TRUE(temporaries_in(dir).empty());
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace flatnav
