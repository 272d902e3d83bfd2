#pragma once
// Plain CDR (OMG XCDR1, little-endian) as ROS 2 puts it on the wire and in MCAP/rosbag2.
//
// Wire format (what encode() writes and decode() accepts):
//  * a 4-byte encapsulation header 00 01 00 00 (CDR_LE; options bytes 2-3 are ignored on
//    read); big-endian CDR (00 00) and XCDR2 kinds are rejected;
//  * every primitive is aligned to its own size (1, 2, 4, 8: float64 and int64 too),
//    measured from the first byte AFTER the encapsulation header, padding bytes are zero;
//  * bool is one byte (0/1; any non-zero byte decodes as true);
//  * string: uint32 length including the terminating NUL, the bytes, the NUL
//    (a length of 0 is read as an empty string, as some writers emit it);
//  * unbounded sequence T[]: uint32 element count, then the elements, each aligned as T;
//    an empty sequence is just the count (no padding after it);
//  * fixed array T[N]: the N elements, no count;
//  * nested messages: their fields in order, no padding of their own.
// Reading is bounded: every count and length is checked against the bytes left BEFORE
// anything is allocated, and every failure throws cdr::Error naming the field and offset.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace att::cdr {

/// Malformed CDR input: short, bad encapsulation, a length past the end, trailing bytes.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Appends CDR to a byte vector. begin() writes the encapsulation header.
class Writer {
 public:
  explicit Writer(std::vector<uint8_t>& out) : out_(out) {}
  void begin() {
    out_.clear();
    out_.insert(out_.end(), {0x00, 0x01, 0x00, 0x00});
    origin_ = out_.size();
  }
  void align(size_t n) {
    size_t pos = out_.size() - origin_;
    size_t pad = (n - pos % n) % n;
    out_.insert(out_.end(), pad, 0);
  }
  template <class T>
    requires std::is_arithmetic_v<T>
  void put(T v) {
    if constexpr (std::is_same_v<T, bool>) {
      out_.push_back(v ? 1 : 0);
    } else {
      align(sizeof(T));
      uint8_t b[sizeof(T)];
      std::memcpy(b, &v, sizeof(T));  // little-endian host (checked in cdr.cpp)
      out_.insert(out_.end(), b, b + sizeof(T));
    }
  }
  void put(const std::string& s) {
    put(static_cast<uint32_t>(s.size() + 1));
    out_.insert(out_.end(), s.begin(), s.end());
    out_.push_back(0);
  }
  void put_bytes(const uint8_t* p, size_t n) {
    if (n) out_.insert(out_.end(), p, p + n);
  }

 private:
  std::vector<uint8_t>& out_;
  size_t origin_ = 0;
};

/// Reads CDR from a byte range; begin() checks the encapsulation header.
class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : p_(data), size_(size) {}
  void begin();
  /// Throws unless at most 3 bytes (RTPS pads payloads to 4) are left unread.
  void end();
  void align(size_t n) {
    size_t pos = off_ - origin_;
    size_t pad = (n - pos % n) % n;
    need(pad, "padding");
    off_ += pad;
  }
  template <class T>
    requires std::is_arithmetic_v<T>
  void get(T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      need(1, "bool");
      v = p_[off_++] != 0;
    } else {
      align(sizeof(T));
      need(sizeof(T), "number");
      std::memcpy(&v, p_ + off_, sizeof(T));
      off_ += sizeof(T);
    }
  }
  void get(std::string& s);
  /// Reads a sequence count and checks count * min_element_bytes fits in what is left.
  uint32_t get_count(size_t min_element_bytes);
  void get_bytes(uint8_t* dst, size_t n) {
    if (n == 0) return;  // dst may be null (an empty vector's data())
    need(n, "bytes");
    std::memcpy(dst, p_ + off_, n);
    off_ += n;
  }
  size_t remaining() const { return size_ - off_; }
  size_t offset() const { return off_; }
  /// The field being read, for error messages (set by the message visitor).
  const char* field = "";

  [[noreturn]] void fail(const std::string& what) const;

 private:
  void need(size_t n, const char* what) const {
    if (n > size_ - off_) fail(std::string("short input: ") + what + " needs " + std::to_string(n) +
                               " bytes, " + std::to_string(size_ - off_) + " left");
  }
  const uint8_t* p_;
  size_t size_;
  size_t off_ = 0;
  size_t origin_ = 0;
};

}  // namespace att::cdr
