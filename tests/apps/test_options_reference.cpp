// The panel-type options reference (docs/panel-type-options.json, .md) against the engine's real
// defaults: every key a user can set must be documented with its current default. When a field
// is added, renamed or re-tuned, this fails and writes the current defaults to
// panel-type-options.current.json in the temp folder; regenerate with
//   cp /tmp/panel-type-options.current.json docs/panel-type-options.json
//   python3 scripts/options_reference.py docs/panel-type-options.json > docs/panel-type-options.md

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/tracking/panel_type_config.h"
#include "engine/tracking/tracking_options_json.h"

namespace {

using nlohmann::json;

json engineDefaults() {
  json j = json::parse(pm::panelTypeConfigToJson(pm::PanelTypeConfig{}));
  // The panel type keeps its tracking options as text ("{}" = all defaults); the keys a user can
  // give there are those trackingOptionsFromJson reads, i.e. what trackingOptionsToJson writes.
  j["tracking"] = json::parse(pm::trackingOptionsToJson(pm::TrackingOptions{}));
  return j;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void leafPaths(const json& j, const std::string& prefix, std::vector<std::string>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string p = prefix.empty() ? it.key() : prefix + "." + it.key();
    out.push_back(p);
    if (it->is_object()) leafPaths(*it, p, out);
  }
}

TEST(OptionsReference, JsonFileIsTheEngineDefaults) {
  const json current = engineDefaults();
  const std::string text = readFile("docs/panel-type-options.json");
  ASSERT_FALSE(text.empty()) << "docs/panel-type-options.json missing (run from the repository root)";
  const json documented = json::parse(text, nullptr, false);
  ASSERT_FALSE(documented.is_discarded()) << "docs/panel-type-options.json is not valid JSON";
  if (documented != current) {
    // The temp folder: always writable, never inside someone else's checkout.
    const auto out = std::filesystem::temp_directory_path() / "panel-type-options.current.json";
    std::ofstream(out) << current.dump(2) << "\n";
    // Name the first difference so the failure says what changed.
    const json diff = json::diff(documented, current);
    FAIL() << "docs/panel-type-options.json differs from the engine's defaults; first change: "
           << diff[0].dump() << "\ncurrent defaults written to " << out.string()
           << " (see this file's header to regenerate the docs)";
  }
  // The file is accepted as a panel type's options as it stands (a user may copy it).
  auto parsed = pm::panelTypeConfigFromJson(text, "docs/panel-type-options.json");
  ASSERT_TRUE(parsed) << parsed.message();
  auto tracking = pm::trackingOptionsFromJson(parsed->tracking_json, "docs/panel-type-options.json tracking");
  ASSERT_TRUE(tracking) << tracking.message();
}

TEST(OptionsReference, MarkdownListsEveryKey) {
  const std::string md = readFile("docs/panel-type-options.md");
  ASSERT_FALSE(md.empty()) << "docs/panel-type-options.md missing";
  std::vector<std::string> paths;
  leafPaths(engineDefaults(), "", paths);
  ASSERT_GT(paths.size(), 100u);  // sanity: the four blocks hold well over a hundred thresholds
  for (const auto& p : paths) {
    if (p.find('.') == std::string::npos) continue;  // the four block names are headings
    EXPECT_NE(md.find("| `" + p + "` |"), std::string::npos) << "docs/panel-type-options.md has no row for " << p;
  }
}

}  // namespace
