#pragma once
// MCAP (https://mcap.dev/spec, format version 0) writer and reader, written from the
// specification; checked against the official @mcap/core reader and writer (tests/npm).
//
// File layout written by Writer:
//   magic 89 'M' 'C' 'A' 'P' '0' \r \n
//   Header(profile, library)
//   data section: Chunk records (Schema, Channel and Message records inside, compressed
//     with "" / "lz4" (LZ4 frame) / "zstd"), each followed by one MessageIndex per channel
//     that has messages in it; Metadata records (e.g. rosbag2's) between chunks
//   DataEnd(CRC32 of every byte from the magic to the DataEnd record)
//   summary: Schema*, Channel*, Statistics, ChunkIndex*, MetadataIndex*
//   SummaryOffset* (one per group), Footer(summary_start, summary_offset_start, CRC32 of
//     the summary, the offsets and the footer's first 25 bytes), magic
// A chunk goes to disk (and is flushed) once its uncompressed records reach chunk_size,
// so a crash loses at most the open chunk. All integers little-endian.
//
// Reader reads the summary when the file has one (checking the footer, the summary CRC
// and every record's length) and always reads messages by a linear scan of the data
// section, so a file cut short by a crash (no summary, a partial record at the end)
// gives every message up to the last complete chunk, and says where and why it stopped.
// Chunk CRCs and the data CRC are checked; every length field is bounded by the bytes
// that are left (and chunk sizes by ReaderOptions) before anything is allocated.
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace att::mcap {

/// Malformed MCAP (bad magic, a length past its record, a CRC mismatch, an unknown
/// compression) or an I/O failure; the message names the byte offset.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using KeyValues = std::map<std::string, std::string>;

struct Schema {
  uint16_t id = 0;
  std::string name;      // e.g. "sensor_msgs/msg/LaserScan"
  std::string encoding;  // e.g. "ros2msg"
  std::vector<uint8_t> data;
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  // e.g. "cdr"
  KeyValues metadata;            // rosbag2: "offered_qos_profiles" (YAML)
};

struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  uint64_t message_start_time = 0, message_end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

struct ChunkIndex {
  uint64_t message_start_time = 0, message_end_time = 0;
  uint64_t chunk_start_offset = 0, chunk_length = 0;
  std::map<uint16_t, uint64_t> message_index_offsets;
  uint64_t message_index_length = 0;
  std::string compression;
  uint64_t compressed_size = 0, uncompressed_size = 0;
};

struct Metadata {
  std::string name;  // rosbag2 writes "rosbag2" with key "serialized_bag_info"
  KeyValues metadata;
};

struct WriterOptions {
  std::string profile = "ros2";
  std::string library = "attentiond";
  std::string compression = "zstd";  // "", "lz4" or "zstd"
  uint64_t chunk_size = 1 << 20;     // uncompressed bytes per chunk
  int zstd_level = 3;
  /// false: each Chunk record's uncompressed_crc is 0 (the spec's "not computed", the
  /// default of rosbag2's MCAP writer); a compressed chunk then carries its codec's own
  /// checksum of its content instead (zstd: XXH64, lz4: the frame's content checksum),
  /// which every decoder checks. The data section CRC (DataEnd) and the summary CRC are
  /// written either way.
  bool chunk_crc = true;
};

namespace detail {
class Compressor;
}

/// Writes one MCAP file. Not thread-safe (the recorder owns it on its own thread).
/// I/O errors (full disk) throw Error; the file is then unusable but what was flushed
/// before stays readable by Reader's linear scan.
class Writer {
 public:
  /// Creates (truncates) path and writes the magic and the Header. Throws Error.
  Writer(const std::string& path, WriterOptions options = {});
  ~Writer();  ///< close()s, swallowing errors (call close() to see them)
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Returns the new schema's id (1, 2, ...). Throws if the name+encoding is already there.
  uint16_t add_schema(const std::string& name, const std::string& encoding, std::span<const uint8_t> data);
  uint16_t add_schema(const std::string& name, const std::string& encoding, std::string_view text);
  /// Returns the new channel's id (0, 1, ...). schema_id 0 means "no schema".
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const KeyValues& metadata = {});
  /// Appends one message; times in nanoseconds. Throws Error on an unknown channel.
  void write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, std::span<const uint8_t> data,
             uint32_t sequence = 0);
  /// A Metadata record (written between chunks: the open chunk is closed first).
  void write_metadata(const Metadata& m);
  /// Writes the open chunk (if any) and flushes the file now.
  void flush();
  /// Writes the open chunk, DataEnd, the summary and the footer. Idempotent.
  void close();

  uint64_t messages_written() const { return stats_.message_count; }
  uint64_t bytes_written() const { return offset_; }

 private:
  void out(const uint8_t* p, size_t n);
  void out(const std::vector<uint8_t>& v) { out(v.data(), v.size()); }
  void close_chunk();
  void stage();

  std::FILE* f_ = nullptr;
  std::string path_;
  WriterOptions opt_;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;     // CRC32 of the data section so far
  uint32_t summary_crc_ = 0;  // CRC32 from summary_start on
  bool in_summary_ = false;
  bool closed_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  Statistics stats_;
  std::vector<ChunkIndex> chunk_indexes_;
  struct MetaIndex { uint64_t offset, length; std::string name; };
  std::vector<MetaIndex> meta_indexes_;
  // the open chunk
  std::vector<uint8_t> chunk_;
  std::unique_ptr<detail::Compressor> comp_;  // null for compression ""
  uint64_t staged_ = 0;      // uncompressed bytes of the open chunk already given to comp_
  uint32_t chunk_crc_ = 0;   // CRC32 of those bytes
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
};

