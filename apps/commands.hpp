#pragma once
#include <string>
#include <vector>

namespace grains {

struct CommonOptions {
    std::string scene;             // empty: the built-in device
    std::vector<std::string> sets; // --set key=value
    std::string out;               // --out DIR (empty: write nothing)
    int threads = 1;
};

int cmd_info(const CommonOptions& o);
int cmd_run(const CommonOptions& o);

} // namespace grains
