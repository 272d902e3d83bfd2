#include "drivers/replay/rosbag.hpp"

#include <algorithm>
#include <cstring>
#include <map>
#include <set>
#include <string_view>

#ifdef ATT_HAVE_BZ2
#include <bzlib.h>
#endif
#ifdef ATT_HAVE_LZ4
#include <lz4frame.h>
#endif

namespace att::drivers::replay {

#ifdef ATT_HAVE_BZ2
const bool kBagSupportsBz2 = true;
#else
const bool kBagSupportsBz2 = false;
#endif
#ifdef ATT_HAVE_LZ4
const bool kBagSupportsLz4 = true;
#else
const bool kBagSupportsLz4 = false;
#endif

namespace {

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
constexpr std::uint8_t kOpMessage = 0x02, kOpBagHeader = 0x03, kOpIndex = 0x04, kOpChunk = 0x05,
                       kOpChunkInfo = 0x06, kOpConnection = 0x07;
// Sanity limits: a record header is a handful of short fields; messages and chunks can
// be large but not larger than the file (checked separately).
constexpr std::uint32_t kMaxHeaderLen = 1u << 24;
constexpr std::uint32_t kMaxChunkSize = 1u << 30;

// A compressed chunk's output buffer: the claimed size if it is plausible for the data
// (16 x the compressed bytes, at least 256 KiB), else that much to start with, doubled as
// the data really decompresses (grown_chunk_buffer), never beyond the claim + 1 byte
// (which shows an overrun).
template <class C> std::size_t first_chunk_buffer(const C& c) {
  const std::size_t claim = std::size_t{c.uncompressed_size} + 1;
  return std::min(claim, std::max<std::size_t>(std::size_t{1} << 18, std::size_t{16} * c.data_size));
}
template <class C> std::size_t grown_chunk_buffer(const C& c, std::size_t now) {
  return std::min(std::size_t{c.uncompressed_size} + 1, 2 * now);
}

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::uint64_t le64(const std::uint8_t* p) { return le32(p) | (static_cast<std::uint64_t>(le32(p + 4)) << 32); }

// Header fields of one record: name -> value bytes.
using Fields = std::map<std::string, std::string, std::less<>>;

// Parses header-style fields; returns false (with why) on malformed input.
bool parse_fields(const std::uint8_t* p, std::size_t n, Fields& out, std::string& why) {
  out.clear();
  std::size_t i = 0;
  while (i < n) {
    if (n - i < 4) {
      why = "header field length cut off";
      return false;
    }
    const std::uint32_t len = le32(p + i);
    i += 4;
    if (len > n - i) {
      why = "header field of " + std::to_string(len) + " bytes overruns the header";
      return false;
    }
    const auto* f = reinterpret_cast<const char*>(p + i);
    const void* eq = std::memchr(f, '=', len);
    if (!eq) {
      why = "header field without '='";
      return false;
    }
    const std::size_t k = static_cast<std::size_t>(static_cast<const char*>(eq) - f);
    out.emplace(std::string(f, k), std::string(f + k + 1, len - k - 1));
    i += len;
  }
  return true;
}

bool field_u32(const Fields& f, std::string_view name, std::uint32_t& v) {
  auto it = f.find(name);
  if (it == f.end() || it->second.size() != 4) return false;
  v = le32(reinterpret_cast<const std::uint8_t*>(it->second.data()));
  return true;
}
bool field_u64(const Fields& f, std::string_view name, std::uint64_t& v) {
  auto it = f.find(name);
  if (it == f.end() || it->second.size() != 8) return false;
  v = le64(reinterpret_cast<const std::uint8_t*>(it->second.data()));
  return true;
}
bool field_str(const Fields& f, std::string_view name, std::string& v) {
  auto it = f.find(name);
  if (it == f.end()) return false;
  v = it->second;
  return true;
}

bool less_time(const RosTime& a, const RosTime& b) { return a.ns() < b.ns(); }

}  // namespace

BagReader::BagReader(const std::string& path) : path_(path) {
  file_.open(path, std::ios::binary);
  if (!file_) throw BagError(path + ": cannot open");
  file_.seekg(0, std::ios::end);
  file_size_ = static_cast<std::uint64_t>(file_.tellg());
  file_.seekg(0);
  index();
}

BagReader::~BagReader() = default;

void BagReader::fail(std::uint64_t offset, const std::string& what) const {
  throw BagError(path_ + ": offset " + std::to_string(offset) + ": " + what);
}

void BagReader::index() {
  // Read the whole top level in blocks: record header, then either descend into a chunk
  // (read it) or skip the data.
  char magic[kMagic.size()];
  if (!file_.read(magic, static_cast<std::streamsize>(kMagic.size())) ||
      std::string_view(magic, kMagic.size()) != kMagic)
    fail(0, "not a ROS bag v2.0 (missing \"#ROSBAG V2.0\" magic)");
  std::uint64_t pos = kMagic.size();
  std::vector<std::uint8_t> hdr, data;
  Fields f;
  std::string why;
  bool have_bag_header = false;
  while (pos < file_size_) {
    const std::uint64_t rec = pos;
    if (file_size_ - pos < 4) fail(rec, "truncated record (header length cut off)");
    std::uint8_t b4[4];
    file_.seekg(static_cast<std::streamoff>(pos));
    file_.read(reinterpret_cast<char*>(b4), 4);
    const std::uint32_t hlen = le32(b4);
    pos += 4;
    if (hlen > kMaxHeaderLen || hlen > file_size_ - pos)
      fail(rec, "truncated or corrupt record (header of " + std::to_string(hlen) + " bytes, " +
                    std::to_string(file_size_ - pos) + " left in file)");
    hdr.resize(hlen);
    file_.read(reinterpret_cast<char*>(hdr.data()), hlen);
    pos += hlen;
    if (file_size_ - pos < 4) fail(rec, "truncated record (data length cut off)");
    file_.read(reinterpret_cast<char*>(b4), 4);
    const std::uint32_t dlen = le32(b4);
    pos += 4;
    if (dlen > file_size_ - pos)
      fail(rec, "truncated record (data of " + std::to_string(dlen) + " bytes, " + std::to_string(file_size_ - pos) +
                    " left in file)");
    if (!file_) fail(rec, "read error");
    if (!parse_fields(hdr.data(), hdr.size(), f, why)) fail(rec, "corrupt record header: " + why);
    auto op_it = f.find("op");
    if (op_it == f.end() || op_it->second.size() != 1) fail(rec, "record without a 1-byte 'op' field");
    const auto op = static_cast<std::uint8_t>(op_it->second[0]);
    const std::uint64_t data_pos = pos;
    if (op == kOpBagHeader) {
      have_bag_header = true;
    } else if (op == kOpChunk) {
      Chunk c;
      std::uint32_t size = 0;
      if (!field_str(f, "compression", c.compression) || !field_u32(f, "size", size))
        fail(rec, "chunk record without 'compression' and 'size'");
      if (size > kMaxChunkSize) fail(rec, "implausible chunk size " + std::to_string(size));
      c.data_offset = data_pos;
      c.data_size = dlen;
      c.uncompressed_size = size;
      chunks_.push_back(c);
      const auto ci = static_cast<std::uint32_t>(chunks_.size() - 1);
      try {
        load_chunk(ci);
      } catch (const BagError&) {
        throw;
      }
      index_records(chunk_buf_.data(), chunk_buf_.size(), data_pos, ci, true);
    } else if (op == kOpConnection || op == kOpMessage) {
      // Top-level connection/message records (allowed by the format, rare in practice).
      data.resize(hlen + dlen + 8);
      file_.seekg(static_cast<std::streamoff>(rec));
      file_.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(data.size()));
      if (!file_) fail(rec, "read error");
      index_records(data.data(), data.size(), rec, BagMessageRef::kNoChunk, false);
    } else if (op == kOpIndex || op == kOpChunkInfo) {
      // Not needed: we index by walking the records.
    } else {
      fail(rec, "unknown record op 0x" + std::to_string(op));
    }
    pos = data_pos + dlen;
  }
  if (!have_bag_header) fail(kMagic.size(), "no bag header record");
  // Messages whose connection record came later in the same chunk/file are resolved by
  // index_records; anything still unresolved is corrupt.
  for (auto& m : messages_) {
    if (m.connection >= connections_.size()) fail(0, "message on an unknown connection id");
  }
  if (!messages_.empty()) {
    start_ = end_ = messages_.front().time;
    for (const auto& m : messages_) {
      if (less_time(m.time, start_)) start_ = m.time;
      if (less_time(end_, m.time)) end_ = m.time;
    }
  }
}

