#pragma once
// Machine-readable results (--json FILE), written atomically: a reader never sees half a file.

#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/expected.h"
#include "engine/geometry/types.h"

namespace pm::cli {

Status writeJsonFile(const nlohmann::json& j, const std::string& path);

nlohmann::json toJson(const Mat3& m);  // 9 numbers, row-major
nlohmann::json toJson(const Vec3& v);

}  // namespace pm::cli
