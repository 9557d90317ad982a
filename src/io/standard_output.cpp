// Checked writes to standard output (pdsgen/io/standard_output.h).
#include "pdsgen/io/standard_output.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>

#include <ostream>

#include "file_writer.h"
#include "pdsgen/error.h"

namespace pdsgen::io {

void prepare_standard_streams() {
  for (const int fd : {STDIN_FILENO, STDOUT_FILENO, STDERR_FILENO}) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    // open() returns the lowest free descriptor: `fd` itself, as the lower ones are open.
    const int placeholder = ::open("/dev/null", fd == STDIN_FILENO ? O_WRONLY : O_RDONLY);
    if (placeholder >= 0 && placeholder != fd) ::close(placeholder);
  }
  std::signal(SIGPIPE, SIG_IGN);
}

void write_standard_output(std::string_view text) {
  detail::FileWriter out{detail::FileWriter::StandardOutput{}};
  out.write(text);
  out.close();
}

int finish_standard_output(std::string_view text, int status, std::ostream& err,
                           std::string_view prefix) {
  if (text.empty()) return status;  // nothing to check: a closed stdout is fine then
  try {
    write_standard_output(text);
    return status;
  } catch (const Error& e) {
    err << prefix << e.what() << '\n';
    return 1;
  }
}

}  // namespace pdsgen::io
