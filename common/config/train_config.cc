#include "common/config/train_config.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <variant>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/core/strict_yaml.h"
#include "common/io/sha256.h"

namespace gtos::config {
namespace {

constexpr const char* kSection = "train";

struct IntRange {
  int* v;
  int lo, hi;
};
struct DoubleRange {
  double* v;
  double lo, hi;
};
struct IntList {
  std::vector<int>* v;
  int lo, hi;
};
using Target = std::variant<IntRange, DoubleRange, std::uint64_t*, bool*, std::string*, IntList>;

struct Field {
  const char* key;
  Target target;
};

// The one list of the section's keys, read by the parser, the range check and the writer.
std::vector<Field> Fields(TrainConfig& c) {
  return {
      {"seed", &c.seed},
      {"hidden", IntList{&c.hidden, 1, 1 << 16}},
      {"activation", &c.activation},
      {"loss", &c.loss},
      {"lr", DoubleRange{&c.lr, 1e-12, 10.0}},
      {"batch_size", IntRange{&c.batch_size, 1, 1 << 20}},
      {"epochs", IntRange{&c.epochs, 1, 1000000}},
      {"adam_beta1", DoubleRange{&c.adam_beta1, 0.0, 0.999999}},
      {"adam_beta2", DoubleRange{&c.adam_beta2, 0.0, 0.999999999}},
      {"adam_eps", DoubleRange{&c.adam_eps, 0.0, 1.0}},
      {"plateau_factor", DoubleRange{&c.plateau_factor, 0.0, 0.999999}},
      {"plateau_patience", IntRange{&c.plateau_patience, 0, 1000000}},
      {"plateau_threshold", DoubleRange{&c.plateau_threshold, 0.0, 1.0}},
      {"plateau_cooldown", IntRange{&c.plateau_cooldown, 0, 1000000}},
      {"plateau_min_lr", DoubleRange{&c.plateau_min_lr, 0.0, 10.0}},
      {"early_stop_patience", IntRange{&c.early_stop_patience, 0, 1000000}},
      {"restore_best", &c.restore_best},
      {"val_fraction", DoubleRange{&c.val_fraction, 0.01, 0.9}},
      {"standardize", &c.standardize},
      {"slices", IntRange{&c.slices, 1, 64}},
      {"weight_decay", DoubleRange{&c.weight_decay, 0.0, 10.0}},
      {"target_center", &c.target_center},
      {"target_baseline", &c.target_baseline},
      {"select_fraction", DoubleRange{&c.select_fraction, 0.0, 0.9}},
      {"select_by", &c.select_by},
  };
}

template <class T>
T As(const YAML::Node& v, const std::string& key, const char* expected) {
  try {
    return v.as<T>();
  } catch (const YAML::Exception&) {
    throw Error(key + ": expected " + expected + ", got '" + (v.IsScalar() ? yaml::Quote(v.Scalar()) : std::string("a list/map")) +
                "'");
  }
}

void CheckInt(const std::string& key, int v, int lo, int hi) {
  if (v < lo || v > hi) {
    throw Error(key + " = " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

// Reads one value into its field (type and range checked); `key` is "<file>: train.<name>".
void ReadField(const YAML::Node& v, const Field& f, const std::string& key) {
  if (!std::holds_alternative<IntList>(f.target) && !v.IsScalar()) throw Error(key + ": expected a scalar value");
  std::visit(
      [&](auto&& t) {
        using T = std::decay_t<decltype(t)>;
        if constexpr (std::is_same_v<T, IntRange>) {
          *t.v = As<int>(v, key, "an integer");
          CheckInt(key, *t.v, t.lo, t.hi);
        } else if constexpr (std::is_same_v<T, DoubleRange>) {
          *t.v = As<double>(v, key, "a number");
          if (!std::isfinite(*t.v) || *t.v < t.lo || *t.v > t.hi) {
            throw Error(key + " = " + FormatExact(*t.v) + " is outside [" + FormatExact(t.lo) + ", " + FormatExact(t.hi) + "]");
          }
        } else if constexpr (std::is_same_v<T, std::uint64_t*>) {
          const std::string s = v.Scalar();
          bool ok = !s.empty() && s.size() <= 19;
          for (char ch : s) ok = ok && ch >= '0' && ch <= '9';
          if (!ok) throw Error(key + ": expected an integer in [0, 9223372036854775807], got '" + yaml::Quote(s) + "'");
          *t = std::stoull(s);
        } else if constexpr (std::is_same_v<T, bool*>) {
          *t = As<bool>(v, key, "true or false");
        } else if constexpr (std::is_same_v<T, std::string*>) {
          *t = v.Scalar();
        } else {  // IntList
          if (!v.IsSequence()) throw Error(key + ": expected a list of integers, e.g. [2048] ([] = a linear model)");
          t.v->clear();
          for (const YAML::Node& e : v) {
            t.v->push_back(As<int>(e, key, "a list of integers"));
            CheckInt(key, t.v->back(), t.lo, t.hi);
          }
        }
      },
      f.target);
}

std::string WriteField(const Field& f) {
  return std::visit(
      [](auto&& t) -> std::string {
        using T = std::decay_t<decltype(t)>;
        if constexpr (std::is_same_v<T, IntRange>) {
          return std::to_string(*t.v);
        } else if constexpr (std::is_same_v<T, DoubleRange>) {
          return FormatExact(*t.v);
        } else if constexpr (std::is_same_v<T, std::uint64_t*>) {
          return std::to_string(*t);
        } else if constexpr (std::is_same_v<T, bool*>) {
          return *t ? "true" : "false";
        } else if constexpr (std::is_same_v<T, std::string*>) {
          return "\"" + *t + "\"";  // names only: no quotes or backslashes to escape
        } else {
          std::string s = "[";
          for (std::size_t i = 0; i < t.v->size(); ++i) s += (i ? ", " : "") + std::to_string((*t.v)[i]);
          return s + "]";
        }
      },
      f.target);
}

}  // namespace

double MemoryBudgetBytes() {
  if (const char* e = std::getenv("GTOS_MEMORY_BUDGET_GIB"); e != nullptr && *e != '\0') {
    char* end = nullptr;
    const double gib = std::strtod(e, &end);
    if (end == e || *end != '\0' || !std::isfinite(gib) || !(gib > 0.0)) {
      throw Error("GTOS_MEMORY_BUDGET_GIB='" + yaml::Quote(e) + "': expected a positive number of GiB");
    }
    return gib * 1073741824.0;
  }
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 16.0 * 1073741824.0;
}

std::string BytesText(double bytes) {
  static const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 6) {
    bytes /= 1024.0;
    ++u;
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, bytes >= 1e6 ? "%.3g %s" : "%.1f %s", bytes, kUnits[u]);
  return buf;
}

double EstimateModelBytes(const TrainConfig& c, int inputs) {
  // Doubles throughout: the products of in-range values overflow no integer type here.
  double params = 0.0, widths = inputs + 1.0;
  double prev = inputs;
  for (int h : c.hidden) {
    params += (prev + 1.0) * h;
    widths += h;
    prev = h;
  }
  params += prev + 1.0;
  const double per_param = 4.0 * (5.0 + c.slices);  // float weights, grad, Adam m and v, best copy; a grad per slice
  const double batch = 4.0 * 3.0 * c.batch_size * widths;  // activations, pre-activations, their gradients
  return params * per_param + batch;
}

nn::MlpSpec TrainConfig::Spec(int inputs) const {
  nn::MlpSpec s;
  s.sizes = {inputs};
  s.sizes.insert(s.sizes.end(), hidden.begin(), hidden.end());
  s.sizes.push_back(1);
  s.activation = nn::ParseActivation(activation, "train.activation");
  return s;
}

nn::TrainOptions TrainConfig::Options(int threads) const {
  nn::TrainOptions o;
  o.loss = nn::ParseLoss(loss, "train.loss");
  o.lr = lr;
  o.batch_size = batch_size;
  o.epochs = epochs;
  o.adam = {adam_beta1, adam_beta2, adam_eps, weight_decay};
  o.plateau.factor = plateau_factor;
  o.plateau.patience = plateau_patience;
  o.plateau.threshold = plateau_threshold;
  o.plateau.cooldown = plateau_cooldown;
  o.plateau.min_lr = plateau_min_lr;
  o.early_stop_patience = early_stop_patience;
  o.restore_best = restore_best;
  o.seed = seed;
  o.slices = slices;
  o.threads = threads;
  return o;
}

TrainConfig ParseTrainConfig(const std::string& yaml_text, const std::string& where) {
  // Strict YAML (common/core/strict_yaml.h): one document, unique plain keys, bounded size.
  const YAML::Node root = yaml::Parse(yaml_text, where).root;
  TrainConfig c;
  if (root.IsNull()) return c;
  if (!root.IsMap()) throw Error(where + ": expected a mapping with a 'train' section");
  for (const auto& kv : root) {
    const std::string name = kv.first.as<std::string>();
    if (name != kSection) {
      throw Error(where + ": unknown section '" + yaml::Quote(name) + "' (a train config holds only 'train'; a run config's other " +
                  "sections are read by ParseConfig, run_config.h)");
    }
    const YAML::Node& sec = kv.second;
    if (sec.IsNull()) continue;
    if (!sec.IsMap()) throw Error(where + ": 'train' must be a mapping");
    const std::vector<Field> fields = Fields(c);
    for (const auto& item : sec) {
      const std::string key = item.first.as<std::string>();
      const Field* f = nullptr;
      std::string known;
      for (const Field& x : fields) {
        if (key == x.key) f = &x;
        known += (known.empty() ? "" : ", ") + std::string(x.key);
      }
      const std::string qualified = where + ": train." + yaml::Quote(key);
      if (!f) throw Error(qualified + ": unknown key (known: " + known + ")");
      ReadField(item.second, *f, qualified);
    }
  }
  // Names are checked here so that a bad one names the file and key.
  nn::ParseActivation(c.activation, where + ": train.activation");
  nn::ParseLoss(c.loss, where + ": train.loss");
  auto one_of = [&](const std::string& key, const std::string& v, std::initializer_list<const char*> known) {
    std::string list;
    for (const char* k : known) {
      if (v == k) return;
      list += (list.empty() ? "" : ", ") + std::string(k);
    }
    throw Error(where + ": train." + key + ": unknown value '" + v + "' (known: " + list + ")");
  };
  one_of("target_center", c.target_center, {"none", "infoset"});
  one_of("target_baseline", c.target_baseline, {"none", "action_mean"});
  one_of("select_by", c.select_by, {"loss", "agreement", "regret_given_up"});
  // The network's size is checked before anything is allocated (the dataset's features are at
  // most 58: 4mk + 2k + m for m <= 6, k = 2).
  if (const double need = EstimateModelBytes(c, 58), budget = MemoryBudgetBytes(); need > budget) {
    std::string widths;
    for (int h : c.hidden) widths += (widths.empty() ? "" : ", ") + std::to_string(h);
    throw Error(where + ": train.hidden = [" + widths + "] with train.batch_size = " + std::to_string(c.batch_size) +
                " needs about " + BytesText(need) + " to train, more than the memory budget of " + BytesText(budget) +
                " ($GTOS_MEMORY_BUDGET_GIB or this host's memory); use fewer or narrower hidden layers");
  }
  if (c.select_by != "loss" && c.select_fraction == 0.0) {
    throw Error(where + ": train.select_by: '" + c.select_by +
                "' needs select_fraction > 0 (selecting on the held-out trees would report a chosen score)");
  }
  return c;
}

std::string ToYaml(const TrainConfig& config) {
  TrainConfig copy = config;
  std::string out = "# gtos-trainer effective configuration (canonical form; its SHA-256 is the model's train config hash)\n";
  out += std::string(kSection) + ":\n";
  for (const Field& f : Fields(copy)) out += "  " + std::string(f.key) + ": " + WriteField(f) + "\n";
  return out;
}

std::string ConfigHash(const TrainConfig& config) { return io::Sha256Hex(ToYaml(config)); }

}  // namespace gtos::config
