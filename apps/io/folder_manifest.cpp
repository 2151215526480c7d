#include "io/folder_manifest.hpp"

#include <cstdio>
#include <fstream>
#include <string_view>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "io/content_hash.hpp"
#include "io/output.hpp"
#include "parallel/partition.hpp"

namespace grains {

namespace fs = std::filesystem;

namespace {

constexpr const char* kManifestFormat = "grains files 1";

// The file's size and modification time, or unknown where it is not a regular file.
FileStamp stamp_of(const fs::path& p) {
    struct stat st = {};
    FileStamp s;
    if (::lstat(p.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
        return s;
    s.known = true;
    s.size = static_cast<std::uintmax_t>(st.st_size);
    s.mtime_ns = static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
    return s;
}

bool same_stamp(const FileStamp& a, const FileStamp& b) {
    return a.known && b.known && a.size == b.size && a.mtime_ns == b.mtime_ns;
}

// Files above this are judged by their stamps alone: a trajectory of gigabytes is not read back
// at every run's end.
constexpr std::uintmax_t kHashedBytes = std::uintmax_t{64} << 20;

// The content's FNV-1a, or "" where the file is too large or cannot be read.
std::string content_hash(const fs::path& p, std::uintmax_t size) {
    if (size > kHashedBytes)
        return "";
    std::ifstream in(p, std::ios::binary);
    std::uint64_t h = kFnvOffset;
    std::string buf(1 << 16, '\0');
    while (in) {
        in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
        h = fnv1a(std::string_view(buf.data(), static_cast<std::size_t>(in.gcount())), h);
    }
    return in.eof() ? hex64(h) : "";
}

// The files of DIR that grains put there and nobody changed since: its list, less the files
// gone or changed (those are the user's now). A folder without a list (a result of a grains
// that kept none) is judged by names: every file with grains' names, where the folder held a
// grains result when this command took it, and none where it did not.
} // namespace

bool is_figure_file(const std::string& name) {
    return name.ends_with(".png") || name.ends_with(".svg");
}

FolderManifest read_manifest(const fs::path& dir, bool held_grains_result) {
    FolderManifest m;
    std::ifstream in(dir / kManifestName);
    const nlohmann::json j = in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
    const auto format = j.is_object() ? j.find("format") : j.end();
    const auto files = j.is_object() ? j.find("files") : j.end();
    if (format != j.end() && *format == kManifestFormat && files != j.end() && files->is_object()) {
        for (auto it = files->begin(); it != files->end(); ++it) {
            const std::string& name = it.key();
            if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos)
                continue;
            const FileStamp now = stamp_of(dir / name);
            if (!now.known)
                continue;
            if (it->is_null()) { // a run was writing it when it ended
                m.files[name] = FileStamp{};
                continue;
            }
            if (!it->is_array() || (it->size() != 2 && it->size() != 3) ||
                !(*it)[0].is_number_unsigned() || !(*it)[1].is_number_integer() ||
                (it->size() == 3 && !(*it)[2].is_string()))
                continue;
            FileStamp was;
            was.known = true;
            was.size = (*it)[0].get<std::uintmax_t>();
            was.mtime_ns = (*it)[1].get<long long>();
            if (it->size() == 3)
                was.hash = (*it)[2].get<std::string>();
            if (same_stamp(was, now)) {
                m.files[name] = now;
                m.files[name].hash = was.hash;
            } else if (!was.hash.empty() && was.size == now.size &&
                       content_hash(dir / name, now.size) == was.hash) {
                // Copied: another time, the same bytes. Listed again with its new time.
                m.files[name] = now;
                m.files[name].hash = was.hash;
                m.touched = true;
            }
        }
        return m;
    }
    if (!held_grains_result)
        return m;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (it->is_regular_file(ec) && is_owned_output(name))
            m.files[name] = FileStamp{};
    }
    return m;
}

void settle(FolderManifest& m, const fs::path& dir, bool pictures_pending) {
    for (auto it = m.files.begin(); it != m.files.end();) {
        const FileStamp now = stamp_of(dir / it->first);
        if (!now.known) {
            it = m.files.erase(it);
            continue;
        }
        if (pictures_pending && is_figure_file(it->first)) {
            it->second = FileStamp{};
        } else {
            // The hash kept where the file is as it was listed; read again where it changed.
            const bool same = same_stamp(it->second, now) && !it->second.hash.empty();
            const std::string hash =
                same ? it->second.hash : content_hash(dir / it->first, now.size);
            it->second = now;
            it->second.hash = hash;
        }
        ++it;
    }
}

void write_manifest(const fs::path& dir, const FolderManifest& m) {
    if (!partition::is_root())
        return;
    nlohmann::json files = nlohmann::json::object();
    for (const auto& [name, st] : m.files)
        files[name] = !st.known         ? nlohmann::json()
                      : st.hash.empty() ? nlohmann::json::array({st.size, st.mtime_ns})
                                        : nlohmann::json::array({st.size, st.mtime_ns, st.hash});
    const nlohmann::json j = {
        {"format", kManifestFormat},
        {"about", "the files grains wrote here, each with its size, modification time in ns "
                  "and (up to 64 MiB) content hash (null: being written): a later run replaces "
                  "or removes only these, and only while unchanged (a copy with another time "
                  "and the same content is unchanged)"},
        {"files", std::move(files)}};
    const fs::path tmp =
        dir / (std::string(temp_prefix()) + std::to_string(::getpid()) + "-list-" + kManifestName);
    {
        std::ofstream out(tmp, std::ios::trunc);
        out << j.dump(1) << "\n";
        out.flush();
        if (!out) {
            out.close();
            ::unlink(tmp.c_str());
            return;
        }
    }
    if (std::rename(tmp.c_str(), (dir / kManifestName).c_str()) != 0)
        ::unlink(tmp.c_str());
}

} // namespace grains
