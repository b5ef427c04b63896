#include "sextant/app/child_process.h"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace sextant::app {

pid_t start_child(const ChildSetup& setup) {
  // Everything the child touches is made here, before the fork: after it only
  // async-signal-safe calls (no allocation, no locks another thread of ours may hold).
  const std::vector<std::string>& arguments =
      setup.argv.empty() ? std::vector<std::string>{setup.program} : setup.argv;
  std::vector<char*> argv;
  argv.reserve(arguments.size() + 1);
  for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const bool search_path = setup.program.find('/') == std::string::npos;
  const std::string cannot_execute = "cannot execute " + setup.program + "\n";
  const pid_t parent = ::getpid();

  const pid_t pid = ::fork();
  if (pid < 0) {
    throw std::runtime_error("cannot start " + setup.program +
                             ": fork failed: " + std::strerror(errno));
  }
  if (pid == 0) {
    if (setup.own_process_group) ::setpgid(0, 0);
    if (setup.die_with_parent) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(127);  // the parent died before prctl took effect
    }
    if (setup.default_signals) {
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      ::signal(SIGINT, SIG_DFL);
      ::signal(SIGTERM, SIG_DFL);
    }
    if (setup.umask >= 0) ::umask(static_cast<mode_t>(setup.umask));
    if (setup.null_stdin) {
      const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
      if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    }
    if (setup.inherit_fd >= 0) ::fcntl(setup.inherit_fd, F_SETFD, 0);  // kept across exec
    int output_fd = setup.output_fd;
    if (output_fd < 0 && !setup.output_file.empty()) {
      output_fd = ::open(setup.output_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    }
    if (output_fd >= 0) {
      ::dup2(output_fd, STDOUT_FILENO);
      ::dup2(output_fd, STDERR_FILENO);
    }
    if (setup.sched_policy >= 0) {
      sched_param param{};
      param.sched_priority = setup.sched_priority;
      ::sched_setscheduler(0, setup.sched_policy, &param);  // not permitted: stays as it was
    }
    if (search_path) {
      ::execvp(setup.program.c_str(), argv.data());
    } else {
      ::execv(setup.program.c_str(), argv.data());
    }
    (void)!::write(STDERR_FILENO, cannot_execute.data(), cannot_execute.size());
    ::_exit(127);
  }
  if (setup.own_process_group) ::setpgid(pid, pid);  // also here: no race with the child's
  return pid;
}

int exit_code_of(int wait_status) {
  return WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
}

int wait_child(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      throw std::runtime_error("waitpid(" + std::to_string(pid) +
                               ") failed: " + std::strerror(errno));
    }
  }
  return exit_code_of(status);
}

}  // namespace sextant::app
