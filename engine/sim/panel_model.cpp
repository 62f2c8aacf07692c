#include "engine/sim/panel_model.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <set>
#include <tuple>

namespace pm::sim {
namespace {

// Depth the ring adds at (u, v): 0 outside, rising linearly across the band, `drop` inside.
double ringDepth(const PanelModel::Ring& r, double u, double v) {
  const double d = std::min(std::min(u - r.x0, r.x1 - u), std::min(v - r.y0, r.y1 - v));
  if (d <= 0) return 0.0;
  return r.drop * std::min(1.0, d / r.width);
}

double bump(const Ding& d, double u, double v) {
  const double r = (Vec2(u, v) - d.centre).norm() / (d.width / 2);
  if (r >= 1.0) return 0.0;
  const double s = 1.0 - r * r;
  return d.depth * s * s;
}

bool insidePolygon(const std::vector<Vec2>& poly, double u, double v) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 &a = poly[i], &b = poly[j];
    if ((a.y() > v) != (b.y() > v) && u < (b.x() - a.x()) * (v - a.y()) / (b.y() - a.y()) + a.x()) in = !in;
  }
  return in;
}

// Grid lines: every feature edge is a line, and each interval between two edges is split
// into equal parts no longer than `pitch` (finer inside dings). Bands of equal width in u and
// v therefore get square cells, whose diagonals follow the mitre creases exactly.
std::vector<double> gridLines(std::vector<double> breaks, const std::vector<std::pair<double, double>>& fine) {
  std::sort(breaks.begin(), breaks.end());
  std::vector<double> b;
  for (double x : breaks)
    if (b.empty() || x - b.back() > 1e-7) b.push_back(x);
  std::vector<double> out;
  for (size_t i = 0; i + 1 < b.size(); ++i) {
    const double mid = 0.5 * (b[i] + b[i + 1]);
    double pitch = 0.01;
    for (const auto& [lo, hi] : fine)
      if (mid > lo && mid < hi) pitch = 0.0015;
    const int n = std::max(1, static_cast<int>(std::ceil((b[i + 1] - b[i]) / pitch - 1e-9)));
    for (int k = 0; k < n; ++k) out.push_back(b[i] + (b[i + 1] - b[i]) * k / n);
  }
  out.push_back(b.back());
  return out;
}

std::shared_ptr<Mesh> buildMesh(const PanelModel& m) {
  std::vector<double> bx = {-m.half_size.x(), m.half_size.x()}, by = {-m.half_size.y(), m.half_size.y()};
  for (const auto& r : m.rings) {
    for (double x : {r.x0, r.x0 + r.width, r.x1 - r.width, r.x1}) bx.push_back(x);
    for (double y : {r.y0, r.y0 + r.width, r.y1 - r.width, r.y1}) by.push_back(y);
  }
  std::vector<std::pair<double, double>> fx, fy;
  for (const auto& d : m.dings) {
    fx.emplace_back(d.centre.x() - d.width / 2, d.centre.x() + d.width / 2);
    fy.emplace_back(d.centre.y() - d.width / 2, d.centre.y() + d.width / 2);
    bx.push_back(fx.back().first);
    bx.push_back(fx.back().second);
    by.push_back(fy.back().first);
    by.push_back(fy.back().second);
  }
  const std::vector<double> gx = gridLines(bx, fx), gy = gridLines(by, fy);
  auto mesh = std::make_shared<Mesh>();
  const int nx = static_cast<int>(gx.size()), ny = static_cast<int>(gy.size());
  mesh->vertices.reserve(static_cast<size_t>(nx * ny));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      mesh->vertices.emplace_back(static_cast<float>(gx[static_cast<size_t>(i)]),
                                  static_cast<float>(gy[static_cast<size_t>(j)]),
                                  static_cast<float>(m.height(gx[static_cast<size_t>(i)], gy[static_cast<size_t>(j)])));
  auto vid = [nx](int i, int j) { return j * nx + i; };
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const double u0 = gx[static_cast<size_t>(i)], u1 = gx[static_cast<size_t>(i + 1)];
      const double v0 = gy[static_cast<size_t>(j)], v1 = gy[static_cast<size_t>(j + 1)];
      const double uc = 0.5 * (u0 + u1), vc = 0.5 * (v0 + v1);
      const int a = vid(i, j), b = vid(i + 1, j), c = vid(i + 1, j + 1), d = vid(i, j + 1);
      const double hc = m.height(uc, vc);
      const double hac = 0.5 * (m.height(u0, v0) + m.height(u1, v1));
      const double hbd = 0.5 * (m.height(u1, v0) + m.height(u0, v1));
      // Split along the diagonal that best follows the surface (keeps step corners mitred exactly).
      std::array<Eigen::Vector3i, 2> tris;
      if (std::fabs(hac - hc) <= std::fabs(hbd - hc)) tris = {Eigen::Vector3i(a, b, c), Eigen::Vector3i(a, c, d)};
      else tris = {Eigen::Vector3i(a, b, d), Eigen::Vector3i(b, c, d)};
      for (const auto& t : tris) {
        const V3 cen = (mesh->vertices[t[0]] + mesh->vertices[t[1]] + mesh->vertices[t[2]]) / 3.0f;
        mesh->triangles.push_back(t);
        mesh->region.push_back(m.regionAt(cen.x(), cen.y()));
      }
    }
  return mesh;
}

