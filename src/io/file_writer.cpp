// Checked, buffered file output for the point-list formats.
#include "file_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "pdsgen/error.h"
#include "pdsgen/io/temporary_files.h"

namespace pdsgen::io::detail {

FileWriter::FileWriter(const std::string& path, const std::string& destination)
    : destination_("'" + destination + "'") {
  // Opened without creating: an interrupt that removed the temporary cannot be undone here.
  open(open_temporary(path), "cannot open");
}

FileWriter::FileWriter(StandardOutput) : destination_("standard output") {
  // Closed, or the read-only placeholder of a closed one (prepare_standard_streams()): EBADF, a
  // write error like any other (fdopen would say EINVAL).
  const int flags = ::fcntl(STDOUT_FILENO, F_GETFL);
  if (flags != -1 && (flags & O_ACCMODE) == O_RDONLY) errno = EBADF;
  const bool writable = flags != -1 && (flags & O_ACCMODE) != O_RDONLY;
  open(writable ? ::fcntl(STDOUT_FILENO, F_DUPFD_CLOEXEC, 0) : -1, "cannot write");
}

void FileWriter::open(int fd, const char* failure) {
  if (fd < 0) fail(failure);
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    const int saved = errno;
    ::close(fd);
    errno = saved;
    fail(failure);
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
              std::string(what) + " " + destination_ + ": " + std::strerror(errno));
}

}  // namespace pdsgen::io::detail
