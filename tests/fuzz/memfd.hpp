#pragma once
// For the harnesses whose parser opens a file by path: the input as an anonymous
// in-memory file (memfd), opened again through /proc/self/fd/N. Closes on scope exit.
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

}  // namespace att::fuzz
