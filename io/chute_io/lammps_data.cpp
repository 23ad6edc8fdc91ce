#include "chute_io/lammps_data.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "chute/errors.hpp"

namespace chute_io {

using chute::InputError;
using chute::Particles;
using chute::PeriodicBox;
using chute::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;  // LAMMPS' MY_PI

// ---------------------------------------------------------------- masses

// LAMMPS (AtomVecSphere::data_atom_post) sets rmass = density * (4 pi/3 r^3)
// with r = d/2, evaluated left to right; the same expression here gives the
// same double.
double lammps_sphere_volume(double diameter) {
  const double r = 0.5 * diameter;
  return 4.0 * kPi / 3.0 * r * r * r;
}

// ---------------------------------------------------------------- writing

std::vector<std::size_t> indices_by_id(const Particles& p) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  return order;
}

struct ZBounds {
  double lo, hi;
};

// LAMMPS needs z bounds although our box is open in z. They enclose every
// sphere with 1 d to spare below and max(10 d, pile height) above: a flowing
// pile dilates and the odd particle leaps well above the surface. With the
// boundary `p p m` LAMMPS shrink-wraps z anyway; with `f` this margin is
// what keeps particles from being lost.
ZBounds z_bounds(const Particles& p) {
  if (p.size() == 0) return {-1.0, 10.0};
  double bottom = std::numeric_limits<double>::infinity();
  double top = -bottom;
  for (std::size_t i = 0; i < p.size(); ++i) {
    bottom = std::min(bottom, p.position[i].z() - 0.5 * p.diameter[i]);
    top = std::max(top, p.position[i].z() + 0.5 * p.diameter[i]);
  }
  return {bottom - 1.0, top + std::max(10.0, top - bottom)};
}

std::string single_line(std::string text) {
  std::replace_if(
      text.begin(), text.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return text;
}

void write_header(std::ostream& out, const Particles& p, const PeriodicBox& box, const std::string& title) {
  const ZBounds z = z_bounds(p);
  char buf[256];
  out << single_line(title) << "\n\n" << p.size() << " atoms\n2 atom types\n\n";
  std::snprintf(buf, sizeof buf, "0 %.17g xlo xhi\n0 %.17g ylo yhi\n%.17g %.17g zlo zhi\n", box.length_x,
                box.length_y, z.lo, z.hi);
  out << buf;
}

void write_atoms(std::ostream& out, const Particles& p, const std::vector<std::size_t>& order) {
  out << "\nAtoms # sphere\n\n";
  char buf[512];
  for (std::size_t i : order) {
    const Vec3& r = p.position[i];
    std::snprintf(buf, sizeof buf, "%lld %d %.17g %.17g %.17g %.17g %.17g %d %d 0\n",
                  static_cast<long long>(p.id[i]) + 1, p.is_fixed(i) ? kLammpsBaseType : kLammpsMobileType,
                  p.diameter[i], lammps_density(p.mass[i], p.diameter[i]), r.x(), r.y(), r.z(),
                  static_cast<int>(p.image_x[i]), static_cast<int>(p.image_y[i]));
    out << buf;
  }
}

void write_velocities(std::ostream& out, const Particles& p, const std::vector<std::size_t>& order) {
  out << "\nVelocities\n\n";
  char buf[512];
  for (std::size_t i : order) {
    const Vec3& v = p.velocity[i];
    const Vec3& w = p.angular_velocity[i];
    std::snprintf(buf, sizeof buf, "%lld %.17g %.17g %.17g %.17g %.17g %.17g\n",
                  static_cast<long long>(p.id[i]) + 1, v.x(), v.y(), v.z(), w.x(), w.y(), w.z());
    out << buf;
  }
}

// ---------------------------------------------------------------- reading

struct Line {
  std::size_t number = 0;
  std::string text;     // without the comment, trimmed
  std::string comment;  // after '#', trimmed
};

std::string trim(std::string_view s) {
  const auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  return std::string(s);
}

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> tokens;
  std::size_t k = 0;
  while (k < s.size()) {
    while (k < s.size() && std::isspace(static_cast<unsigned char>(s[k]))) ++k;
    const std::size_t start = k;
    while (k < s.size() && !std::isspace(static_cast<unsigned char>(s[k]))) ++k;
    if (k > start) tokens.push_back(s.substr(start, k - start));
  }
  return tokens;
}

// A section keyword starts with a letter; every data or header line with a number.
bool is_keyword(const Line& line) {
  return !line.text.empty() && std::isalpha(static_cast<unsigned char>(line.text.front()));
}

struct AtomRecord {
  std::int64_t file_id = 0;
  int type = 0;
  double diameter = 0.0;
  double density = 0.0;
  Vec3 position = Vec3::Zero();
  std::int32_t image_x = 0;
  std::int32_t image_y = 0;
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
  std::size_t line = 0;           // of its Atoms line
  std::size_t velocity_line = 0;  // 0: no Velocities line yet
};

