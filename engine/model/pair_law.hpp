#pragma once
// The pair law a scene chose, resolved once: which law (an index into PairLawTypes) and its
// energy scale. Loops are compiled per law; visit() hands a caller the concrete law, so each
// hot loop is picked once at setup and runs without a branch on the law. A new law is its header
// and one entry in PairLawTypes: the kernels, the Hessian and the scene key follow from the list.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

#include "hertzian_spring.hpp"
#include "linear_spring.hpp"

namespace grains {

// Every law, in the order the scene key lists them.
using PairLawTypes = std::tuple<LinearSpring, HertzianSpring>;
inline constexpr std::size_t kPairLawCount = std::tuple_size_v<PairLawTypes>;

template <class Law, class Tuple> struct law_index;
template <class Law, class... Ls> struct law_index<Law, std::tuple<Ls...>> {
    static constexpr std::size_t value = [] {
        constexpr bool same[] = {std::is_same_v<Law, Ls>...};
        for (std::size_t i = 0; i < sizeof...(Ls); ++i)
            if (same[i])
                return i;
        return sizeof...(Ls);
    }();
};
template <class Law> inline constexpr std::size_t law_index_v = law_index<Law, PairLawTypes>::value;
template <class Law>
concept PairLawType = law_index_v<Law> < kPairLawCount;

struct PairLaw {
  private:
    template <std::size_t I, class F> decltype(auto) visit_from(F&& f) const {
        using Law = std::tuple_element_t<I, PairLawTypes>;
        if constexpr (I + 1 == kPairLawCount)
            return f(Law{eps});
        else if (kind == I)
            return f(Law{eps});
        else
            return visit_from<I + 1>(std::forward<F>(f));
    }

  public:
    std::size_t kind = 0; // index into PairLawTypes
    double eps = 1.0;     // energy scale of every law

    PairLaw() = default;
    template <PairLawType Law> PairLaw(const Law& law) : kind(law_index_v<Law>), eps(law.eps) {}

    template <class Law> bool is() const { return kind == law_index_v<Law>; }
    template <PairLawType Law> Law as() const {
        if (!is<Law>())
            throw std::logic_error(std::string("pair law is ") + name() + ", not " + Law::name);
        return Law{eps};
    }

    // f(law) with the concrete law; every branch's result type must agree.
    template <class F> decltype(auto) visit(F&& f) const {
        return visit_from<0>(std::forward<F>(f));
    }

    const char* name() const {
        return visit([](const auto& law) { return std::decay_t<decltype(law)>::name; });
    }

    // The law named `name` (a scene's model.law) with scale eps; throws std::invalid_argument.
    static PairLaw named(std::string_view name, double eps) {
        PairLaw found;
        bool ok = false;
        for_each_law([&](auto tag) {
            using Law = typename decltype(tag)::type;
            if (!ok && name == Law::name) {
                found = PairLaw(Law{eps});
                ok = true;
            }
        });
        if (!ok)
            throw std::invalid_argument("unknown pair law '" + std::string(name) + "'");
        return found;
    }

    // f(std::type_identity<Law>{}) for every law in the list, in order.
    template <class F> static void for_each_law(F&& f) {
        [&]<std::size_t... I>(std::index_sequence<I...>) {
            (f(std::type_identity<std::tuple_element_t<I, PairLawTypes>>{}), ...);
        }
        (std::make_index_sequence<kPairLawCount>{});
    }
};

} // namespace grains
