// A byte sink for the point-list writers: a buffered FILE* that turns every failure (open, write,
// flush, close) into a pdsgen::Error(io) naming the destination, so no writer can forget a check.
// The destination is a staged temporary, or standard output (`-o -`).
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace pdsgen::io::detail {

class FileWriter {
 public:
  // `path` is the file to write, a temporary from StagedFiles::stage() (opened with
  // open_temporary(), never created here); `destination` names it in messages.
  FileWriter(const std::string& path, const std::string& destination);
  // Standard output, through a duplicate of descriptor 1 (closing it leaves stdout open).
  struct StandardOutput {};
  explicit FileWriter(StandardOutput);
  FileWriter(const FileWriter&) = delete;
  FileWriter& operator=(const FileWriter&) = delete;
  ~FileWriter();

  void write(std::string_view bytes);
  void write(const void* data, std::size_t size);
  // Flushes and closes; throws if anything written so far did not reach the file.
  void close();

 private:
  void open(int fd, const char* failure);
  [[noreturn]] void fail(const char* what);
  std::FILE* file_ = nullptr;
  std::string destination_;  // for messages: "'a.csv'" or "standard output"
};

}  // namespace pdsgen::io::detail