void BagReader::index_records(const std::uint8_t* d, std::size_t n, std::uint64_t base, std::uint32_t chunk,
                              bool in_chunk) {
  std::size_t i = 0;
  Fields f;
  std::string why;
  auto where = [&](std::size_t at) {
    return in_chunk ? base + at : base + at;  // chunk offsets are reported relative to the chunk data start
  };
  while (i < n) {
    const std::size_t rec = i;
    const std::string ctx = in_chunk ? "chunk at offset " + std::to_string(base) + ", inner offset " +
                                           std::to_string(rec) + ": "
                                     : std::string();
    if (n - i < 4) fail(where(rec), ctx + "truncated record in chunk");
    const std::uint32_t hlen = le32(d + i);
    i += 4;
    if (hlen > n - i) fail(where(rec), ctx + "record header overruns the chunk");
    if (!parse_fields(d + i, hlen, f, why)) fail(where(rec), ctx + "corrupt record header: " + why);
    i += hlen;
    if (n - i < 4) fail(where(rec), ctx + "record data length cut off");
    const std::uint32_t dlen = le32(d + i);
    i += 4;
    if (dlen > n - i) fail(where(rec), ctx + "record data overruns the chunk");
    auto op_it = f.find("op");
    if (op_it == f.end() || op_it->second.size() != 1) fail(where(rec), ctx + "record without 'op'");
    const auto op = static_cast<std::uint8_t>(op_it->second[0]);
    if (op == kOpConnection) {
      std::uint32_t id = 0;
      if (!field_u32(f, "conn", id)) fail(where(rec), ctx + "connection record without 'conn'");
      if (std::find(conn_ids_.begin(), conn_ids_.end(), id) == conn_ids_.end()) {
        BagConnection c;
        c.id = id;
        field_str(f, "topic", c.topic);
        Fields cf;
        if (!parse_fields(d + i, dlen, cf, why)) fail(where(rec), ctx + "corrupt connection data: " + why);
        field_str(cf, "type", c.type);
        field_str(cf, "md5sum", c.md5sum);
        field_str(cf, "message_definition", c.message_definition);
        field_str(cf, "callerid", c.callerid);
        if (c.topic.empty()) field_str(cf, "topic", c.topic);
        connections_.push_back(std::move(c));
        conn_ids_.push_back(id);
      }
    } else if (op == kOpMessage) {
      std::uint32_t id = 0;
      std::uint64_t t = 0;
      if (!field_u32(f, "conn", id) || !field_u64(f, "time", t))
        fail(where(rec), ctx + "message record without 'conn' and 'time'");
      auto it = std::find(conn_ids_.begin(), conn_ids_.end(), id);
      if (it == conn_ids_.end())
        fail(where(rec), ctx + "message on connection " + std::to_string(id) + " before its connection record");
      BagMessageRef m;
      m.connection = static_cast<std::uint32_t>(it - conn_ids_.begin());
      m.time.sec = static_cast<std::uint32_t>(t & 0xffffffffu);
      m.time.nsec = static_cast<std::uint32_t>(t >> 32);
      m.chunk = chunk;
      m.offset = in_chunk ? i : base + i;
      m.size = dlen;
      messages_.push_back(m);
    }
    i += dlen;
  }
}

