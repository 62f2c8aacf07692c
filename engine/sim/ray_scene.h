#pragma once
// The simulator's ray-casting core: triangle meshes with a BVH, boxes and ellipsoids, each
// placed by a rigid pose, plus the materials and lights used to shade a hit. Single precision:
// at 3 m a float is good to a micrometre, far below a pixel (2.7 mm).

#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "engine/geometry/types.h"

namespace pm::sim {

using V3 = Eigen::Vector3f;
using M3 = Eigen::Matrix3f;

struct Ray {
  V3 o, d;  // d need not be unit length; hit distances are in units of |d|
};

// Triangle mesh in its own frame; `region` tags each triangle (e.g. skin, window floor).
class Mesh {
 public:
  std::vector<V3> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<int> region;
  // Optional cut-out test on the local hit point: false = the surface is absent there
  // (trimmed sheet outline, holes). Evaluated only on candidate hits.
  std::function<bool(const V3&)> present;

  void build();  // (re)builds the BVH; call after filling the arrays
  // Closest hit with 0 < t < t_max; returns false if none.
  bool intersect(const Ray& r, float t_max, float& t, int& tri) const;
  V3 normal(int tri) const { return normals_[static_cast<size_t>(tri)]; }
  V3 boundsMin() const { return lo_; }
  V3 boundsMax() const { return hi_; }

 private:
  struct Node {
    V3 lo, hi;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int first = 0, count = 0;   // leaf range in order_
  };
  int buildNode(int first, int count, std::vector<V3>& centroids);
  std::vector<Node> nodes_;
  std::vector<int> order_;
  std::vector<V3> normals_;
  V3 lo_ = V3::Zero(), hi_ = V3::Zero();
};

enum class Shape { Mesh, Box, Ellipsoid };
enum class Category { Background = 0, Panel = 1, Occluder = 2 };
enum class Texture { Uniform, Noise, Stripes };

struct Material {
  float albedo = 0.5f;         // diffuse reflectance 0..1
  float specular = 0.0f;       // Blinn-Phong weight
  float shininess = 8.0f;      // small = broad lobe
  Texture texture = Texture::Uniform;
  float texture_amplitude = 0.0f;  // relative albedo variation
  float texture_scale = 0.1f;      // metres per noise cell / stripe period
};

struct Object {
  Shape shape = Shape::Box;
  Category category = Category::Background;
  int id = 0;                        // unique per object; 0 = nothing
  RigidTransform pose;               // local -> world
  V3 half = V3::Constant(0.5f);      // box half extents / ellipsoid radii
  std::shared_ptr<const Mesh> mesh;  // Shape::Mesh
  Material material;
};

struct Hit {
  float t = 0;
  int object = -1;   // index into the object list
  int region = 0;    // mesh triangle region (0 for boxes, ellipsoids)
  V3 p_world, n_world, p_local;
};

// Object placed for fast intersection (pose inverted, bounding sphere in world).
struct PlacedObject {
  const Object* object = nullptr;
  M3 R_wl;          // world -> local rotation
  V3 t_wl;          // world -> local translation
  M3 R_lw;          // local -> world rotation
  V3 centre;        // bounding sphere, world
  float radius = 0;
};

PlacedObject place(const Object& o);

// Closest hit among `objects` with t < t_max.
bool intersectAll(const std::vector<PlacedObject>& objects, const Ray& r, float t_max, Hit& hit);

}  // namespace pm::sim
