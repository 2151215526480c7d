#pragma once
// The two half-steps of damped velocity Verlet on one velocity component, written once for every
// pass that applies them (the opening pass, the closing kick, the kicks in the force pass), so
// they all do the same operations in the same order. a = (dt/2) f / m, dh = exp(-b dt / (2 m)).
namespace grains {

// Closing kick(dt/2) then damp(dt/2).
template <bool Damp> inline double close_half(double v, double a, double dh) {
    v = v + a;
    if constexpr (Damp)
        v *= dh;
    return v;
}

// Opening damp(dt/2) then kick(dt/2).
template <bool Damp> inline double open_half(double v, double a, double dh) {
    if constexpr (Damp)
        v *= dh;
    return v + a;
}

} // namespace grains
