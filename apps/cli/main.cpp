// The grains command line.
#include <algorithm>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <new>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/command_context.hpp"
#include "cli/commands.hpp"
#include "io/checks.hpp"
#include "io/configuration_file.hpp"
#include "io/data_dir.hpp"
#include "io/interrupt_notice.hpp"
#include "io/output.hpp"
#include "io/output_folder.hpp"
#include "io/part_checkpoint.hpp"
#include "measurements/measurements.hpp"
#include "nonfinite.hpp"
#include "parallel/partition.hpp"
#include "parallel/run_timing.hpp"
#include "protocols/progress_shown.hpp"
#include "protocols/scene.hpp"

namespace {

template <class... A> std::string format(const char* f, A... a) {
    char buf[4096];
    std::snprintf(buf, sizeof buf, f, a...);
    return buf;
}

// A failed command whose files are still its result: they are put in place, unless that fails.
int finish_or(int rc, std::string& error) {
    grains::uncover_gaps();
    try {
        grains::finish_outputs();
    } catch (const grains::OutputError& e) {
        error += std::string("; ") + e.what();
        grains::abandon_outputs();
        return grains::kExitOutput;
    }
    return rc;
}

// A command that keeps its finished parts (sweep, convergence, vacf, crystallize) always has a
// folder: without --out it writes to out/NAME, named on stderr once its input has passed its
// checks and before any work (announce_folder), so that an
// interrupted run can be found and resumed. That folder is refused (false, `error` set) when it
// holds another command's result, which a run the user never pointed at it would replace.
bool take_default_out(grains::CommonOptions& o, const std::string& name, std::string& error) {
    if (o.out_given)
        return true;
    o.out = "out/" + name;
    const std::string other =
        grains::other_commands_result(o.out, {name + ".csv", name + "_checkpoint.json"});
    if (!other.empty()) {
        error = format("grains %s without --out writes to %s, which holds another command's "
                       "result (%s); give --out DIR",
                       name.c_str(), o.out.c_str(), other.c_str());
        return false;
    }
    grains::announce_folder(o.out, name + " -> " + o.out + " (no --out: the default folder)");
    return true;
}

// The first argument `cmd` did not take, as one line naming it, and for a mistyped option the
// nearest option the command has; "" when it took them all.
std::string unexpected_argument(const CLI::App& cmd) {
    const std::vector<std::string> left = cmd.remaining();
    const std::string name = "grains " + cmd.get_name();
    for (const std::string& a : left) {
        const bool option = a.size() > 1 && a[0] == '-' &&
                            (a[1] == '-' || std::isalpha(static_cast<unsigned char>(a[1])));
        if (!option)
            continue;
        const std::string flag = a.substr(0, a.find('='));
        const std::size_t core = flag.size() - std::min(flag.size(), flag.find_first_not_of('-'));
        const std::size_t best = std::max<std::size_t>(1, core / 3) + 1; // nearer, or none
        std::vector<std::string> flags = {"--help"};
        for (const CLI::Option* opt : cmd.get_options()) {
            for (const std::string& l : opt->get_lnames())
                flags.push_back("--" + l);
            for (const std::string& s : opt->get_snames())
                flags.push_back("-" + s);
        }
        const std::string nearest = grains::nearest_name(flag, flags, std::min(best, core));
        return format("unknown option '%s' for %s%s (grains help %s lists its options)",
                      flag.c_str(), name.c_str(),
                      nearest.empty() ? "" : ("; did you mean '" + nearest + "'?").c_str(),
                      cmd.get_name().c_str());
    }
    if (!left.empty())
        return format("unexpected argument '%s' for %s (grains help %s lists what it takes)",
                      left.front().c_str(), name.c_str(), cmd.get_name().c_str());
    return "";
}

// A numeric option's value that is not a number of its kind, as what the option takes and the
// value given ("--threads takes a whole number ..., got 'abc'").
std::string option_value_error(const std::string& flag, const std::string& value,
                               const std::string& command, int hw) {
    const std::map<std::string, std::string> takes = {
        {"--threads", format("a whole number of worker threads in [1, %d] (this machine's "
                             "hardware threads)",
                             hw)},
        {"--ranks-per-ic", "a whole number >= 1 that divides the number of MPI ranks"},
        {"--refine-tol", "a number >= 0, the bracket width in the swept key's units (0: the grid "
                         "spacing / 1000)"},
        {"--refine-max", "a whole number of extra points in [1, 1000]"}};
    const auto it = takes.find(flag);
    return format("%s takes %s, got '%s' (%s)", flag.c_str(),
                  it != takes.end() ? it->second.c_str() : "a value of another type",
                  grains::shown(value).c_str(),
                  (command.empty() ? "grains --help lists the commands"
                                   : "grains help " + command + " lists its options")
                      .c_str());
}

// CLI11's "Could not convert: --threads = abc" as option_value_error says it.
std::string conversion_error(const std::string& what, const std::string& command, int hw) {
    const std::string head = "Could not convert: ";
    const std::size_t eq = what.find(" = ");
    if (what.rfind(head, 0) != 0 || eq == std::string::npos)
        return what + " (grains help " + command + " lists its options)";
    return option_value_error(what.substr(head.size(), eq - head.size()), what.substr(eq + 3),
                              command, hw);
}

// CLI11 converts "" to 0: a numeric option's empty value is refused before it is (the validator's
// message is recognised by its text).
constexpr const char* kEmptyValue = "an empty value";
const CLI::Validator& non_empty() {
    static const CLI::Validator v(
        [](const std::string& s) { return s.empty() ? std::string(kEmptyValue) : std::string(); },
        "", "non-empty");
    return v;
}

std::string default_out_help(const std::string& name) {
    return "write summary.json, data and the checkpoint to DIR (default out/" + name +
           ", named on stderr before any work, and refused if it holds another command's result; "
           "a DIR you give replaces what grains wrote there: docs/commands.md)";
}

// A figure's description: the first sentence of its scene's leading comment, without the
// "Paper Fig. NAME" it starts with (a part's "(a)" kept), whole (the list wraps it).
std::string figure_description(const std::filesystem::path& file) {
    std::ifstream in(file);
    std::string text, line;
    while (std::getline(in, line) && !line.empty() && line[0] == '#') {
        const std::size_t at = line.find_first_not_of("# ");
        if (at != std::string::npos)
            text += (text.empty() ? "" : " ") + line.substr(at);
    }
    const std::string paper = "Paper Fig. ";
    if (text.rfind(paper, 0) == 0) {
        std::size_t at = text.find_first_of(" :", paper.size());
        if (at != std::string::npos && text.compare(at, 2, " (") == 0) // "(a): ", a part
            text.erase(text.find(':', at) == std::string::npos ? at : text.find(':', at), 1);
        else if (at != std::string::npos && text[at] == ':')
            ++at;
        text = text.substr(std::min(text.size(), text.find_first_not_of(' ', at)));
    }
    // The first sentence ("Fig. X" inside it is a reference, not its end).
    for (std::size_t at = text.find(". "); at != std::string::npos; at = text.find(". ", at + 1))
        if (at < 3 || text.compare(at - 3, 3, "Fig") != 0) {
            text.resize(at + 1);
            break;
        }
    return text;
}

// `text` in lines of at most `width` characters, broken at spaces, the later lines indented by
// `indent` spaces (a word longer than a line stays whole).
std::string wrapped(const std::string& text, std::size_t width, std::size_t indent) {
    std::string out, line;
    std::istringstream words(text);
    for (std::string w; words >> w;) {
        if (!line.empty() && line.size() + 1 + w.size() > width) {
            out += line + "\n" + std::string(indent, ' ');
            line.clear();
        }
        line += (line.empty() ? "" : " ") + w;
    }
    return out + line;
}

// Where the shipped scenes are, for a help line naming them by their checkout paths
// (scenes/crystallize.toml) that a user in another folder cannot open as written.
std::string shipped_scenes_note() {
    try {
        return "; from outside the checkout they are in " +
               (grains::data_dir() / "scenes").string();
    } catch (const std::runtime_error&) { // no data folder: nothing to point at
        return "";
    }
}

// grains figure without a name: the figures, each with what it shows (scenes/paper/NAME.toml).
int list_figures() {
    const std::filesystem::path dir = grains::data_dir() / "scenes" / "paper";
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        const std::string stem = e.path().stem().string();
        // As grains figure NAME takes them: plain names only.
        const bool plain = !stem.empty() && std::all_of(stem.begin(), stem.end(), [](char c) {
            return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
        });
        if (e.path().extension() == ".toml" && e.is_regular_file() && plain)
            files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    // The folder on a line of its own: a long install path keeps the other lines short.
    std::printf("grains figure NAME draws one of the paper's %zu figures, the build's copy of "
                "scenes/paper:\n  %s\n",
                files.size(), dir.string().c_str());
    for (const std::filesystem::path& f : files)
        std::printf("  %-22s %s\n", f.stem().string().c_str(),
                    wrapped(figure_description(f), 93, 25).c_str());
    // What each costs, before a user starts one that runs for hours.
    std::printf("%s\n", wrapped("Most take seconds on 2 threads (each figure's run time: "
                                "docs/reproduction.md); NkkvsT " +
                                    grains::figure_cost_note("NkkvsT") + "; NkkvsT_protocols " +
                                    grains::figure_cost_note("NkkvsT_protocols") + ".",
                                100, 0)
                            .c_str());
    std::printf("grains figure --scene FILE draws a figure scene of your own (docs/scenes.md)\n");
    return 0;
}

// CLI11's "--measure: gian not in {spectrum,gain,...}": "; did you mean 'gain'?" for the
// nearest choice, as a mistyped option or command gets ("" when none is near).
std::string choice_hint(const std::string& what) {
    const std::size_t colon = what.find(": "), in = what.find(" not in {"), close = what.rfind('}');
    if (colon == std::string::npos || in == std::string::npos || close == std::string::npos ||
        in < colon || close < in)
        return "";
    const std::string value = what.substr(colon + 2, in - colon - 2);
    std::vector<std::string> choices;
    std::stringstream list(what.substr(in + 9, close - in - 9));
    for (std::string c; std::getline(list, c, ',');)
        choices.push_back(c);
    // A choice the value begins ("lin": linear), where it begins only one, before a near spelling.
    std::vector<std::string> begun;
    for (const std::string& c : choices)
        if (!value.empty() && c.rfind(value, 0) == 0)
            begun.push_back(c);
    if (begun.size() == 1)
        return "; did you mean '" + begun.front() + "'?";
    const std::string n =
        grains::nearest_name(value, choices, std::max<std::size_t>(2, value.size() / 4) + 1);
    return n.empty() ? "" : "; did you mean '" + n + "'?";
}

// The command line run on this rank: the exit status, and the error line when it is not 0.
int run_grains(int argc, char** argv, std::string& error) {
    CLI::App app{"grains: simulator and analysis toolkit for 2D granular crystals"};
    app.set_version_flag("--version", std::string("grains ") + GRAINS_VERSION);
    app.require_subcommand(1);
    grains::CommonOptions o;
    std::vector<CLI::Option*> scene_opts;
    std::vector<CLI::Option*> outs; // every --out, to tell `--out ""` from no --out
    auto add_common = [&](CLI::App* c) {
        scene_opts.push_back(c->add_option(
            "scene", o.scene, "scene file (TOML); default: the built-in N = 30 device"));
        c->add_option("--set", o.sets, "override a scene key: --set dynamics.damping=0.01")
            ->type_name("KEY=VALUE");
        outs.push_back(
            c->add_option("--out", o.out,
                          "write summary.json and data to DIR (without it: nothing is written)")
                ->type_name("DIR"));
        c->add_option("--threads", o.threads, "worker threads (1 to the hardware count; default 1)")
            ->check(non_empty());
    };
    // Progress and warnings share stderr: --quiet drops the progress, so that `2>log` holds
    // what a user must read and no bar.
    auto add_quiet = [&](CLI::App* c) {
        c->add_flag("--quiet", o.quiet,
                    "no progress on stderr (bars, each finished point or part); warnings, notes "
                    "and errors are printed all the same");
    };
    auto add_no_plot = [&](CLI::App* c) {
        c->add_flag("--no-plot", o.no_plot,
                    "write the data, draw no figure (prints the command that draws it)");
    };
    CLI::App* info = app.add_subcommand("info", "build and relax the scene, report its packing");
    CLI::App* run = app.add_subcommand("run", "run the scene's protocol (driven, damped MD)");
    // One command per registered measurement with a help line (measurements.hpp), its options
    // those of its entry.
    struct MeasureCommand {
        CLI::App* app;
        const grains::MeasurementEntry* entry;
        std::vector<std::string> values; // one per entry option
        std::string resume_dir;
        CLI::Option* resume = nullptr;
    };
    std::vector<MeasureCommand> measure_commands;
    measure_commands.reserve(grains::measurements().size());
    for (const grains::MeasurementEntry& m : grains::measurements()) {
        if (m.help.empty())
            continue;
        MeasureCommand& mc = measure_commands.emplace_back();
        mc.app = app.add_subcommand(m.name, m.help);
        mc.entry = &m;
        mc.values.resize(m.options.size());
        for (std::size_t k = 0; k < m.options.size(); ++k) {
            CLI::Option* opt = mc.app->add_option(
                m.options[k].flag, mc.values[k], m.options[k].help + " (" + m.options[k].key + ")");
            if (!m.options[k].choices.empty())
                opt->check(CLI::IsMember(m.options[k].choices));
        }
        if (m.resumable || m.keeps_parts)
            mc.resume = mc.app
                            ->add_option("--resume", mc.resume_dir,
                                         "continue the run whose checkpoint is in DIR")
                            ->type_name("DIR");
    }
    CLI::App* sweep = app.add_subcommand("sweep", "one-parameter sweep, points in parallel");
    grains::SweepOptions w;
    sweep->add_option("--over", w.over, "dotted scene key to vary, e.g. masses.ratio")->required();
    sweep->add_option("--values", w.values, "1,2,3 or start:stop:n[:log]")->required();
    CLI::Option* measure_opt =
        sweep
            ->add_option("--measure", w.measure,
                         "what each point measures (a registered measurement; default spectrum)")
            ->check(CLI::IsMember(grains::measurement_names()));
    CLI::Option* refine =
        sweep
            ->add_option("--refine", w.refine,
                         "after the grid, bracket the maximum of this column (e.g. gain_ratio) by "
                         "golden-section steps (docs/sweeps.md)")
            ->type_name("COLUMN");
    sweep
        ->add_option("--refine-tol", w.refine_tol,
                     "bracket width to reach, in the swept key's units (default: the grid "
                     "spacing / 1000)")
        ->type_name("DX")
        ->check(non_empty())
        ->needs(refine);
    sweep->add_option("--refine-max", w.refine_max, "at most this many extra points (default 40)")
        ->type_name("N")
        ->check(non_empty())
        ->needs(refine);
    // Finished points are kept in --out as they finish: --resume DIR runs only the rest.
    std::string sweep_resume, figure_resume;
    auto resume_option = [](CLI::App* cmd, std::string& dir, const std::string& what,
                            const std::string& parts) {
        return cmd
            ->add_option("--resume", dir,
                         "continue the interrupted " + what +
                             " kept in DIR (the same command with "
                             "--resume DIR; its finished " +
                             parts + " are read back)")
            ->type_name("DIR");
    };
    CLI::Option* sweep_resume_opt = resume_option(sweep, sweep_resume, "sweep", "points");
    CLI::App* conv = app.add_subcommand(
        "convergence",
        "gain error against run time: T, Delta and dt (FFT_TimeDepend, FFT_DeltaDepend)");

    std::string conv_resume;
    CLI::Option* conv_resume_opt = resume_option(conv, conv_resume, "run", "points");
    CLI::App* figure = app.add_subcommand(
        "figure", "reproduce one of the paper's figures (scenes/paper/NAME.toml), or draw your own "
                  "(--scene FILE)");
    std::string figure_name;
    figure->add_option("name", figure_name,
                       "figure name, e.g. AllPart_w (none: list them, with what each shows)");
    std::string figure_scene;
    figure
        ->add_option("--scene", figure_scene,
                     "a figure scene of your own instead of NAME (its [figure] table: "
                     "docs/scenes.md); output default out/STEM, STEM the file's name")
        ->type_name("FILE");
    figure->add_option("--set", o.sets, "override a scene key")->type_name("KEY=VALUE");
    outs.push_back(
        figure->add_option("--out", o.out, "output folder (default out/NAME)")->type_name("DIR"));
    figure
        ->add_option("--threads", o.threads, "worker threads (1 to the hardware count; default 1)")
        ->check(non_empty());
    add_no_plot(figure);
    add_quiet(figure);
    CLI::Option* figure_resume_opt = resume_option(figure, figure_resume, "figure", "parts");
    // --resume DIR is the output folder too: --out, if given, must name the same one.
    // A folder as the lock and the files both name it: `a/missing/../b` is `a/b` (a file
    // written through the missing folder could not be created once the work was done).
    const auto lexical = [](const std::string& p) {
        std::string n = p.empty() ? p : std::filesystem::path(p).lexically_normal().string();
        while (n.size() > 1 && n.back() == '/') // "dir/" is the folder "dir"
            n.pop_back();
        return n;
    };
    auto take_resume = [&](CLI::Option* opt, const std::string& given) {
        if (opt->count() == 0)
            return true;
        const std::string dir = lexical(given);
        if (o.out_given && o.out != dir) {
            error = format("--resume %s and --out %s name different folders; give one", dir.c_str(),
                           o.out.c_str());
            return false;
        }
        o.out = dir;
        o.out_given = true;
        o.resume = true;
        return true;
    };
    std::vector<CLI::App*> team_commands{figure}, common_commands{info, run, sweep, conv};
    for (const MeasureCommand& mc : measure_commands) {
        common_commands.push_back(mc.app);
        if (mc.entry->team_ranks)
            team_commands.push_back(mc.app);
    }
    for (CLI::App* c : team_commands)
        c->add_option("--ranks-per-ic", o.ranks_per_ic,
                      "under mpirun: ranks that share the umbrella copies of one initial "
                      "condition (divides the rank count; default 1)")
            ->check(non_empty());
    for (CLI::App* c : common_commands) {
        add_common(c);
        add_quiet(c);
    }
    for (CLI::App* c : {sweep, conv}) // the commands that draw a figure
        add_no_plot(c);
    for (const MeasureCommand& mc : measure_commands)
        if (!mc.entry->plot.empty())
            add_no_plot(mc.app);
    for (const MeasureCommand& mc : measure_commands) {
        if (!mc.entry->scene_required.empty())
            mc.app->get_option("scene")->description(
                "scene file (TOML), required: " + mc.entry->scene_required + shipped_scenes_note());
        if (mc.entry->resumable || mc.entry->keeps_parts)
            mc.app->get_option("--out")->description(default_out_help(mc.entry->name));
    }
    sweep->get_option("--out")->description(default_out_help("sweep"));
    conv->get_option("--out")->description(default_out_help("convergence"));
    CLI::App* nkk = app.add_subcommand(
        "nkk", "N_kk of a configuration file: knobbed pairs whose Voronoi cells share an edge");
    std::string nkk_file;
    nkk->add_option("file", nkk_file, "configuration (extended XYZ written by grains)")->required();
    outs.push_back(nkk->add_option("--out", o.out, "write summary.json to DIR")->type_name("DIR"));
    // Accepted (and checked) like every command's, so one --threads serves a script's commands.
    nkk->add_option("--threads", o.threads, "accepted for scripts; the count runs on one thread")
        ->check(non_empty());
    nkk->add_flag("--quiet", o.quiet,
                  "accepted for scripts, as every command takes it (nkk "
                  "prints no progress)");
    // Usage errors: one line naming what is wrong and what is allowed, exit kExitUsage.
    std::string commands;
    std::vector<std::string> names;
    for (const CLI::App* c : app.get_subcommands({})) {
        commands += (commands.empty() ? "" : ", ") + c->get_name();
        names.push_back(c->get_name());
    }
    // "unknown command 'figur'; did you mean 'figure'?": the nearest command, as for options.
    const auto unknown_command = [&](const std::string& cmd) {
        const std::string n =
            grains::nearest_name(cmd, names, std::max<std::size_t>(1, cmd.size() / 3) + 1);
        const std::string near = n.empty() ? "" : "; did you mean '" + n + "'?";
        return format("unknown command '%s'%s (the commands are %s)", cmd.c_str(), near.c_str(),
                      commands.c_str());
    };
    if (argc > 1 && argv[1][0] != '-') {
        std::string first = argv[1];
        if (first == "help" && argc > 2) { // grains help CMD: as grains CMD --help
            const std::string cmd = argv[2];
            if (std::find(names.begin(), names.end(), cmd) == names.end()) {
                error = unknown_command(cmd);
                return grains::kExitUsage;
            }
            static std::string help_flag = "--help";
            static std::vector<char*> help_argv;
            help_argv = {argv[0], argv[2], help_flag.data(), nullptr};
            argc = 3;
            argv = help_argv.data();
            first = cmd;
        } else if (first == "help") {
            std::printf("%s", app.help().c_str());
            return 0;
        }
        if (std::find(names.begin(), names.end(), first) == names.end()) {
            error = unknown_command(first);
            return grains::kExitUsage;
        }
    }
    const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // A numeric option's value: what the option takes, and the value given.
        const std::string command = argc > 1 && argv[1][0] != '-' ? argv[1] : "";
        const std::string what = e.what(), empty = kEmptyValue;
        if (dynamic_cast<const CLI::ConversionError*>(&e)) {
            error = conversion_error(what, command, hw);
            return grains::kExitUsage;
        }
        if (dynamic_cast<const CLI::ValidationError*>(&e) && what.find(':') != std::string::npos &&
            what.size() >= empty.size() &&
            what.compare(what.size() - empty.size(), empty.size(), empty) == 0) {
            error = option_value_error(what.substr(0, what.find(':')), "", command, hw);
            return grains::kExitUsage;
        }
        // An option given twice ("--threads 1 --threads 2"): said as such.
        if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) &&
            what.find("At Most 1 required") != std::string::npos &&
            what.find(':') != std::string::npos) {
            error = format("%s is given more than once: give it once%s",
                           what.substr(0, what.find(':')).c_str(),
                           command.empty()
                               ? ""
                               : (" (grains help " + command + " lists the options)").c_str());
            return grains::kExitUsage;
        }
        if (dynamic_cast<const CLI::ValidationError*>(&e) && !command.empty()) {
            error = format("%s%s (grains help %s lists its options)", what.c_str(),
                           choice_hint(what).c_str(), command.c_str());
            return grains::kExitUsage;
        }
        // A mistyped option says so first: it is often why a required one is missing.
        error.clear();
        for (const CLI::App* c : app.get_subcommands({}))
            if (argc > 1 && c->get_name() == argv[1])
                error = unexpected_argument(*c);
        // A command's own error ("file is required" of grains nkk) points at that command's help.
        bool known = false;
        for (const CLI::App* c : app.get_subcommands({}))
            known = known || (!command.empty() && c->get_name() == command);
        if (error.empty() && known)
            error = format("%s (grains help %s lists its options)", e.what(), command.c_str());
        if (error.empty())
            error = format("%s (grains --help lists the commands: %s)", e.what(), commands.c_str());
        return grains::kExitUsage;
    }
    // --set takes KEY=VALUE, as one argument: a bare KEY is the command line's error, not the
    // scene's.
    // A key set twice runs with the last value (a script's defaults, then the case's own), but
    // never without a word: each such key is named once, with the value used.
    for (std::size_t j = 0; j < o.sets.size(); ++j)
        for (const std::string& k : grains::keys_set_by(o.sets[j])) {
            bool earlier = false, later = false;
            for (std::size_t i = 0; i < o.sets.size(); ++i)
                for (const std::string& k2 : grains::keys_set_by(o.sets[i]))
                    if (k2 == k) {
                        earlier = earlier || i < j;
                        later = later || i > j;
                    }
            if (earlier && !later && grains::partition::is_root())
                std::fprintf(stderr,
                             "grains: warning: --set sets %s more than once: the last, --set %s, "
                             "is used\n",
                             k.c_str(), o.sets[j].c_str());
        }
    for (const std::string& set : o.sets) {
        if (set.rfind('=', 0) == 0) {
            error = format("--set '%s' has no key: give it as --set KEY=VALUE", set.c_str());
            return grains::kExitUsage;
        }
        if (set.find('=') == std::string::npos) {
            error = format("--set '%s' has no value: give it as --set KEY=VALUE (--set %s=VALUE)",
                           set.c_str(), set.c_str());
            return grains::kExitUsage;
        }
    }
    for (const CLI::Option* opt : outs)
        o.out_given = o.out_given || opt->count() > 0;
    if (o.out_given && !o.out.empty()) {
        std::string given = o.out;
        while (given.size() > 1 && given.back() == '/')
            given.pop_back();
        o.out = lexical(o.out);
        if (o.out != given && grains::partition::is_root()) // said, not silently taken
            std::fprintf(stderr, "--out '%s' is the folder %s (read as the shell's cd reads it)\n",
                         given.c_str(), o.out.c_str());
    }
    grains::set_plots_drawn(!o.no_plot);
    grains::set_progress_shown(!o.quiet);
    // An --out holding another command's unfinished run (hours of work waiting for --resume) is
    // refused: this command would remove its checkpoint. A finished result is replaced.
    for (const CLI::App* c : app.get_subcommands())
        if (o.out_given && !o.out.empty()) {
            const std::string own = c->get_name() + "_checkpoint.json";
            const std::string other = grains::unfinished_run_of_another(o.out, own);
            if (!other.empty()) {
                error = format("--out %s holds an unfinished run that waits for --resume (%s, "
                               "with no finished summary.json): continue it with its own "
                               "command and --resume %s, or give another --out (this command "
                               "would remove it)",
                               o.out.c_str(), other.c_str(), o.out.c_str());
                return grains::kExitOutput;
            }
        }
    for (const CLI::Option* so : scene_opts)
        o.scene_given = o.scene_given || so->count() > 0;
    if (o.threads < 1 || o.threads > hw) {
        error = format("--threads must lie in [1, %d] (this machine's hardware threads), got %d",
                       hw, o.threads);
        return grains::kExitUsage;
    }
    // Every command that finishes puts its files in place (output_folder.hpp) and ends with
    // where its time went (LAMMPS-style breakdown).
    auto timed = [](int rc) {
        grains::uncover_gaps(); // the parts are done: what is written now is the result
        if (rc == 0) {
            grains::finish_outputs();
            grains::print_timing(stdout);
        } else {
            grains::abandon_outputs();
        }
        return rc;
    };
    if (o.ranks_per_ic < 1 || grains::partition::size() % o.ranks_per_ic != 0) {
        error = format("--ranks-per-ic %d must divide the number of ranks (%d)", o.ranks_per_ic,
                       grains::partition::size());
        return grains::kExitUsage;
    }
    try {
        error = grains::unknown_set_error(o);
        if (!error.empty())
            return grains::kExitUsage;
        if (info->parsed())
            return timed(grains::cmd_info(o));
        if (run->parsed())
            return timed(grains::cmd_run(o));
        if (sweep->parsed()) {
            if (w.over.empty()) {
                error = "--over is empty: give the dotted scene key to vary, e.g. --over "
                        "masses.ratio (docs/scenes.md lists them)";
                return grains::kExitUsage;
            }
            error = grains::unread_set_error(grains::find_measurement(w.measure), o,
                                             "grains sweep --measure " + w.measure);
            if (error.empty()) // every point sets the swept key itself, after the --set
                error = grains::option_set_conflict(o.sets, "--over", w.over, w.over);
            if (!error.empty())
                return grains::kExitUsage;
            if (!take_resume(sweep_resume_opt, sweep_resume) ||
                !take_default_out(o, "sweep", error))
                return grains::kExitUsage;
            w.measure_given = measure_opt->count() > 0;
            return timed(grains::cmd_sweep(o, w));
        }
        if (conv->parsed()) {
            error = grains::unread_set_error(grains::find_measurement("gain"), o,
                                             "grains convergence (gain points)");
            if (!error.empty())
                return grains::kExitUsage;
            if (!take_resume(conv_resume_opt, conv_resume) ||
                !take_default_out(o, "convergence", error))
                return grains::kExitUsage;
            return timed(grains::cmd_convergence(o));
        }
        for (const MeasureCommand& mc : measure_commands) {
            if (!mc.app->parsed())
                continue;
            const grains::MeasurementEntry& m = *mc.entry;
            if (!m.scene_required.empty() && !o.scene_given) {
                error = "grains " + m.name + " needs a scene (the built-in device is not one " +
                        "it runs): give " + m.scene_required + shipped_scenes_note();
                return grains::kExitUsage;
            }
            for (std::size_t k = 0; k < m.options.size() && error.empty(); ++k)
                if (mc.app->get_option(m.options[k].flag)->count() > 0)
                    error = grains::option_set_conflict(o.sets, m.options[k].flag, mc.values[k],
                                                        m.options[k].key);
            if (!error.empty())
                return grains::kExitUsage;
            // Only the command line's --set is judged: a scene file may hold any table.
            error = grains::unread_set_error(m, o, "grains " + m.name);
            if (!error.empty())
                return grains::kExitUsage;
            for (std::size_t k = 0; k < m.options.size(); ++k)
                if (!mc.values[k].empty())
                    o.sets.push_back(m.options[k].key + "=" + mc.values[k]);
            // A checkpoint lives in the output folder: --resume DIR writes there too.
            if (mc.resume && !take_resume(mc.resume, mc.resume_dir))
                return grains::kExitUsage;
            // A command that keeps its finished parts always has a folder for them.
            if (m.resumable || m.keeps_parts) {
                if (!take_default_out(o, m.name, error))
                    return grains::kExitUsage;
                o.checkpoint_dir = o.out;
            }
            return timed(grains::run_measurement(o, m.name));
        }
        if (figure->parsed()) {
            // No figure named and nothing to run it with (--threads, --no-plot alone): the
            // list, as the bare command's help says.
            if (argc == 2 || (figure_name.empty() && figure->count("--scene") == 0 &&
                              figure_resume_opt->count() == 0 && o.sets.empty() && !o.out_given))
                return list_figures();
            if (figure->count("--scene") > 0) {
                o.scene = figure_scene;
                o.scene_given = true;
            }
            if (!take_resume(figure_resume_opt, figure_resume))
                return grains::kExitUsage;
            return timed(grains::cmd_figure(o, figure_name));
        }
        if (nkk->parsed()) {
            const int rc = grains::cmd_nkk(nkk_file, o);
            rc == 0 ? grains::finish_outputs() : grains::abandon_outputs();
            return rc;
        }
    } catch (const grains::UsageError& e) {
        error = e.what();
        grains::abandon_outputs();
        return grains::kExitUsage;
    } catch (const grains::SceneError& e) {
        error = e.what();
        grains::abandon_outputs();
        return grains::kExitScene;
    } catch (const grains::OutputError& e) {
        error = e.what();
        grains::abandon_outputs();
        return grains::kExitOutput;
    } catch (const grains::NonFiniteState& e) {
        // The evidence (the trajectory before the failure, last_good.xyz) is this run's result.
        error = std::string("the state went non-finite: ") + e.what();
        return finish_or(grains::kExitNonFinite, error);
    } catch (const grains::NonFiniteResult& e) {
        error = e.what();
        grains::abandon_outputs();
        return grains::kExitNonFinite;
    } catch (const grains::PartialFailure& e) {
        error = e.what(); // the parts that finished are written
        return finish_or(grains::kExitRuntime, error);
    } catch (const std::bad_alloc&) {
        grains::abandon_outputs();
        error = format("out of memory (this machine has %.3g GiB)",
                       grains::machine_bytes() / (1024.0 * 1024.0 * 1024.0));
        return grains::kExitRuntime;
    } catch (const std::exception& e) {
        error = e.what();
        grains::abandon_outputs();
        return grains::kExitRuntime;
    }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    // Past a file-size limit (ulimit -f) a write then fails with EFBIG and is reported like a
    // full disk, instead of the process being killed mid-file.
    std::signal(SIGXFSZ, SIG_IGN);
    // A reader that leaves early (`grains gain | head -3`) killed the run without a word and
    // before its files were written: with SIGPIPE ignored the run goes on, writes its files
    // whole, and says at the end that its printed output was cut.
    std::signal(SIGPIPE, SIG_IGN);
    grains::CommandContext command; // its clock starts here
    // Under mpirun every rank runs the command; only rank 0 prints and writes
    // (partition::is_root()).
    grains::partition::init(&argc, &argv);
    grains::record_command_line(argc, argv); // for the command an interrupt prints
    if (!grains::partition::is_root()) {
        if (!std::freopen("/dev/null", "w", stdout))
            std::fclose(stdout);
    }
    std::string error;
    int rc = 0;
    try {
        rc = run_grains(argc, argv, error);
    } catch (const std::exception& e) { // from the usage checks before the commands
        error = e.what();
        rc = grains::kExitRuntime;
    }
    grains::uncover_gaps();
    if (grains::partition::is_root() && (std::fflush(stdout) != 0 || std::ferror(stdout))) {
        // A pipe whose reader left (`| head`) is the user's choice: a note, the status kept.
        // A file that could not be written (a full disk) is a failed output: exit 4.
        struct stat st {};
        const bool pipe = fstat(1, &st) == 0 && (S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode));
        if (pipe)
            std::fprintf(stderr,
                         "grains: note: the printed output was cut: stdout's reader left "
                         "(as `| head` does)%s\n",
                         rc == 0 ? "; any files it wrote are whole" : "");
        else {
            if (error.empty())
                error = "writing to stdout failed (a full disk?): the printed output is cut";
            if (rc == 0)
                rc = grains::kExitOutput;
        }
    }
    rc = grains::partition::finish(rc, error);
    grains::partition::finalize();
    return rc;
}
