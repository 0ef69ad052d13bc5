#include "core/io/deck_io.h"

#include <algorithm>
#include <cctype>
#include <chrono>

#include "core/io/export_format.h"
#include "core/io/export_materials.h"
#include "core/io/format_api.h"
#include "core/io/output_files.h"
#include "core/io/text_fields.h"

namespace mw::io {

namespace fs = std::filesystem;

std::optional<DeckFormat> format_from_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".k" || ext == ".key" || ext == ".dyn" || ext == ".kw") return DeckFormat::kLsDyna;
  if (ext == ".rad") return DeckFormat::kRadioss;
  if (ext == ".bdf" || ext == ".dat" || ext == ".nas" || ext == ".blk" || ext == ".fem" || ext == ".bulk")
    return DeckFormat::kNastran;
  if (ext == ".inp") return DeckFormat::kAbaqus;
  return std::nullopt;
}

std::optional<DeckFormat> parse_format_name(std::string_view name) {
  if (iequals(name, "lsdyna") || iequals(name, "dyna") || iequals(name, "ls-dyna") || iequals(name, "k"))
    return DeckFormat::kLsDyna;
  if (iequals(name, "radioss") || iequals(name, "openradioss") || iequals(name, "rad")) return DeckFormat::kRadioss;
  if (iequals(name, "nastran") || iequals(name, "bdf")) return DeckFormat::kNastran;
  if (iequals(name, "abaqus") || iequals(name, "calculix") || iequals(name, "inp")) return DeckFormat::kAbaqus;
  return std::nullopt;
}

std::optional<DeckFormat> detect_format(const fs::path& path, std::string_view text) {
  if (auto f = format_from_extension(path)) return f;
  // Sniff the first meaningful lines.
  std::size_t pos = 0;
  for (int lines = 0; lines < 200 && pos < text.size(); ++lines) {
    std::size_t e = text.find('\n', pos);
    if (e == std::string_view::npos) e = text.size();
    const std::string_view line = trim(text.substr(pos, e - pos));
    pos = e + 1;
    if (line.empty() || line[0] == '$' || line[0] == '#') continue;
    if (istarts_with(line, "*KEYWORD") || istarts_with(line, "*NODE") || istarts_with(line, "*ELEMENT_SHELL"))
      return DeckFormat::kLsDyna;
    if (istarts_with(line, "/BEGIN") || istarts_with(line, "/NODE")) return DeckFormat::kRadioss;
    if (istarts_with(line, "**") || istarts_with(line, "*HEADING") || istarts_with(line, "*NODE,") ||
        istarts_with(line, "*ELEMENT,"))
      return DeckFormat::kAbaqus;
    if (istarts_with(line, "BEGIN BULK") || istarts_with(line, "SOL ") || istarts_with(line, "CEND") ||
        istarts_with(line, "GRID") || istarts_with(line, "CQUAD4") || istarts_with(line, "CTRIA3"))
      return DeckFormat::kNastran;
  }
  return std::nullopt;
}

Result<std::string> read_deck_file(const ReadOptions& options, const fs::path& path) {
  if (options.budget) return options.budget->read(path);
  InputBudget own(options.limits);
  return own.read(path);
}

Result<std::string> read_or_map_deck_file(const ReadOptions& options, const fs::path& path,
                                          std::shared_ptr<MappedText>& mapped) {
  if (options.budget) return options.budget->read_or_map(path, options.map_min_bytes, mapped);
  InputBudget own(options.limits);
  return own.read_or_map(path, options.map_min_bytes, mapped);
}

// A file that gave no nodes and no elements is only a deck when it holds a keyword of its
// format: random bytes, a Markdown file or another format's deck read with --format would
// otherwise pass as an empty model.
static bool has_format_keyword(std::string_view text, DeckFormat format) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t e = text.find('\n', pos);
    if (e == std::string_view::npos) e = text.size();
    const std::string_view line = text.substr(pos, e - pos);
    pos = e + 1;
    const auto alpha = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); };
    switch (format) {
      case DeckFormat::kLsDyna:
      case DeckFormat::kAbaqus:
        if (line.size() > 1 && line[0] == '*' && alpha(line[1])) return true;
        break;
      case DeckFormat::kRadioss:
        if (line.size() > 1 && line[0] == '/' && alpha(line[1])) return true;
        if (istarts_with(line, "#include")) return true;
        break;
      case DeckFormat::kNastran: {
        // A card name in column 1: upper-case letters and digits, at most 8, then a field
        // separator (blank, comma, '*' of a large field) or the end of the line.
        std::size_t k = 0;
        while (k < line.size() && k < 9 && ((line[k] >= 'A' && line[k] <= 'Z') || (k > 0 && line[k] >= '0' && line[k] <= '9')))
          ++k;
        if (k == 0 || k > 8) break;
        if (k == line.size() || line[k] == ' ' || line[k] == '\t' || line[k] == ',' || line[k] == '*' || line[k] == '\r')
          return true;
        break;
      }
    }
  }
  return false;
}