void BagReader::load_chunk(std::uint32_t ci) {
  if (cached_chunk_ == ci) return;
  const Chunk& c = chunks_[ci];
  std::vector<std::uint8_t> raw(c.data_size);
  file_.clear();
  file_.seekg(static_cast<std::streamoff>(c.data_offset));
  file_.read(reinterpret_cast<char*>(raw.data()), c.data_size);
  if (!file_) fail(c.data_offset, "read error in chunk");
  cached_chunk_ = BagMessageRef::kNoChunk;
  if (c.compression == "none") {
    if (c.uncompressed_size != c.data_size)
      fail(c.data_offset, "uncompressed chunk of " + std::to_string(c.data_size) + " bytes claims size " +
                              std::to_string(c.uncompressed_size));
    chunk_buf_ = std::move(raw);
  } else if (c.compression == "bz2") {
#ifdef ATT_HAVE_BZ2
    // The buffer grows with what the data really decompresses to, up to the claimed size
    // (+1 to see an overrun): a chunk header can claim up to kMaxChunkSize, and a few
    // bytes of a file must not make the reader allocate (and zero) a gigabyte.
    bz_stream z{};
    if (BZ2_bzDecompressInit(&z, 0, 0) != BZ_OK) fail(c.data_offset, "bz2 init failed");
    z.next_in = reinterpret_cast<char*>(raw.data());
    z.avail_in = c.data_size;
    std::size_t out = 0;
    int rc = BZ_OK;
    chunk_buf_.resize(first_chunk_buffer(c));
    for (;;) {
      z.next_out = reinterpret_cast<char*>(chunk_buf_.data() + out);
      z.avail_out = static_cast<unsigned int>(chunk_buf_.size() - out);
      rc = BZ2_bzDecompress(&z);
      out = chunk_buf_.size() - z.avail_out;
      if (rc != BZ_OK || out > c.uncompressed_size) break;
      if (z.avail_out == 0) {
        chunk_buf_.resize(grown_chunk_buffer(c, chunk_buf_.size()));
      } else if (z.avail_in == 0) {
        break;  // cut short: needs more input
      }
    }
    BZ2_bzDecompressEnd(&z);
    if (out > c.uncompressed_size)
      fail(c.data_offset, "bz2 chunk decompresses to more than its claimed " + std::to_string(c.uncompressed_size) +
                              " bytes");
    if (rc != BZ_STREAM_END || out != c.uncompressed_size)
      fail(c.data_offset, "bz2 chunk does not decompress (code " + std::to_string(rc) + ", " + std::to_string(out) +
                              " of its claimed " + std::to_string(c.uncompressed_size) + " bytes)");
    chunk_buf_.resize(out);
#else
    fail(c.data_offset, "bz2-compressed chunk: this build has no libbz2 (decompress with `rosbag decompress`)");
#endif
  } else if (c.compression == "lz4") {
#ifdef ATT_HAVE_LZ4
    // grows with the output, as for bz2 above
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) fail(c.data_offset, "lz4 init failed");
    std::size_t out = 0, in = 0, rc = 1;
    chunk_buf_.resize(first_chunk_buffer(c));
    for (;;) {
      std::size_t out_len = chunk_buf_.size() - out, in_len = raw.size() - in;
      rc = LZ4F_decompress(ctx, chunk_buf_.data() + out, &out_len, raw.data() + in, &in_len, nullptr);
      out += out_len;
      in += in_len;
      if (LZ4F_isError(rc) || rc == 0 || out > c.uncompressed_size) break;  // error, end of frame, overrun
      if (out_len == 0 && in_len == 0 && out < chunk_buf_.size()) break;     // no progress
      if (out == chunk_buf_.size()) {
        chunk_buf_.resize(grown_chunk_buffer(c, chunk_buf_.size()));
      } else if (in == raw.size()) {
        break;  // all input used, the frame not finished
      }
    }
    LZ4F_freeDecompressionContext(ctx);
    if (out > c.uncompressed_size)
      fail(c.data_offset, "lz4 chunk decompresses to more than its claimed " + std::to_string(c.uncompressed_size) +
                              " bytes");
    if (LZ4F_isError(rc) || out != c.uncompressed_size)
      fail(c.data_offset, "lz4 chunk does not decompress (" + std::to_string(out) + " of its claimed " +
                              std::to_string(c.uncompressed_size) + " bytes)");
    chunk_buf_.resize(out);
#else
    fail(c.data_offset, "lz4-compressed chunk: this build has no liblz4 (decompress with `rosbag decompress`)");
#endif
  } else {
    fail(c.data_offset, "unknown chunk compression '" + c.compression + "'");
  }
  cached_chunk_ = ci;
}

