#include <algorithm>
#include <cerrno>
#include <cstring>

#include "drivers/mcap/records.hpp"

namespace att::mcap {

using detail::Builder;

namespace {
// A compressed chunk's records go to the compressor in pieces of this size, while they
// are still in the cache (detail::Compressor).
constexpr uint64_t kStage = 256 * 1024;
}  // namespace

Writer::Writer(const std::string& path, WriterOptions options) : path_(path), opt_(std::move(options)) {
  if (!opt_.compression.empty()) {
    comp_ = std::make_unique<detail::Compressor>(opt_.compression, opt_.zstd_level, !opt_.chunk_crc);  // throws for an unknown name
    comp_->begin();
  }
  // one allocation for the chunk buffer, kept from chunk to chunk (compressed: the stage)
  chunk_.reserve(static_cast<size_t>(std::min<uint64_t>(comp_ ? kStage : opt_.chunk_size, 64ull << 20)) + 4096);
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) throw Error("mcap: cannot create " + path + ": " + std::strerror(errno));
  out(detail::kMagic, sizeof detail::kMagic);
  Builder h;
  h.str(opt_.profile);
  h.str(opt_.library);
  std::vector<uint8_t> rec;
  Builder::record(rec, detail::kHeader, h.b);
  out(rec);
}

Writer::~Writer() {
  try {
    close();
  } catch (const std::exception&) {
  }
  if (f_) std::fclose(f_);
}

void Writer::out(const uint8_t* p, size_t n) {
  if (!f_) throw Error("mcap: " + path_ + " is closed");
  if (std::fwrite(p, 1, n, f_) != n)
    throw Error("mcap: writing " + path_ + " failed at byte " + std::to_string(offset_) + ": " + std::strerror(errno));
  if (in_summary_)
    summary_crc_ = crc32(p, n, summary_crc_);
  else
    data_crc_ = crc32(p, n, data_crc_);
  offset_ += n;
}

uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, std::span<const uint8_t> data) {
  for (const auto& s : schemas_)
    if (s.name == name && s.encoding == encoding) throw Error("mcap: schema " + name + " (" + encoding + ") added twice");
  if (schemas_.size() >= 0xfffe) throw Error("mcap: too many schemas");
  Schema s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, {data.begin(), data.end()}};
  Builder b;
  b.num<uint16_t>(s.id);
  b.str(s.name);
  b.str(s.encoding);
  b.bytes32(s.data);
  Builder::record(chunk_, detail::kSchema, b.b);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, std::string_view text) {
  return add_schema(name, encoding, std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

uint16_t Writer::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                             const KeyValues& metadata) {
  if (schema_id > schemas_.size()) throw Error("mcap: channel " + topic + " names unknown schema " + std::to_string(schema_id));
  if (channels_.size() >= 0xffff) throw Error("mcap: too many channels");
  Channel c{static_cast<uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  Builder b;
  b.num<uint16_t>(c.id);
  b.num<uint16_t>(c.schema_id);
  b.str(c.topic);
  b.str(c.message_encoding);
  b.kv(c.metadata);
  Builder::record(chunk_, detail::kChannel, b.b);
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void Writer::write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, std::span<const uint8_t> data,
                   uint32_t sequence) {
  if (closed_) throw Error("mcap: " + path_ + " is closed");
  if (channel_id >= channels_.size()) throw Error("mcap: message on unknown channel " + std::to_string(channel_id));
  chunk_index_[channel_id].emplace_back(log_time, staged_ + chunk_.size());
  chunk_.push_back(detail::kMessage);
  uint64_t n = 2 + 4 + 8 + 8 + data.size();
  uint8_t x[8];
  std::memcpy(x, &n, 8);
  chunk_.insert(chunk_.end(), x, x + 8);
  auto put = [&](auto v) {
    uint8_t y[sizeof v];
    std::memcpy(y, &v, sizeof v);
    chunk_.insert(chunk_.end(), y, y + sizeof v);
  };
  put(channel_id);
  put(sequence);
  put(log_time);
  put(publish_time);
  chunk_.insert(chunk_.end(), data.begin(), data.end());
  if (!chunk_has_messages_ || log_time < chunk_start_) chunk_start_ = log_time;
  if (!chunk_has_messages_ || log_time > chunk_end_) chunk_end_ = log_time;
  if (stats_.message_count == 0 || log_time < stats_.message_start_time) stats_.message_start_time = log_time;
  if (stats_.message_count == 0 || log_time > stats_.message_end_time) stats_.message_end_time = log_time;
  chunk_has_messages_ = true;
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  if (staged_ + chunk_.size() >= opt_.chunk_size) close_chunk();
  else if (comp_ && chunk_.size() >= kStage) stage();
}

void Writer::stage() {
  if (chunk_.empty()) return;
  if (opt_.chunk_crc) chunk_crc_ = crc32(chunk_.data(), chunk_.size(), chunk_crc_);
  comp_->add(chunk_);
  staged_ += chunk_.size();
  chunk_.clear();
}

void Writer::close_chunk() {
  if (chunk_.empty() && staged_ == 0) return;
  std::span<const uint8_t> packed = chunk_;
  uint64_t usize = chunk_.size();
  uint32_t ucrc = 0;
  if (comp_) {
    stage();
    packed = comp_->finish();
    usize = staged_;
    ucrc = chunk_crc_;
  } else if (opt_.chunk_crc) {
    ucrc = crc32(chunk_.data(), chunk_.size());
  }
  ChunkIndex ci;
  ci.message_start_time = chunk_has_messages_ ? chunk_start_ : 0;
  ci.message_end_time = chunk_has_messages_ ? chunk_end_ : 0;
  ci.chunk_start_offset = offset_;
  ci.compression = opt_.compression;
  ci.compressed_size = packed.size();
  ci.uncompressed_size = usize;
  Builder b;
  b.num<uint64_t>(ci.message_start_time);
  b.num<uint64_t>(ci.message_end_time);
  b.num<uint64_t>(ci.uncompressed_size);
  b.num<uint32_t>(ucrc);
  b.str(ci.compression);
  b.num<uint64_t>(packed.size());
  // the Chunk record: opcode, length, the fields above, then the packed records written
  // from the compressor's buffer (not copied into the record)
  std::vector<uint8_t> rec;
  rec.push_back(detail::kChunk);
  const uint64_t len = b.b.size() + packed.size();
  uint8_t x[8];
  std::memcpy(x, &len, 8);
  rec.insert(rec.end(), x, x + 8);
  rec.insert(rec.end(), b.b.begin(), b.b.end());
  ci.chunk_length = rec.size() + packed.size();
  out(rec);
  out(packed.data(), packed.size());
  uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    Builder m;
    m.num<uint16_t>(channel);
    m.num<uint32_t>(static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, o] : entries) {
      m.num<uint64_t>(t);
      m.num<uint64_t>(o);
    }
    rec.clear();
    Builder::record(rec, detail::kMessageIndex, m.b);
    ci.message_index_offsets[channel] = offset_;
    out(rec);
  }
  ci.message_index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(ci));
  ++stats_.chunk_count;
  chunk_.clear();
  if (comp_) comp_->begin();
  staged_ = 0;
  chunk_crc_ = 0;
  chunk_index_.clear();
  chunk_has_messages_ = false;
  if (std::fflush(f_) != 0) throw Error("mcap: flushing " + path_ + " failed: " + std::strerror(errno));
}

void Writer::flush() {
  if (closed_) return;
  close_chunk();
  if (std::fflush(f_) != 0) throw Error("mcap: flushing " + path_ + " failed: " + std::strerror(errno));
}

void Writer::write_metadata(const Metadata& m) {
  if (closed_) throw Error("mcap: " + path_ + " is closed");
  close_chunk();
  Builder b;
  b.str(m.name);
  b.kv(m.metadata);
  std::vector<uint8_t> rec;
  Builder::record(rec, detail::kMetadata, b.b);
  meta_indexes_.push_back({offset_, rec.size(), m.name});
  out(rec);
  ++stats_.metadata_count;
}

