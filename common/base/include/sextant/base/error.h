#pragma once
// The three kinds of error (docs/architecture.md, "Conventions"): bad input (InputError, exit 2), programmer errors
// (SEXTANT_DEMAND, abort), and non-convergence (a result, never an exception).

#include <stdexcept>
#include <string>

namespace sextant {

/// Bad user input (files, CLI, DDS samples). The message names the file, the field and the
/// value; the CLI turns it into exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] void demand_failed(const char* condition, const char* file, int line);

}  // namespace sextant

/// Programmer error: a broken precondition inside the library, never user input.
#define SEXTANT_DEMAND(condition) \
  ((condition) ? (void)0 : ::sextant::demand_failed(#condition, __FILE__, __LINE__))
