#include "engine/tracking/track_result.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

namespace pm {
namespace {

using nlohmann::json;
constexpr const char* kFormat = "panelmark-track-result";
constexpr int kVersion = 1;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json pixels(const std::vector<Vec2>& p) {
  json a = json::array();
  for (const Vec2& v : p) a.push_back(json::array({num(v.x()), num(v.y())}));
  return a;
}

json points(const Points3& p) {
  json a = json::array();
  for (long i = 0; i < p.cols(); ++i)
    a.push_back(json::array({num(p(0, i)), num(p(1, i)), num(p(2, i))}));
  return a;
}

json pose(const RigidTransform& t) {
  json R = json::array(), T = json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R.push_back(t.R(r, c));
  for (int r = 0; r < 3; ++r) T.push_back(t.t(r));
  return {{"R", R}, {"T", T}};
}

struct Reader {
  std::string path;
  Error fail(const std::string& where, const std::string& what) const {
    return makeError("tracking result '" + path + "': " + where + ": " + what);
  }
  Expected<double> number(const json& j, const std::string& where) const {
    if (j.is_null()) return kNaN;
    if (!j.is_number()) return fail(where, "not a number");
    return j.get<double>();
  }
  Expected<std::vector<Vec2>> pixels(const json& j, const std::string& where) const {
    if (!j.is_array()) return fail(where, "not a list of [x, y]");
    std::vector<Vec2> out;
    for (size_t i = 0; i < j.size(); ++i) {
      const std::string w = where + "[" + std::to_string(i) + "]";
      if (!j[i].is_array() || j[i].size() != 2) return fail(w, "not [x, y]");
      auto x = number(j[i][0], w), y = number(j[i][1], w);
      if (!x) return x.error();
      if (!y) return y.error();
      out.emplace_back(*x, *y);
    }
    return out;
  }
  Expected<Points3> points(const json& j, const std::string& where) const {
    if (!j.is_array()) return fail(where, "not a list of [X, Y, Z]");
    Points3 out(3, long(j.size()));
    for (size_t i = 0; i < j.size(); ++i) {
      const std::string w = where + "[" + std::to_string(i) + "]";
      if (!j[i].is_array() || j[i].size() != 3) return fail(w, "not [X, Y, Z]");
      for (int k = 0; k < 3; ++k) {
        auto v = number(j[i][size_t(k)], w);
        if (!v) return v.error();
        out(k, long(i)) = *v;
      }
    }
    return out;
  }
  Expected<RigidTransform> pose(const json& j, const std::string& where) const {
    if (!j.is_object() || !j.contains("R") || !j.contains("T") || !j["R"].is_array() ||
        !j["T"].is_array() || j["R"].size() != 9 || j["T"].size() != 3)
      return fail(where, "not {\"R\": [9 numbers], \"T\": [3 numbers]}");
    RigidTransform t;
    for (int k = 0; k < 9; ++k) {
      if (!j["R"][size_t(k)].is_number()) return fail(where + ".R", "not a number");
      t.R(k / 3, k % 3) = j["R"][size_t(k)].get<double>();
    }
    for (int k = 0; k < 3; ++k) {
      if (!j["T"][size_t(k)].is_number()) return fail(where + ".T", "not a number");
      t.t(k) = j["T"][size_t(k)].get<double>();
    }
    return t;
  }
};

}  // namespace

Status writeTrackResult(const TrackResult& r, const std::string& path) {
  json frames = json::array();
  for (const TrackFrameResult& f : r.frames) {
    json events = json::array();
    for (const SupervisionEvent& e : f.events)
      events.push_back({{"kind", e.kind}, {"view", viewName(e.view)},
                        {"mf", e.mf >= 0 ? json(e.mf) : json(nullptr)}, {"detail", e.detail}});
    json jf = {{"index", f.index},          {"t", f.t},
               {"state", f.state},          {"mf_left", pixels(f.mf_left)},
               {"mf_right", pixels(f.mf_right)}, {"mf_3d", points(f.mf_3d)},
               {"motion", pose(f.motion)},  {"motion_valid", f.motion_valid},
               {"pose", pose(f.pose)},      {"events", events}};
    if (!f.note.empty()) jf["note"] = f.note;
    frames.push_back(std::move(jf));
  }
  json j = {{"format", kFormat},
            {"format_version", kVersion},
            {"dataset", r.dataset},
            {"panel_type", r.panel_type},
            {"supervision", r.supervision},
            {"mf_count", r.mf_count},
            {"detected_frame", r.detected_frame ? json(*r.detected_frame) : json(nullptr)},
            {"run_id", r.run_id ? json(*r.run_id) : json(nullptr)},
            {"frames", frames}};
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) return makeError("tracking result '" + path + "': cannot write '" + tmp + "'");
    out << j.dump(1) << "\n";
    out.flush();
    if (!out) return makeError("tracking result '" + path + "': write failed (disk full?)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return makeError("tracking result '" + path + "': cannot rename the temporary file into place");
  }
  return {};
}

