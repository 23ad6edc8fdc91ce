#pragma once
// The fixed rough bases a pile flows on. Three kinds:
//
// * monolayer: a saturated random monolayer of glued spheres, centres at
//   z = 0. Built by random sequential addition without overlap until no
//   further sphere fits, then every remaining hole whose centre is farther
//   than `kMonolayerCoverDistance` (in the plane) from all base centres gets
//   a sphere, lowered until it touches its neighbours. Every point of the
//   plane is then within that distance of a base centre, which blocks the
//   band -0.43 d < z < 0 everywhere: no mobile sphere can pass. Glued
//   spheres of another diameter than the pile's (lambda = d_base / d != 1)
//   form a saturated sparse base instead (below): lowered spheres of
//   another size would stack and leave gaps to pass through sideways.
// * slab: the monolayer with a layer of a settled random packing on top,
//   cut at a height `slab_thickness` above it (see scene.hpp, which pours it).
// * sparse: glued spheres (diameter lambda) dropped at random without
//   overlap until they cover a given fraction of the plane, or until no more
//   fit (glued-bead chutes have 0.5-0.6; random addition saturates near
//   0.547, 0.50-0.55 in a box of 100-200 d^2), resting on a plate: touching spheres of
//   diameter kPlateSphereDiameter on a square lattice, their tops at the glued
//   spheres' bottoms. Pile spheres sink into the layer's holes down to the
//   plate, never through it.
//
// The base's surface, from which depth profiles measure heights, is the mean
// top z + d/2 of the exposed base spheres: those with no base sphere above
// them closer in the plane than half their contact distance.
#include <cstdint>

#include "chute/box.hpp"
#include "chute/particles.hpp"
#include "chute/random.hpp"

namespace chute {

enum class BaseKind { monolayer, slab, sparse };

// Every point of the base plane lies within this in-plane distance (in units
// of the pair's contact distance) of some base centre.
inline constexpr double kMonolayerCoverDistance = 0.9;

// The plate under a sparse base: its spheres' diameter [d], and the height
// below which a base sphere's top marks it as the plate (plate tops lie at
// -lambda/2 <= -0.25 d; every glued sphere's top, lowered ones included, is
// above -0.1 d).
inline constexpr double kPlateSphereDiameter = 0.5;
inline constexpr double kPlateTop = -0.2;

// Draws a diameter: uniform in [1 - w, 1 + w] for relative width w, exactly 1 for w = 0.
double draw_diameter(Random& random, double polydispersity);

// Appends a monolayer of fixed particles of the pile's size (ids from particles.size()).
void add_monolayer_base(Particles& particles, const PeriodicBox& box, double polydispersity, Random& random);

// Appends a sparse base: the plate, then glued spheres of `diameter`
// (lambda) times the drawn one until they cover `area_fraction` of the
// plane (0: until no more fit). Returns the fraction covered (at least the
// one asked for); an InputError naming base_area_fraction when random
// addition cannot reach it.
double add_sparse_base(Particles& particles, const PeriodicBox& box, double polydispersity, double diameter,
                       double area_fraction, Random& random);

// Largest in-plane distance from any point of the plane z = 0 to the nearest
// fixed particle's centre, sampled on a grid of the given spacing.
double largest_base_hole(const Particles& particles, const PeriodicBox& box, double spacing);

// Mean top of the exposed base spheres (0 when there is no base).
double base_surface_height(const Particles& particles, const PeriodicBox& box);

}  // namespace chute
