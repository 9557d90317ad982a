// pdsgen's entry point: parse the arguments into Options, then run them. What the run prints
// for standard output is collected and written at the end, checked: a summary that does not
// reach stdout fails the run.
#include <unistd.h>

#include <iostream>
#include <sstream>

#include "interrupt.h"
#include "options.h"
#include "pdsgen/io/standard_output.h"
#include "run.h"

int main(int argc, char** argv) {
  using namespace pdsgen::cli;
  pdsgen::io::prepare_standard_streams();
  watch_interrupts("pdsgen");  // before anything can start a thread
  std::ostringstream out;
  const ParseOutcome parsed = parse_options({argv + 1, argv + argc}, out, std::cerr);
  ExitCode status = parsed.exit;
  if (parsed.options) {
    Console console{out, std::cerr, isatty(STDERR_FILENO) == 1};
    status = run(*parsed.options, console);
  }
  return pdsgen::io::finish_standard_output(out.str(), static_cast<int>(status), std::cerr,
                                            "pdsgen: error: ");
}