struct Header {
  std::int64_t atoms = -1;
  std::int64_t atom_types = -1;
  std::optional<std::pair<double, double>> bounds[3];
};

class DataFileParser {
 public:
  DataFileParser(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}

  LammpsData parse() {
    if (!next_line()) fail(1, "empty file (expected a title line)");
    std::optional<Line> section = parse_header();  // the first section keyword
    bool atoms_read = false;
    bool velocities_read = false;
    while (section) {
      const Line keyword = *section;
      if (keyword.text == "Atoms") {
        if (atoms_read) fail(keyword.number, "second Atoms section");
        check_atom_style(keyword);
        section = parse_atoms();
        atoms_read = true;
      } else if (keyword.text == "Velocities") {
        if (!atoms_read) fail(keyword.number, "Velocities section before the Atoms section");
        if (velocities_read) fail(keyword.number, "second Velocities section");
        section = parse_velocities();
        velocities_read = true;
      } else {
        fail(keyword.number, "unsupported section '" + keyword.text + "' (expected Atoms or Velocities)");
      }
    }
    return build();
  }

 private:
  [[noreturn]] void fail(std::size_t line, const std::string& why) const {
    throw InputError(source_ + " line " + std::to_string(line), why);
  }
  // Where a file that ends too early ends: its last line.
  std::size_t end_line() const { return std::max<std::size_t>(line_.number, 1); }

  bool next_line() {
    std::string raw;
    if (!std::getline(in_, raw)) return false;
    line_.number += 1;
    const std::size_t hash = raw.find('#');
    line_.text = trim(std::string_view(raw).substr(0, hash));
    line_.comment = hash == std::string::npos ? std::string() : trim(std::string_view(raw).substr(hash + 1));
    return true;
  }
  // The next line that holds more than a comment.
  bool next_content_line() {
    while (next_line())
      if (!line_.text.empty()) return true;
    return false;
  }