static std::string looks_like(std::string_view text) {
  if (text.empty()) return "the file is empty";
  std::size_t printable = 0;
  const std::size_t n = std::min<std::size_t>(text.size(), 4096);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    printable += (c >= 0x20 && c < 0x7f) || c == '\n' || c == '\r' || c == '\t' || c >= 0x80;
  }
  if (printable * 10 < n * 9) return "the file looks binary, not text";
  std::size_t e = text.find('\n');
  return "its first line is " + quote_excerpt(text.substr(0, e == std::string_view::npos ? text.size() : e), 60);
}

static Result<Deck> checked_not_empty(Result<Deck> deck, const fs::path& path, std::string_view main_text,
                                      DeckFormat format) {
  if (!deck) return deck;
  if (deck->model.nodes.size() > 0 || deck->model.shells.size() > 0 || deck->model.others.size() > 0) return deck;
  if (has_format_keyword(main_text, format)) return deck;
  static constexpr const char* kShown[] = {"an LS-DYNA", "an OpenRadioss", "a Nastran", "an Abaqus"};
  const std::string shown = kShown[static_cast<int>(format)];
  return make_error(ErrorCode::kParse,
                    "no nodes, no elements and no keyword of the format: this is not " + shown + " deck (" +
                        looks_like(main_text) + ")",
                    path.string(), 1, 1);
}

static ReadOptions with_budget(const ReadOptions& options, const fs::path& path, std::uint64_t main_bytes,
                               Status& admitted) {
  ReadOptions o = options;
  admitted = ok_status();
  if (!o.budget) {
    o.budget = std::make_shared<InputBudget>(o.limits);
    const std::optional<FileId> id = file_id(path);
    admitted = o.budget->admit(path, main_bytes, id ? id->device : 0, id ? id->inode : 0);
  }
  return o;
}

Result<Deck> read_deck_text(const fs::path& path, std::string text, DeckFormat format, const ReadOptions& options) {
  Status admitted = ok_status();
  const ReadOptions o = with_budget(options, path, text.size(), admitted);
  if (!admitted) return admitted.take_error();
  if (Status le = check_line_ends(text, path); !le) return le.take_error();
  Result<Deck> d = make_error(ErrorCode::kInternal, "unknown deck format", path.string());
  switch (format) {
    case DeckFormat::kLsDyna: d = lsdyna::read(path, std::move(text), o); break;
    case DeckFormat::kRadioss: d = radioss::read(path, std::move(text), o); break;
    case DeckFormat::kNastran: d = nastran::read(path, std::move(text), o); break;
    case DeckFormat::kAbaqus: d = abaqus::read(path, std::move(text), o); break;
  }
  // The deck keeps its main file's text, so the empty-deck check needs no copy of it.
  if (d && d->model.nodes.size() == 0 && d->model.shells.size() == 0 && d->model.others.size() == 0 &&
      !d->source.files.empty()) {
    const std::string_view main = d->source.files[0].view();
    return checked_not_empty(std::move(d), path, main, format);
  }
  return d;
}

