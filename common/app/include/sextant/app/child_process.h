#pragma once
// Starting a child process: the one fork/exec of every Sextant program that starts another
// (the launcher's world and agents, openssl for the credentials of a secure run). Between fork
// and exec the child makes only async-signal-safe calls, so a multi-threaded parent (Fast DDS
// runs threads of its own) may start children at any time; everything the child needs is
// prepared before the fork.

#include <sys/types.h>

#include <string>
#include <vector>

namespace sextant::app {

/// What a child gets between fork and exec. The defaults start `program` as a plain child:
/// same process group, descriptors, signal mask and scheduling as the parent's.
struct ChildSetup {
  /// The program: a path (executed as it is), or a name without '/' looked up on PATH.
  std::string program;
  /// Its argv, argv[0] included; empty: {program}.
  std::vector<std::string> argv;
  /// Its own process group (a terminal's Ctrl-C then reaches the parent only, which stops its
  /// children in order). Set from both sides of the fork, so no race with a kill by group.
  bool own_process_group = false;
  /// SIGTERM to the child when the parent dies (PR_SET_PDEATHSIG), even by SIGKILL; a child
  /// whose parent died before that took effect exits 127 at once.
  bool die_with_parent = false;
  /// An empty signal mask and SIGINT / SIGTERM at their defaults, as a new process has them
  /// (the parent may block or catch them).
  bool default_signals = false;
  /// stdin from /dev/null instead of the parent's.
  bool null_stdin = false;
  /// stdout and stderr: >= 0 onto this descriptor (say a pipe's write end; the parent closes
  /// its own copy), else into `output_file` when not empty (created or truncated, 0644, opened
  /// by the child), else the parent's.
  int output_fd = -1;
  std::string output_file;
  /// A descriptor of the parent's that stays open across exec (every other one of Sextant's is
  /// close-on-exec); -1: none.
  int inherit_fd = -1;
  /// The child's umask (e.g. 077: the files it creates are its owner's only); -1: inherited.
  int umask = -1;
  /// The child's scheduling policy (SCHED_BATCH, SCHED_RR, ...) and priority; -1: inherited.
  /// A policy the child may not take leaves it as it was (check first where that matters).
  int sched_policy = -1;
  int sched_priority = 0;
};

/// Forks and executes `setup.program`; returns the child's pid. Throws std::runtime_error
/// naming the program when fork fails. A program that cannot be executed writes one line
/// naming it to its stderr and exits 127, as a shell's child would.
pid_t start_child(const ChildSetup& setup);

/// Waits for the child `pid` to end (through EINTR); its exit code, or 128 + the signal that
/// ended it.
int wait_child(pid_t pid);

/// A wait status (waitpid's) as wait_child() reports it: the exit code, or 128 + signal.
int exit_code_of(int wait_status);

}  // namespace sextant::app
