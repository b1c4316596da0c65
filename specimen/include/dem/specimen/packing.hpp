// Random dense assemblies of non-contacting spheres in a cylinder or a wedge of one
// (Cui, O'Sullivan & O'Neill 2007, "Validation of the test environment": the initial
// coordinates come from Jodrey & Tory 1985; ../shared/research/validation.md §5.1).
//
// The algorithm is Jodrey & Tory's with simultaneous moves (the force-biased variant of
// Moscinski & Bargiel 1989): every sphere i has a nominal radius r_i and is seen at two
// scales, an outer s_out r_i and an inner s_in r_i; s_in is the largest scale at which no two
// spheres overlap and no sphere crosses the domain's surface. Starting from uniformly random
// centres and an outer scale at which the spheres would fill the domain, each sweep moves
// every overlapping pair (at the outer scale) apart along its line of centres by half its
// overlap and pushes spheres back inside the domain, then shrinks the outer scale towards the
// inner one. The sweep stops when the inner scale reaches the requested placement scale:
// the spheres, drawn at that scale, touch nothing (a gap of `gap` relative remains).
//
// Domain: 0 <= z <= height, distance from the z axis <= radius, and, for sectors >= 3, the
// wedge 0 <= phi < 2 pi / sectors with circumferential periodicity (a sphere near a plane sees
// the rotated images of the spheres across it; near the axis, the images of all sectors), or
// bounded by the two rigid radial planes instead (`radial_walls`, the paper's alternative).
#pragma once
#include <cstdint>
#include <vector>

#include "dem/vec3.hpp"

namespace dem::specimen {

struct Domain {
  int sectors = 1;            // 1: the full cylinder; >= 3: a wedge of 2 pi / sectors
  double radius = 0.0;        // [m]
  double height = 0.0;        // [m]
  bool radial_walls = false;  // a wedge between rigid planes instead of periodic ones
  double volume() const;
  bool periodic() const { return sectors >= 3 && !radial_walls; }
};

struct PackingParams {
  Domain domain;
  std::vector<double> radii;  // nominal radius of each sphere [m]
  double scale = 1.0;         // the spheres are placed at scale * nominal radius
  double gap = 1e-3;          // relative gap left between them at that scale
  double contraction = 0.02;  // fraction of (s_out - s_in) removed per sweep
  std::uint64_t seed = 1;
  int max_sweeps = 200000;
};

struct Packing {
  std::vector<Vec3> centres;
  std::vector<double> radii;  // scale * nominal radius
  int sweeps = 0;
  double inner_scale = 0.0;  // the largest scale without overlap reached
};

/// Places the spheres; throws std::runtime_error if the scale cannot be reached within
/// max_sweeps (the packing fraction asked is too high for the algorithm).
Packing jodrey_tory(const PackingParams& p);

/// Smallest gap (centre distance - r_i - r_j, and distance to the domain's surface - r_i)
/// over all pairs and images; negative for an overlap. Brute force: for tests and checks.
double smallest_gap(const Domain& d, const std::vector<Vec3>& c, const std::vector<double>& r);

/// Nominal radii for `count` spheres of the given sizes mixed by number in the given
/// fractions, shuffled with the seed (for a 1:1:1 mix of three sizes: fractions {1, 1, 1}).
std::vector<double> size_mix(std::size_t count, const std::vector<double>& sizes,
                             const std::vector<double>& fractions, std::uint64_t seed);

}  // namespace dem::specimen
