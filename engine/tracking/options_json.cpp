#include "engine/tracking/options_json.h"

namespace pm {

using nlohmann::json;

Status checkOptionsJson(const json& given, const json& defaults, const std::string& where,
                        const std::string& path) {
  const std::string at = where + ": " + (path.empty() ? std::string() : path + ": ");
  if (!given.is_object()) return makeError(at + "expected an object");
  for (auto it = given.begin(); it != given.end(); ++it) {
    const std::string key = path.empty() ? it.key() : path + "." + it.key();
    auto d = defaults.find(it.key());
    if (d == defaults.end()) return makeError(where + ": " + key + ": unknown key");
    const json& v = it.value();
    if (d->is_object()) {
      if (auto s = checkOptionsJson(v, *d, where, key); !s) return s;
    } else if (d->is_boolean()) {
      if (!v.is_boolean()) return makeError(where + ": " + key + ": expected true or false");
    } else if (d->is_number_integer()) {
      if (!v.is_number_integer()) return makeError(where + ": " + key + ": expected an integer");
    } else if (d->is_number()) {
      if (!v.is_number()) return makeError(where + ": " + key + ": expected a number");
    } else if (d->is_string()) {
      if (!v.is_string()) return makeError(where + ": " + key + ": expected a string");
    }
  }
  return {};
}

json overlayOptionsJson(json defaults, const json& given) {
  for (auto it = given.begin(); it != given.end(); ++it) {
    json& d = defaults[it.key()];
    d = d.is_object() && it->is_object() ? overlayOptionsJson(d, *it) : *it;
  }
  return defaults;
}

}  // namespace pm