struct ReaderOptions {
  uint64_t max_record_bytes = 1ull << 30;      // a record (chunk) longer than this is an error
  uint64_t max_uncompressed_bytes = 1ull << 30;  // a chunk that inflates beyond this is an error
};

struct Message {
  const Channel* channel = nullptr;  // never null: a message on an unknown channel is an error
  uint32_t sequence = 0;
  uint64_t log_time = 0, publish_time = 0;
  std::span<const uint8_t> data;     // valid during the callback only
  uint64_t file_offset = 0;          // of the Message record, or of its Chunk
};

/// How a linear scan ended.
struct ScanResult {
  uint64_t messages = 0;
  bool complete = false;        // DataEnd reached (and its CRC matched, if not zero)
  bool data_crc_checked = false;
  uint64_t stopped_at = 0;      // byte offset where reading stopped
  std::string reason;           // why an incomplete file stopped ("" if complete)
};

class Reader {
 public:
  /// Opens path, checks the magic and the Header, reads the summary if there is a valid
  /// footer. Throws Error for what is not an MCAP file at all (no magic, no header); a
  /// file without a footer opens fine (has_summary() false).
  explicit Reader(const std::string& path, ReaderOptions options = {});
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  const std::string& profile() const { return profile_; }
  const std::string& library() const { return library_; }
  bool has_summary() const { return has_summary_; }
  /// From the summary, or what a scan has seen so far.
  const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const { return channels_; }
  const std::optional<Statistics>& statistics() const { return stats_; }
  const std::vector<ChunkIndex>& chunk_indexes() const { return chunk_indexes_; }
  /// Metadata records met by read_messages().
  const std::vector<Metadata>& metadata() const { return metadata_; }
  uint64_t file_size() const { return size_; }

  /// Linear scan of the data section in file order, calling on_message for each message.
  /// A truncated file ends the scan with complete == false; corrupt content (a CRC
  /// mismatch, a malformed record inside a complete record) throws Error.
  ScanResult read_messages(const std::function<void(const Message&)>& on_message);

 private:
  void open_checked();  // the constructor's checks after fopen
  void read_at(uint64_t offset, void* dst, size_t n);
  void read_summary();
  void parse_record(uint8_t op, std::span<const uint8_t> body, uint64_t offset, bool in_chunk,
                    const std::function<void(const Message&)>* on_message, ScanResult* scan);

  std::FILE* f_ = nullptr;
  std::string path_;
  ReaderOptions opt_;
  uint64_t size_ = 0;
  std::string profile_, library_;
  uint64_t data_start_ = 0;  // first byte after the Header record
  bool has_summary_ = false;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::optional<Statistics> stats_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<Metadata> metadata_;
};

/// CRC-32 (IEEE 802.3, as zlib's crc32) of a byte range, continuing from crc (0 to start).
uint32_t crc32(const uint8_t* p, size_t n, uint32_t crc = 0);

}  // namespace att::mcap
