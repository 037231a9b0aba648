#pragma once
// The ground's shape, independent of Bullet: flat, a uniform incline, or a field of seeded random
// hills sampled on a grid. Heights between grid samples follow the same two triangles per grid
// cell that Bullet's btHeightfieldTerrainShape collides with (its default split, along the
// diagonal from (i+1, j) to (i, j+1)), so the height reported here is the height the rods touch;
// a test checks this against Bullet's own ray casts.
#include <vector>

#include "sim_hal/config/sim_config.hpp"
#include "sim_hal/vec3.hpp"

namespace sb::sim {

class Terrain {
 public:
  explicit Terrain(const TerrainConfig& config);

  TerrainKind kind() const { return kind_; }
  double height_m(double x_m, double y_m) const;
  Vec3 normal(double x_m, double y_m) const;  // unit, pointing up
  // The steepest slope (rise over run) of any part of the surface.
  double steepest_grade() const;

  // Hills: samples_per_side() squared heights, x index fastest; sample (i, j) lies at
  // (-half_extent + i·grid, -half_extent + j·grid). Beyond the field the ground is flat at 0,
  // which is also the height of the field's border.
  int samples_per_side() const { return samples_; }
  double grid_m() const { return grid_m_; }
  double half_extent_m() const { return half_extent_m_; }
  double max_height_m() const { return max_height_m_; }
  const std::vector<double>& heights() const { return heights_; }

 private:
  double sample(int i, int j) const { return heights_[static_cast<std::size_t>(j) * samples_ + i]; }
  // Gradient (dh/dx, dh/dy) of the triangle under (x, y); zero off the field.
  void hills_gradient(double x_m, double y_m, double& gx, double& gy) const;
  double hills_steepest_grade() const;

  TerrainKind kind_;
  double grade_ = 0.0;
  Vec3 incline_uphill_{1.0, 0.0, 0.0};
  Vec3 incline_normal_{0.0, 0.0, 1.0};
  int samples_ = 0;
  double grid_m_ = 1.0;
  double half_extent_m_ = 0.0;
  double max_height_m_ = 0.0;
  std::vector<double> heights_;
};

// Seeded hills: raised-cosine bumps of radius R in [0.5, 1]·feature_size and height
// proportional to R, kept inside the field so its border stays at 0, then scaled so that the
// steepest triangle of the sampled surface has exactly max_grade.
std::vector<double> generate_hills(const HillsConfig& config, int samples_per_side, double grid_m);

}  // namespace sb::sim