std::vector<std::string> BagReader::topics() const {
  std::set<std::string> s;
  for (const auto& c : connections_) s.insert(c.topic);
  return {s.begin(), s.end()};
}

std::string BagReader::topic_type(const std::string& topic) const {
  for (const auto& c : connections_)
    if (c.topic == topic) return c.type;
  return {};
}

std::vector<BagMessageRef> BagReader::messages(const std::vector<std::string>& topics) const {
  std::vector<BagMessageRef> out;
  for (const auto& m : messages_) {
    if (topics.empty() || std::find(topics.begin(), topics.end(), connections_[m.connection].topic) != topics.end())
      out.push_back(m);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const BagMessageRef& a, const BagMessageRef& b) { return less_time(a.time, b.time); });
  return out;
}

std::size_t BagReader::message_count(const std::string& topic) const {
  std::size_t n = 0;
  for (const auto& m : messages_) n += connections_[m.connection].topic == topic ? 1 : 0;
  return n;
}

void BagReader::read(const BagMessageRef& m, std::vector<std::uint8_t>& out) {
  if (m.chunk == BagMessageRef::kNoChunk) {
    out.resize(m.size);
    file_.clear();
    file_.seekg(static_cast<std::streamoff>(m.offset));
    file_.read(reinterpret_cast<char*>(out.data()), m.size);
    if (!file_) fail(m.offset, "read error");
    return;
  }
  if (m.chunk >= chunks_.size()) fail(0, "message reference to an unknown chunk");
  load_chunk(m.chunk);
  if (m.offset + m.size > chunk_buf_.size()) fail(chunks_[m.chunk].data_offset, "message outside its chunk");
  out.assign(chunk_buf_.begin() + static_cast<std::ptrdiff_t>(m.offset),
             chunk_buf_.begin() + static_cast<std::ptrdiff_t>(m.offset + m.size));
}

