// pdsgen's entry point: parse the arguments into Options, then run them.
#include <unistd.h>

#include <iostream>

#include "interrupt.h"
#include "options.h"
#include "run.h"

int main(int argc, char** argv) {
  using namespace pdsgen::cli;
  watch_interrupts("pdsgen");  // first: before anything can start a thread
  const ParseOutcome parsed = parse_options({argv + 1, argv + argc}, std::cout, std::cerr);
  if (!parsed.options) return static_cast<int>(parsed.exit);
  Console console{std::cout, std::cerr, isatty(STDERR_FILENO) == 1};
  return static_cast<int>(run(*parsed.options, console));
}
