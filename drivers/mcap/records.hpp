#pragma once
// Internal to drivers/mcap: MCAP opcodes, a record builder and a bounded record parser.
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "drivers/mcap/mcap.hpp"

namespace att::mcap::detail {

inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
enum Op : uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kAttachment = 0x09, kAttachmentIndex = 0x0A,
  kStatistics = 0x0B, kMetadata = 0x0C, kMetadataIndex = 0x0D, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};
const char* op_name(uint8_t op);

/// Little-endian record content.
struct Builder {
  std::vector<uint8_t> b;
  template <class T> void num(T v) {
    uint8_t x[sizeof(T)];
    std::memcpy(x, &v, sizeof(T));
    b.insert(b.end(), x, x + sizeof(T));
  }
  void str(std::string_view s) {
    num<uint32_t>(static_cast<uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  }
  void bytes32(std::span<const uint8_t> d) {
    num<uint32_t>(static_cast<uint32_t>(d.size()));
    b.insert(b.end(), d.begin(), d.end());
  }
  void raw(std::span<const uint8_t> d) { b.insert(b.end(), d.begin(), d.end()); }
  void kv(const KeyValues& m) {
    Builder inner;
    for (const auto& [k, v] : m) {
      inner.str(k);
      inner.str(v);
    }
    bytes32(inner.b);
  }
  /// Wraps content as opcode + uint64 length + content, appended to out.
  static void record(std::vector<uint8_t>& out, uint8_t op, const std::vector<uint8_t>& content) {
    out.push_back(op);
    uint64_t n = content.size();
    uint8_t x[8];
    std::memcpy(x, &n, 8);
    out.insert(out.end(), x, x + 8);
    out.insert(out.end(), content.begin(), content.end());
  }
};

/// Reads record content; every length is checked against what is left of the record.
class Parser {
 public:
  Parser(std::span<const uint8_t> d, const char* what, uint64_t file_offset)
      : d_(d), what_(what), base_(file_offset) {}
  template <class T> T num() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, d_.data() + off_, sizeof(T));
    off_ += sizeof(T);
    return v;
  }
  std::string str() {
    uint32_t n = num<uint32_t>();
    need(n);
    std::string s(reinterpret_cast<const char*>(d_.data() + off_), n);
    off_ += n;
    return s;
  }
  std::span<const uint8_t> bytes(uint64_t n) {
    need(n);
    auto s = d_.subspan(off_, n);
    off_ += n;
    return s;
  }
  std::span<const uint8_t> bytes32() { return bytes(num<uint32_t>()); }
  std::span<const uint8_t> rest() { return bytes(d_.size() - off_); }
  KeyValues kv() {
    Parser in(bytes32(), what_, base_ + off_);
    KeyValues m;
    while (!in.done()) {
      std::string k = in.str();
      m[k] = in.str();
    }
    return m;
  }
  bool done() const { return off_ == d_.size(); }
  [[noreturn]] void fail(const std::string& why) const {
    throw Error(std::string("mcap: ") + what_ + " record at byte " + std::to_string(base_) + ": " + why);
  }

 private:
  void need(uint64_t n) const {
    if (n > d_.size() - off_)
      fail("field needs " + std::to_string(n) + " bytes, " + std::to_string(d_.size() - off_) + " left in the record");
  }
  std::span<const uint8_t> d_;
  const char* what_;
  uint64_t base_;
  size_t off_ = 0;
};

/// Compresses one chunk at a time with "lz4" (frame) or "zstd", streaming: the writer
/// adds the chunk's records in pieces while they are still in the CPU's cache (a 4 MiB
/// chunk compressed in one call at its end is read back from memory), and gets the
/// compressed bytes at the end. The zstd / lz4 context and the output buffer are reused
/// from chunk to chunk. Throws Error for another name (and for "": nothing to compress).
class Compressor {
 public:
  /// checksum: the codec's own content checksum in each frame (zstd XXH64, lz4 XXH32)
  Compressor(std::string compression, int zstd_level, bool checksum = false);
  ~Compressor();
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;
  /// Starts a chunk (what the last one produced is dropped).
  void begin();
  void add(std::span<const uint8_t> in);
  /// Ends the chunk: its compressed bytes, valid until the next begin().
  std::span<const uint8_t> finish();

 private:
  void room(size_t n);
  std::string c_;
  int level_;
  bool checksum_;
  void* zstd_ = nullptr;  // ZSTD_CCtx
  void* lz4_ = nullptr;   // LZ4F_cctx
  bool started_ = false;
  std::vector<uint8_t> out_;
  size_t n_ = 0;  // bytes of out_ in use
};
/// Decompresses into exactly `size` bytes (in scratch, which only grows, so a reused one
/// costs no allocation; for "": `in` itself); throws Error on failure or a size mismatch.
std::span<const uint8_t> decompress(const std::string& compression, std::span<const uint8_t> in, uint64_t size,
                                    std::vector<uint8_t>& scratch);

}  // namespace att::mcap::detail
