#include "engine/tracking/initialization_folder.h"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "engine/tracking/topology_buffers.h"

namespace fs = std::filesystem;

namespace pm {
namespace {

constexpr int kFormatVersion = 1;

nlohmann::json points2(const std::vector<Vec2>& p) {
  auto j = nlohmann::json::array();
  for (const auto& x : p) j.push_back({x.x(), x.y()});
  return j;
}
nlohmann::json rects(const std::vector<cv::Rect>& r) {
  auto j = nlohmann::json::array();
  for (const auto& x : r) j.push_back({x.x, x.y, x.width, x.height});
  return j;
}
nlohmann::json matrix(const Eigen::MatrixXd& m) {
  auto j = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    auto row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    j.push_back(row);
  }
  return j;
}
nlohmann::json buffers(const TopologyBuffers& b) {
  return {{"distance", matrix(b.distance)}, {"dx", matrix(b.dx)}, {"dy", matrix(b.dy)}};
}

constexpr const char* kReinitOffsetKey = "setup_reinit_offset";
constexpr const char* kBlurKey = "setup_blur_sigma_px";

nlohmann::json reinitOffset(const SetupReinitOffset& o) {
  if (!o.failure.empty()) return {{"failure", o.failure}};
  return {{"view_px", o.view_px}, {"disparity_px", o.disparity_px}, {"mfs", o.mfs}};
}

// `j` is the stored object; errors name the file and the key.
Expected<SetupReinitOffset> reinitOffsetFromJson(const nlohmann::json& j, const std::string& file, int mf_count) {
  const std::string at = file + ": " + kReinitOffsetKey;
  if (!j.is_object()) return makeError(at + ": expected an object, got " + j.dump());
  SetupReinitOffset o;
  if (j.contains("failure")) {
    if (!j["failure"].is_string() || j["failure"].get<std::string>().empty())
      return makeError(at + ".failure: expected a non-empty string, got " + j["failure"].dump());
    o.failure = j["failure"].get<std::string>();
    return o;
  }
  for (auto [key, out] : {std::pair<const char*, double*>{"view_px", &o.view_px}, {"disparity_px", &o.disparity_px}}) {
    if (!j.contains(key)) return makeError(at + "." + key + ": missing");
    if (!j[key].is_number() || !std::isfinite(j[key].get<double>()) || j[key].get<double>() < 0.0)
      return makeError(at + "." + key + ": expected a number >= 0, got " + j[key].dump());
    *out = j[key].get<double>();
  }
  if (!j.contains("mfs")) return makeError(at + ".mfs: missing");
  if (!j["mfs"].is_number_integer() || j["mfs"].get<long long>() < 0 || j["mfs"].get<long long>() > mf_count)
    return makeError(at + ".mfs: expected an integer from 0 to the MF count " + std::to_string(mf_count) +
                     ", got " + j["mfs"].dump());
  o.mfs = j["mfs"].get<int>();
  return o;
}

Status writePng(const fs::path& p, const cv::Mat& m) {
  try {
    if (!cv::imwrite(p.string(), m)) return makeError("cannot write " + p.string());
  } catch (const cv::Exception& e) {
    return makeError("cannot write " + p.string() + ": " + e.what());
  }
  return {};
}

std::string patchName(size_t i, const char* side) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02zu_%s.png", i, side);
  return buf;
}

// Flushes a file to disk (the rename is only as durable as the data behind it).
void syncPath(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY);
  if (fd >= 0) { ::fsync(fd); ::close(fd); }
}

Expected<cv::Mat> readGrey(const fs::path& p) {
  if (!fs::exists(p)) return makeError(p.string() + ": missing");
  cv::Mat m = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) return makeError(p.string() + ": not a readable image");
  if (m.type() != CV_8UC1) return makeError(p.string() + ": not an 8-bit grey image");
  return m;
}

}  // namespace

