#include "editor/cli/cli_common.h"
#include "editor/cli/cli_checks.h"

#include <iostream>

namespace mw::cli {

void print_error(const Error& e) {
  std::string s = e.to_string();
  // Insert "error: " after the location prefix, compiler style.
  std::string loc;
  if (!e.file.empty()) {
    loc = e.file;
    if (e.line > 0) loc += ":" + std::to_string(e.line);
    if (e.line > 0 && e.column > 0) loc += ":" + std::to_string(e.column);
    loc += ": ";
    s = s.substr(loc.size());
  }
  std::cerr << loc << "error: " << s << "\n";
}

void print_warnings(const Diagnostics& d) {
  constexpr std::size_t kMaxShown = 50;
  for (std::size_t i = 0; i < d.size() && i < kMaxShown; ++i) std::cerr << d[i].to_string() << "\n";
  if (d.size() > kMaxShown) std::cerr << "... and " << d.size() - kMaxShown << " more warnings\n";
}

CommonOptions& common_options() {
  static CommonOptions options;
  return options;
}

void add_input_options(CLI::App* app) {
  CommonOptions& o = common_options();
  app->add_option("--max-files", o.limits.max_files,
                  "Most files one deck may read, includes counted each time (default 10000, at most 65535)")
      ->check(CLI::Range(1u, io::kMaxDeckFiles));
  app->add_option("--max-input-gib", o.max_input_gib, "Most bytes one deck's files may add up to, in GiB (default 8)")
      ->check(finite_in(1e-6, 1e6));
}

void add_output_options(CLI::App* app) {
  CommonOptions& o = common_options();
  app->add_flag("--in-place", o.in_place, "Allow outputs to replace the files the command read");
  app->add_flag("--force", o.force, "Allow outputs to replace read-only files");
}

io::WritePolicy output_policy(std::initializer_list<const io::Deck*> decks_read) {
  io::WritePolicy policy;
  policy.in_place = common_options().in_place;
  policy.force = common_options().force;
  for (const io::Deck* d : decks_read)
    if (d) policy = io::with_deck_inputs(d->source, std::move(policy));
  return policy;
}

bool write_output(const std::filesystem::path& path, std::string_view text, const io::WritePolicy& policy) {
  if (Status st = io::write_output_file(path, text, policy); !st) {
    print_error(st.error());
    return false;
  }
  return true;
}

std::optional<io::Deck> load_deck(const std::filesystem::path& path, const std::string& format_name) {
  std::optional<io::DeckFormat> fmt;
  if (!format_name.empty()) {
    fmt = io::parse_format_name(format_name);
    if (!fmt) {
      std::cerr << "error: unknown format '" << format_name << "' (lsdyna, radioss, nastran, abaqus)\n";
      return std::nullopt;
    }
  }
  io::ReadOptions options;
  options.limits = common_options().limits;
  options.limits.max_total_bytes = static_cast<std::uint64_t>(common_options().max_input_gib * double(1ull << 30));
  Result<io::Deck> deck = io::read_deck(path, fmt, options);
  if (!deck) {
    print_error(deck.error());
    return std::nullopt;
  }
  return std::move(*deck);
}

std::optional<quality::Criteria> criteria_from_args(const std::string& preset, const std::string& criteria_file,
                                                    double target_size) {
  quality::Criteria criteria;
  if (!criteria_file.empty()) {
    Result<quality::Criteria> loaded = quality::load_criteria(criteria_file);
    if (!loaded) {
      print_error(loaded.error());
      return std::nullopt;
    }
    criteria = std::move(*loaded);
  } else {
    const std::string name = preset.empty() ? "crash" : preset;
    std::optional<quality::Criteria> p = quality::preset_criteria(name);
    if (!p) {
      std::cerr << "error: unknown preset '" << name << "' (crash, crash-openradioss)\n";
      return std::nullopt;
    }
    criteria = std::move(*p);
  }
  if (target_size != 0.0) {
    if (!(target_size > 0.0)) {
      std::cerr << "error: --target-size must be positive\n";
      return std::nullopt;
    }
    quality::set_target_size(criteria, target_size);
  }
  return criteria;
}

}  // namespace mw::cli
