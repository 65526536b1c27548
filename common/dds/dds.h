// RAII over Cyclone DDS's C API (0.10). One Participant per process role; typed Writer<M> and
// Reader<M> for the messages of messages.h, each in one partition, with its topic's QoS
// (qos.h); a WaitSet that blocks on readers with a timeout. C return codes become gtos::Error
// here, and only here (docs/layout.md#the-rules); the roles catch them at their top level.
//
// The domain is DDS_DOMAIN_DEFAULT unless $GTOS_DDS_DOMAIN is set (tests isolate themselves
// with their own domain); the network comes from $CYCLONEDDS_URI (deploy/dds/*.xml), and when
// that is unset from the shipped dds/loopback.xml (BusConfig()): one bus for every command.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <dds/dds.h>

#include "common/core/error.h"
#include "common/dds/messages.h"
#include "common/dds/qos.h"

namespace gtos::dds {

// This build's version string (announced by workers; the coordinator gives tasks only to its own).
const char* SoftwareVersion();

// Throws gtos::Error("<what>: <Cyclone's reason>") for a negative return code.
dds_return_t Check(dds_return_t rc, const std::string& what);

// The Cyclone config of this process: $CYCLONEDDS_URI, or, when it is unset, the shipped
// loopback config (DefaultDeployDir()/dds/loopback.xml, the one `gtos run` gives its processes),
// which is then put into CYCLONEDDS_URI once, before the first participant is created. So every
// command that joins the bus (run, worker, trainer, coordinator, monitor, pull-model, race
// --pull) is on the same bus unless told otherwise. "CYCLONEDDS_URI=<uri>" (+ " (the default)").
std::string BusConfig();

class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t h) : h_(h) {}
  ~Entity() { Reset(); }
  Entity(Entity&& o) noexcept : h_(o.h_) { o.h_ = 0; }
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      Reset();
      h_ = o.h_;
      o.h_ = 0;
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  dds_entity_t get() const { return h_; }

 private:
  void Reset() {
    if (h_ > 0) dds_delete(h_);
    h_ = 0;
  }
  dds_entity_t h_ = 0;
};

class Participant {
 public:
  Participant();  // domain from $GTOS_DDS_DOMAIN or the default; throws with a hint on failure
  dds_entity_t get() const { return participant_.get(); }
  dds_domainid_t domain() const { return domain_; }
  // "default" (the config's domain, 0 unless set) or the number from $GTOS_DDS_DOMAIN.
  std::string domain_label() const { return domain_ == DDS_DOMAIN_DEFAULT ? "default" : std::to_string(domain_); }
  // What this process listens on, for messages that nobody answered: "config CYCLONEDDS_URI=...,
  // domain N, partition P".
  std::string Listening(const std::string& partition) const;
  // Topics, publishers and subscribers are created once and shared by the readers/writers.
  dds_entity_t TopicFor(const char* name, const dds_topic_descriptor_t* desc, TopicKind kind);
  dds_entity_t Publisher(const std::string& partition);
  dds_entity_t Subscriber(const std::string& partition);

 private:
  dds_domainid_t domain_;
  Entity participant_;
  std::map<std::string, dds_entity_t> topics_, publishers_, subscribers_;  // children: deleted with it
};

template <class M>
class Writer {
 public:
  Writer(Participant& p, const std::string& partition) {
    const dds_entity_t topic = p.TopicFor(Topic<M>::kName, Topic<M>::Descriptor(), Topic<M>::kKind);
    const Qos q = TopicQos(Topic<M>::kKind);
    h_ = Entity(Check(dds_create_writer(p.Publisher(partition), topic, q.get(), nullptr),
                      std::string("create writer ") + Topic<M>::kName));
  }
  void Write(const M& m) {
    Topic<M>::WithC(m, [&](const typename Topic<M>::C& c) { Check(dds_write(h_.get(), &c), std::string("write ") + Topic<M>::kName); });
  }
  // Disposes the sample's instance (keyed topics): readers see NOT_ALIVE_DISPOSED.
  void Dispose(const M& m) {
    Topic<M>::WithC(m, [&](const typename Topic<M>::C& c) { Check(dds_dispose(h_.get(), &c), std::string("dispose ") + Topic<M>::kName); });
  }
  // Matched readers right now (for waiting until discovery completed).
  int MatchedReaders() const {
    dds_publication_matched_status_t st;
    Check(dds_get_publication_matched_status(h_.get(), &st), "publication matched status");
    return static_cast<int>(st.current_count);
  }
  dds_entity_t get() const { return h_.get(); }

 private:
  Entity h_;
};

template <class M>
struct Sample {
  M data;                 // only the key fields when !valid
  bool valid = false;     // false: an instance-state change (writer gone, disposed), no data
  bool alive = true;      // instance state ALIVE
  dds_instance_handle_t publication = 0;
};

template <class M>
class Reader {
 public:
  Reader(Participant& p, const std::string& partition) {
    const dds_entity_t topic = p.TopicFor(Topic<M>::kName, Topic<M>::Descriptor(), Topic<M>::kKind);
    const Qos q = TopicQos(Topic<M>::kKind);
    h_ = Entity(Check(dds_create_reader(p.Subscriber(partition), topic, q.get(), nullptr),
                      std::string("create reader ") + Topic<M>::kName));
  }
  // Takes everything available (in batches of up to 64), converting to C++ values.
  std::vector<Sample<M>> Take() {
    std::vector<Sample<M>> out;
    constexpr int kBatch = 64;
    void* buf[kBatch];
    dds_sample_info_t info[kBatch];
    for (;;) {
      for (auto& b : buf) b = nullptr;
      const dds_return_t n = Check(dds_take(h_.get(), buf, info, kBatch, kBatch), std::string("take ") + Topic<M>::kName);
      for (int i = 0; i < n; ++i) {
        Sample<M> s;
        s.data = Topic<M>::FromC(*static_cast<const typename Topic<M>::C*>(buf[i]));
        s.valid = info[i].valid_data;
        s.alive = info[i].instance_state == DDS_IST_ALIVE;
        s.publication = info[i].publication_handle;
        out.push_back(std::move(s));
      }
      if (n > 0) dds_return_loan(h_.get(), buf, n);
      if (n < kBatch) return out;
    }
  }
  int MatchedWriters() const {
    dds_subscription_matched_status_t st;
    Check(dds_get_subscription_matched_status(h_.get(), &st), "subscription matched status");
    return static_cast<int>(st.current_count);
  }
  dds_entity_t get() const { return h_.get(); }

 private:
  Entity h_;
};

// The participants (GUID as hex) of the readers matched by `writer` right now.
std::vector<std::string> MatchedReaderParticipants(dds_entity_t writer);
// The participants (GUID as hex) of the writers matched by `reader` right now.
std::vector<std::string> MatchedWriterParticipants(dds_entity_t reader);
// The participant (GUID as hex) of a writer matched by `reader` (a sample's publication handle);
// empty if unknown (the writer is gone).
std::string PublicationParticipant(dds_entity_t reader, dds_instance_handle_t publication);

// Blocks until one of the attached readers has data (or an instance-state change), or timeout.
class WaitSet {
 public:
  explicit WaitSet(Participant& p);
  void Attach(dds_entity_t reader);
  // Wakes a Wait() from another thread (a guard condition; thread-safe).
  void Wake();
  // true: something is readable; false: the timeout passed.
  bool Wait(double seconds);

 private:
  Entity ws_;
  Entity guard_;
  std::vector<dds_entity_t> conditions_;
};

}  // namespace gtos::dds
