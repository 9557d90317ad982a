// pdsanalyze: see cli.h and man/pdsanalyze.1.
#include "cli.h"
#include "interrupt.h"
#include "pdsgen/io/standard_output.h"

int main(int argc, char** argv) {
  pdsgen::io::prepare_standard_streams();
  pdsgen::cli::watch_interrupts("pdsanalyze");  // before anything can start a thread
  return pdsgen::analyze::cli_main(argc, argv);
}