  // ---- numbers: the whole token must parse, and doubles must be finite.
  double number(std::string_view token, const char* what) const {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || end != token.data() + token.size() || !std::isfinite(value))
      fail(line_.number, std::string(what) + " '" + std::string(token) + "' is not a finite number");
    return value;
  }
  std::int64_t integer(std::string_view token, const char* what) const {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    std::int64_t value = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || end != token.data() + token.size())
      fail(line_.number, std::string(what) + " '" + std::string(token) + "' is not an integer");
    return value;
  }
  std::int32_t image_flag(std::string_view token, const char* what) const {
    const std::int64_t value = integer(token, what);
    if (value < std::numeric_limits<std::int32_t>::min() || value > std::numeric_limits<std::int32_t>::max())
      fail(line_.number, std::string(what) + " " + std::to_string(value) + " is out of range");
    return static_cast<std::int32_t>(value);
  }

  // ---- header: counts and box bounds, up to the first section keyword.
  Line parse_header() {
    while (next_content_line()) {
      if (is_keyword(line_)) {
        check_header_complete();
        return line_;
      }
      parse_header_line();
    }
    fail(end_line(), "the file ends in the header, before the Atoms section (truncated?)");
  }

  void parse_header_line() {
    const std::vector<std::string_view> t = split(line_.text);
    if (t.size() == 2 && t[1] == "atoms") {
      set_count(header_.atoms, t[0], "atom count");
    } else if (t.size() == 3 && t[1] == "atom" && t[2] == "types") {
      set_count(header_.atom_types, t[0], "atom type count");
      if (header_.atom_types < 1 || header_.atom_types > 2)
        fail(line_.number, "expected 1 or 2 atom types (1 mobile, 2 base), got " + std::string(t[0]));
    } else if (t.size() == 4 && (t[2] == "xlo" || t[2] == "ylo" || t[2] == "zlo")) {
      parse_bounds(t);
    } else if (t.size() == 6 && t[3] == "xy") {
      fail(line_.number, "triclinic boxes are not supported");
    } else {
      fail(line_.number, "unknown header line '" + line_.text + "'");
    }
  }

  void set_count(std::int64_t& count, std::string_view token, const char* what) {
    if (count >= 0) fail(line_.number, std::string("second ") + what);
    count = integer(token, what);
    if (count < 0) fail(line_.number, std::string(what) + " must be >= 0");
  }

  void parse_bounds(const std::vector<std::string_view>& t) {
    const int axis = t[2][0] - 'x';
    const std::string lo_name(t[2]);
    const std::string hi_name(1, lo_name[0]);
    if (t[3] != hi_name + "hi") fail(line_.number, "expected '" + lo_name + " " + hi_name + "hi'");
    if (header_.bounds[axis]) fail(line_.number, "second " + lo_name + " " + hi_name + "hi line");
    const double lo = number(t[0], lo_name.c_str());
    const double hi = number(t[1], (hi_name + "hi").c_str());
    if (!(hi > lo)) fail(line_.number, hi_name + "hi must be greater than " + lo_name);
    header_.bounds[axis] = std::make_pair(lo, hi);
  }

  void check_header_complete() const {
    if (header_.atoms < 0) fail(line_.number, "the header lacks the atom count ('<n> atoms')");
    if (header_.atom_types < 0) fail(line_.number, "the header lacks the atom type count ('2 atom types')");
    static const char* const kAxisLines[3] = {"xlo xhi", "ylo yhi", "zlo zhi"};
    for (int axis = 0; axis < 3; ++axis)
      if (!header_.bounds[axis])
        fail(line_.number, std::string("the header lacks the '") + kAxisLines[axis] + "' line");
    if (header_.atoms > std::numeric_limits<std::int32_t>::max())
      fail(line_.number, "more atoms than 32-bit ids can name");
  }

  void check_atom_style(const Line& keyword) const {
    if (!keyword.comment.empty() && keyword.comment != "sphere")
      fail(keyword.number, "Atoms section is for atom_style '" + keyword.comment + "', expected 'sphere'");
  }

  // ---- sections: data lines up to the next keyword or the end of the file.

  // Hands each data line of a section to `parse_line`; returns the keyword
  // that ends the section, or nothing at the end of the file.
  template <class ParseLine>
  std::optional<Line> read_section(ParseLine parse_line) {
    while (next_content_line()) {
      if (is_keyword(line_)) return line_;
      parse_line();
    }
    return std::nullopt;
  }

  std::optional<Line> parse_atoms() {
    const auto declared = static_cast<std::size_t>(header_.atoms);
    // A header may lie about the count: reserve no more than a plausible size.
    atoms_.reserve(std::min<std::size_t>(declared, std::size_t{1} << 20));
    std::optional<Line> next = read_section([&] {
      if (atoms_.size() == declared)
        fail(line_.number, "more atoms than the " + std::to_string(declared) + " the header declares");
      parse_atom_line();
    });
    if (atoms_.size() < declared)
      fail(next ? next->number : end_line(), "the Atoms section ends after " + std::to_string(atoms_.size()) +
                                                 " atoms, the header declares " + std::to_string(declared) +
                                                 (next ? "" : " (file truncated?)"));
    return next;
  }

  void parse_atom_line() {
    const std::vector<std::string_view> t = split(line_.text);
    if (t.size() != 7 && t.size() != 10)
      fail(line_.number,
           "an Atoms line has 7 or 10 columns (id type diameter density x y z [ix iy iz]), got " +
               std::to_string(t.size()));
    AtomRecord a;
    a.file_id = atom_id(t[0]);
    const std::int64_t type = integer(t[1], "atom type");
    if (type < 1 || type > header_.atom_types)
      fail(line_.number, "unknown atom type " + std::to_string(type) +
                             " (1 = mobile, 2 = base; the header declares " +
                             std::to_string(header_.atom_types) + ")");
    a.type = static_cast<int>(type);
    a.diameter = number(t[2], "diameter");
    if (!(a.diameter > 0.0)) fail(line_.number, "diameter must be > 0, got " + std::string(t[2]));
    a.density = number(t[3], "density");
    if (!(a.density > 0.0)) fail(line_.number, "density must be > 0, got " + std::string(t[3]));
    a.position = Vec3(number(t[4], "x"), number(t[5], "y"), number(t[6], "z"));
    if (t.size() == 10) {
      a.image_x = image_flag(t[7], "ix");
      a.image_y = image_flag(t[8], "iy");
      if (image_flag(t[9], "iz") != 0) fail(line_.number, "image flag iz must be 0 (z is not periodic)");
    }
    const auto [it, inserted] = index_of_id_.emplace(a.file_id, atoms_.size());
    if (!inserted)
      fail(line_.number, "duplicate atom id " + std::to_string(a.file_id) + " (first on line " +
                             std::to_string(atoms_[it->second].line) + ")");
    a.line = line_.number;
    atoms_.push_back(a);
  }

  std::int64_t atom_id(std::string_view token) const {
    const std::int64_t id = integer(token, "atom id");
    if (id < 1) fail(line_.number, "atom id must be a positive integer, got " + std::to_string(id));
    return id;
  }

  std::optional<Line> parse_velocities() {
    std::size_t count = 0;
    std::optional<Line> next = read_section([&] {
      parse_velocity_line();
      ++count;
    });
    if (count < atoms_.size())
      fail(next ? next->number : end_line(),
           "the Velocities section ends after " + std::to_string(count) + " lines, expected one per atom (" +
               std::to_string(atoms_.size()) + ")" + (next ? "" : " (file truncated?)"));
    return next;
  }

  void parse_velocity_line() {
    const std::vector<std::string_view> t = split(line_.text);
    if (t.size() != 7)
      fail(line_.number,
           "a Velocities line has 7 columns (id vx vy vz wx wy wz), got " + std::to_string(t.size()));
    const std::int64_t id = atom_id(t[0]);
    const auto it = index_of_id_.find(id);
    if (it == index_of_id_.end())
      fail(line_.number, "Velocities line for unknown atom id " + std::to_string(id));
    AtomRecord& a = atoms_[it->second];
    if (a.velocity_line != 0)
      fail(line_.number, "second Velocities line for atom id " + std::to_string(id) + " (first on line " +
                             std::to_string(a.velocity_line) + ")");
    a.velocity = Vec3(number(t[1], "vx"), number(t[2], "vy"), number(t[3], "vz"));
    a.angular_velocity = Vec3(number(t[4], "wx"), number(t[5], "wy"), number(t[6], "wz"));
    a.velocity_line = line_.number;
  }

  // ---- the engine's particles: ids are ranks of file ids, base first.
  LammpsData build() const {
    std::vector<std::size_t> by_file_id(atoms_.size());
    std::iota(by_file_id.begin(), by_file_id.end(), std::size_t{0});
    std::sort(by_file_id.begin(), by_file_id.end(),
              [&](std::size_t a, std::size_t b) { return atoms_[a].file_id < atoms_[b].file_id; });
    std::vector<std::int32_t> our_id(atoms_.size());
    for (std::size_t rank = 0; rank < by_file_id.size(); ++rank)
      our_id[by_file_id[rank]] = static_cast<std::int32_t>(rank);

    const auto [xlo, xhi] = *header_.bounds[0];
    const auto [ylo, yhi] = *header_.bounds[1];
    LammpsData data;
    data.box = PeriodicBox{xhi - xlo, yhi - ylo};
    Particles& p = data.particles;
    p.reserve(atoms_.size());
    // Adding all base particles before any mobile one keeps every add an
    // append (Particles::add inserts base particles before the mobile ones).
    for (const bool fixed : {true, false}) {
      for (std::size_t k : by_file_id) {
        const AtomRecord& a = atoms_[k];
        if ((a.type == kLammpsBaseType) != fixed) continue;
        const Vec3 r(a.position.x() - xlo, a.position.y() - ylo, a.position.z());
        p.add(r, a.velocity, a.angular_velocity, a.diameter, lammps_mass(a.diameter, a.density), fixed,
              our_id[k]);
        p.image_x.back() = a.image_x;
        p.image_y.back() = a.image_y;
      }
    }
    return data;
  }

  std::istream& in_;
  std::string source_;
  Line line_;
  Header header_;
  std::vector<AtomRecord> atoms_;
  std::unordered_map<std::int64_t, std::size_t> index_of_id_;
};

}  // namespace

