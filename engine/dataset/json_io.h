#pragma once
// Internal JSON helpers of the dataset reader/writer (not a public header).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/core/expected.h"
#include "engine/geometry/types.h"

namespace pm::dataset_json {

using nlohmann::json;

Expected<json> readJson(const std::string& path, const std::string& expected_format);
Status writeJson(const json& j, const std::string& path);  // atomic: tmp file + rename

json poseToJson(const RigidTransform& p);
json pointsToJson(const Points3& p);
json pixelsToJson(const std::vector<Vec2>& p);

// Each parser names `where` (file + key) in its error.
Expected<RigidTransform> poseFromJson(const json& j, const std::string& where);
Expected<Points3> pointsFromJson(const json& j, const std::string& where);
Expected<std::vector<Vec2>> pixelsFromJson(const json& j, const std::string& where);

}  // namespace pm::dataset_json
