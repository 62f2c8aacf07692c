#include "engine/sim/view_renderer.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "engine/sim/hash_rng.h"

namespace pm::sim {
namespace {

constexpr float kFar = 1e4f;
constexpr uint64_t kJitterStream = 0x5A3B1E7ull;  // the supersampling jitter's hash stream

void parallelRows(int rows, int threads, const std::function<void(int)>& fn) {
  threads = std::max(1, threads);
  if (threads == 1) {
    for (int y = 0; y < rows; ++y) fn(y);
    return;
  }
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k)
    pool.emplace_back([&, k] {
      for (int y = k; y < rows; y += threads) fn(y);
    });
  for (auto& t : pool) t.join();
}

struct Sample {
  float value = 0;
  int id = 0;  // object id * 16 + region; 0 = fell through to the fallback
  bool occluder = false;
};

// Traces one ray; on a miss returns `fallback`.
Sample trace(const std::vector<PlacedObject>& objects, const Ray& r, const Lighting& light,
             const ReflectancePatch& patch, float fallback) {
  Hit h;
  if (!intersectAll(objects, r, kFar, h)) return {fallback, 0, false};
  const Object& o = *objects[static_cast<size_t>(h.object)].object;
  return {shade(h, o, r, light, patch), o.id * 16 + h.region, o.category == Category::Occluder};
}

// Renders the pixels inside `roi` into `out` (CV_32F). `fallback` (CV_32F, may be empty) gives
// the value of rays that hit nothing.
void renderRegion(const ViewRenderer& vr, const std::vector<V3>& centre_dirs, const V3& origin,
                  const std::vector<PlacedObject>& objects, const Lighting& light,
                  const ReflectancePatch& patch, const cv::Mat& fallback, const cv::Rect& roi,
                  const RenderOptions& opt, cv::Mat& out, cv::Mat* mask) {
  const int W = vr.camera().width;
  if (roi.area() <= 0) return;
  std::vector<Sample> centre(static_cast<size_t>(roi.area()));
  auto fb = [&](int x, int y) { return fallback.empty() ? 0.0f : fallback.at<float>(y, x); };
  parallelRows(roi.height, opt.threads, [&](int ry) {
    const int y = roi.y + ry;
    for (int rx = 0; rx < roi.width; ++rx) {
      const int x = roi.x + rx;
      const Ray r{origin, centre_dirs[static_cast<size_t>(y * W + x)]};
      centre[static_cast<size_t>(ry * roi.width + rx)] = trace(objects, r, light, patch, fb(x, y));
    }
  });
  const int n = std::max(1, opt.supersample);
  parallelRows(roi.height, opt.threads, [&](int ry) {
    const int y = roi.y + ry;
    for (int rx = 0; rx < roi.width; ++rx) {
      const int x = roi.x + rx;
      const Sample& c = centre[static_cast<size_t>(ry * roi.width + rx)];
      bool edge = false;
      for (int dy = -1; dy <= 1 && !edge; ++dy)
        for (int dx = -1; dx <= 1 && !edge; ++dx) {
          const int qx = rx + dx, qy = ry + dy;
          if (qx < 0 || qy < 0 || qx >= roi.width || qy >= roi.height) continue;
          const Sample& q = centre[static_cast<size_t>(qy * roi.width + qx)];
          // Misses show the cached (already anti-aliased) background: only surfaces of this pass count.
          edge = q.id != c.id || (c.id != 0 && std::fabs(q.value - c.value) > opt.aa_threshold);
        }
      float value = c.value;
      if (edge && n > 1) {
        double sum = 0;
        for (int sy = 0; sy < n; ++sy)
          for (int sx = 0; sx < n; ++sx) {
            double jx = 0.5, jy = 0.5;
            if (opt.jitter) {
              // Deterministic per pixel and cell (frames and thread counts give the same image).
              const uint64_t key = hashKey(kJitterStream, static_cast<uint64_t>(y), static_cast<uint64_t>(x),
                                           static_cast<uint64_t>(sy * n + sx));
              jx = uniform01(key);
              jy = uniform01(key ^ 0x9E3779B97F4A7C15ull);
            }
            const double px = x - 0.5 + (sx + jx) / n, py = y - 0.5 + (sy + jy) / n;
            sum += trace(objects, vr.pixelRay(px, py), light, patch, fb(x, y)).value;
          }
        value = static_cast<float>(sum / (n * n));
      }
      out.at<float>(y, x) = value;
      if (mask) mask->at<uint8_t>(y, x) = c.occluder ? 255 : 0;
    }
  });
}

}  // namespace

