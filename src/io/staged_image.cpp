// OpenImageIO output through a checked descriptor proxy (staged_image.h).
#include "pdsgen/io/staged_image.h"

#include <OpenImageIO/filesystem.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <mutex>

#include "pdsgen/error.h"
#include "pdsgen/io/temporary_files.h"

namespace pdsgen::io {
namespace {

// An OpenImageIO output proxy on a file descriptor that remembers the first failure. OIIO keeps
// the position in m_pos; pwrite() may be called from several threads (the proxy contract), so
// the error and the size are guarded.
class CheckedOutput final : public OIIO::Filesystem::IOProxy {
 public:
  CheckedOutput(int fd, const std::string& name) : IOProxy(name, Write), fd_(fd) {}
  ~CheckedOutput() override { close(); }
  CheckedOutput(const CheckedOutput&) = delete;
  CheckedOutput& operator=(const CheckedOutput&) = delete;

  const char* proxytype() const override { return "pdsgen checked file"; }

  void close() override {
    if (fd_ >= 0 && ::close(fd_) != 0) record(errno);
    fd_ = -1;
    m_mode = Closed;
  }

  size_t write(const void* buf, size_t size) override {
    const size_t done = pwrite(buf, size, m_pos);
    m_pos += static_cast<int64_t>(done);
    return done;
  }

  size_t pwrite(const void* buf, size_t size, int64_t offset) override {
    const char* bytes = static_cast<const char*>(buf);
    size_t done = 0;
    while (done < size) {
      const ssize_t n = ::pwrite(fd_, bytes + done, size - done, offset + done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        record(n < 0 ? errno : EIO);
        break;
      }
      done += static_cast<size_t>(n);
    }
    const std::lock_guard<std::mutex> guard(mutex_);
    end_ = std::max(end_, static_cast<size_t>(offset) + done);
    return done;
  }

  size_t read(void* buf, size_t size) override {
    const size_t done = pread(buf, size, m_pos);
    m_pos += static_cast<int64_t>(done);
    return done;
  }

  size_t pread(void* buf, size_t size, int64_t offset) override {
    ssize_t n;
    do {
      n = ::pread(fd_, buf, size, offset);
    } while (n < 0 && errno == EINTR);
    return n < 0 ? 0 : static_cast<size_t>(n);
  }

  size_t size() const override {
    const std::lock_guard<std::mutex> guard(mutex_);
    return end_;
  }

  // 0 when every write and the close succeeded.
  int failure() const {
    const std::lock_guard<std::mutex> guard(mutex_);
    return errno_;
  }

 private:
  void record(int error) {
    const std::lock_guard<std::mutex> guard(mutex_);
    if (errno_ == 0) errno_ = error;
  }

  int fd_;
  mutable std::mutex mutex_;
  size_t end_ = 0;
  int errno_ = 0;
};

}  // namespace

void write_staged_image(OIIO::ImageOutput& out, const std::string& temporary,
                        const std::string& destination, const OIIO::ImageSpec& spec,
                        OIIO::TypeDesc pixel_type, const void* pixels) {
  const auto fail = [&](const std::string& why) {
    throw Error(ErrorCode::io, "output", "cannot write '" + destination + "': " + why);
  };
  if (!out.supports("ioproxy")) {
    fail(std::string("OpenImageIO's ") + out.format_name() + " writer cannot write to a proxy");
  }
  const int fd = open_temporary(temporary);
  if (fd < 0) fail(std::strerror(errno));
  CheckedOutput proxy(fd, temporary);
  // The proxy outlives the writer's use of it: close() below, or the destructor on a throw.
  bool ok =
      out.set_ioproxy(&proxy) && out.open(temporary, spec) && out.write_image(pixel_type, pixels);
  ok = out.close() && ok;
  proxy.close();
  // The proxy's errno first: it names the cause ("File too large") where OpenImageIO's PNG
  // writer returns success and keeps only "Write error at position ..." lines. has_error() is
  // no test of success: the TIFF writer of 2.4 leaves "failed TIFFWriteCustomDirectory() of the
  // Exif data" after every good write.
  if (proxy.failure() != 0) fail(std::strerror(proxy.failure()));
  if (!ok) {
    const std::string message = out.geterror();
    fail(message.empty() ? "OpenImageIO reported a failure" : message);
  }
}

}  // namespace pdsgen::io