// ---------------------------------------------------------------- messages ----

namespace {

class In {
 public:
  In(const std::uint8_t* d, std::size_t n, const char* type) : d_(d), n_(n), type_(type) {}
  void need(std::size_t k) const {
    if (k > n_ - i_)
      throw MessageError(std::string(type_) + ": message truncated at byte " + std::to_string(i_) + " of " +
                         std::to_string(n_) + " (needs " + std::to_string(k) + " more)");
  }
  std::uint32_t u32() {
    need(4);
    const auto v = le32(d_ + i_);
    i_ += 4;
    return v;
  }
  float f32() {
    const std::uint32_t u = u32();
    float f;
    std::memcpy(&f, &u, 4);
    return f;
  }
  double f64() {
    need(8);
    const std::uint64_t u = le64(d_ + i_);
    i_ += 8;
    double v;
    std::memcpy(&v, &u, 8);
    return v;
  }
  std::string str() {
    const std::uint32_t len = u32();
    need(len);
    std::string s(reinterpret_cast<const char*>(d_ + i_), len);
    i_ += len;
    return s;
  }
  std::uint32_t count(std::size_t elem_size) {
    const std::uint32_t c = u32();
    need(static_cast<std::size_t>(c) * elem_size);  // rejects absurd lengths before allocating
    return c;
  }
  RosTime time() {
    RosTime t;
    t.sec = u32();
    t.nsec = u32();
    return t;
  }
  RosHeader header() {
    RosHeader h;
    h.seq = u32();
    h.stamp = time();
    h.frame_id = str();
    return h;
  }
  Eigen::Vector3d vec3() {
    const double x = f64(), y = f64(), z = f64();
    return {x, y, z};
  }
  Eigen::Quaterniond quat() {
    const double x = f64(), y = f64(), z = f64(), w = f64();
    return Eigen::Quaterniond(w, x, y, z);
  }
  RosPose pose() {
    RosPose p;
    p.position = vec3();
    p.orientation = quat();
    return p;
  }
  void floats(std::vector<float>& v) {
    const std::uint32_t c = count(4);
    v.resize(c);
    for (auto& x : v) x = f32();
  }
  std::size_t pos() const { return i_; }

