// The core's threads: std::thread only, no I/O. run_parts() shares parts out among threads
// (the sampler's slabs); parallel_for() is the loop of the rasterizers and masks on top of it.
//
// parallel_for() splits [0, count) into contiguous parts fixed by (count, threads) alone and
// hands each part to a body that writes only its own outputs, so the result is the same for
// every thread count. Only the calling thread calls the progress callback (user code, a console
// or Python: never called concurrently). A cancellation or a body's exception stops the other
// parts at their next step and is rethrown on the calling thread once every worker has joined;
// when several parts fail, the lowest part's exception wins. A thread that cannot be started is
// not an error: its parts run on the threads that did start. Internal to the core.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "pdsgen/error.h"
#include "pdsgen/sampler.h"

namespace pdsgen::detail {

// Test hook: when >= 0, at most this many worker threads start (later starts fail as if the
// system had refused them). -1: no limit.
inline std::atomic<int> thread_start_limit{-1};

// The shared state of one parallel_for() call, seen by its bodies through Steps.
class ParallelRun {
 public:
  ParallelRun(std::size_t count, const ProgressCallback& progress)
      : count_(count), progress_(progress) {}

  // Called by a body once per unit done (a row); false when the run is stopping, and the
  // body should return at once. On the calling thread it also reports progress.
  bool step(bool on_caller) {
    const std::size_t done = done_.fetch_add(1, std::memory_order_relaxed);
    if (on_caller) report(done);
    return !stop_.load(std::memory_order_relaxed);
  }

  // Progress as a fraction of every unit, from the calling thread only; returns false (and
  // stops the others) when the callback asks to cancel.
  bool report(std::size_t done) {
    if (progress_ && !cancelled_ &&
        !progress_(static_cast<double>(done) / static_cast<double>(count_))) {
      cancelled_ = true;
      stop_.store(true, std::memory_order_relaxed);
    }
    return !cancelled_;
  }
  bool report() { return report(done_.load(std::memory_order_relaxed)); }

  std::atomic<bool>& stop_flag() { return stop_; }
  bool stopping() const { return stop_.load(std::memory_order_relaxed); }
  bool cancelled() const { return cancelled_; }

 private:
  std::size_t count_;
  const ProgressCallback& progress_;
  std::atomic<std::size_t> done_{0};
  std::atomic<bool> stop_{false};
  bool cancelled_ = false;  // the calling thread's only
};

// What a body sees: step() to call once per unit, and poll() to call as often, without
// counting a unit, in long stretches between steps. Both return false when the body should
// return at once.
struct Steps {
  ParallelRun& run;
  bool on_caller;
  bool operator()() const { return run.step(on_caller); }
  bool poll() const {
    if (on_caller) run.report();
    return !run.stopping();
  }
};

// Part i of `count` units split into `parts`: [begin, end).
inline std::pair<std::size_t, std::size_t> part_range(std::size_t count, std::size_t parts,
                                                      std::size_t i) {
  return {count * i / parts, count * (i + 1) / parts};
}

// Runs task(part, worker) for every part in [0, parts) on up to `threads` threads: the calling
// thread is worker 0 and runs part 0 (so a short job still reports progress from it), the
// others are 1, 2, ...; then each takes the next part not yet taken, so a part's output must not
// depend on which worker ran it. A task's exception sets `stop`, no further part starts (running
// tasks should watch `stop` and return), and once every worker has joined the exception of the
// lowest failed part is rethrown. While the calling thread waits for the
// others it calls wait() every few milliseconds (progress); what wait() throws sets `stop` and
// is rethrown first. A thread that cannot be started is not an error: the others take its parts.
template <typename Task, typename Wait>
void run_parts(std::size_t threads, std::size_t parts, std::atomic<bool>& stop, Task&& task,
               Wait&& wait) {
  std::vector<std::exception_ptr> failures(parts);
  std::exception_ptr wait_failure;
  std::atomic<std::size_t> next_part{1};
  const auto run_part = [&](std::size_t i, std::size_t worker) {
    try {
      task(i, worker);
    } catch (...) {
      failures[i] = std::current_exception();
      stop.store(true);
    }
  };
  const auto take_parts = [&](std::size_t worker) {
    for (std::size_t i;
         !stop.load(std::memory_order_relaxed) && (i = next_part.fetch_add(1)) < parts;) {
      run_part(i, worker);
    }
  };
  std::mutex mutex;
  std::condition_variable finished;
  std::size_t running = 0;
  std::vector<std::thread> pool;
  const std::size_t wanted = std::min(threads, parts);
  for (std::size_t worker = 1; worker < wanted; ++worker) {
    if (thread_start_limit.load() >= 0 &&
        static_cast<int>(pool.size()) >= thread_start_limit.load()) {
      break;
    }
    try {
      {
        const std::lock_guard<std::mutex> lock(mutex);
        ++running;
      }
      pool.emplace_back([&, worker] {
        take_parts(worker);
        const std::lock_guard<std::mutex> lock(mutex);
        --running;
        finished.notify_one();
      });
    } catch (const std::system_error&) {
      const std::lock_guard<std::mutex> lock(mutex);
      --running;
      break;  // fewer threads: the ones running (and this one) take the remaining parts
    }
  }
  if (parts > 0) run_part(0, 0);
  take_parts(0);
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (running > 0) {
      if (finished.wait_for(lock, std::chrono::milliseconds(2)) == std::cv_status::timeout) {
        lock.unlock();
        try {
          wait();
        } catch (...) {
          if (!wait_failure) wait_failure = std::current_exception();
          stop.store(true);
        }
        lock.lock();
      }
    }
  }
  for (std::thread& thread : pool) thread.join();
  if (wait_failure) std::rethrow_exception(wait_failure);
  for (const std::exception_ptr& failure : failures) {
    if (failure) std::rethrow_exception(failure);
  }
}

// Runs body(begin, end, steps) over the parts of [0, count) on up to `threads` threads, the
// calling one included. `steps()` must be called once per unit; when it returns false the
// body returns. With one thread this is a plain call on the calling thread. Throws
// Error(cancelled, "", cancel_message) when `progress` returns false, and whatever a body threw.
template <typename Body>
void parallel_for(int threads, std::size_t count, const ProgressCallback& progress,
                  const std::string& cancel_message, Body&& body) {
  const std::size_t parts = std::max<std::size_t>(
      1, std::min<std::size_t>(count, static_cast<std::size_t>(std::max(threads, 1))));
  ParallelRun run(count, progress);
  if (parts == 1) {
    body(std::size_t{0}, count, Steps{run, true});
  } else {
    run_parts(
        parts, parts, run.stop_flag(),
        [&](std::size_t i, std::size_t worker) {
          const auto [begin, end] = part_range(count, parts, i);
          body(begin, end, Steps{run, worker == 0});
        },
        [&] { run.report(); });
  }
  if (run.cancelled()) throw Error(ErrorCode::cancelled, "", cancel_message);
}

}  // namespace pdsgen::detail
