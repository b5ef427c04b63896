#include "sextant/app/main.h"

#include <CLI/CLI.hpp>

#include <execinfo.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <atomic>
#include <exception>
#include <iostream>

#include "sextant/base/error.h"

namespace sextant::app {

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

#if defined(__SANITIZE_ADDRESS__)
#define SEXTANT_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SEXTANT_ASAN 1
#endif
#endif

#ifndef SEXTANT_ASAN  // AddressSanitizer's own handler reports better
/// A fatal signal (a crash here or in the middleware) prints the signal and the stack to
/// stderr, then ends the process by the same signal, so that its parent still sees it as
/// killed by it. Only async-signal-safe calls (write, backtrace_symbols_fd; backtrace is
/// primed before the first signal so that it does not allocate in the handler).
const char* fatal_signal_name(int signal) {  // strsignal may allocate: not in a handler
  switch (signal) {
    case SIGSEGV: return "Segmentation fault";
    case SIGBUS: return "Bus error";
    case SIGFPE: return "Floating point exception";
    case SIGILL: return "Illegal instruction";
    case SIGABRT: return "Aborted";
    default: return "fatal signal";
  }
}

/// outputs_complete(): the exit code a fatal signal turns into; -1 before.
std::atomic<int> g_earned_exit{-1};
const char* g_program = "sextant";  // for the line of a fatal signal after outputs_complete()

void on_fatal_signal(int signal) {
  const char* name = fatal_signal_name(signal);
  const int earned = g_earned_exit.load();
  if (earned >= 0) {
    // The run's record is already complete: end as the run earned, and say what happened.
    const char* parts[] = {"\n", g_program, ": ended by ", name,
                           " after its outputs were complete (inside the middleware while "
                           "leaving the domain; docs/reliability.md); exit code as earned\n"};
    for (const char* part : parts) (void)!::write(STDERR_FILENO, part, std::strlen(part));
    ::_exit(earned);
  }
  const char prefix[] = "\nfatal signal: ";
  (void)!::write(STDERR_FILENO, prefix, sizeof prefix - 1);
  (void)!::write(STDERR_FILENO, name, std::strlen(name));
  const char suffix[] = "; stack:\n";
  (void)!::write(STDERR_FILENO, suffix, sizeof suffix - 1);
  void* frames[64];
  const int depth = ::backtrace(frames, 64);
  ::backtrace_symbols_fd(frames, depth, STDERR_FILENO);
  std::signal(signal, SIG_DFL);
  ::raise(signal);
}
#endif

void report_fatal_signals() {
#ifndef SEXTANT_ASAN
  void* prime[1];
  (void)::backtrace(prime, 1);  // loads libgcc now, not inside the handler
  for (int signal : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) {
    struct sigaction action {};
    action.sa_handler = on_fatal_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND | SA_NODEFER;
    ::sigaction(signal, &action, nullptr);
  }
#endif
}

}  // namespace

void outputs_complete(int exit_code) {
#ifndef SEXTANT_ASAN
  g_earned_exit = exit_code;
#else
  (void)exit_code;
#endif
}

const char* version() { return SEXTANT_VERSION; }

int run(CLI::App& cli, int argc, char** argv, const std::function<int()>& body) {
  const std::string program = cli.get_name().empty() ? "sextant" : cli.get_name();
  if (cli.get_version_ptr() == nullptr) {
    cli.set_version_flag("--version", program + " " + version());
  }
#ifndef SEXTANT_ASAN
  static std::string named;  // lives as long as the process: the handler reads it
  named = program;
  g_program = named.c_str();
#endif
  report_fatal_signals();
  try {
    cli.parse(argc, argv);  // a sub-command's callback runs in here
    return body();
  } catch (const CLI::ParseError& e) {
    return cli.exit(e) == 0 ? kExitDone : kExitBadInput;  // CLI11 printed what was wrong
  } catch (const InputError& e) {
    std::cerr << program << ": error: " << e.what() << std::endl;
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << program << ": failed: " << e.what() << std::endl;
    return kExitFailed;
  }
}

const std::atomic<bool>& stop_on_signals() {
  static const bool installed = [] {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    return true;
  }();
  (void)installed;
  return g_stop;
}

}  // namespace sextant::app