 private:
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t i_ = 0;
  const char* type_;
};

class Out {
 public:
  explicit Out(std::vector<std::uint8_t>& o) : o_(o) { o_.clear(); }
  void u32(std::uint32_t v) {
    for (int k = 0; k < 4; ++k) o_.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void f32(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    u32(u);
  }
  void f64(double d) {
    std::uint64_t u;
    std::memcpy(&u, &d, 8);
    u32(static_cast<std::uint32_t>(u));
    u32(static_cast<std::uint32_t>(u >> 32));
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    o_.insert(o_.end(), s.begin(), s.end());
  }
  void header(const RosHeader& h) {
    u32(h.seq);
    u32(h.stamp.sec);
    u32(h.stamp.nsec);
    str(h.frame_id);
  }
  void pose(const RosPose& p) {
    f64(p.position.x());
    f64(p.position.y());
    f64(p.position.z());
    f64(p.orientation.x());
    f64(p.orientation.y());
    f64(p.orientation.z());
    f64(p.orientation.w());
  }

 private:
  std::vector<std::uint8_t>& o_;
};

}  // namespace

void deserialize(const std::uint8_t* data, std::size_t size, RosLaserScan& m) {
  In in(data, size, "sensor_msgs/LaserScan");
  m.header = in.header();
  m.angle_min = in.f32();
  m.angle_max = in.f32();
  m.angle_increment = in.f32();
  m.time_increment = in.f32();
  m.scan_time = in.f32();
  m.range_min = in.f32();
  m.range_max = in.f32();
  in.floats(m.ranges);
  in.floats(m.intensities);
}

void deserialize(const std::uint8_t* data, std::size_t size, RosOdometry& m) {
  In in(data, size, "nav_msgs/Odometry");
  m.header = in.header();
  m.child_frame_id = in.str();
  m.pose = in.pose();
  for (auto& c : m.pose_covariance) c = in.f64();
  m.linear = in.vec3();
  m.angular = in.vec3();
  for (auto& c : m.twist_covariance) c = in.f64();
}

void deserialize(const std::uint8_t* data, std::size_t size, RosPoseArray& m) {
  In in(data, size, "geometry_msgs/PoseArray");
  m.header = in.header();
  const std::uint32_t n = in.count(56);
  m.poses.resize(n);
  for (auto& p : m.poses) p = in.pose();
}

void deserialize(const std::uint8_t* data, std::size_t size, RosTfMessage& m) {
  In in(data, size, "tf/tfMessage");
  const std::uint32_t n = in.count(16 + 4 + 56);  // smallest TransformStamped
  m.transforms.resize(n);
  for (auto& t : m.transforms) {
    t.header = in.header();
    t.child_frame_id = in.str();
    t.translation = in.vec3();
    t.rotation = in.quat();
  }
}

void serialize(const RosLaserScan& m, std::vector<std::uint8_t>& o) {
  Out out(o);
  out.header(m.header);
  for (float f : {m.angle_min, m.angle_max, m.angle_increment, m.time_increment, m.scan_time, m.range_min,
                  m.range_max})
    out.f32(f);
  out.u32(static_cast<std::uint32_t>(m.ranges.size()));
  for (float f : m.ranges) out.f32(f);
  out.u32(static_cast<std::uint32_t>(m.intensities.size()));
  for (float f : m.intensities) out.f32(f);
}

void serialize(const RosPoseArray& m, std::vector<std::uint8_t>& o) {
  Out out(o);
  out.header(m.header);
  out.u32(static_cast<std::uint32_t>(m.poses.size()));
  for (const auto& p : m.poses) out.pose(p);
}

void serialize(const RosOdometry& m, std::vector<std::uint8_t>& o) {
  Out out(o);
  out.header(m.header);
  out.str(m.child_frame_id);
  out.pose(m.pose);
  for (double c : m.pose_covariance) out.f64(c);
  for (int k = 0; k < 3; ++k) out.f64(m.linear[k]);
  for (int k = 0; k < 3; ++k) out.f64(m.angular[k]);
  for (double c : m.twist_covariance) out.f64(c);
}

void serialize(const RosTfMessage& m, std::vector<std::uint8_t>& o) {
  Out out(o);
  out.u32(static_cast<std::uint32_t>(m.transforms.size()));
  for (const auto& t : m.transforms) {
    out.header(t.header);
    out.str(t.child_frame_id);
    RosPose p;
    p.position = t.translation;
    p.orientation = t.rotation;
    out.pose(p);
  }
}

// ---------------------------------------------------------------- writer ----

namespace {

void put32(std::vector<std::uint8_t>& o, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) o.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}
void put64(std::vector<std::uint8_t>& o, std::uint64_t v) {
  put32(o, static_cast<std::uint32_t>(v));
  put32(o, static_cast<std::uint32_t>(v >> 32));
}
std::string bytes32(std::uint32_t v) {
  std::vector<std::uint8_t> b;
  put32(b, v);
  return std::string(b.begin(), b.end());
}
std::string bytes64(std::uint64_t v) {
  std::vector<std::uint8_t> b;
  put64(b, v);
  return std::string(b.begin(), b.end());
}
std::string time_bytes(RosTime t) { return bytes32(t.sec) + bytes32(t.nsec); }

void put_fields(std::vector<std::uint8_t>& o, const std::vector<std::pair<std::string, std::string>>& f) {
  for (const auto& [k, v] : f) {
    put32(o, static_cast<std::uint32_t>(k.size() + 1 + v.size()));
    o.insert(o.end(), k.begin(), k.end());
    o.push_back('=');
    o.insert(o.end(), v.begin(), v.end());
  }
}

void put_record(std::vector<std::uint8_t>& o, const std::vector<std::pair<std::string, std::string>>& header,
                const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> h;
  put_fields(h, header);
  put32(o, static_cast<std::uint32_t>(h.size()));
  o.insert(o.end(), h.begin(), h.end());
  put32(o, static_cast<std::uint32_t>(data.size()));
  o.insert(o.end(), data.begin(), data.end());
}

}  // namespace

struct BagWriter::Impl {
  std::string path;
  std::string compression;
  std::size_t chunk_bytes;
  std::ofstream f;
  struct Conn {
    std::uint32_t id;
    std::string topic, type, md5, def;
  };
  std::vector<Conn> conns;
  std::vector<std::uint8_t> chunk;  // uncompressed records of the open chunk
  RosTime chunk_start, chunk_end;
  bool chunk_has_msgs = false;
  std::vector<bool> conn_in_chunk;
  // index of the open chunk: conn -> (time, offset in chunk)
  std::map<std::uint32_t, std::vector<std::pair<RosTime, std::uint32_t>>> chunk_index;
  struct ChunkInfo {
    std::uint64_t pos;
    RosTime start, end;
    std::map<std::uint32_t, std::uint32_t> counts;
  };
  std::vector<ChunkInfo> infos;
  bool closed = false;

