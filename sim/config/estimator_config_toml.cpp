#include "sim/config/estimator_config_toml.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <map>
#include <ostream>
#include <string_view>
#include <vector>

#include "sim/common/read_text_file.hpp"
#include "sim/common/toml_text.hpp"

namespace busrange::sim {
namespace {

using estimator::EstimatorConfig;
using estimator::NotInFile;

// The groups and keys a file may use (and those it may not: the cycle times).
struct KnownKeys {
  std::map<std::string, std::vector<std::string>, std::less<>> keys;
  std::map<std::string, std::vector<std::string>, std::less<>> not_in_file;
  template <typename Field>
  void operator()(const char* group, const char* key, const Field&) {
    keys[group].push_back(key);
  }
  void operator()(const char* group, const char* key, const double&, NotInFile) { not_in_file[group].push_back(key); }
  bool is_group(std::string_view g) const { return keys.find(g) != keys.end(); }
  // A table that only holds groups ("faults").
  bool is_parent(std::string_view g) const {
    for (const auto& [name, _] : keys) {
      if (name.size() > g.size() && name.compare(0, g.size(), g) == 0 && name[g.size()] == '.') return true;
    }
    return false;
  }
  std::string group_list() const {
    std::string s;
    std::string last_parent;
    for (const auto& [name, _] : keys) {
      const auto dot = name.find('.');
      const std::string shown = dot == std::string::npos ? name : name.substr(0, dot) + ".<signal>";
      if (shown == last_parent) continue;
      last_parent = shown;
      s += (s.empty() ? "" : ", ") + shown;
    }
    return s;
  }
};

// Checks the file's tables and keys against the known ones; stops at the first error.
bool check_structure(const toml::table& table, const std::string& path, const KnownKeys& known,
                     const std::string& source, std::string& error) {
  for (const auto& [key, node] : table) {
    const std::string name = path.empty() ? std::string(key.str()) : path + "." + std::string(key.str());
    if (path.empty() || known.is_parent(path)) {
      // A group or a parent of groups.
      if (known.is_group(name) || known.is_parent(name)) {
        const toml::table* t = node.as_table();
        if (!t) {
          error = location(source, node.source()) + ": " + name + " must be a table ([" + name + "]), got " +
                  type_name(node);
          return false;
        }
        if (!check_structure(*t, name, known, source, error)) return false;
        continue;
      }
      error = location(source, key.source()) + ": unknown " + (path.empty() ? "group" : "signal") + " [" + name +
              "] (groups: " + known.group_list() + ")";
      return false;
    }
    const auto& keys = known.keys.find(path)->second;
    if (std::find(keys.begin(), keys.end(), key.str()) != keys.end()) continue;
    const auto nf = known.not_in_file.find(path);
    if (nf != known.not_in_file.end() && std::find(nf->second.begin(), nf->second.end(), key.str()) != nf->second.end()) {
      error = location(source, key.source()) + ": " + name +
              ": a signal's cycle time is the DBC's (dbc/busrange.dbc), not a setting";
      return false;
    }
    error = location(source, key.source()) + ": unknown key \"" + std::string(key.str()) + "\" in [" + path + "]";
    return false;
  }
  return true;
}

const toml::node* find(const toml::table& root, std::string_view group, std::string_view key) {
  const toml::table* t = &root;
  while (!group.empty()) {
    const auto dot = group.find('.');
    const std::string_view part = group.substr(0, dot);
    const toml::node* n = t->get(part);
    t = n ? n->as_table() : nullptr;
    if (!t) return nullptr;
    group = dot == std::string_view::npos ? std::string_view{} : group.substr(dot + 1);
  }
  return t->get(key);
}

// Applies the file's values; stops at the first error.
struct Overrides {
  const toml::table& root;
  const std::string& source;
  std::string error;
  std::map<std::string, toml::source_region, std::less<>> set_at;  // "group.key" -> its place