Status writeInitializationFolder(const std::string& dir, const InitializationData& d,
                                 const PanelTypeConfig& config) {
  const size_t n = d.mf_left.size();
  if (n == 0 || d.mf_right.size() != n || static_cast<size_t>(d.mf_3d.cols()) != n ||
      d.patches_left.size() != n || d.patches_right.size() != n ||
      d.patch_rects_left.size() != n || d.patch_rects_right.size() != n)
    return makeError("initialization folder " + dir + ": inconsistent MF counts in the data");
  const fs::path target = fs::absolute(fs::path(dir)).lexically_normal();
  std::error_code ec;
  fs::create_directories(target.parent_path(), ec);
  if (ec) return makeError("initialization folder " + dir + ": cannot create its parent: " + ec.message());
  const fs::path tmp = target.parent_path() / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()));
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp / "patches", ec);
  if (ec) return makeError("initialization folder " + dir + ": cannot create " + tmp.string() + ": " + ec.message());
  auto cleanup = [&](Error e) { std::error_code ignored; fs::remove_all(tmp, ignored); return Status(std::move(e)); };

  const std::pair<const char*, const cv::Mat*> frames[] = {
      {"init_L.png", &d.init_left}, {"init_R.png", &d.init_right},
      {"background_L.png", &d.background_left}, {"background_R.png", &d.background_right}};
  for (const auto& [name, m] : frames)
    if (auto s = writePng(tmp / name, *m); !s) return cleanup(s.error());
  for (size_t i = 0; i < n; ++i) {
    cv::Mat l = d.patches_left[i] * 255, r = d.patches_right[i] * 255;
    if (auto s = writePng(tmp / "patches" / patchName(i, "L"), l); !s) return cleanup(s.error());
    if (auto s = writePng(tmp / "patches" / patchName(i, "R"), r); !s) return cleanup(s.error());
  }
  nlohmann::json j;
  j["format"] = "panelmark-initialization";
  j["format_version"] = kFormatVersion;
  j["panel_type"] = d.panel_type;
  j["mf_count"] = n;
  j["image_width"] = d.init_left.cols;
  j["image_height"] = d.init_left.rows;
  j["mf_left"] = points2(d.mf_left);
  j["mf_right"] = points2(d.mf_right);
  auto xyz = nlohmann::json::array();
  for (Eigen::Index i = 0; i < d.mf_3d.cols(); ++i) xyz.push_back({d.mf_3d(0, i), d.mf_3d(1, i), d.mf_3d(2, i)});
  j["mf_3d"] = xyz;
  j["patch_rects_left"] = rects(d.patch_rects_left);
  j["patch_rects_right"] = rects(d.patch_rects_right);
  j["topology_left"] = buffers(d.topology_left);
  j["topology_right"] = buffers(d.topology_right);
  if (!d.mf_kind.empty()) {
    auto kinds = nlohmann::json::array();
    for (size_t i = 0; i < n; ++i) kinds.push_back(mfKindName(d.kind(int(i))));
    j["mf_kinds"] = kinds;
  }
  for (int v = 0; v < 2; ++v) {
    const std::vector<SilhouetteEdges>& edges = v == 0 ? d.silhouette_edges_left : d.silhouette_edges_right;
    if (edges.size() != n) continue;
    auto a = nlohmann::json::array();
    for (const SilhouetteEdges& e : edges) a.push_back({e.normal_rad[0], e.normal_rad[1], e.blur_px});
    j[v == 0 ? "silhouette_edges_left" : "silhouette_edges_right"] = a;
  }
  j["options"] = nlohmann::json::parse(panelTypeConfigToJson(config));
  if (d.setup_reinit_offset) j[kReinitOffsetKey] = reinitOffset(*d.setup_reinit_offset);
  if (d.setup_blur_sigma_px) j[kBlurKey] = *d.setup_blur_sigma_px;
  {
    std::ofstream f(tmp / kInitializationFile);
    f << j.dump(2) << "\n";
    f.close();
    if (!f) return cleanup(makeError("cannot write " + (tmp / kInitializationFile).string()));
  }
  for (const auto& e : fs::recursive_directory_iterator(tmp)) if (e.is_regular_file()) syncPath(e.path());

  if (fs::exists(target)) {
    // Atomic swap, then the old folder (now at tmp) is removed.
    if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) != 0)
      return cleanup(makeError("initialization folder " + dir + ": cannot replace it: " + std::strerror(errno)));
  } else {
    fs::rename(tmp, target, ec);
    if (ec) return cleanup(makeError("initialization folder " + dir + ": cannot create it: " + ec.message()));
  }
  fs::remove_all(tmp, ec);
  syncPath(target.parent_path());
  return {};
}