void Writer::close() {
  if (closed_ || !f_) return;
  closed_ = true;
  close_chunk();
  Builder de;
  de.num<uint32_t>(data_crc_);
  std::vector<uint8_t> rec;
  Builder::record(rec, detail::kDataEnd, de.b);
  out(rec);

  in_summary_ = true;
  uint64_t summary_start = offset_;
  struct Group { uint8_t op; uint64_t start, length; };
  std::vector<Group> groups;
  auto group = [&](uint8_t op, auto&& write_all) {
    uint64_t start = offset_;
    write_all();
    if (offset_ > start) groups.push_back({op, start, offset_ - start});
  };
  auto emit = [&](uint8_t op, const Builder& b) {
    rec.clear();
    Builder::record(rec, op, b.b);
    out(rec);
  };
  group(detail::kSchema, [&] {
    for (const auto& s : schemas_) {
      Builder b;
      b.num<uint16_t>(s.id);
      b.str(s.name);
      b.str(s.encoding);
      b.bytes32(s.data);
      emit(detail::kSchema, b);
    }
  });
  group(detail::kChannel, [&] {
    for (const auto& c : channels_) {
      Builder b;
      b.num<uint16_t>(c.id);
      b.num<uint16_t>(c.schema_id);
      b.str(c.topic);
      b.str(c.message_encoding);
      b.kv(c.metadata);
      emit(detail::kChannel, b);
    }
  });
  stats_.schema_count = static_cast<uint16_t>(schemas_.size());
  stats_.channel_count = static_cast<uint32_t>(channels_.size());
  group(detail::kStatistics, [&] {
    Builder b;
    b.num<uint64_t>(stats_.message_count);
    b.num<uint16_t>(stats_.schema_count);
    b.num<uint32_t>(stats_.channel_count);
    b.num<uint32_t>(stats_.attachment_count);
    b.num<uint32_t>(stats_.metadata_count);
    b.num<uint32_t>(stats_.chunk_count);
    b.num<uint64_t>(stats_.message_start_time);
    b.num<uint64_t>(stats_.message_end_time);
    b.num<uint32_t>(static_cast<uint32_t>(stats_.channel_message_counts.size() * 10));
    for (const auto& [c, n] : stats_.channel_message_counts) {
      b.num<uint16_t>(c);
      b.num<uint64_t>(n);
    }
    emit(detail::kStatistics, b);
  });
  group(detail::kChunkIndex, [&] {
    for (const auto& ci : chunk_indexes_) {
      Builder b;
      b.num<uint64_t>(ci.message_start_time);
      b.num<uint64_t>(ci.message_end_time);
      b.num<uint64_t>(ci.chunk_start_offset);
      b.num<uint64_t>(ci.chunk_length);
      b.num<uint32_t>(static_cast<uint32_t>(ci.message_index_offsets.size() * 10));
      for (const auto& [c, o] : ci.message_index_offsets) {
        b.num<uint16_t>(c);
        b.num<uint64_t>(o);
      }
      b.num<uint64_t>(ci.message_index_length);
      b.str(ci.compression);
      b.num<uint64_t>(ci.compressed_size);
      b.num<uint64_t>(ci.uncompressed_size);
      emit(detail::kChunkIndex, b);
    }
  });
  group(detail::kMetadataIndex, [&] {
    for (const auto& m : meta_indexes_) {
      Builder b;
      b.num<uint64_t>(m.offset);
      b.num<uint64_t>(m.length);
      b.str(m.name);
      emit(detail::kMetadataIndex, b);
    }
  });
  uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) {
    Builder b;
    b.num<uint8_t>(g.op);
    b.num<uint64_t>(g.start);
    b.num<uint64_t>(g.length);
    emit(detail::kSummaryOffset, b);
  }
  // Footer: its first 25 bytes (opcode, length, the two offsets) are in the summary CRC
  std::vector<uint8_t> footer{detail::kFooter};
  Builder f;
  f.num<uint64_t>(20);
  f.num<uint64_t>(summary_start);
  f.num<uint64_t>(summary_offset_start);
  footer.insert(footer.end(), f.b.begin(), f.b.end());
  out(footer);
  Builder c;
  c.num<uint32_t>(summary_crc_);
  out(c.b);
  out(detail::kMagic, sizeof detail::kMagic);
  if (std::fclose(f_) != 0) {
    f_ = nullptr;
    throw Error("mcap: closing " + path_ + " failed: " + std::strerror(errno));
  }
  f_ = nullptr;
}

}  // namespace att::mcap
