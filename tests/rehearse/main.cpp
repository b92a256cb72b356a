// leadtime-rehearse: the thesis's catching Experiments 1–4 (bratt-2009
// §4.4–4.7) rehearsed with SYNTHETIC subjects through the real session and
// agent cores on a virtual clock (tests/rehearse/rehearsal.hpp), printed
// beside the thesis's figures: Markdown, JSON lines, and Fig. 4.19 as a PNG.

#include <spdlog/spdlog.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include "shared/core/error.hpp"
#include "shared/core/program.hpp"
#include "tests/rehearse/rehearsal.hpp"
#include "tests/rehearse/rehearsal_report.hpp"

namespace {

struct Flags {
  int subjects = 10;  // the design docs/subjects.md fits to: 10 subjects (3 novice, 4 intermediate, 3 expert)
  std::uint64_t seed = 1;
  int throws_per_block = 0;  // 0: the thesis's
  int reaches = 1000;
  int automatic_throws = 50;
  int jobs = 2;
  bool ideal_site = false;
  std::optional<std::string> markdown;
  std::optional<std::string> json;
  std::string png = "fig_4_19.png";
};

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw leadtime::Error("cannot write " + path);
}

int run(const Flags& f) {
  using namespace leadtime::benchmarks;
  if (f.markdown == "-" && f.json == "-")
    throw leadtime::Error("--markdown - and --json - both ask for stdout: give one of them a file");
  RehearsalOptions o;
  o.subjects = f.subjects;
  o.seed = f.seed;
  if (f.throws_per_block > 0) o.throws_per_block = f.throws_per_block;
  o.reaches = f.reaches;
  o.automatic_throws = f.automatic_throws;
  o.jobs = f.jobs;
  o.ideal_site = f.ideal_site;
  o.maps_dir = LEADTIME_MAPS_DIR;
  o.patterns_dir = LEADTIME_PATTERNS_DIR;
  o.calibrations_dir = LEADTIME_CALIBRATIONS_DIR;
  validate(o);
  spdlog::info("{} synthetic subjects per experiment, seed {}, {} site", o.subjects, o.seed,
               o.ideal_site ? "ideal" : "default");
  // The session's and the agent's own log lines (links, each throw) would bury the progress: warnings only.
  const auto level = spdlog::get_level();
  if (level < spdlog::level::warn) spdlog::set_level(spdlog::level::warn);
  const Rehearsal r =
      rehearse(o, [](const std::string& line) { std::fprintf(stderr, "leadtime-rehearse: %s\n", line.c_str()); });
  spdlog::set_level(level);
  write_fig_4_19(r, f.png);
  const auto lines = figure_lines(r, f.png);
  std::string jsonl;
  for (const auto& l : lines) jsonl += l.dump() + "\n";
  const std::string md = markdown(r, lines, f.png);
  if (f.json == "-")
    std::cout << jsonl << std::flush;
  else if (f.json)
    write_text(*f.json, jsonl);
  if (f.markdown && *f.markdown != "-")
    write_text(*f.markdown, md);
  else if (f.markdown || f.json != "-")
    std::cout << md << std::flush;
  spdlog::info("done in {:.0f} s; Fig. 4.19 in {}", r.wall_s, f.png);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  leadtime::Program program(
      "leadtime-rehearse",
      "leadtime-rehearse: the thesis's catching Experiments 1-4 (bratt-2009 4.4-4.7) rehearsed with SYNTHETIC\n"
      "subjects (models of catchers, not people; partly fitted to the thesis's, docs/subjects.md), through the real\n"
      "session and agent cores on a virtual clock, and printed beside the thesis's figures:\n"
      "  1  synthetic expert reaches: the MJ prediction's time gain (Fig. 4.14) and the 10 cm classification\n"
      "     200 ms before impact (Fig. 4.16);\n"
      "  2  N subjects, system A, interfaces 1 (console, 100 Hz) and 2 (tracked hand, 90 Hz): Table 4.1;\n"
      "  3  N subjects, systems A, B, C, 20 ms round trip: Table 4.2, catch rate per metre left when C engages;\n"
      "  4  N other subjects, informed, systems A and C: Table 4.3, Figs. 4.19 and 4.20;\n"
      "  and automatic catching with the site's cameras, on the site run and on the idealised site beside it.\n"
      "Output: the Markdown report on stdout (or --markdown FILE); the JSON lines, one object per figure\n"
      "named by its \"figure\" field (fig_4_14_gain, classification_200ms, table_4_1, table_4_2 and\n"
      "table_4_2_counts, table_4_2_skill, first_mj, table_4_3, auto_catch and auto_catch_counts,\n"
      "catch_vs_distance, catch_vs_distance_bin, fig_4_19, fig_4_20_r), each with its count, to --json FILE,\n"
      "or to stdout with --json - (the Markdown then only\n"
      "to --markdown FILE); Fig. 4.19 as a PNG (--png). Progress on stderr. Exit 0 when done, 2 on a bad flag.");
  CLI::App& app = program.flags();
  app.footer(
      "Examples:\n"
      "  leadtime-rehearse > rehearsal.md\n"
      "  leadtime-rehearse --subjects 25 --seed 3 --json rehearsal.jsonl --markdown rehearsal.md --png fig.png\n"
      "  leadtime-rehearse --subjects 2 --throws-per-block 3 --json - | jq -c 'select(.figure==\"table_4_2\")'");
  Flags f;
  app.add_option("--subjects", f.subjects, "synthetic subjects per experiment (1 to 100)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--seed", f.seed, "the same seed, the same subjects and throws")->capture_default_str();
  app.add_option("--throws-per-block", f.throws_per_block,
                 "throws per subject under each system or interface (1 to 1000; default: the thesis's, 21 in "
                 "Experiment 2, 3 x 12 in Experiments 3 and 4)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--reaches", f.reaches, "Experiment 1's synthetic reaches (2 to 100000)")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  app.add_option("--automatic-throws", f.automatic_throws, "automatic catching's throws per site (1 to 10000)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  app.add_option("--jobs", f.jobs,
                 "sessions run side by side, one thread each (1 to 64; the figures do not depend on it)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_flag("--ideal-site", f.ideal_site,
               "run on the idealised site (perfect cameras and calibration, no spin, an arm that is its plan, no "
               "rim bounces) instead of the realistic default; automatic catching runs on both either way");
  app.add_option("--markdown", f.markdown, "write the Markdown report to FILE (- : stdout, the default)");
  app.add_option("--json", f.json, "write the JSON lines to FILE (- : stdout)");
  app.add_option("--png", f.png, "write Fig. 4.19 to this PNG file")->capture_default_str();
  return program.run(argc, argv, [&] { return run(f); });
}
