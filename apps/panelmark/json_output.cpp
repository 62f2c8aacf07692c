#include "apps/panelmark/json_output.h"

#include <filesystem>
#include <fstream>

namespace pm::cli {

Status writeJsonFile(const nlohmann::json& j, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) return makeError("JSON output '" + path + "': cannot be written");
    out << j.dump(2) << "\n";
    out.flush();
    if (!out) return makeError("JSON output '" + path + "': write failed (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return makeError("JSON output '" + path + "': " + ec.message());
  return {};
}

nlohmann::json toJson(const Mat3& m) {
  nlohmann::json a = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.push_back(m(r, c));
  return a;
}

nlohmann::json toJson(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace pm::cli