  std::vector<std::uint8_t> conn_record(const Conn& c) const {
    std::vector<std::uint8_t> data, rec;
    put_fields(data, {{"topic", c.topic}, {"type", c.type}, {"md5sum", c.md5.empty() ? "*" : c.md5},
                      {"message_definition", c.def}});
    put_record(rec, {{"op", std::string(1, static_cast<char>(kOpConnection))}, {"conn", bytes32(c.id)}, {"topic", c.topic}},
               data);
    return rec;
  }
  void out(const std::vector<std::uint8_t>& b) {
    f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    if (!f) throw BagError(path + ": write failed");
  }
  void flush_chunk() {
    if (!chunk_has_msgs) return;
    std::vector<std::uint8_t> payload;
    if (compression == "none") {
      payload = chunk;
    } else if (compression == "bz2") {
#ifdef ATT_HAVE_BZ2
      unsigned int len = static_cast<unsigned int>(chunk.size() + chunk.size() / 100 + 600);
      payload.resize(len);
      if (BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(payload.data()), &len, reinterpret_cast<char*>(chunk.data()),
                                   static_cast<unsigned int>(chunk.size()), 9, 0, 30) != BZ_OK)
        throw BagError(path + ": bz2 compression failed");
      payload.resize(len);
#endif
    } else if (compression == "lz4") {
#ifdef ATT_HAVE_LZ4
      payload.resize(LZ4F_compressFrameBound(chunk.size(), nullptr));
      const std::size_t n = LZ4F_compressFrame(payload.data(), payload.size(), chunk.data(), chunk.size(), nullptr);
      if (LZ4F_isError(n)) throw BagError(path + ": lz4 compression failed");
      payload.resize(n);
#endif
    }
    ChunkInfo info;
    info.pos = static_cast<std::uint64_t>(f.tellp());
    info.start = chunk_start;
    info.end = chunk_end;
    std::vector<std::uint8_t> rec;
    put_record(rec, {{"op", std::string(1, static_cast<char>(kOpChunk))}, {"compression", compression},
                     {"size", bytes32(static_cast<std::uint32_t>(chunk.size()))}},
               payload);
    for (const auto& [conn, entries] : chunk_index) {
      std::vector<std::uint8_t> d;
      for (const auto& [t, off] : entries) {
        put32(d, t.sec);
        put32(d, t.nsec);
        put32(d, off);
      }
      put_record(rec, {{"op", std::string(1, static_cast<char>(kOpIndex))}, {"ver", bytes32(1)}, {"conn", bytes32(conn)},
                       {"count", bytes32(static_cast<std::uint32_t>(entries.size()))}},
                 d);
      info.counts[conn] = static_cast<std::uint32_t>(entries.size());
    }
    out(rec);
    infos.push_back(info);
    chunk.clear();
    chunk_index.clear();
    chunk_has_msgs = false;
    conn_in_chunk.assign(conns.size(), false);
  }
  std::vector<std::uint8_t> bag_header(std::uint64_t index_pos) const {
    std::vector<std::uint8_t> h;
    put_fields(h, {{"op", std::string(1, static_cast<char>(kOpBagHeader))}, {"index_pos", bytes64(index_pos)},
                   {"conn_count", bytes32(static_cast<std::uint32_t>(conns.size()))},
                   {"chunk_count", bytes32(static_cast<std::uint32_t>(infos.size()))}});
    // The bag header record is padded to 4096 bytes so that it can be rewritten in place.
    std::vector<std::uint8_t> rec;
    put32(rec, static_cast<std::uint32_t>(h.size()));
    rec.insert(rec.end(), h.begin(), h.end());
    const std::size_t pad = 4096 - rec.size() - 4;
    put32(rec, static_cast<std::uint32_t>(pad));
    rec.insert(rec.end(), pad, ' ');
    return rec;
  }
};

BagWriter::BagWriter(const std::string& path, std::string compression, std::size_t chunk_bytes)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->compression = std::move(compression);
  impl_->chunk_bytes = chunk_bytes;
  if (impl_->compression != "none" && !(impl_->compression == "bz2" && kBagSupportsBz2) &&
      !(impl_->compression == "lz4" && kBagSupportsLz4))
    throw BagError(path + ": compression '" + impl_->compression + "' not supported by this build");
  impl_->f.open(path, std::ios::binary | std::ios::trunc);
  if (!impl_->f) throw BagError(path + ": cannot create");
  impl_->out(std::vector<std::uint8_t>(kMagic.begin(), kMagic.end()));
  impl_->out(impl_->bag_header(0));
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {  // destructors must not throw; call close() to see errors
  }
}

