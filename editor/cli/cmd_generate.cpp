// `meshwright generate`: writes a generated crash-style model (core/generate) as a deck of any
// supported format.
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "core/generate/generate.h"
#include "editor/cli/cli_checks.h"
#include "editor/cli/cli_common.h"
#include "editor/cli/cli_json.h"

namespace mw::cli {

namespace {

struct GenerateArgs {
  std::string preset = "sample";
  double elements = 0;  // a double so that "1e6" is accepted
  double size = 5;
  double length = 0;
  double noise = 0;
  double normal_noise = 0;
  std::uint64_t seed = 1;
  std::size_t copies = 0;
  double penetration = 0.2;
  bool move_creases = false;
  std::string format;
  std::string out;
  std::string json;  // --json target ("-": stdout)
};

std::string human_bytes(std::uintmax_t b) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1);
  if (b >= (1u << 30))
    s << static_cast<double>(b) / (1u << 30) << " GiB";
  else if (b >= (1u << 20))
    s << static_cast<double>(b) / (1u << 20) << " MiB";
  else if (b >= (1u << 10))
    s << static_cast<double>(b) / (1u << 10) << " KiB";
  else
    s << b << " B";
  return s.str();
}

int run_generate(const GenerateArgs& a) {
  reserve_stdout_for_json(a.json);
  const std::optional<generate::Preset> preset = generate::parse_preset(a.preset);
  if (!preset) {
    std::cerr << "meshwright: error: unknown preset '" << a.preset << "' (" << generate::preset_names() << ")\n";
    return kExitBadInput;
  }
  const std::filesystem::path out = a.out;
  const std::optional<io::DeckFormat> format = output_format(a.out, a.format, std::nullopt, "--format");
  if (!format) return kExitBadInput;
  if (!distinct_outputs({{"--output", a.out}, {"--json", json_to_stdout(a.json) ? std::string() : a.json}}))
    return kExitBadInput;
  if (!(a.elements >= 0 && a.elements <= static_cast<double>(generate::kMaxElements)) ||
      a.elements != std::floor(a.elements)) {
    std::cerr << "meshwright: error: --elements must be a whole number from 0 to " << generate::kMaxElements << "\n";
    return kExitBadInput;
  }
  generate::Options o{
      .preset = *preset,
      .element_size = a.size,
      .length = a.length,
      .target_elements = static_cast<std::size_t>(a.elements),
      .copies = a.copies,
      .noise = a.noise,
      .normal_noise = a.normal_noise,
      .seed = a.seed,
      .keep_features = !a.move_creases,
  };
  o.overlap.penetration = a.penetration;

  const auto t0 = std::chrono::steady_clock::now();
  Result<generate::Generated> g = generate::generate(o);
  if (!g) {
    print_error(g.error());
    return kExitBadInput;  // generate only fails on options
  }
  const auto t1 = std::chrono::steady_clock::now();
  const Model& m = g->model;
  io::ExportOptions eo;
  eo.title = std::string("Meshwright generate --preset ") + generate::preset_name(*preset);
  Result<io::WriteReport> written = io::export_deck(m, *format, out, eo, output_policy({}));
  if (!written) {
    print_error(written.error());
    return kExitBadInput;
  }
  const auto t2 = std::chrono::steady_clock::now();
  print_warnings(written->warnings);

  std::uintmax_t bytes = 0;
  for (const auto& f : written->files_written) {
    std::error_code ec;
    const std::uintmax_t s = std::filesystem::file_size(f, ec);
    if (!ec) bytes += s;
  }
  const double gen_s = std::chrono::duration<double>(t1 - t0).count();
  const double write_s = std::chrono::duration<double>(t2 - t1).count();
  if (!a.json.empty()) {
    nlohmann::ordered_json j;
    j["command"] = "generate";
    j["preset"] = generate::preset_name(*preset);
    j["format"] = io::format_name(*format);
    j["length_unit"] = "mm";
    j["element_size_mm"] = g->element_size;
    j["elements"] = m.shells.size();
    j["quads"] = m.quad_count();
    j["triangles"] = m.triangle_count();
    j["nodes"] = m.nodes.size();
    j["parts"] = m.parts.size();
    j["copies"] = g->copies;
    j["holes"] = g->holes;
    j["penetration_mm"] = g->penetration;
    j["noise"] = a.noise;
    j["normal_noise"] = a.normal_noise;
    j["seed"] = a.seed;
    nlohmann::ordered_json files = nlohmann::ordered_json::array();
    for (const auto& f : written->files_written) files.push_back(f.string());
    j["files_written"] = std::move(files);
    j["bytes"] = bytes;
    j["generate_s"] = gen_s;
    j["write_s"] = write_s;
    j["warnings"] = diagnostics_json(written->warnings);
    io::WritePolicy json_policy = output_policy({});
    for (const auto& f : written->files_written)
      if (std::optional<io::FileId> id = io::file_id(f)) json_policy.inputs.push_back(*id);
    if (!emit_json(a.json, j, json_policy)) return kExitBadInput;
  }
  std::cout << "wrote " << out.string() << " (" << io::format_name(*format) << "): " << m.shells.size()
            << " elements (" << m.quad_count() << " quads, " << m.triangle_count() << " triangles), "
            << m.nodes.size() << " nodes, " << m.parts.size() << " parts, " << human_bytes(bytes) << "\n";
  std::cout << std::setprecision(4) << "  preset " << generate::preset_name(*preset) << ", element size "
            << g->element_size << " mm";
  if (g->copies > 1) std::cout << ", " << g->copies << " copies";
  if (g->holes > 0) std::cout << ", " << g->holes << " holes";
  if (g->penetration != 0) std::cout << ", plate penetration " << g->penetration << " mm";
  if (a.noise > 0 || a.normal_noise > 0) std::cout << ", noise " << a.noise << " (seed " << a.seed << ")";
  std::cout << "; generated in " << std::setprecision(3) << gen_s << " s, written in " << write_s << " s\n";
  return kExitOk;
}

}  // namespace

