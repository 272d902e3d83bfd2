#include "tests/dds/fastdds_peer.hpp"

#include <cstring>
#include <map>
#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace att::testing {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

struct Raw {
  std::vector<std::uint8_t> bytes;
};

/// Raw CDR under a type name: what arrives is kept byte for byte.
class RawType : public fdds::TopicDataType {
 public:
  explicit RawType(const std::string& name) {
    setName(name.c_str());
    m_typeSize = 4u << 20;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const auto& b = static_cast<Raw*>(data)->bytes;
    if (b.size() > payload->max_size) return false;
    if (!b.empty()) std::memcpy(payload->data, b.data(), b.size());  // an empty sample: no bytes (and b.data() may be null)
    payload->length = static_cast<uint32_t>(b.size());
    return true;
  }
  bool deserialize(SerializedPayload_t* payload, void* data) override {
    static_cast<Raw*>(data)->bytes.assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto n = static_cast<uint32_t>(static_cast<Raw*>(data)->bytes.size());
    return [n] { return n; };
  }
  void* createData() override { return new Raw; }
  void deleteData(void* data) override { delete static_cast<Raw*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

void apply(PeerQos q, fdds::ReliabilityQosPolicy& rel, fdds::HistoryQosPolicy& hist, fdds::DurabilityQosPolicy& dur) {
  rel.kind = q == PeerQos::kSensor ? fdds::BEST_EFFORT_RELIABILITY_QOS : fdds::RELIABLE_RELIABILITY_QOS;
  hist.kind = fdds::KEEP_LAST_HISTORY_QOS;
  hist.depth = q == PeerQos::kSensor ? 5 : q == PeerQos::kDefault ? 10 : q == PeerQos::kTf ? 100 : 1;
  dur.kind = q == PeerQos::kLatched ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
}

struct Listener : fdds::DataReaderListener {
  mutable std::mutex mu;
  std::vector<RawSample> got;
  void on_data_available(fdds::DataReader* r) override {
    Raw raw;
    fdds::SampleInfo info;
    while (r->take_next_sample(&raw, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> l(mu);
      got.push_back({raw.bytes, std::chrono::system_clock::now()});
    }
  }
};

}  // namespace

struct FastDdsPeer::Impl {
  fdds::DomainParticipant* pp = nullptr;
  fdds::Subscriber* sub = nullptr;
  fdds::Publisher* pub = nullptr;
  std::map<std::string, fdds::Topic*> topics;
  std::vector<std::unique_ptr<Listener>> listeners;
  std::vector<fdds::DataReader*> readers;
  std::vector<fdds::DataWriter*> writers;

  fdds::Topic* topic(const std::string& name, const std::string& type) {
    auto it = topics.find(name);
    if (it != topics.end()) return it->second;
    if (!pp->find_type(type)) {
      fdds::TypeSupport ts(new RawType(type));
      if (ts.register_type(pp) != ReturnCode_t::RETCODE_OK) throw std::runtime_error("fastdds: cannot register " + type);
    }
    auto* t = pp->create_topic(name, type, fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw std::runtime_error("fastdds: cannot create topic " + name);
    topics[name] = t;
    return t;
  }
};

FastDdsPeer::FastDdsPeer(int domain, const std::string& profiles_xml) : impl_(std::make_unique<Impl>()) {
  auto* f = fdds::DomainParticipantFactory::get_instance();
  if (f->load_XML_profiles_file(profiles_xml) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("fastdds: cannot load " + profiles_xml);
  impl_->pp = f->create_participant_with_profile(static_cast<fdds::DomainId_t>(domain), "loopback");
  if (!impl_->pp) throw std::runtime_error("fastdds: no participant on domain " + std::to_string(domain));
  impl_->sub = impl_->pp->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  impl_->pub = impl_->pp->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
}

FastDdsPeer::~FastDdsPeer() {
  if (impl_->pp) {
    impl_->pp->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(impl_->pp);
  }
}

int FastDdsPeer::subscribe(const std::string& topic, const std::string& type, PeerQos q) {
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  apply(q, qos.reliability(), qos.history(), qos.durability());
  auto l = std::make_unique<Listener>();
  auto* r = impl_->sub->create_datareader(impl_->topic(topic, type), qos, l.get());
  if (!r) throw std::runtime_error("fastdds: cannot create a reader on " + topic);
  impl_->listeners.push_back(std::move(l));
  impl_->readers.push_back(r);
  return static_cast<int>(impl_->readers.size()) - 1;
}

std::vector<RawSample> FastDdsPeer::samples(int reader) const {
  const auto& l = *impl_->listeners.at(static_cast<std::size_t>(reader));
  std::lock_guard<std::mutex> g(l.mu);
  return l.got;
}

int FastDdsPeer::matched_writers(int reader) const {
  fdds::SubscriptionMatchedStatus st;
  impl_->readers.at(static_cast<std::size_t>(reader))->get_subscription_matched_status(st);
  return st.current_count;
}

int FastDdsPeer::advertise(const std::string& topic, const std::string& type, PeerQos q) {
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  apply(q, qos.reliability(), qos.history(), qos.durability());
  auto* w = impl_->pub->create_datawriter(impl_->topic(topic, type), qos);
  if (!w) throw std::runtime_error("fastdds: cannot create a writer on " + topic);
  impl_->writers.push_back(w);
  return static_cast<int>(impl_->writers.size()) - 1;
}

bool FastDdsPeer::write(int writer, const std::vector<std::uint8_t>& bytes) {
  Raw raw{bytes};
  return impl_->writers.at(static_cast<std::size_t>(writer))->write(&raw);
}

int FastDdsPeer::matched_readers(int writer) const {
  fdds::PublicationMatchedStatus st;
  impl_->writers.at(static_cast<std::size_t>(writer))->get_publication_matched_status(st);
  return st.current_count;
}

}  // namespace att::testing
