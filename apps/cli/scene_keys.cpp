// grains-scene-keys: the key reference of docs/scenes.md, generated from the scene schema.
//   --markdown      print the reference table
//   --update FILE   rewrite the part of FILE between the markers
//   --check FILE    exit 1 (naming the first differing line) if that part is out of date
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "io/scene_schema.hpp"

namespace {

const std::string kBegin = "<!-- scene-keys: begin (generated from apps/io/scene_schema.cpp by "
                           "`grains-scene-keys --update docs/scenes.md`; do not edit) -->\n";
const std::string kEnd = "<!-- scene-keys: end -->\n";
const std::string kRegenerate = "cmake --build build --target grains-scene-keys && "
                                "./build/grains-scene-keys --update docs/scenes.md";

bool read(const std::string& path, std::string& text) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return false;
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
    return true;
}

// The file with its generated part replaced by the table; false if the markers are missing.
bool regenerate(const std::string& text, std::string& out) {
    const std::size_t b = text.find(kBegin);
    const std::size_t e = b == std::string::npos ? b : text.find(kEnd, b);
    if (e == std::string::npos)
        return false;
    out = text.substr(0, b) + kBegin + grains::schema_markdown() + text.substr(e);
    return true;
}

int usage() {
    std::fprintf(stderr, "usage: grains-scene-keys --markdown | --update FILE | --check FILE\n");
    return 64;
}

} // namespace

int main(int argc, char** argv) {
    if (argc == 2 && std::string(argv[1]) == "--markdown") {
        std::fputs(grains::schema_markdown().c_str(), stdout);
        return 0;
    }
    if (argc != 3)
        return usage();
    const std::string mode = argv[1], path = argv[2];
    if (mode != "--update" && mode != "--check")
        return usage();
    std::string text, want;
    if (!read(path, text)) {
        std::fprintf(stderr, "grains-scene-keys: cannot read %s\n", path.c_str());
        return 1;
    }
    if (!regenerate(text, want)) {
        std::fprintf(stderr, "grains-scene-keys: %s lacks the markers\n%s%s", path.c_str(),
                     kBegin.c_str(), kEnd.c_str());
        return 1;
    }
    if (mode == "--update") {
        std::ofstream out(path, std::ios::binary);
        out << want;
        return out.flush() ? 0 : 1;
    }
    if (want == text)
        return 0;
    std::istringstream a(text), b(want);
    std::string la, lb;
    int line = 0;
    while (true) {
        ++line;
        const bool ga = static_cast<bool>(std::getline(a, la)),
                   gb = static_cast<bool>(std::getline(b, lb));
        if (!ga || !gb || la != lb) {
            std::fprintf(stderr,
                         "%s:%d differs from the scene schema (apps/io/scene_schema.cpp)\n"
                         "  committed: %s\n  generated: %s\nregenerate it: %s\n",
                         path.c_str(), line, ga ? la.c_str() : "(end of file)",
                         gb ? lb.c_str() : "(end of file)", kRegenerate.c_str());
            return 1;
        }
    }
}
