// grains nkk and grains figure against hostile input (FIFOs, devices, huge and binary files, paths
// as figure names), through the built binary: a FIFO, a device, an oversized or binary file are
// refused (exit 2, naming the file, bytes escaped) without blocking or reading them whole; a dilute
// periodic configuration is counted; a figure name is one of the paper's figures, never a path.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/configuration_file.hpp"
#include "run_binary.hpp"

using namespace grains;
namespace fs = std::filesystem;

namespace {

using ChildRun = test_support::TimedRun;

// The binary with a time limit and a 2 GiB address-space limit (a regression that reads a device
// without end then fails fast instead of taking the machine's memory).
ChildRun run_limited(const std::vector<std::string>& args, const fs::path& log,
                     double seconds = 20) {
    return test_support::run_grains_timed(args, log, seconds, std::size_t{2} << 30);
}

fs::path scratch(const std::string& name) {
    const fs::path d =
        fs::temp_directory_path() / ("grains_nkk_input_" + std::to_string(getpid()) + "_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// Every byte of an error log is printable ASCII or a newline, and the log is one line.
void expect_one_clean_line(const std::string& log, const std::string& what) {
    for (unsigned char c : log)
        EXPECT_TRUE((c >= 0x20 && c < 0x7f) || c == '\n') << what << ": raw byte " << int(c);
    EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << what << ": " << log;
}

} // namespace

TEST(NkkInput, FifoDeviceAndSpecialFilesAreRefusedWithoutBlocking) {
    const fs::path d = scratch("special");
    const fs::path fifo = d / "fifo";
    ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
    for (const std::string& f :
         {fifo.string(), std::string("/dev/zero"), std::string("/dev/null"), d.string()}) {
        const ChildRun r = run_limited({"nkk", f}, d / "log", 20);
        EXPECT_FALSE(r.timed_out) << f << " blocked";
        EXPECT_EQ(r.rc, 2) << f << ": " << r.log;
        EXPECT_NE(r.log.find(f), std::string::npos) << "the error names the file: " << r.log;
        expect_one_clean_line(r.log, f);
    }
    fs::remove_all(d);
}

TEST(NkkInput, OversizedAndBinaryFilesAreRefusedNamingTheLimitWithBytesEscaped) {
    const fs::path d = scratch("files");
    // Sparse: 257 MiB on paper, nothing on disk; refused from its size, never read.
    const fs::path big = d / "big.xyz";
    {
        std::ofstream(big) << "";
        fs::resize_file(big, (std::uintmax_t{257} << 20));
    }
    ChildRun r = run_limited({"nkk", big.string()}, d / "log");
    EXPECT_EQ(r.rc, 2) << r.log;
    EXPECT_NE(r.log.find("256 MiB"), std::string::npos) << r.log;
    EXPECT_NE(r.log.find(big.string()), std::string::npos) << r.log;
    expect_one_clean_line(r.log, "big");
    // Binary bytes (escape sequences, NULs, high bytes) in the first line and in a field.
    std::string bin = "\x1b[31m\x01\x02";
    for (int c = 0; c < 256; ++c)
        bin += static_cast<char>(c);
    bin += std::string(500, '\x07');
    for (const std::string& text :
         {bin, "3\n" + bin + "\n", std::string("2\nLattice=\"4 0 0 0 4 0 0 0 1\" x\n") + bin}) {
        const fs::path f = d / "bin.xyz";
        std::ofstream(f, std::ios::binary) << text;
        r = run_limited({"nkk", f.string()}, d / "log");
        EXPECT_EQ(r.rc, 2) << r.log;
        EXPECT_NE(r.log.find(f.string()), std::string::npos) << r.log;
        expect_one_clean_line(r.log, "binary");
        EXPECT_LT(r.log.size(), 600u) << "echoed bytes are cut: " << r.log;
    }
    fs::remove_all(d);
}

TEST(NkkInput, DiluteAndSingleRowPeriodicConfigurationsAreCounted) {
    const fs::path d = scratch("dilute");
    // Four knobbed grains in one row of a 1000 x 1000 periodic box: a ring of four pairs (it was
    // refused as "box too small for the image construction").
    Configuration c;
    c.box = Box{1000.0, 1000.0, true, true};
    for (int i = 0; i < 4; ++i)
        c.grains.push_back({"K", 10.0 + i, 500.0, 1.0, 1.0, 0.0, 3});
    write_configuration((d / "row.xyz").string(), c);
    ChildRun r =
        run_limited({"nkk", (d / "row.xyz").string(), "--out", (d / "out").string()}, d / "log");
    ASSERT_EQ(r.rc, 0) << r.log;
    const auto j = nlohmann::json::parse(test_support::slurp(d / "out" / "summary.json"));
    EXPECT_EQ(j["n_kk"], 4);
    EXPECT_EQ(j["n_edges"], 4);
    // One grain alone: no pairs, counted.
    c.grains.resize(1);
    write_configuration((d / "one.xyz").string(), c);
    r = run_limited({"nkk", (d / "one.xyz").string()}, d / "log");
    EXPECT_EQ(r.rc, 0) << r.log;
    EXPECT_NE(r.log.find("N_kk = 0"), std::string::npos) << r.log;
    fs::remove_all(d);
}

TEST(FigureNames, OnlyThePapersFiguresNeverAPath) {
    const fs::path d = scratch("figure");
    // A scene outside scenes/paper that would be read if the name were taken as a path.
    std::ofstream(d / "x.toml") << "name = \"x\"\n";
    const std::vector<std::string> bad = {(d / "x").string(),
                                          "../../etc/passwd",
                                          "/tmp/x",
                                          "../paper/AllPart_w",
                                          "./AllPart_w",
                                          "AllPart_w.toml",
                                          "AllPart_w/",
                                          ".",
                                          "..",
                                          "",
                                          "All\x01Part\x1b[2J",
                                          std::string(300, 'A')};
    for (const std::string& name : bad) {
        const ChildRun r = run_limited({"figure", name, "--out", (d / "out").string()}, d / "log");
        EXPECT_EQ(r.rc, 64) << "'" << name << "': " << r.log;
        EXPECT_NE(r.log.find("AllPart_w"), std::string::npos) << "lists the figures: " << r.log;
        EXPECT_NE(r.log.find("vCorr"), std::string::npos) << r.log;
        expect_one_clean_line(r.log, name);
        EXPECT_FALSE(fs::exists(d / "out")) << "nothing ran for '" << name << "'";
    }
    // No name at all: the list of the figures, as `grains help figure` says, and exit 0.
    const ChildRun r = run_limited({"figure"}, d / "log");
    EXPECT_EQ(r.rc, 0) << r.log;
    EXPECT_NE(r.log.find("AllPart_w"), std::string::npos) << r.log;
    EXPECT_NE(r.log.find("NkkvsT_protocols"), std::string::npos) << r.log;
    EXPECT_FALSE(fs::exists(d / "out"));
    fs::remove_all(d);
}

// A grain pushed into a wall far beyond the grains' own overlaps (an edited file) is said in a
// note, with the overlaps in summary.json; a packing whose walls press as its grains do is not.
TEST(NkkInput, AGrainDeepInAWallIsNotedAgainstTheGrainsOwnOverlaps) {
    const fs::path d = scratch("wall");
    Configuration c;
    c.box = Box{4.0, 3.0, true, false}; // walls at y = 0 and 3
    // Two rows whose grains overlap by 0.01 across the rows (touching along them), the lower
    // row 0.01 into its wall.
    const double h = std::sqrt(0.99 * 0.99 - 0.25);
    for (int i = 0; i < 4; ++i) {
        c.grains.push_back({"S", 0.5 + i, 0.49, 1.0, 1.0, 0.0, 0});
        c.grains.push_back({"S", 1.0 * i, 0.49 + h, 1.0, 1.0, 0.0, 0});
    }
    write_configuration((d / "rest.xyz").string(), c);
    ChildRun r =
        run_limited({"nkk", (d / "rest.xyz").string(), "--out", (d / "out").string()}, d / "log");
    ASSERT_EQ(r.rc, 0) << r.log;
    EXPECT_EQ(r.log.find("note:"), std::string::npos) << r.log;
    auto j = nlohmann::json::parse(test_support::slurp(d / "out" / "summary.json"));
    EXPECT_NEAR(j["largest_wall_overlap"].get<double>(), 0.01, 1e-9);
    EXPECT_NEAR(j["largest_neighbour_overlap"].get<double>(), 0.01, 1e-9);
    c.grains[0].y = 0.2; // 0.3 into the bottom wall, clear of its neighbours
    write_configuration((d / "deep.xyz").string(), c);
    r = run_limited({"nkk", (d / "deep.xyz").string()}, d / "log");
    ASSERT_EQ(r.rc, 0) << r.log;
    EXPECT_NE(r.log.find("grains: note: grain 0 (from 0) overlaps the bottom wall by 0.3"),
              std::string::npos)
        << r.log;
    fs::remove_all(d);
}