Points3 sampleDing(const PanelModel& m, const Ding& d) {
  // Concentric rings, as a structured-light scanner's points on the dented area would be.
  std::vector<Vec3> pts;
  pts.emplace_back(d.centre.x(), d.centre.y(), m.height(d.centre.x(), d.centre.y()));
  for (int ring = 1; ring <= 4; ++ring) {
    const double r = d.width / 2 * ring / 4.5;
    const int n = 6 * ring;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      const double u = d.centre.x() + r * std::cos(a), v = d.centre.y() + r * std::sin(a);
      pts.emplace_back(u, v, m.height(u, v));
    }
  }
  Points3 out(3, static_cast<Eigen::Index>(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = pts[i];
  return out;
}

}  // namespace

int PanelModel::regionAt(double u, double v) const {
  for (const auto& d : dings)
    if ((Vec2(u, v) - d.centre).norm() < d.width / 2) return kDing;
  int region = kSkin;
  for (const auto& r : rings)
    if (u > r.x0 && u < r.x1 && v > r.y0 && v < r.y1) region = r.region;
  return region;
}

double PanelModel::height(double u, double v) const {
  double h = 0.5 * curvature_u * u * u + 0.5 * curvature_v * v * v;
  for (const auto& r : rings) h += ringDepth(r, u, v);
  for (const auto& d : dings) h += bump(d, u, v);
  return h;
}

bool PanelModel::present(double u, double v) const {
  if (!insidePolygon(outline, u, v)) return false;
  for (const auto& c : bites)
    if ((Vec2(u, v) - c.c).squaredNorm() < c.r * c.r) return false;
  for (const auto& c : holes)
    if ((Vec2(u, v) - c.c).squaredNorm() < c.r * c.r) return false;
  return true;
}

