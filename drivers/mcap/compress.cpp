#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include "drivers/mcap/records.hpp"

namespace att::mcap {

uint32_t crc32(const uint8_t* p, size_t n, uint32_t crc) {
  // zlib's CRC-32 (the same polynomial and conditioning as MCAP's), a few GB/s
  while (n > 0) {
    const uInt step = n > (1u << 30) ? (1u << 30) : static_cast<uInt>(n);
    crc = static_cast<uint32_t>(::crc32(crc, p, step));
    p += step;
    n -= step;
  }
  return crc;
}

namespace detail {

const char* op_name(uint8_t op) {
  static const char* names[] = {"invalid", "Header", "Footer", "Schema", "Channel", "Message", "Chunk",
                                "MessageIndex", "ChunkIndex", "Attachment", "AttachmentIndex", "Statistics",
                                "Metadata", "MetadataIndex", "SummaryOffset", "DataEnd"};
  return op < 16 ? names[op] : "unknown";
}

std::vector<uint8_t> compress(const std::string& c, std::span<const uint8_t> in, int zstd_level) {
  if (c.empty()) return {in.begin(), in.end()};
  if (c == "zstd") {
    std::vector<uint8_t> out(ZSTD_compressBound(in.size()));
    size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), zstd_level);
    if (ZSTD_isError(n)) throw Error(std::string("mcap: zstd compression failed: ") + ZSTD_getErrorName(n));
    out.resize(n);
    return out;
  }
  if (c == "lz4") {
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.contentSize = in.size();
    std::vector<uint8_t> out(LZ4F_compressFrameBound(in.size(), &prefs));
    size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
    if (LZ4F_isError(n)) throw Error(std::string("mcap: lz4 compression failed: ") + LZ4F_getErrorName(n));
    out.resize(n);
    return out;
  }
  throw Error("mcap: unknown compression '" + c + "' (supported: \"\", lz4, zstd)");
}

std::vector<uint8_t> decompress(const std::string& c, std::span<const uint8_t> in, uint64_t size) {
  if (c.empty()) {
    if (in.size() != size)
      throw Error("mcap: uncompressed chunk holds " + std::to_string(in.size()) + " bytes, its header says " +
                  std::to_string(size));
    return {in.begin(), in.end()};
  }
  std::vector<uint8_t> out(size);
  if (c == "zstd") {
    size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    if (ZSTD_isError(n)) throw Error(std::string("mcap: zstd chunk does not decompress: ") + ZSTD_getErrorName(n));
    if (n != size)
      throw Error("mcap: zstd chunk gives " + std::to_string(n) + " bytes, its header says " + std::to_string(size));
    return out;
  }
  if (c == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) throw Error("mcap: lz4 context");
    size_t src_left = in.size(), dst_done = 0, src_done = 0;
    size_t r = 1;
    while (r != 0 && src_done < in.size()) {
      size_t dst_n = out.size() - dst_done, src_n = src_left;
      r = LZ4F_decompress(ctx, out.data() + dst_done, &dst_n, in.data() + src_done, &src_n, nullptr);
      if (LZ4F_isError(r)) {
        LZ4F_freeDecompressionContext(ctx);
        throw Error(std::string("mcap: lz4 chunk does not decompress: ") + LZ4F_getErrorName(r));
      }
      dst_done += dst_n;
      src_done += src_n;
      src_left -= src_n;
      if (dst_n == 0 && src_n == 0) break;  // no progress: output full or input exhausted
    }
    LZ4F_freeDecompressionContext(ctx);
    if (r != 0) throw Error("mcap: lz4 chunk is cut short or inflates beyond its header's " + std::to_string(size) + " bytes");
    if (dst_done != size)
      throw Error("mcap: lz4 chunk gives " + std::to_string(dst_done) + " bytes, its header says " + std::to_string(size));
    return out;
  }
  throw Error("mcap: unknown compression '" + c + "' (supported: \"\", lz4, zstd)");
}

}  // namespace detail
}  // namespace att::mcap
