// Checked, buffered file output for the point-list formats.
#include "file_writer.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "pdsgen/error.h"
#include "pdsgen/io/temporary_files.h"

namespace pdsgen::io::detail {

FileWriter::FileWriter(const std::string& path, std::string destination)
    : destination_(std::move(destination)) {
  // Opened without creating: an interrupt that removed the temporary cannot be undone here.
  const int fd = open_temporary(path);
  if (fd < 0) fail("cannot open");
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    const int saved = errno;
    ::close(fd);
    errno = saved;
    fail("cannot open");
  }
}

FileWriter::~FileWriter() {
  if (file_) std::fclose(file_);
}

void FileWriter::write(std::string_view bytes) {
  write(bytes.data(), bytes.size());
}

void FileWriter::write(const void* data, std::size_t size) {
  if (size > 0 && std::fwrite(data, 1, size, file_) != size) fail("cannot write");
}

void FileWriter::close() {
  std::FILE* file = file_;
  file_ = nullptr;
  const bool flushed = std::fflush(file) == 0;
  const int saved = errno;
  if (std::fclose(file) != 0 || !flushed) {
    if (!flushed) errno = saved;
    fail("cannot write");
  }
}

void FileWriter::fail(const char* what) {
  throw Error(ErrorCode::io, "output",
              std::string(what) + " '" + destination_ + "': " + std::strerror(errno));
}

}  // namespace pdsgen::io::detail
