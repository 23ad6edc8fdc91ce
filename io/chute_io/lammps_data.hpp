#pragma once
// LAMMPS data files (atom_style sphere), so that a state of ours can be run
// by LAMMPS and a LAMMPS state by us.
//
//   Atoms section:      atom-ID atom-type diameter density x y z [ix iy iz]
//   Velocities section: atom-ID vx vy vz wx wy wz
//
// Atom type 1 is a mobile particle, type 2 a fixed base particle. LAMMPS
// derives each mass from diameter and density; the writer picks the density
// that makes LAMMPS' arithmetic give back our mass exactly, and the reader
// repeats that arithmetic. Doubles are written with %.17g, so a round trip
// is bit exact (the one exception: a mass that no double density reproduces
// under LAMMPS' formula, about 0.2 % of random diameters and never d = 1,
// comes back as the nearest one, an ulp away).
#include <iosfwd>
#include <string>

#include "chute/box.hpp"
#include "chute/particles.hpp"

namespace chute_io {

inline constexpr int kLammpsMobileType = 1;
inline constexpr int kLammpsBaseType = 2;

struct LammpsData {
  chute::Particles particles;
  chute::PeriodicBox box;
};

// Writes atoms in the order of our ids, with file id = our id + 1 (LAMMPS
// ids are positive). Throws std::runtime_error if the stream fails.
void write_lammps_data(std::ostream& out, const chute::Particles& particles, const chute::PeriodicBox& box,
                       const std::string& title);
void write_lammps_data(const std::string& path, const chute::Particles& particles,
                       const chute::PeriodicBox& box, const std::string& title);

// Reads a file written by us or by LAMMPS' write_data. Our ids are the ranks
// of the file's ids (which may be any distinct positive integers, in any
// order); positions are taken relative to (xlo, ylo), and L_x = xhi - xlo,
// L_y = yhi - ylo. Velocities are zero where the file has no Velocities
// section. Bad input throws InputError whose field is "<source> line <n>".
LammpsData read_lammps_data(std::istream& in, const std::string& source = "LAMMPS data");
LammpsData read_lammps_data(const std::string& path);

// The density LAMMPS needs to compute `mass` for a sphere of `diameter`.
double lammps_density(double mass, double diameter);
// The mass LAMMPS computes from diameter and density (atom_vec_sphere.cpp).
double lammps_mass(double diameter, double density);

}  // namespace chute_io
