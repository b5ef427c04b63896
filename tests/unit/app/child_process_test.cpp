// Starting a child process (app::start_child): exit codes and signals, a program that cannot
// be executed, PATH look-up, output into a descriptor or a file, stdin from /dev/null, the
// umask, the process group, the descriptor a child keeps, and a child that dies with its
// parent. Each child is a /bin/sh line whose output says what it was given.
#include "sextant/app/child_process.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <thread>

#include "support/files.h"

namespace sextant::app {
namespace {

using testing::slurp;
using testing::test_dir;

/// Runs `setup` with its stdout and stderr on a pipe; its exit code and output.
std::pair<int, std::string> run_captured(ChildSetup setup) {
  int fds[2];
  EXPECT_EQ(::pipe2(fds, O_CLOEXEC), 0);
  setup.output_fd = fds[1];
  const pid_t pid = start_child(setup);
  ::close(fds[1]);
  std::string output;
  std::array<char, 256> buffer{};
  for (ssize_t got; (got = ::read(fds[0], buffer.data(), buffer.size())) > 0;) {
    output.append(buffer.data(), static_cast<size_t>(got));
  }
  ::close(fds[0]);
  return {wait_child(pid), output};
}

ChildSetup shell(const std::string& line) {
  ChildSetup setup;
  setup.program = "/bin/sh";
  setup.argv = {"sh", "-c", line};
  return setup;
}

TEST(ChildProcess, ReportsTheExitCodeOrTheSignal) {
  EXPECT_EQ(run_captured(shell("exit 3")).first, 3);
  EXPECT_EQ(run_captured(shell("echo out; echo err >&2")),
            std::make_pair(0, std::string("out\nerr\n")));
  EXPECT_EQ(run_captured(shell("kill -KILL $$")).first, 128 + SIGKILL);
  EXPECT_EQ(exit_code_of(0), 0);
}

TEST(ChildProcess, AProgramThatCannotBeExecutedExits127NamingIt) {
  ChildSetup missing;
  missing.program = "/nonexistent/sextant-no-such-program";
  const auto [code, output] = run_captured(missing);
  EXPECT_EQ(code, 127);
  EXPECT_EQ(output, "cannot execute /nonexistent/sextant-no-such-program\n");
  ChildSetup unnamed;
  unnamed.program = "sextant-no-such-program-on-path";
  EXPECT_EQ(run_captured(unnamed).first, 127);
}

TEST(ChildProcess, ANameWithoutSlashIsLookedUpOnPath) {
  ChildSetup setup;
  setup.program = "sh";  // /bin/sh or /usr/bin/sh, found through PATH
  setup.argv = {"sh", "-c", "echo $0 found"};
  EXPECT_EQ(run_captured(setup), std::make_pair(0, std::string("sh found\n")));
}

TEST(ChildProcess, OutputIntoAFileStdinFromDevNullAndTheUmask) {
  const auto dir = test_dir();
  ChildSetup setup = shell("echo out; echo err >&2; cat; touch created");
  setup.output_file = (dir / "log").string();
  setup.null_stdin = true;  // `cat` reads end-of-file at once instead of the test's stdin
  setup.umask = 077;
  const std::string cwd = std::filesystem::current_path().string();
  std::filesystem::current_path(dir);
  const int code = wait_child(start_child(setup));
  std::filesystem::current_path(cwd);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(slurp(dir / "log"), "out\nerr\n");
  struct stat created {};
  ASSERT_EQ(::stat((dir / "created").c_str(), &created), 0);
  EXPECT_EQ(created.st_mode & 0777, 0600u);  // 0666 less the child's umask 077
  std::filesystem::remove_all(dir);
}

TEST(ChildProcess, ItsOwnProcessGroupAndOneKeptDescriptor) {
  int kept[2], dropped[2];
  ASSERT_EQ(::pipe2(kept, O_CLOEXEC), 0);
  ASSERT_EQ(::pipe2(dropped, O_CLOEXEC), 0);
  // The child prints its pid and process group (fields 1 and 5 of /proc/self/stat: a command
  // name without spaces) and which of the two write ends it still holds.
  ChildSetup setup = shell(
      "read -r pid comm state ppid pgrp rest < /proc/self/stat;"
      " echo $pid $pgrp; for fd in " +
      std::to_string(kept[1]) + " " + std::to_string(dropped[1]) +
      "; do [ -e /proc/self/fd/$fd ] && echo open $fd; done; exit 0");
  setup.own_process_group = true;
  setup.inherit_fd = kept[1];
  const auto [code, output] = run_captured(setup);
  EXPECT_EQ(code, 0);
  // sh reads /proc/self/stat through `read`, a builtin: pid and group are the shell's.
  std::istringstream words(output);
  long pid = 0, group = 0;
  words >> pid >> group;
  EXPECT_GT(pid, 0) << output;
  EXPECT_EQ(group, pid) << output;
  EXPECT_NE(output.find("open " + std::to_string(kept[1])), std::string::npos) << output;
  EXPECT_EQ(output.find("open " + std::to_string(dropped[1])), std::string::npos) << output;
  EXPECT_EQ(::getpgrp(), ::getpgid(0));  // ours unchanged
  for (int fd : {kept[0], kept[1], dropped[0], dropped[1]}) ::close(fd);

  const auto [plain_code, plain] =
      run_captured(shell("read -r pid comm state ppid pgrp rest < /proc/self/stat; echo $pgrp"));
  EXPECT_EQ(plain_code, 0);
  EXPECT_EQ(std::stol(plain), static_cast<long>(::getpgrp())) << "without: the parent's group";
}

TEST(ChildProcess, DiesWithItsParent) {
  // A middle process (forked here) starts a long sleep that dies with its parent, reports the
  // sleep's pid on a pipe and exits; the sleep then receives SIGTERM and ends.
  int fds[2];
  ASSERT_EQ(::pipe2(fds, O_CLOEXEC), 0);
  const pid_t middle = ::fork();
  ASSERT_GE(middle, 0);
  if (middle == 0) {
    ChildSetup setup;
    setup.program = "/bin/sleep";
    setup.argv = {"sleep", "600"};
    setup.die_with_parent = true;
    setup.default_signals = true;
    const pid_t sleeper = start_child(setup);
    (void)!::write(fds[1], &sleeper, sizeof sleeper);
    ::_exit(0);
  }
  ::close(fds[1]);
  pid_t sleeper = -1;
  ASSERT_EQ(::read(fds[0], &sleeper, sizeof sleeper), static_cast<ssize_t>(sizeof sleeper));
  ::close(fds[0]);
  EXPECT_EQ(wait_child(middle), 0);
  // The sleep is reparented (to init or a subreaper) and ends by the parent-death signal;
  // wait on that condition: its /proc entry going, or turning into a zombie.
  auto alive = [&] {
    const std::string stat = slurp("/proc/" + std::to_string(sleeper) + "/stat");
    return !stat.empty() && stat.find(") Z") == std::string::npos;
  };
  for (int i = 0; i < 3000 && alive(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const bool survived = alive();
  if (survived) ::kill(sleeper, SIGKILL);  // our own grandchild, by its pid
  EXPECT_FALSE(survived) << "the child outlived its parent";
}

}  // namespace
}  // namespace sextant::app
