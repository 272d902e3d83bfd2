#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <memory>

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

Compressor::Compressor(std::string compression, int zstd_level, bool checksum)
    : c_(std::move(compression)), level_(zstd_level), checksum_(checksum) {
  if (c_ == "zstd") {
    auto* z = ZSTD_createCCtx();
    if (!z) throw Error("mcap: cannot create a zstd context");
    zstd_ = z;
    size_t r = ZSTD_CCtx_setParameter(z, ZSTD_c_compressionLevel, level_);
    if (!ZSTD_isError(r) && checksum_) r = ZSTD_CCtx_setParameter(z, ZSTD_c_checksumFlag, 1);
    if (ZSTD_isError(r)) {
      ZSTD_freeCCtx(z);
      zstd_ = nullptr;
      throw Error(std::string("mcap: zstd level ") + std::to_string(level_) + ": " + ZSTD_getErrorName(r));
    }
  } else if (c_ == "lz4") {
    LZ4F_cctx* l = nullptr;
    if (LZ4F_isError(LZ4F_createCompressionContext(&l, LZ4F_VERSION))) throw Error("mcap: cannot create an lz4 context");
    lz4_ = l;
  } else {
    throw Error("mcap: unknown compression '" + c_ + "' (supported: \"\", lz4, zstd)");
  }
}

Compressor::~Compressor() {
  ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
  LZ4F_freeCompressionContext(static_cast<LZ4F_cctx*>(lz4_));
}

void Compressor::room(size_t n) {
  // the buffer only grows: no zeroing and no fresh pages per chunk once warm
  if (out_.size() - n_ < n) out_.resize(std::max(out_.size() * 2, n_ + n));
}

void Compressor::begin() {
  n_ = 0;
  started_ = false;
  if (zstd_) ZSTD_CCtx_reset(static_cast<ZSTD_CCtx*>(zstd_), ZSTD_reset_session_only);
}

namespace {
// 64 KiB blocks, no content size (the Chunk record has it), the content checksum if asked
LZ4F_preferences_t lz4_prefs(bool checksum) {
  LZ4F_preferences_t p{};
  if (checksum) p.frameInfo.contentChecksumFlag = LZ4F_contentChecksumEnabled;
  return p;
}
}  // namespace

void Compressor::add(std::span<const uint8_t> in) {
  if (zstd_) {
    ZSTD_inBuffer ib{in.data(), in.size(), 0};
    while (ib.pos < ib.size) {
      room(ZSTD_compressBound(ib.size - ib.pos) + ZSTD_CStreamOutSize());
      ZSTD_outBuffer ob{out_.data(), out_.size(), n_};
      const size_t r = ZSTD_compressStream2(static_cast<ZSTD_CCtx*>(zstd_), &ob, &ib, ZSTD_e_continue);
      if (ZSTD_isError(r)) throw Error(std::string("mcap: zstd compression failed: ") + ZSTD_getErrorName(r));
      n_ = ob.pos;
    }
    return;
  }
  auto* l = static_cast<LZ4F_cctx*>(lz4_);
  const LZ4F_preferences_t prefs = lz4_prefs(checksum_);
  if (!started_) {
    room(LZ4F_HEADER_SIZE_MAX);
    const size_t h = LZ4F_compressBegin(l, out_.data() + n_, out_.size() - n_, &prefs);
    if (LZ4F_isError(h)) throw Error(std::string("mcap: lz4 compression failed: ") + LZ4F_getErrorName(h));
    n_ += h;
    started_ = true;
  }
  room(LZ4F_compressBound(in.size(), &prefs));
  const size_t k = LZ4F_compressUpdate(l, out_.data() + n_, out_.size() - n_, in.data(), in.size(), nullptr);
  if (LZ4F_isError(k)) throw Error(std::string("mcap: lz4 compression failed: ") + LZ4F_getErrorName(k));
  n_ += k;
}

std::span<const uint8_t> Compressor::finish() {
  if (zstd_) {
    for (;;) {
      room(ZSTD_CStreamOutSize());
      ZSTD_inBuffer ib{nullptr, 0, 0};
      ZSTD_outBuffer ob{out_.data(), out_.size(), n_};
      const size_t r = ZSTD_compressStream2(static_cast<ZSTD_CCtx*>(zstd_), &ob, &ib, ZSTD_e_end);
      if (ZSTD_isError(r)) throw Error(std::string("mcap: zstd compression failed: ") + ZSTD_getErrorName(r));
      n_ = ob.pos;
      if (r == 0) break;
    }
    return {out_.data(), n_};
  }
  if (!started_) add({});
  const LZ4F_preferences_t prefs = lz4_prefs(checksum_);
  room(LZ4F_compressBound(0, &prefs));
  const size_t k = LZ4F_compressEnd(static_cast<LZ4F_cctx*>(lz4_), out_.data() + n_, out_.size() - n_, nullptr);
  if (LZ4F_isError(k)) throw Error(std::string("mcap: lz4 compression failed: ") + LZ4F_getErrorName(k));
  n_ += k;
  return {out_.data(), n_};
}

std::span<const uint8_t> decompress(const std::string& c, std::span<const uint8_t> in, uint64_t size,
                                    std::vector<uint8_t>& scratch) {
  if (c.empty()) {
    if (in.size() != size)
      throw Error("mcap: uncompressed chunk holds " + std::to_string(in.size()) + " bytes, its header says " +
                  std::to_string(size));
    return in;
  }
  if (c != "zstd" && c != "lz4") throw Error("mcap: unknown compression '" + c + "' (supported: \"\", lz4, zstd)");
  if (scratch.size() < size) scratch.resize(size);  // grows only: no zeroing per chunk once warm
  const std::span<uint8_t> out(scratch.data(), size);
  if (c == "zstd") {
    // one decompression context per thread, reused (ZSTD_decompress would make one per chunk)
    static thread_local std::unique_ptr<ZSTD_DCtx, size_t (*)(ZSTD_DCtx*)> dctx(ZSTD_createDCtx(), &ZSTD_freeDCtx);
    if (!dctx) throw Error("mcap: cannot create a zstd context");
    size_t n = ZSTD_decompressDCtx(dctx.get(), out.data(), out.size(), in.data(), in.size());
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
  }
  return out;
}

}  // namespace detail
}  // namespace att::mcap
