// gtos_dds_probe: a tiny Cyclone DDS program for the deployment tests (DDS Security, network
// namespaces) and for checking the XML configs of deploy/dds/. Whatever configuration it runs
// under comes from CYCLONEDDS_URI, as for the real processes.
//
//   gtos_dds_probe create                      create a participant (validates CYCLONEDDS_URI)
//   gtos_dds_probe pub --origin NAME ...       write a sample every --period-ms for --duration s
//   gtos_dds_probe sub ...                     read for --duration s, then report what arrived
//
// Output (stdout, one line each, parsed by the test scripts):
//   sample t=EPOCH_S seq=N origin=NAME         (sub --log-samples, per sample)
//   published n=N matched=M                    (pub, at the end)
//   received total=N matched=M origins=a:3,b:0 (sub, at the end)
// Exit status: 0 done; 1 usage; 2 participant creation failed (bad config, bad credentials);
// 3 topic, reader or writer refused (e.g. not allowed by the DDS Security permissions).
#include <dds/dds.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <string_view>
#include <thread>

#include "probe.h"

namespace {

struct Options {
  std::string mode;
  std::string topic = "gtos_model";
  std::string partition = "gtos";
  std::string origin = "probe";
  dds_domainid_t domain = DDS_DOMAIN_DEFAULT;
  double duration_s = 5.0;
  int period_ms = 100;
  int size = 64;
  bool log_samples = false;
};

void usage(FILE* out) {
  std::fputs(
      "usage: gtos_dds_probe create|pub|sub [--domain N] [--topic NAME] [--partition P]\n"
      "                      [--origin NAME] [--duration S] [--period-ms MS] [--size BYTES]\n"
      "                      [--log-samples]\n"
      "The Cyclone configuration comes from CYCLONEDDS_URI.\n",
      out);
}

bool parse(int argc, char** argv, Options& o) {
  if (argc < 2) return false;
  o.mode = argv[1];
  if (o.mode != "create" && o.mode != "pub" && o.mode != "sub") return false;
  for (int i = 2; i < argc; ++i) {
    std::string_view a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--log-samples") {
      o.log_samples = true;
      continue;
    }
    if (!(v = value())) return false;
    if (a == "--domain") o.domain = static_cast<dds_domainid_t>(std::strtoul(v, nullptr, 10));
    else if (a == "--topic") o.topic = v;
    else if (a == "--partition") o.partition = v;
    else if (a == "--origin") o.origin = v;
    else if (a == "--duration") o.duration_s = std::strtod(v, nullptr);
    else if (a == "--period-ms") o.period_ms = std::atoi(v);
    else if (a == "--size") o.size = std::atoi(v);
    else return false;
  }
  return true;
}

double now_epoch_s() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

int fail(int code, const char* what, dds_return_t rc) {
  std::fprintf(stderr, "gtos_dds_probe: %s failed: %s\n", what, dds_strretcode(rc));
  std::fflush(stdout);
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    usage(stdout);
    return 0;
  }
  if (!parse(argc, argv, o)) {
    usage(stderr);
    return 1;
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);

  const dds_entity_t participant = dds_create_participant(o.domain, nullptr, nullptr);
  if (participant < 0) return fail(2, "dds_create_participant", participant);
  if (o.mode == "create") {
    std::printf("participant created\n");
    dds_delete(participant);
    return 0;
  }

  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  const char* partitions[] = {o.partition.c_str()};
  dds_qset_partition(qos, 1, partitions);

  int code = 0;
  const dds_entity_t topic =
      dds_create_topic(participant, &gtos_probe_Sample_desc, o.topic.c_str(), qos, nullptr);
  if (topic < 0) {
    code = fail(3, "dds_create_topic", topic);
  } else if (o.mode == "pub") {
    const dds_entity_t writer = dds_create_writer(participant, topic, qos, nullptr);
    if (writer < 0) {
      code = fail(3, "dds_create_writer", writer);
    } else {
      std::string blob(static_cast<size_t>(o.size), 'x');
      gtos_probe_Sample s{};
      s.name = const_cast<char*>("model");
      s.origin = const_cast<char*>(o.origin.c_str());
      s.blob._buffer = reinterpret_cast<uint8_t*>(blob.data());
      s.blob._length = s.blob._maximum = static_cast<uint32_t>(blob.size());
      s.blob._release = false;
      const double end = now_epoch_s() + o.duration_s;
      uint32_t n = 0;
      while (now_epoch_s() < end) {
        s.seq = n;
        if (dds_write(writer, &s) == DDS_RETCODE_OK) ++n;
        std::this_thread::sleep_for(std::chrono::milliseconds(o.period_ms));
      }
      dds_publication_matched_status_t st{};
      dds_get_publication_matched_status(writer, &st);
      std::printf("published n=%u matched=%u\n", n, st.total_count);
    }
  } else {
    const dds_entity_t reader = dds_create_reader(participant, topic, qos, nullptr);
    if (reader < 0) {
      code = fail(3, "dds_create_reader", reader);
    } else {
      const dds_entity_t ws = dds_create_waitset(participant);
      const dds_entity_t rc = dds_create_readcondition(reader, DDS_ANY_STATE);
      dds_waitset_attach(ws, rc, 0);
      std::map<std::string, unsigned> origins;
      unsigned total = 0;
      const double end = now_epoch_s() + o.duration_s;
      void* samples[16] = {};
      dds_sample_info_t infos[16];
      for (double t = now_epoch_s(); t < end; t = now_epoch_s()) {
        const auto wait_ms = static_cast<int64_t>(std::min(100.0, (end - t) * 1e3)) + 1;
        dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(wait_ms));
        for (;;) {
          const dds_return_t k = dds_take(reader, samples, infos, 16, 16);
          if (k <= 0) break;
          for (int i = 0; i < k; ++i) {
            if (!infos[i].valid_data) continue;
            const auto* s = static_cast<const gtos_probe_Sample*>(samples[i]);
            ++total;
            ++origins[s->origin];
            if (o.log_samples)
              std::printf("sample t=%.3f seq=%u origin=%s\n", now_epoch_s(), s->seq, s->origin);
          }
          dds_return_loan(reader, samples, k);
        }
      }
      dds_subscription_matched_status_t st{};
      dds_get_subscription_matched_status(reader, &st);
      std::string list;
      for (const auto& [name, count] : origins)
        list += (list.empty() ? "" : ",") + name + ":" + std::to_string(count);
      std::printf("received total=%u matched=%u origins=%s\n", total, st.total_count,
                  list.empty() ? "-" : list.c_str());
    }
  }
  dds_delete_qos(qos);
  dds_delete(participant);
  return code;
}