double lammps_mass(double diameter, double density) { return density * lammps_sphere_volume(diameter); }

double lammps_density(double mass, double diameter) {
  const double volume = lammps_sphere_volume(diameter);
  const double quotient = mass / volume;
  // The rounded quotient can miss `mass` by an ulp once LAMMPS multiplies it
  // back; a neighbouring double usually hits it exactly.
  double best = quotient;
  double best_error = std::abs(lammps_mass(diameter, quotient) - mass);
  double below = quotient, above = quotient;
  for (int step = 0; step < 4 && best_error > 0.0; ++step) {
    below = std::nextafter(below, 0.0);
    above = std::nextafter(above, std::numeric_limits<double>::infinity());
    for (const double candidate : {below, above}) {
      const double error = std::abs(lammps_mass(diameter, candidate) - mass);
      if (error < best_error) {
        best = candidate;
        best_error = error;
      }
    }
  }
  return best;
}

void write_lammps_data(std::ostream& out, const Particles& particles, const PeriodicBox& box,
                       const std::string& title) {
  const std::vector<std::size_t> order = indices_by_id(particles);
  write_header(out, particles, box, title);
  write_atoms(out, particles, order);
  write_velocities(out, particles, order);
  out.flush();
  if (!out) throw std::runtime_error("writing the LAMMPS data file failed");
}

void write_lammps_data(const std::string& path, const Particles& particles, const PeriodicBox& box,
                       const std::string& title) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot open '" + path + "' for writing");
  write_lammps_data(out, particles, box, title);
}

LammpsData read_lammps_data(std::istream& in, const std::string& source) {
  return DataFileParser(in, source).parse();
}

LammpsData read_lammps_data(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open the LAMMPS data file for reading");
  return read_lammps_data(in, path);
}

}  // namespace chute_io