Expected<TrackResult> readTrackResultJson(const std::string& path);

Expected<TrackResult> readTrackResult(const std::string& path) {
  try {
    return readTrackResultJson(path);
  } catch (const std::exception& e) {  // a value of the wrong JSON type
    return makeError("tracking result '" + path + "': " + e.what());
  }
}

Expected<TrackResult> readTrackResultJson(const std::string& path) {
  Reader rd{path};
  std::ifstream in(path);
  if (!in) return makeError("tracking result '" + path + "': cannot open the file");
  json j;
  try {
    j = json::parse(in);
  } catch (const std::exception& e) {
    return makeError("tracking result '" + path + "': not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || j.value("format", "") != kFormat)
    return rd.fail("format", std::string("expected \"") + kFormat + "\"");
  if (j.value("format_version", 0) != kVersion)
    return rd.fail("format_version", "unsupported (expected " + std::to_string(kVersion) + ")");
  if (!j.contains("frames") || !j["frames"].is_array()) return rd.fail("frames", "missing or not a list");
  TrackResult r;
  r.dataset = j.value("dataset", "");
  r.panel_type = j.value("panel_type", "");
  r.supervision = j.value("supervision", true);
  r.mf_count = j.value("mf_count", 0);
  if (j.contains("detected_frame") && j["detected_frame"].is_number_integer())
    r.detected_frame = j["detected_frame"].get<int>();
  if (j.contains("run_id") && j["run_id"].is_number_integer()) r.run_id = j["run_id"].get<long long>();
  for (size_t i = 0; i < j["frames"].size(); ++i) {
    const json& jf = j["frames"][i];
    const std::string w = "frames[" + std::to_string(i) + "]";
    if (!jf.is_object() || !jf.contains("index") || !jf["index"].is_number_integer())
      return rd.fail(w, "missing integer \"index\"");
    TrackFrameResult f;
    f.index = jf["index"].get<int>();
    f.t = jf.value("t", 0.0);
    f.state = jf.value("state", "");
    f.note = jf.value("note", "");
    f.motion_valid = jf.value("motion_valid", false);
    auto l = rd.pixels(jf.value("mf_left", json::array()), w + ".mf_left");
    if (!l) return l.error();
    auto rr = rd.pixels(jf.value("mf_right", json::array()), w + ".mf_right");
    if (!rr) return rr.error();
    auto p3 = rd.points(jf.value("mf_3d", json::array()), w + ".mf_3d");
    if (!p3) return p3.error();
    f.mf_left = *l;
    f.mf_right = *rr;
    f.mf_3d = *p3;
    if (jf.contains("motion")) {
      auto m = rd.pose(jf["motion"], w + ".motion");
      if (!m) return m.error();
      f.motion = *m;
    }
    if (jf.contains("pose")) {
      auto m = rd.pose(jf["pose"], w + ".pose");
      if (!m) return m.error();
      f.pose = *m;
    }
    for (const json& e : jf.value("events", json::array())) {
      SupervisionEvent ev;
      ev.kind = e.value("kind", "");
      ev.view = e.value("view", "left") == "right" ? View::Right : View::Left;
      ev.mf = e.contains("mf") && e["mf"].is_number_integer() ? e["mf"].get<int>() : -1;
      ev.detail = e.value("detail", "");
      f.events.push_back(std::move(ev));
    }
    r.frames.push_back(std::move(f));
  }
  return r;
}

}  // namespace pm
