#pragma once
// Which files of a folder are grains': the list DIR/.grains-files of the files grains put there,
// each with the size and modification time it left them at, and (up to 64 MiB) a hash of its
// content. Only a listed file that nobody has changed since is replaced or removed by a later
// run; any other file is the user's. A file whose time changed but whose content is the same (a
// folder copied with `cp -r` or `rsync` without -t) is unchanged.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

namespace grains {

inline constexpr const char* kManifestName = ".grains-files";

struct FileStamp {
    bool known = false; // false: trusted by name (a run still writing it, or killed while it was)
    std::uintmax_t size = 0;
    long long mtime_ns = 0;
    std::string hash; // FNV-1a of the content (content_hash.hpp); empty: not kept (too large)
};

struct FolderManifest {
    std::map<std::string, FileStamp> files;
    bool touched = false; // this run listed a file of its own: the list is written again
};

// A PNG or SVG file's name: a figure's.
bool is_figure_file(const std::string& name);

// The files of DIR that grains put there and nobody changed since: its list, less the files
// gone or changed (those are the user's now). A folder without a list (a result of a grains
// that kept none) is judged by names: every file with grains' names where the folder held a
// grains result when this command took it (`held_grains_result`), and none where it did not.
FolderManifest read_manifest(const std::filesystem::path& dir, bool held_grains_result);

// Every listed file as it is now, so that a change by anyone else makes it the user's; gone
// ones leave the list. `pictures_pending`: pictures stay trusted by name (a figure is about to
// be drawn over them).
void settle(FolderManifest& m, const std::filesystem::path& dir, bool pictures_pending);

// DIR/.grains-files, whole or not at all, from rank 0 only. Best effort: where it cannot be
// written the old list stays, and that only ever names fewer of this run's files, which a
// later run then keeps as the user's.
void write_manifest(const std::filesystem::path& dir, const FolderManifest& m);

} // namespace grains
