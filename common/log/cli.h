#pragma once
// Command-line conventions shared by the Stork processes (CLI11; docs/robustness.md): a parse
// error exits with code 2 (CLI11's own app.exit() returns 105-115), and number options are finite
// (CLI::PositiveNumber, NonNegativeNumber and Range let "nan" through). Header-only; every process
// already links CLI11 and stork_log.
//
//   app.add_option("--duration", d, "...")->check(stork::cli::NonNegative());
//   if (const auto rc = stork::cli::Parse(app, argc, argv)) return *rc;

#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

namespace stork::cli {

inline constexpr int kExitUsage = 2;

/// Parses the command line. nullopt: go on; else the exit code to return: 0 after --help, 2 after
/// a parse or validation error (CLI11 has printed the message, naming the option, on stderr).
inline std::optional<int> Parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }
}

/// CLI11 answers an unknown first word of a program with subcommands with "A subcommand is
/// required", which does not name it. Returns true (after printing "PROG: unknown subcommand
/// 'WORD' (expected a, b, ...; see --help)" on stderr) if argv[1] is a word that names none of
/// `app`'s subcommands; call it before Parse and exit kExitUsage on true.
inline bool RefuseUnknownSubcommand(CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return false;
  std::string known;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == argv[1]) return false;
    known += (known.empty() ? "" : ", ") + sub->get_name();
  }
  std::string prog = argv[0];
  prog = prog.substr(prog.find_last_of('/') + 1);
  std::cerr << prog << ": unknown subcommand '" << argv[1] << "' (expected " << known
            << "; see --help)\n";
  return true;
}

/// A finite number in [lo, hi] (or (lo, hi] if lo_open). The message reads e.g.
/// "--duration: must be a finite number >= 0, got 'nan'".
inline CLI::Validator FiniteRange(double lo, double hi, bool lo_open = false) {
  std::ostringstream d;
  const bool has_hi = hi < std::numeric_limits<double>::max();
  d << "finite number " << (lo_open ? "> " : ">= ") << lo;
  if (has_hi) d << " and <= " << hi;
  const std::string desc = d.str();
  return CLI::Validator(
      [=](std::string& in) -> std::string {
        double v = 0.0;
        const bool ok = CLI::detail::lexical_cast(in, v) && std::isfinite(v) &&
                        (lo_open ? v > lo : v >= lo) && v <= hi;
        return ok ? std::string() : "must be a " + desc + ", got '" + in + "'";
      },
      desc);
}
/// A finite number > 0.
inline CLI::Validator Positive() { return FiniteRange(0.0, std::numeric_limits<double>::max(), true); }
/// A finite number >= 0.
inline CLI::Validator NonNegative() { return FiniteRange(0.0, std::numeric_limits<double>::max()); }

}  // namespace stork::cli
