#pragma once
// For the harnesses whose parser opens a file by path: the input as an anonymous
// in-memory file (memfd), opened again through /proc/self/fd/N. Closes on scope exit.
// FdLeakCheck: a descriptor the parser left open (LeakSanitizer does not see one: glibc
// keeps every open FILE on its own list) is a finding too.
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <string>

namespace att::fuzz {

class MemFile {
 public:
  MemFile(const std::uint8_t* data, std::size_t size, const char* name) : fd_(::memfd_create(name, MFD_CLOEXEC)) {
    for (std::size_t at = 0; fd_ >= 0 && at < size;) {
      const ssize_t n = ::write(fd_, data + at, size - at);
      if (n <= 0) break;
      at += static_cast<std::size_t>(n);
    }
  }
  ~MemFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;
  bool ok() const { return fd_ >= 0; }
  std::string path() const { return "/proc/self/fd/" + std::to_string(fd_); }

 private:
  int fd_;
};

/// Notes the lowest free descriptor and which of the 16 from there are open when made
/// (the process may have inherited some); leaked() says whether one more of them is open
/// now. Descriptors are handed out lowest first, so whatever an input opened (fewer than
/// 16) and did not close is among them.
class FdLeakCheck {
 public:
  FdLeakCheck() {
    low_ = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (low_ >= 0) ::close(low_);
    open_ = open_now();
  }
  bool leaked() const { return (open_now() & ~open_) != 0; }

 private:
  unsigned open_now() const {
    unsigned m = 0;
    for (int i = 0; low_ >= 0 && i < 16; ++i) {
      if (::fcntl(low_ + i, F_GETFD) != -1) m |= 1u << i;
    }
    return m;
  }
  int low_;
  unsigned open_ = 0;
};

}  // namespace att::fuzz
