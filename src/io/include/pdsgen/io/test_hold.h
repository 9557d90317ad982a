// A test-only hook that makes interrupt tests deterministic: instead of signalling after a sleep
// and hoping the phase is still running, a test names a point of the run in the environment and
// the run stops there until the signal ends it, so no machine is fast enough to get past it.
//
//   PDSGEN_TEST_HOLD=POINT[@N]   hold at the Nth time (default 1) the run reaches POINT
//   PDSGEN_TEST_HOLD_FILE=PATH   created (empty) once the run holds, for the test to wait on;
//                                the run goes on when the test removes it
//
// Points: "sampling", "threshold" (progress of the sampler or the threshold mask), "rasterizing"
// (per image row of a distance or cells image), "writing" (before each output file), "committing"
// (every output staged, none renamed), "analysis" (pdsanalyze, input read), "picture" (pdsanalyze,
// before each picture). Without PDSGEN_TEST_HOLD a call costs a load and a compare.
#pragma once

namespace pdsgen::io {

// Holds the calling thread when the environment names `point` (above); returns at once
// otherwise. A held run ends by a signal (the interrupt watcher then cleans up as usual), or
// goes on once the hold file is removed (a test that changes the file system meanwhile).
void test_hold(const char* point);

}  // namespace pdsgen::io