std::uint32_t BagWriter::add_connection(const std::string& topic, const std::string& type, const std::string& md5sum,
                                        const std::string& definition) {
  const auto id = static_cast<std::uint32_t>(impl_->conns.size());
  impl_->conns.push_back({id, topic, type, md5sum, definition});
  impl_->conn_in_chunk.push_back(false);
  return id;
}

void BagWriter::write(std::uint32_t conn, RosTime t, const std::vector<std::uint8_t>& data) {
  Impl& w = *impl_;
  if (w.closed) throw BagError(w.path + ": write after close");
  if (conn >= w.conns.size()) throw BagError(w.path + ": write on unknown connection");
  if (!w.conn_in_chunk[conn]) {
    const auto rec = w.conn_record(w.conns[conn]);
    w.chunk.insert(w.chunk.end(), rec.begin(), rec.end());
    w.conn_in_chunk[conn] = true;
  }
  if (!w.chunk_has_msgs || t.ns() < w.chunk_start.ns()) w.chunk_start = t;
  if (!w.chunk_has_msgs || t.ns() > w.chunk_end.ns()) w.chunk_end = t;
  w.chunk_index[conn].emplace_back(t, static_cast<std::uint32_t>(w.chunk.size()));
  put_record(w.chunk, {{"op", std::string(1, static_cast<char>(kOpMessage))}, {"conn", bytes32(conn)}, {"time", time_bytes(t)}},
             data);
  w.chunk_has_msgs = true;
  if (w.chunk.size() >= w.chunk_bytes) w.flush_chunk();
}

void BagWriter::close() {
  Impl& w = *impl_;
  if (w.closed) return;
  w.closed = true;
  w.flush_chunk();
  const auto index_pos = static_cast<std::uint64_t>(w.f.tellp());
  std::vector<std::uint8_t> rec;
  for (const auto& c : w.conns) {
    const auto r = w.conn_record(c);
    rec.insert(rec.end(), r.begin(), r.end());
  }
  for (const auto& info : w.infos) {
    std::vector<std::uint8_t> d;
    for (const auto& [conn, n] : info.counts) {
      put32(d, conn);
      put32(d, n);
    }
    put_record(rec, {{"op", std::string(1, static_cast<char>(kOpChunkInfo))}, {"ver", bytes32(1)},
                     {"chunk_pos", bytes64(info.pos)}, {"start_time", time_bytes(info.start)},
                     {"end_time", time_bytes(info.end)}, {"count", bytes32(static_cast<std::uint32_t>(info.counts.size()))}},
               d);
  }
  w.out(rec);
  w.f.seekp(static_cast<std::streamoff>(kMagic.size()));
  w.out(w.bag_header(index_pos));
  w.f.close();
  if (!w.f) throw BagError(w.path + ": close failed");
}

void to_hal(const RosLaserScan& m, hal::LaserScan& out) {
  out.header.frame_id = m.header.frame_id;
  out.header.seq = m.header.seq;
  out.angle_min_rad = m.angle_min;
  out.angle_increment_rad = m.angle_increment;
  out.range_min_m = m.range_min;
  out.range_max_m = m.range_max;
  out.time_increment_s = m.time_increment;
  out.ranges_m = m.ranges;
  out.intensities = m.intensities;
}

void to_hal(const RosOdometry& m, hal::Odometry& out) {
  out.header.frame_id = m.header.frame_id;
  out.header.seq = m.header.seq;
  out.x_m = m.pose.position.x();
  out.y_m = m.pose.position.y();
  const Eigen::Quaterniond& q = m.pose.orientation;
  out.yaw_rad = std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
  out.vx_m_s = m.linear.x();
  out.vy_m_s = m.linear.y();
  out.wz_rad_s = m.angular.z();
}

bool is_laser_scan_type(const std::string& t) { return t == "sensor_msgs/LaserScan"; }
bool is_odometry_type(const std::string& t) { return t == "nav_msgs/Odometry"; }
bool is_pose_array_type(const std::string& t) { return t == "geometry_msgs/PoseArray"; }
bool is_tf_type(const std::string& t) { return t == "tf/tfMessage" || t == "tf2_msgs/TFMessage"; }

}  // namespace att::drivers::replay