Command add_generate_command(CLI::App& root) {
  auto args = std::make_shared<GenerateArgs>();
  Command c;
  c.app = root.add_subcommand("generate",
                              "Generate crash-style shell parts (rail, pillar, overlapping plate, "
                              "assemblies, analytic test shapes) and write them as a deck");
  CLI::App& app = *c.app;
  app.add_option("--preset", args->preset, std::string("What to build: ") + generate::preset_names())
      ->capture_default_str()
      ->check(non_empty());
  app.add_option("--elements", args->elements,
                 "Target element count (e.g. 1e6); fits the element size "
                 "(and the assembly's copies) to it")
      ->check(finite_in(0, static_cast<double>(generate::kMaxElements)));
  app.add_option("--size", args->size, "Element size in mm")->capture_default_str()->check(finite_positive());
  app.add_option("--length", args->length,
                 "Main length in mm (rail, pillar, plate side, tube); 0 = preset default")
      ->check(finite_in(0, std::numeric_limits<double>::max()));
  app.add_option("--noise", args->noise,
                 "Tangential noise on interior nodes, fraction of the shortest incident "
                 "edge (at most 0.45)")
      ->check(finite_in(0, 0.45));
  app.add_option("--normal-noise", args->normal_noise, "Noise along the surface normal, same scale")
      ->check(finite_in(0, 0.45));
  app.add_option("--seed", args->seed, "Noise seed")
      ->capture_default_str()
      ->check(whole_in(0, std::numeric_limits<std::uint64_t>::max()));
  app.add_flag("--move-creases", args->move_creases,
               "Let noise move crease nodes too (boundary nodes never move)");
  app.add_option("--copies", args->copies, "Assembly copies when no --elements is given (default 4)")
      ->check(whole_in(0, 100'000));
  app.add_option("--penetration", args->penetration, "Closing plate penetration into the rail's flanges, mm")
      ->capture_default_str()
      ->check(finite_number());
  app.add_option("--format", args->format,
                 "Deck format: lsdyna, radioss, nastran, abaqus (default: from OUT)")
      ->check(non_empty());
  app.add_option("-o,--output", args->out, "Output deck")->required()->check(non_empty());
  add_json_option(c.app, args->json, "what was generated and written");
  add_output_options(c.app);
  c.run = [args] { return run_generate(*args); };
  return c;
}

}  // namespace mw::cli
