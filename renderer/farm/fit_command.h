#pragma once
// `facefarm fit TRACKS --emotion NAME ... --out emotion.toml`: recorded landmark or bone
// tracks -> normalised bone offsets -> the paper's (t_d, t_s, u) per bone coordinate
// (or per Fig. 5 group) -> an emotion table a scene uses with animation.emotions_table,
// plus an optional report CSV and a measured-vs-fitted plot (scripts/plot_fit.py).
#include <optional>
#include <ostream>
#include <string>

namespace CLI {
class App;
}

namespace facefarm {

struct FitCommandOptions {
  std::string tracks;           // input file
  std::string emotion;          // table name of the fitted emotion ([A-Za-z0-9_-]+)
  std::string format;           // openface | bones | facefarm | "" (from the header)
  std::string per = "bone";     // bone | group
  std::string segment;          // "T0,T1" seconds, or "" (detected)
  std::string out;              // emotion table (.toml)
  std::string report;           // optional CSV
  std::string plot;             // optional PNG (a PDF is written beside it)
  double ipd = 1;               // bones CSV: inter-pupillary distance in the file's units
  double min_confidence = 0.8;  // OpenFace rows below are dropped
};

// Validates, fits and writes. Bad input: InputError (nothing written); a failing plot
// script: std::runtime_error (nothing written). A summary goes to `log`.
void run_fit_command(const FitCommandOptions& options, std::ostream& log);

// Registers `fit` and its options on the command line, parsing into `options`.
CLI::App* add_fit_subcommand(CLI::App& app, FitCommandOptions& options);

}  // namespace facefarm