Expected<InitializationFolder> readInitializationFolder(const std::string& dir) {
  const fs::path root(dir);
  const fs::path jp = root / kInitializationFile;
  if (!fs::is_directory(root)) return makeError("initialization folder " + dir + ": not a folder");
  std::ifstream f(jp);
  if (!f) return makeError(jp.string() + ": missing or unreadable");
  std::stringstream ss;
  ss << f.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(ss.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return makeError(jp.string() + ": not valid JSON");
  InitializationFolder out;
  InitializationData& d = out.data;
  try {
    if (j.value("format", "") != "panelmark-initialization")
      return makeError(jp.string() + ": 'format' is not panelmark-initialization");
    if (j.at("format_version").get<int>() != kFormatVersion)
      return makeError(jp.string() + ": unsupported format_version " + j.at("format_version").dump());
    d.panel_type = j.at("panel_type").get<std::string>();
    for (const auto& p : j.at("mf_left")) d.mf_left.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
    for (const auto& p : j.at("mf_right")) d.mf_right.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
    const auto& xyz = j.at("mf_3d");
    d.mf_3d.resize(3, static_cast<Eigen::Index>(xyz.size()));
    for (size_t i = 0; i < xyz.size(); ++i)
      for (int k = 0; k < 3; ++k) d.mf_3d(k, static_cast<Eigen::Index>(i)) = xyz[i].at(k).get<double>();
    for (const auto& r : j.at("patch_rects_left")) d.patch_rects_left.emplace_back(r.at(0), r.at(1), r.at(2), r.at(3));
    for (const auto& r : j.at("patch_rects_right")) d.patch_rects_right.emplace_back(r.at(0), r.at(1), r.at(2), r.at(3));
    // Optional: folders written before the kinds were stored hold corners only.
    if (j.contains("mf_kinds")) {
      for (const auto& k : j.at("mf_kinds")) {
        const std::string name = k.get<std::string>();
        if (name == mfKindName(MfKind::Corner)) d.mf_kind.push_back(MfKind::Corner);
        else if (name == mfKindName(MfKind::Hole)) d.mf_kind.push_back(MfKind::Hole);
        else if (name == mfKindName(MfKind::Silhouette)) d.mf_kind.push_back(MfKind::Silhouette);
        else return makeError(jp.string() + ": mf_kinds: unknown MF kind '" + name + "' (corner, hole or silhouette)");
      }
    }
    // Optional: [normal 1, normal 2 (rad), blur (px)] per MF.
    for (int v = 0; v < 2; ++v) {
      const char* key = v == 0 ? "silhouette_edges_left" : "silhouette_edges_right";
      if (!j.contains(key)) continue;
      std::vector<SilhouetteEdges>& edges = v == 0 ? d.silhouette_edges_left : d.silhouette_edges_right;
      for (const auto& e : j.at(key))
        edges.push_back({{e.at(0).get<double>(), e.at(1).get<double>()}, e.at(2).get<double>()});
    }
    // Optional: absent when the set-up measured no blur or the folder is older than the key.
    if (j.contains(kBlurKey)) {
      const nlohmann::json& v = j.at(kBlurKey);
      const double b = v.is_number() ? v.get<double>() : -1.0;
      if (!std::isfinite(b) || b < 0.0)
        return makeError(jp.string() + ": " + kBlurKey + " must be a non-negative number of pixels, not " +
                         j.at(kBlurKey).dump());
      d.setup_blur_sigma_px = b;
    }
  } catch (const nlohmann::json::exception& e) {
    return makeError(jp.string() + ": " + e.what());
  }
  const size_t n = d.mf_left.size();
  if (n == 0 || d.mf_right.size() != n || static_cast<size_t>(d.mf_3d.cols()) != n ||
      d.patch_rects_left.size() != n || d.patch_rects_right.size() != n || (!d.mf_kind.empty() && d.mf_kind.size() != n) ||
      (!d.silhouette_edges_left.empty() && d.silhouette_edges_left.size() != n) ||
      (!d.silhouette_edges_right.empty() && d.silhouette_edges_right.size() != n))
    return makeError(jp.string() + ": inconsistent MF counts (mf_left " + std::to_string(n) + ", mf_right " +
                     std::to_string(d.mf_right.size()) + ", mf_3d " + std::to_string(d.mf_3d.cols()) + ", mf_kinds " +
                     std::to_string(d.mf_kind.size()) + ", silhouette_edges_left " +
                     std::to_string(d.silhouette_edges_left.size()) + ", silhouette_edges_right " +
                     std::to_string(d.silhouette_edges_right.size()) + ")");
  // Absent in a folder written before the set-up measured it: tracking measures it then.
  if (j.contains(kReinitOffsetKey)) {
    auto o = reinitOffsetFromJson(j[kReinitOffsetKey], jp.string(), static_cast<int>(n));
    if (!o) return o.error();
    d.setup_reinit_offset = *o;
  }
  auto cfg = panelTypeConfigFromJson(j.contains("options") ? j["options"].dump() : "{}", jp.string() + " options");
  if (!cfg) return cfg.error();
  out.config = *cfg;
  cv::Mat* frames[] = {&d.init_left, &d.init_right, &d.background_left, &d.background_right};
  const char* names[] = {"init_L.png", "init_R.png", "background_L.png", "background_R.png"};
  for (int k = 0; k < 4; ++k) {
    auto m = readGrey(root / names[k]);
    if (!m) return m.error();
    *frames[k] = *m;
    if (m->size() != d.init_left.size())
      return makeError((root / names[k]).string() + ": size differs from init_L.png");
  }
  for (size_t i = 0; i < n; ++i) {
    for (int side = 0; side < 2; ++side) {
      const fs::path p = root / "patches" / patchName(i, side == 0 ? "L" : "R");
      auto m = readGrey(p);
      if (!m) return m.error();
      const cv::Rect& r = side == 0 ? d.patch_rects_left[i] : d.patch_rects_right[i];
      if (m->size() != r.size()) return makeError(p.string() + ": size differs from its patch rectangle");
      cv::Mat bin = *m / 255;
      (side == 0 ? d.patches_left : d.patches_right).push_back(bin);
    }
  }
  // Buffers are a function of the MFs: recomputed rather than trusted from the file.
  d.topology_left = makeTopologyBuffers(d.mf_left);
  d.topology_right = makeTopologyBuffers(d.mf_right);
  return out;
}

}  // namespace pm