PanelModel makePanel(const std::string& type) {
  PanelModel m;
  m.type = type;
  std::vector<Vec3> mf;
  auto corner = [&](const std::string& name, double u, double v) {
    m.mf_names.push_back(name);
    mf.emplace_back(u, v, m.height(u, v));
  };
  // The fender's layout is drawn on a 0.9 m sheet and scaled by kF to 0.65 m, so that its outer
  // contour corners stay in both views at the extreme arrivals (yaw 30 deg, 45 cm closer).
  constexpr double kF = 0.72;
  if (type == "fender") {
    m.half_size = {0.46 * kF, 0.30 * kF};
    m.curvature_u = 1.0 / 1.2;
    m.curvature_v = 1.0 / 0.8;
    m.outline = {{-0.44 * kF, -0.26 * kF}, {0.30 * kF, -0.29 * kF}, {0.45 * kF, -0.10 * kF}, {0.42 * kF, 0.28 * kF},
                 {-0.44 * kF, 0.28 * kF}};
    m.bites = {{{-0.04 * kF, 0.32 * kF}, 0.22 * kF}};  // wheel arch
    m.holes = {{{-0.30 * kF, -0.12 * kF}, 0.007}, {{0.20 * kF, -0.15 * kF}, 0.0075}, {{0.30 * kF, 0.14 * kF}, 0.0065}};
    m.dings = {{{-0.30 * kF, 0.10 * kF}, 0.012, 0.010}, {{0.05 * kF, -0.12 * kF}, 0.02, 0.012},
               {{0.32 * kF, -0.02 * kF}, 0.03, 0.014}};
    m.reflectance_patch = {0.10, 0.0};
  } else {
    m.half_size = {0.45, 0.32};
    m.curvature_u = 1.0 / 2.5;
    m.curvature_v = 1.0 / 2.0;
    m.outline = {{-0.45, -0.32}, {0.33, -0.32}, {0.45, -0.20}, {0.45, 0.32}, {-0.45, 0.32}};
    // Window: an outer flange sloping 16 deg into the panel, a flat frame, then the inner
    // flange; the handle sits in a shallow bevelled pocket. 16 deg slopes give the 15-40 grey
    // levels of contrast of a real unfinished panel under the station's lights.
    m.rings = {
        {-0.30, -0.27, 0.24, -0.03, 0.030, 0.030 * 0.28, kOuterFrame},
        {-0.24, -0.21, 0.18, -0.09, 0.030, 0.030 * 0.28, kInnerFrame},
        {-0.10, 0.04, 0.08, 0.12, 0.012, 0.012 * 0.28, kHandlePocket},
        {-0.07, 0.065, 0.05, 0.095, 0.008, -0.008 * 0.3, kHandleBar},
    };
    // No feature edge may fall inside another ring's band (in u or in v): the band corners must
    // stay square grid cells. The dings are placed accordingly.
    m.dings = {{{-0.20, 0.14}, 0.012, 0.010}, {{0.12, 0.22}, 0.02, 0.012}, {{0.33, 0.20}, 0.03, 0.014}};
    m.reflectance_patch = {-0.15, 0.18};
  }
  if (type == "fender") {
    const double arch_y = 0.28;
    const double dx = std::sqrt(0.22 * 0.22 - (arch_y - 0.32) * (arch_y - 0.32));
    for (const auto& [name, u, v] : std::vector<std::tuple<const char*, double, double>>{
             {"front_top", -0.44, -0.26}, {"top_rear", 0.30, -0.29}, {"rear_upper", 0.45, -0.10},
             {"rear_bottom", 0.42, 0.28}, {"arch_rear", -0.04 + dx, arch_y}, {"arch_front", -0.04 - dx, arch_y},
             {"front_bottom", -0.44, 0.28}, {"hole_front", -0.30, -0.12}, {"hole_top", 0.20, -0.15},
             {"hole_rear", 0.30, 0.14}})
      corner(name, u * kF, v * kF);
  } else {
    const auto& o = m.rings[0];
    const auto& i = m.rings[1];
    const auto& h = m.rings[2];
    corner("outer_frame_tl", o.x0, o.y0);
    corner("outer_frame_tr", o.x1, o.y0);
    corner("outer_frame_br", o.x1, o.y1);
    corner("outer_frame_bl", o.x0, o.y1);
    corner("inner_frame_tl", i.x0, i.y0);
    corner("inner_frame_tr", i.x1, i.y0);
    corner("inner_frame_br", i.x1, i.y1);
    corner("inner_frame_bl", i.x0, i.y1);
    corner("handle_pocket_tl", h.x0, h.y0);
    corner("handle_pocket_tr", h.x1, h.y0);
  }
  m.mf.resize(3, static_cast<Eigen::Index>(mf.size()));
  for (size_t k = 0; k < mf.size(); ++k) m.mf.col(static_cast<Eigen::Index>(k)) = mf[k];
  for (const auto& d : m.dings) m.defects.push_back(sampleDing(m, d));
  auto mesh = buildMesh(m);
  const PanelModel copy = m;  // the cut-out test owns its own copy of the outline
  mesh->present = [copy](const V3& p) { return copy.present(p.x(), p.y()); };
  mesh->build();
  m.mesh = mesh;
  return m;
}

Object panelObject(const PanelModel& m, const RigidTransform& pose) {
  Object o;
  o.shape = Shape::Mesh;
  o.category = Category::Panel;
  o.id = 1;
  o.mesh = m.mesh;
  o.pose = pose;
  o.material.albedo = 0.55f;      // dull grey primer
  o.material.specular = 0.06f;    // soft, broad lobe
  o.material.shininess = 5.0f;
  return o;
}

}  // namespace pm::sim
