// A single redrawn progress line.
#include "progress.h"

#include <ostream>

#include "interrupt.h"

namespace pdsgen::cli {
namespace {
constexpr const char* kEraseLine = "\r\033[K";
constexpr std::size_t kBarWidth = 24;
}  // namespace

void Progress::status(const std::string& text) {
  if (!enabled_ || interrupted()) return;
  err_ << kEraseLine << "pdsgen: " << text << std::flush;
  note_progress_line(drawn_ = true);
}

void Progress::step(std::size_t done, std::size_t total, const std::string& label) {
  if (!enabled_ || total == 0 || interrupted()) return;
  const std::size_t filled = done * kBarWidth / total;
  err_ << kEraseLine << "pdsgen: [" << std::string(filled, '#')
       << std::string(kBarWidth - filled, ' ') << "] " << done << "/" << total << " " << label
       << std::flush;
  note_progress_line(drawn_ = true);
}

void Progress::clear() {
  if (!drawn_) return;
  err_ << kEraseLine << std::flush;
  note_progress_line(drawn_ = false);
}

}  // namespace pdsgen::cli