Result<Deck> read_deck(const fs::path& path, std::optional<DeckFormat> format, const ReadOptions& options) {
  // Every file of the deck draws on one budget; the main file is the first.
  ReadOptions o = options;
  if (!o.budget) o.budget = std::make_shared<InputBudget>(o.limits);
  if (!format) format = format_from_extension(path);
  // A large LS-DYNA file stays in a file mapping (see SourceFile in deck.h); where it cannot
  // be mapped, it is read into memory as any other.
  std::shared_ptr<MappedText> mapped;
  const std::size_t map_min = format == DeckFormat::kLsDyna    ? o.map_min_bytes
                              : format == DeckFormat::kNastran ? o.nastran_map_min_bytes
                                                               : SIZE_MAX;
  Result<std::string> text = o.budget->read_or_map(path, map_min, mapped);
  if (!text) return text.take_error();
  if (mapped) {
    Result<Deck> d = *format == DeckFormat::kNastran ? nastran::read_mapped(path, mapped, o)
                                                     : lsdyna::read_mapped(path, mapped, o);
    return checked_not_empty(std::move(d), path, mapped->view(), *format);
  }
  if (!format) format = detect_format(path, *text);
  if (!format)
    return make_error(ErrorCode::kUnsupported,
                      "cannot tell the deck format from the extension or the first keywords (" + looks_like(*text) +
                          "); name it with --format",
                      path.string());
  return read_deck_text(path, std::move(*text), *format, o);
}

// Where file i of the deck goes when the main file is written to `main_out`: includes keep
// their place relative to the main file, with every path normalised. Empty: the file lies
// outside the main file's folder tree (`../lib/x.k`, `sub/../../x`, an absolute include, a
// folder reached through a symbolic link) and is never written beside OUT; it may stay where
// it is when it has no edits.
static fs::path output_path_for(const DeckSource& src, std::size_t i, const fs::path& main_out) {
  if (i == 0) return main_out;
  const SourceFile& f = src.files[i];
  if (f.parent < 0 || static_cast<std::size_t>(f.parent) >= src.files.size()) return {};
  std::string name = f.include_name;
  std::replace(name.begin(), name.end(), '\\', '/');  // decks written on Windows
  // The written deck finds the include by its name: an absolute name would still find the
  // original, so such an include is never written beside OUT.
  if (name.empty() || fs::path(name).is_absolute()) return {};
  std::error_code ec;
  // Found by its name beside the including file, or in a search folder (LS-DYNA
  // *INCLUDE_PATH): either way its place below the main file's folder is kept.
  const fs::path opened = fs::absolute(f.path, ec).lexically_normal();
  if (ec) return {};
  const fs::path main_dir = fs::absolute(src.files[0].path, ec).parent_path().lexically_normal();
  if (ec) return {};
  const fs::path rel = opened.lexically_relative(main_dir);
  if (rel.empty() || rel.is_absolute()) return {};
  for (const fs::path& part : rel)
    if (part == ".." || part == ".") return {};
  return main_out.parent_path() / rel;
}

// True when `target` (its folder's symbolic links resolved) lies inside `root`'s tree.
static bool inside_tree(const fs::path& target, const fs::path& root) {
  std::error_code ec;
  const fs::path t = fs::weakly_canonical(fs::absolute(target, ec), ec);
  if (ec) return false;
  const fs::path r = fs::weakly_canonical(fs::absolute(root.empty() ? fs::path(".") : root, ec), ec);
  if (ec) return false;
  const fs::path rel = t.lexically_relative(r);
  if (rel.empty() || rel.is_absolute()) return false;
  return std::none_of(rel.begin(), rel.end(), [](const fs::path& p) { return p == ".."; });
}

static std::string include_description(const SourceFile& f) {
  return "include '" + f.include_name + "' (" + f.path.string() + ")";
}

WritePolicy with_deck_inputs(const DeckSource& src, WritePolicy policy) {
  for (const SourceFile& f : src.files)
    if (std::optional<FileId> id = file_id(f.path)) policy.inputs.push_back(*id);
  return policy;
}

