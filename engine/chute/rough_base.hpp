#pragma once
// The fixed rough bases a pile flows on. Two kinds:
//
// * monolayer: a saturated random monolayer of glued spheres, centres at
//   z = 0. Built by random sequential addition without overlap until no
//   further sphere fits, then every remaining hole whose centre is farther
//   than `kMonolayerCoverDistance` (in the plane) from all base centres gets
//   a sphere, lowered until it touches its neighbours. Every point of the
//   plane is then within that distance of a base centre, which blocks the
//   band -0.43 d < z < 0 everywhere: no mobile sphere can pass.
// * slab: the monolayer with a layer of a settled random packing on top,
//   cut at a height `slab_thickness` above it (see scene.hpp, which pours it).
//
// The base's surface, from which depth profiles measure heights, is the mean
// top z + d/2 of the exposed base spheres: those with no base sphere above
// them closer in the plane than half their contact distance.
#include <cstdint>

#include "chute/box.hpp"
#include "chute/particles.hpp"
#include "chute/random.hpp"

namespace chute {

enum class BaseKind { monolayer, slab };

// Every point of the base plane lies within this in-plane distance (in units
// of the pair's contact distance) of some base centre.
inline constexpr double kMonolayerCoverDistance = 0.9;

// Draws a diameter: uniform in [1 - w, 1 + w] for relative width w, exactly 1 for w = 0.
double draw_diameter(Random& random, double polydispersity);

// Appends a monolayer of fixed particles (ids from particles.size()).
void add_monolayer_base(Particles& particles, const PeriodicBox& box, double polydispersity, Random& random);

// Largest in-plane distance from any point of the plane z = 0 to the nearest
// fixed particle's centre, sampled on a grid of the given spacing.
double largest_base_hole(const Particles& particles, const PeriodicBox& box, double spacing);

// Mean top of the exposed base spheres (0 when there is no base).
double base_surface_height(const Particles& particles, const PeriodicBox& box);

}  // namespace chute
