#include "engine/sim/ray_scene.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace pm::sim {
namespace {

bool slab(const V3& lo, const V3& hi, const V3& o, const V3& inv_d, float t_max, float& t_near) {
  float t0 = 0.0f, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    float ta = (lo[a] - o[a]) * inv_d[a];
    float tb = (hi[a] - o[a]) * inv_d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  t_near = t0;
  return true;
}

V3 invDir(const V3& d) {
  auto inv = [](float x) { return std::fabs(x) > 1e-12f ? 1.0f / x : (x >= 0 ? 1e12f : -1e12f); };
  return {inv(d.x()), inv(d.y()), inv(d.z())};
}

}  // namespace

void Mesh::build() {
  const int n = static_cast<int>(triangles.size());
  region.resize(triangles.size(), 0);
  normals_.resize(triangles.size());
  std::vector<V3> centroids(triangles.size());
  lo_ = V3::Constant(1e30f);
  hi_ = V3::Constant(-1e30f);
  for (int i = 0; i < n; ++i) {
    const auto& tr = triangles[static_cast<size_t>(i)];
    const V3 &a = vertices[tr[0]], &b = vertices[tr[1]], &c = vertices[tr[2]];
    normals_[static_cast<size_t>(i)] = (b - a).cross(c - a).normalized();
    centroids[static_cast<size_t>(i)] = (a + b + c) / 3.0f;
    lo_ = lo_.cwiseMin(a.cwiseMin(b).cwiseMin(c));
    hi_ = hi_.cwiseMax(a.cwiseMax(b).cwiseMax(c));
  }
  order_.resize(triangles.size());
  std::iota(order_.begin(), order_.end(), 0);
  nodes_.clear();
  nodes_.reserve(static_cast<size_t>(2 * n));
  if (n > 0) buildNode(0, n, centroids);
}

int Mesh::buildNode(int first, int count, std::vector<V3>& centroids) {
  Node node;
  node.lo = V3::Constant(1e30f);
  node.hi = V3::Constant(-1e30f);
  V3 clo = V3::Constant(1e30f), chi = V3::Constant(-1e30f);
  for (int i = first; i < first + count; ++i) {
    const auto& tr = triangles[static_cast<size_t>(order_[static_cast<size_t>(i)])];
    for (int k = 0; k < 3; ++k) {
      node.lo = node.lo.cwiseMin(vertices[tr[k]]);
      node.hi = node.hi.cwiseMax(vertices[tr[k]]);
    }
    clo = clo.cwiseMin(centroids[static_cast<size_t>(order_[static_cast<size_t>(i)])]);
    chi = chi.cwiseMax(centroids[static_cast<size_t>(order_[static_cast<size_t>(i)])]);
  }
  // Pad so that axis-aligned flat nodes still get hit robustly.
  node.lo.array() -= 1e-6f;
  node.hi.array() += 1e-6f;
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  if (count <= 4) {
    nodes_[static_cast<size_t>(index)].first = first;
    nodes_[static_cast<size_t>(index)].count = count;
    return index;
  }
  int axis = 0;
  const V3 ext = chi - clo;
  if (ext.y() > ext[axis]) axis = 1;
  if (ext.z() > ext[axis]) axis = 2;
  const int mid = first + count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + mid, order_.begin() + first + count,
                   [&](int a, int b) {
                     const float ca = centroids[static_cast<size_t>(a)][axis];
                     const float cb = centroids[static_cast<size_t>(b)][axis];
                     return ca < cb || (ca == cb && a < b);
                   });
  const int l = buildNode(first, mid - first, centroids);
  const int r = buildNode(mid, first + count - mid, centroids);
  nodes_[static_cast<size_t>(index)].left = l;
  nodes_[static_cast<size_t>(index)].right = r;
  return index;
}