Result<WriteReport> write_deck(const Deck& deck, const fs::path& main_path, const WritePolicy& policy_in) {
  const DeckSource& src = deck.source;
  if (src.files.empty()) return make_error(ErrorCode::kInvalidArgument, "deck has no source files to write back");
  if (main_path.empty()) return make_error(ErrorCode::kInvalidArgument, "the output path is empty");
  if (!policy_in.make_folders) {
    std::error_code ec;
    const fs::path dir = main_path.has_parent_path() ? main_path.parent_path() : fs::path(".");
    if (!fs::is_directory(dir, ec))
      return make_error(ErrorCode::kIo, "the output folder does not exist; create it, or pass --mkdir (-p)",
                        dir.string());
  }
  WritePolicy policy = with_deck_inputs(src, policy_in);
  policy.make_folders = true;  // the include subfolders below the output folder
  WriteReport report;
  // Mapped sources must still hold the bytes read: checked before the edits are worked out
  // from them, and again before the written files replace their targets (so a change while
  // writing is caught too, not only one before).
  for (const SourceFile& f : src.files)
    if (f.mapping)
      if (Status v = f.mapping->verify(); !v) return v.take_error();
  std::vector<std::vector<TextEdit>> per_file(src.files.size());
  Status st = ok_status();
  switch (src.format) {
    case DeckFormat::kLsDyna: st = lsdyna::collect_edits(deck, per_file, report); break;
    case DeckFormat::kRadioss: st = radioss::collect_edits(deck, per_file, report); break;
    case DeckFormat::kNastran: st = nastran::collect_edits(deck, per_file, report); break;
    case DeckFormat::kAbaqus: st = abaqus::collect_edits(deck, per_file, report); break;
  }
  if (!st) return st.take_error();

  // Every output path and target is resolved and checked first, so a problem is reported
  // before anything is written.
  OutputBatch batch(policy);
  std::vector<fs::path> out(src.files.size());
  std::vector<bool> write(src.files.size(), false);
  const fs::path out_root = main_path.parent_path();
  for (std::size_t i = 0; i < src.files.size(); ++i) {
    if (Status v = validate_edits(src.files[i].view(), per_file[i], src.files[i].path.string()); !v)
      return v.take_error();
    out[i] = output_path_for(src, i, main_path);
    if (i > 0 && !out[i].empty() && !inside_tree(out[i], out_root)) out[i].clear();  // a symlinked folder
    if (out[i].empty()) {
      if (!per_file[i].empty())
        return make_error(ErrorCode::kInvalidArgument,
                          include_description(src.files[i]) +
                              " lies outside the main file's folder tree (or is named by an absolute path) and has "
                              "edits: it is never written outside the output folder; to edit it, keep it in the main "
                              "file's folder tree and include it by a relative name",
                          src.files[i].parent >= 0 ? src.files[static_cast<std::size_t>(src.files[i].parent)].path.string()
                                                   : std::string(),
                          src.files[i].include_line);
      continue;  // unchanged: the written deck still names it where it is
    }
    const std::optional<FileId> target_id = file_id(out[i]);
    const bool same = target_id && target_id == file_id(src.files[i].path);
    if (same && i == 0 && !policy.in_place)
      return make_error(ErrorCode::kInvalidArgument,
                        "the output is the input deck itself; write to another file, or pass --in-place to replace "
                        "it",
                        out[i].string());
    if (same && per_file[i].empty()) continue;  // in place and unchanged: nothing to do
    if (same && !policy.in_place)
      return make_error(ErrorCode::kInvalidArgument,
                        (i == 0 ? std::string("the output is the input deck itself")
                                : include_description(src.files[i]) + " would be rewritten in place") +
                            " (it has edits); write the deck to another folder, or pass --in-place to replace the "
                            "files read",
                        out[i].string());
    if (Result<fs::path> t = batch.check_target(out[i]); !t) return t.take_error();
    write[i] = true;
  }
  for (std::size_t i = 0; i < src.files.size(); ++i) {
    if (!write[i]) continue;
    const std::vector<std::string_view> pieces = apply_edits(src.files[i].view(), per_file[i]);
    Status w = batch.stage(out[i], pieces);
    if (src.files[i].mapping) src.files[i].mapping->release_pages();
    if (!w) return w.take_error();
  }
  const auto sources_held_still = [&src]() -> Status {
    for (const SourceFile& f : src.files)
      if (f.mapping)
        if (Status v = f.mapping->verify(); !v) return v;
    return ok_status();
  };
  if (Status c = batch.commit(sources_held_still); !c) return c.take_error();
  report.files_written = batch.targets();
  return report;
}

