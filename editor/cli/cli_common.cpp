#include "editor/cli/cli_common.h"
#include "editor/cli/cli_checks.h"

#include <iostream>
#include <sstream>

#include <unistd.h>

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
  // Deck content: "file:line:col: error: message"; anything else: "meshwright: error: message".
  std::cerr << (loc.empty() ? std::string("meshwright: ") : loc) << "error: " << s << "\n";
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
  app->add_flag("-p,--mkdir", o.make_folders, "Create the output folder when it does not exist");
}

io::WritePolicy output_policy(std::initializer_list<const io::Deck*> decks_read,
                              std::initializer_list<std::string> other_files_read) {
  io::WritePolicy policy;
  policy.in_place = common_options().in_place;
  policy.force = common_options().force;
  policy.make_folders = common_options().make_folders;
  for (const io::Deck* d : decks_read)
    if (d) policy = io::with_deck_inputs(d->source, std::move(policy));
  for (const std::string& f : other_files_read)
    if (!f.empty())
      if (std::optional<io::FileId> id = io::file_id(f)) policy.inputs.push_back(*id);
  return policy;
}

bool distinct_outputs(std::initializer_list<std::pair<const char*, std::string>> outputs) {
  std::vector<std::pair<const char*, std::filesystem::path>> seen;
  for (const auto& [option, path] : outputs) {
    if (path.empty()) continue;
    const std::filesystem::path p = std::filesystem::absolute(path).lexically_normal();
    const std::optional<io::FileId> id = io::file_id(p);
    for (const auto& [other, q] : seen)
      if (q == p || (id && io::file_id(q) == id)) {
        std::cerr << "meshwright: error: " << option << " and " << other << " name the same file (" << path
                  << "); give each output its own file\n";
        return false;
      }
    seen.emplace_back(option, p);
  }
  return true;
}

bool write_output(const std::filesystem::path& path, std::string_view text, const io::WritePolicy& policy) {
  if (Status st = io::write_output_file(path, text, policy); !st) {
    print_error(st.error());
    return false;
  }
  return true;
}

std::optional<io::DeckFormat> output_format(const std::string& output, const std::string& named,
                                            std::optional<io::DeckFormat> fallback, const char* option) {
  const std::optional<io::DeckFormat> by_extension = io::format_from_extension(output);
  if (!named.empty()) {
    const std::optional<io::DeckFormat> f = io::parse_format_name(named);
    if (!f) {
      std::cerr << "meshwright: error: " << option << ": unknown format '" << named
                << "' (lsdyna, radioss, nastran, abaqus)\n";
      return std::nullopt;
    }
    if (by_extension && *by_extension != *f) {
      std::cerr << "meshwright: error: " << option << " " << io::format_name(*f) << " disagrees with the extension of "
                << output << " (" << io::format_name(*by_extension) << "); name the file for the format you want\n";
      return std::nullopt;
    }
    return f;
  }
  if (by_extension) return by_extension;
  if (fallback) return fallback;
  std::cerr << "meshwright: error: " << output << ": cannot tell the format from the extension (.k .rad .bdf .inp ...); "
            << "use " << option << "\n";
  return std::nullopt;
}

namespace {

// --format NAME (empty: from the file) and the input limits; false after printing the error.
bool read_options(const std::string& format_name, std::optional<io::DeckFormat>& fmt, io::ReadOptions& options) {
  if (!format_name.empty()) {
    fmt = io::parse_format_name(format_name);
    if (!fmt) {
      std::cerr << "meshwright: error: unknown format '" << format_name << "' (lsdyna, radioss, nastran, abaqus)\n";
      return false;
    }
  }
  options.limits = common_options().limits;
  options.limits.max_total_bytes = static_cast<std::uint64_t>(common_options().max_input_gib * double(1ull << 30));
  return true;
}

}  // namespace

std::optional<io::Deck> load_deck(const std::filesystem::path& path, const std::string& format_name) {
  std::optional<io::DeckFormat> fmt;
  io::ReadOptions options;
  if (!read_options(format_name, fmt, options)) return std::nullopt;
  Result<io::Deck> deck = io::read_deck(path, fmt, options);
  if (!deck) {
    print_error(deck.error());
    return std::nullopt;
  }
  return std::move(*deck);
}

std::optional<edit::Document> open_document(const std::filesystem::path& path, const std::string& format_name,
                                            const edit::DocumentOptions& document_options) {
  std::optional<io::DeckFormat> fmt;
  io::ReadOptions options;
  if (!read_options(format_name, fmt, options)) return std::nullopt;
  Result<edit::Document> doc = edit::Document::open(path, fmt, options, document_options);
  if (!doc) {
    print_error(doc.error());
    return std::nullopt;
  }
  return std::move(*doc);
}

std::optional<quality::Criteria> criteria_from_args(const std::string& preset, const std::string& criteria_file,
                                                    double target_size) {
  quality::Criteria criteria;
  if (!criteria_file.empty()) {
    // A regular file only (a FIFO would block the reader forever).
    Result<io::OpenedFile> f = io::open_regular_file(criteria_file);
    if (!f) {
      print_error(f.error());
      return std::nullopt;
    }
    ::close(f->fd);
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
      std::cerr << "meshwright: error: unknown preset '" << name << "' (crash, crash-openradioss)\n";
      return std::nullopt;
    }
    criteria = std::move(*p);
  }
  if (target_size != 0.0) {
    if (!(target_size > 0.0)) {
      std::cerr << "meshwright: error: --target-size must be positive\n";
      return std::nullopt;
    }
    quality::set_target_size(criteria, target_size);
  }
  return criteria;
}

void add_unit_option(CLI::App* app, std::string& unit) {
  app->add_option("--unit", unit,
                  "The deck's length unit: mm, cm, m, in, ft (default: as the deck states, else inferred from its "
                  "shell edge lengths); the preset's lengths (stated in mm) are scaled to it")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            return parse_length_unit(text) ? std::string() : io::quote_excerpt(text, 20) + " is not mm, cm, m, in or ft";
          },
          "UNIT"));
}

DeckUnits apply_units(const Model& model, const std::string& unit_option, bool from_preset, double target_size_option,
                      quality::Criteria& criteria) {
  const DeckUnits units = resolve_length_unit(model, parse_length_unit(unit_option));
  if (from_preset && target_size_option == 0.0) quality::scale_lengths(criteria, 1.0 / mm_per_unit(units.length));
  return units;
}

std::string units_line(const DeckUnits& units, double target_size) {
  std::ostringstream s;
  s << "unit " << unit_name(units.length) << " (" << unit_source_name(units.source);
  if (!units.where.empty()) s << ": " << units.where;
  s << ")";
  if (target_size > 0.0) s << ", target size " << target_size << " " << unit_name(units.length);
  return s.str();
}

nlohmann::ordered_json units_json(const DeckUnits& units, double target_size) {
  return nlohmann::ordered_json{{"length", unit_name(units.length)},
                        {"source", unit_source_name(units.source)},
                        {"where", units.where},
                        {"mm_per_unit", mm_per_unit(units.length)},
                        {"target_size", target_size}};
}

}  // namespace mw::cli
