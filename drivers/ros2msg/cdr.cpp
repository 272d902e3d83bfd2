#include "drivers/ros2msg/cdr.hpp"

#include <bit>

namespace att::cdr {

static_assert(std::endian::native == std::endian::little, "the CDR code assumes a little-endian host");

void Reader::fail(const std::string& what) const {
  throw Error("cdr: " + what + " at byte " + std::to_string(off_) + (field[0] ? std::string(" (field ") + field + ")" : ""));
}

void Reader::begin() {
  field = "encapsulation";
  if (size_ < 4) fail("short input: " + std::to_string(size_) + " bytes, no 4-byte encapsulation header");
  if (p_[0] != 0x00 || p_[1] != 0x01) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "%02x %02x", p_[0], p_[1]);
    std::string kind = (p_[0] == 0 && p_[1] == 0) ? "big-endian CDR" : (p_[0] == 0 && p_[1] >= 0x06 && p_[1] <= 0x0b) ? "XCDR2" : "unknown";
    fail(std::string("encapsulation ") + hex + " (" + kind + ") is not plain little-endian CDR 00 01");
  }
  off_ = 4;
  origin_ = 4;
  field = "";
}

void Reader::end() {
  field = "";
  if (size_ - off_ > 3) fail(std::to_string(size_ - off_) + " unread bytes after the message (a different type?)");
}

void Reader::get(std::string& s) {
  uint32_t n = 0;
  get(n);
  if (n == 0) {
    s.clear();
    return;
  }
  if (n > size_ - off_) fail("string length " + std::to_string(n) + " exceeds the " + std::to_string(size_ - off_) + " bytes left");
  if (p_[off_ + n - 1] != 0) fail("string of length " + std::to_string(n) + " is not NUL-terminated");
  s.assign(reinterpret_cast<const char*>(p_ + off_), n - 1);
  off_ += n;
}

uint32_t Reader::get_count(size_t min_element_bytes) {
  uint32_t n = 0;
  get(n);
  size_t left = size_ - off_;
  if (min_element_bytes > 0 && n > left / min_element_bytes)
    fail("sequence of " + std::to_string(n) + " elements (at least " + std::to_string(min_element_bytes) +
         " bytes each) exceeds the " + std::to_string(left) + " bytes left");
  return n;
}

}  // namespace att::cdr