ViewRenderer::ViewRenderer(const PinholeCamera& camera, const RigidTransform& camera_to_world,
                           const std::vector<Object>& background, const Lighting& background_light,
                           const RenderOptions& options)
    : camera_(camera), camera_to_world_(camera_to_world), options_(options) {
  origin_ = camera_to_world_.t.cast<float>();
  const int W = camera_.width, H = camera_.height;
  centre_dirs_.resize(static_cast<size_t>(W * H));
  parallelRows(H, options_.threads, [&](int y) {
    for (int x = 0; x < W; ++x)
      centre_dirs_[static_cast<size_t>(y * W + x)] = pixelRay(x, y).d;
  });
  std::vector<PlacedObject> placed;
  for (const auto& o : background) placed.push_back(place(o));
  background_ = cv::Mat(H, W, CV_32F, cv::Scalar(0));
  RenderOptions bg = options_;
  bg.supersample = options_.background_supersample;
  renderRegion(*this, centre_dirs_, origin_, placed, background_light, {}, cv::Mat(), {0, 0, W, H}, bg,
               background_, nullptr);
}

Ray ViewRenderer::pixelRay(double x, double y) const {
  const Vec3 d_cam = camera_.ray(Vec2(x, y)).normalized();
  return {origin_, (camera_to_world_.R * d_cam).cast<float>()};
}

RenderedView ViewRenderer::render(const std::vector<Object>& dynamic, const Lighting& light,
                                  const ReflectancePatch& patch) const {
  const int W = camera_.width, H = camera_.height;
  RenderedView out;
  out.radiance = background_ * light.gain;
  out.mask = cv::Mat(H, W, CV_8U, cv::Scalar(0));
  if (dynamic.empty()) return out;
  std::vector<PlacedObject> placed;
  for (const auto& o : dynamic) placed.push_back(place(o));
  // Image region the moving objects can cover: project their bounding spheres.
  const RigidTransform world_to_cam = camera_to_world_.inverse();
  int x0 = W, y0 = H, x1 = -1, y1 = -1;
  for (const auto& p : placed) {
    const Vec3 c = world_to_cam.apply(p.centre.cast<double>());
    const double r = p.radius;
    if (c.z() - r <= 0.05) {  // the object reaches the camera plane: take the whole image
      x0 = y0 = 0;
      x1 = W - 1;
      y1 = H - 1;
      break;
    }
    for (int k = 0; k < 8; ++k) {
      const Vec3 q = c + Vec3(k & 1 ? r : -r, k & 2 ? r : -r, k & 4 ? r : -r);
      // Project the corners of the sphere's bounding cube through the ideal model with slack for
      // distortion (a few per cent near the image edges).
      const Vec2 pix = camera_.projectIdeal(q);
      if (!std::isfinite(pix.x())) continue;
      const double slack = 0.08 * (std::fabs(pix.x() - camera_.K(0, 2)) + std::fabs(pix.y() - camera_.K(1, 2))) + 3;
      x0 = std::min(x0, static_cast<int>(std::floor(pix.x() - slack)));
      x1 = std::max(x1, static_cast<int>(std::ceil(pix.x() + slack)));
      y0 = std::min(y0, static_cast<int>(std::floor(pix.y() - slack)));
      y1 = std::max(y1, static_cast<int>(std::ceil(pix.y() + slack)));
    }
  }
  x0 = std::max(0, x0);
  y0 = std::max(0, y0);
  x1 = std::min(W - 1, x1);
  y1 = std::min(H - 1, y1);
  if (x1 < x0 || y1 < y0) return out;
  renderRegion(*this, centre_dirs_, origin_, placed, light, patch, out.radiance.clone(),
               {x0, y0, x1 - x0 + 1, y1 - y0 + 1}, options_, out.radiance, &out.mask);
  return out;
}

cv::Mat finishImage(const cv::Mat& radiance, double blur_sigma, double noise_sigma, uint64_t noise_key) {
  cv::Mat blurred;
  if (blur_sigma > 0) cv::GaussianBlur(radiance, blurred, cv::Size(0, 0), blur_sigma, blur_sigma, cv::BORDER_REFLECT);
  else blurred = radiance.clone();
  // sigma^2(I) = read^2 + k * I with sigma(128) = noise_sigma; the read part is 60 %.
  const double read = 0.6 * noise_sigma;
  const double k = (noise_sigma * noise_sigma - read * read) / 128.0;
  cv::Mat out(radiance.size(), CV_8U);
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      const double I = std::max(0.0f, blurred.at<float>(y, x));
      const double sigma = std::sqrt(read * read + k * I);
      const double v = I + (noise_sigma > 0 ? sigma * gaussian(hashKey(noise_key, static_cast<uint64_t>(y), static_cast<uint64_t>(x))) : 0.0);
      out.at<uint8_t>(y, x) = static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  return out;
}

}  // namespace pm::sim
