// The grains command line (SPEC section 7).
#include <csignal>
#include <cstdio>
#include <exception>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "nonfinite.hpp"
#include "output.hpp"
#include "scene.hpp"

int main(int argc, char** argv) {
    // Past a file-size limit (ulimit -f) a write then fails with EFBIG and is reported like a
    // full disk, instead of the process being killed mid-file.
    std::signal(SIGXFSZ, SIG_IGN);
    CLI::App app{"grains: simulator and analysis toolkit for 2D granular crystals"};
    app.set_version_flag("--version", std::string("grains ") + GRAINS_VERSION);
    app.require_subcommand(1);
    grains::CommonOptions o;
    std::vector<CLI::Option*> outs; // every --out, to tell `--out ""` from no --out
    auto add_common = [&](CLI::App* c) {
        c->add_option("scene", o.scene, "scene file (TOML); default: the built-in N = 30 device");
        c->add_option("--set", o.sets, "override a scene key: --set dynamics.damping=0.01")
            ->type_name("KEY=VALUE");
        outs.push_back(
            c->add_option("--out", o.out, "write summary.json and data to DIR")->type_name("DIR"));
        c->add_option("--threads", o.threads, "worker threads")->check(CLI::PositiveNumber);
    };
    CLI::App* info = app.add_subcommand("info", "build and relax the scene, report its packing");
    CLI::App* run = app.add_subcommand("run", "run the scene's protocol (driven, damped MD)");
    CLI::App* spectrum =
        app.add_subcommand("spectrum", "eigenfrequencies and band gaps of the relaxed packing");
    CLI::App* sweep = app.add_subcommand("sweep", "one-parameter sweep, points in parallel");
    grains::SweepOptions w;
    sweep->add_option("--over", w.over, "dotted scene key to vary, e.g. masses.ratio")->required();
    sweep->add_option("--values", w.values, "1,2,3 or start:stop:n[:log]")->required();
    sweep->add_option("--measure", w.measure, "what each point measures")
        ->check(CLI::IsMember({"spectrum", "gain", "switch"}));
    CLI::App* gain =
        app.add_subcommand("gain", "gain G(omega0) = |F1|/|F3| (and on/off ratio with gain.p_off)");
    std::string method;
    gain->add_option("--method", method, "md (default) or linear")
        ->check(CLI::IsMember({"md", "linear"}));
    CLI::App* sw = app.add_subcommand(
        "switch", "F1(omega0) over time while switching between p_on and gain.p_off");
    CLI::App* conv = app.add_subcommand(
        "convergence",
        "gain error against run time: T, Delta and dt (FFT_TimeDepend, FFT_DeltaDepend)");
    CLI::App* vacf =
        app.add_subcommand("vacf", "velocity-autocorrelation spectra D(omega) vs K0/N");
    CLI::App* figure = app.add_subcommand(
        "figure", "reproduce one of the paper's figures (scenes/paper/NAME.toml)");
    std::string figure_name;
    figure->add_option("name", figure_name, "figure name, e.g. AllPart_w")->required();
    figure->add_option("--set", o.sets, "override a scene key")->type_name("KEY=VALUE");
    outs.push_back(
        figure->add_option("--out", o.out, "output folder (default out/NAME)")->type_name("DIR"));
    figure->add_option("--threads", o.threads, "worker threads")->check(CLI::PositiveNumber);
    for (CLI::App* c : {info, run, spectrum, sweep, vacf, gain, sw, conv})
        add_common(c);
    CLI11_PARSE(app, argc, argv);
    for (const CLI::Option* opt : outs)
        o.out_given = o.out_given || opt->count() > 0;
    try {
        if (info->parsed())
            return grains::cmd_info(o);
        if (run->parsed())
            return grains::cmd_run(o);
        if (spectrum->parsed())
            return grains::cmd_spectrum(o);
        if (sweep->parsed())
            return grains::cmd_sweep(o, w);
        if (gain->parsed())
            return grains::cmd_gain(o, method);
        if (sw->parsed())
            return grains::cmd_switch(o);
        if (conv->parsed())
            return grains::cmd_convergence(o);
        if (vacf->parsed())
            return grains::cmd_vacf(o);
        if (figure->parsed())
            return grains::cmd_figure(o, figure_name);
    } catch (const grains::SceneError& e) {
        std::fprintf(stderr, "grains: error: %s\n", e.what());
        return 2;
    } catch (const grains::OutputError& e) {
        std::fprintf(stderr, "grains: error: %s\n", e.what());
        return 4;
    } catch (const grains::NonFiniteState& e) {
        std::fprintf(stderr, "grains: error: the state went non-finite: %s\n", e.what());
        return 3;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "grains: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
