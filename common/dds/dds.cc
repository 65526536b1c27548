#include "common/dds/dds.h"

#include <algorithm>
#include <cstdlib>
#include <mutex>

#include "common/core/install_dirs.h"

namespace gtos::dds {

const char* SoftwareVersion() { return GTOS_SOFTWARE_VERSION; }

dds_return_t Check(dds_return_t rc, const std::string& what) {
  if (rc < 0) throw Error(what + ": " + dds_strretcode(rc));
  return rc;
}

namespace {
bool g_defaulted_uri = false;  // CYCLONEDDS_URI was unset: BusConfig() set it to the shipped loopback.xml

void UseDefaultConfigIfUnset() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* uri = std::getenv("CYCLONEDDS_URI");
    if (uri != nullptr && *uri != '\0') return;
    const std::string def = "file://" + (DefaultDeployDir() / "dds" / "loopback.xml").lexically_normal().string();
    setenv("CYCLONEDDS_URI", def.c_str(), 1);
    g_defaulted_uri = true;
  });
}

dds_domainid_t DomainFromEnv() {
  const char* d = std::getenv("GTOS_DDS_DOMAIN");
  if (d == nullptr || *d == '\0') return DDS_DOMAIN_DEFAULT;
  char* end = nullptr;
  const long v = std::strtol(d, &end, 10);
  if (*end != '\0' || v < 0 || v > 232) throw Error("GTOS_DDS_DOMAIN='" + std::string(d) + "': not a domain id in [0, 232]");
  return static_cast<dds_domainid_t>(v);
}
}  // namespace

std::string BusConfig() {
  UseDefaultConfigIfUnset();
  const char* uri = std::getenv("CYCLONEDDS_URI");
  return std::string("CYCLONEDDS_URI=") + (uri != nullptr ? uri : "") + (g_defaulted_uri ? " (the default)" : "");
}

Participant::Participant() : domain_(DomainFromEnv()) {
  const std::string config = BusConfig();
  const dds_entity_t p = dds_create_participant(domain_, nullptr, nullptr);
  if (p < 0) {
    throw Error(std::string("cannot create a DDS participant (") + dds_strretcode(p) + "): check " + config +
                " — a bad config file, a missing interface, or more than MaxAutoParticipantIndex processes");
  }
  participant_ = Entity(p);
}

std::string Participant::Listening(const std::string& partition) const {
  dds_domainid_t id = domain_;
  dds_get_domainid(participant_.get(), &id);
  return "config " + BusConfig() + ", domain " + std::to_string(id) + ", partition " + partition;
}

dds_entity_t Participant::TopicFor(const char* name, const dds_topic_descriptor_t* desc, TopicKind kind) {
  const auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  const Qos q = TopicQos(kind);
  const dds_entity_t t = Check(dds_create_topic(get(), desc, name, q.get(), nullptr), std::string("create topic ") + name);
  topics_[name] = t;
  return t;
}

dds_entity_t Participant::Publisher(const std::string& partition) {
  const auto it = publishers_.find(partition);
  if (it != publishers_.end()) return it->second;
  const Qos q = PartitionQos(partition);
  const dds_entity_t pub = Check(dds_create_publisher(get(), q.get(), nullptr), "create publisher " + partition);
  publishers_[partition] = pub;
  return pub;
}

dds_entity_t Participant::Subscriber(const std::string& partition) {
  const auto it = subscribers_.find(partition);
  if (it != subscribers_.end()) return it->second;
  const Qos q = PartitionQos(partition);
  const dds_entity_t sub = Check(dds_create_subscriber(get(), q.get(), nullptr), "create subscriber " + partition);
  subscribers_[partition] = sub;
  return sub;
}

namespace {
std::string GuidHex(const dds_guid_t& g) {
  static const char* kHex = "0123456789abcdef";
  std::string s;
  for (unsigned char b : g.v) {
    s += kHex[b >> 4];
    s += kHex[b & 15];
  }
  return s;
}

// The participants of the endpoints `get` lists for `entity` (matched subscriptions of a writer
// or publications of a reader), `data` describing each.
template <class List, class Data>
std::vector<std::string> MatchedParticipants(dds_entity_t entity, List get, Data data, const char* what) {
  std::vector<dds_instance_handle_t> ih(64);
  dds_return_t n = Check(get(entity, ih.data(), ih.size()), what);
  if (n > static_cast<dds_return_t>(ih.size())) {
    ih.resize(static_cast<std::size_t>(n) * 2);
    n = Check(get(entity, ih.data(), ih.size()), what);
  }
  std::vector<std::string> out;
  for (int i = 0; i < std::min<int>(n, static_cast<int>(ih.size())); ++i) {
    dds_builtintopic_endpoint_t* ep = data(entity, ih[static_cast<std::size_t>(i)]);
    if (ep == nullptr) continue;
    out.push_back(GuidHex(ep->participant_key));
    dds_builtintopic_free_endpoint(ep);
  }
  return out;
}

}  // namespace

std::vector<std::string> MatchedReaderParticipants(dds_entity_t writer) {
  return MatchedParticipants(writer, dds_get_matched_subscriptions, dds_get_matched_subscription_data,
                             "matched subscriptions");
}

std::vector<std::string> MatchedWriterParticipants(dds_entity_t reader) {
  return MatchedParticipants(reader, dds_get_matched_publications, dds_get_matched_publication_data,
                             "matched publications");
}

std::string PublicationParticipant(dds_entity_t reader, dds_instance_handle_t publication) {
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, publication);
  if (ep == nullptr) return {};
  std::string s = GuidHex(ep->participant_key);
  dds_builtintopic_free_endpoint(ep);
  return s;
}

WaitSet::WaitSet(Participant& p)
    : ws_(Check(dds_create_waitset(p.get()), "create waitset")),
      guard_(Check(dds_create_guardcondition(p.get()), "create guard condition")) {
  Check(dds_waitset_attach(ws_.get(), guard_.get(), 0), "attach guard condition");
}

void WaitSet::Wake() { dds_set_guardcondition(guard_.get(), true); }

void WaitSet::Attach(dds_entity_t reader) {
  const dds_entity_t rc = Check(dds_create_readcondition(reader, DDS_ANY_STATE), "create read condition");
  conditions_.push_back(rc);
  Check(dds_waitset_attach(ws_.get(), rc, reader), "attach to waitset");
}

bool WaitSet::Wait(double seconds) {
  const dds_return_t n = Check(dds_waitset_wait(ws_.get(), nullptr, 0, static_cast<dds_duration_t>(seconds * 1e9)), "wait");
  bool woken = false;
  dds_take_guardcondition(guard_.get(), &woken);
  return n > 0;
}

}  // namespace gtos::dds
