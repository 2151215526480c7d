#pragma once
// A configuration on disk: one extended-XYZ frame that OVITO and ASE read, holding the box
// (Lattice=, pbc=), its walls, the knob offset, the frame's Time= and Temperature= (kinetic, in
// eps, when known), and per grain its type, centre, diameter, mass (column masses, as ASE reads
// it), orientation theta (radians, wrapped to (-pi, pi]) and number of knobs (0: a plain disk).
// Doubles are written as the shortest text that reads back to them, so a file read back gives
// the very same numbers. A knobbed grain's row is followed by one row per knob, type "knob", at
// the site its pose puts it (model/knobbed_body.hpp), with the knob's diameter, mass 0 and knobs
// 0: a viewer draws the knobs as particles of their own type; grains reads them only to check
// them (they may be left out: the pose places them), so the count line counts grains and knob
// rows, and a configuration is the grains alone.
//
//   34
//   Lattice="6 0 0 0 4.33 0 0 0 1"
//   Properties=type:S:1:pos:R:3:diameter:R:1:radius:R:1:masses:R:1:... S 0.5 0.5 0 1 0.5 0.01 0 0
//   K 1.5 0.5 0 1 0.5 1 0.25 3
//   knob 1.98 0.62 0 0.1547 0.0773 0 0.25 0
//
// The radius column (half the diameter) is there for OVITO, which draws particles by radius.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "body_state.hpp"
#include "io/scene_schema.hpp"
#include "model/box.hpp"
#include "protocols/scene.hpp"
#include "state.hpp"

namespace grains {

// A file that is not a well-formed configuration; the message names the file and line. A kind
// of SceneError: bad input, refused before anything runs (exit status 2).
struct ConfigurationError : SceneError {
    explicit ConfigurationError(const std::string& what) : SceneError(what) {}
};

struct ConfiguredGrain {
    std::string species; // S light, L heavy, K knobbed (a label; nothing is derived from it)
    double x = 0.0, y = 0.0;
    double diameter = 1.0; // of the core
    double mass = 1.0;
    double theta = 0.0; // orientation (0 for a plain disk)
    int knobs = 0;      // 0, 3 or 6
};

struct Configuration {
    Box box;
    double knob_offset = 0.5; // knob centre to grain centre, in units of the grain's diameter
    double time = std::numeric_limits<double>::quiet_NaN();        // Time= of the frame, if given
    double temperature = std::numeric_limits<double>::quiet_NaN(); // Temperature=, if given
    std::size_t frames = 1;  // frames in the file read (a trajectory): this is the last
    std::size_t wrapped = 0; // grain centres read outside the periodic box, wrapped into it
    std::vector<ConfiguredGrain> grains;

    std::size_t size() const { return grains.size(); }
    std::vector<bool> knobbed() const;
    std::vector<double> xs() const;
    std::vector<double> ys() const;
};

// The grains of a State: its plain grains and composite bodies in site order (knob sites are
// folded into their bodies), at their current positions wrapped into the box. Species: K for a
// knobbed grain, else L above mass_split and S at or below it. Throws std::invalid_argument when
// the bodies do not share one knob offset.
Configuration configuration_of(const State& st, double mass_split);
// An orientation in (-pi, pi], as every file grains writes gives it.
double wrapped_angle(double theta);
// The mass between a scene's light and heavy grains: m_S sqrt(m_L / m_S).
double species_mass_split(const Scene& sc);

// The file's text, and the file itself, written whole or not at all (OutputError).
std::string format_configuration(const Configuration& c);
void write_configuration(const std::string& path, const Configuration& c);
void write_configuration(const std::string& path, const State& st, double mass_split);

// Parses a configuration; `source` names it in errors. Refuses (ConfigurationError, naming the
// line): a missing or malformed count or header, a Lattice that is not a rectangle, pbc and walls
// that disagree, a row with the wrong number of fields, a field that is not a finite number, a
// diameter, radius or mass that is not positive (or a radius not half the diameter), a knob
// count other than 0, 3 or 6, a centre outside a walled direction's (0, L), fewer or more rows
// than the count.
Configuration parse_configuration(const std::string& text, const std::string& source);
// Reads and parses a configuration file: a regular file only (a directory, FIFO, device or
// socket is refused before it is read, so a FIFO never blocks and /dev/zero is never read) of at
// most kMaxConfigurationBytes.
Configuration read_configuration(const std::string& path);

// 256 MiB: some 2.5 million grains at the ~100 bytes of a row grains writes.
inline constexpr std::uint64_t kMaxConfigurationBytes = std::uint64_t{256} << 20;

// Text from a file or a command line as an error shows it: bytes outside printable ASCII as
// \xHH, cut after max_chars characters ("..." marks the cut).
std::string shown(const std::string& s, std::size_t max_chars = 60);

// The bodies to rebuild a State from (make_body_state), at rest.
std::vector<BodySpec> bodies_of(const Configuration& c);

} // namespace grains
