#include "io/figure_axes.hpp"

#include <cstdio>
#include <stdexcept>
#include <utility>

#include "io/scene_schema.hpp"

namespace grains {

std::string unit_label(std::string_view unit) {
    // The schema's unit words, in the order of docs/model.md's units.
    static const std::pair<std::string_view, std::string_view> words[] = {
        {"", ""},
        {"1", ""},
        {"length", R"($\sigma$)"},
        {"sigma", R"($\sigma$)"},
        {"lattice.sigma", R"($\sigma$)"},
        {"energy", R"($\epsilon$)"},
        {"eps", R"($\epsilon$)"},
        {"mass", R"($m$)"},
        {"time", R"($\sqrt{m\sigma^2/\epsilon}$)"},
        {"1 / time", R"($\sqrt{\epsilon/m\sigma^2}$)"},
        {"eps / sigma^2", R"($\epsilon/\sigma^2$)"},
        {"mass / time", R"(mass / time = $\sqrt{m\epsilon}/\sigma$)"}, // as the tables say it
        {"mass * length^2", R"($m\sigma^2$)"},
        {"mass * length^2 / time", R"($\sigma\sqrt{m\epsilon}$)"},
    };
    for (const auto& [w, text] : words)
        if (w == unit)
            return std::string(text);
    return std::string(unit); // counted units: drive periods, steps, grains, knobs, pairs
}

nlohmann::json axis_json(const std::string& key) {
    const SchemaKey* k = find_schema_key(key);
    if (k == nullptr)
        return {{"key", key}, {"symbol", key}, {"unit", ""}, {"label", key}};
    const std::string symbol =
        !k->symbol.empty() ? std::string(k->symbol) : std::string(k->meaning);
    const std::string unit = unit_label(k->unit);
    return {{"key", key},
            {"symbol", symbol},
            {"unit", unit},
            {"label", unit.empty() ? symbol : symbol + " [" + unit + "]"}};
}

namespace {

std::string value_text(const toml::node& n) {
    if (const auto* v = n.as_floating_point()) {
        char b[32];
        std::snprintf(b, sizeof b, "%g", v->get());
        std::string t = b; // 1e-06 as 1e-6, 1e+06 as 1e6
        if (const std::size_t e = t.find('e'); e != std::string::npos) {
            std::string sign = t[e + 1] == '-' ? "-" : "";
            std::size_t d = e + 2;
            while (d + 1 < t.size() && t[d] == '0')
                ++d;
            t = t.substr(0, e + 1) + sign + t.substr(d);
        }
        return t;
    }
    if (const auto* v = n.as_integer())
        return std::to_string(v->get());
    if (const auto* v = n.as_boolean())
        return v->get() ? "true" : "false";
    if (const auto* v = n.as_string())
        return v->get();
    throw std::invalid_argument("is not a number, string or boolean");
}

} // namespace

std::string fill_title(const std::string& text, const toml::table& resolved) {
    std::string out;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if ((c == '{' || c == '}') && i + 1 < text.size() && text[i + 1] == c) {
            out += c;
            ++i;
            continue;
        }
        if (c == '}')
            throw std::invalid_argument("has a '}' without its '{' (write '}}' for a brace)");
        if (c != '{') {
            out += c;
            continue;
        }
        const std::size_t end = text.find('}', i);
        if (end == std::string::npos)
            throw std::invalid_argument("has a '{' without its '}' (write '{{' for a brace)");
        const std::string key = text.substr(i + 1, end - i - 1);
        const toml::node* n = resolved.at_path(key).node();
        if (key.empty() || n == nullptr)
            throw std::invalid_argument("names {" + key + "}, which is not a key of the scene");
        try {
            out += value_text(*n);
        } catch (const std::invalid_argument& e) {
            throw std::invalid_argument("names {" + key + "}, which " + e.what());
        }
        i = end;
    }
    return out;
}

} // namespace grains
