#pragma once
// Options structs as JSON: the one mechanism behind every block of a panel type's options
// (set-up, detection, re-initialization: panel_type_config.cpp; tracking:
// tracking_options_json.cpp). Each struct lists its fields once, with nlohmann's
// NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT next to the reader that uses it; the key is
// the field's name and nested structs are nested objects. Writing is nlohmann's to_json.
// Reading starts from the defaults of the whole block and overrides only the keys given, so a
// nested struct keeps its enclosing struct's defaults (e.g. reinitialization.refine_lk's 4
// pyramid levels when only its window is given). Unknown keys and values of the wrong kind are
// errors naming the input and the key's dotted path.

#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/expected.h"

namespace pm {

// Every key of `given` must exist in `defaults` with a value of the same kind: an object, true
// or false, an integer (for an integer default), a number (for a real one), a string.
// `where` names the input ("door.json"), `path` the block ("setup"; "" at the top).
Status checkOptionsJson(const nlohmann::json& given, const nlohmann::json& defaults,
                        const std::string& where, const std::string& path);

// `defaults` with the values of `given` written over it, object by object.
nlohmann::json overlayOptionsJson(nlohmann::json defaults, const nlohmann::json& given);

// `defaults` overridden by `given` (checked as above). A value to_json accepts but from_json
// does not (an enum's unknown name) is an error naming `where` and `path`.
template <class T>
Expected<T> readOptionsJson(const nlohmann::json& given, const T& defaults, const std::string& where,
                            const std::string& path) {
  const nlohmann::json d = defaults;
  if (auto s = checkOptionsJson(given, d, where, path); !s) return s.error();
  try {
    return overlayOptionsJson(d, given).template get<T>();
  } catch (const std::exception& e) {
    return makeError(where + ": " + (path.empty() ? std::string() : path + ": ") + e.what());
  }
}

}  // namespace pm