  const toml::node* lookup(const char* group, const char* key) {
    if (!error.empty()) return nullptr;
    const toml::node* n = find(root, group, key);
    if (n) set_at[std::string(group) + "." + key] = n->source();
    return n;
  }
  void fail(const toml::node& n, const std::string& what) { error = location(source, n.source()) + ": " + what; }

  void operator()(const char* group, const char* key, double& field) {
    const toml::node* n = lookup(group, key);
    if (!n) return;
    if (const auto* f = n->as_floating_point()) {
      field = f->get();
    } else if (const auto* i = n->as_integer()) {
      field = static_cast<double>(i->get());
    } else {
      fail(*n, std::string(group) + "." + key + ": expected a number, got " + type_name(*n));
    }
  }
  void operator()(const char* group, const char* key, std::uint32_t& field) {
    const toml::node* n = lookup(group, key);
    if (!n) return;
    const auto* i = n->as_integer();
    if (!i) {
      fail(*n, std::string(group) + "." + key + ": expected an integer, got " + type_name(*n));
    } else if (i->get() < 0 || i->get() > 0xFFFFFFFFll) {
      fail(*n, std::string(group) + "." + key + ": " + std::to_string(i->get()) + " is not a 32-bit unsigned integer");
    } else {
      field = static_cast<std::uint32_t>(i->get());
    }
  }
  void operator()(const char* group, const char* key, bool& field) {
    const toml::node* n = lookup(group, key);
    if (!n) return;
    if (const auto* b = n->as_boolean()) {
      field = b->get();
    } else {
      fail(*n, std::string(group) + "." + key + ": expected true or false, got " + type_name(*n));
    }
  }
  void operator()(const char*, const char*, double&, NotInFile) {}
};

}  // namespace

bool parse_estimator_config_toml(const std::string& text, const std::string& source_name, EstimatorConfig& inout,
                                 std::string& error) {
  toml::table root;
  if (!parse_toml_text(text, source_name, root, error)) return false;
  KnownKeys known;
  visit_estimator_config(inout, known);
  if (!check_structure(root, "", known, source_name, error)) return false;

  EstimatorConfig c = inout;
  Overrides overrides{root, source_name, {}, {}};
  visit_estimator_config(c, overrides);
  if (!overrides.error.empty()) {
    error = overrides.error;
    return false;
  }
  if (const char* bad = estimator::first_invalid_config_field(c)) {
    // A field can be invalid through another one (heater_off_C vs heater_on_C), so the
    // file may not name it: then there is no line to point at.
    const auto at = overrides.set_at.find(bad);
    const std::string where = at == overrides.set_at.end() ? source_name : location(source_name, at->second);
    error = where + ": " + bad + ": invalid value (the range checks are first_invalid_config_field() in " +
            "firmware/estimator/config.hpp)";
    return false;
  }
  inout = c;
  return true;
}

Status load_estimator_config_file(const std::string& path, EstimatorConfig& inout, std::string& error) {
  std::string text;
  if (const Status s = read_text_file(path, text, error, kTomlMaxBytes); s != Status::kOk) return s;
  return parse_estimator_config_toml(text, path, inout, error) ? Status::kOk : Status::kParseError;
}

namespace {

struct Writer {
  std::ostream& os;
  std::string group;
  void start(const char* g) {
    if (group == g) return;
    os << (group.empty() ? "" : "\n") << "[" << g << "]\n";
    group = g;
  }
  void operator()(const char* g, const char* key, const double& v) {
    start(g);
    os << key << " = " << toml_float(v) << "\n";
  }
  void operator()(const char* g, const char* key, const std::uint32_t& v) {
    start(g);
    os << key << " = " << v << "\n";
  }
  void operator()(const char* g, const char* key, const bool& v) {
    start(g);
    os << key << " = " << (v ? "true" : "false") << "\n";
  }
  void operator()(const char*, const char*, const double&, NotInFile) {}
};

}  // namespace

void write_estimator_config_toml(const EstimatorConfig& c, std::ostream& os) {
  Writer w{os, {}};
  visit_estimator_config(c, w);
}

}  // namespace busrange::sim
