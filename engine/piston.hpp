#pragma once
// A piston for walled scenes: the top wall (y = Ly) is a body of mass W (mass) with damping
// gamma, pressed down by the force p Lx and pushed up by the grains' total force on it,
// W d2Ly/dt2 = F_top - p Lx - gamma dLy/dt. The bottom wall stays at y = 0; grains are not
// rescaled (the wall moves, as a real piston does), so the time-averaged force on the wall is
// the pressure times Lx, kinetic part included.
namespace grains {

struct WallPiston {
    double target_pressure = 0.0;
    double mass = 0.0;     // W; <= 0: a default from the state (see the implementation)
    double damping = -1.0; // gamma; < 0: critical damping for W and the packing's stiffness
};

} // namespace grains
