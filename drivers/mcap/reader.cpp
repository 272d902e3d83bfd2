#include <cerrno>
#include <cstring>

#include "drivers/mcap/records.hpp"

namespace att::mcap {

using detail::Parser;

namespace {
constexpr uint64_t kRecordPrefix = 9;  // opcode + uint64 length
constexpr uint64_t kFooterRecord = kRecordPrefix + 20;

uint64_t le64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

Schema parse_schema(Parser& p) {
  Schema s;
  s.id = p.num<uint16_t>();
  s.name = p.str();
  s.encoding = p.str();
  auto d = p.bytes32();
  s.data.assign(d.begin(), d.end());
  if (s.id == 0) p.fail("schema id 0 is reserved");
  return s;
}

Channel parse_channel(Parser& p) {
  Channel c;
  c.id = p.num<uint16_t>();
  c.schema_id = p.num<uint16_t>();
  c.topic = p.str();
  c.message_encoding = p.str();
  c.metadata = p.kv();
  return c;
}
}  // namespace

Reader::Reader(const std::string& path, ReaderOptions options) : path_(path), opt_(options) {
  f_ = std::fopen(path.c_str(), "rb");
  if (!f_) throw Error("mcap: cannot open " + path + ": " + std::strerror(errno));
  // a throw from a constructor runs no destructor: without this, every file that is not
  // MCAP or is corrupt left its FILE and descriptor open (found by fuzz_mcap)
  try {
    open_checked();
  } catch (...) {
    std::fclose(f_);
    f_ = nullptr;
    throw;
  }
}

void Reader::open_checked() {
  const std::string& path = path_;
  if (fseeko(f_, 0, SEEK_END) != 0) throw Error("mcap: cannot seek in " + path);
  size_ = static_cast<uint64_t>(ftello(f_));
  uint8_t head[8 + kRecordPrefix];
  if (size_ < sizeof head) throw Error("mcap: " + path + " is " + std::to_string(size_) + " bytes, too short for MCAP");
  read_at(0, head, sizeof head);
  if (std::memcmp(head, detail::kMagic, 8) != 0) throw Error("mcap: " + path + " does not start with the MCAP magic");
  if (head[8] != detail::kHeader) throw Error("mcap: " + path + ": the first record is not a Header");
  uint64_t len = le64(head + 9);
  if (len > size_ - sizeof head || len > opt_.max_record_bytes)
    throw Error("mcap: " + path + ": Header record length " + std::to_string(len) + " exceeds the file");
  std::vector<uint8_t> body(len);
  read_at(sizeof head, body.data(), len);
  Parser hp(body, "Header", 8);
  profile_ = hp.str();
  library_ = hp.str();
  data_start_ = sizeof head + len;
  read_summary();
}

Reader::~Reader() {
  if (f_) std::fclose(f_);
}

void Reader::read_at(uint64_t offset, void* dst, size_t n) {
  if (offset > size_ || n > size_ - offset)
    throw Error("mcap: " + path_ + ": read of " + std::to_string(n) + " bytes at " + std::to_string(offset) + " past the end");
  if (fseeko(f_, static_cast<off_t>(offset), SEEK_SET) != 0 || std::fread(dst, 1, n, f_) != n)
    throw Error("mcap: reading " + path_ + " at byte " + std::to_string(offset) + " failed");
}

void Reader::read_summary() {
  if (size_ < data_start_ + kFooterRecord + 8) return;
  uint8_t tail[kFooterRecord + 8];
  uint64_t footer_at = size_ - sizeof tail;
  read_at(footer_at, tail, sizeof tail);
  if (std::memcmp(tail + kFooterRecord, detail::kMagic, 8) != 0) return;  // no footer: cut short or still open
  if (tail[0] != detail::kFooter || le64(tail + 1) != 20)
    throw Error("mcap: " + path_ + ": trailing magic without a Footer record before it");
  uint64_t summary_start = le64(tail + 9), summary_offset_start = le64(tail + 17);
  uint32_t crc;
  std::memcpy(&crc, tail + 25, 4);
  if (summary_start == 0) return;  // a complete file without a summary
  if (summary_start < data_start_ || summary_start > footer_at ||
      (summary_offset_start != 0 && (summary_offset_start < summary_start || summary_offset_start > footer_at)))
    throw Error("mcap: " + path_ + ": footer offsets " + std::to_string(summary_start) + "/" +
                std::to_string(summary_offset_start) + " are outside the file");
  std::vector<uint8_t> summary(footer_at - summary_start);
  read_at(summary_start, summary.data(), summary.size());
  if (crc != 0) {
    uint32_t have = crc32(tail, 25, crc32(summary.data(), summary.size()));
    if (have != crc)
      throw Error("mcap: " + path_ + ": summary CRC " + std::to_string(have) + " does not match the footer's " + std::to_string(crc));
  }
  uint64_t end = (summary_offset_start ? summary_offset_start : footer_at) - summary_start;
  uint64_t at = 0;
  while (at < end) {
    if (end - at < kRecordPrefix) throw Error("mcap: " + path_ + ": partial record in the summary at byte " + std::to_string(summary_start + at));
    uint8_t op = summary[at];
    uint64_t len = le64(summary.data() + at + 1);
    if (len > end - at - kRecordPrefix)
      throw Error("mcap: " + path_ + ": summary " + detail::op_name(op) + " record at byte " + std::to_string(summary_start + at) +
                  " claims " + std::to_string(len) + " bytes, past the summary");
    Parser p(std::span<const uint8_t>(summary).subspan(at + kRecordPrefix, len), detail::op_name(op), summary_start + at);
    switch (op) {
      case detail::kSchema: { Schema s = parse_schema(p); schemas_[s.id] = std::move(s); break; }
      case detail::kChannel: { Channel c = parse_channel(p); channels_[c.id] = std::move(c); break; }
      case detail::kStatistics: {
        Statistics s;
        s.message_count = p.num<uint64_t>();
        s.schema_count = p.num<uint16_t>();
        s.channel_count = p.num<uint32_t>();
        s.attachment_count = p.num<uint32_t>();
        s.metadata_count = p.num<uint32_t>();
        s.chunk_count = p.num<uint32_t>();
        s.message_start_time = p.num<uint64_t>();
        s.message_end_time = p.num<uint64_t>();
        Parser m(p.bytes32(), "Statistics", summary_start + at);
        while (!m.done()) {
          uint16_t c = m.num<uint16_t>();
          s.channel_message_counts[c] = m.num<uint64_t>();
        }
        stats_ = std::move(s);
        break;
      }
      case detail::kChunkIndex: {
        ChunkIndex ci;
        ci.message_start_time = p.num<uint64_t>();
        ci.message_end_time = p.num<uint64_t>();
        ci.chunk_start_offset = p.num<uint64_t>();
        ci.chunk_length = p.num<uint64_t>();
        Parser m(p.bytes32(), "ChunkIndex", summary_start + at);
        while (!m.done()) {
          uint16_t c = m.num<uint16_t>();
          ci.message_index_offsets[c] = m.num<uint64_t>();
        }
        ci.message_index_length = p.num<uint64_t>();
        ci.compression = p.str();
        ci.compressed_size = p.num<uint64_t>();
        ci.uncompressed_size = p.num<uint64_t>();
        if (ci.chunk_start_offset < data_start_ || ci.chunk_start_offset > summary_start ||
            ci.chunk_length > summary_start - ci.chunk_start_offset)
          p.fail("chunk at " + std::to_string(ci.chunk_start_offset) + " (" + std::to_string(ci.chunk_length) +
                 " bytes) is outside the data section");
        chunk_indexes_.push_back(std::move(ci));
        break;
      }
      default: break;  // MetadataIndex, AttachmentIndex, SummaryOffset, future records
    }
    at += kRecordPrefix + len;
  }
  has_summary_ = true;
}

void Reader::parse_record(uint8_t op, std::span<const uint8_t> body, uint64_t offset, bool in_chunk,
                          const std::function<void(const Message&)>* on_message, ScanResult* scan) {
  Parser p(body, detail::op_name(op), offset);
  switch (op) {
    case detail::kSchema: {
      Schema s = parse_schema(p);
      schemas_.try_emplace(s.id, std::move(s));
      break;
    }
    case detail::kChannel: {
      Channel c = parse_channel(p);
      if (c.schema_id != 0 && !schemas_.count(c.schema_id))
        p.fail("channel " + c.topic + " names schema " + std::to_string(c.schema_id) + " before its Schema record");
      channels_.try_emplace(c.id, std::move(c));
      break;
    }
    case detail::kMessage: {
      Message m;
      uint16_t ch = p.num<uint16_t>();
      m.sequence = p.num<uint32_t>();
      m.log_time = p.num<uint64_t>();
      m.publish_time = p.num<uint64_t>();
      m.data = p.rest();
      m.file_offset = offset;
      auto it = channels_.find(ch);
      if (it == channels_.end()) p.fail("message on channel " + std::to_string(ch) + " before its Channel record");
      m.channel = &it->second;
      ++scan->messages;
      (*on_message)(m);
      break;
    }
    case detail::kMetadata: {
      if (in_chunk) p.fail("a Metadata record inside a chunk");
      Metadata md;
      md.name = p.str();
      md.metadata = p.kv();
      metadata_.push_back(std::move(md));
      break;
    }
    case detail::kHeader:
    case detail::kFooter:
    case detail::kChunk:
    case detail::kDataEnd:
      p.fail(in_chunk ? "not allowed inside a chunk" : "not allowed in the data section");
    default:
      if (in_chunk) p.fail("not allowed inside a chunk");
      break;  // MessageIndex, Attachment, ... : not needed for a linear read
  }
}

ScanResult Reader::read_messages(const std::function<void(const Message&)>& on_message) {
  ScanResult r;
  metadata_.clear();
  // the data CRC covers the magic, the header and every data record before DataEnd
  std::vector<uint8_t> buf(data_start_), inflated;
  read_at(0, buf.data(), buf.size());
  uint32_t crc = crc32(buf.data(), buf.size());
  uint64_t at = data_start_;
  for (;;) {
    r.stopped_at = at;
    if (at == size_) {
      r.reason = "the file ends at byte " + std::to_string(at) + " without a DataEnd record (cut short?)";
      return r;
    }
    uint8_t prefix[kRecordPrefix];
    if (size_ - at < kRecordPrefix) {
      r.reason = "a partial record header at byte " + std::to_string(at) + " (the file is cut short)";
      return r;
    }
    read_at(at, prefix, sizeof prefix);
    uint8_t op = prefix[0];
    uint64_t len = le64(prefix + 1);
    if (len > size_ - at - kRecordPrefix) {
      r.reason = std::string("the ") + detail::op_name(op) + " record at byte " + std::to_string(at) + " claims " +
                 std::to_string(len) + " bytes, " + std::to_string(size_ - at - kRecordPrefix) +
                 " are left (the file is cut short)";
      return r;
    }
    if (len > opt_.max_record_bytes)
      throw Error("mcap: " + path_ + ": " + detail::op_name(op) + " record at byte " + std::to_string(at) + " of " +
                  std::to_string(len) + " bytes exceeds the limit of " + std::to_string(opt_.max_record_bytes));
    if (buf.size() < len) buf.resize(len);  // grows only: no zeroing per chunk once warm
    read_at(at + kRecordPrefix, buf.data(), len);
    const std::span<const uint8_t> body(buf.data(), len);
    if (op == detail::kDataEnd) {
      Parser p(body, "DataEnd", at);
      uint32_t want = p.num<uint32_t>();
      if (want != 0) {
        if (want != crc)
          throw Error("mcap: " + path_ + ": data section CRC " + std::to_string(crc) + " does not match DataEnd's " + std::to_string(want));
        r.data_crc_checked = true;
      }
      r.complete = true;
      r.stopped_at = at;
      return r;
    }
    crc = crc32(prefix, sizeof prefix, crc);
    crc = crc32(body.data(), body.size(), crc);
    if (op == detail::kChunk) {
      Parser p(body, "Chunk", at);
      p.num<uint64_t>();  // message start / end time
      p.num<uint64_t>();
      uint64_t usize = p.num<uint64_t>();
      uint32_t ucrc = p.num<uint32_t>();
      std::string compression = p.str();
      uint64_t csize = p.num<uint64_t>();
      auto packed = p.bytes(csize);
      if (usize > opt_.max_uncompressed_bytes)
        p.fail("uncompressed size " + std::to_string(usize) + " exceeds the limit of " + std::to_string(opt_.max_uncompressed_bytes));
      std::span<const uint8_t> records;
      try {
        records = detail::decompress(compression, packed, usize, inflated);
      } catch (const Error& e) {
        p.fail(e.what());
      }
      if (ucrc != 0 && crc32(records.data(), records.size()) != ucrc) p.fail("the uncompressed records fail their CRC");
      uint64_t in = 0;
      while (in < records.size()) {
        if (records.size() - in < kRecordPrefix) p.fail("a partial record at the end of the chunk");
        uint8_t iop = records[in];
        uint64_t ilen = le64(records.data() + in + 1);
        if (ilen > records.size() - in - kRecordPrefix)
          p.fail(std::string("its ") + detail::op_name(iop) + " record at chunk byte " + std::to_string(in) + " claims " +
                 std::to_string(ilen) + " bytes, past the chunk");
        parse_record(iop, records.subspan(in + kRecordPrefix, ilen), at, true, &on_message, &r);
        in += kRecordPrefix + ilen;
      }
    } else {
      parse_record(op, body, at, false, &on_message, &r);
    }
    at += kRecordPrefix + len;
  }
}

}  // namespace att::mcap
