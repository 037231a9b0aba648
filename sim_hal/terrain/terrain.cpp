#include "sim_hal/terrain/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim_hal/util/rng.hpp"

namespace sb::sim {

Terrain::Terrain(const TerrainConfig& config) : kind_(config.kind) {
  switch (kind_) {
    case TerrainKind::kFlat:
      break;
    case TerrainKind::kIncline: {
      grade_ = config.grade;
      const double c = std::cos(config.incline_direction_rad);
      const double s = std::sin(config.incline_direction_rad);
      incline_uphill_ = {c, s, 0.0};
      const Vec3 n{-grade_ * c, -grade_ * s, 1.0};
      incline_normal_ = (1.0 / norm(n)) * n;
      break;
    }
    case TerrainKind::kHills: {
      const HillsConfig& h = config.hills;
      samples_ = static_cast<int>(std::lround(h.extent_m / h.grid_m)) + 1;
      grid_m_ = h.grid_m;
      half_extent_m_ = 0.5 * (samples_ - 1) * grid_m_;
      heights_ = generate_hills(h, samples_, grid_m_);
      max_height_m_ = *std::max_element(heights_.begin(), heights_.end());
      break;
    }
  }
}

double Terrain::height_m(double x_m, double y_m) const {
  switch (kind_) {
    case TerrainKind::kFlat:
      return 0.0;
    case TerrainKind::kIncline:
      return grade_ * (incline_uphill_.x * x_m + incline_uphill_.y * y_m);
    case TerrainKind::kHills:
      break;
  }
  const double fx = (x_m + half_extent_m_) / grid_m_;
  const double fy = (y_m + half_extent_m_) / grid_m_;
  if (!(fx >= 0.0 && fy >= 0.0 && fx <= samples_ - 1 && fy <= samples_ - 1)) return 0.0;
  const int i = std::min(static_cast<int>(fx), samples_ - 2);
  const int j = std::min(static_cast<int>(fy), samples_ - 2);
  const double u = fx - i;
  const double v = fy - j;
  if (u + v <= 1.0) {
    const double h00 = sample(i, j);
    return h00 + (sample(i + 1, j) - h00) * u + (sample(i, j + 1) - h00) * v;
  }
  const double h11 = sample(i + 1, j + 1);
  return h11 + (sample(i, j + 1) - h11) * (1.0 - u) + (sample(i + 1, j) - h11) * (1.0 - v);
}

void Terrain::hills_gradient(double x_m, double y_m, double& gx, double& gy) const {
  gx = 0.0;
  gy = 0.0;
  const double fx = (x_m + half_extent_m_) / grid_m_;
  const double fy = (y_m + half_extent_m_) / grid_m_;
  if (!(fx >= 0.0 && fy >= 0.0 && fx <= samples_ - 1 && fy <= samples_ - 1)) return;
  const int i = std::min(static_cast<int>(fx), samples_ - 2);
  const int j = std::min(static_cast<int>(fy), samples_ - 2);
  if ((fx - i) + (fy - j) <= 1.0) {
    gx = (sample(i + 1, j) - sample(i, j)) / grid_m_;
    gy = (sample(i, j + 1) - sample(i, j)) / grid_m_;
  } else {
    gx = (sample(i + 1, j + 1) - sample(i, j + 1)) / grid_m_;
    gy = (sample(i + 1, j + 1) - sample(i + 1, j)) / grid_m_;
  }
}

Vec3 Terrain::normal(double x_m, double y_m) const {
  switch (kind_) {
    case TerrainKind::kFlat:
      return {0.0, 0.0, 1.0};
    case TerrainKind::kIncline:
      return incline_normal_;
    case TerrainKind::kHills:
      break;
  }
  double gx = 0.0;
  double gy = 0.0;
  hills_gradient(x_m, y_m, gx, gy);
  const Vec3 n{-gx, -gy, 1.0};
  return (1.0 / norm(n)) * n;
}

double Terrain::steepest_grade() const {
  switch (kind_) {
    case TerrainKind::kFlat:
      return 0.0;
    case TerrainKind::kIncline:
      return grade_;
    case TerrainKind::kHills:
      break;
  }
  return hills_steepest_grade();
}

namespace {

// Steepest triangle of the grid, with the triangulation documented in terrain.hpp.
double steepest_triangle_grade(const std::vector<double>& h, int n, double grid_m) {
  double steepest2 = 0.0;
  auto at = [&](int i, int j) { return h[static_cast<std::size_t>(j) * n + i]; };
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const double ax = at(i + 1, j) - at(i, j);
      const double ay = at(i, j + 1) - at(i, j);
      const double bx = at(i + 1, j + 1) - at(i, j + 1);
      const double by = at(i + 1, j + 1) - at(i + 1, j);
      steepest2 = std::max({steepest2, ax * ax + ay * ay, bx * bx + by * by});
    }
  }
  return std::sqrt(steepest2) / grid_m;
}

}  // namespace

double Terrain::hills_steepest_grade() const {
  return steepest_triangle_grade(heights_, samples_, grid_m_);
}

std::vector<double> generate_hills(const HillsConfig& config, int n, double grid_m) {
  std::vector<double> h(static_cast<std::size_t>(n) * n, 0.0);
  Rng rng(config.seed, RngStream::kHills);
  const double extent_m = (n - 1) * grid_m;
  const double half_m = 0.5 * extent_m;
  // About one hill per feature-sized square: the field is covered, hills overlap a little.
  const double per_side = extent_m / config.feature_size_m;
  const int count = std::max(1, static_cast<int>(std::lround(per_side * per_side)));
  for (int k = 0; k < count; ++k) {
    const double radius_m = config.feature_size_m * rng.uniform(0.5, 1.0);
    const double height_m = radius_m * rng.uniform(0.5, 1.0);
    // Keep the whole bump inside so that the border samples stay exactly 0.
    const double cx = rng.uniform(-half_m + radius_m + grid_m, half_m - radius_m - grid_m);
    const double cy = rng.uniform(-half_m + radius_m + grid_m, half_m - radius_m - grid_m);
    const int i0 = std::max(0, static_cast<int>(std::floor((cx - radius_m + half_m) / grid_m)));
    const int i1 = std::min(n - 1, static_cast<int>(std::ceil((cx + radius_m + half_m) / grid_m)));
    const int j0 = std::max(0, static_cast<int>(std::floor((cy - radius_m + half_m) / grid_m)));
    const int j1 = std::min(n - 1, static_cast<int>(std::ceil((cy + radius_m + half_m) / grid_m)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const double dx = -half_m + i * grid_m - cx;
        const double dy = -half_m + j * grid_m - cy;
        const double r = std::sqrt(dx * dx + dy * dy);
        if (r < radius_m) {
          h[static_cast<std::size_t>(j) * n + i] +=
              0.5 * height_m * (1.0 + std::cos(std::numbers::pi * r / radius_m));
        }
      }
    }
  }
  const double steepest = steepest_triangle_grade(h, n, grid_m);
  const double scale = steepest > 0.0 ? config.max_grade / steepest : 0.0;
  for (double& v : h) v *= scale;
  return h;
}

}  // namespace sb::sim
