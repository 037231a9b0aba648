// superball-seedpool: derives the hand-written seed pool from the canonical states' geometry and
// prints it as a pool file (or writes it with --out). Nothing here is evolved: it is a starting
// point with a physical rationale, until training replaces it.
//
// Heuristic. Every cable starts at the rest length that gives the nominal pretension on the
// undeformed icosahedron: L*sqrt(3/8) - T0/k (0.9186 m - 50 N / 3000 N/m = 0.9019 m). In each
// canonical state the base face lies on the ground and the robot should tip over the flop edge.
// With u = how far a cable's midpoint lies toward the flop edge (perpendicular to the edge, in the
// base plane, from the base centroid; -1..1) and h = its height above the base (0..1):
//
//   target = rest - gain * u * (floor + (1 - floor) * h),  gain = shorten_gain when u > 0,
//                                                                 lengthen_gain otherwise,
//
// clamped to [min, max]. High cables on the flop side pull the upper mass over the edge, those
// on the far side let it go; base cables (h = 0) keep the support triangle unless floor > 0.
//
//   superball-seedpool [--out FILE] [--shorten-gain-m 0.3] ...   (--help lists them)
//   superball-seedpool --print-roles        the role/cable table of policies/README.md
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>

#include "firmware/pooling/flop_states.hpp"
#include "policies/pool_file.hpp"

