#include "io/data_dir.hpp"

#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace grains {

namespace fs = std::filesystem;

fs::path data_dir() {
    std::vector<fs::path> tried;
    if (const char* env = std::getenv("GRAINS_DATA_DIR"); env && *env) {
        const fs::path p(env);
        if (fs::is_directory(p / "scenes" / "paper"))
            return p;
        std::ostringstream msg;
        msg << "GRAINS_DATA_DIR = '" << p.string() << "' holds no scenes/paper folder";
        throw std::runtime_error(msg.str());
    }
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        for (const fs::path& p : {exe.parent_path().parent_path() / "share" / "grains",
                                  exe.parent_path() / "share" / "grains"}) {
            if (fs::is_directory(p / "scenes" / "paper", ec))
                return p;
            tried.push_back(p);
        }
    }
    std::ostringstream msg;
    msg << "grains' data (scenes/paper, scripts/plot.py) not found in";
    for (const fs::path& p : tried)
        msg << ' ' << p.string();
    msg << "; set GRAINS_DATA_DIR to the folder that holds them";
    throw std::runtime_error(msg.str());
}

} // namespace grains
