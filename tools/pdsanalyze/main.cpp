// pdsanalyze: see cli.h and man/pdsanalyze.1.
#include "cli.h"
#include "interrupt.h"

int main(int argc, char** argv) {
  pdsgen::cli::watch_interrupts("pdsanalyze");  // first: before anything can start a thread
  return pdsgen::analyze::cli_main(argc, argv);
}
