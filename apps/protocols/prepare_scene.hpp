#pragma once
// From a validated scene to a relaxed packing at the scene's pressure, ready to drive.
#include <memory>

#include "model/contacts.hpp"
#include "protocols/scene.hpp"
#include "relax.hpp"
#include "simulation.hpp"

namespace grains {

struct PreparedScene {
    Snapshot lattice;         // as built, before inflation
    TimeStepChoice time_step; // checked against the relaxed packing's limit too
    RelaxResult relax;        // Delta and pressure reached (empty when no target)
    ContactSummary contacts;  // of the relaxed packing
    double packing_fraction = 0.0; // the grains' disks over the box (overlaps counted twice)
    double covered_fraction = 0.0; // the box covered, each overlap once (NaN: not computed)
    std::size_t lattice_contacts = 0;     // the lattice's own network (grains just touching)
    bool network_intact = true;           // the relaxed packing kept the lattice's contacts
    bool stability_checked = false;       // dense spectrum used (N <= kDenseStabilityMaxGrains)
    double lambda_min = 0.0;              // lowest non-zero eigenvalue of the dynamical matrix
    double control_pressure_before = 0.0; // pressure before the control grain was resized
    std::string warning;                  // what the user must know about this packing
    double setup_seconds = 0.0;
    std::unique_ptr<Simulation> sim; // relaxed, rebased, forces current, drive off
};

// Validates the time step before anything runs, then relaxes to pressure.target; refuses a
// relaxed packing that is mechanically unstable (check_mechanical_stability).
PreparedScene prepare_scene(const Scene& sc, int threads);

} // namespace grains
