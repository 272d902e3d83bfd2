#include "drivers/dds/dds.hpp"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "ros2_types.h"

namespace att::dds {

namespace {

struct HashEntry {
  const char* type;
  const char* hash;
};
constexpr HashEntry kHashes[] = {
#include "drivers/dds/type_hashes.inc"
};

[[noreturn]] void fail(const std::string& what, dds_return_t rc) {
  throw Error(what + ": " + dds_strretcode(rc));
}

}  // namespace

const char* to_string(Qos q) {
  switch (q) {
    case Qos::kSensor: return "best_effort, keep_last 5, volatile";
    case Qos::kDefault: return "reliable, keep_last 10, volatile";
    case Qos::kTf: return "reliable, keep_last 100, volatile";
    case Qos::kLatched: return "reliable, keep_last 1, transient_local";
  }
  return "?";
}

std::string_view type_hash(std::string_view ros_type) {
  for (const auto& e : kHashes)
    if (ros_type == e.type) return e.hash;
  return {};
}

Distro parse_distro(const std::string& name) {
  if (name == "humble") return Distro::kHumble;
  if (name == "iron") return Distro::kIron;
  if (name == "jazzy") return Distro::kJazzy;
  throw Error("unknown ROS distribution '" + name + "' (humble, iron, jazzy)");
}

dds_qos_t* make_qos(Qos q, std::string_view ros_type) {
  dds_qos_t* qos = dds_create_qos();
  const bool reliable = q != Qos::kSensor;
  dds_qset_reliability(qos, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  const int depth = q == Qos::kSensor ? 5 : q == Qos::kDefault ? 10 : q == Qos::kTf ? 100 : 1;
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_durability(qos, q == Qos::kLatched ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  const std::string_view h = type_hash(ros_type);
  if (!h.empty()) {
    const std::string ud = "typehash=" + std::string(h) + ";";
    dds_qset_userdata(qos, ud.data(), ud.size());
  }
  return qos;
}

Participant::Participant(const ParticipantOptions& o) {
  if (o.domain < 0 || o.domain > 232) throw Error("DDS domain id " + std::to_string(o.domain) + " is not 0..232");
  const auto domain = static_cast<dds_domainid_t>(o.domain);
  if (!o.config_file.empty()) {
    std::error_code ec;
    const auto abs = std::filesystem::absolute(o.config_file, ec);
    if (ec || !std::filesystem::is_regular_file(abs)) throw Error("DDS configuration " + o.config_file + " is not a file");
    const std::string uri = "file://" + abs.string();
    const dds_entity_t d = dds_create_domain(domain, uri.c_str());
    // PRECONDITION_NOT_MET: the domain exists in this process already (a second participant)
    if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET) fail("DDS configuration " + o.config_file, d);
  }
  dds_qos_t* qos = dds_create_qos();
  const std::string ud = "enclave=" + o.enclave + ";";
  dds_qset_userdata(qos, ud.data(), ud.size());
  pp_ = dds_create_participant(domain, qos, nullptr);
  dds_delete_qos(qos);
  if (pp_ < 0) fail("DDS participant on domain " + std::to_string(o.domain), pp_);
}

Participant::~Participant() {
  if (pp_ > 0) dds_delete(pp_);
}

namespace {
struct Failures {
  std::mutex mu;
  std::map<std::string, std::pair<std::uint64_t, std::string>> by_topic;
};
Failures& failures() {
  static Failures* f = new Failures;  // never destroyed: Cyclone may log during exit
  return *f;
}
// Cyclone's log sink: counts "deserialization <topic>/<type> failed (<why>)" warnings, and
// writes every message to stderr as the default sink does
void log_sink(void*, const dds_log_data_t* d) {
  std::fwrite(d->message - d->hdrsize, 1, d->size + d->hdrsize, stderr);
  if (d->size == 0 || d->message[d->size - 1] != '\n') std::fputc('\n', stderr);
  const std::string_view m(d->message, d->size);
  const auto a = m.find("deserialization ");
  const auto b = m.find(" failed (", a);
  if (a == std::string_view::npos || b == std::string_view::npos) return;
  const std::string_view topic_type = m.substr(a + 16, b - a - 16);
  const auto slash = topic_type.rfind('/');
  if (slash == std::string_view::npos) return;
  std::string_view why = m.substr(b + 9);
  if (const auto e = why.rfind(')'); e != std::string_view::npos) why = why.substr(0, e);
  auto& f = failures();
  std::lock_guard<std::mutex> l(f.mu);
  auto& e = f.by_topic[std::string(topic_type.substr(0, slash))];
  ++e.first;
  e.second = std::string(why);
}
}  // namespace

std::uint64_t deserialization_failures(const std::string& dds_topic, std::string* last_reason) {
  auto& f = failures();
  std::lock_guard<std::mutex> l(f.mu);
  const auto it = f.by_topic.find(dds_topic);
  if (it == f.by_topic.end()) return 0;
  if (last_reason) *last_reason = it->second.second;
  return it->second.first;
}

std::shared_ptr<Participant> shared_participant(const ParticipantOptions& o) {
  static std::mutex mu;
  static std::weak_ptr<Participant> one;
  static ParticipantOptions one_options;
  std::lock_guard<std::mutex> l(mu);
  if (auto p = one.lock()) {
    if (o.domain != one_options.domain || o.config_file != one_options.config_file || o.enclave != one_options.enclave)
      throw Error("a DDS participant on domain " + std::to_string(one_options.domain) + " with configuration '" +
                  one_options.config_file + "' exists in this process; domain " + std::to_string(o.domain) +
                  " with '" + o.config_file + "' asked for (ros2.domain_id / ros2.dds_config serve the sink and the "
                  "ros2 drivers alike)");
    return p;
  }
  static const bool sink = [] {
    dds_set_log_sink(&log_sink, nullptr);
    return true;
  }();
  (void)sink;
  auto p = std::make_shared<Participant>(o);
  one = p;
  one_options = o;
  return p;
}

Gid Participant::gid_of(dds_entity_t e) {
  dds_guid_t g;
  Gid out{};
  if (dds_get_guid(e, &g) == DDS_RETCODE_OK) std::memcpy(out.data(), g.v, out.size());
  return out;
}

dds_entity_t Participant::topic(const std::string& name, const dds_topic_descriptor_t* desc) {
  auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  const dds_entity_t t = dds_create_topic(pp_, desc, name.c_str(), nullptr, nullptr);
  if (t < 0) fail("DDS topic " + name, t);
  topics_[name] = t;
  return t;
}

dds_entity_t Participant::writer(const std::string& dds_topic, const dds_topic_descriptor_t* desc,
                                 std::string_view ros_type, Qos q) {
  dds_qos_t* qos = make_qos(q, ros_type);
  const dds_entity_t w = dds_create_writer(pp_, topic(dds_topic, desc), qos, nullptr);
  dds_delete_qos(qos);
  if (w < 0) fail("DDS writer on " + dds_topic, w);
  writers_.push_back(w);
  return w;
}

dds_entity_t Participant::reader(const std::string& dds_topic, const dds_topic_descriptor_t* desc,
                                 std::string_view ros_type, Qos q) {
  dds_qos_t* qos = make_qos(q, ros_type);
  const dds_entity_t r = dds_create_reader(pp_, topic(dds_topic, desc), qos, nullptr);
  dds_delete_qos(qos);
  if (r < 0) fail("DDS reader on " + dds_topic, r);
  readers_.push_back(r);
  return r;
}

int matched_readers(dds_entity_t writer) {
  dds_publication_matched_status_t st;
  if (dds_get_publication_matched_status(writer, &st) != DDS_RETCODE_OK) return -1;
  return static_cast<int>(st.current_count);
}

int matched_writers(dds_entity_t reader) {
  dds_subscription_matched_status_t st;
  if (dds_get_subscription_matched_status(reader, &st) != DDS_RETCODE_OK) return -1;
  return static_cast<int>(st.current_count);
}

long samples_lost(dds_entity_t reader) {
  dds_sample_lost_status_t st;
  if (dds_get_sample_lost_status(reader, &st) != DDS_RETCODE_OK) return -1;
  return static_cast<long>(st.total_count);
}

long samples_rejected(dds_entity_t reader) {
  dds_sample_rejected_status_t st;
  if (dds_get_sample_rejected_status(reader, &st) != DDS_RETCODE_OK) return -1;
  return static_cast<long>(st.total_count);
}

// ---- the node graph ----
//
// Humble's Gid is 24 bytes, Iron's 16: two IDL types (rmw_dds_common and
// rmw_dds_common_humble). The Humble one goes on the wire under the real type name, as a
// copy of its descriptor with the name changed and without XTypes type information
// (which would carry the other name); peers then match it by name, as rmw layers do.

namespace {
dds_topic_descriptor_t humble_descriptor() {
  const dds_topic_descriptor_t& s = rmw_dds_common_humble_msg_dds__ParticipantEntitiesInfo__desc;
  return dds_topic_descriptor_t{s.m_size,  s.m_align, s.m_flagset & ~DDS_TOPIC_XTYPES_METADATA,
                                s.m_nkeys, "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_",
                                s.m_keys,  s.m_nops,  s.m_ops, s.m_meta, {nullptr, 0}, {nullptr, 0},
                                s.restrict_data_representation};
}
const dds_topic_descriptor_t kHumbleInfo = humble_descriptor();

template <class GidT, class NodeT, class SeqGid, class SeqNode, class InfoT>
void write_info(dds_entity_t wr, const Participant& p, const std::string& ns, const std::string& name) {
  auto to_gid = [](const Gid& g) {
    GidT out{};
    std::memcpy(out.data, g.data(), g.size());  // zero-padded to 24 on Humble, as rmw_cyclonedds does
    return out;
  };
  std::vector<GidT> rd, wr_gids;
  for (auto e : p.readers()) rd.push_back(to_gid(Participant::gid_of(e)));
  for (auto e : p.writers()) wr_gids.push_back(to_gid(Participant::gid_of(e)));
  NodeT node{};
  std::snprintf(node.node_namespace, sizeof node.node_namespace, "%s", ns.c_str());  // string<=256
  std::snprintf(node.node_name, sizeof node.node_name, "%s", name.c_str());
  node.reader_gid_seq = SeqGid{static_cast<uint32_t>(rd.size()), static_cast<uint32_t>(rd.size()), rd.data(), false};
  node.writer_gid_seq =
      SeqGid{static_cast<uint32_t>(wr_gids.size()), static_cast<uint32_t>(wr_gids.size()), wr_gids.data(), false};
  InfoT info{};
  info.gid = to_gid(p.gid());
  info.node_entities_info_seq = SeqNode{1, 1, &node, false};
  const dds_return_t rc = dds_write(wr, &info);
  if (rc != DDS_RETCODE_OK) fail("ros_discovery_info", rc);
}
}  // namespace

const dds_topic_descriptor_t* discovery_descriptor(Distro d) {
  return d == Distro::kHumble ? &kHumbleInfo : &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc;
}

Graph::Graph(Participant& p, Distro d, std::string node_namespace, std::string node_name)
    : p_(p), distro_(d), ns_(std::move(node_namespace)), name_(std::move(node_name)) {
  if (ns_.empty() || ns_[0] != '/' || ns_.size() > 256) throw Error("node namespace '" + ns_ + "' is not absolute (/...) or longer than 256");
  if (name_.empty() || name_.size() > 256) throw Error("node name '" + name_ + "' is empty or longer than 256");
  wr_ = p_.writer("ros_discovery_info", discovery_descriptor(d), "rmw_dds_common/msg/ParticipantEntitiesInfo", Qos::kLatched);
}

void Graph::publish() {
  if (distro_ == Distro::kHumble) {
    write_info<rmw_dds_common_humble_msg_dds__Gid_, rmw_dds_common_humble_msg_dds__NodeEntitiesInfo_,
               dds_sequence_rmw_dds_common_humble_msg_dds__Gid_,
               dds_sequence_rmw_dds_common_humble_msg_dds__NodeEntitiesInfo_,
               rmw_dds_common_humble_msg_dds__ParticipantEntitiesInfo_>(wr_, p_, ns_, name_);
  } else {
    write_info<rmw_dds_common_msg_dds__Gid_, rmw_dds_common_msg_dds__NodeEntitiesInfo_,
               dds_sequence_rmw_dds_common_msg_dds__Gid_, dds_sequence_rmw_dds_common_msg_dds__NodeEntitiesInfo_,
               rmw_dds_common_msg_dds__ParticipantEntitiesInfo_>(wr_, p_, ns_, name_);
  }
}

}  // namespace att::dds