namespace {

// The export's text straight into the staged output file: the temporary is opened (and the
// target checked) on the first piece, so an export that fails before any text is done touches
// nothing; after a failure the rest is dropped and the error waits for export_deck.
class StagedFileStream final : public TextStream {
 public:
  using Clock = std::chrono::steady_clock;
  StagedFileStream(OutputBatch& batch, const fs::path& path, ExportTimings* timings)
      : batch_(batch), path_(path), timings_(timings) {}
  void write(std::string& text) override {
    const Clock::time_point t0 = timings_ ? Clock::now() : Clock::time_point{};
    if (!opened_ && !failed()) {
      opened_ = true;
      if (Status s = batch_.open_stage(path_); !s) error_ = s.take_error();
    }
    if (!failed())
      if (Status s = batch_.append(text); !s) error_ = s.take_error();
    text.clear();
    if (timings_) {
      const double begin = seconds(t0), end = seconds(Clock::now());
      if (timings_->pieces++ == 0) timings_->first_text = begin;
      else timings_->longest_gap = std::max(timings_->longest_gap, begin - timings_->last_text);
      timings_->last_text = end;
      timings_->in_write += end - begin;
    }
  }
  // Seconds since the export began (for ExportTimings).
  double seconds(Clock::time_point t) const { return std::chrono::duration<double>(t - start_).count(); }
  bool failed() const override { return error_.has_value(); }
  // After the exporter: the rest of the text, the sync; the first error met.
  Status finish(std::string_view rest) {
    std::string tail(rest);
    write(tail);
    if (!failed() && !opened_) {  // an empty deck: write() opened nothing
      if (Status s = batch_.open_stage(path_); !s) return s;
      opened_ = true;
    }
    if (failed()) return *error_;
    return batch_.finish_stage();
  }

 private:
  OutputBatch& batch_;
  const fs::path& path_;
  ExportTimings* timings_;
  const Clock::time_point start_ = Clock::now();
  bool opened_ = false;
  std::optional<Error> error_;
};

}  // namespace

Result<WriteReport> export_deck(const Model& model, DeckFormat format, const fs::path& path,
                                const ExportOptions& options, const WritePolicy& policy) {
  WriteReport report;
  // The text goes to the file while it is made (the write overlaps the formatting); the batch
  // replaces the target only at commit, so a failed export leaves it as it was.
  OutputBatch batch(policy);
  if (options.timings) *options.timings = {};
  StagedFileStream stream(batch, path, options.timings);
  Result<std::string> text = make_error(ErrorCode::kInternal, "unknown format");
  switch (format) {
    case DeckFormat::kLsDyna: text = lsdyna::export_text(model, options, report, &stream); break;
    case DeckFormat::kRadioss: text = radioss::export_text(model, options, report, &stream); break;
    case DeckFormat::kNastran: text = nastran::export_text(model, options, report, &stream); break;
    case DeckFormat::kAbaqus: text = abaqus::export_text(model, options, report, &stream); break;
  }
  if (!text) return text.take_error();
  // The export writes parts through their shells: a part without any (solids, beams, a
  // dummy's rigid bodies) is not in the output, and the user hears of it.
  const std::vector<std::uint8_t> has_shells = parts_with_shells(model);
  std::size_t dropped = 0;
  std::string labels;
  for (std::size_t p = 0; p < model.parts.size(); ++p) {
    if (has_shells[p]) continue;
    if (++dropped <= 10) labels += (labels.empty() ? "" : ", ") + std::to_string(model.parts[p].label);
  }
  if (dropped > 0)
    report.warnings.push_back({Severity::kWarning, {}, 0, 0, "",
                               std::to_string(dropped) + " of " + std::to_string(model.parts.size()) +
                                   " parts have no shells and are not exported (only shells and their parts are): "
                                   "parts " + labels + (dropped > 10 ? ", ..." : "")});
  if (Status w = stream.finish(*text); !w) return w.take_error();
  if (options.timings) options.timings->synced = stream.seconds(StagedFileStream::Clock::now());
  if (Status c = batch.commit(); !c) return c.take_error();
  if (options.timings) options.timings->committed = stream.seconds(StagedFileStream::Clock::now());
  report.files_written.push_back(path);
  return report;
}

std::vector<fs::path> deck_output_paths(const DeckSource& src, const fs::path& main_path) {
  std::vector<fs::path> out(src.files.size());
  for (std::size_t i = 0; i < src.files.size(); ++i) {
    out[i] = output_path_for(src, i, main_path);
    if (i > 0 && !out[i].empty() && !inside_tree(out[i], main_path.parent_path())) out[i].clear();
  }
  return out;
}

}  // namespace mw::io
