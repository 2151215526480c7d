#pragma once
#include <stdexcept>
#include <string>

namespace grains {

// Thrown when the state goes non-finite; the run stops.
struct NonFiniteState : std::runtime_error {
    explicit NonFiniteState(const std::string& what) : std::runtime_error(what) {}
};

} // namespace grains