namespace {

using sb::topo::kCables;

struct SeedParams {
  double rod_length_m = 1.5;
  double pretension_N = 50.0;
  double cable_stiffness_N_per_m = 3000.0;
  // Chosen by hand from a few closed-loop trials (superball run, 20 s from each face): milder
  // gains lean the robot without tipping it. The far side paying cable out matters more than the
  // flop side pulling in, because a shortening motor stalls at 300 N and a lengthening one never.
  double shorten_gain_m = 0.30;
  double lengthen_gain_m = 0.80;
  double height_floor = 0.3;
  // The open (isosceles) base tips with far less lean; negative: same as closed.
  double open_shorten_gain_m = 0.0;
  double open_lengthen_gain_m = 0.30;
  double open_height_floor = 0.0;
  double min_length_m = 0.60;
  double max_length_m = 1.10;
  std::uint32_t version = 1;
};

struct Vec {
  double x = 0, y = 0, z = 0;
};
Vec operator+(Vec a, Vec b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
Vec operator-(Vec a, Vec b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
Vec operator*(double k, Vec a) {
  return {k * a.x, k * a.y, k * a.z};
}
double dot(Vec a, Vec b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
Vec unit(Vec a) {
  return (1.0 / std::sqrt(dot(a, a))) * a;
}

Vec node(int n) {
  const sb::topo::IVec3 p = sb::topo::kNodePositionsQ[n];
  return {double(p.x), double(p.y), double(p.z)};  // quarter rod lengths: only directions matter
}

// Where each cable's midpoint lies in a canonical state: toward the flop edge (u) and above the
// base (h), both normalised to the largest magnitude over the 24 cables.
struct Placement {
  std::array<double, kCables> u{};
  std::array<double, kCables> h{};
};

Placement place(sb::topo::FaceKind kind) {
  const auto& face = sb::topo::kFaceList[sb::pool::first_face_of_kind(kind)];
  const int slot = sb::pool::kFlopStateList[sb::pool::canonical_state(kind)].edge_slot;
  const Vec a = node(face.nodes[slot]);
  const Vec b = node(face.nodes[(slot + 1) % 3]);
  const Vec c = node(face.nodes[(slot + 2) % 3]);
  const Vec centroid = (1.0 / 3.0) * (a + b + c);
  const sb::topo::IVec3 n = face.normal();
  const Vec up = unit(Vec{-double(n.x), -double(n.y), -double(n.z)});  // outward normal = ground
  // The tipping direction is perpendicular to the edge; for the isosceles open face that is not
  // the centroid-to-midpoint direction, so project the edge out.
  const Vec edge = unit(b - a);
  const Vec away = (0.5 * (a + b)) - c;
  const Vec toward = unit(away - dot(away, edge) * edge);

  Placement p;
  double u_max = 0, h_max = 0;
  for (int r = 0; r < kCables; ++r) {
    const auto e = sb::topo::kCableEdges[r];
    const Vec mid = (0.5 * (node(e.a) + node(e.b))) - centroid;
    p.u[r] = dot(mid, toward);
    p.h[r] = dot(mid, up);
    u_max = std::max(u_max, std::abs(p.u[r]));
    h_max = std::max(h_max, p.h[r]);
  }
  for (int r = 0; r < kCables; ++r) {
    // Base cables are at h = 0 exactly in exact arithmetic; do not let rounding make them -0.
    p.u[r] = std::abs(p.u[r]) < 1e-12 ? 0.0 : p.u[r] / u_max;
    p.h[r] = std::abs(p.h[r]) < 1e-12 ? 0.0 : p.h[r] / h_max;
  }
  return p;
}

double rest_length_m(const SeedParams& s) {
  return s.rod_length_m * std::sqrt(3.0 / 8.0) - s.pretension_N / s.cable_stiffness_N_per_m;
}

sb::fw::PoolTargets seed_targets(const SeedParams& s) {
  sb::fw::PoolTargets t{};
  for (int k = 0; k < sb::pool::kCanonicalStates; ++k) {
    const Placement p = place(static_cast<sb::topo::FaceKind>(k));
    const bool open = k == static_cast<int>(sb::topo::FaceKind::kOpen);
    const auto pick = [open](double open_value, double closed_value) {
      return open && open_value >= 0.0 ? open_value : closed_value;
    };
    const double shorten = pick(s.open_shorten_gain_m, s.shorten_gain_m);
    const double lengthen = pick(s.open_lengthen_gain_m, s.lengthen_gain_m);
    const double floor = pick(s.open_height_floor, s.height_floor);
    for (int r = 0; r < kCables; ++r) {
      const double gain = p.u[r] > 0 ? shorten : lengthen;
      const double lean = gain * p.u[r] * (floor + (1.0 - floor) * p.h[r]);
      t[k][r] =
          static_cast<float>(std::clamp(rest_length_m(s) - lean, s.min_length_m, s.max_length_m));
    }
  }
  return t;
}

std::string config_json(const SeedParams& s) {
  nlohmann::ordered_json c;
  c["heuristic"] = "lean toward the flop edge: rest - gain*u*(floor + (1-floor)*h), clamped";
  c["rod_length_m"] = s.rod_length_m;
  c["pretension_N"] = s.pretension_N;
  c["cable_stiffness_N_per_m"] = s.cable_stiffness_N_per_m;
  c["rest_length_m"] = rest_length_m(s);
  c["shorten_gain_m"] = s.shorten_gain_m;
  c["lengthen_gain_m"] = s.lengthen_gain_m;
  c["height_floor"] = s.height_floor;
  c["open_shorten_gain_m"] = s.open_shorten_gain_m;
  c["open_lengthen_gain_m"] = s.open_lengthen_gain_m;
  c["open_height_floor"] = s.open_height_floor;
  c["min_length_m"] = s.min_length_m;
  c["max_length_m"] = s.max_length_m;
  return c.dump();
}

const char* role_kind(sb::topo::FaceKind kind, int cable) {
  const auto& face = sb::topo::kFaceList[sb::pool::first_face_of_kind(kind)];
  const auto e = sb::topo::kCableEdges[cable];
  if (e == face.edge(0)) return "flop edge";
  const int in_base = int(face.has(e.a)) + int(face.has(e.b));
  if (in_base == 2) return "base side";
  if (in_base == 1) return "from base";
  return "above";
}

void print_roles() {
  using sb::topo::FaceKind;
  const Placement closed = place(FaceKind::kClosed);
  const Placement open = place(FaceKind::kOpen);
  const auto& fc = sb::topo::kFaceList[sb::pool::first_face_of_kind(FaceKind::kClosed)].nodes;
  const auto& fo = sb::topo::kFaceList[sb::pool::first_face_of_kind(FaceKind::kOpen)].nodes;
  std::printf("closed ABC = %d,%d,%d (flop edge AB); open DEF = %d,%d,%d (flop edge DE)\n\n", fc[0],
              fc[1], fc[2], fo[0], fo[1], fo[2]);
  std::printf("| role | cable | closed: where | u | h | open: where | u | h |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (int r = 0; r < kCables; ++r) {
    const auto e = sb::topo::kCableEdges[r];
    std::printf("| %d | %d-%d | %s | %+.2f | %.2f | %s | %+.2f | %.2f |\n", r, e.a, e.b,
                role_kind(FaceKind::kClosed, r), closed.u[r], closed.h[r],
                role_kind(FaceKind::kOpen, r), open.u[r], open.h[r]);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Print the hand-written seed pool derived from the canonical geometry",
               "superball-seedpool"};
  SeedParams s;
  std::string out;
  bool roles = false;
  app.add_option("--out", out, "write the pool file here instead of stdout");
  app.add_option("--version", s.version, "pool version")->capture_default_str();
  app.add_option("--rod-length-m", s.rod_length_m)->capture_default_str();
  app.add_option("--pretension-N", s.pretension_N)->capture_default_str();
  app.add_option("--cable-stiffness-N-per-m", s.cable_stiffness_N_per_m)->capture_default_str();
  app.add_option("--shorten-gain-m", s.shorten_gain_m, "most shortening, at u = 1, h = 1")
      ->capture_default_str();
  app.add_option("--lengthen-gain-m", s.lengthen_gain_m, "most lengthening, at u = -1, h = 1")
      ->capture_default_str();
  app.add_option("--height-floor", s.height_floor, "share of the lean applied at h = 0")
      ->capture_default_str();
  app.add_option("--open-shorten-gain-m", s.open_shorten_gain_m, "open base; < 0: as closed")
      ->capture_default_str();
  app.add_option("--open-lengthen-gain-m", s.open_lengthen_gain_m, "open base; < 0: as closed")
      ->capture_default_str();
  app.add_option("--open-height-floor", s.open_height_floor, "open base; < 0: as closed")
      ->capture_default_str();
  app.add_option("--min-length-m", s.min_length_m)->capture_default_str();
  app.add_option("--max-length-m", s.max_length_m)->capture_default_str();
  app.add_flag("--print-roles", roles, "print the role/cable table (Markdown) and exit");
  CLI11_PARSE(app, argc, argv);

  if (roles) {
    print_roles();
    return 0;
  }
  // The command as rerun from the source tree: the arguments that shaped the numbers, not --out.
  std::string command = "superball-seedpool";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--out") {
      ++i;
      continue;
    }
    if (arg.rfind("--out=", 0) == 0) continue;
    command += " " + arg;
  }
  sb::policies::PoolMetadata meta;
  meta.description =
      "Hand-written seed pool, not evolved: each role leans the robot toward the flop edge by a "
      "geometric heuristic (policies/tools/make_seed_pool.cpp). A stand-in until training "
      "produces an evolved pool.";
  meta.origin.kind = "hand-written";
  meta.origin.command = command;
  meta.origin.seed = 0;
  meta.origin.config_json = config_json(s);
  try {
    const sb::fw::Pool pool = sb::fw::make_pool(s.version, seed_targets(s));
    if (out.empty()) {
      std::fputs(sb::policies::format_pool_file(pool, meta).c_str(), stdout);
    } else {
      sb::policies::save_pool_file(out, pool, meta);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "superball-seedpool: %s\n", e.what());
    return 1;
  }
  return 0;
}