bool Mesh::intersect(const Ray& r, float t_max, float& t_hit, int& tri_hit) const {
  if (nodes_.empty()) return false;
  const V3 inv_d = invDir(r.d);
  int stack[64];
  int sp = 0;
  stack[sp++] = 0;
  bool found = false;
  float best = t_max;
  while (sp > 0) {
    const Node& node = nodes_[static_cast<size_t>(stack[--sp])];
    float tn;
    if (!slab(node.lo, node.hi, r.o, inv_d, best, tn)) continue;
    if (node.left < 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const int ti = order_[static_cast<size_t>(i)];
        const auto& tr = triangles[static_cast<size_t>(ti)];
        const V3& a = vertices[tr[0]];
        const V3 e1 = vertices[tr[1]] - a, e2 = vertices[tr[2]] - a;
        const V3 p = r.d.cross(e2);
        const float det = e1.dot(p);
        if (std::fabs(det) < 1e-14f) continue;
        const float inv = 1.0f / det;
        const V3 s = r.o - a;
        const float u = s.dot(p) * inv;
        if (u < -1e-5f || u > 1.0f + 1e-5f) continue;
        const V3 q = s.cross(e1);
        const float v = r.d.dot(q) * inv;
        if (v < -1e-5f || u + v > 1.0f + 1e-5f) continue;
        const float t = e2.dot(q) * inv;
        if (t <= 1e-6f || t >= best) continue;
        if (present && !present(r.o + t * r.d)) continue;
        best = t;
        tri_hit = ti;
        found = true;
      }
    } else {
      // Visit the nearer child first.
      const Node& L = nodes_[static_cast<size_t>(node.left)];
      const Node& R = nodes_[static_cast<size_t>(node.right)];
      float tl, tr;
      const bool hl = slab(L.lo, L.hi, r.o, inv_d, best, tl);
      const bool hr = slab(R.lo, R.hi, r.o, inv_d, best, tr);
      if (hl && hr) {
        if (tl < tr) {
          stack[sp++] = node.right;
          stack[sp++] = node.left;
        } else {
          stack[sp++] = node.left;
          stack[sp++] = node.right;
        }
      } else if (hl) {
        stack[sp++] = node.left;
      } else if (hr) {
        stack[sp++] = node.right;
      }
    }
  }
  if (found) t_hit = best;
  return found;
}

PlacedObject place(const Object& o) {
  PlacedObject p;
  p.object = &o;
  p.R_lw = o.pose.R.cast<float>();
  p.R_wl = p.R_lw.transpose();
  p.t_wl = -(p.R_wl * o.pose.t.cast<float>());
  V3 lo = -o.half, hi = o.half;
  if (o.shape == Shape::Mesh && o.mesh) {
    lo = o.mesh->boundsMin();
    hi = o.mesh->boundsMax();
  }
  const V3 c_local = 0.5f * (lo + hi);
  p.centre = p.R_lw * c_local + o.pose.t.cast<float>();
  p.radius = 0.5f * (hi - lo).norm() + 1e-4f;
  return p;
}

bool intersectAll(const std::vector<PlacedObject>& objects, const Ray& r, float t_max, Hit& hit) {
  bool found = false;
  float best = t_max;
  const float dd = r.d.squaredNorm();
  for (size_t k = 0; k < objects.size(); ++k) {
    const PlacedObject& po = objects[k];
    // Bounding sphere rejection.
    const V3 oc = po.centre - r.o;
    const float tc = oc.dot(r.d) / dd;
    const float dist2 = (oc - tc * r.d).squaredNorm();
    if (dist2 > po.radius * po.radius) continue;
    if ((tc + po.radius / std::sqrt(dd)) < 0) continue;
    const Ray lr{po.R_wl * r.o + po.t_wl, po.R_wl * r.d};
    const Object& o = *po.object;
    float t = 0;
    V3 n_local;
    int region = 0;
    if (o.shape == Shape::Box) {
      const V3 inv_d = invDir(lr.d);
      float t0 = 0.0f, t1 = best;
      int axis0 = -1;
      bool miss = false;
      for (int a = 0; a < 3; ++a) {
        float ta = (-o.half[a] - lr.o[a]) * inv_d[a];
        float tb = (o.half[a] - lr.o[a]) * inv_d[a];
        if (ta > tb) std::swap(ta, tb);
        if (ta > t0) {
          t0 = ta;
          axis0 = a;
        }
        t1 = std::min(t1, tb);
        if (t0 > t1) {
          miss = true;
          break;
        }
      }
      if (miss || axis0 < 0 || t0 <= 1e-6f) continue;  // no hit, or the ray starts inside
      t = t0;
      n_local = V3::Zero();
      n_local[axis0] = lr.d[axis0] > 0 ? -1.0f : 1.0f;
    } else if (o.shape == Shape::Ellipsoid) {
      const V3 so = lr.o.cwiseQuotient(o.half), sd = lr.d.cwiseQuotient(o.half);
      const float a = sd.squaredNorm(), b = so.dot(sd), c = so.squaredNorm() - 1.0f;
      const float disc = b * b - a * c;
      if (disc < 0) continue;
      t = (-b - std::sqrt(disc)) / a;
      if (t <= 1e-6f || t >= best) continue;
      const V3 ps = so + t * sd;
      n_local = ps.cwiseQuotient(o.half).normalized();
    } else {
      int tri = -1;
      if (!o.mesh || !o.mesh->intersect(lr, best, t, tri)) continue;
      n_local = o.mesh->normal(tri);
      region = o.mesh->region[static_cast<size_t>(tri)];
    }
    if (t >= best) continue;
    best = t;
    found = true;
    hit.t = t;
    hit.object = static_cast<int>(k);
    hit.region = region;
    hit.p_local = lr.o + t * lr.d;
    hit.n_world = po.R_lw * n_local;
  }
  if (found) {
    hit.p_world = r.o + hit.t * r.d;
    if (hit.n_world.dot(r.d) > 0) hit.n_world = -hit.n_world;  // sheets are two-sided
  }
  return found;
}

}  // namespace pm::sim
